// The GSL least-squares fits recover known parameters from synthetic noisy data (fixed seed),
// with honest standard errors. Tolerances: a single fit within 3 standard errors (fails by
// chance with p ~ 0.003 per parameter, but the seed is fixed so the test is deterministic);
// coverage over 400 replications: the fraction within 1 sigma is 0.683 with binomial std
// sqrt(0.683 0.317 / 400) = 0.023, so [0.61, 0.76] is a 3-sigma band.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "closures/g0.hpp"
#include "compare/fits.hpp"

using namespace bedwave;
using namespace bedwave::compare;

namespace {

constexpr double kA = 0.4, kB = -0.15;

struct RateData {
    std::vector<double> phi, rate, q_dem, q_std, q_ktgm;
};

// Q_KTGM arbitrary positive; Q_DEM = Q_KTGM (1 + a|r| + b r^2) (1 + noise), sigma = rel Q_true.
RateData make_rate_data(std::mt19937& rng, std::size_t n, double rel, double noise_scale = 1.0,
                        std::vector<double>* gauss = nullptr) {
    RateData d;
    std::normal_distribution<double> g(0.0, 1.0);
    for (std::size_t i = 0; i < n; ++i) {
        const double r = -1.5 + 3.0 * static_cast<double>(i) / static_cast<double>(n - 1);
        const double phi = 0.35 + 0.2 * static_cast<double>(i % 7) / 6.0;
        const double qk = 0.1 + phi * phi;
        const double qt = qk * (1.0 + kA * std::fabs(r) + kB * r * r);
        const double xi = gauss ? (*gauss)[i] : g(rng);
        d.phi.push_back(phi);
        d.rate.push_back(r);
        d.q_ktgm.push_back(qk);
        d.q_std.push_back(noise_scale * rel * qt);
        d.q_dem.push_back(qt + noise_scale * rel * qt * xi);
    }
    return d;
}

}  // namespace

TEST(CompareFits, RateCorrectionRecoversParameters) {
    std::mt19937 rng(12345);
    const RateData d = make_rate_data(rng, 80, 0.02);
    const FitResult f = fit_rate_correction(d.phi, d.rate, d.q_dem, d.q_std, d.q_ktgm);
    ASSERT_TRUE(f.converged) << f.status;
    EXPECT_EQ(f.n, 80u);
    EXPECT_EQ(f.dof, 78u);
    EXPECT_NEAR(f.params[0], kA, 3.0 * f.errors[0]);
    EXPECT_NEAR(f.params[1], kB, 3.0 * f.errors[1]);
    EXPECT_GT(f.errors[0], 0.0);
    // chi2/dof of correctly weighted Gaussian noise: 1 +- sqrt(2/78) = 0.16 (3 sigma band).
    EXPECT_NEAR(f.chi2_dof, 1.0, 0.48);
    EXPECT_GT(f.r2, 0.9);
}

// Doubling both the noise (same draws) and the sigmas doubles the deviation from the truth and
// the standard errors exactly (the model is linear in a, b), leaving chi2/dof unchanged.
TEST(CompareFits, ErrorsScaleWithNoise) {
    std::mt19937 rng(7);
    std::normal_distribution<double> g(0.0, 1.0);
    std::vector<double> xi(60);
    for (auto& x : xi) x = g(rng);
    const RateData d1 = make_rate_data(rng, 60, 0.01, 1.0, &xi);
    const RateData d2 = make_rate_data(rng, 60, 0.01, 2.0, &xi);
    const FitResult f1 = fit_rate_correction(d1.phi, d1.rate, d1.q_dem, d1.q_std, d1.q_ktgm);
    const FitResult f2 = fit_rate_correction(d2.phi, d2.rate, d2.q_dem, d2.q_std, d2.q_ktgm);
    for (std::size_t k = 0; k < 2; ++k) {
        EXPECT_NEAR(f2.errors[k] / f1.errors[k], 2.0, 1e-5);
        const double truth = k == 0 ? kA : kB;
        EXPECT_NEAR((f2.params[k] - truth) / (f1.params[k] - truth), 2.0, 1e-4);
    }
    EXPECT_NEAR(f2.chi2_dof, f1.chi2_dof, 1e-6 * f1.chi2_dof);
}

// Standard errors fall as 1/sqrt(n): 4x the points -> half the error (noise in the error
// estimate through chi2/dof is ~ 1/sqrt(2 dof) ~ 10 %, tolerance 25 %).
TEST(CompareFits, ErrorsScaleWithPoints) {
    std::mt19937 rng(99);
    const RateData d1 = make_rate_data(rng, 50, 0.02);
    const RateData d4 = make_rate_data(rng, 200, 0.02);
    const FitResult f1 = fit_rate_correction(d1.phi, d1.rate, d1.q_dem, d1.q_std, d1.q_ktgm);
    const FitResult f4 = fit_rate_correction(d4.phi, d4.rate, d4.q_dem, d4.q_std, d4.q_ktgm);
    EXPECT_NEAR(f4.errors[0] / f1.errors[0], 0.5, 0.125);
    EXPECT_NEAR(f4.errors[1] / f1.errors[1], 0.5, 0.125);
}

TEST(CompareFits, CoverageOfStandardErrors) {
    std::mt19937 rng(2024);
    int inside = 0, total = 0;
    for (int rep = 0; rep < 400; ++rep) {
        const RateData d = make_rate_data(rng, 30, 0.03);
        const FitResult f = fit_rate_correction(d.phi, d.rate, d.q_dem, d.q_std, d.q_ktgm);
        ASSERT_TRUE(f.converged);
        inside += std::fabs(f.params[0] - kA) < f.errors[0] ? 1 : 0;
        ++total;
    }
    const double frac = static_cast<double>(inside) / total;
    EXPECT_GT(frac, 0.61);
    EXPECT_LT(frac, 0.76);
}

// A genuinely nonlinear model through the generic interface: y = c0 exp(c1 phi).
TEST(CompareFits, GenericExponential) {
    std::mt19937 rng(5);
    std::normal_distribution<double> g(0.0, 0.01);
    std::vector<FitX> x;
    std::vector<double> y, s;
    for (int i = 0; i < 40; ++i) {
        const double phi = 0.3 + 0.01 * i;
        x.push_back({phi, 0.0});
        y.push_back(2.0 * std::exp(5.0 * phi) + g(rng));
        s.push_back(0.01);
    }
    const FitModel m = [](const FitX& p, std::span<const double> c) {
        return c[0] * std::exp(c[1] * p.phi);
    };
    const FitResult f = fit(m, x, y, s, {1.0, 1.0}, {"c0", "c1"});
    ASSERT_TRUE(f.converged) << f.status;
    EXPECT_NEAR(f.params[0], 2.0, 3.0 * f.errors[0]);
    EXPECT_NEAR(f.params[1], 5.0, 3.0 * f.errors[1]);
    EXPECT_LT(f.errors[1], 0.05);
}

TEST(CompareFits, TooFewPointsNotFitted) {
    const FitResult f =
        fit_rate_correction({0.3, 0.4}, {0.1, 0.2}, {1.0, 1.1}, {0.1, 0.1}, {1.0, 1.0});
    EXPECT_FALSE(f.converged);
    EXPECT_NE(f.status.find("not fitted"), std::string::npos);
    // Missing sigmas -> unit weights, still fitted.
    const FitResult u = fit_rate_correction({0.3, 0.4, 0.5, 0.6}, {0.1, 0.2, 0.5, 0.9},
                                            {1.0, 1.1, 1.3, 1.6}, {}, {1.0, 1.0, 1.0, 1.0});
    EXPECT_FALSE(u.weighted);
    EXPECT_TRUE(u.converged) << u.status;
}

// Effective phi_max: data generated from a g0 with phi_max = 0.60 (1 % noise on the EOS
// factor) is fitted starting from the paper's 0.63, for each diverging form.
TEST(CompareFits, PhiMaxRecovered) {
    for (const char* name : {"bagnold", "lun-savage", "ma-ahmadi", "torquato"}) {
        const auto kind = closures::g0_model(name).kind;
        std::mt19937 rng(31);
        std::normal_distribution<double> g(0.0, 1.0);
        const double e = 0.9, pm = 0.60;
        std::vector<double> phi, gc, gs;
        for (int i = 0; i < 40; ++i) {
            const double p = 0.40 + 0.0045 * i;  // up to 0.5755 < 0.60
            const double g0 = closures::g0(kind, p, pm);
            const double sig = 0.01 * g0;
            phi.push_back(p);
            gc.push_back(g0 + sig * g(rng));
            gs.push_back(sig);
        }
        const PhiMaxFit f = fit_phi_max(phi, gc, gs, e, name, 0.63);
        ASSERT_TRUE(f.fit.converged) << name << ": " << f.fit.status;
        EXPECT_NEAR(f.phi_max, pm, 3.0 * f.phi_max_std) << name;
        EXPECT_GT(f.phi_max_std, 0.0);
        EXPECT_LT(f.phi_max_std, 0.01) << name;
    }
}
