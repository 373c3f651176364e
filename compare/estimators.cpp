#include "compare/estimators.hpp"

#include <cmath>
#include <limits>

namespace bedwave::compare {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool rate_usable(double dudz, double T, double threshold) {
    return std::isfinite(dudz) && T > 0.0 && std::fabs(dudz) >= threshold * std::sqrt(T);
}

// x / sqrt(T) and its first-order std.
void scale_by_sqrtT(double x, double sx, double T, double sT, double& y, double& sy) {
    const double r = std::sqrt(T);
    y = x / r;
    // d(x T^-1/2) = dx T^-1/2 - (1/2) x T^-3/2 dT
    sy = std::hypot(sx / r, 0.5 * std::fabs(y) * sT / T);
}

}  // namespace

ShearEstimate estimate_shear_viscosity(const Branch& b, double threshold) {
    ShearEstimate s;
    const std::size_t n = b.size();
    s.mu_s.assign(n, kNaN);
    s.mu_s_std.assign(n, kNaN);
    s.mu_s_over_sqrtT.assign(n, kNaN);
    s.mu_s_over_sqrtT_std.assign(n, kNaN);
    for (std::size_t i = 0; i < n; ++i) {
        const double d = b.dudz[i];
        if (!rate_usable(d, b.T[i], threshold)) continue;
        const double mu = -0.75 * b.sigma_zz_minus_p[i] / d;
        // d mu = -(3/4) d(s_zz - p) / d + (3/4)(s_zz - p) dd / d^2 = ... - mu dd / d
        const double smu = std::hypot(0.75 * b.sigma_zz_minus_p_std[i] / d, mu * b.dudz_std[i] / d);
        s.mu_s[i] = mu;
        s.mu_s_std[i] = std::fabs(smu);
        scale_by_sqrtT(mu, s.mu_s_std[i], b.T[i], b.T_std[i], s.mu_s_over_sqrtT[i],
                       s.mu_s_over_sqrtT_std[i]);
    }
    return s;
}

BulkEstimate estimate_bulk_viscosity(const Branch& c, const Branch& dil, InterpKind interp,
                                     double threshold) {
    const PhiInterpolator p_dil(dil.phi, dil.pressure, interp);
    const PhiInterpolator sp_dil(dil.phi, dil.pressure_std, InterpKind::Linear);
    const PhiInterpolator T_dil(dil.phi, dil.T, interp);
    const PhiInterpolator sT_dil(dil.phi, dil.T_std, InterpKind::Linear);

    BulkEstimate e;
    const std::size_t n = c.size();
    for (auto* v : {&e.pressure_dil, &e.T_dil, &e.mu_b, &e.mu_b_std, &e.mu_b_over_sqrtT,
                    &e.mu_b_over_sqrtT_std, &e.mu_b2, &e.mu_b2_std, &e.mu_b2_over_sqrtT,
                    &e.mu_b2_over_sqrtT_std}) {
        v->assign(n, kNaN);
    }
    e.in_range.assign(n, 0);
    for (std::size_t i = 0; i < n; ++i) {
        const double phi = c.phi[i];
        if (!p_dil.in_range(phi)) continue;
        e.in_range[i] = 1;
        const double pd = p_dil(phi), Td = T_dil(phi);
        const double spd = sp_dil(phi), sTd = sT_dil(phi);
        e.pressure_dil[i] = pd;
        e.T_dil[i] = Td;
        const double d = c.dudz[i];
        if (!rate_usable(d, c.T[i], threshold)) continue;
        const double pc = c.pressure[i], spc = c.pressure_std[i], sd = c.dudz_std[i];
        const double Tc = c.T[i], sTc = c.T_std[i];

        // [compute]: mu_b = (pd - pc)/d
        const double m1 = (pd - pc) / d;
        e.mu_b[i] = m1;
        e.mu_b_std[i] = std::sqrt((spd * spd + spc * spc) / (d * d) + m1 * m1 * sd * sd / (d * d));
        scale_by_sqrtT(m1, e.mu_b_std[i], Tc, sTc, e.mu_b_over_sqrtT[i], e.mu_b_over_sqrtT_std[i]);

        // [compute2]: mu_b = (pd Tc/Td - pc)/d
        const double q = pd * Tc / Td;
        const double sq =
            std::fabs(q) *
            std::sqrt((spd / pd) * (spd / pd) + (sTc / Tc) * (sTc / Tc) + (sTd / Td) * (sTd / Td));
        const double m2 = (q - pc) / d;
        e.mu_b2[i] = m2;
        e.mu_b2_std[i] = std::sqrt((sq * sq + spc * spc) / (d * d) + m2 * m2 * sd * sd / (d * d));
        scale_by_sqrtT(m2, e.mu_b2_std[i], Tc, sTc, e.mu_b2_over_sqrtT[i],
                       e.mu_b2_over_sqrtT_std[i]);
    }
    return e;
}

}  // namespace bedwave::compare
