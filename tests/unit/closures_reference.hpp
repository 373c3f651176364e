// Independent re-implementation of the SPEC section 3 closures, for the closures_* tests.
// Written from SPEC.md and the paper (eqs. [eos], [mu_sKTGM], [beta]), in plain double and in
// a different arrangement from closures/*.hpp, so a typo in one does not hide in the other.
// Also: central finite differences and a tolerance helper for the AD checks.
#pragma once

#include <cmath>
#include <functional>
#include <string>

namespace ref {

inline constexpr double pi = 3.14159265358979323846;

inline double g0_cs(double phi) {
    return (2.0 - phi) / (2.0 * std::pow(1.0 - phi, 3));
}
inline double g0_bagnold(double phi, double pm) {
    return 1.0 / (1.0 - std::cbrt(phi / pm));
}
inline double g0_lun_savage(double phi, double pm) {
    return std::pow(1.0 - phi / pm, -2.5 * pm);
}
inline double g0_ma_ahmadi(double phi, double pm) {
    const double num = 1.0 + 2.5 * phi + 4.5904 * phi * phi + 4.515439 * std::pow(phi, 3);
    return num / std::pow(1.0 - std::pow(phi / pm, 3), 0.678021);
}
inline double g0_torquato(double phi, double pm) {
    const double pf = 0.49;
    if (phi < pf) return g0_cs(phi);
    return g0_cs(pf) * (pm - pf) / (pm - phi);
}
inline double g0_by_name(const std::string& name, double phi, double pm) {
    if (name == "carnahan-starling") return g0_cs(phi);
    if (name == "bagnold") return g0_bagnold(phi, pm);
    if (name == "lun-savage") return g0_lun_savage(phi, pm);
    if (name == "ma-ahmadi") return g0_ma_ahmadi(phi, pm);
    if (name == "torquato") return g0_torquato(phi, pm);
    return std::nan("");
}

// KTGM, given g0 = g.
inline double pressure(double phi, double T, double e, double g) {
    return phi * T + 2.0 * (1.0 + e) * phi * phi * g * T;
}
inline double shear_viscosity(double phi, double T, double e, double g) {
    const double dilute = 5.0 * std::sqrt(pi * T) / (48.0 * (1.0 + e) * g);
    const double enh = std::pow(1.0 + 0.8 * (1.0 + e) * phi * g, 2);
    return dilute * enh + 0.8 * (1.0 + e) * g * phi * phi * std::sqrt(T / pi);
}
inline double bulk_viscosity(double phi, double T, double e, double g) {
    return 4.0 * (1.0 + e) * g * phi * phi * std::sqrt(T / pi) / 3.0;
}
inline double conductivity(double phi, double T, double e, double g) {
    const double dilute = 150.0 * std::sqrt(pi * T) / (384.0 * (1.0 + e) * g);
    const double enh = std::pow(1.0 + 1.2 * (1.0 + e) * phi * g, 2);
    return dilute * enh + 2.0 * (1.0 + e) * g * phi * phi * std::sqrt(T / pi);
}
inline double dissipation(double phi, double T, double e, double g) {
    return 12.0 * (1.0 - e) * (1.0 + e) * g * phi * phi * std::pow(T, 1.5) / std::sqrt(pi);
}

// Drag (SPEC 2.3, paper eq. [beta] with Rowe's C_D).
inline double beta_stokes(double phi, double St) {
    return 18.0 * phi / (St * std::pow(1.0 - phi, 2.65));
}
inline double beta_wen_yu(double phi, double slip, double St, double r) {
    const double re = (1.0 - phi) * r * St * slip;
    const double cd = re < 1000.0 ? 24.0 / re * (1.0 + 0.15 * std::pow(re, 0.687)) : 0.44;
    return 0.75 * cd * r * phi * (1.0 - phi) * slip / std::pow(1.0 - phi, 2.65);
}

// Central difference of f at x with step h.
inline double central_difference(const std::function<double(double)>& f, double x, double h) {
    return (f(x + h) - f(x - h)) / (2.0 * h);
}

// Relative closeness with an absolute floor.
inline bool close(double a, double b, double rel, double abs_floor = 0.0) {
    return std::fabs(a - b) <= rel * std::fmax(std::fabs(a), std::fabs(b)) + abs_floor;
}

}  // namespace ref
