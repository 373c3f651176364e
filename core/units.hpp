// Conversion between dimensional inputs (SI) and the dimensionless groups bedwave works in
// (SPEC section 1; paper Sec. "Nondimensionalization", label nondim).
//
// Scales: density rho_s, length d_p, velocity sqrt(g d_p), time sqrt(d_p/g). Hence
//   k_n*   = k_n / (rho_s g d_p^2)                      spring stiffness
//   St     = rho_s g^(1/2) d_p^(3/2) / mu_g             Stokes number
//   delta  = delta* / d_p                               scaled minimum separation
//   Bo     = A / (4 pi rho_s g d_p^2 delta*^2)          cohesive Bond number
// Bo is the van der Waals force at contact, A d_p / (24 delta*^2) (Hamaker, r = d_p/2), over
// the particle weight rho_s g pi d_p^3 / 6. The paper prints Bo with the dimensionless delta in
// the denominator, which is not dimensionless; SPEC 2.2 fixes it to the dimensional delta*.
//
// Conversion happens only at the edges (scene input, report): everything inside is
// dimensionless (STYLE.md, Data).
#pragma once

namespace bedwave::units {

// Dimensional inputs, SI units.
struct Dimensional {
    double d_p = 0.0;         // particle diameter [m]
    double rho_s = 0.0;       // particle density [kg/m^3]
    double mu_g = 0.0;        // gas viscosity [Pa s]
    double k_n = 0.0;         // normal spring stiffness [N/m]
    double hamaker = 0.0;     // Hamaker constant A [J]; 0 = no cohesion
    double delta_star = 0.0;  // minimum separation distance delta* [m]
    double g = 9.81;          // gravitational acceleration [m/s^2]
};

// The dimensionless groups of the scene (particles.stiffness, gas.stokes,
// particles.bond_number, particles.min_separation).
struct Dimensionless {
    double stiffness = 0.0;       // k_n*
    double stokes = 0.0;          // St
    double bond_number = 0.0;     // Bo
    double min_separation = 0.0;  // delta (NaN from to_dimensionless without delta*)
};

// Characteristic scales: multiply a dimensionless value by the scale to get SI.
struct Scales {
    double length = 0.0;       // d_p [m]
    double time = 0.0;         // sqrt(d_p/g) [s]
    double velocity = 0.0;     // sqrt(g d_p) [m/s]
    double density = 0.0;      // rho_s [kg/m^3]
    double mass = 0.0;         // rho_s d_p^3 [kg] (a particle has mass pi/6 of it)
    double force = 0.0;        // rho_s g d_p^3 [N]
    double stress = 0.0;       // rho_s g d_p [Pa] (density x velocity^2)
    double temperature = 0.0;  // g d_p [m^2/s^2] (granular temperature, velocity^2)
    double viscosity = 0.0;    // rho_s g^(1/2) d_p^(3/2) [Pa s] (stress x time; St = this/mu_g)
    double stiffness = 0.0;    // rho_s g d_p^2 [N/m]
    double drag = 0.0;         // rho_s sqrt(g/d_p) [kg/(m^3 s)] (beta)
};

// Scales for a particle of diameter d_p and density rho_s under gravity g.
// Throws InputError naming the argument unless all three are finite and > 0.
Scales scales(double d_p, double rho_s, double g = 9.81);

// Dimensional -> dimensionless. Throws InputError naming the field if d_p, rho_s, mu_g, k_n,
// delta_star or g is not finite and > 0, or hamaker is not finite and >= 0.
Dimensionless to_dimensionless(const Dimensional& d);

// Dimensionless -> dimensional for a chosen particle (d_p, rho_s) and gravity g: the inverse
// of to_dimensionless. Throws InputError naming the field for stiffness, stokes or
// min_separation not finite and > 0, or bond_number not finite and >= 0.
Dimensional to_dimensional(const Dimensionless& q, double d_p, double rho_s, double g = 9.81);

// True contact duration of a head-on collision of the linear spring-dashpot law (SPEC 2.1),
// dimensionless (time unit sqrt(d_p/g)):
//   t_c = pi / omega_d, omega_d = sqrt((k_n/m*) / (1 + 1/alpha^2)), alpha = pi / ln e,
//   m* = m/2 = pi/12.
// e = 1 gives the undamped half period pi sqrt(m*/k_n). Throws InputError unless k_n > 0 and
// e in (0, 1].
double collision_time(double stiffness, double restitution);

// The same contact duration in seconds for dimensional inputs (uses d.k_n, d.d_p, d.rho_s, d.g).
double collision_time_seconds(const Dimensional& d, double restitution);

}  // namespace bedwave::units
