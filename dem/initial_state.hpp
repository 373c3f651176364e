// Initial particle configurations (SPEC 2.4): never a lattice (a lattice layered in z aliases
// with the coupling grid). Positions are drawn at random, overlaps allowed, then relaxed by
// minimising the soft repulsion U = (1/2) Sum max(0, 1 - r)^2 with FIRE (Bitzek et al., PRL 97,
// 170201, 2006; no gas, no gravity) until the largest overlap is below 1e-3. This reaches dense
// packings (phi 0.6) that random sequential insertion cannot (it jams near phi 0.38).
#pragma once

#include <cstddef>
#include <random>

#include "core/scene.hpp"
#include "dem/periodic_box.hpp"
#include "dem/state.hpp"

namespace bedwave::dem {

inline constexpr double kRelaxedOverlap = 1e-3;
inline constexpr double kPlugStartPhi = 0.60;

// dem.initial_state: "random" (uniform), "plug" (a slab at phi 0.60 in 0 <= z < H, void above),
// "wave" (density proportional to 1 + 0.5 cos(2 pi z / L_z)). Velocities are Gaussian with
// temperature dem.initial_temperature (rescaled to it exactly), zero total momentum, plus the
// Lees-Edwards mean flow; angular velocities zero.
ParticleState make_initial_state(const Scene& scene, const PeriodicBox& box, std::size_t n,
                                 std::mt19937_64& rng);

// Relaxes overlaps in place (plain periodic box); returns the FIRE iterations used. Throws
// RunError if the packing cannot be relaxed (phi too close to jamming).
long relax_overlaps(ParticleState& s, const PeriodicBox& box, double max_overlap);

// Gaussian velocities of temperature T, zero mean, rescaled to T exactly.
void assign_velocities(ParticleState& s, double temperature, std::mt19937_64& rng);

}  // namespace bedwave::dem
