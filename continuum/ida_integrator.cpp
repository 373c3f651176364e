#include "continuum/ida_integrator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <ida/ida.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include "continuum/fd_jacobian.hpp"
#include "core/errors.hpp"

namespace bedwave::continuum {

namespace {

// A state outside the model's domain (phi >= phi_max, T <= 0, ...) is refused with a
// recoverable error, and IDA retries with a smaller step. When the solution itself runs into
// the boundary (e.g. a plug compacting to phi_max) that becomes a Zeno-like crawl of ever
// smaller steps; after this many refusals within one output interval the run stops and
// reports the cause.
constexpr long kMaxRefusalsPerOutput = 300;

// Everything the IDA callbacks need.
struct IdaData {
    const FiniteVolume1D* fv = nullptr;
    double c = 0.0;   // frame speed
    double q0 = 1.0;  // constraint scale
    int n = 0;        // fv->size()
    std::vector<double> R0, col;
    std::optional<ColouredJacobian> fd;        // dR/du on the ring
    TypicalStep step;                          // the increments' rule and floor
    std::vector<std::pair<int, int>> pattern;  // dR/du (row, col), column-major
    // CSC structure of the full J. SUNMatZero (called by IDA before every Jacobian) clears
    // the index arrays of a sparse matrix too, so the callback restores them each time.
    std::vector<sunindextype> colptr, rowval;
    long rhs_evals = 0, jac_evals = 0;
    std::string last_domain_error;  // why the last residual was refused
    long refusals = 0;              // since the last snapshot
    std::string last_ida_message;
};

int residual(sunrealtype /*t*/, N_Vector yy, N_Vector yp, N_Vector rr, void* ud) {
    auto* d = static_cast<IdaData*>(ud);
    const double* y = N_VGetArrayPointer(yy);
    const double* ydot = N_VGetArrayPointer(yp);
    double* r = N_VGetArrayPointer(rr);
    const double j = y[d->n];
    try {
        d->fv->rhs(y, j, d->c, r);
        ++d->rhs_evals;
    } catch (const closures::DomainError& e) {
        d->last_domain_error = e.what();
        // Recoverable (IDA retries with a smaller step) until the crawl limit is reached.
        return ++d->refusals > kMaxRefusalsPerOutput ? -1 : 1;
    }
    for (int i = 0; i < d->n; ++i) r[i] = ydot[i] - r[i];
    r[d->n] = d->fv->constraint(y, j) / d->q0;
    return 0;
}

// J = dF/dy + cj dF/dy' in CSC form with the fixed pattern built in setup_pattern().
int jacobian(sunrealtype /*t*/, sunrealtype cj, N_Vector yy, N_Vector /*yp*/, N_Vector /*rr*/,
             SUNMatrix J, void* ud, N_Vector, N_Vector, N_Vector) {
    auto* d = static_cast<IdaData*>(ud);
    const FiniteVolume1D& fv = *d->fv;
    const double* y = N_VGetArrayPointer(yy);
    const int n = d->n;
    const double j = y[n];
    sunrealtype* data = SM_DATA_S(J);
    std::copy(d->colptr.begin(), d->colptr.end(), SM_INDEXPTRS_S(J));
    std::copy(d->rowval.begin(), d->rowval.end(), SM_INDEXVALS_S(J));
    const sunindextype* colptr = d->colptr.data();
    try {
        fv.rhs(y, j, d->c, d->R0.data());
        ++d->rhs_evals;
        // Coloured finite differences of R; entry (row, col) of the pattern sits at CSC
        // position colptr[col] + its rank in the column, the constraint row last.
        const auto eval = [&](const double* u, double* r) {
            fv.rhs(u, j, d->c, r);
            ++d->rhs_evals;
        };
        sunindextype p = 0;
        int last_col = -1;
        d->fd->forward(y, d->R0.data(), eval, d->step, [&](int row, int col, double dRdu) {
            p = col == last_col ? p + 1 : colptr[col];
            last_col = col;
            data[p] = (col == row ? cj : 0.0) - dRdu;
        });
    } catch (const closures::DomainError& e) {
        d->last_domain_error = e.what();
        return ++d->refusals > kMaxRefusalsPerOutput ? -1 : 1;
    }
    // Constraint row: the last entry of every u column.
    fv.constraint_gradient(y, j, d->col.data());
    for (int col = 0; col < n; ++col)
        data[colptr[col + 1] - 1] = d->col[static_cast<std::size_t>(col)] / d->q0;
    // j column: rows 0..n-1 then the constraint row.
    fv.rhs_dj(y, j, d->col.data());
    for (int row = 0; row < n; ++row)
        data[colptr[n] + row] = -d->col[static_cast<std::size_t>(row)];
    data[colptr[n] + n] = fv.constraint_dj(y) / d->q0;
    ++d->jac_evals;
    return 0;
}

void error_handler(int /*code*/, const char* module, const char* function, char* msg, void* ud) {
    auto* d = static_cast<IdaData*>(ud);
    d->last_ida_message = std::string(module) + "/" + function + ": " + msg;
}

// RAII holder of the SUNDIALS objects.
struct IdaHandles {
    SUNContext ctx = nullptr;
    N_Vector y = nullptr, yp = nullptr, id = nullptr;
    SUNMatrix A = nullptr;
    SUNLinearSolver LS = nullptr;
    void* mem = nullptr;
    ~IdaHandles() {
        if (mem) IDAFree(&mem);
        if (LS) SUNLinSolFree(LS);
        if (A) SUNMatDestroy(A);
        if (id) N_VDestroy(id);
        if (yp) N_VDestroy(yp);
        if (y) N_VDestroy(y);
        if (ctx) SUNContext_Free(&ctx);
    }
};

void check_flag(int flag, const char* what) {
    if (flag < 0) {
        throw RunError(std::string("IDA setup failed in ") + what + ": " +
                       IDAGetReturnFlagName(flag));
    }
}

}  // namespace

IntegrationResult IdaIntegrator::integrate(const FiniteVolume1D& fv, const std::vector<double>& u0,
                                           const IntegratorOptions& opt,
                                           const SnapshotCallback& on_snapshot) {
    const auto t_start = std::chrono::steady_clock::now();
    const int n = fv.size();
    if (static_cast<int>(u0.size()) != n) throw InputError("u0 size does not match the grid");
    if (!(opt.rtol > 0.0)) throw InputError("tfm.rtol", std::to_string(opt.rtol), "> 0");
    if (!(opt.atol > 0.0)) throw InputError("tfm.atol", std::to_string(opt.atol), "> 0");
    if (!(opt.output_interval > 0.0)) {
        throw InputError("tfm.output_interval", std::to_string(opt.output_interval), "> 0");
    }

    IdaData d;
    d.fv = &fv;
    d.c = opt.frame_speed;
    d.n = n;
    d.R0.resize(static_cast<std::size_t>(n));
    d.col.resize(static_cast<std::size_t>(n));
    d.fd.emplace(ColouredJacobian::ring(fv));
    // Floor of the finite-difference increments (FiniteVolume1D::typical_magnitudes).
    d.step.typ = fv.typical_magnitudes(u0.data());

    IntegrationResult res;
    IdaHandles h;
    check_flag(SUNContext_Create(nullptr, &h.ctx), "SUNContext_Create");
    h.y = N_VNew_Serial(n + 1, h.ctx);
    h.yp = N_VNew_Serial(n + 1, h.ctx);
    h.id = N_VNew_Serial(n + 1, h.ctx);
    double* y = N_VGetArrayPointer(h.y);
    double* yp = N_VGetArrayPointer(h.yp);
    std::copy(u0.begin(), u0.end(), y);
    // Consistent initial values: j from the (linear) constraint, u' = R(u0, j0).
    try {
        y[n] = fv.solve_j(u0.data());
        d.q0 = fv.constraint_dj(u0.data());
        fv.rhs(y, y[n], d.c, yp);
    } catch (const closures::DomainError& e) {
        res.failure = std::string("initial state outside the model's domain: ") + e.what();
        return res;
    }
    yp[n] = 0.0;
    double* idv = N_VGetArrayPointer(h.id);
    std::fill(idv, idv + n, 1.0);
    idv[n] = 0.0;

    // CSC pattern: u columns = stencil rows + the constraint row; j column = all rows.
    d.pattern = fv.jacobian_pattern();
    const auto nnz = static_cast<sunindextype>(d.pattern.size()) + n + (n + 1);
    h.A = SUNSparseMatrix(n + 1, n + 1, nnz, CSC_MAT, h.ctx);
    {
        d.colptr.resize(static_cast<std::size_t>(n + 2));
        d.rowval.resize(static_cast<std::size_t>(nnz));
        sunindextype* colptr = d.colptr.data();
        sunindextype* rowval = d.rowval.data();
        sunindextype p = 0;
        std::size_t q = 0;
        for (int col = 0; col < n; ++col) {
            colptr[col] = p;
            while (q < d.pattern.size() && d.pattern[q].second == col)
                rowval[p++] = d.pattern[q++].first;
            rowval[p++] = n;
        }
        colptr[n] = p;
        for (int row = 0; row <= n; ++row) rowval[p++] = row;
        colptr[n + 1] = p;
        std::copy(d.colptr.begin(), d.colptr.end(), SM_INDEXPTRS_S(h.A));
        std::copy(d.rowval.begin(), d.rowval.end(), SM_INDEXVALS_S(h.A));
        std::fill(SM_DATA_S(h.A), SM_DATA_S(h.A) + p, 0.0);
    }
    h.LS = SUNLinSol_KLU(h.y, h.A, h.ctx);
    if (!h.LS) throw RunError("IDA setup failed: SUNLinSol_KLU");

    h.mem = IDACreate(h.ctx);
    if (!h.mem) throw RunError("IDA setup failed: IDACreate");
    check_flag(IDASetErrHandlerFn(h.mem, error_handler, &d), "IDASetErrHandlerFn");
    check_flag(IDAInit(h.mem, residual, 0.0, h.y, h.yp), "IDAInit");
    check_flag(IDASStolerances(h.mem, opt.rtol, opt.atol), "IDASStolerances");
    check_flag(IDASetUserData(h.mem, &d), "IDASetUserData");
    check_flag(IDASetId(h.mem, h.id), "IDASetId");
    check_flag(IDASetLinearSolver(h.mem, h.LS, h.A), "IDASetLinearSolver");
    check_flag(IDASetJacFn(h.mem, jacobian), "IDASetJacFn");
    check_flag(IDASetMaxNumSteps(h.mem, opt.max_steps), "IDASetMaxNumSteps");
    if (opt.max_step > 0.0) check_flag(IDASetMaxStep(h.mem, opt.max_step), "IDASetMaxStep");
    check_flag(IDASetStopTime(h.mem, opt.t_end), "IDASetStopTime");

    auto store = [&](double t) {
        Snapshot s;
        s.t = t;
        s.j = y[n];
        s.u.assign(y, y + n);
        if (t > 0.0) {
            long nst = 0;
            IDAGetNumSteps(h.mem, &nst);
            s.steps = nst;
        }
        res.snapshots.push_back(std::move(s));
        return !on_snapshot || on_snapshot(res.snapshots.back());
    };
    run_output_schedule(opt, res, store, [&](double tout) {
        double t = 0.0;
        const int flag = IDASolve(h.mem, tout, &t, h.y, h.yp, IDA_NORMAL);
        if (flag >= 0) {
            d.refusals = 0;
            return Advance{t, ""};
        }
        double tc = t;
        IDAGetCurrentTime(h.mem, &tc);
        std::string why = std::string("IDA stopped at t = ") + std::to_string(tc) + ": " +
                          IDAGetReturnFlagName(flag);
        if (!d.last_ida_message.empty()) why += " (" + d.last_ida_message + ")";
        if (d.refusals > kMaxRefusalsPerOutput) {
            why += "; the solution runs into the edge of the model's domain (" +
                   std::to_string(d.refusals) +
                   " refused states since t = " + std::to_string(res.snapshots.back().t) + ")";
        }
        if (!d.last_domain_error.empty()) why += "; last refused state: " + d.last_domain_error;
        return Advance{tc, why};
    });

    long v = 0;
    IDAGetNumSteps(h.mem, &v);
    res.stats.steps = v;
    IDAGetNumErrTestFails(h.mem, &v);
    res.stats.rejected_steps = v;
    IDAGetNumNonlinSolvIters(h.mem, &v);
    res.stats.nonlinear_iterations = v;
    IDAGetNumNonlinSolvConvFails(h.mem, &v);
    res.stats.nonlinear_failures = v;
    res.stats.linear_iterations = 0;  // direct solver
    res.stats.jacobian_evaluations = d.jac_evals;
    res.stats.rhs_evaluations = d.rhs_evals;
    res.stats.wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    return res;
}

}  // namespace bedwave::continuum
