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
#include <optional>

#include "closures/drag.hpp"
#include "closures/g0.hpp"
#include "closures/ktgm.hpp"
#include "closures/scalar.hpp"

namespace bedwave {
struct Scene;
}

namespace bedwave::continuum {

enum class TfmModel { Ktgm, Isothermal };

// ---- closure-correction hook (closed loop of compare/closed_loop.hpp) -----------------------
// A rate-dependent correction of the KTGM closures fitted to the DEM (compare/fits.hpp, the
// paper's Sec. IV: the stresses depend on the compaction / dilation rate):
//
//   Q = Q_KTGM(phi, T) F_Q(r),   r = (d_z v)/sqrt(T),   Q in {p_s (kinetic-collisional), mu_s,
//   mu_b} F_Q(r) = s_Q floor(1 + a_c A(r_c) + b_c r_c^2 + a_d A(r_d) + b_d r_d^2), r_c = min(r, 0)
//   (compaction, d_z v < 0), r_d = max(r, 0) (dilation), A(x) = sqrt(x^2 + eps^2) - eps   (smooth
//   |x|).
// The fitted form is 1 + a|r| + b r^2 with (a_c, b_c) on the compaction branch and (a_d, b_d)
// on the dilation branch: a kink at r = 0. A(x) rounds it over |r| ~ eps, and since
// A(0) = A'(0) = 0 the branch split by min/max is C^1 (F and dF/dr continuous, d2F/dr2 jumps
// at r = 0), enough for forward-mode AD (Eigen AutoDiffScalar) and the Newton / finite-
// difference Jacobians of IDA and the BVP solver. Each branch's coefficients act only on its
// own side: F is monotone on each side when its a and b have the same sign (no leakage of one
// branch's correction into the other, which a tanh blend of the coefficients would cause and
// which can make the stress anti-dissipative near r = 0). eps = 0.05 by default: the DEM's |r|
// is O(1) (paper Fig. dudz), so the fitted form is reproduced to within ~eps for |r| >~ 0.2.
// F(0) = s and F'(0) = 0: with s = 1 the correction leaves the uniform state AND its linear
// stability unchanged (the one-sided slopes a_c, a_d of the kinked fit are not seen by a
// linearisation about r = 0; their mean would be, for an unsmoothed kink).
// floor(x) = f_min + g(x - f_min) - g(1 - f_min) + (1 - f_min), g(y) = (y + sqrt(y^2 + d^2))/2,
// d = 0.02: a smooth lower bound at f_min (a fitted quadratic can turn negative outside the
// range of r it was fitted on; a negative pressure or viscosity makes the model ill-posed);
// floor(1) = 1 and floor(x) = x - O(d^2) for x >> f_min. When a_c = b_c = a_d = b_d = 0 the
// factor is s exactly (no floor): a constant rescaling of the closure.
struct RateCoefficients {
    double a = 0.0, b = 0.0;  // 1 + a |r| + b r^2
};
struct RateCorrection {
    double scale = 1.0;  // s
    RateCoefficients compaction, dilation;
    bool rate_dependent() const {
        return compaction.a != 0.0 || compaction.b != 0.0 || dilation.a != 0.0 || dilation.b != 0.0;
    }
};
struct ClosureCorrection {
    RateCorrection pressure, shear, bulk;  // p_s (kinetic-collisional part), mu_s, mu_b
    double eps = 0.05;                     // smoothing of |r|
    double floor = 0.1;                    // f_min
};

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
    // Optional rate-dependent correction of p_s, mu_s, mu_b (see ClosureCorrection). Not a
    // scene key: set by compare/closed_loop.cpp. nullopt: plain KTGM, the residual is
    // bit-identical to the model without the hook.
    std::optional<ClosureCorrection> correction;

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

// The factor F_Q(r) of ClosureCorrection at the rate dvdz and temperature T (r = dvdz/sqrt(T)).
template <class S>
S correction_factor(const ClosureCorrection& c, const RateCorrection& q, const S& dvdz,
                    const S& T) {
    using std::sqrt;
    if (!q.rate_dependent()) return S(q.scale);
    const S r = dvdz / sqrt(T);
    // The derivative passes through the active branch only (the other is the constant 0).
    const S rc = r < 0.0 ? r : S(0.0);
    const S rd = r > 0.0 ? r : S(0.0);
    const double e2 = c.eps * c.eps;
    const S x = 1.0 + q.compaction.a * (sqrt(rc * rc + e2) - c.eps) + q.compaction.b * rc * rc +
                q.dilation.a * (sqrt(rd * rd + e2) - c.eps) + q.dilation.b * rd * rd;
    constexpr double d = 0.02;
    const double fm = c.floor;
    const S y = x - fm;
    const double y1 = 1.0 - fm;
    const double g1 = 0.5 * (y1 + std::sqrt(y1 * y1 + d * d));
    const S g = 0.5 * (y + sqrt(y * y + d * d));
    return q.scale * (fm + g - g1 + y1);
}

// Kinetic-collisional pressure with the correction at the rate dvdz (the part that does work on
// the fluctuations in the energy equation); closures::pressure when there is no correction.
template <class S>
S kinetic_pressure(const TfmParams& p, const S& phi, const S& T, const S& dvdz) {
    S pk = closures::pressure(phi, T, p.ktgm);
    if (p.correction) pk = pk * correction_factor(*p.correction, p.correction->pressure, dvdz, T);
    return pk;
}

// Solid pressure at the local rate dvdz = d_z v: solid_pressure() with the kinetic-collisional
// part multiplied by F_p(r) (the frictional part is not corrected: the fits are of the KTGM
// pressure). Exactly solid_pressure(p, phi, T) when p.correction is empty.
template <class S>
S solid_pressure(const TfmParams& p, const S& phi, const S& T, const S& dvdz) {
    if (!p.correction) return solid_pressure(p, phi, T);
    S ps = kinetic_pressure(p, phi, T, dvdz);
    if (p.frictional) ps = ps + closures::frictional_pressure(phi, p.fric);
    return ps;
}

// lambda_v = mu_b F_b(r) + (4/3) mu_s F_s(r) at the local rate; exactly
// longitudinal_viscosity(p, phi, T) when p.correction is empty.
template <class S>
S longitudinal_viscosity(const TfmParams& p, const S& phi, const S& T, const S& dvdz) {
    if (!p.correction) return longitudinal_viscosity(p, phi, T);
    const ClosureCorrection& c = *p.correction;
    return closures::bulk_viscosity(phi, T, p.ktgm) * correction_factor(c, c.bulk, dvdz, T) +
           (4.0 / 3.0) * closures::shear_viscosity(phi, T, p.ktgm) *
               correction_factor(c, c.shear, dvdz, T);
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
