#include "dem/contact_list.hpp"

#include <algorithm>

namespace bedwave::dem {

void ContactList::configure(const std::vector<std::size_t>& bounds, bool history) {
    bounds_ = bounds;
    history_ = history;
    blocks_.assign(bounds.empty() ? 0 : bounds.size() - 1, Block{});
    for (std::size_t t = 0; t < blocks_.size(); ++t)
        blocks_[t].start.assign(bounds[t + 1] - bounds[t] + 1, 0);
}

template <bool Shear>
void ContactList::build_block(int t, const NeighborList& outer, Positions pos,
                              const PeriodicBox& box, double range, bool carry) {
    Block& bl = blocks_[static_cast<std::size_t>(t)];
    const std::size_t b = row_begin(t), e = row_end(t);
    const double r2max = range * range;
    const std::uint32_t* ostart = outer.row_start();
    const std::uint32_t* opartner = outer.partner();
    bl.new_start.resize(e - b + 1);
    bl.new_partner.clear();
    for (std::size_t i = b; i < e; ++i) {
        bl.new_start[i - b] = static_cast<std::uint32_t>(bl.new_partner.size());
        const std::size_t si = i * pos.stride;
        const double xi = pos.x[si], yi = pos.y[si], zi = pos.z[si];
        for (std::uint32_t k = ostart[i]; k < ostart[i + 1]; ++k) {
            const std::size_t sj = opartner[k] * pos.stride;
            double dx = xi - pos.x[sj], dy = yi - pos.y[sj], dz = zi - pos.z[sj];
            box.minimum_image<Shear>(dx, dy, dz);
            if (dx * dx + dy * dy + dz * dz < r2max) bl.new_partner.push_back(opartner[k]);
        }
    }
    bl.new_start[e - b] = static_cast<std::uint32_t>(bl.new_partner.size());
    if (history_) {
        bl.new_xi.assign(3 * bl.new_partner.size(), 0.0);
        if (carry && bl.start.size() == bl.new_start.size()) {
            // Old and new rows are both sorted by partner: merge.
            for (std::size_t r = 0; r < e - b; ++r) {
                std::uint32_t a = bl.start[r];
                const std::uint32_t a_end = bl.start[r + 1];
                for (std::uint32_t k = bl.new_start[r]; k < bl.new_start[r + 1] && a < a_end; ++k) {
                    while (a < a_end && bl.partner[a] < bl.new_partner[k]) ++a;
                    if (a < a_end && bl.partner[a] == bl.new_partner[k]) {
                        for (int d = 0; d < 3; ++d) bl.new_xi[3 * k + d] = bl.xi[3 * a + d];
                    }
                }
            }
        }
        bl.xi.swap(bl.new_xi);
    }
    bl.start.swap(bl.new_start);
    bl.partner.swap(bl.new_partner);
    bl.row.resize(bl.partner.size());
    for (std::size_t r = 0; r < e - b; ++r)
        for (std::uint32_t k = bl.start[r]; k < bl.start[r + 1]; ++k)
            bl.row[k] = static_cast<std::uint32_t>(b + r);
    // Mirrors: (i, j) with j < i in this block -> the entry (j, i) of row j. The outer list is
    // full and the range test is antisymmetric, so (j, i) is there. Rows run in increasing i,
    // and row j's partners above j are sorted, so they are met in their own order: one cursor
    // per row (its first partner above the row) finds each mirror in O(1).
    bl.mirror.assign(bl.partner.size(), kNoMirror);
    bl.cursor.resize(e - b);
    for (std::size_t r = 0; r < e - b; ++r) {
        std::uint32_t k = bl.start[r];
        while (k < bl.start[r + 1] && bl.partner[k] <= b + r) ++k;
        bl.cursor[r] = k;
    }
    for (std::size_t r = 0; r < e - b; ++r) {
        const auto i = static_cast<std::uint32_t>(b + r);
        for (std::uint32_t k = bl.start[r]; k < bl.start[r + 1]; ++k) {
            const std::uint32_t j = bl.partner[k];
            if (j >= i || j < b) continue;
            std::uint32_t& m = bl.cursor[j - b];
            if (m < bl.start[j - b + 1] && bl.partner[m] == i) bl.mirror[k] = m++;
        }
    }
}

template void ContactList::build_block<true>(int, const NeighborList&, Positions,
                                             const PeriodicBox&, double, bool);
template void ContactList::build_block<false>(int, const NeighborList&, Positions,
                                              const PeriodicBox&, double, bool);

std::size_t ContactList::entries() const {
    std::size_t n = 0;
    for (const auto& bl : blocks_) n += bl.partner.size();
    return n;
}

std::vector<ContactList::HistoryEntry> ContactList::history_entries() const {
    std::vector<HistoryEntry> out;
    if (!history_) return out;
    for (int t = 0; t < blocks(); ++t) {
        const Block& bl = blocks_[static_cast<std::size_t>(t)];
        const std::size_t b = row_begin(t);
        for (std::size_t r = 0; r + 1 < bl.start.size(); ++r) {
            const auto iu = static_cast<std::uint32_t>(b + r);
            for (std::uint32_t k = bl.start[r]; k < bl.start[r + 1]; ++k) {
                const std::uint32_t j = bl.partner[k];
                if (NeighborList::row_of(iu, j) != iu) continue;  // the other copy
                const double* x = &bl.xi[3 * k];
                if (x[0] == 0.0 && x[1] == 0.0 && x[2] == 0.0) continue;
                out.push_back({std::min(iu, j), std::max(iu, j), {x[0], x[1], x[2]}});
            }
        }
    }
    return out;
}

void ContactList::set_history(int t, const std::vector<HistoryEntry>& h) {
    if (!history_) return;
    Block& bl = blocks_[static_cast<std::size_t>(t)];
    const std::size_t b = row_begin(t), e = row_end(t);
    auto put = [&](std::uint32_t row, std::uint32_t other, double sign, const auto& xi) {
        if (row < b || row >= e) return;
        const auto* first = bl.partner.data() + bl.start[row - b];
        const auto* last = bl.partner.data() + bl.start[row - b + 1];
        const auto* it = std::lower_bound(first, last, other);
        if (it == last || *it != other) return;  // cannot happen for a touching pair
        const auto k = static_cast<std::size_t>(it - bl.partner.data());
        for (int d = 0; d < 3; ++d) bl.xi[3 * k + d] = sign * xi[d];
    };
    for (const auto& en : h) {
        const std::uint32_t r = NeighborList::row_of(en.a, en.b), other = r == en.a ? en.b : en.a;
        put(r, other, 1.0, en.xi);
        put(other, r, -1.0, en.xi);  // the mirror copy, seen from the other particle
    }
}

}  // namespace bedwave::dem
