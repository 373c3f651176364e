// Normal slot: the linear (Hookean) spring, F = k_n Delta_n along n for an overlap Delta_n > 0
// (SPEC 2.1, paper eq. [normal]; LAMMPS GRANULAR's `hooke`).
//
// A normal model gives the elastic force at an overlap and the energy stored in it (the
// potential-energy observer). The damping slot adds the dissipative part.
#pragma once

#include <string_view>

#include "dem/contact_law.hpp"

namespace bedwave::dem {

struct HookeNormal {
    static constexpr std::string_view kName = "hooke";
    double k_n;

    explicit HookeNormal(const ContactParams& p) : k_n(p.k_n) {}

    // Elastic force along +n (repulsive positive) at overlap > 0.
    double force(double overlap) const { return k_n * overlap; }
    // Spring energy (1/2) k_n Delta_n^2.
    double energy(double overlap) const { return 0.5 * k_n * overlap * overlap; }
};

}  // namespace bedwave::dem
