// Dominant-mode detection: Fourier coefficients, void counting, window decisions (wave.hpp).
#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

#include "dem/wave.hpp"

namespace bedwave::dem {

int WaveOptions::snapshots_per_window() const {
    if (!(snapshot_interval > 0.0)) return 1;
    return std::max(1, static_cast<int>(std::lround(window / snapshot_interval)));
}

std::complex<double> mode_coefficient(std::span<const double> phi, int n) {
    const std::size_t M = phi.size();
    double re = 0.0, im = 0.0;
    for (std::size_t k = 0; k < M; ++k) {
        // Reduce n k mod M first so the angle stays small and exact in integers.
        const std::size_t nk = (static_cast<std::size_t>(n) * k) % M;
        const double a = 2.0 * std::numbers::pi * static_cast<double>(nk) / static_cast<double>(M);
        re += phi[k] * std::cos(a);
        im -= phi[k] * std::sin(a);
    }
    return {re / static_cast<double>(M), im / static_cast<double>(M)};
}

std::vector<std::complex<double>> mode_coefficients(std::span<const double> phi, int nmax) {
    std::vector<std::complex<double>> c;
    c.reserve(static_cast<std::size_t>(nmax));
    for (int n = 1; n <= nmax; ++n) c.push_back(mode_coefficient(phi, n));
    return c;
}

int count_voids(std::span<const double> phi) {
    const std::size_t M = phi.size();
    if (M == 0) return 0;
    const auto [lo, hi] = std::minmax_element(phi.begin(), phi.end());
    const double amplitude = *hi - *lo;
    if (!(amplitude > 1e-12)) return 0;
    double mean = 0.0;
    for (double v : phi) mean += v;
    mean /= static_cast<double>(M);
    // "Below its mean minus half its amplitude", with the amplitude of the oscillation taken
    // as its semi-amplitude (max - min)/2. With (max - min)/2 itself as the margin two voids of
    // 10 % different depth count as one (the shallower never dips below), and the count is the
    // number that overrules the Fourier argmax, so it must not undercount.
    const double enter = mean - 0.25 * amplitude;
    // Start at the maximum (certainly outside a void) and walk once around the period.
    const std::size_t k0 = static_cast<std::size_t>(hi - phi.begin());
    int voids = 0;
    bool inside = false;
    for (std::size_t q = 0; q < M; ++q) {
        const double v = phi[(k0 + q) % M];
        if (!inside && v < enter) {
            inside = true;
            ++voids;
        } else if (inside && v > mean) {
            inside = false;
        }
    }
    return voids;
}

ModeWindow decide_mode(const std::vector<WaveAnalyzer::Record>& r, std::size_t first,
                       std::size_t last) {
    ModeWindow w;
    if (first >= last) return w;
    w.t_begin = r[first].t;
    w.t_end = r[last - 1].t;
    const std::size_t nmax = r[first].spectrum.size();
    std::vector<double> mean(nmax, 0.0);
    std::map<int, int> histogram;
    for (std::size_t s = first; s < last; ++s) {
        for (std::size_t n = 0; n < nmax; ++n) mean[n] += r[s].spectrum[n];
        ++histogram[r[s].voids];
    }
    for (double& m : mean) m /= static_cast<double>(last - first);
    w.fourier_mode =
        nmax == 0 ? 0
                  : 1 + static_cast<int>(std::max_element(mean.begin(), mean.end()) - mean.begin());
    // Most frequent count; ties go to the smaller count (std::map is ordered).
    int best = -1;
    for (const auto& [count, freq] : histogram)
        if (freq > best) {
            best = freq;
            w.void_count = count;
        }
    w.mode = w.fourier_mode;
    if (w.void_count >= 1 && w.void_count != w.fourier_mode) {
        w.mode = w.void_count;
        w.count_disagrees = true;
    }
    if (w.mode >= 1 && static_cast<std::size_t>(w.mode) <= nmax)
        w.amplitude = mean[static_cast<std::size_t>(w.mode - 1)];
    return w;
}

}  // namespace bedwave::dem
