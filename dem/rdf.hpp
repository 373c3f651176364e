// Local radial distribution function near contact (SPEC 2.5; paper after eq. [rdf], following
// Rapaport's g(r_n) = N_shell / (n 4 pi r_n^2 dr)).
//
// Shells [r_start + (n-1) dr, r_start + n dr), n = 1..shells (default 1, 0.01, 5). Overlapping
// pairs (r < r_start) count in shell 1 (soft spheres: an overlap is a contact). For a grid
// point z0 the hat-weighted estimate is
//     g_n(z0) = N_n(z0) / (N_c(z0) n(z0) dV_n),
// N_n = Sum_i h(z0; z_i) (neighbours of i in shell n)  (each pair once per particle),
// N_c = Sum_i h(z0; z_i), n(z0) = N_c/(A dz), dV_n = (4 pi/3) (r_hi^3 - r_lo^3).
// The value at contact is the least-squares line through (r_start + (n - 1/2) dr, g_n)
// evaluated at r = r_start.
//
// PairForce lists only interacting pairs, so the RDF has its own neighbour search: a cell list
// with Lees-Edwards images, run only when the rdf observable is requested.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "dem/state.hpp"

namespace bedwave::dem {

inline constexpr int rdf_max_shells = 5;

struct RdfParams {
    double r_start = 1.0;  // contact distance (d_p = 1)
    double dr = 0.01;
    int shells = rdf_max_shells;  // 1..rdf_max_shells
    double r_cut() const { return r_start + shells * dr; }
    double shell_volume(int n) const;  // n = 1..shells
};

// Calls fn(i, j, dx, dy, dz) for every ordered pair i != j with |r_i - r_j| < r_cut, where
// (dx, dy, dz) = r_i - r_j is the Lees-Edwards minimum image. Each unordered pair is visited
// twice (once from each side). Cell list when every box edge holds at least 3 cells of size
// >= r_cut, brute force otherwise. Requires r_cut < L/2 in every direction.
void for_each_neighbour(
    const ParticleState& s, const BoxGeometry& box, double r_cut,
    const std::function<void(std::uint32_t, std::uint32_t, double, double, double)>& fn);

// Per-particle neighbour counts by shell: counts[i * shells + (n-1)].
std::vector<std::uint32_t> rdf_shell_counts(const ParticleState& s, const BoxGeometry& box,
                                            const RdfParams& p);

// Least-squares line through the shells' g_n at the shell midpoints, evaluated at r_start.
// Shells with non-finite g are skipped; NaN when fewer than two remain.
double rdf_extrapolate_to_contact(const std::array<double, rdf_max_shells>& g, const RdfParams& p);

}  // namespace bedwave::dem
