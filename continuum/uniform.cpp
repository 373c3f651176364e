#include "continuum/uniform.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>

#include <cmath>
#include <memory>
#include <string>

#include "closures/ktgm.hpp"
#include "core/errors.hpp"

namespace bedwave::continuum {
namespace {

// The three terms of the energy balance at v = 0 (SPEC 4): J_prod, Gamma, J_vis.
struct EnergyTerms {
    double production = 0.0, dissipation = 0.0, damping = 0.0;
};

EnergyTerms energy_terms(const TfmParams& p, double phi, double j, double T) {
    const double beta = drag_beta(p, phi);
    EnergyTerms t;
    t.dissipation = closures::dissipation(phi, T, p.ktgm);
    t.damping = closures::viscous_damping(beta, T);
    if (p.gas_production) {
        const double slip = j / (1.0 - phi);
        t.production = closures::gas_production(beta, slip, phi, T);
    }
    return t;
}

// Balance in logarithmic form, h(x) = ln J_prod - ln(Gamma + J_vis) at T = e^x: strictly
// decreasing in x (J_prod ~ T^-1/2, Gamma ~ T^3/2, J_vis ~ T), of order one over the whole
// bracket, so Brent's tolerance on x is a relative tolerance on T and the balance holds to
// round-off at the root.
struct LogBalance {
    const TfmParams* p;
    double phi, j;
};

double log_balance(double x, void* data) {
    const auto* b = static_cast<const LogBalance*>(data);
    const EnergyTerms t = energy_terms(*b->p, b->phi, b->j, std::exp(x));
    return std::log(t.production) - std::log(t.dissipation + t.damping);
}

struct SolverDeleter {
    void operator()(gsl_root_fsolver* s) const { gsl_root_fsolver_free(s); }
};

double solve_temperature(const TfmParams& p, double phi, double j) {
    LogBalance data{&p, phi, j};
    // Bracket: start at T = 1 and move by decades until h changes sign. h -> +inf as T -> 0
    // and -> -inf as T -> inf, so this terminates; 80 decades cover any physical case.
    double lo = 0.0, hi = 0.0;
    double x = 0.0;
    double hx = log_balance(x, &data);
    const double decade = std::log(10.0);
    const double dir = hx > 0.0 ? decade : -decade;
    bool found = hx == 0.0;
    if (found) return 1.0;
    for (int it = 0; it < 80 && !found; ++it) {
        const double xn = x + dir;
        const double hn = log_balance(xn, &data);
        if ((hn > 0.0) != (hx > 0.0)) {
            lo = std::min(x, xn);
            hi = std::max(x, xn);
            found = true;
        }
        x = xn;
        hx = hn;
    }
    if (!found) {
        throw RunError("uniform_state: no bracket for the ktgm temperature balance at phi = " +
                       std::to_string(phi));
    }

    gsl_function f{&log_balance, &data};
    std::unique_ptr<gsl_root_fsolver, SolverDeleter> solver(
        gsl_root_fsolver_alloc(gsl_root_fsolver_brent));
    gsl_error_handler_t* old = gsl_set_error_handler_off();
    gsl_root_fsolver_set(solver.get(), &f, lo, hi);
    int status = GSL_CONTINUE;
    double root = 0.5 * (lo + hi);
    for (int it = 0; it < 200 && status == GSL_CONTINUE; ++it) {
        gsl_root_fsolver_iterate(solver.get());
        root = gsl_root_fsolver_root(solver.get());
        const double a = gsl_root_fsolver_x_lower(solver.get());
        const double b = gsl_root_fsolver_x_upper(solver.get());
        // Absolute tolerance on ln T = relative tolerance on T.
        status = gsl_root_test_interval(a, b, 1e-15, 0.0);
        if (log_balance(root, &data) == 0.0) status = GSL_SUCCESS;
    }
    gsl_set_error_handler(old);
    if (status != GSL_SUCCESS) {
        throw RunError("uniform_state: Brent did not converge for the ktgm temperature at phi = " +
                       std::to_string(phi));
    }
    return std::exp(root);
}

}  // namespace

double uniform_energy_residual(const TfmParams& params, double phi, double j, double T) {
    return energy_source(params, phi, 0.0, T, j);
}

UniformState uniform_state(const TfmParams& params) {
    UniformState s;
    s.phi = params.phi_avg;
    // Weight balance q(phi) j0 = g phi, the model's own formula (SPEC: (St/18)(1-phi)^4.65 g).
    s.j = uniform_flux(params, s.phi);
    // Evaluating g0 here rejects phi_avg >= phi_max with the closure's message.
    (void)closures::g0(params.ktgm.g0, s.phi, params.ktgm.phi_max);
    if (params.isothermal()) {
        s.T = params.T_iso;
    } else if (!params.gas_production) {
        // Nothing produces fluctuation energy: the only steady uniform state is T = 0.
        s.T = 0.0;
        s.cold = true;
    } else {
        s.T = solve_temperature(params, s.phi, s.j);
    }
    return s;
}

}  // namespace bedwave::continuum
