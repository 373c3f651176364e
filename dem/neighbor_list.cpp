#include "dem/neighbor_list.hpp"

#include <algorithm>
#include <cmath>

namespace bedwave::dem {

namespace {

// Minimum-image distance squared, dispatching on whether the box is sheared.
double distance2(const ParticleState& s, const PeriodicBox& box, std::size_t a, std::size_t b) {
    double dx = s.x[a] - s.x[b], dy = s.y[a] - s.y[b], dz = s.z[a] - s.z[b];
    if (box.shear_rate != 0.0) {
        box.minimum_image<true>(dx, dy, dz);
    } else {
        box.minimum_image<false>(dx, dy, dz);
    }
    return dx * dx + dy * dy + dz * dz;
}

}  // namespace

void NeighborList::configure(const PeriodicBox& box, double cutoff, double skin, bool full) {
    cutoff_ = cutoff;
    full_ = full;
    shear_ = box.shear_rate != 0.0;
    // Minimum image needs cutoff + skin < L/2 in every direction.
    const double half = 0.5 * std::min({box.lx, box.ly, box.lz});
    skin_ = std::min(skin, 0.999 * (half - cutoff));
    if (skin_ <= 0.0) skin_ = 0.0;
    setup_cells(box);
    start_.clear();
    partner_.clear();
}

void NeighborList::setup_cells(const PeriodicBox& box) {
    const double rl = cutoff_ + skin_;
    const std::array<double, 3> L = {box.lx, box.ly, box.lz};
    for (int d = 0; d < 3; ++d) {
        nc_[d] = std::max(1, static_cast<int>(std::floor(L[d] / rl)));
        cell_len_[d] = L[d] / nc_[d];
    }
    const int ncell = nc_[0] * nc_[1] * nc_[2];
    stencil_.assign(ncell, {});
    auto index = [&](int cx, int cy, int cz) { return (cz * nc_[1] + cy) * nc_[0] + cx; };
    auto wrapc = [](int c, int n) { return ((c % n) + n) % n; };
    for (int cz = 0; cz < nc_[2]; ++cz)
        for (int cy = 0; cy < nc_[1]; ++cy)
            for (int cx = 0; cx < nc_[0]; ++cx) {
                std::vector<int>& st = stencil_[index(cx, cy, cz)];
                for (int dz = -1; dz <= 1; ++dz)
                    for (int dy = -1; dy <= 1; ++dy) {
                        const int ny = cy + dy;
                        // Across the sheared y boundary the image row is shifted in x by the
                        // (time-dependent) offset: take the whole x row there.
                        const bool across = shear_ && (ny < 0 || ny >= nc_[1]);
                        const int nyw = wrapc(ny, nc_[1]), nzw = wrapc(cz + dz, nc_[2]);
                        if (across) {
                            for (int x = 0; x < nc_[0]; ++x) st.push_back(index(x, nyw, nzw));
                        } else {
                            for (int dx = -1; dx <= 1; ++dx)
                                st.push_back(index(wrapc(cx + dx, nc_[0]), nyw, nzw));
                        }
                    }
                std::sort(st.begin(), st.end());
                st.erase(std::unique(st.begin(), st.end()), st.end());
            }
}

std::array<int, 3> NeighborList::cell_of(double x, double y, double z) const {
    std::array<int, 3> c = {static_cast<int>(x / cell_len_[0]), static_cast<int>(y / cell_len_[1]),
                            static_cast<int>(z / cell_len_[2])};
    for (int d = 0; d < 3; ++d) c[d] = std::clamp(c[d], 0, nc_[d] - 1);
    return c;
}

void NeighborList::bin_cells(const ParticleState& s) {
    const std::size_t n = s.size();
    const int ncell = nc_[0] * nc_[1] * nc_[2];
    cell_head_.assign(ncell, -1);
    cell_next_.assign(n, -1);
    cell_id_.resize(n);
    // Insert in reverse so each cell's chain runs in increasing index order.
    for (std::size_t k = n; k-- > 0;) {
        const auto c = cell_of(s.x[k], s.y[k], s.z[k]);
        const int id = (c[2] * nc_[1] + c[1]) * nc_[0] + c[0];
        cell_id_[k] = id;
        cell_next_[k] = cell_head_[id];
        cell_head_[id] = static_cast<int>(k);
    }
}

void NeighborList::build(const ParticleState& s, const PeriodicBox& box) {
    const std::size_t n = s.size();
    bin_cells(s);
    new_start_.assign(n + 1, 0);
    new_partner_.clear();
    new_partner_.reserve(partner_.size() + n * 8);
    if (shear_) {
        fill_rows<true>(s, box, 0, n, new_partner_);
    } else {
        fill_rows<false>(s, box, 0, n, new_partner_);
    }
    new_start_[n] = static_cast<std::uint32_t>(new_partner_.size());
    start_.swap(new_start_);
    partner_.swap(new_partner_);
    ++builds_;
}

void NeighborList::build_threaded(const ParticleState& s, const PeriodicBox& box, int tid, int nt) {
    // Same list as build(), bit for bit: rows are built per thread block, then concatenated in
    // thread order. Every thread of the team must call it (it contains barriers).
    const std::size_t n = s.size();
#pragma omp single
    {
        bin_cells(s);
        new_start_.assign(n + 1, 0);
        local_.resize(static_cast<std::size_t>(nt));
        local_offset_.assign(static_cast<std::size_t>(nt) + 1, 0);
    }
    const auto T = static_cast<std::size_t>(nt), t = static_cast<std::size_t>(tid);
    const std::size_t b = n * t / T, e = n * (t + 1) / T;
    std::vector<std::uint32_t>& mine = local_[t].partner;
    mine.clear();
    if (shear_) {
        fill_rows<true>(s, box, b, e, mine);
    } else {
        fill_rows<false>(s, box, b, e, mine);
    }
#pragma omp barrier
#pragma omp single
    {
        for (std::size_t k = 0; k < T; ++k)
            local_offset_[k + 1] = local_offset_[k] + local_[k].partner.size();
        new_partner_.resize(local_offset_[T]);
        new_start_[n] = static_cast<std::uint32_t>(local_offset_[T]);
    }
    const auto off = static_cast<std::uint32_t>(local_offset_[t]);
    std::copy(mine.begin(), mine.end(), new_partner_.begin() + off);
    for (std::size_t i = b; i < e; ++i) new_start_[i] += off;
#pragma omp barrier
#pragma omp single
    {
        start_.swap(new_start_);
        partner_.swap(new_partner_);
        ++builds_;
    }
}

template <bool Shear>
void NeighborList::fill_rows(const ParticleState& s, const PeriodicBox& box, std::size_t b,
                             std::size_t e, std::vector<std::uint32_t>& partner) {
    // Rows b..e-1 appended to partner; new_start_[i] gets the offset within partner.
    const double rl2 = (cutoff_ + skin_) * (cutoff_ + skin_);
    const double* x = s.x.data();
    const double* y = s.y.data();
    const double* z = s.z.data();
    std::vector<std::uint32_t> row;
    for (std::size_t i = b; i < e; ++i) {
        new_start_[i] = static_cast<std::uint32_t>(partner.size());
        row.clear();
        const auto iu = static_cast<std::uint32_t>(i);
        const double xi = x[i], yi = y[i], zi = z[i];
        for (int c : stencil_[static_cast<std::size_t>(cell_id_[i])]) {
            for (int j = cell_head_[static_cast<std::size_t>(c)]; j >= 0;
                 j = cell_next_[static_cast<std::size_t>(j)]) {
                const auto ju = static_cast<std::uint32_t>(j);
                // Balancing rule first: it rejects half the candidates without arithmetic.
                if (ju == iu || (!full_ && row_of(iu, ju) != iu)) continue;
                double dx = xi - x[ju], dy = yi - y[ju], dz = zi - z[ju];
                box.minimum_image<Shear>(dx, dy, dz);
                if (dx * dx + dy * dy + dz * dz < rl2) row.push_back(ju);
            }
        }
        std::sort(row.begin(), row.end());
        partner.insert(partner.end(), row.begin(), row.end());
    }
}

std::vector<std::pair<std::uint32_t, std::uint32_t>> NeighborList::pairs_within(
    const ParticleState& s, const PeriodicBox& box, double r) const {
    std::vector<std::pair<std::uint32_t, std::uint32_t>> out;
    for (std::size_t i = 0; i + 1 < start_.size(); ++i)
        for (std::uint32_t k = start_[i]; k < start_[i + 1]; ++k) {
            const std::uint32_t j = partner_[k];
            if (full_ && j < i) continue;  // the pair's other row
            if (distance2(s, box, i, j) < r * r) {
                const auto iu = static_cast<std::uint32_t>(i);
                out.emplace_back(std::min(iu, j), std::max(iu, j));
            }
        }
    std::sort(out.begin(), out.end());
    return out;
}

std::vector<std::pair<std::uint32_t, std::uint32_t>> brute_force_pairs(const ParticleState& s,
                                                                       const PeriodicBox& box,
                                                                       double r) {
    std::vector<std::pair<std::uint32_t, std::uint32_t>> out;
    const std::size_t n = s.size();
    for (std::size_t a = 0; a < n; ++a)
        for (std::size_t b = a + 1; b < n; ++b)
            if (distance2(s, box, a, b) < r * r)
                out.emplace_back(static_cast<std::uint32_t>(a), static_cast<std::uint32_t>(b));
    return out;
}

}  // namespace bedwave::dem
