// The contact list: the pairs of the outer Verlet list (dem/neighbor_list.hpp, full layout)
// closer than cutoff + a small inner skin, with the tangential contact history.
//
// At dt = 0.01 t_c a particle moves ~1e-4 d_p per step, so the outer list (skin ~0.1-0.3 d_p)
// holds ten times more pairs than ever touch before the next rebuild: filtering it every few
// steps into this short list (inner skin 0.005 d_p) takes the distance tests of the far pairs
// out of the per-step loop (the two-level list of DEM codes with small time steps).
//
// Layout: full rows (pair {a, b} in row a and in row b, rows sorted by partner) in CSR form,
// one block of rows per thread, so a thread builds, reads and writes only its own rows (no
// force reduction, no write sharing). The force on a particle is the sum over its row in
// partner order: it does not depend on the thread count or on when a list was rebuilt (only
// pairs inside the interaction range contribute), so runs on 1 and 2 threads and restarted
// runs are bit-identical.
//
// History: both rows of a touching pair hold xi, as seen from their particle. The contact law
// is exactly antisymmetric under exchanging i and j (IEEE negation is exact), so the two copies
// stay exact negatives of each other; a rebuild carries them over row by row. Checkpoints and
// renumberings use HistoryEntry {a < b, xi seen from row_of(a, b)} (the balanced-half-list
// convention, unchanged in checkpoint files).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "dem/neighbor_list.hpp"
#include "dem/periodic_box.hpp"

namespace bedwave::dem {

class ContactList {
  public:
    struct HistoryEntry {
        std::uint32_t a, b;
        std::array<double, 3> xi;
    };

    // n particles in blocks of rows [bounds[t], bounds[t+1]); history: keep 3 doubles of xi.
    void configure(const std::vector<std::size_t>& bounds, bool history);

    // Positions x[p * stride], y[p * stride], z[p * stride] (separate arrays or packed).
    struct Positions {
        const double *x, *y, *z;
        std::size_t stride;
    };
    // Rebuilds block t from the outer list: partners j of rows in the block with
    // |r_i - r_j| < range (minimum image). carry: keep the history of pairs in both lists
    // (false after a renumbering: then set_history follows).
    template <bool Shear>
    void build_block(int t, const NeighborList& outer, Positions pos, const PeriodicBox& box,
                     double range, bool carry);
    // The same for every block (outside threads).
    template <bool Shear>
    void build_all(const NeighborList& outer, Positions pos, const PeriodicBox& box, double range,
                   bool carry) {
        for (int t = 0; t < blocks(); ++t) build_block<Shear>(t, outer, pos, box, range, carry);
    }

    int blocks() const { return static_cast<int>(blocks_.size()); }
    std::size_t row_begin(int t) const { return bounds_[static_cast<std::size_t>(t)]; }
    std::size_t row_end(int t) const { return bounds_[static_cast<std::size_t>(t) + 1]; }
    // Block t: row i (global index, in [row_begin, row_end)) has entries
    // [start(t)[i - row_begin], start(t)[i - row_begin + 1]) of partner(t) and 3 xi each.
    const std::uint32_t* start(int t) const {
        return blocks_[static_cast<std::size_t>(t)].start.data();
    }
    const std::uint32_t* partner(int t) const {
        return blocks_[static_cast<std::size_t>(t)].partner.data();
    }
    // The row (particle) of each entry of block t, and the number of entries: the force loop
    // runs over entries, not rows (rows hold ~1 entry: a loop per row mispredicts its exit).
    const std::uint32_t* row(int t) const {
        return blocks_[static_cast<std::size_t>(t)].row.data();
    }
    std::size_t entries(int t) const { return blocks_[static_cast<std::size_t>(t)].partner.size(); }
    // For entry k = (i, j) of block t with j < i and row j in the same block: the entry (j, i)
    // of row j (kNoMirror otherwise). The pair loop evaluates such a pair once, at (j, i), and
    // reads the result back at (i, j): the force negated and the torque equal, which is what
    // evaluating (i, j) gives bit for bit (the contact law is exactly antisymmetric, above).
    static constexpr std::uint32_t kNoMirror = 0xffffffffu;
    const std::uint32_t* mirror(int t) const {
        return blocks_[static_cast<std::size_t>(t)].mirror.data();
    }
    double* xi(int t) { return blocks_[static_cast<std::size_t>(t)].xi.data(); }
    std::size_t entries() const;

    // Pairs (a < b) with a non-zero history: for checkpoints and renumberings.
    std::vector<HistoryEntry> history_entries() const;
    // Sets the history of block t's rows from entries (call after build_block).
    void set_history(int t, const std::vector<HistoryEntry>& h);

  private:
    // Cache-line aligned: two threads building their blocks at the same step push_back into
    // their own vectors, whose headers must not share a line (false sharing).
    struct alignas(64) Block {
        std::vector<std::uint32_t> start, partner, row, mirror, cursor, new_start, new_partner;
        std::vector<double> xi, new_xi;
    };
    std::vector<std::size_t> bounds_;
    std::vector<Block> blocks_;
    bool history_ = false;
};

}  // namespace bedwave::dem
