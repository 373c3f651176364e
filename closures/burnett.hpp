// The Burnett-order estimate of the normal-stress difference of a 1D travelling wave, as the
// paper's appendix uses it to rule Burnett-order effects out: the dominant term of Sela and
// Goldhirsch's Burnett-order stress (J. Fluid Mech. 361, 41 (1998), eq. (46)) for a flow with
// a single gradient du_z/dz,
//
//     sigma_zz - sigma_xx ~ C phi lambda^2 (du_z/dz)^2,
//
// with C a constant "of order unity" (the paper gives no value; bedwave takes C = 1 and says
// so) and lambda the mean free path. The theory is for the dilute limit; the paper applies it
// to dense beds "as the only available theory", and so does compare/stress_analyses.hpp.
//
// Mean free path: Enskog's, lambda = 1/(sqrt(2) pi n d^2 g0) with n = 6 phi/(pi d^3), i.e.
//
//     lambda / d = 1 / (6 sqrt(2) phi g0(phi)),
//
// which tends to the Boltzmann gas's 1/(6 sqrt(2) phi) as phi -> 0. g0 is any model of
// closures/g0.hpp; the appendix analysis uses Carnahan-Starling (finite up to phi = 1, so a
// plug does not make the estimate undefined).
//
// Units: lengths in d_p, du_z/dz in sqrt(g/d_p), density rho_s = 1, so the estimate is a stress
// in rho_s g d_p like the DEM's. Valid for phi in (0, 1) (g0's range); phi = 0 has an infinite
// mean free path and is refused.
#pragma once

#include <cmath>
#include <string>

#include "closures/g0.hpp"
#include "closures/scalar.hpp"

namespace bedwave::closures {

// The paper's "constant of order unity" of the Burnett term, as bedwave states it.
inline constexpr double kBurnettC = 1.0;

// lambda / d = 1/(6 sqrt(2) phi g0(phi)). Throws DomainError for phi <= 0 and where g0 does.
template <class S>
S mean_free_path(const S& phi, G0Kind kind = G0Kind::CarnahanStarling, double phi_max = 0.63) {
    if (!(value_of(phi) > 0.0)) {
        throw DomainError("mean free path: phi = " + std::to_string(value_of(phi)) +
                          " (needs phi > 0)");
    }
    return 1.0 / (6.0 * std::sqrt(2.0) * phi * g0(kind, phi, phi_max));
}

// C phi lambda(phi)^2 (du_z/dz)^2: the Burnett-order sigma_zz - sigma_xx of a 1D wave.
template <class S>
S burnett_normal_stress_difference(const S& phi, const S& dudz, double C = kBurnettC,
                                   G0Kind kind = G0Kind::CarnahanStarling, double phi_max = 0.63) {
    const S lambda = mean_free_path(phi, kind, phi_max);
    return C * phi * lambda * lambda * dudz * dudz;
}

}  // namespace bedwave::closures
