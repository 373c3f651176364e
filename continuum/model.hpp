// The 1D two-fluid model of SPEC section 4: parameters and the pointwise physics (constitutive
// laws and sources). No grid here: discretisation.hpp turns these into a semi-discrete system
// and the integrators (integrator.hpp) step it in time.
//
// Unknowns phi(z,t), v(z,t) and (ktgm model) T(z,t) on a periodic domain of length L, plus the
// mixture flux j(t) = (1 - phi) u_g + phi v (dimensionless with rho_s, d_p, sqrt(g d_p)):
//
//   d_t phi + d_z (phi v) = 0
//   d_t (phi v) + d_z (phi v^2) = -d_z Sigma + beta (j - v)/(1 - phi)^2 - g phi
//   (3/2) [d_t (phi T) + d_z (phi v T)] = -Sigma d_z v + d_z (kappa d_z T) - Gamma - J_vis + J_prod
//   Int_0^L beta (j - v)/(1 - phi)^2 dz = g phi_avg L                (fixes j)
//   Sigma = p_s(phi, T) [+ p_f(phi)] - (mu_b + (4/3) mu_s) d_z v
//
// g = |box.gravity| (the SPEC writes g = 1; threading box.gravity through costs nothing).
// The isothermal model drops the energy equation and evaluates the closures at T = T_iso.
#pragma once

#include <cmath>

#include "closures/drag.hpp"
#include "closures/g0.hpp"
#include "closures/ktgm.hpp"
#include "closures/scalar.hpp"

namespace bedwave {
struct Scene;
}

namespace bedwave::continuum {

enum class TfmModel { Ktgm, Isothermal };

// Everything the PDE needs, dimensionless.
struct TfmParams {
    TfmModel model = TfmModel::Ktgm;
    double T_iso = 1e-2;        // isothermal temperature (tfm.temperature)
    closures::KtgmParams ktgm;  // e, g0 kind, phi_max
    bool frictional = false;
    closures::FrictionalParams fric;  // Johnson-Jackson; fric.phi_max = ktgm.phi_max
    bool gas_production = true;       // J_prod in the energy equation
    double stokes = 55.0;
    double phi_avg = 0.44;
    double length = 18.0;  // box.size[2]
    double gravity = 1.0;  // |g| (box.gravity)

    // box.phi_avg, box.size[2], box.gravity, gas.stokes, particles.restitution, tfm.*.
    // Throws InputError naming the key for out-of-range values (phi_avg >= phi_max, ...).
    static TfmParams from_scene(const Scene& scene);
    // Throws InputError naming the offending field (used by from_scene and by tests).
    void validate() const;
    int nvar() const { return model == TfmModel::Ktgm ? 3 : 2; }
    bool isothermal() const { return model == TfmModel::Isothermal; }
};

// ---- pointwise physics, templated on the scalar (double or Eigen::AutoDiffScalar) ----------

// Wen-Yu drag in the Stokes limit, beta = 18 phi (1 - phi)^-2.65 / St (SPEC 2.3).
template <class S>
S drag_beta(const TfmParams& p, const S& phi) {
    return closures::beta_wen_yu_stokes(phi, p.stokes);
}

// Interphase coefficient q = beta / (1 - phi)^2: the drag force density is q (j - v), since
// u_g - v = (j - v)/(1 - phi) and the force is beta (u_g - v)/(1 - phi) in the paper's form.
template <class S>
S interphase_q(const TfmParams& p, const S& phi) {
    const S om = 1.0 - phi;
    return drag_beta(p, phi) / (om * om);
}

// Particle-phase pressure: kinetic-collisional p_s = phi T (1 + 2 (1+e) phi g0) [eos], plus the
// Johnson-Jackson frictional pressure when enabled (SPEC 3).
template <class S>
S solid_pressure(const TfmParams& p, const S& phi, const S& T) {
    S ps = closures::pressure(phi, T, p.ktgm);
    if (p.frictional) ps = ps + closures::frictional_pressure(phi, p.fric);
    return ps;
}

// Longitudinal viscosity lambda_v = mu_b + (4/3) mu_s (the only viscous combination in 1D).
template <class S>
S longitudinal_viscosity(const TfmParams& p, const S& phi, const S& T) {
    return closures::bulk_viscosity(phi, T, p.ktgm) +
           (4.0 / 3.0) * closures::shear_viscosity(phi, T, p.ktgm);
}

// Conductivity of fluctuation energy (Gidaspow), kappa(phi, T).
template <class S>
S conductivity(const TfmParams& p, const S& phi, const S& T) {
    return closures::conductivity(phi, T, p.ktgm);
}

// Net local source of fluctuation energy: -Gamma - J_vis + J_prod (SPEC 4), with
// J_vis = 3 beta T and J_prod = beta^2 |u_g - v|^2 / (4 phi sqrt(pi T)), u_g - v = (j-v)/(1-phi).
template <class S>
S energy_source(const TfmParams& p, const S& phi, const S& v, const S& T, const S& j) {
    const S beta = drag_beta(p, phi);
    S src = -closures::dissipation(phi, T, p.ktgm) - closures::viscous_damping(beta, T);
    if (p.gas_production) {
        const S slip = (j - v) / (1.0 - phi);
        src = src + closures::gas_production(beta, slip, phi, T);
    }
    return src;
}

// Momentum source density: drag minus weight, q (j - v) - g phi.
template <class S>
S momentum_source(const TfmParams& p, const S& phi, const S& v, const S& j) {
    return interphase_q(p, phi) * (j - v) - p.gravity * phi;
}

// Squared characteristic ("sound") speed of the inviscid part relative to v:
// isothermal c^2 = dp/dphi; ktgm c^2 = dp/dphi + (2/3) p dp/dT / phi^2 (from the primitive
// system phi_t + ... , T_t + v T_z + (2/3)(p/phi) v_z = 0). Used as the Rusanov dissipation
// speed |v - c_frame| + c_s. Computed with a forward-mode derivative of solid_pressure.
double sound_speed_squared(const TfmParams& p, double phi, double T);

// Uniform-state mixture flux j0 = g (St/18)(1 - phi)^4.65 (drag q j0 carries the weight g phi).
double uniform_flux(const TfmParams& p, double phi);

// Check that (phi, T) is inside the model's domain: 0 < phi < phi_max and T > 0 (ktgm).
// Throws closures::DomainError with the value and the bound (callers turn it into a step
// rejection or a RunError naming the cause).
void check_state(const TfmParams& p, double phi, double T, int cell);

}  // namespace bedwave::continuum
