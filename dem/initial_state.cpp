#include "dem/initial_state.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/errors.hpp"
#include "dem/contact_law.hpp"
#include "dem/neighbor_list.hpp"

namespace bedwave::dem {

namespace {

double uniform(std::mt19937_64& rng) {
    // 53 random bits in [0, 1): portable, unlike std::uniform_real_distribution's algorithm.
    return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

double gaussian(std::mt19937_64& rng) {
    // Box-Muller (portable across standard libraries).
    double u1 = uniform(rng);
    while (u1 <= 0.0) u1 = uniform(rng);
    const double u2 = uniform(rng);
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
}

// Harmonic repulsion forces and the largest overlap.
double repulsion(const ParticleState& s, const PeriodicBox& box, const NeighborList& nl,
                 std::vector<double>& f) {
    const std::size_t n = s.size();
    std::fill(f.begin(), f.end(), 0.0);
    double worst = 0.0;
    const auto* start = nl.row_start();
    const auto* partner = nl.partner();
    for (std::size_t i = 0; i < n; ++i)
        for (std::uint32_t k = start[i]; k < start[i + 1]; ++k) {
            const std::uint32_t j = partner[k];
            double dx = s.x[i] - s.x[j], dy = s.y[i] - s.y[j], dz = s.z[i] - s.z[j];
            box.minimum_image<false>(dx, dy, dz);
            const double r2 = dx * dx + dy * dy + dz * dz;
            if (r2 >= 1.0) continue;
            const double r = std::sqrt(r2);
            const double ov = 1.0 - r;
            worst = std::max(worst, ov);
            const double g = ov / std::max(r, 1e-12);
            f[3 * i] += g * dx;
            f[3 * i + 1] += g * dy;
            f[3 * i + 2] += g * dz;
            f[3 * j] -= g * dx;
            f[3 * j + 1] -= g * dy;
            f[3 * j + 2] -= g * dz;
        }
    return worst;
}

}  // namespace

long relax_overlaps(ParticleState& s, const PeriodicBox& box_in, double max_overlap) {
    PeriodicBox box = box_in;
    box.shear_rate = 0.0;
    box.offset = 0.0;
    const std::size_t n = s.size();
    if (n < 2) return 0;
    NeighborList nl;
    const double skin = 0.3;
    nl.configure(box, 1.0, skin, false);
    nl.build(s, box);
    std::vector<double> f(3 * n), v(3 * n, 0.0), disp(3 * n, 0.0);
    // FIRE with its published parameters; unit mass and stiffness.
    const double dt_max = 0.3, f_inc = 1.1, f_dec = 0.5, a_start = 0.1, f_a = 0.99;
    double dt = 0.05, a = a_start;
    int since_negative = 0;
    double worst = repulsion(s, box, nl, f);
    const long max_iter = 200000;
    long it = 0;
    for (; it < max_iter && worst >= max_overlap; ++it) {
        double p = 0.0, fn2 = 0.0, vn2 = 0.0;
        for (std::size_t k = 0; k < 3 * n; ++k) {
            p += f[k] * v[k];
            fn2 += f[k] * f[k];
            vn2 += v[k] * v[k];
        }
        if (p > 0.0) {
            const double mix = fn2 > 0.0 ? a * std::sqrt(vn2 / fn2) : 0.0;
            for (std::size_t k = 0; k < 3 * n; ++k) v[k] = (1.0 - a) * v[k] + mix * f[k];
            if (++since_negative > 5) {
                dt = std::min(dt * f_inc, dt_max);
                a *= f_a;
            }
        } else {
            since_negative = 0;
            dt *= f_dec;
            a = a_start;
            std::fill(v.begin(), v.end(), 0.0);
        }
        // Semi-implicit Euler step, as in FIRE.
        double max_d2 = 0.0;
        for (std::size_t i = 0; i < n; ++i) {
            double* vi = &v[3 * i];
            for (int d = 0; d < 3; ++d) vi[d] += dt * f[3 * i + d];
            s.x[i] += dt * vi[0];
            s.y[i] += dt * vi[1];
            s.z[i] += dt * vi[2];
            double dummy = 0.0;
            box.wrap(s.x[i], s.y[i], s.z[i], dummy);
            for (int d = 0; d < 3; ++d) disp[3 * i + d] += dt * vi[d];
            max_d2 =
                std::max(max_d2, disp[3 * i] * disp[3 * i] + disp[3 * i + 1] * disp[3 * i + 1] +
                                     disp[3 * i + 2] * disp[3 * i + 2]);
        }
        if (nl.needs_rebuild(std::sqrt(max_d2), 0.0)) {
            nl.build(s, box);
            std::fill(disp.begin(), disp.end(), 0.0);
        }
        worst = repulsion(s, box, nl, f);
    }
    if (worst >= max_overlap) {
        throw RunError("initial state: could not relax the overlaps below " +
                       std::to_string(max_overlap) + " in " + std::to_string(max_iter) +
                       " FIRE iterations (largest overlap " + std::to_string(worst) +
                       "); the volume fraction is too close to random close packing");
    }
    return it;
}

void assign_velocities(ParticleState& s, double temperature, std::mt19937_64& rng) {
    const std::size_t n = s.size();
    if (n == 0) return;
    double mean[3] = {0, 0, 0};
    for (std::size_t i = 0; i < n; ++i) {
        s.vx[i] = gaussian(rng);
        s.vy[i] = gaussian(rng);
        s.vz[i] = gaussian(rng);
        mean[0] += s.vx[i];
        mean[1] += s.vy[i];
        mean[2] += s.vz[i];
    }
    for (double& m : mean) m /= static_cast<double>(n);
    double sum2 = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        s.vx[i] -= mean[0];
        s.vy[i] -= mean[1];
        s.vz[i] -= mean[2];
        sum2 += s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i] + s.vz[i] * s.vz[i];
    }
    const double scale = (temperature > 0.0 && sum2 > 0.0)
                             ? std::sqrt(3.0 * static_cast<double>(n) * temperature / sum2)
                             : 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        s.vx[i] *= scale;
        s.vy[i] *= scale;
        s.vz[i] *= scale;
        s.wx[i] = s.wy[i] = s.wz[i] = 0.0;
    }
}

ParticleState make_initial_state(const Scene& scene, const PeriodicBox& box, std::size_t n,
                                 std::mt19937_64& rng) {
    const std::string& kind = scene.dem.initial_state;
    ParticleState s;
    s.resize(n);
    if (kind == "random" || kind == "wave") {
        for (std::size_t i = 0; i < n; ++i) {
            s.x[i] = box.lx * uniform(rng);
            s.y[i] = box.ly * uniform(rng);
            if (kind == "random") {
                s.z[i] = box.lz * uniform(rng);
            } else {
                // Rejection sampling of density 1 + 0.5 cos(2 pi z/L_z) (max 1.5).
                double z;
                do {
                    z = box.lz * uniform(rng);
                } while (1.5 * uniform(rng) > 1.0 + 0.5 * std::cos(2.0 * kPi * z / box.lz));
                s.z[i] = z;
            }
        }
        relax_overlaps(s, box, kRelaxedOverlap);
    } else if (kind == "plug") {
        // The slab is relaxed in its own periodic box of height H (so it is dense everywhere)
        // and then placed in the full box, where its top face borders the void.
        const double h = static_cast<double>(n) * kMass / (box.lx * box.ly * kPlugStartPhi);
        if (h > box.lz - 1.0) {  // the void must keep the slab's faces apart
            throw InputError("dem.initial_state", "\"plug\"",
                             "a slab at phi 0.60 that fits the box (phi_avg < 0.60)");
        }
        PeriodicBox slab = box;
        slab.lz = h;
        for (std::size_t i = 0; i < n; ++i) {
            s.x[i] = box.lx * uniform(rng);
            s.y[i] = box.ly * uniform(rng);
            s.z[i] = h * uniform(rng);
        }
        relax_overlaps(s, slab, kRelaxedOverlap);
    } else {
        throw InputError("dem.initial_state", "\"" + kind + "\"",
                         "\"random\" | \"plug\" | \"wave\"");
    }
    assign_velocities(s, scene.dem.initial_temperature, rng);
    if (box.shear_rate != 0.0) {
        for (std::size_t i = 0; i < n; ++i) s.vx[i] += box.mean_flow_x(s.y[i]);
    }
    return s;
}

}  // namespace bedwave::dem
