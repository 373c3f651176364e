// The uniform (homogeneous, fluidised) state of the two-fluid model, SPEC section 4.
//
// phi = phi_avg, v = 0, and the mixture flux that carries the weight in the periodic box,
//   q(phi) j0 = g phi  with q = beta/(1 - phi)^2 = 18 phi (1 - phi)^-4.65 / St
//   =>  j0 = g (St/18) (1 - phi)^4.65                                 (SPEC 2.3 and 4).
// Granular temperature:
//   - ktgm with gas production: T0 > 0 is the unique root of the local energy balance
//       J_prod(T) = Gamma(T) + J_vis(T),
//     J_prod ~ T^-1/2 falls while Gamma ~ T^3/2 and J_vis ~ T rise, so the root is unique; it is
//     found by Brent's method (GSL) in x = ln T on a bracket built from the two one-term
//     balances (see uniform.cpp).
//   - ktgm without gas production: nothing feeds the fluctuations, so T0 = 0: the uniform state
//     is COLD (p_s = mu = kappa = 0) and `cold` is set. A cold two-fluid model has no pressure
//     and no viscosity; its linear stability is ill-posed (growth at every k), and the
//     stability code says so instead of returning numbers that look meaningful.
//   - isothermal: T = T_iso (tfm.temperature).
#pragma once

#include "continuum/model.hpp"

namespace bedwave::continuum {

struct UniformState {
    double phi = 0.0;   // phi_avg
    double j = 0.0;     // mixture flux j0 (= superficial gas velocity, since v = 0)
    double T = 0.0;     // granular temperature T0
    bool cold = false;  // ktgm without gas production: T0 = 0 (see above)
};

// Throws closures::DomainError if the closures cannot be evaluated at phi_avg (phi >= phi_max)
// and bedwave::RunError if the temperature root finder fails (it should not: the balance is
// monotone in T).
UniformState uniform_state(const TfmParams& params);

// Residual of the local energy balance, -Gamma - J_vis + J_prod, at (phi, v = 0, T, j): zero at
// the uniform ktgm temperature. Exposed for tests and diagnostics.
double uniform_energy_residual(const TfmParams& params, double phi, double j, double T);

}  // namespace bedwave::continuum
