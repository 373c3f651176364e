// The contact constants of the linear spring-dashpot law (SPEC 2.1) and the particle count and
// time step that follow from them: the one definition for the scene's [derived] values
// (core/scene.cpp derive()) and the DEM (dem/contact_law.cpp, dem/engine.cpp, the LAMMPS
// backend). It lives in core because core may not include dem; the DEM re-exports the names in
// dem/contact_law.hpp. Equal spheres of diameter 1 and density 1 (SPEC section 1).
//
// The expressions and their order are those the DEM has always used: results (summary.json,
// the written scene) depend on them to the last bit.
#pragma once

#include <array>
#include <cmath>

namespace bedwave::contact {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kMass = kPi / 6.0;         // particle mass = volume (rho_s = 1, d = 1)
inline constexpr double kInertia = kMass / 10.0;   // I = m d^2 / 10 for a solid sphere
inline constexpr double kReducedMass = kMass / 2;  // m* of two equal spheres

// gamma_n = 2 sqrt(m* k_n)(-ln e)/sqrt(pi^2 + ln^2 e): the damping that gives restitution e
// exactly for the linear spring-dashpot; 0 for e >= 1.
inline double damping_for_restitution(double k_n, double e) {
    if (e >= 1.0) return 0.0;
    const double ln_e = std::log(e);
    return 2.0 * std::sqrt(kReducedMass * k_n) * (-ln_e) / std::sqrt(kPi * kPi + ln_e * ln_e);
}

// k_t = 2 k_n (1 - nu_P)/(2 - nu_P).
inline double tangential_stiffness(double k_n, double poisson) {
    return 2.0 * k_n * (1.0 - poisson) / (2.0 - poisson);
}

// t_c = pi/omega_d, omega_d = sqrt(k_n/m* - (gamma_n/(2 m*))^2): the true contact duration.
inline double collision_time(double k_n, double gamma_n) {
    const double g = gamma_n / (2.0 * kReducedMass);
    return kPi / std::sqrt(k_n / kReducedMass - g * g);
}

// The van der Waals force at (and inside) the minimum separation, the largest of the law of
// SPEC 2.2: Bo is that force over the particle weight m g = pi/6.
inline double cohesion_force_at_contact(double bond_number) {
    return bond_number * kMass;
}

// N = round(phi_avg V / (pi/6)) in a box of edges `size`.
inline long long particle_count(const std::array<double, 3>& size, double phi_avg) {
    const double v = size[0] * size[1] * size[2];
    return std::llround(phi_avg * v / kMass);
}

// dt = dt_factor t_c.
inline double time_step(double dt_factor, double t_collision) {
    return dt_factor * t_collision;
}

}  // namespace bedwave::contact
