// End to end: analyse() on a synthetic wave whose DEM "measurements" are KTGM (Carnahan-
// Starling, e = 0.9) times known rate corrections, then write_compare() and compare_summary().
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include <unistd.h>

#include "closures/registry.hpp"
#include "compare/analysis.hpp"
#include "core/h5.hpp"
#include "tests/unit/compare_synthetic.hpp"

using namespace bedwave;
using namespace bedwave::compare;

namespace {

// Tr(sigma)/3 = p_KTGM (1 + 0.3|r| - 0.1 r^2), mu_s = mu_s_KTGM (1 + 0.5 |r|) on both branches,
// g_contact = g0 of Carnahan-Starling.
DemProfiles ktgm_wave() {
    const int n = 300;
    const double L = 12.0, A = 0.04, k = 2.0 * std::numbers::pi / L, dz = L / n;
    closures::KtgmParams kp;
    kp.restitution = 0.9;
    std::vector<double> z, phi, u, T, sxx, syy, szz, g;
    for (int i = 0; i < n; ++i) {
        const double zi = i * dz;
        const double ph = 0.45 + 0.08 * std::sin(k * zi);
        const double d = A * std::sin(k * dz) / dz * std::cos(k * zi);
        const double Ti = 0.004 + 0.01 * ph;
        const double r = d / std::sqrt(Ti);
        const auto v = closures::evaluate_all(ph, Ti, kp);
        const double tr3 = v.pressure * (1.0 + 0.3 * std::fabs(r) - 0.1 * r * r);
        const double ms = v.shear_viscosity * (1.0 + 0.5 * std::fabs(r));
        z.push_back(zi);
        phi.push_back(ph);
        u.push_back(A * std::sin(k * zi));
        T.push_back(Ti);
        szz.push_back(tr3 - 4.0 / 3.0 * ms * d);
        sxx.push_back(tr3 + 2.0 / 3.0 * ms * d);
        syy.push_back(tr3 + 2.0 / 3.0 * ms * d);
        g.push_back(v.g0);
    }
    return DemProfiles::from_fields(z, phi, u, T, sxx, syy, szz, g);
}

}  // namespace

TEST(CompareAnalysis, FitsAndMetricsOnKtgmWave) {
    CompareOptions o;
    o.g0_models = {"carnahan-starling", "bagnold"};
    const CompareResult r = analyse(ktgm_wave(), o);
    ASSERT_GT(r.compaction.data.size(), 100u);
    ASSERT_GT(r.dilation.data.size(), 100u);
    EXPECT_LT(r.compaction.mean_rate, 0.0);
    EXPECT_GT(r.dilation.mean_rate, 0.0);
    ASSERT_EQ(r.dilation.models.size(), 2u);
    for (const BranchComparison* b : {&r.compaction, &r.dilation}) {
        const ModelComparison& cs = b->models[0];
        ASSERT_TRUE(cs.fit_pressure && cs.fit_mu_s);
        // Noise-free data: exact recovery up to the solver tolerance.
        EXPECT_NEAR(cs.fit_pressure->params[0], 0.3, 1e-6);
        EXPECT_NEAR(cs.fit_pressure->params[1], -0.1, 1e-6);
        EXPECT_NEAR(cs.fit_mu_s->params[0], 0.5, 1e-6);
        EXPECT_NEAR(cs.fit_mu_s->params[1], 0.0, 1e-6);
        // Relative error of KTGM vs DEM is -c/(1+c) with c the known correction.
        for (std::size_t j = 0; j < b->data.size(); ++j) {
            const double x = std::fabs(b->data.rate[j]);
            const double c = 0.3 * x - 0.1 * x * x;
            EXPECT_NEAR(cs.rel_pressure[j], -c / (1.0 + c), 1e-9);
            EXPECT_NEAR(cs.rel_mu_s[j], -0.5 * x / (1.0 + 0.5 * x), 1e-9);
        }
        EXPECT_EQ(cs.mu_s.count, b->data.size());
        EXPECT_GT(cs.mu_s.median_abs, 0.0);
        EXPECT_LE(cs.mu_s.median_abs, 0.5 * 1.6 / 1.8);  // |r| <= ~1.6 on this wave
    }
    // Bagnold diverges: its phi_max fit to the CS contact values exists on both scopes.
    ASSERT_EQ(r.phi_max_dilation.size(), 1u);
    EXPECT_TRUE(r.phi_max_dilation[0].fit.converged) << r.phi_max_dilation[0].fit.status;
    EXPECT_GT(r.phi_max_dilation[0].phi_max, 0.53);
    // Same T and p_s at equal phi on both branches up to the rate correction: ratio near 1.
    ASSERT_TRUE(r.compaction.ratios);
    EXPECT_NEAR(r.compaction.ratios->T_median, 1.0, 1e-9);
}

TEST(CompareAnalysis, WriteAndSummary) {
    CompareOptions o;
    o.g0_models = {"lun-savage"};
    const CompareResult r = analyse(ktgm_wave(), o);
    const std::string path = (std::filesystem::temp_directory_path() /
                              ("bedwave_compare_an_" + std::to_string(::getpid()) + ".h5"))
                                 .string();
    {
        H5Out out(path);
        write_compare(out, r);
    }
    {
        const H5In in(path);
        const auto mu_b = in.read("/compare/compaction/mu_b");
        ASSERT_EQ(mu_b.size(), r.compaction.data.size());
        for (std::size_t j = 0; j < mu_b.size(); ++j) {
            if (std::isfinite(r.compaction.bulk->mu_b[j])) {
                EXPECT_DOUBLE_EQ(mu_b[j], r.compaction.bulk->mu_b[j]);
            }
        }
        EXPECT_EQ(in.read("/compare/dilation/ktgm/lun-savage/p_s").size(), r.dilation.data.size());
        EXPECT_EQ(in.read("/compare/dilation/ktgm/lun-savage/fits/pressure/params").size(), 2u);
        EXPECT_TRUE(in.is_dataset("/compare/phi_max_fits/all/lun-savage/phi_max"));
    }
    std::filesystem::remove(path);

    const json::Value s = compare_summary(r);
    const auto& c = s.at("branches").at("compaction");
    EXPECT_EQ(c.at("points").get<std::int64_t>(),
              static_cast<std::int64_t>(r.compaction.data.size()));
    EXPECT_DOUBLE_EQ(c.at("mean_rate").get<double>(), r.compaction.mean_rate);
    const auto& m = c.at("g0_models").at("lun-savage");
    EXPECT_EQ(m.at("mu_s").at("count").get<std::int64_t>(),
              static_cast<std::int64_t>(r.compaction.models[0].mu_s.count));
    EXPECT_NEAR(m.at("rate_correction_fits").at("pressure").at("params").at("a").get<double>(),
                r.compaction.models[0].fit_pressure->params[0], 1e-15);
    EXPECT_TRUE(s.at("phi_max_fits").at("dilation").at("lun-savage").at("phi_max").is_number());
    EXPECT_FALSE(json::find(s.at("branches").at("dilation").at("g0_models").at("lun-savage"),
                            "mu_b_compute"));
}

// No wave (u_z uniform): every point is "neither"; the analysis reports empty branches and
// unfitted fits instead of failing, and the output still writes.
TEST(CompareAnalysis, NoWaveDegradesGracefully) {
    const int n = 50;
    std::vector<double> z, phi, u(n, 0.1), T(n, 0.01), s(n, 0.05), g(n, 2.0);
    for (int i = 0; i < n; ++i) {
        z.push_back(0.2 * i);
        phi.push_back(0.45);
    }
    const CompareResult r =
        analyse(DemProfiles::from_fields(z, phi, u, T, s, s, s, g), CompareOptions{});
    EXPECT_EQ(r.compaction.data.size(), 0u);
    EXPECT_EQ(r.dilation.data.size(), 0u);
    ASSERT_FALSE(r.phi_max_all.empty());
    EXPECT_TRUE(std::isnan(r.phi_max_all[0].phi_max));
    EXPECT_FALSE(r.dilation.models[0].fit_pressure->converged);
    const json::Value sum = compare_summary(r);
    EXPECT_EQ(sum.at("branches").at("dilation").at("points").get<std::int64_t>(), 0);
    const std::string path = (std::filesystem::temp_directory_path() /
                              ("bedwave_compare_nw_" + std::to_string(::getpid()) + ".h5"))
                                 .string();
    {
        H5Out out(path);
        EXPECT_NO_THROW(write_compare(out, r));
    }
    std::filesystem::remove(path);
}

// Issue 14: the T relation and g at contact per model, the path-dependence ratios, and mu_b/mu_s
// of the DEM against KTGM's own. On the KTGM wave (g_contact = g0 of Carnahan-Starling,
// Tr(sigma)/3 = p_KTGM (1 + c)): Carnahan-Starling's g0 matches exactly, and the T its EOS needs
// for the measured pressure is T (1 + c).
TEST(CompareAnalysis, TRelationGContactAndKtgmViscosityRatio) {
    CompareOptions o;
    o.g0_models = {"carnahan-starling", "bagnold"};
    const CompareResult r = analyse(ktgm_wave(), o);
    closures::KtgmParams kp;
    kp.restitution = 0.9;
    for (const BranchComparison* b : {&r.compaction, &r.dilation}) {
        const ModelComparison& cs = b->models[0];
        ASSERT_EQ(cs.rel_T.size(), b->data.size());
        for (std::size_t j = 0; j < b->data.size(); ++j) {
            const double x = std::fabs(b->data.rate[j]);
            EXPECT_NEAR(cs.rel_T[j], 0.3 * x - 0.1 * x * x, 1e-9);
            EXPECT_NEAR(cs.rel_g0[j], 0.0, 1e-12);
            const auto v = closures::evaluate_all(b->data.phi[j], b->data.T[j], kp);
            EXPECT_NEAR(cs.mu_b_over_mu_s[j], v.bulk_viscosity / v.shear_viscosity, 1e-12);
        }
        EXPECT_NEAR(cs.g_contact.median_abs, 0.0, 1e-12);
        // Bagnold's g0 is not the measured one.
        EXPECT_GT(b->models[1].g_contact.median_abs, 0.01);
    }
    const json::Value s = compare_summary(r);
    const auto& c = s.at("branches").at("compaction");
    EXPECT_TRUE(c.at("g0_models").at("carnahan-starling").at("T_relation").is_object());
    EXPECT_NEAR(c.at("compaction_over_dilation").at("g_contact_median").get<double>(), 1.0, 1e-3);
    // KTGM's own ratio: the ratio of the medians of its mu/sqrt(T) over the conditioned points.
    const ViscosityRatio vr = viscosity_ratio(r.compaction);
    ASSERT_EQ(vr.ktgm.size(), 2u);
    EXPECT_DOUBLE_EQ(c.at("g0_models").at("carnahan-starling").at("mu_b_over_mu_s").get<double>(),
                     vr.ktgm[0]);
    EXPECT_DOUBLE_EQ(
        c.at("g0_models").at("carnahan-starling").at("mu_b_over_mu_s_dem_factor").get<double>(),
        vr.dem / vr.ktgm[0]);
}

// The measured mu_b/mu_s on the synthetic wave with known viscosities (mu_b = 0.3 phi^2 sqrt(T),
// mu_s = 0.5 phi sqrt(T), exact to round-off): 0.6 phi per point, and the summary's ratio is
// the ratio of the medians over the points where both estimates are conditioned.
TEST(CompareAnalysis, MeasuredViscosityRatio) {
    compare::test::Synthetic syn;
    CompareOptions o;
    o.g0_models = {"carnahan-starling"};
    const CompareResult r = analyse(syn.build(), o);
    const BranchComparison& c = r.compaction;
    ASSERT_EQ(c.mu_b_over_mu_s.size(), c.data.size());
    std::vector<double> b, s;
    for (std::size_t j = 0; j < c.data.size(); ++j) {
        if (!std::isfinite(c.mu_b_over_mu_s[j])) continue;
        EXPECT_NEAR(c.mu_b_over_mu_s[j], 0.6 * c.data.phi[j], 1e-6);
        b.push_back(0.3 * c.data.phi[j] * c.data.phi[j]);
        s.push_back(0.5 * c.data.phi[j]);
    }
    ASSERT_GT(b.size(), 20u);
    const ViscosityRatio vr = viscosity_ratio(c);
    EXPECT_EQ(vr.points, b.size());
    EXPECT_NEAR(vr.dem, finite_median(b) / finite_median(s), 1e-6);
}
