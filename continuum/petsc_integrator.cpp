#include "continuum/petsc_integrator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <petscdmda.h>
#include <petscts.h>

#include "continuum/fd_jacobian.hpp"
#include "core/errors.hpp"

namespace bedwave::continuum {

namespace {

// Step failures (SNES diverged, including states refused by the model's domain check) allowed
// within one output interval before the run stops with the cause: the same crawl guard as the
// IDA backend (see ida_integrator.cpp).
constexpr PetscInt kMaxSnesFailuresPerOutput = 300;

void finalize_petsc() {
    PetscBool fin = PETSC_FALSE;
    PetscFinalized(&fin);
    if (!fin) PetscFinalize();
}

void chk(PetscErrorCode ierr, const char* what) {
    if (ierr != 0) throw RunError(std::string("PETSc call failed: ") + what);
}

// Everything the TS callbacks need.
struct PetscData {
    const FiniteVolume1D* fv = nullptr;
    DM da = nullptr;
    MPI_Comm comm = MPI_COMM_NULL;
    double c = 0.0;
    int nvar = 0, ncells = 0;
    std::optional<ColouredJacobian> fd;  // dR/du on this rank's ghosted window
    TypicalStep step;                    // the increments' rule and floor
    std::vector<double> r0;
    long rhs_evals = 0, jac_evals = 0;
    std::string last_domain_error;
};

// j(u) from the owned cells and one Allreduce; bad > 0 when some rank's window (owned and
// ghost cells) is outside the model's domain. Collective.
double flux_from_window(PetscData& d, const double* ul, int xs_ghost, int xm, bool* bad) {
    const FiniteVolume1D& fv = *d.fv;
    const int sw = FiniteVolume1D::kGhost;
    double local[3] = {0.0, 0.0, 0.0};
    for (int k = 0; k < xm + 2 * sw; ++k) {
        const double* uc = ul + k * d.nvar;
        try {
            check_state(fv.params(), uc[0], d.nvar == 3 ? uc[2] / uc[0] : fv.params().T_iso,
                        ((xs_ghost + k) % d.ncells + d.ncells) % d.ncells);
        } catch (const closures::DomainError& e) {
            d.last_domain_error = e.what();
            local[2] += 1.0;
        }
    }
    if (local[2] == 0.0) fv.constraint_sums(ul + sw * d.nvar, xm, &local[0], &local[1]);
    double global[3];
    MPI_Allreduce(local, global, 3, MPI_DOUBLE, MPI_SUM, d.comm);
    *bad = global[2] > 0.0;
    const TfmParams& p = fv.params();
    return (p.gravity * p.phi_avg * p.length + global[1]) / global[0];
}

// F(t, U, U') = U' - R(U, j(U)).
PetscErrorCode ifunction(TS ts, PetscReal /*t*/, Vec U, Vec Udot, Vec F, void* ctx) {
    PetscFunctionBeginUser;
    auto& d = *static_cast<PetscData*>(ctx);
    Vec Ul;
    PetscCall(DMGetLocalVector(d.da, &Ul));
    PetscCall(DMGlobalToLocalBegin(d.da, U, INSERT_VALUES, Ul));
    PetscCall(DMGlobalToLocalEnd(d.da, U, INSERT_VALUES, Ul));
    PetscInt gxs, gxm, xs, xm;
    PetscCall(DMDAGetGhostCorners(d.da, &gxs, nullptr, nullptr, &gxm, nullptr, nullptr));
    PetscCall(DMDAGetCorners(d.da, &xs, nullptr, nullptr, &xm, nullptr, nullptr));
    const PetscScalar* ul;
    const PetscScalar* ud;
    PetscScalar* f;
    PetscCall(VecGetArrayRead(Ul, &ul));
    PetscCall(VecGetArrayRead(Udot, &ud));
    PetscCall(VecGetArray(F, &f));
    bool bad = false;
    const double j = flux_from_window(d, ul, static_cast<int>(gxs), static_cast<int>(xm), &bad);
    if (bad) {
        SNES snes;
        PetscCall(TSGetSNES(ts, &snes));
        PetscCall(SNESSetFunctionDomainError(snes));
    } else {
        try {
            d.fv->rhs_window(ul, static_cast<int>(xm), j, d.c, f, static_cast<int>(xs));
            ++d.rhs_evals;
            for (PetscInt k = 0; k < xm * d.nvar; ++k) f[k] = ud[k] - f[k];
        } catch (const closures::DomainError& e) {
            // Not reached when the window check above passed (reconstructed face states stay
            // inside their neighbours' range); kept so a closure error never escapes into C.
            d.last_domain_error = e.what();
            SNES snes;
            PetscCall(TSGetSNES(ts, &snes));
            PetscCall(SNESSetFunctionDomainError(snes));
        }
    }
    PetscCall(VecRestoreArray(F, &f));
    PetscCall(VecRestoreArrayRead(Udot, &ud));
    PetscCall(VecRestoreArrayRead(Ul, &ul));
    PetscCall(DMRestoreLocalVector(d.da, &Ul));
    PetscFunctionReturn(0);
}

// Preconditioner matrix B = shift I - dR/du with j frozen: coloured finite differences of the
// local window (the rank-one j coupling is left to the matrix-free operator).
PetscErrorCode ijacobian(TS /*ts*/, PetscReal /*t*/, Vec U, Vec /*Udot*/, PetscReal shift, Mat A,
                         Mat B, void* ctx) {
    PetscFunctionBeginUser;
    auto& d = *static_cast<PetscData*>(ctx);
    const FiniteVolume1D& fv = *d.fv;
    const int nv = d.nvar;
    Vec Ul;
    PetscCall(DMGetLocalVector(d.da, &Ul));
    PetscCall(DMGlobalToLocalBegin(d.da, U, INSERT_VALUES, Ul));
    PetscCall(DMGlobalToLocalEnd(d.da, U, INSERT_VALUES, Ul));
    PetscInt gxs, gxm, xs, xm;
    PetscCall(DMDAGetGhostCorners(d.da, &gxs, nullptr, nullptr, &gxm, nullptr, nullptr));
    PetscCall(DMDAGetCorners(d.da, &xs, nullptr, nullptr, &xm, nullptr, nullptr));
    const PetscScalar* ul;
    PetscCall(VecGetArrayRead(Ul, &ul));
    d.r0.resize(static_cast<std::size_t>(xm * nv));
    bool bad = false;
    const double j = flux_from_window(d, ul, static_cast<int>(gxs), static_cast<int>(xm), &bad);
    PetscCall(MatZeroEntries(B));
    if (!bad) {
        try {
            fv.rhs_window(ul, static_cast<int>(xm), j, d.c, d.r0.data(), static_cast<int>(xs));
            ++d.rhs_evals;
            const auto eval = [&](const double* u, double* r) {
                fv.rhs_window(u, static_cast<int>(xm), j, d.c, r, static_cast<int>(xs));
                ++d.rhs_evals;
            };
            PetscErrorCode ierr = 0;
            d.fd->forward(ul, d.r0.data(), eval, d.step, [&](int row, int col, double dRdu) {
                const PetscInt grow = xs * nv + row, gcol = col;
                PetscScalar val = -dRdu;
                if (grow == gcol) val += shift;
                if (ierr == 0) ierr = MatSetValues(B, 1, &grow, 1, &gcol, &val, ADD_VALUES);
            });
            PetscCall(ierr);
        } catch (const closures::DomainError& e) {
            d.last_domain_error = e.what();
            bad = true;
        }
    }
    if (bad) {
        // Fall back to the identity part so that the step can be retried smaller.
        for (PetscInt i = 0; i < xm * nv; ++i) {
            const PetscInt row = xs * nv + i;
            PetscCall(MatSetValue(B, row, row, shift, ADD_VALUES));
        }
    }
    PetscCall(VecRestoreArrayRead(Ul, &ul));
    PetscCall(DMRestoreLocalVector(d.da, &Ul));
    PetscCall(MatAssemblyBegin(B, MAT_FINAL_ASSEMBLY));
    PetscCall(MatAssemblyEnd(B, MAT_FINAL_ASSEMBLY));
    if (A != B) {
        PetscCall(MatAssemblyBegin(A, MAT_FINAL_ASSEMBLY));
        PetscCall(MatAssemblyEnd(A, MAT_FINAL_ASSEMBLY));
    }
    ++d.jac_evals;
    PetscFunctionReturn(0);
}

// RAII for the PETSc objects of one integration.
struct PetscHandles {
    DM da = nullptr;
    Vec X = nullptr, Xall = nullptr;
    Mat B = nullptr;
    TS ts = nullptr;
    VecScatter scatter = nullptr;
    ~PetscHandles() {
        if (scatter) VecScatterDestroy(&scatter);
        if (ts) TSDestroy(&ts);
        if (B) MatDestroy(&B);
        if (Xall) VecDestroy(&Xall);
        if (X) VecDestroy(&X);
        if (da) DMDestroy(&da);
    }
};

}  // namespace

void petsc_ensure_initialized() {
    PetscBool init = PETSC_FALSE;
    PetscInitialized(&init);
    if (init) return;
    PetscBool fin = PETSC_FALSE;
    PetscFinalized(&fin);
    if (fin) throw RunError("PETSc was finalized already and cannot be initialised again");
    chk(PetscInitializeNoArguments(), "PetscInitializeNoArguments");
    std::atexit(finalize_petsc);
}

void petsc_use_comm_self() {
    PetscBool init = PETSC_FALSE;
    PetscInitialized(&init);
    if (init) throw RunError("petsc_use_comm_self: PETSc is initialised already");
    PETSC_COMM_WORLD = MPI_COMM_SELF;
}

int petsc_world_rank() {
    petsc_ensure_initialized();
    int r = 0;
    MPI_Comm_rank(PETSC_COMM_WORLD, &r);
    return r;
}

int petsc_world_size() {
    petsc_ensure_initialized();
    int s = 1;
    MPI_Comm_size(PETSC_COMM_WORLD, &s);
    return s;
}

IntegrationResult PetscIntegrator::integrate(const FiniteVolume1D& fv,
                                             const std::vector<double>& u0,
                                             const IntegratorOptions& opt,
                                             const SnapshotCallback& on_snapshot) {
    const auto t_start = std::chrono::steady_clock::now();
    petsc_ensure_initialized();
    const int n = fv.size(), nv = fv.nvar(), N = fv.cells();
    if (static_cast<int>(u0.size()) != n) throw InputError("u0 size does not match the grid");
    if (!(opt.rtol > 0.0)) throw InputError("tfm.rtol", std::to_string(opt.rtol), "> 0");
    if (!(opt.atol > 0.0)) throw InputError("tfm.atol", std::to_string(opt.atol), "> 0");
    if (!(opt.output_interval > 0.0)) {
        throw InputError("tfm.output_interval", std::to_string(opt.output_interval), "> 0");
    }
    if (opt.petsc_scheme != "bdf" && opt.petsc_scheme != "arkimex") {
        throw InputError("tfm.petsc_scheme", opt.petsc_scheme, "\"bdf\" | \"arkimex\"");
    }
    PetscData d;
    d.fv = &fv;
    d.comm = comm_ == PetscComm::World ? PETSC_COMM_WORLD : PETSC_COMM_SELF;
    d.c = opt.frame_speed;
    d.nvar = nv;
    d.ncells = N;
    d.step.typ = fv.typical_magnitudes(u0.data());
    int size = 1;
    MPI_Comm_size(d.comm, &size);
    if (N < size * FiniteVolume1D::kGhost) {
        throw InputError("tfm.cells", std::to_string(N),
                         ">= " + std::to_string(FiniteVolume1D::kGhost) + " per MPI rank");
    }

    IntegrationResult res;
    PetscHandles h;
    chk(DMDACreate1d(d.comm, DM_BOUNDARY_PERIODIC, N, nv, FiniteVolume1D::kGhost, nullptr, &h.da),
        "DMDACreate1d");
    chk(DMSetUp(h.da), "DMSetUp");
    d.da = h.da;
    chk(DMCreateGlobalVector(h.da, &h.X), "DMCreateGlobalVector");
    PetscInt xs, xm;
    chk(DMDAGetCorners(h.da, &xs, nullptr, nullptr, &xm, nullptr, nullptr), "DMDAGetCorners");
    {
        PetscScalar* x;
        chk(VecGetArray(h.X, &x), "VecGetArray");
        std::copy(u0.begin() + xs * nv, u0.begin() + (xs + xm) * nv, x);
        chk(VecRestoreArray(h.X, &x), "VecRestoreArray");
    }
    {
        PetscInt gxs, gxm;
        chk(DMDAGetGhostCorners(h.da, &gxs, nullptr, nullptr, &gxm, nullptr, nullptr),
            "DMDAGetGhostCorners");
        d.fd.emplace(ColouredJacobian::window(fv, static_cast<int>(gxs), static_cast<int>(xm)));
    }
    chk(VecScatterCreateToAll(h.X, &h.scatter, &h.Xall), "VecScatterCreateToAll");
    chk(DMCreateMatrix(h.da, &h.B), "DMCreateMatrix");

    chk(TSCreate(d.comm, &h.ts), "TSCreate");
    chk(TSSetDM(h.ts, h.da), "TSSetDM");
    chk(TSSetProblemType(h.ts, TS_NONLINEAR), "TSSetProblemType");
    if (opt.petsc_scheme == "bdf") {
        chk(TSSetType(h.ts, TSBDF), "TSSetType");
        chk(TSBDFSetOrder(h.ts, 2), "TSBDFSetOrder");  // A-stable; robust next to the limiter
    } else {
        chk(TSSetType(h.ts, TSARKIMEX), "TSSetType");
        chk(TSARKIMEXSetFullyImplicit(h.ts, PETSC_TRUE), "TSARKIMEXSetFullyImplicit");
    }
    chk(TSSetIFunction(h.ts, nullptr, ifunction, &d), "TSSetIFunction");
    chk(TSSetIJacobian(h.ts, h.B, h.B, ijacobian, &d), "TSSetIJacobian");
    chk(TSSetTolerances(h.ts, opt.atol, nullptr, opt.rtol, nullptr), "TSSetTolerances");
    chk(TSSetTime(h.ts, 0.0), "TSSetTime");
    chk(TSSetTimeStep(h.ts, std::min(1e-3, opt.output_interval)), "TSSetTimeStep");
    chk(TSSetMaxSteps(h.ts, static_cast<PetscInt>(opt.max_steps)), "TSSetMaxSteps");
    chk(TSSetExactFinalTime(h.ts, TS_EXACTFINALTIME_MATCHSTEP), "TSSetExactFinalTime");
    chk(TSSetMaxSNESFailures(h.ts, kMaxSnesFailuresPerOutput), "TSSetMaxSNESFailures");
    chk(TSSetErrorIfStepFails(h.ts, PETSC_FALSE), "TSSetErrorIfStepFails");
    if (opt.max_step > 0.0) {
        TSAdapt adapt;
        chk(TSGetAdapt(h.ts, &adapt), "TSGetAdapt");
        chk(TSAdaptSetStepLimits(adapt, 0.0, opt.max_step), "TSAdaptSetStepLimits");
    }
    SNES snes;
    chk(TSGetSNES(h.ts, &snes), "TSGetSNES");
    // -snes_mf_operator: the true Jacobian (with the j coupling) applied matrix-free, B as the
    // preconditioner.
    chk(SNESSetUseMatrixFree(snes, PETSC_TRUE, PETSC_FALSE), "SNESSetUseMatrixFree");
    // The operator is exact, so a stale preconditioner only costs Krylov iterations: rebuild
    // B every 10 Newton iterations, across time steps (measured: 2.5x less wall time than
    // a new B per iteration on the 80-cell Hopf case, same steps).
    chk(SNESSetLagJacobian(snes, 10), "SNESSetLagJacobian");
    chk(SNESSetLagJacobianPersists(snes, PETSC_TRUE), "SNESSetLagJacobianPersists");
    KSP ksp;
    chk(SNESGetKSP(snes, &ksp), "SNESGetKSP");
    chk(KSPSetTolerances(ksp, 1e-6, 1e-14, PETSC_DEFAULT, 200), "KSPSetTolerances");
    chk(TSSetFromOptions(h.ts), "TSSetFromOptions");  // PETSC_OPTIONS may refine the above

    auto store = [&](double t) -> bool {
        chk(VecScatterBegin(h.scatter, h.X, h.Xall, INSERT_VALUES, SCATTER_FORWARD), "scatter");
        chk(VecScatterEnd(h.scatter, h.X, h.Xall, INSERT_VALUES, SCATTER_FORWARD), "scatter");
        const PetscScalar* xa;
        chk(VecGetArrayRead(h.Xall, &xa), "VecGetArrayRead");
        Snapshot s;
        s.t = t;
        s.u.assign(xa, xa + n);
        chk(VecRestoreArrayRead(h.Xall, &xa), "VecRestoreArrayRead");
        s.j = fv.solve_j(s.u.data());
        res.snapshots.push_back(std::move(s));
        return !on_snapshot || on_snapshot(res.snapshots.back());
    };
    run_output_schedule(opt, res, store, [&](double tout) {
        chk(TSSetMaxTime(h.ts, tout), "TSSetMaxTime");
        // The TS counters run over the whole integration (TSSolve resets them only at step
        // 0), so the failure budget is renewed per output interval by raising the limit.
        PetscInt nfail = 0;
        chk(TSGetSNESFailures(h.ts, &nfail), "TSGetSNESFailures");
        chk(TSSetMaxSNESFailures(h.ts, nfail + kMaxSnesFailuresPerOutput), "TSSetMaxSNESFailures");
        chk(TSSolve(h.ts, h.X), "TSSolve");
        TSConvergedReason reason;
        chk(TSGetConvergedReason(h.ts, &reason), "TSGetConvergedReason");
        PetscReal t;
        chk(TSGetTime(h.ts, &t), "TSGetTime");
        if (reason >= 0 && t >= tout * (1.0 - 1e-12)) return Advance{t, ""};
        std::string why = std::string("PETSc TS stopped at t = ") + std::to_string(t) + ": " +
                          (reason < 0 ? TSConvergedReasons[reason] : "maximum steps reached");
        if (!d.last_domain_error.empty()) why += "; last refused state: " + d.last_domain_error;
        return Advance{t, why};
    });

    // Cumulative over all TSSolve calls (see above).
    PetscInt v = 0;
    TSGetStepNumber(h.ts, &v);
    res.stats.steps = v;
    TSGetStepRejections(h.ts, &v);
    res.stats.rejected_steps = v;
    TSGetSNESIterations(h.ts, &v);
    res.stats.nonlinear_iterations = v;
    TSGetSNESFailures(h.ts, &v);
    res.stats.nonlinear_failures = v;
    TSGetKSPIterations(h.ts, &v);
    res.stats.linear_iterations = v;
    res.stats.jacobian_evaluations = d.jac_evals;
    res.stats.rhs_evaluations = d.rhs_evals;
    res.stats.wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    return res;
}

}  // namespace bedwave::continuum
