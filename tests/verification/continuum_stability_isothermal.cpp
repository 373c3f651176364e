// Isothermal linear stability against the closed form of SPEC 4 (re-derived in
// continuum/stability.hpp): the AD pencil + eigen-solver reproduces the quadratic
// phi0 s^2 - (F_v - k^2 lambda_v) s + k^2 phi0 P' + i k phi0 F_phi = 0 and its Hopf point.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "continuum/stability.hpp"

using namespace bedwave;
using namespace bedwave::continuum;

namespace {
TfmParams iso(double phi, double T) {
    TfmParams p;
    p.model = TfmModel::Isothermal;
    p.T_iso = T;
    p.phi_avg = phi;
    p.stokes = 55.0;
    p.ktgm.restitution = 0.9;
    p.ktgm.g0 = closures::G0Kind::CarnahanStarling;
    return p;
}
}  // namespace

TEST(IsothermalStability, EigenvaluesEqualClosedForm) {
    for (double phi : {0.36, 0.44}) {
        const TfmParams p = iso(phi, 0.01);
        const LinearStability ls(p);
        for (double k : {0.05, 0.3, 1.0, 1.7, 2.9}) {
            const auto num = ls.eigenvalues(k);
            const auto ref = isothermal_dispersion_closed_form(p, k);
            ASSERT_EQ(num.size(), 2u);
            for (int i = 0; i < 2; ++i) {
                // 1e-8 relative: the closed form's P' is a 4th-order difference (~1e-12), the
                // eigen-solver is backward stable (~1e-15 |A|).
                EXPECT_LT(std::abs(num[i] - ref[i]), 1e-8 * (1.0 + std::abs(ref[i])))
                    << "phi " << phi << " k " << k << " i " << i << " " << num[i] << " vs "
                    << ref[i];
            }
        }
    }
}

TEST(IsothermalStability, HopfPointEqualsClosedForm) {
    for (double phi : {0.36, 0.44}) {
        const TfmParams p = iso(phi, 0.01);
        const auto kc_ref = isothermal_critical_wavenumber_closed_form(p);
        ASSERT_TRUE(kc_ref.has_value());
        // Few samples on purpose: k_c must come from root finding, not from the grid.
        const StabilityResult r = analyse_stability(p, 0.01, 8.0, 7);
        ASSERT_TRUE(r.k_critical.has_value()) << r.message;
        EXPECT_NEAR(*r.k_critical, *kc_ref, 1e-8 * *kc_ref);
        EXPECT_NEAR(*r.lambda_critical, 2.0 * closures::kPi / *kc_ref, 1e-8 * *r.lambda_critical);
        EXPECT_FALSE(r.stable_all_k);
        // At the Hopf point s = i omega with omega = -k sqrt(P'): phase speed sqrt(P') > 0.
        const LinearStability ls(p);
        const double h = 1e-4;
        const double P =
            (solid_pressure(p, phi + h, p.T_iso) - solid_pressure(p, phi - h, p.T_iso)) / (2.0 * h);
        EXPECT_NEAR(r.phase_speed_critical, std::sqrt(P), 1e-6 * std::sqrt(P));
        // Unstable just below k_c, stable just above.
        EXPECT_GT(ls.growth_rate(*r.k_critical * 0.99), 0.0);
        EXPECT_LT(ls.growth_rate(*r.k_critical * 1.01), 0.0);
        // The eigenvector satisfies the pencil: s M w = L w, with phi entry 1.
        const Eigen::VectorXcd w = r.eigenvector_critical;
        const Complex s(0.0, r.omega_critical);
        const Eigen::VectorXcd res =
            s * ls.mass_matrix() * w - ls.operator_matrix(*r.k_critical) * w;
        EXPECT_LT(res.norm(), 1e-10 * (1.0 + w.norm()));
        EXPECT_NEAR(std::abs(w(0) - 1.0), 0.0, 1e-14);
    }
}

TEST(IsothermalStability, LargeTemperatureIsStableForAllK) {
    // SPEC 4: with these closures the isothermal model is stable at large T (pressure wins).
    const TfmParams p = iso(0.44, 1.0);
    const StabilityResult r = analyse_stability(p, 0.01, 3.0, 50);
    EXPECT_TRUE(r.stable_all_k);
    EXPECT_FALSE(r.k_critical.has_value());
    EXPECT_TRUE(r.crossings.empty());
    EXPECT_NE(r.message.find("linearly stable for all k in [0.01, 3]"), std::string::npos)
        << r.message;
    // And the closed form agrees that there is no positive k_c^2.
    EXPECT_FALSE(isothermal_critical_wavenumber_closed_form(p).has_value());
    for (const auto& s : r.samples) EXPECT_LT(s.growth, 0.0);
}

TEST(IsothermalStability, MapOverTemperature) {
    const TfmParams p = iso(0.44, 0.01);
    const auto map = hopf_map_temperature(p, {0.005, 0.01, 0.02, 1.0}, 0.01, 3.0, 40);
    ASSERT_EQ(map.size(), 4u);
    for (const auto& pt : map) {
        TfmParams q = p;
        q.T_iso = pt.x;
        const auto kc = isothermal_critical_wavenumber_closed_form(q);
        if (kc && *kc < 3.0) {
            ASSERT_TRUE(pt.k_critical.has_value()) << pt.x;
            EXPECT_NEAR(*pt.k_critical, *kc, 1e-8 * *kc);
        } else {
            EXPECT_FALSE(pt.k_critical.has_value());
        }
    }
    EXPECT_TRUE(map.back().stable_all_k);
}
