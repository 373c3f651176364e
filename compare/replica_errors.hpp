// Standard errors of every comparison number (SPEC 2.6, "every derived number carries its
// standard error"; issue 13): the block bootstrap of the dem stage carried through compare/.
// The dem stage stores the profiles recomputed on R block-bootstrap resamples of its snapshot
// blocks (/dem/bootstrap, read by read_dem_replicas()); analyse() runs on each of those R
// replicas with the options of the full analysis, and each number f of the comparison gets
//     sem = sqrt(c) sd_j(f_j)   (stats::bootstrap_sem),
// c the dem stage's variance correction for blocks shorter than the correlation time
// (/dem/bootstrap attribute variance_correction, summary dem.errors.variance_correction).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "compare/analysis.hpp"
#include "core/json.hpp"

namespace bedwave {
class H5Out;
}

namespace bedwave::compare {

// The bootstrap standard errors of the numeric leaves of `full`, from the same trees computed
// on the B replicas, each multiplied by `scale` (sqrt of the variance correction). The result
// has the shape of `full`: objects keep their keys, arrays their length (elementwise), and
// each number becomes its sem. A leaf that is missing, not a number or NaN in `full` or in any
// replica gives null, and so does every leaf under an object whose "converged" is false in
// `full` or in any replica (a failed fit). Strings and booleans are left out, and so are
// objects left with nothing. Fewer than 2 replicas: every sem is null.
json::Value replica_sem_tree(const json::Value& full, const std::vector<json::Value>& replicas,
                             double scale = 1.0);

// The tree `values` with every number x replaced by {"value": x, "sem": s}, s the number at the
// same place in `sem` (a replica_sem_tree), null where `sem` has none or is null. Objects and
// arrays keep their shape; strings, booleans and nulls are copied.
json::Value value_sem_tree(const json::Value& values, const json::Value* sem);

// The variance correction the bootstrap sems are scaled by: c as the dem stage stored it, 1
// when it is NaN or below 1 (files without the attribute).
double effective_variance_correction(double c);

// Per point of a full-analysis array (profile points `index`), the bootstrap sem over the
// replicas' arrays matched by profile index; NaN where any replica lacks the point.
std::vector<double> replica_sem_points(const std::vector<std::size_t>& index,
                                       const std::vector<std::vector<std::size_t>>& rep_index,
                                       const std::vector<const std::vector<double>*>& rep_value,
                                       double scale);

struct CompareErrors {
    std::size_t blocks = 0;  // B (0: no replicas, no errors)
    double variance_correction = 1.0;
    std::size_t failed_replicas = 0;      // analyse() threw: every sem is then null
    std::vector<CompareResult> replicas;  // analyse() of each replica (failed ones default)
    std::vector<bool> replica_ok;
    json::Value sem;  // replica_sem_tree of compare_summary()
    double wall_s = 0.0;
};

// Runs analyse() on every replica with `options` and builds the sem tree of `full_summary`
// (= compare_summary(full)). variance_correction NaN or < 1 is taken as 1.
CompareErrors compare_errors(const json::Value& full_summary,
                             const std::vector<DemProfiles>& replicas,
                             const CompareOptions& options, double variance_correction);

// /compare/<branch>/<name>_sem beside every array of branch_arrays(), and for the fits
// .../fits/<q>/params_sem and /compare/phi_max_fits/<scope>/<model>/{params_sem, phi_max_sem};
// attributes bootstrap_blocks, variance_correction on /compare. Nothing without replicas.
void write_compare_sem(H5Out& out, const CompareResult& full, const CompareErrors& errors);

// summary.json "compare.errors": method, blocks, variance_correction, failed_replicas, wall_s.
json::Value compare_errors_json(const CompareErrors& errors);

}  // namespace bedwave::compare
