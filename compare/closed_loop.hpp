// The closed loop of SPEC 5 / issue 6: run the two-fluid model (continuum/) with the closures
// the comparison measured and fitted, at the DEM scene's phi_avg, St, e and wavelength, and
// compare its outcome with the DEM wave. No existing tool closes this loop.
//
// Closure sets (one two-fluid run pair each):
//  (a) "ktgm_<g0>":    plain KTGM for each g0 model of compare.g0_models (its registry phi_max);
//  (b) "phi_max_<g0>": KTGM with the fitted effective phi_max of each diverging g0 form
//                      (CompareResult::phi_max_all, compaction + dilation points);
//  (c) "rate_<g0>":    KTGM with the fitted rate-dependent corrections (compare/fits.hpp)
//                      Q = Q_KTGM (1 + a|r| + b r^2), r = (du_z/dz)/sqrt(T), for p_s, mu_s and
//                      mu_b, the compaction fit where d_z v < 0 and the dilation fit where
//                      d_z v > 0 (continuum::ClosureCorrection, |r| smoothed: model.hpp). mu_b
//                      has no dilation fit (its estimate exists on the compaction branch only),
//                      so its dilation factor is 1; a fit that did not converge is left out
//                      (factor 1) and the set's note says so.
// Every set uses the ktgm model with the scene's tfm.gas_production and tfm.frictional.
//
// Runs per set, IDA, `cells` cells on one wavelength lambda (= summary dem.wave.wavelength =
// L_z / waves_in_box, else box.size[2]), to t_end:
//  - "disturbance": phi = phi_avg (1 + perturbation cos(2 pi z / lambda)), v = 0, T = T0;
//  - "dem_profile": the DEM's averaged phi, u_z, T interpolated (periodic, linear) onto the
//    cell centres, phi rescaled to mean phi_avg, T floored at 1e-6. Velocities must be in the
//    lab frame: the DEM's folded profiles keep the lab velocity (dem/wave.hpp shifts positions
//    only), but a profile in the wave frame (u - c) is recognised by its mean solids flux
//    (lab: mean(phi u) ~ 0; wave frame: -c phi_avg) and c is added. The remaining mean solids
//    flux is removed by a uniform velocity shift (the two-fluid model conserves total
//    momentum, so a net flux would make the whole bed drift; the DEM's total momentum is zero).
//    The mixture flux j that the constraint Int q (j - v) dz = g phi_avg lambda gives for this
//    state is reported next to the DEM's superficial velocity U_s (j = U_s + mean(phi v) = U_s
//    in the zero-flux frame): the flux check.
// Outcome of a run (continuum::analyse_wave on its snapshots): wave present or decayed, speed
// (lab frame), amplitude, plateau phi, and the L1 distance (1/lambda) Int |phi_TFM - phi_DEM|
// of the final profile to the DEM profile after the best phase shift (scanned in steps of
// dz/8 on the periodic linear interpolant of the DEM profile), all next to the DEM's values.
// Linear stability of the uniform state under each set (continuum::analyse_stability on the
// scene's [stability] range): growth rate at k = 2 pi / lambda and the Hopf lambda_c if any;
// "predicts_instability" = growth > 0 at the DEM's wavelength. NOTE: a rate correction has
// F(0) = 1 and F'(0) = 0 (model.hpp), so it cannot change the uniform state's stability: the
// "rate_" sets have exactly the stability of the plain set with the same g0. Only a
// finite-amplitude run can show their effect.
//
// Cost: sets x 2 runs of `cells` cells to t_end (defaults 96 cells, t_end 300, rtol 1e-5:
// about a second per run on one core, measured on the loaded 2-core machine; 5 g0 models give
// 14 sets, ~30 s).
#pragma once

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "compare/analysis.hpp"
#include "continuum/model.hpp"
#include "continuum/tfm_run.hpp"
#include "core/json.hpp"

namespace bedwave {
class H5Out;
struct Scene;
}  // namespace bedwave

namespace bedwave::compare {

// The DEM wave the closed loop is compared with: its averaged profile and summary numbers.
struct DemWave {
    std::vector<double> z, phi, u_z, T;  // one wavelength, co-travelling coordinate
    bool present = false;
    double speed = 0.0, amplitude = 0.0, phi_plateau = 0.0, phi_min = 0.0;
    double wavelength = 0.0;            // lambda
    double superficial_velocity = 0.0;  // DEM U_s (NaN when unknown)
};

// From the profiles and summary.json's "dem" object (wave keys, superficial_velocity);
// lambda = dem.wave.wavelength, else box_length / dem.wave.waves_in_box, else box_length.
DemWave dem_wave_from(const DemProfiles& profiles, const json::Value* dem_summary,
                      double box_length);

struct ClosedLoopOptions {
    int cells = 96;
    double t_end = 300.0;
    double output_interval = 1.0;
    double rtol = 1e-5, atol = 1e-8;
    // Cost bounds per run (a stopped run is reported as not completed, with the reason).
    // Plain sets need ~10 IDA steps per output interval after the first; an ill-posed
    // rate-corrected set (ClosureSetResult::well_posed) can need 1300 (measured on the
    // quickstart: 3.9e5 steps, 157 s for one run). IDA's mxstep counts per output interval
    // (per IDASolve call): max_steps_per_output = 5000 leaves room for the start-up transient
    // from a sharp DEM profile. max_total_steps stops a run at the first snapshot past that
    // many IDA steps: a budget in work, not wall seconds, so the result does not depend on the
    // machine (it was a 30 s wall budget; 60000 steps is about that on this machine for an
    // ill-posed set, and far more than a plain set needs: ~10 per output, 3000 in all).
    long max_steps_per_output = 5000;
    long max_total_steps = 60000;
    double perturbation = 0.05;  // relative amplitude of the "disturbance" start
    double k_min = 0.01, k_max = 3.0;
    int k_points = 200;
    double eps = 0.05, floor = 0.1;  // ClosureCorrection smoothing of |r| and lower bound
    bool run_disturbance = true, run_dem_profile = true;
    bool quiet = true;     // no progress bar of each two-fluid run
    bool verbose = false;  // one line per run on stderr (set, start, outcome, wall time)
    // stability.* of the scene; cells/t_end stay the defaults above (bounded cost).
    static ClosedLoopOptions from_scene(const Scene& scene);
};

struct ClosureSet {
    std::string name;  // "ktgm_<g0>", "phi_max_<g0>", "rate_<g0>"
    std::string kind;  // "ktgm" | "phi_max" | "rate"
    std::string g0;
    double phi_max = 0.63;
    std::optional<continuum::ClosureCorrection> correction;
    std::string note;  // what was left out (non-converged fits, ...)
};

// (a), (b), (c) above. cmp may be null (plain sets only).
std::vector<ClosureSet> closure_sets(const CompareResult* cmp,
                                     const std::vector<std::string>& g0_models,
                                     const ClosedLoopOptions& opt);

struct ClosedLoopRun {
    std::string start;  // "disturbance" | "dem_profile"
    bool started = false, completed = false;
    std::string failure;  // why it did not start or stopped
    continuum::WaveSummary wave;
    double l1 = 0.0;     // phase-aligned L1 distance to the DEM phi profile (NaN: not run)
    double shift = 0.0;  // best shift of the DEM profile
    double t_reached = 0.0, wall_s = 0.0;
    long steps = 0;
    std::vector<double> phi_final;  // last snapshot (cells)
};

struct ClosureSetResult {
    ClosureSet set;
    double T0 = 0.0, j0 = 0.0;  // uniform state
    double growth_at_lambda = 0.0;
    bool stable_all_k = false;
    std::optional<double> lambda_critical;
    std::string stability_message;
    bool predicts_instability = false;  // growth_at_lambda > 0
    // Well-posedness of the stress at the uniform state (phi_avg, T0): the 1D stress
    // Sigma(v_z) = p_s F_p(r) - lambda_v(r) v_z must fall with v_z (dSigma/dv_z < 0: dissipative).
    // A pressure correction that grows with the dilation rate (a_d > 0) adds
    // p_s F_p'(r)/sqrt(T) > 0 and can make it rise: backward diffusion, grid-scale patterns.
    // Scanned on r in [-3, 3] (the DEM's |r| reaches ~2-3); the r range where dSigma/dv_z > 0
    // (NaN, NaN when none; always none for plain sets).
    bool well_posed = true;
    double ill_posed_r_min = std::numeric_limits<double>::quiet_NaN();
    double ill_posed_r_max = std::numeric_limits<double>::quiet_NaN();
    std::vector<ClosedLoopRun> runs;
};

struct FluxCheck {
    std::string dem_velocity_frame;     // "lab" | "wave (c added)"
    double dem_mean_solids_flux = 0.0;  // mean(phi u_z) as given
    double velocity_shift = 0.0;        // subtracted to make mean(phi v) = 0
    double j_constraint = 0.0;          // from the constraint for the DEM state
    double j_uniform = 0.0;             // (St/18)(1 - phi_avg)^4.65
    double dem_superficial_velocity = 0.0;
    double relative_difference = 0.0;  // (j_constraint - U_s)/U_s (NaN when U_s unknown)
};

struct ClosedLoopResult {
    DemWave dem;
    ClosedLoopOptions options;
    continuum::TfmParams base;                  // phi_avg, St, e, lambda (length) of every set
    std::vector<double> z;                      // cell centres
    std::vector<double> dem_phi, dem_v, dem_T;  // the DEM start on the grid (lab frame)
    bool dem_profile_usable = false;
    FluxCheck flux;
    std::vector<ClosureSetResult> sets;
    double wall_s = 0.0;
};

// base: phi_avg, stokes, restitution, gravity, gas_production, frictional of the DEM scene
// (its length is replaced by dem.wavelength, model forced to ktgm).
ClosedLoopResult run_closed_loop(const continuum::TfmParams& base, const DemWave& dem,
                                 const std::vector<ClosureSet>& sets, const ClosedLoopOptions& opt);

// Phase-aligned L1 distance (1/L) Sum |phi_i - ref(z_i - s)| dz minimised over s (step dz/8),
// ref the periodic linear interpolant of `ref` given on the same cell centres. Returns the
// distance; *best_shift gets s.
double aligned_l1_distance(const std::vector<double>& phi, const std::vector<double>& ref,
                           double length, double* best_shift = nullptr);

// /compare/closed_loop/... (docs/outputs.md) and summary.json "compare.closed_loop".
void write_closed_loop(H5Out& out, const ClosedLoopResult& r);
json::Value closed_loop_summary(const ClosedLoopResult& r);

}  // namespace bedwave::compare
