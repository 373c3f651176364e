// Coarse graining of a particle snapshot onto a 1D grid in z (SPEC 2.5; paper eq. [halo_func]
// and the stress definition that follows it).
//
// The kernel is the paper's hat ("halo") function of half-width dz,
//     h(z0; z_i) = 1 - |z0 - z_i|/dz  for |z0 - z_i| < dz, else 0,
// evaluated on a fine periodic grid of spacing s = dz/subgrid. That is the same as repeating the
// paper's dz-spaced grid `subgrid` times with the nodes shifted by s. The grid is rounded so
// that Lz = M s and dz = subgrid s exactly: then Sum_k h(z_k; z_i) s = dz for every particle
// position (partition of unity of the shifted hat grids), so Int phi dz = phi_avg Lz holds to
// round-off (a test).
//
// With A = Lx Ly and the fields defined at each grid point z0:
//     n       = Sum_i h / (A dz),                      phi = n pi/6
//     u       = Sum_i h v_i / Sum_i h
//     T_ab    = Sum_i h (v_i - u)_a (v_i - u)_b / Sum_i h,        T = Tr(T_ab)/3
//     sigma   = (1/(A dz)) [ Sum_i h m v~_i v~_i + Sum_c w_c l_c f_c ]   (compression > 0)
// where v~ = v - u, l_c = r_i - r_j, f_c the pair force on i, and w_c the branch-line weight
//     w_c(z0) = Int_0^1 h(z0; z_j + t l_c,z) dt      (MercuryDPM's line integral, analytic here)
// which makes the coarse-grained fields obey d_z sigma_zz = b_z exactly for a static packing.
// coarse.stress_weighting = "point" uses the paper's w_c = h(z0; contact point) instead.
// With Lees-Edwards shear every fluctuation uses the peculiar velocity
// v - shear_rate (y - Ly/2) e_x; u stays the lab-frame mean and upec_x is the peculiar mean.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/scene.hpp"
#include "dem/rdf.hpp"
#include "dem/state.hpp"

namespace bedwave::dem {

// Every field the coarse graining can produce. Fields of an observable that is not requested
// are absent from a profile (CoarseProfile::has).
// clang-format off
enum class CoarseField : int {
    n, phi,
    u_x, u_y, u_z, upec_x,
    T_xx, T_yy, T_zz, T_xy, T_xz, T_yz, T,
    sigma_xx, sigma_yy, sigma_zz, sigma_xy, sigma_xz, sigma_yz, pressure,
    rdf_norm,                                   // N_c(z0) n(z0): the RDF normalisation
    rdf_s1, rdf_s2, rdf_s3, rdf_s4, rdf_s5,     // hat-weighted pair counts per shell
    g_contact,                                  // RDF extrapolated to contact
    count_
};
// clang-format on
inline constexpr int coarse_field_count = static_cast<int>(CoarseField::count_);
static_assert(coarse_field_count <= 32, "field masks are 32-bit");
const char* coarse_field_name(CoarseField f);
inline constexpr std::uint32_t field_bit(CoarseField f) {
    return std::uint32_t{1} << static_cast<int>(f);
}

// The fine periodic grid: z_k = k spacing, k = 0..points-1.
struct CoarseGrid {
    int points = 0;
    double spacing = 0.0;  // s = length/points
    double dz = 0.0;       // hat half-width, = subgrid * spacing exactly
    int subgrid = 1;
    double length = 0.0;  // Lz
    double area = 0.0;    // Lx Ly
    double z(int k) const { return k * spacing; }
};

// Rounds the requested dz so that Lz = M s with s = dz/subgrid (see the file comment).
// Throws InputError (naming coarse.dz / coarse.subgrid) when 2 dz >= Lz or values are bad.
CoarseGrid make_coarse_grid(double dz, int subgrid, const BoxGeometry& box);

// One snapshot's fields, field-major: value(f, k) = values[f * points + k].
struct CoarseProfile {
    CoarseGrid grid;
    std::uint32_t mask = 0;  // field_bit() of every field present
    std::vector<double> values;

    bool has(CoarseField f) const { return (mask & field_bit(f)) != 0; }
    std::span<double> field(CoarseField f) {
        return {values.data() + static_cast<std::size_t>(f) * grid.points,
                static_cast<std::size_t>(grid.points)};
    }
    std::span<const double> field(CoarseField f) const {
        return {values.data() + static_cast<std::size_t>(f) * grid.points,
                static_cast<std::size_t>(grid.points)};
    }
    // An all-zero profile on grid with the given mask (used by tests and by the grainer).
    static CoarseProfile zeros(const CoarseGrid& g, std::uint32_t mask);
};

// Which observables to compute (coarse.observables) and how.
struct CoarseSettings {
    bool velocity = true;          // u_x, u_y, u_z (+ upec_x with shear)
    bool temperature = true;       // T_ab, T
    bool stress = true;            // sigma_ab, pressure (needs the pair forces)
    bool rdf = true;               // local RDF at contact (own neighbour search)
    bool point_weighting = false;  // coarse.stress_weighting = "point"
    RdfParams rdf_params;
    // Validates coarse.observables and coarse.stress_weighting (InputError naming the key).
    static CoarseSettings from_config(const CoarseConfig& c);
    // The field mask these settings produce for a box with/without shear.
    std::uint32_t mask(bool sheared) const;
};

class CoarseGrainer {
  public:
    CoarseGrainer(const CoarseSettings& settings, double dz, int subgrid, const BoxGeometry& box);
    CoarseGrainer(const CoarseConfig& config, const BoxGeometry& box);

    const CoarseGrid& grid() const { return grid_; }
    const CoarseSettings& settings() const { return settings_; }
    bool needs_pair_forces() const { return settings_.stress; }
    std::uint32_t mask() const { return mask_; }

    // Coarse-grains one snapshot. pairs must be non-null when stress is requested (RunError
    // otherwise). box must have the Lz and area the grid was made for.
    CoarseProfile compute(const ParticleState& state, const BoxGeometry& box,
                          const std::vector<PairForce>* pairs) const;

  private:
    CoarseSettings settings_;
    CoarseGrid grid_;
    std::uint32_t mask_ = 0;
};

// The branch-line weight w_c(z0) = Int_0^1 h(z0; z_a + t (z_b - z_a)) dt for an unwrapped
// segment [z_a, z_b] (either order; lengths below 1e-9 use the hat at the midpoint).
// Exposed for the tests.
double hat_line_weight(double z0, double z_a, double z_b, double dz);
double hat_weight(double z0, double z_i, double dz);

}  // namespace bedwave::dem
