// Kinetic theory of granular materials (KTGM) closures, dimensionless (rho_s, d_p, sqrt(g d_p)):
// the forms of Gidaspow (1994) used by the paper and by SPEC section 3. Each is a pure function
// templated on the scalar type so automatic differentiation gives exact Jacobians.
//
// Validity: binary, instantaneous, nearly elastic collisions in a state close to equilibrium,
// i.e. |du/dz|/sqrt(T) << 1 (the assumption the paper shows to fail in a travelling wave).
#pragma once

#include <cmath>

#include "closures/g0.hpp"
#include "closures/scalar.hpp"

namespace bedwave::closures {

// Parameters shared by the KTGM closures. derive() validates once; hot loops use the result.
struct KtgmParams {
    double restitution = 0.9;  // e in [0, 1]
    G0Kind g0 = G0Kind::CarnahanStarling;
    double phi_max = 0.63;
    // Throws DomainError naming the parameter if out of range.
    void validate() const;
};

// Solid pressure [eos]: p_s = phi T (1 + 2 (1 + e) phi g0).
template <class S>
S pressure(const S& phi, const S& T, const KtgmParams& p) {
    const S g = g0(p.g0, phi, p.phi_max);
    return phi * T * (1.0 + 2.0 * (1.0 + p.restitution) * phi * g);
}

// Shear viscosity [mu_sKTGM] (Gidaspow 1994):
// mu_s = 5 sqrt(pi) / (48 (1+e) g0) sqrt(T) (1 + (4/5)(1+e) phi g0)^2
//        + (4/5) phi^2 g0 (1+e) sqrt(T/pi).
template <class S>
S shear_viscosity(const S& phi, const S& T, const KtgmParams& p) {
    using std::sqrt;
    const double e1 = 1.0 + p.restitution;
    const S g = g0(p.g0, phi, p.phi_max);
    const S sT = sqrt(T);
    const S a = 1.0 + 0.8 * e1 * phi * g;
    return 5.0 * std::sqrt(kPi) / (48.0 * e1 * g) * sT * a * a +
           0.8 * phi * phi * g * e1 * sT / std::sqrt(kPi);
}

// Bulk viscosity (Lun et al. 1984): mu_b = (4/3) phi^2 g0 (1 + e) sqrt(T/pi).
template <class S>
S bulk_viscosity(const S& phi, const S& T, const KtgmParams& p) {
    using std::sqrt;
    const S g = g0(p.g0, phi, p.phi_max);
    return (4.0 / 3.0) * phi * phi * g * (1.0 + p.restitution) * sqrt(T) / std::sqrt(kPi);
}

// Conductivity of fluctuation energy (Gidaspow 1994):
// kappa = 150 sqrt(pi T) / (384 (1+e) g0) (1 + (6/5) phi g0 (1+e))^2 + 2 phi^2 (1+e) g0 sqrt(T/pi).
template <class S>
S conductivity(const S& phi, const S& T, const KtgmParams& p) {
    using std::sqrt;
    const double e1 = 1.0 + p.restitution;
    const S g = g0(p.g0, phi, p.phi_max);
    const S sT = sqrt(T);
    const S a = 1.0 + 1.2 * phi * g * e1;
    return 150.0 * std::sqrt(kPi) * sT / (384.0 * e1 * g) * a * a +
           2.0 * phi * phi * e1 * g * sT / std::sqrt(kPi);
}

// Collisional dissipation (Lun et al. 1984): Gamma = 12 (1 - e^2) g0 phi^2 T^(3/2) / sqrt(pi).
template <class S>
S dissipation(const S& phi, const S& T, const KtgmParams& p) {
    using std::sqrt;
    const S g = g0(p.g0, phi, p.phi_max);
    return 12.0 * (1.0 - p.restitution * p.restitution) * g * phi * phi * T * sqrt(T) /
           std::sqrt(kPi);
}

// Viscous damping of fluctuations by the gas: J_vis = 3 beta T.
template <class S>
S viscous_damping(const S& beta, const S& T) {
    return 3.0 * beta * T;
}

// Production of fluctuations by the gas (the J2 term of OpenFOAM's kineticTheoryModel, with
// rho_s = d_p = 1): J_prod = beta^2 |u_g - v|^2 / (4 phi sqrt(pi T)).
template <class S>
S gas_production(const S& beta, const S& slip, const S& phi, const S& T) {
    using std::sqrt;
    return beta * beta * slip * slip / (4.0 * phi * sqrt(kPi * T));
}

// Johnson & Jackson (1987) frictional pressure near packing:
// p_f = Fr (phi - phi_min)^2 / (phi_max - phi)^5 for phi > phi_min, else 0.
// Refuses phi >= phi_max (it diverges there).
struct FrictionalParams {
    double Fr = 0.05;
    double phi_min = 0.5;
    double phi_max = 0.63;
};
template <class S>
S frictional_pressure(const S& phi, const FrictionalParams& f) {
    using std::pow;
    const double p = value_of(phi);
    if (p <= f.phi_min) return 0.0 * phi;
    if (p >= f.phi_max) {
        throw DomainError("frictional pressure: phi = " + std::to_string(p) +
                          " >= phi_max = " + std::to_string(f.phi_max));
    }
    const S a = phi - f.phi_min;
    const S b = f.phi_max - phi;
    return f.Fr * a * a / pow(b, 5.0);
}

}  // namespace bedwave::closures
