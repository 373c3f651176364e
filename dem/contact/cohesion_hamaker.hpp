// Cohesion slot: van der Waals attraction of two spheres with a minimum separation (SPEC 2.2,
// paper Sec. II.A): along -n, F_c(s) = Bo (pi/6) min(1, (delta/s)^2) at the surface gap
// s = r - 1 (also while overlapping), cut off at s_cut = 100 delta where it has fallen to 1e-4
// of the contact value (ContactParams::cutoff() gives the lists that range; the pair loop skips
// pairs beyond it).
//
// A cohesion model adds its (signed) force along +n to fn, for any pair inside the cut-off.
#pragma once

#include <string_view>

#include "dem/contact_law.hpp"

namespace bedwave::dem {

struct HamakerCohesion {
    static constexpr std::string_view kName = "hamaker";
    double force_at_contact;  // Bo pi/6
    double delta;             // minimum separation

    explicit HamakerCohesion(const ContactParams& p)
        : force_at_contact(p.cohesion_force), delta(p.delta) {}

    void add(double r, double& fn) const {
        const double s = r - 1.0;
        double fcoh = force_at_contact;
        if (s > delta) {
            const double q = delta / s;
            fcoh *= q * q;
        }
        fn -= fcoh;
    }
};

}  // namespace bedwave::dem
