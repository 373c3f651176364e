// Synthetic particle snapshots of a travelling wave for the observer tests (no DEM engine):
// stratified positions with density proportional to P(z - c t), velocities u_z(z - c t) plus
// a deterministic +-a fluctuation in every component, and soft-sphere pair forces of the
// overlapping pairs.
#pragma once

#include <cmath>
#include <functional>
#include <numbers>
#include <random>
#include <vector>

#include "dem/rdf.hpp"
#include "dem/state.hpp"

namespace bedwave::test {

struct SyntheticWave {
    dem::BoxGeometry box;
    std::function<double(double)> density;  // P(z), any positive periodic function
    std::function<double(double)> u_z;      // u_z(z)
    double speed = 0.3;
    double fluctuation = 0.1;  // a: T_aa = a^2
    std::size_t particles = 1000;
    unsigned seed = 1;

    dem::ParticleState at(double t) const {
        // Inverse CDF of P on a fine table, evaluated at stratified quantiles (i + 0.5)/N.
        const int table = 20000;
        const double L = box.L[2];
        std::vector<double> cdf(table + 1, 0.0);
        for (int q = 0; q < table; ++q) cdf[q + 1] = cdf[q] + density((q + 0.5) * L / table);
        std::mt19937_64 rng(seed);
        std::uniform_real_distribution<double> u(0.0, 1.0);
        dem::ParticleState s;
        s.resize(particles);
        int q = 0;
        for (std::size_t i = 0; i < particles; ++i) {
            const double target = (i + 0.5) / particles * cdf[table];
            while (cdf[q + 1] < target) ++q;
            const double z0 = (q + (target - cdf[q]) / (cdf[q + 1] - cdf[q])) * L / table;
            double z = std::fmod(z0 + speed * t, L);
            if (z < 0) z += L;
            s.x[i] = box.L[0] * u(rng);
            s.y[i] = box.L[1] * u(rng);
            s.z[i] = z;
            const double sx = (i & 1) ? 1.0 : -1.0, sy = (i & 2) ? 1.0 : -1.0,
                         sz = (i & 4) ? 1.0 : -1.0;
            s.vx[i] = fluctuation * sx;
            s.vy[i] = fluctuation * sy;
            s.vz[i] = u_z(z0) + fluctuation * sz;
        }
        return s;
    }

    // Linear repulsion k (1 - r) along the line of centres for every overlapping pair.
    static std::vector<dem::PairForce> pairs(const dem::ParticleState& s, const dem::BoxGeometry& b,
                                             double k = 100.0) {
        std::vector<dem::PairForce> out;
        dem::for_each_neighbour(
            s, b, 1.0, [&](std::uint32_t i, std::uint32_t j, double dx, double dy, double dz) {
                if (i > j) return;
                const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
                const double f = k * (1.0 - r) / r;
                out.push_back({i, j, {dx, dy, dz}, {f * dx, f * dy, f * dz}, true});
            });
        return out;
    }
};

}  // namespace bedwave::test
