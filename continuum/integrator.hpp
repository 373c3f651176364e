// One interface for the time integrators of the semi-discrete two-fluid model
// (discretisation.hpp): du/dt = R(u, j), 0 = g(u, j). Each backend lives in its own file
// (ida_integrator.cpp, petsc_integrator.cpp); make_integrator() is the registry.
//
// How to add an integrator: derive from TimeIntegrator in a new file, add a row to
// kIntegratorTable (tfm_run.cpp) and its name to kIntegrators (core/scene_schema.cpp). The
// kit it builds on: run_output_schedule() below (snapshots, stop, completion), the coloured
// finite-difference dR/du of continuum/fd_jacobian.hpp, and continuum/newton.hpp for a
// nonlinear solve of its own.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "continuum/discretisation.hpp"

namespace bedwave::continuum {

struct IntegratorOptions {
    double rtol = 1e-6;
    double atol = 1e-9;
    double t_end = 100.0;
    double output_interval = 5.0;      // snapshots at 0, dt_out, 2 dt_out, ..., t_end
    double frame_speed = 0.0;          // c of the moving frame (0: lab frame)
    long max_steps = 1000000;          // total internal steps before giving up
    double max_step = 0.0;             // largest internal step (0: integrator's choice)
    std::string petsc_scheme = "bdf";  // "bdf" | "arkimex" (PETSc only)
};

// Counters every backend reports (SPEC 4).
struct SolverStats {
    long steps = 0;
    long rejected_steps = 0;  // local error test failures
    long nonlinear_iterations = 0;
    long nonlinear_failures = 0;  // nonlinear convergence failures (step retried smaller)
    long linear_iterations = 0;   // Krylov iterations (0 for direct solvers)
    long jacobian_evaluations = 0;
    long rhs_evaluations = 0;  // residual evaluations, including finite differences
    double wall_s = 0.0;
};

struct Snapshot {
    double t = 0.0;
    double j = 0.0;
    long steps = 0;         // integrator steps taken up to this snapshot (for step budgets)
    std::vector<double> u;  // FiniteVolume1D layout, full grid (gathered under MPI)
};

struct IntegrationResult {
    std::vector<Snapshot> snapshots;  // the ones reached, also after a failure
    SolverStats stats;
    bool completed = false;
    double t_reached = 0.0;
    std::string failure;  // cause when !completed ("" otherwise)
};

// Called after each snapshot is stored (e.g. progress reporting). Return false to stop.
using SnapshotCallback = std::function<bool(const Snapshot&)>;

// The output schedule and its bookkeeping, written once for every backend: store(0), then for
// k = 1 .. ceil(t_end / output_interval) advance to tout = min(t_end, k output_interval) and
// store(t) there, until an advance fails (its failure text ends the run) or store returns
// false. Sets res.t_reached, res.failure and res.completed (a run stopped by store is not
// completed: "stopped by the snapshot callback").
struct Advance {
    double t = 0.0;       // time reached
    std::string failure;  // "" when tout was reached
};
void run_output_schedule(const IntegratorOptions& opt, IntegrationResult& res,
                         const std::function<bool(double t)>& store,
                         const std::function<Advance(double tout)>& advance);

class TimeIntegrator {
  public:
    virtual ~TimeIntegrator() = default;
    virtual std::string name() const = 0;
    // Integrate from u0 at t = 0 (j is made consistent with u0 first). Never throws for a
    // failed integration: the result holds the snapshots so far, the time reached and the
    // cause. Throws InputError for bad options.
    virtual IntegrationResult integrate(const FiniteVolume1D& fv, const std::vector<double>& u0,
                                        const IntegratorOptions& opt,
                                        const SnapshotCallback& on_snapshot = {}) = 0;
};

// Registry: "ida" | "petsc". Throws InputError (key tfm.integrator) for another name.
std::unique_ptr<TimeIntegrator> make_integrator(const std::string& name);
// The names make_integrator() builds, in table order.
std::vector<std::string> integrator_names();

}  // namespace bedwave::continuum
