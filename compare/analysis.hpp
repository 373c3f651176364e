// The comparison analysis of SPEC 5 in one call: branch split, KTGM at the DEM's local state
// for each g0 model, measured viscosities, discrepancy metrics, and the fits. The "compare"
// stage (app/) reads the profiles, calls analyse(), writes /compare/... with write_compare()
// and puts compare_summary() into summary.json.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "compare/branches.hpp"
#include "compare/estimators.hpp"
#include "compare/fits.hpp"
#include "compare/interpolation.hpp"
#include "compare/ktgm_eval.hpp"
#include "compare/metrics.hpp"
#include "compare/profiles.hpp"
#include "core/json.hpp"

namespace bedwave {
class H5Out;
struct Scene;
}  // namespace bedwave

namespace bedwave::compare {

// Viscosity estimates (mu = stress / (du_z/dz)) are summarised (medians in summary.json) and
// drawn only where |du_z/dz|/sqrt(T) >= this: below it the division amplifies the noise of the
// stress without bound (plateau, branch ends).
inline constexpr double kMinRateForViscosity = 0.1;

// v with NaN where |rate| < kMinRateForViscosity (or rate is not finite); v unchanged when the
// sizes differ. rate = (du_z/dz)/sqrt(T) at the same points.
std::vector<double> mask_ill_conditioned(std::vector<double> v, const std::vector<double>& rate);

struct CompareOptions {
    double restitution = 0.9;  // e of the DEM (particles.restitution)
    std::vector<std::string> g0_models = {"carnahan-starling", "bagnold", "lun-savage", "ma-ahmadi",
                                          "torquato"};
    std::optional<double> phi_max;  // for every diverging g0; nullopt -> each model's default
    bool fits = true;
    double rate_threshold = 0.02;  // |du_z/dz| < threshold sqrt(T): neither branch, no estimate
    InterpKind interp = InterpKind::Linear;
};

// e = particles.restitution, g0 list and fits from [compare]; phi_max left to the models.
CompareOptions options_from_scene(const Scene& scene);
// The same from the effective scene stored in results.h5 (attribute "scene" on "/"); defaults
// when the file has none. Throws InputError if the stored scene does not parse.
CompareOptions options_from_results(const std::string& results_h5);

// One g0 model on one branch.
struct ModelComparison {
    KtgmPrediction ktgm;
    std::vector<double> rel_pressure, rel_mu_s, rel_mu_b, rel_mu_b2;  // per point
    ErrorStats pressure, mu_s, mu_b, mu_b2;  // mu_b*: compaction only (count 0 on dilation)
    // The T relation: KTGM's EOS read for T, T_eos = Tr(sigma)/3 / (phi (1 + 2 (1+e) phi g0)),
    // the temperature KTGM needs for the measured pressure, against the measured T; and g0 of
    // the model against the measured g at contact.
    std::vector<double> T_eos, rel_T, rel_g0;
    ErrorStats T_relation, g_contact;
    // KTGM's own mu_b/mu_s at the branch points (T cancels: a function of phi alone).
    std::vector<double> mu_b_over_mu_s;
    // Model (a) fits Q_DEM = Q_KTGM (1 + a|r| + b r^2); mu_b on the compaction branch only.
    std::optional<FitResult> fit_pressure, fit_mu_s, fit_mu_b;
};

struct BranchComparison {
    Branch data;
    ShearEstimate shear;
    std::optional<BulkEstimate> bulk;     // compaction
    std::optional<RatioStats> ratios;     // compaction / dilation at equal phi (compaction)
    std::vector<ModelComparison> models;  // in CompareOptions::g0_models order
    double mean_rate = 0.0;               // mean (du_z/dz)/sqrt(T)
    // Compaction: the measured mu_b/mu_s per point ([compute] and [compute2] over [mu_s]),
    // NaN where either estimate is ill-conditioned (|rate| < kMinRateForViscosity).
    std::vector<double> mu_b_over_mu_s, mu_b2_over_mu_s;
};

// The branch-level mu_b/mu_s of the summary (issue 14): the ratio of the medians of
// mu_b/sqrt(T) and mu_s/sqrt(T) over the compaction points where both DEM estimates are
// conditioned and finite (and, for KTGM, the model is valid), for the DEM and for each model;
// the DEM's over KTGM's is the factor by which the measured ratio exceeds KTGM's own.
struct ViscosityRatio {
    double dem = 0.0, dem2 = 0.0;  // [compute], [compute2]; NaN without points
    std::size_t points = 0;
    std::vector<double> ktgm;  // per model, in CompareOptions::g0_models order
};
ViscosityRatio viscosity_ratio(const BranchComparison& compaction);

struct CompareResult {
    CompareOptions options;
    bool labels_recomputed = false;
    BranchComparison compaction, dilation;
    // Model (b): effective phi_max of each diverging g0, on the dilation branch and on all
    // labelled points (compaction + dilation).
    std::vector<PhiMaxFit> phi_max_dilation, phi_max_all;
};

// The per-point arrays of a branch as written under /compare/<branch>/<name> (with <name>_std
// when `std` is set; ktgm/<g0 model>/... for each model). One table for the writer of the
// values and the writer of their standard errors (compare/replica_errors.hpp).
struct BranchArray {
    std::string name;
    const std::vector<double>* value = nullptr;
    const std::vector<double>* std = nullptr;  // snapshot-spread propagation, or none
};
std::vector<BranchArray> branch_arrays(const BranchComparison& b);

// Throws InputError for inconsistent profiles, closures::DomainError for an unknown g0 name.
CompareResult analyse(const DemProfiles& profiles, const CompareOptions& options);

// /compare/{compaction,dilation}/..., /compare/phi_max_fits/{dilation,all}/<model>.
void write_compare(H5Out& out, const CompareResult& result);

// {"branches": {"compaction": {...}, "dilation": {...}}, "phi_max_fits": {...}, ...}.
json::Value compare_summary(const CompareResult& result);

}  // namespace bedwave::compare
