// Gas-solid drag coefficient beta(phi), dimensionless with rho_s sqrt(g/d_p).
//
// How to add a drag law: add an enumerator to DragKind, a case in beta() and a row in the
// registry table of drag.cpp.
#pragma once

#include <cmath>
#include <string>
#include <string_view>
#include <vector>

#include "closures/scalar.hpp"

namespace bedwave::closures {

inline constexpr double kWenYuExponent = 2.65;

enum class DragKind { WenYuStokes, WenYu };
DragKind drag_kind(std::string_view name);  // "wen-yu-stokes" | "wen-yu"; DomainError otherwise
std::vector<std::string> drag_names();      // every law of the registry, in table order

// Wen & Yu (1966) with Rowe's C_D in the Re -> 0 limit (paper eq. [beta] with C_D = 24/Re):
// beta = 18 phi (1 - phi)^(-2.65) / St.  Valid for Re_g << 1 (fine particles, SPEC 2.3).
template <class S>
S beta_wen_yu_stokes(const S& phi, double stokes) {
    using std::pow;
    return 18.0 * phi * pow(1.0 - phi, -kWenYuExponent) / stokes;
}

// Rowe (1961) drag coefficient: 24/Re (1 + 0.15 Re^0.687) for Re < 1000, else 0.44.
template <class S>
S rowe_cd(const S& re) {
    using std::pow;
    if (value_of(re) >= 1000.0) return 0.44 + 0.0 * re;
    return 24.0 / re * (1.0 + 0.15 * pow(re, 0.687));
}

// Full Wen-Yu with Rowe's C_D at finite Re (paper eq. [beta]):
// beta = (3/4) C_D (rho_g/rho_s) phi (1 - phi) |slip| (1 - phi)^(-2.65),
// Re = (1 - phi) (rho_g/rho_s) St |slip|, slip = u_g - u_s (dimensionless).
// Tends to beta_wen_yu_stokes as |slip| -> 0 (evaluated exactly there).
template <class S>
S beta_wen_yu(const S& phi, const S& slip_magnitude, double stokes, double density_ratio) {
    using std::pow;
    const S re = (1.0 - phi) * density_ratio * stokes * slip_magnitude;
    if (value_of(re) < 1e-12) return beta_wen_yu_stokes(phi, stokes);
    // C_D Re = 24 (1 + 0.15 Re^0.687) removes the 1/Re singularity for small slip.
    const S cd = rowe_cd(re);
    return 0.75 * cd * density_ratio * phi * (1.0 - phi) * slip_magnitude *
           pow(1.0 - phi, -kWenYuExponent);
}

// Homogeneous superficial velocity that carries a uniform bed at rest (Stokes limit):
// U_s = (St/18) (1 - phi)^(4.65).
inline double uniform_superficial_velocity(double phi, double stokes) {
    return stokes / 18.0 * std::pow(1.0 - phi, 2.0 + kWenYuExponent);
}

}  // namespace bedwave::closures
