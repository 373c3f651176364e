// The particle state and the per-pair force record: the interface between the DEM engine
// (dem/engine*) and the observers (dem/observers*, coarse graining, wave frame).
// Structure of arrays, one contiguous array per field (STYLE.md, Data).
#pragma once

#include <array>
#include <cstdint>
#include <new>
#include <vector>

namespace bedwave::dem {

// Allocator on 64-byte (cache-line) boundaries: the engine's threads own contiguous blocks of
// particles that start on a line, so no two threads ever write to one cache line (on the
// project's 2-core VM a line moving between cores costs ~230 ns: false sharing at the block
// boundaries of 20 arrays cost more than the second core saved).
template <class T>
struct CacheAligned {
    using value_type = T;
    static constexpr std::size_t kAlign = 64;
    CacheAligned() = default;
    template <class U>
    constexpr CacheAligned(const CacheAligned<U>&) noexcept {}
    T* allocate(std::size_t n) {
        return static_cast<T*>(::operator new (n * sizeof(T), std::align_val_t{kAlign}));
    }
    void deallocate(T* p, std::size_t) noexcept { ::operator delete (p, std::align_val_t{kAlign}); }
    template <class U>
    bool operator==(const CacheAligned<U>&) const noexcept {
        return true;
    }
};
// Per-particle arrays of the engine and the state it publishes.
using ParticleArray = std::vector<double, CacheAligned<double>>;

struct ParticleState {
    // Positions wrapped into [0, L) in every direction, velocities, angular velocities.
    ParticleArray x, y, z;
    ParticleArray vx, vy, vz;
    ParticleArray wx, wy, wz;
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
    double shear_rate = 0.0;    // du_x/dy (Lees-Edwards), 0 = plain periodic
    double shear_offset = 0.0;  // current x offset of the image above y = L_y, in [0, L_x)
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
