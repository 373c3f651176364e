// Cell list + Verlet list with a skin (SPEC 2.4), in CSR form with rows sorted by partner.
//
// Two layouts:
// - full (the engine's outer list): each pair {a, b} within cutoff + skin is in row a and in
//   row b. The engine filters its rows into the contact list (dem/contact_list.hpp), whose rows
//   are then sorted too and owned by one thread each.
// - balanced half (the default; the initial-state relaxation): each pair once, in row
//   min(a, b) when a + b is even and in row max(a, b) when it is odd, so rows have equal
//   expected length whatever the particle numbering.
#pragma once

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include "dem/periodic_box.hpp"
#include "dem/state.hpp"

namespace bedwave::dem {

class NeighborList {
  public:
    // cutoff: interaction range between centres; skin: extra range so the list stays valid
    // until some particle moved skin/2. full: both rows of a pair (else the balanced half
    // list). The skin is reduced if the box is too small for cutoff + skin < L/2.
    void configure(const PeriodicBox& box, double cutoff, double skin, bool full = false);

    // Rebuilds from scratch.
    void build(const ParticleState& s, const PeriodicBox& box);
    // The same inside an OpenMP region: every thread of the team calls it with its id and the
    // team size (rows split in blocks); the result equals build() bit for bit.
    void build_threaded(const ParticleState& s, const PeriodicBox& box, int tid, int nt);

    // Displacement bookkeeping: the driver adds each particle's move (v dt) and the change of
    // the Lees-Edwards offset; true when a pair may have come closer than cutoff + skin.
    bool needs_rebuild(double max_displacement, double offset_change) const {
        return 2.0 * max_displacement + offset_change > skin_;
    }

    std::size_t particles() const { return start_.empty() ? 0 : start_.size() - 1; }
    std::size_t entries() const { return partner_.size(); }
    double cutoff() const { return cutoff_; }
    double skin() const { return skin_; }
    long long builds() const { return builds_; }

    const std::uint32_t* row_start() const { return start_.data(); }
    const std::uint32_t* partner() const { return partner_.data(); }

    // Index of the cell holding a position (cells ordered z-major, then y, then x).
    int cell_index(double x, double y, double z) const {
        const auto c = cell_of(x, y, z);
        return (c[2] * nc_[1] + c[1]) * nc_[0] + c[0];
    }

    // Every pair (a < b) of the list whose minimum-image distance is below r (for tests).
    std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs_within(const ParticleState& s,
                                                                      const PeriodicBox& box,
                                                                      double r) const;

    // The row that holds pair {a, b} under the balancing rule.
    static std::uint32_t row_of(std::uint32_t a, std::uint32_t b) {
        const std::uint32_t lo = a < b ? a : b, hi = a < b ? b : a;
        return ((a + b) % 2 == 0) ? lo : hi;
    }

  private:
    void setup_cells(const PeriodicBox& box);
    std::array<int, 3> cell_of(double x, double y, double z) const;
    void bin_cells(const ParticleState& s);
    template <bool Shear>
    void fill_rows(const ParticleState& s, const PeriodicBox& box, std::size_t b, std::size_t e,
                   std::vector<std::uint32_t>& partner);

    double cutoff_ = 1.0, skin_ = 0.15;
    bool full_ = false;
    bool shear_ = false;
    std::array<int, 3> nc_ = {1, 1, 1};
    std::array<double, 3> cell_len_ = {1, 1, 1};
    std::vector<std::vector<int>> stencil_;  // per cell: distinct neighbour cells (incl. itself)
    std::vector<int> cell_head_, cell_next_, cell_id_;
    // Scratch of a build: the new arrays, and per-thread rows of build_threaded().
    std::vector<std::uint32_t> new_start_, new_partner_;
    struct alignas(64) Rows {  // one thread's rows; aligned: no false sharing of headers
        std::vector<std::uint32_t> partner;
    };
    std::vector<Rows> local_;
    std::vector<std::size_t> local_offset_;
    std::vector<std::uint32_t> start_, partner_;
    long long builds_ = 0;
};

// All pairs (a < b) closer than r by direct O(N^2) search, sorted (the reference for tests).
std::vector<std::pair<std::uint32_t, std::uint32_t>> brute_force_pairs(const ParticleState& s,
                                                                       const PeriodicBox& box,
                                                                       double r);

}  // namespace bedwave::dem
