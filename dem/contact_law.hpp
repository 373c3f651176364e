// Pair interaction of two equal soft spheres (diameter 1, mass pi/6): Hookean normal
// spring-dashpot with a Cundall-Strack tangential spring and Coulomb cap (SPEC 2.1, paper eq.
// [normal]) plus van der Waals cohesion with a minimum separation (SPEC 2.2).
//
// ContactParams holds the derived constants (computed and checked once, derive()). The law
// itself is composed of one sub-model per slot (normal, damping, tangential, cohesion), each in
// its own file in dem/contact/; dem/contact/evaluator.hpp composes them into the evaluator the
// pair loop is templated on, dem/contact/models.hpp lists them and picks them for a scene.
#pragma once

#include "core/contact_formulas.hpp"
#include "core/scene.hpp"

namespace bedwave::dem {

// The constants and formulas are defined once in core/contact_formulas.hpp (the scene's
// [derived] values use them too).
using contact::kInertia;
using contact::kMass;
using contact::kPi;
using contact::kReducedMass;

struct ContactParams {
    double k_n = 0.0;
    double gamma_n = 0.0;  // 2 sqrt(m* k_n)(-ln e)/sqrt(pi^2 + ln^2 e)
    double k_t = 0.0;      // 2 k_n (1 - nu_P)/(2 - nu_P)
    double mu = 0.0;
    bool clamp_normal = false;
    double cohesion_force = 0.0;  // Bo pi/6: force at (and inside) the minimum separation
    double delta = 0.0;           // minimum separation
    double s_cut = 0.0;           // cohesion cut-off gap, 100 delta (0 without cohesion)
    double t_collision = 0.0;     // pi/omega_d, the true contact duration of the linear law

    bool friction() const { return mu > 0.0; }
    bool cohesion() const { return cohesion_force > 0.0; }
    // Interaction range between centres: contact (1) or the cohesion cut-off (1 + s_cut).
    double cutoff() const { return 1.0 + s_cut; }

    // Range-checks the particle section (InputError naming the key) and precomputes.
    static ContactParams derive(const ParticlesConfig& p);
};

using contact::collision_time;           // t_c = pi/omega_d (SPEC 2.1)
using contact::damping_for_restitution;  // gamma_n for restitution e (SPEC 2.1)

}  // namespace bedwave::dem
