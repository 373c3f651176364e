// The verdict of a run (issue 14): what the report opens with. From summary.json alone (and,
// for KTGM's linear stability, the effective scene), so that the numbers of the headline are
// the numbers of summary.json, rounded to their standard errors:
//   - the DEM wave (dem.estimates: speed, amplitude, plateau, each ± its standard error);
//   - KTGM's linear stability of the uniform state at the run's phi_avg, St and e, for every
//     g0 model of the comparison: stable or unstable at the box length L, and lambda_c;
//   - per branch and quantity, how far KTGM is from the DEM: the median |relative error|
//     (compare.branches.<b>.g0_models.<m>.<q>) ± its standard error (compare.sem), for the
//     best and the worst g0 model;
//   - the claims of the paper (SPEC 8) the run touches, each with its number and verdict.
#pragma once

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "core/json.hpp"

namespace bedwave {
struct Scene;
}

namespace bedwave::report {

// A number of summary.json with its standard error; NaN where absent.
struct Measured {
    double value = std::numeric_limits<double>::quiet_NaN();
    double sem = std::numeric_limits<double>::quiet_NaN();
    // sem is dem.estimates' sem_scaled, larger than the plain sem: the run's realizations
    // disagree beyond their errors (dem.realization_consistency), and the error is grown to
    // their spread.
    bool scaled = false;
    bool known() const { return value == value; }
    // |value - ref| > 2 sem: resolved from ref (false without a finite sem).
    bool differs_from(double ref) const;
    // value - 2 sem > ref, value + 2 sem < ref: resolved above / below ref (false without a
    // finite sem).
    bool above(double ref) const;
    bool below(double ref) const;
};

// summary.json at `path` (dotted): an object {value, sem} there (dem.estimates.<name>, the
// stress analyses compare.burnett, compare.normal_stresses, compare.tensile) gives both, the
// sem being sem_scaled where that is given and larger (Measured::scaled); any
// other "compare.<path>" gives the value and its sem at compare.sem.<path>; anything else the
// value alone.
Measured measured(const json::Value& summary, const std::string& path);

enum class Verdict { holds, fails, undetermined };
std::string verdict_text(Verdict v);  // "holds", "does not hold", "not resolved"

struct Claim {
    std::string claim;   // the paper's statement (SPEC 8)
    std::string number;  // the evidence of this run, rounded to its error
    std::string rule;    // when the claim counts as holding
    Verdict verdict = Verdict::undetermined;
};

// The claims of SPEC 8 that the summary touches, in SPEC order; a claim whose numbers the
// summary lacks is left out. "Resolved" means beyond two standard errors.
std::vector<Claim> evaluate_claims(const json::Value& summary);

// KTGM's linear stability of the uniform state (continuum::analyse_stability, model ktgm, the
// scene's phi_avg, St, e, gas production and [stability] range) for one g0 model at its
// registry phi_max.
struct StabilityRow {
    std::string g0;
    double phi_max = 0.0;
    bool computed = false;  // false: the uniform state is outside the closures (message)
    bool stable_all_k = false;
    std::optional<double> lambda_critical;
    double growth_at_L = std::numeric_limits<double>::quiet_NaN();  // max Re s at k = 2 pi/L
    bool unstable_at_L() const { return growth_at_L > 0.0; }
    std::string message;
};
struct StabilityVerdict {
    double L = 0.0, phi_avg = 0.0, stokes = 0.0, restitution = 0.0;
    bool gas_production = true;
    std::vector<StabilityRow> rows;
};
StabilityVerdict ktgm_stability(const Scene& scene, const std::vector<std::string>& g0_models);

// Per branch and quantity: the best and the worst g0 model by median |relative error|.
struct KtgmDistance {
    std::string branch, quantity, key;  // key: the member of g0_models.<m> (pressure, ...)
    std::string best, worst;            // g0 model names
    Measured best_error, worst_error;   // median |rel err| ± sem
    double best_signed = 0.0, worst_signed = 0.0;  // mean rel err: > 0 KTGM above the DEM
};
std::vector<KtgmDistance> ktgm_distance(const json::Value& summary);

// The g0 models of the comparison, in summary order.
std::vector<std::string> compared_g0_models(const json::Value& summary);

// The numbers on which the realizations disagree beyond their standard errors
// (dem.realization_consistency, p < stats::kConsistencyP), each with its chi2, dof and Birge
// ratio: "speed (chi2 12.9, 1 dof, Birge ratio 3.6)"; "" when they agree or nothing was tested.
// `dem` is summary.json's "dem" object.
std::string inconsistent_realizations(const json::Value& dem);

// A wave pattern that did not travel (dem.wave.travelling = false with a wave present,
// dem/wave.hpp wave_travel): "it moved 0.0020 ± 0.0007 of a wavelength in 1300 time units
// (speed 0.0000046 ± 0.0000016), box T 8.7e-9 ± 3.6e-9"; "" when it travelled, when there is no
// wave, or for a summary written before the key existed. `dem` is summary.json's "dem" object.
std::string standing_pattern(const json::Value& dem);

}  // namespace bedwave::report
