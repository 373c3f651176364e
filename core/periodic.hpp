// Small numerics on periodic 1D profiles, shared by the two-fluid run (continuum/tfm_run.cpp)
// and the closed loop (compare/closed_loop.cpp). (The DEM's fine-grid interpolation,
// dem::interp_periodic in dem/wave.hpp, works on its CoarseGrid and stays there.)
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numeric>
#include <vector>

namespace bedwave::periodic {

// Arithmetic mean (sum, then one division).
inline double mean(const std::vector<double>& x) {
    return std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(x.size());
}

// Linear interpolation at z of f given at the sorted abscissae zs, periodic with `period`.
inline double interp_sorted(const std::vector<double>& zs, const std::vector<double>& f,
                            double period, double z) {
    const std::size_t n = zs.size();
    z = std::fmod(z - zs[0], period);
    if (z < 0) z += period;
    z += zs[0];
    auto it = std::upper_bound(zs.begin(), zs.end(), z);
    const std::size_t hi = static_cast<std::size_t>(it - zs.begin());
    const std::size_t i1 = hi % n, i0 = (hi + n - 1) % n;
    double z0 = zs[i0], z1 = zs[i1];
    if (hi == n) z1 += period;  // wrap past the last sample
    if (hi == 0) z0 -= period;
    const double w = (z1 > z0) ? (z - z0) / (z1 - z0) : 0.0;
    return (1.0 - w) * f[i0] + w * f[i1];
}

// Linear interpolation at z of f given at n = f.size() points z0 + k h (period n h).
inline double interp_uniform(const std::vector<double>& f, double z0, double h, double z) {
    const auto n = static_cast<long>(f.size());
    const double s = (z - z0) / h;
    const double fl = std::floor(s);
    const double w = s - fl;
    long i0 = static_cast<long>(fl) % n;
    if (i0 < 0) i0 += n;
    const long i1 = (i0 + 1) % n;
    return (1.0 - w) * f[static_cast<std::size_t>(i0)] + w * f[static_cast<std::size_t>(i1)];
}

}  // namespace bedwave::periodic
