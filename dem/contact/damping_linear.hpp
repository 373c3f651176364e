// Damping slot: the linear dashpot, F = F_elastic - gamma_n v_n with v_n = (v_i - v_j).n
// (negative on approach, so the dashpot opposes it), gamma_n = 2 sqrt(m* k_n)(-ln e) /
// sqrt(pi^2 + ln^2 e) for an exact restitution e with the Hooke spring (SPEC 2.1; LAMMPS
// GRANULAR's `velocity` damping). With particles.clamp_normal the sum is clamped at 0 (no
// attraction from the dashpot while the spheres separate; e is then no longer exact).
//
// A damping model turns the normal model's elastic force into the normal contact force (the
// one the Coulomb cap of the tangential slot uses); it sees the overlap too, for laws whose
// coefficient depends on it (Tsuji's for Hertz).
#pragma once

#include <string_view>

#include "dem/contact_law.hpp"

namespace bedwave::dem {

struct LinearDamping {
    static constexpr std::string_view kName = "linear";
    double gamma_n;
    bool clamp_normal;

    explicit LinearDamping(const ContactParams& p)
        : gamma_n(p.gamma_n), clamp_normal(p.clamp_normal) {}

    // Normal contact force along +n from the elastic force, at overlap > 0 and normal velocity
    // vn. One expression with the spring: f_elastic - gamma_n vn, the order the golden files and
    // the LAMMPS cross-check were made with.
    double force(double f_elastic, double /*overlap*/, double vn) const {
        double fc = f_elastic - gamma_n * vn;
        if (clamp_normal && fc < 0.0) fc = 0.0;
        return fc;
    }
};

}  // namespace bedwave::dem
