#include "dem/contact_law.hpp"

#include <cstdio>
#include <string>

#include "core/errors.hpp"
#include "core/format.hpp"

namespace bedwave::dem {

ContactParams ContactParams::derive(const ParticlesConfig& c) {
    if (!(c.restitution > 0.0 && c.restitution <= 1.0))
        throw InputError("particles.restitution", shortest(c.restitution), "(0, 1]");
    if (!(c.friction >= 0.0)) throw InputError("particles.friction", shortest(c.friction), ">= 0");
    if (!(c.poisson >= 0.0 && c.poisson < 0.5))
        throw InputError("particles.poisson", shortest(c.poisson), "[0, 0.5)");
    if (!(c.stiffness > 0.0)) throw InputError("particles.stiffness", shortest(c.stiffness), "> 0");
    if (!(c.bond_number >= 0.0))
        throw InputError("particles.bond_number", shortest(c.bond_number), ">= 0");
    if (!(c.min_separation > 0.0))
        throw InputError("particles.min_separation", shortest(c.min_separation), "> 0");
    ContactParams p;
    p.k_n = c.stiffness;
    p.gamma_n = damping_for_restitution(c.stiffness, c.restitution);
    p.k_t = contact::tangential_stiffness(c.stiffness, c.poisson);
    p.mu = c.friction;
    p.clamp_normal = c.clamp_normal;
    p.cohesion_force = contact::cohesion_force_at_contact(c.bond_number);
    p.delta = c.min_separation;
    // F_c(s_cut) = 1e-4 F_c(delta) at s_cut = 100 delta; none without cohesion.
    p.s_cut = c.bond_number > 0.0 ? 100.0 * c.min_separation : 0.0;
    p.t_collision = collision_time(p.k_n, p.gamma_n);
    return p;
}

}  // namespace bedwave::dem
