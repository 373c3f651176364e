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
    return r;
}

}  // namespace bedwave::compare
