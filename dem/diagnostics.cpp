#include "dem/diagnostics.hpp"

#include <cmath>

#include "core/errors.hpp"
#include "core/format.hpp"
#include "dem/contact_law.hpp"

namespace bedwave::dem {

std::array<double, 9> pair_virial(const std::vector<PairForce>& pairs) {
    std::array<double, 9> vir{};
    for (const auto& pf : pairs)
        for (std::size_t a = 0; a < 3; ++a)
            for (std::size_t b = 0; b < 3; ++b) vir[3 * a + b] += pf.l[a] * pf.f[b];
    return vir;
}

BoxStats box_stats(const ParticleState& s, const PeriodicBox& box,
                   const std::array<double, 9>& virial, double potential_energy) {
    BoxStats st;
    const std::size_t n = s.size();
    if (n == 0) return st;
    double mean[3] = {0, 0, 0}, ke = 0, kr = 0;
    for (std::size_t p = 0; p < n; ++p) {
        mean[0] += s.vx[p] - box.mean_flow_x(s.y[p]);
        mean[1] += s.vy[p];
        mean[2] += s.vz[p];
        ke += s.vx[p] * s.vx[p] + s.vy[p] * s.vy[p] + s.vz[p] * s.vz[p];
        kr += s.wx[p] * s.wx[p] + s.wy[p] * s.wy[p] + s.wz[p] * s.wz[p];
        st.momentum[0] += kMass * s.vx[p];
        st.momentum[1] += kMass * s.vy[p];
        st.momentum[2] += kMass * s.vz[p];
    }
    const double inv_n = 1.0 / static_cast<double>(n);
    for (double& m : mean) m *= inv_n;
    std::array<double, 9> kin{};
    for (std::size_t p = 0; p < n; ++p) {
        const double c[3] = {s.vx[p] - box.mean_flow_x(s.y[p]) - mean[0], s.vy[p] - mean[1],
                             s.vz[p] - mean[2]};
        for (std::size_t a = 0; a < 3; ++a)
            for (std::size_t b = 0; b < 3; ++b) kin[3 * a + b] += c[a] * c[b];
    }
    st.kinetic_translational = 0.5 * kMass * ke;
    st.kinetic_energy = st.kinetic_translational + 0.5 * kInertia * kr;
    st.temperature = (kin[0] + kin[4] + kin[8]) * inv_n / 3.0;
    const double inv_v = 1.0 / box.volume();
    for (std::size_t k = 0; k < 9; ++k) st.stress[k] = (kMass * kin[k] + virial[k]) * inv_v;
    st.pressure = (st.stress[0] + st.stress[4] + st.stress[8]) / 3.0;
    st.potential_energy = potential_energy;
    return st;
}

std::string blow_up_message(const BlowUp& b) {
    const std::string where = "DEM blow-up " + (b.source.empty() ? "" : "(" + b.source + ") ") +
                              "at step " + std::to_string(b.step) + " (t = " + shortest(b.t) +
                              ", dt = " + shortest(b.dt) + "): ";
    switch (b.cause) {
        case BlowUp::Cause::Speed:
            if (!std::isfinite(b.speed)) {
                return where + "particle " + std::to_string(b.particle) +
                       " has a non-finite velocity; likely cause: an unstable time step "
                       "(reduce dem.dt_factor) or an invalid initial state";
            }
            return where + "particle " + std::to_string(b.particle) +
                   " moves at |v| = " + shortest(b.speed) + ", more than 0.1 d_p per step (bound " +
                   shortest(0.1 / b.dt) +
                   "); likely cause: dem.dt_factor too large for these velocities, or "
                   "energy injected by an unstable force (gas drag with too small "
                   "gas.stokes for this dt)";
        case BlowUp::Cause::Overlap:
            return where + "particles " + std::to_string(b.i) + " and " + std::to_string(b.j) +
                   " overlap by " + shortest(b.overlap) +
                   " d_p (> 0.5); likely cause: particles.stiffness too low for the "
                   "impact speeds, or dem.dt_factor too large";
        case BlowUp::Cause::PhiOne:
            return where +
                   "the coarse-grained volume fraction reached 1 at a particle; "
                   "likely cause: a collapsed packing (check particles.stiffness) or a "
                   "coupling grid finer than a particle (dem.coupling_dz, "
                   "dem.coupling_width)";
        case BlowUp::Cause::Unknown:
            break;
    }
    return where + "unknown cause";
}

void throw_blow_up(const BlowUp& b) {
    throw RunError(blow_up_message(b));
}

std::optional<BlowUp> find_blow_up(const ParticleState& s, const std::vector<PairForce>& pairs,
                                   bool phi_reached_one, long long step, double t, double dt) {
    BlowUp b;
    b.step = step;
    b.t = t;
    b.dt = dt;
    const double bound = 0.1 / dt;
    for (std::size_t p = 0; p < s.size(); ++p) {
        const double v = std::sqrt(s.vx[p] * s.vx[p] + s.vy[p] * s.vy[p] + s.vz[p] * s.vz[p]);
        if (!std::isfinite(v) || v > bound) {
            b.cause = BlowUp::Cause::Speed;
            b.particle = p;
            b.speed = v;
            return b;
        }
    }
    double worst = 0.5;
    for (const auto& pf : pairs) {
        const double d = std::sqrt(pf.l[0] * pf.l[0] + pf.l[1] * pf.l[1] + pf.l[2] * pf.l[2]);
        if (1.0 - d > worst) {
            worst = 1.0 - d;
            b.cause = BlowUp::Cause::Overlap;
            b.i = pf.i;
            b.j = pf.j;
            b.overlap = worst;
        }
    }
    if (b.cause == BlowUp::Cause::Overlap) return b;
    if (phi_reached_one) {
        b.cause = BlowUp::Cause::PhiOne;
        return b;
    }
    return std::nullopt;
}

}  // namespace bedwave::dem
