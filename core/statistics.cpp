#include "core/statistics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace bedwave::stats {

namespace {

constexpr double nan_value = std::numeric_limits<double>::quiet_NaN();

std::vector<double> finite(std::span<const double> x) {
    std::vector<double> b;
    b.reserve(x.size());
    for (double v : x)
        if (std::isfinite(v)) b.push_back(v);
    return b;
}

}  // namespace

std::vector<BlockingLevel> blocking_curve(std::span<const double> x) {
    std::vector<double> b = finite(x);
    std::vector<BlockingLevel> levels;
    std::size_t size = 1;
    while (b.size() >= 2) {
        double m = 0.0;
        for (double v : b) m += v;
        m /= static_cast<double>(b.size());
        double s = 0.0;
        for (double v : b) s += (v - m) * (v - m);
        const double dof = static_cast<double>(b.size() - 1);
        BlockingLevel lv;
        lv.block_size = size;
        lv.blocks = b.size();
        lv.sem = std::sqrt(s / static_cast<double>(b.size()) / dof);
        lv.sem_error = lv.sem / std::sqrt(2.0 * dof);
        levels.push_back(lv);
        // Next level: means of pairs (an odd last sample is dropped, as in FP).
        std::vector<double> next(b.size() / 2);
        for (std::size_t i = 0; i < next.size(); ++i) next[i] = 0.5 * (b[2 * i] + b[2 * i + 1]);
        b = std::move(next);
        size *= 2;
    }
    return levels;
}

SeriesError series_error(std::span<const double> x) {
    SeriesError r;
    const std::vector<double> b = finite(x);
    r.n = b.size();
    if (r.n < 2) {
        r.mean = r.n == 1 ? b[0] : nan_value;
        r.sem = r.sem_error = r.naive_sem = r.tau_error = nan_value;
        return r;
    }
    double m = 0.0;
    for (double v : b) m += v;
    m /= static_cast<double>(r.n);
    r.mean = m;
    double c0 = 0.0;
    for (double v : b) c0 += (v - m) * (v - m);
    c0 /= static_cast<double>(r.n);
    const double N = static_cast<double>(r.n);
    r.naive_sem = std::sqrt(c0 * N / (N - 1.0) / N);
    r.blocking = blocking_curve(b);
    if (!(c0 > 0.0)) {  // a constant series: no fluctuation, no error
        r.sem = r.sem_error = r.tau_error = 0.0;
        r.converged = true;
        return r;
    }
    // tau(M) = 1/2 + Sum_{t=1}^{M} rho(t); the first M >= c tau(M) closes the window.
    double tau = 0.5;
    std::size_t M = 0;
    bool closed = false;
    const std::size_t max_lag = r.n / 2;
    r.rho.push_back(1.0);
    for (std::size_t t = 1; t <= max_lag; ++t) {
        double ct = 0.0;
        for (std::size_t i = 0; i + t < r.n; ++i) ct += (b[i] - m) * (b[i + t] - m);
        ct /= N;
        tau += ct / c0;
        r.rho.push_back(ct / c0);
        M = t;
        if (static_cast<double>(t) >= kSokalWindow * tau) {
            closed = true;
            break;
        }
    }
    tau = std::max(tau, 0.5);
    r.tau_int = tau;
    r.window = M;
    r.tau_error = tau * std::sqrt(2.0 * (2.0 * static_cast<double>(M) + 1.0) / N);
    r.sem = std::sqrt(2.0 * tau * c0 / N * N / (N - 1.0));
    r.sem_error = 0.5 * r.sem * r.tau_error / tau;
    r.converged = closed && M < r.n / 4 && r.sem_error <= 0.25 * r.sem;
    // A slow component under fast noise (a weak drift of a wave's amplitude under its
    // snapshot noise) has a small rho(t) at long lags, and the window closes before reaching
    // it. The blocking curve sees it: where a level with >= kMinBlocks blocks lies more than
    // two of its own error bars above the windowed estimate, the largest such level is taken.
    for (const auto& lv : r.blocking) {
        if (lv.blocks < kMinBlocks) break;
        if (lv.sem > r.sem + 2.0 * lv.sem_error) {
            r.sem = lv.sem;
            r.sem_error = lv.sem_error;
            r.slow_component = true;
        }
    }
    if (r.slow_component) {
        r.tau_int = 0.5 * (r.sem / r.naive_sem) * (r.sem / r.naive_sem);
        r.tau_error = 2.0 * r.tau_int * r.sem_error / r.sem;
        r.converged = r.sem_error <= 0.25 * r.sem;
    }
    return r;
}

double block_variance_correction(const SeriesError& e, std::size_t L) {
    if (L <= 1 || e.rho.size() < 2 || !(e.tau_int > 0.5)) return std::max(1.0, 2.0 * e.tau_int);
    double tau_L = 0.5;
    const double Ld = static_cast<double>(L);
    for (std::size_t t = 1; t < L && t < e.rho.size(); ++t)
        tau_L += (1.0 - static_cast<double>(t) / Ld) * e.rho[t];
    return tau_L > 0.0 ? std::max(1.0, e.tau_int / tau_L) : 1.0;
}

double jackknife_sem(std::span<const double> f) {
    const std::size_t B = f.size();
    if (B < 2) return nan_value;
    double m = 0.0;
    for (double v : f) {
        if (!std::isfinite(v)) return nan_value;
        m += v;
    }
    m /= static_cast<double>(B);
    double s = 0.0;
    for (double v : f) s += (v - m) * (v - m);
    return std::sqrt(static_cast<double>(B - 1) / static_cast<double>(B) * s);
}

double bootstrap_sem(std::span<const double> f) {
    if (f.size() < 2) return nan_value;
    for (double v : f)
        if (!std::isfinite(v)) return nan_value;
    return std::sqrt(static_cast<double>(f.size())) * sem_independent(f);
}

double sem_independent(std::span<const double> v) {
    const std::size_t R = v.size();
    if (R < 2) return nan_value;
    double m = 0.0;
    for (double x : v) m += x;
    m /= static_cast<double>(R);
    double s = 0.0;
    for (double x : v) s += (x - m) * (x - m);
    return std::sqrt(s / static_cast<double>(R - 1) / static_cast<double>(R));
}

double chi2_survival(double x, int dof) {
    if (dof < 1 || std::isnan(x)) return nan_value;
    if (x <= 0.0) return 1.0;
    // Q(x; 2m) = e^{-x/2} Sum_{k<m} (x/2)^k / k!;
    // Q(x; 2m+1) = erfc(sqrt(x/2)) + e^{-x/2} Sum_{k=1}^{m} x^{k-1/2} / (1 3 5 ... (2k-1))
    // sqrt(2/pi).
    const double h = 0.5 * x;
    double sum = 0.0;
    if (dof % 2 == 0) {
        double term = 1.0;
        for (int k = 0; k < dof / 2; ++k) {
            if (k > 0) term *= h / k;
            sum += term;
        }
        return std::exp(-h) * sum;
    }
    double term = std::sqrt(x) * std::sqrt(2.0 / std::numbers::pi);  // k = 1
    for (int k = 1; k <= (dof - 1) / 2; ++k) {
        if (k > 1) term *= x / (2.0 * k - 1.0);
        sum += term;
    }
    return std::erfc(std::sqrt(h)) + std::exp(-h) * sum;
}

Consistency consistency(std::span<const double> x, std::span<const double> s) {
    Consistency c{
        static_cast<int>(x.size()) - 1, nan_value, nan_value, nan_value, nan_value, nan_value};
    if (x.size() < 2 || s.size() != x.size()) return c;
    double w_sum = 0.0, wx = 0.0;
    for (std::size_t k = 0; k < x.size(); ++k) {
        if (!std::isfinite(x[k]) || !std::isfinite(s[k]) || !(s[k] > 0.0)) return c;
        const double w = 1.0 / (s[k] * s[k]);
        w_sum += w;
        wx += w * x[k];
    }
    const double mean = wx / w_sum;
    double chi2 = 0.0;
    for (std::size_t k = 0; k < x.size(); ++k)
        chi2 += (x[k] - mean) * (x[k] - mean) / (s[k] * s[k]);
    c.chi2 = chi2;
    c.p_value = chi2_survival(chi2, c.dof);
    c.birge_ratio = std::sqrt(chi2 / c.dof);
    c.internal_sem = 1.0 / std::sqrt(w_sum);
    c.scaled_sem = c.birge_ratio * c.internal_sem;
    return c;
}

std::size_t block_length(double tau, std::size_t n, std::size_t min_blocks, bool& short_blocks) {
    const auto want = static_cast<std::size_t>(std::ceil(kBlockTaus * std::max(tau, 0.5)));
    const std::size_t cap = std::max<std::size_t>(1, n / std::max<std::size_t>(1, min_blocks));
    short_blocks = want > cap;
    return std::max<std::size_t>(1, std::min(want, cap));
}

}  // namespace bedwave::stats
