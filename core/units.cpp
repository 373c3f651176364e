#include "core/units.hpp"

#include <cmath>
#include <sstream>
#include <string>

#include "core/errors.hpp"

namespace bedwave::units {

namespace {

constexpr double kPi = 3.14159265358979323846;

std::string fmt(double x) {
    std::ostringstream s;
    s.precision(17);
    s << x;
    return s.str();
}

void require_positive(const char* key, double x) {
    if (!(std::isfinite(x) && x > 0.0)) throw InputError(key, fmt(x), "finite and > 0");
}

void require_non_negative(const char* key, double x) {
    if (!(std::isfinite(x) && x >= 0.0)) throw InputError(key, fmt(x), "finite and >= 0");
}

}  // namespace

Scales scales(double d_p, double rho_s, double g) {
    require_positive("d_p", d_p);
    require_positive("rho_s", rho_s);
    require_positive("g", g);
    Scales s;
    s.length = d_p;
    s.time = std::sqrt(d_p / g);
    s.velocity = std::sqrt(g * d_p);
    s.density = rho_s;
    s.mass = rho_s * d_p * d_p * d_p;
    s.force = s.mass * g;
    s.stress = rho_s * g * d_p;
    s.temperature = g * d_p;
    s.viscosity = s.stress * s.time;
    s.stiffness = rho_s * g * d_p * d_p;
    s.drag = rho_s / s.time;
    return s;
}

Dimensionless to_dimensionless(const Dimensional& d) {
    require_positive("mu_g", d.mu_g);
    require_positive("k_n", d.k_n);
    require_non_negative("hamaker", d.hamaker);
    // The cohesion inputs are needed only for a Bond number: delta* alone gives delta, A needs
    // delta*, and neither leaves Bo = 0 and delta unset (NaN).
    if (d.hamaker > 0.0 || d.delta_star != 0.0) require_positive("delta_star", d.delta_star);
    const Scales s = scales(d.d_p, d.rho_s, d.g);
    Dimensionless q;
    q.stiffness = d.k_n / s.stiffness;
    q.stokes = s.viscosity / d.mu_g;
    q.min_separation = d.delta_star > 0.0 ? d.delta_star / d.d_p : std::nan("");
    // Bo = A / (4 pi rho_s g d_p^2 delta*^2): van der Waals force at contact over the weight.
    q.bond_number =
        d.hamaker > 0.0 ? d.hamaker / (4.0 * kPi * s.stiffness * d.delta_star * d.delta_star) : 0.0;
    return q;
}

Dimensional to_dimensional(const Dimensionless& q, double d_p, double rho_s, double g) {
    require_positive("stiffness", q.stiffness);
    require_positive("stokes", q.stokes);
    require_positive("min_separation", q.min_separation);
    require_non_negative("bond_number", q.bond_number);
    const Scales s = scales(d_p, rho_s, g);
    Dimensional d;
    d.d_p = d_p;
    d.rho_s = rho_s;
    d.g = g;
    d.k_n = q.stiffness * s.stiffness;
    d.mu_g = s.viscosity / q.stokes;
    d.delta_star = q.min_separation * d_p;
    d.hamaker = q.bond_number * 4.0 * kPi * s.stiffness * d.delta_star * d.delta_star;
    return d;
}

double collision_time(double stiffness, double restitution) {
    require_positive("stiffness", stiffness);
    if (!(restitution > 0.0 && restitution <= 1.0)) {
        throw InputError("restitution", fmt(restitution), "(0, 1]");
    }
    const double m_eff = kPi / 12.0;  // m/2 with m = pi/6
    // 1/alpha^2 = (ln e / pi)^2; zero for e = 1 (no damping).
    const double ln_e = std::log(restitution);
    const double inv_alpha2 = (ln_e / kPi) * (ln_e / kPi);
    const double omega_d = std::sqrt((stiffness / m_eff) / (1.0 + inv_alpha2));
    return kPi / omega_d;
}

double collision_time_seconds(const Dimensional& d, double restitution) {
    require_positive("k_n", d.k_n);
    const Scales s = scales(d.d_p, d.rho_s, d.g);
    return collision_time(d.k_n / s.stiffness, restitution) * s.time;
}

}  // namespace bedwave::units
