// Helpers shared by the dem_* tests: small scenes and hand-placed particle states.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/scene.hpp"
#include "dem/engine.hpp"
#include "dem/run.hpp"
#include "dem/state.hpp"

namespace bedwave::dem::test {

// A scene with the gas and gravity off, one thread, in a cube of edge L.
inline Scene dry_scene(double L = 10.0, double e = 0.9, double mu = 0.0, double k_n = 2e5) {
    Scene s;
    s.gas.enabled = false;
    s.box.gravity = 0.0;
    s.box.size = {L, L, L};
    s.particles.restitution = e;
    s.particles.friction = mu;
    s.particles.stiffness = k_n;
    s.dem.threads = 1;
    return s;
}

// Two particles, centres `gap + 1` apart in x and dy apart in y, approaching with relative
// velocity (-v_n, v_t, 0) of particle 1 relative to particle 0 (v_n > 0 closes the gap).
inline ParticleState pair_state(double L, double gap, double v_n, double v_t, double dy = 0.0) {
    ParticleState p;
    p.resize(2);
    const double c = 0.5 * L, h = 0.5 * (1.0 + gap);
    p.x = {c - h, c + h};
    p.y = {c - 0.5 * dy, c + 0.5 * dy};
    p.z = {c, c};
    p.vx = {0.5 * v_n, -0.5 * v_n};
    p.vy = {-0.5 * v_t, 0.5 * v_t};
    return p;
}

// Particle arrays reordered by id (the engine renumbers particles in space at list rebuilds).
inline std::vector<double> by_id(const ParticleState& s, const ParticleArray& v) {
    std::vector<double> out(v.size());
    for (std::size_t k = 0; k < v.size(); ++k) out[s.id[k]] = v[k];
    return out;
}

// Two states equal bit for bit, numbering included.
inline bool bit_equal(const ParticleState& a, const ParticleState& b) {
    return a.id == b.id && a.x == b.x && a.y == b.y && a.z == b.z && a.vx == b.vx && a.vy == b.vy &&
           a.vz == b.vz && a.wx == b.wx && a.wy == b.wy && a.wz == b.wz;
}

// A resumed run_dem equals the continuous one bit for bit: its box time series, the means over
// the window and the step count.
inline void expect_same_run(const DemRunResult& resumed, const DemRunResult& cont) {
    EXPECT_EQ(resumed.timeseries.t, cont.timeseries.t);
    EXPECT_EQ(resumed.timeseries.temperature, cont.timeseries.temperature);
    EXPECT_EQ(resumed.timeseries.pressure, cont.timeseries.pressure);
    EXPECT_EQ(resumed.timeseries.superficial_velocity, cont.timeseries.superficial_velocity);
    EXPECT_EQ(resumed.superficial_velocity, cont.superficial_velocity);
    EXPECT_EQ(resumed.box_average.temperature, cont.box_average.temperature);
    EXPECT_EQ(resumed.steps, cont.steps);
}

}  // namespace bedwave::dem::test
