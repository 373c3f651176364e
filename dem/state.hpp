// The particle state and the per-pair force record: the interface between the DEM engine
// (dem/engine*) and the observers (dem/observers*, coarse graining, wave frame).
// Structure of arrays, one contiguous array per field (STYLE.md, Data).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace bedwave::dem {

struct ParticleState {
    // Positions wrapped into [0, L) in every direction, velocities, angular velocities.
    std::vector<double> x, y, z;
    std::vector<double> vx, vy, vz;
    std::vector<double> wx, wy, wz;
    // Permanent label of each particle: the engine reorders particles in space (for cache
    // locality and thread locality) at neighbour-list rebuilds, so index k is not the same
    // particle over time; id[k] is. Filled 0..n-1 by resize().
    std::vector<std::uint32_t> id;
    std::size_t size() const { return x.size(); }
    void resize(std::size_t n) {
        for (auto* v : {&x, &y, &z, &vx, &vy, &vz, &wx, &wy, &wz}) v->assign(n, 0.0);
        id.resize(n);
        for (std::size_t k = 0; k < n; ++k) id[k] = static_cast<std::uint32_t>(k);
    }
};

// Geometry the observers need: box edges and Lees-Edwards state.
struct BoxGeometry {
    std::array<double, 3> L = {10, 10, 18};
    double shear_rate = 0.0;     // du_x/dy (Lees-Edwards), 0 = plain periodic
    double shear_offset = 0.0;   // current x offset of the image above y = L_y, in [0, L_x)
    double volume() const { return L[0] * L[1] * L[2]; }
    double area() const { return L[0] * L[1]; }
};

// One interacting pair at the current step: i < j, l = r_i - r_j (minimum image, including
// the Lees-Edwards offset), f = total pair force on i from j (contact + cohesion). Collected
// by the engine only when an observer asks for it (stress, contact counts).
struct PairForce {
    std::uint32_t i, j;
    std::array<double, 3> l;
    std::array<double, 3> f;
    bool touching;  // overlap > 0 (a contact), as opposed to a cohesive pair across a gap
};

}  // namespace bedwave::dem
