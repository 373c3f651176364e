// Pseudo-arclength continuation of travelling waves in the wavelength lambda = L (SPEC 4; the
// amplitude-vs-wavelength branches of Glasser et al. 1996 and the paper's Fig. amps).
//
// Unknowns y = [u, j, c, L] on a fixed grid of N cells (z = L xi: the grid stretches with L).
// The wave equations F(y) = 0 (travelling_wave.hpp: n + 2 rows) are closed by the arclength
// row  (D^2 t) . (y - y_pred) = 0, with t the unit tangent of the branch in the scaled metric
// |dy|_D^2 = dL^2 + dj^2 + dc^2 + (W^2/N) |du|^2 and y_pred = y_k + ds t (Keller). The
// tangent is the null vector of dF/dy, from the bordered system [dF/dy; (D^2 t_prev)^T] t =
// [0; 1], so folds in L are passed (L is an unknown, not the parameter).
//
// Branch switching at the Hopf point (k_c, lambda_c, critical eigenvector w): at the
// bifurcation the wave branch is tangent to (u, j, c, L) = (Re(w e^{i k z}), 0, 0, 0), so the
// first corrector fixes the projection of u - u0 on that direction (the first Fourier cosine
// amplitude of phi = initial_amplitude) and solves for L, j and c. This picks the bifurcating
// branch on whichever side it lies (supercritical: lambda > lambda_c where the uniform state
// is unstable; subcritical: lambda < lambda_c) without guessing the side, and is never
// attracted by the uniform solution. Then predictor-corrector with adaptive ds.
//
// Stability of each wave (compute_stability): the spectrum of the wave in its own periodic box
// (wave_spectrum in travelling_wave.hpp; box-fitting perturbations only, NOT the full
// Floquet-Bloch spectrum; "undecided" when the growth rate is below the linearisation error).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "continuum/stability.hpp"
#include "continuum/travelling_wave.hpp"

namespace bedwave {
struct Scene;
}

namespace bedwave::continuum {

struct ContinuationOptions {
    double lambda_min = 4.5, lambda_max = 60.0;  // continuation.lambda_min/max
    int max_points = 30;                         // continuation.max_points
    double step = 0.5;                           // continuation.step: initial ds
    double step_min_factor = 1e-3;               // give up when ds < step * this
    double step_max_factor = 8.0;                // ds never exceeds step * this
    double initial_amplitude = 0.01;  // Hopf start: phi cosine amplitude of the first wave
    double amplitude_weight = 20.0;   // W of the arclength metric (see above)
    int corrector_iterations = 12;    // Newton iterations per corrector before ds is halved
    // Hopf search range (stability.k_min/k_max/points).
    double k_min = 0.01, k_max = 3.0;
    int k_points = 200;
    bool keep_profiles = true;      // store every wave (profiles) in Branch::waves
    bool compute_stability = true;  // wave_spectrum per point (dense O(n^3), n = N nvar)
    // ... but only up to this many unknowns: n = 384 (ktgm, N = 128) takes ~0.2 s per point,
    // n = 768 (N = 256) ~1.8 s. Beyond it BranchPoint::stable stays empty (Branch says so).
    int stability_max_unknowns = 400;
    TravellingWaveOptions newton;
    // continuation.* and stability.* of a scene.
    static ContinuationOptions from_scene(const Scene& scene);
};

struct BranchPoint {
    double lambda = 0.0, amplitude = 0.0, speed = 0.0, phi_plateau = 0.0, phi_min = 0.0, j = 0.0;
    double arclength = 0.0;  // s along the branch (scaled metric), increasing
    double step = 0.0;       // ds that produced this point
    int newton_iterations = 0;
    double residual = 0.0;
    std::optional<bool> stable;  // in its periodic box; empty = undecided or not computed
    double growth = 0.0;         // max Re s of the wave's box spectrum (when computed)
    double growth_uncertainty = 0.0;
};

struct Branch {
    std::vector<BranchPoint> points;    // converged waves only, in arclength order
    std::vector<TravellingWave> waves;  // same order, when keep_profiles
    // Hopf point the branch starts from (continue_from_hopf); empty otherwise.
    std::optional<double> k_critical, lambda_critical;
    double linear_phase_speed = 0.0;
    std::string stability_message;  // from analyse_stability
    std::string stop_reason;
    std::string stability_note;  // how (or why not) the waves' stability was computed
    int corrector_failures = 0;  // ds halvings
    double wall_s = 0.0;
};

// Find the Hopf point (analyse_stability on [k_min, k_max]) and continue the bifurcating
// branch. Without a Hopf point the branch is empty and stop_reason says why (e.g. "linearly
// stable for all k ...": look for subcritical waves by time integration and use
// continue_from_wave).
Branch continue_from_hopf(const TfmParams& params, int cells, const ContinuationOptions& opt);

// Continue from a converged (or nearly converged) wave, e.g. one found by time integration.
// direction +1 starts towards larger lambda, -1 towards smaller.
Branch continue_from_wave(const TravellingWave& start, int direction,
                          const ContinuationOptions& opt);

}  // namespace bedwave::continuum
