// Work-precision study of the two-fluid solvers (SPEC 9): error against run time over grid
// sizes and tolerances, for each integrator, against one fine reference run.
//
// Every run integrates the same initial state (given as a function of the grid) to t_end.
// Errors of a run with N cells against the reference (N_ref cells, tolerance rtol_ref):
//  - profile: L1 norm (1/L) Int |phi - phi_ref| dz after phase alignment: the reference is
//    shifted so that the phases of the dominant Fourier mode agree (a travelling wave's
//    position error is reported by the speed, its shape error by the L1 norm), then averaged
//    over each coarse cell (8-point midpoint rule on the periodic linear interpolant of the
//    fine cells: second order, below the errors of interest for N_ref >= 4 N);
//  - speed: |c - c_ref| with c from analyse_wave (tfm_run.hpp) over the last snapshots.
// Observed order between successive grids at the same integrator and tolerance:
// p = ln(e_N / e_2N) / ln 2 (grids are expected to double).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "continuum/discretisation.hpp"
#include "continuum/integrator.hpp"

namespace bedwave::continuum {

struct ConvergenceOptions {
    std::vector<int> cells = {32, 64, 128};
    std::vector<double> rtols = {1e-4, 1e-6, 1e-8};
    std::vector<std::string> integrators = {"ida", "petsc"};
    int reference_cells = 512;
    double reference_rtol = 1e-10;
    std::string reference_integrator = "ida";
    double atol_over_rtol = 1e-3;  // atol = rtol * this
    double t_end = 10.0;
    double output_interval = 0.5;
    double frame_speed = 0.0;
    std::string petsc_scheme = "bdf";
};

struct ConvergenceRow {
    std::string integrator;
    int cells = 0;
    double rtol = 0.0;
    bool completed = false;
    std::string failure;
    double wall_s = 0.0;
    SolverStats stats;
    double l1_error = 0.0;  // phase-aligned profile error
    double speed = 0.0;
    double speed_error = 0.0;
    double observed_order = 0.0;  // vs the next coarser grid (0 for the coarsest)
};

struct ConvergenceTable {
    int reference_cells = 0;
    double reference_rtol = 0.0;
    double reference_speed = 0.0;
    double reference_wall_s = 0.0;
    std::vector<ConvergenceRow> rows;
    // Plain-text table (one row per run) for logs and reports.
    std::string format() const;
};

using InitialState = std::function<std::vector<double>(const FiniteVolume1D&)>;

// Runs the reference then every (integrator, rtol, cells) combination. Failed runs are rows
// with completed = false (and no errors), not exceptions.
ConvergenceTable convergence_study(const TfmParams& params, const InitialState& initial,
                                   const ConvergenceOptions& opt);

// Phase-aligned L1 difference of a coarse profile against a fine one (both cell averages on
// uniform periodic grids of the same length, the sizes may differ); exposed for tests. The
// shift comes from the phase of the reference's dominant Fourier mode and the reference is
// averaged over each coarse cell (8 sub-points): an error estimate for smooth, resolved
// waves on different grids. compare::aligned_l1_distance (closed_loop.hpp) is the other one,
// on purpose: same grid, shift searched in dz/8 steps, for DEM profiles whose dominant mode's
// phase is noisy.
double aligned_l1_error(const std::vector<double>& phi, const std::vector<double>& phi_ref,
                        double length);

}  // namespace bedwave::continuum
