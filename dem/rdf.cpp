// Neighbour search and shell counting for the local RDF (see rdf.hpp).
#include "dem/rdf.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "core/errors.hpp"

namespace bedwave::dem {

double RdfParams::shell_volume(int n) const {
    const double lo = r_start + (n - 1) * dr;
    const double hi = r_start + n * dr;
    return 4.0 * std::numbers::pi / 3.0 * (hi * hi * hi - lo * lo * lo);
}

namespace {

int wrap_index(int i, int n) {
    const int m = i % n;
    return m < 0 ? m + n : m;
}

double wrap_delta(double d, double L) {
    return d - L * std::nearbyint(d / L);
}

using PairFn = std::function<void(std::uint32_t, std::uint32_t, double, double, double)>;

// O(N^2) reference, also the fallback for boxes too small for a 3-cell list.
void brute_force(const ParticleState& s, const BoxGeometry& box, double r_cut, const PairFn& fn) {
    const double rc2 = r_cut * r_cut;
    const std::size_t n = s.size();
    for (std::size_t i = 0; i < n; ++i) {
        for (std::size_t j = 0; j < n; ++j) {
            if (i == j) continue;
            double dy = s.y[i] - s.y[j];
            const double w = std::nearbyint(dy / box.L[1]);
            dy -= w * box.L[1];
            // The image of j shifted by w L_y in y sits w * shear_offset further in x.
            const double dx = wrap_delta(s.x[i] - s.x[j] - w * box.shear_offset, box.L[0]);
            const double dz = wrap_delta(s.z[i] - s.z[j], box.L[2]);
            if (dx * dx + dy * dy + dz * dz < rc2)
                fn(static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j), dx, dy, dz);
        }
    }
}

}  // namespace

void for_each_neighbour(const ParticleState& s, const BoxGeometry& box, double r_cut,
                        const PairFn& fn) {
    for (int d = 0; d < 3; ++d)
        if (!(2.0 * r_cut < box.L[static_cast<std::size_t>(d)]))
            throw RunError("rdf neighbour search: cutoff " + std::to_string(r_cut) +
                           " is not below half the box edge");
    std::array<int, 3> nc{};
    std::array<double, 3> cs{};
    for (std::size_t d = 0; d < 3; ++d) {
        nc[d] = static_cast<int>(std::floor(box.L[d] / r_cut));
        cs[d] = box.L[d] / nc[d];
    }
    if (nc[0] < 3 || nc[1] < 3 || nc[2] < 3) {
        brute_force(s, box, r_cut, fn);
        return;
    }
    const std::size_t n = s.size();
    const std::size_t ncell = static_cast<std::size_t>(nc[0]) * nc[1] * nc[2];
    auto cell_of = [&](std::size_t d, double x) {
        return std::min(nc[d] - 1, std::max(0, static_cast<int>(std::floor(x / cs[d]))));
    };
    auto flat = [&](int cx, int cy, int cz) {
        return (static_cast<std::size_t>(cz) * nc[1] + cy) * nc[0] + cx;
    };
    // Counting sort of the particles into cells.
    std::vector<std::uint32_t> start(ncell + 1, 0), order(n);
    std::vector<std::size_t> cell(n);
    for (std::size_t i = 0; i < n; ++i) {
        cell[i] = flat(cell_of(0, s.x[i]), cell_of(1, s.y[i]), cell_of(2, s.z[i]));
        ++start[cell[i] + 1];
    }
    for (std::size_t c = 0; c < ncell; ++c) start[c + 1] += start[c];
    {
        std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
        for (std::size_t i = 0; i < n; ++i) order[fill[cell[i]]++] = static_cast<std::uint32_t>(i);
    }
    const double rc2 = r_cut * r_cut;
    for (std::size_t i = 0; i < n; ++i) {
        const int cy = cell_of(1, s.y[i]);
        const int cz = cell_of(2, s.z[i]);
        for (int oy = -1; oy <= 1; ++oy) {
            const int raw = cy + oy;
            // Rows across the y boundary hold Lees-Edwards images shifted by +-shear_offset.
            const int w = raw < 0 ? -1 : (raw >= nc[1] ? 1 : 0);
            const int ry = wrap_index(raw, nc[1]);
            const double xc = s.x[i] - w * box.shear_offset;
            const int x_lo = static_cast<int>(std::floor((xc - r_cut) / cs[0]));
            const int x_hi = static_cast<int>(std::floor((xc + r_cut) / cs[0]));
            for (int oz = -1; oz <= 1; ++oz) {
                const int rz = wrap_index(cz + oz, nc[2]);
                for (int xr = x_lo; xr <= x_hi; ++xr) {
                    const std::size_t c = flat(wrap_index(xr, nc[0]), ry, rz);
                    for (std::uint32_t q = start[c]; q < start[c + 1]; ++q) {
                        const std::uint32_t j = order[q];
                        if (j == i) continue;
                        const double dy = s.y[i] - s.y[j] - w * box.L[1];
                        const double dx =
                            wrap_delta(s.x[i] - s.x[j] - w * box.shear_offset, box.L[0]);
                        const double dz = wrap_delta(s.z[i] - s.z[j], box.L[2]);
                        if (dx * dx + dy * dy + dz * dz < rc2)
                            fn(static_cast<std::uint32_t>(i), j, dx, dy, dz);
                    }
                }
            }
        }
    }
}

std::vector<std::uint32_t> rdf_shell_counts(const ParticleState& s, const BoxGeometry& box,
                                            const RdfParams& p) {
    if (p.shells < 1 || p.shells > rdf_max_shells || !(p.dr > 0.0))
        throw RunError("rdf: bad shell parameters");
    const auto S = static_cast<std::size_t>(p.shells);
    std::vector<std::uint32_t> counts(s.size() * S, 0);
    for_each_neighbour(
        s, box, p.r_cut(), [&](std::uint32_t i, std::uint32_t, double dx, double dy, double dz) {
            const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
            // r < r_start (an overlap) gives a negative index: it belongs to shell 1.
            const int shell = std::max(0, static_cast<int>(std::floor((r - p.r_start) / p.dr)));
            if (shell < p.shells) ++counts[i * S + static_cast<std::size_t>(shell)];
        });
    return counts;
}

double rdf_extrapolate_to_contact(const std::array<double, rdf_max_shells>& g, const RdfParams& p) {
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    int m = 0;
    for (int n = 1; n <= p.shells; ++n) {
        const double gn = g[static_cast<std::size_t>(n - 1)];
        if (!std::isfinite(gn)) continue;
        const double x = (n - 0.5) * p.dr;  // distance from r_start of the shell midpoint
        sx += x;
        sy += gn;
        sxx += x * x;
        sxy += x * gn;
        ++m;
    }
    if (m < 2) return std::nan("");
    const double slope = (m * sxy - sx * sy) / (m * sxx - sx * sx);
    return (sy - slope * sx) / m;  // intercept at x = 0, i.e. r = r_start
}

}  // namespace bedwave::dem
