#include "compare/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "compare/interpolation.hpp"

namespace bedwave::compare {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}

double finite_median(std::vector<double> v) {
    std::erase_if(v, [](double x) { return !std::isfinite(x); });
    if (v.empty()) return kNaN;
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double finite_mean(const std::vector<double>& v) {
    double s = 0.0;
    std::size_t n = 0;
    for (double x : v) {
        if (std::isfinite(x)) {
            s += x;
            ++n;
        }
    }
    return n ? s / static_cast<double>(n) : kNaN;
}

double finite_mean_abs(const std::vector<double>& v) {
    std::vector<double> a(v.size());
    std::transform(v.begin(), v.end(), a.begin(), [](double x) { return std::fabs(x); });
    return finite_mean(a);
}

std::vector<double> relative_errors(const std::vector<double>& model,
                                    const std::vector<double>& measured) {
    std::vector<double> r(model.size(), kNaN);
    for (std::size_t i = 0; i < model.size() && i < measured.size(); ++i) {
        if (std::isfinite(model[i]) && std::isfinite(measured[i]) && measured[i] != 0.0) {
            r[i] = (model[i] - measured[i]) / measured[i];
        }
    }
    return r;
}

ErrorStats error_stats(const std::vector<double>& rel) {
    ErrorStats s;
    std::vector<double> a;
    for (double x : rel) {
        if (std::isfinite(x)) a.push_back(std::fabs(x));
    }
    s.count = a.size();
    s.median_abs = finite_median(a);
    s.mean_abs = finite_mean(a);
    s.mean_signed = finite_mean(rel);
    return s;
}

namespace {

// log(ratio) against phi along the branch, over the points where the ratio is finite and > 0.
PhiInterpolator log_ratio_of_phi(const std::vector<double>& phi, const std::vector<double>& ratio) {
    std::vector<double> x, y;
    for (std::size_t i = 0; i < phi.size() && i < ratio.size(); ++i) {
        if (std::isfinite(phi[i]) && std::isfinite(ratio[i]) && ratio[i] > 0.0) {
            x.push_back(phi[i]);
            y.push_back(std::log(ratio[i]));
        }
    }
    return PhiInterpolator(x, y);
}

// exp of the mean of f on kBandSamples uniform points of [lo, hi] (NaN if any is NaN).
double geometric_band_mean(const PhiInterpolator& log_ratio, double lo, double hi) {
    if (!log_ratio.usable() || !(hi > lo)) return kNaN;
    double s = 0.0;
    for (std::size_t k = 0; k < kBandSamples; ++k) {
        const double x =
            lo + (hi - lo) * static_cast<double>(k) / static_cast<double>(kBandSamples - 1);
        s += log_ratio(std::clamp(x, log_ratio.x_min(), log_ratio.x_max()));
    }
    return std::exp(s / static_cast<double>(kBandSamples));
}

void band_and_stated(const Branch& c, RatioStats& r) {
    const PhiInterpolator lT = log_ratio_of_phi(c.phi, r.T_ratio);
    const PhiInterpolator lp = log_ratio_of_phi(c.phi, r.pressure_ratio);
    r.band_T = r.band_pressure = r.band_phi_lo = r.band_phi_hi = kNaN;
    r.T_at_stated_phi.assign(kStatedPhi.size(), kNaN);
    r.pressure_at_stated_phi.assign(kStatedPhi.size(), kNaN);
    if (!lT.usable() || !lp.usable()) return;
    // One band for both ratios: the range where both are known.
    const double lo = std::max(lT.x_min(), lp.x_min());
    const double hi = std::min(lT.x_max(), lp.x_max());
    if (!(hi > lo)) return;
    r.band_phi_lo = lo + 0.25 * (hi - lo);
    r.band_phi_hi = lo + 0.75 * (hi - lo);
    r.band_T = geometric_band_mean(lT, r.band_phi_lo, r.band_phi_hi);
    r.band_pressure = geometric_band_mean(lp, r.band_phi_lo, r.band_phi_hi);
    for (std::size_t k = 0; k < kStatedPhi.size(); ++k) {
        r.T_at_stated_phi[k] = std::exp(lT(kStatedPhi[k]));
        r.pressure_at_stated_phi[k] = std::exp(lp(kStatedPhi[k]));
    }
}

}  // namespace

RatioStats compaction_dilation_ratios(const Branch& c, const BulkEstimate& bulk,
                                      const Branch* dilation) {
    RatioStats r;
    r.T_ratio.assign(c.size(), kNaN);
    r.pressure_ratio.assign(c.size(), kNaN);
    r.reduced_pressure_ratio.assign(c.size(), kNaN);
    r.g_contact_ratio.assign(c.size(), kNaN);
    std::optional<PhiInterpolator> g_dil;
    if (dilation) g_dil.emplace(dilation->phi, dilation->g_contact);
    for (std::size_t i = 0; i < c.size(); ++i) {
        if (!bulk.in_range[i]) continue;
        r.T_ratio[i] = c.T[i] / bulk.T_dil[i];
        r.pressure_ratio[i] = c.pressure[i] / bulk.pressure_dil[i];
        r.reduced_pressure_ratio[i] = r.pressure_ratio[i] / r.T_ratio[i];
        if (g_dil && g_dil->usable() && g_dil->in_range(c.phi[i]))
            r.g_contact_ratio[i] = c.g_contact[i] / (*g_dil)(c.phi[i]);
        if (std::isfinite(r.T_ratio[i]) && std::isfinite(r.pressure_ratio[i])) ++r.count;
    }
    r.reduced_pressure_median = finite_median(r.reduced_pressure_ratio);
    r.g_contact_median = finite_median(r.g_contact_ratio);
    double top = -INFINITY;
    for (double p : c.phi)
        if (std::isfinite(p)) top = std::max(top, p);
    std::vector<double> red, g;
    for (std::size_t i = 0; i < c.size(); ++i) {
        if (!(c.phi[i] < top - kPlateauMargin)) continue;
        red.push_back(r.reduced_pressure_ratio[i]);
        g.push_back(r.g_contact_ratio[i]);
    }
    r.reduced_pressure_median_off_plateau = finite_median(red);
    r.g_contact_median_off_plateau = finite_median(g);
    r.T_median = finite_median(r.T_ratio);
    r.T_mean = finite_mean(r.T_ratio);
    r.pressure_median = finite_median(r.pressure_ratio);
    r.pressure_mean = finite_mean(r.pressure_ratio);
    band_and_stated(c, r);
    return r;
}

}  // namespace bedwave::compare
