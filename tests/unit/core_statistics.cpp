// Standard errors of correlated series (core/statistics.hpp) against the analytic result for
// an AR(1) process, and the honesty check: over many independent series, the spread of the
// means matches the standard errors the estimator reports.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "core/statistics.hpp"

namespace {

namespace st = bedwave::stats;

// x_t = rho x_{t-1} + sqrt(1 - rho^2) eps_t: unit variance, correlation rho^|lag|.
std::vector<double> ar1(std::size_t n, double rho, std::mt19937_64& rng) {
    std::normal_distribution<double> eps(0.0, 1.0);
    std::vector<double> x(n);
    double v = eps(rng);  // stationary start
    const double c = std::sqrt(1.0 - rho * rho);
    for (auto& xi : x) {
        v = rho * v + c * eps(rng);
        xi = v;
    }
    return x;
}

// Exact variance of the mean of n AR(1) samples of unit variance.
double ar1_var_of_mean(std::size_t n, double rho) {
    const double N = static_cast<double>(n);
    return (1.0 / N) * ((1.0 + rho) / (1.0 - rho) -
                        2.0 * rho * (1.0 - std::pow(rho, N)) / (N * (1.0 - rho) * (1.0 - rho)));
}

}  // namespace

TEST(Statistics, BlockingOfWhiteNoiseIsTheNaiveError) {
    std::mt19937_64 rng(11);
    const auto x = ar1(1 << 14, 0.0, rng);
    const auto b = st::series_error(x);
    EXPECT_TRUE(b.converged);
    // White noise: the plateau is level 0 or within its error of it; g = 1 +- 20 %.
    EXPECT_NEAR(2.0 * b.tau_int, 1.0, 0.2);
    EXPECT_NEAR(b.sem, 1.0 / 128.0, 0.15 / 128.0);
}

TEST(Statistics, ErrorMatchesTheAr1VarianceOfTheMean) {
    // rho = 0.9: 2 tau_int = (1 + rho)/(1 - rho) = 19. The estimate has its own relative error
    // (sem_error/sem, about 3 % here); the tolerance is 3 of those.
    std::mt19937_64 rng(12);
    const std::size_t n = 1 << 16;
    const auto x = ar1(n, 0.9, rng);
    const auto b = st::series_error(x);
    const double exact = std::sqrt(ar1_var_of_mean(n, 0.9));
    EXPECT_TRUE(b.converged);
    EXPECT_NEAR(b.sem / exact, 1.0, 3.0 * b.sem_error / b.sem) << "sem " << b.sem;
    EXPECT_NEAR(b.tau_int, 9.5, 3.0 * b.tau_error);
    EXPECT_GE(b.window, 40u);  // M >= 6 tau
    EXPECT_NEAR(b.naive_sem, 1.0 / std::sqrt(static_cast<double>(n)), 0.05 / 256.0);
}

TEST(Statistics, TooShortASeriesIsFlaggedNotConverged) {
    // 256 samples of a process with tau_int ~ 200: the window cannot close.
    std::mt19937_64 rng(13);
    const auto x = ar1(256, 0.995, rng);
    const auto b = st::series_error(x);
    EXPECT_FALSE(b.converged);
    EXPECT_LT(b.sem, std::sqrt(ar1_var_of_mean(256, 0.995)));  // a lower bound
}

TEST(Statistics, ReportedErrorsAreHonestOverManyIndependentSeries) {
    // K independent AR(1) series (rho = 0.9, n = 4096, true mean 0): z_k = mean_k / sem_k.
    // If the errors are right, mean(z^2) = 1 + O(eps^2), eps ~ 0.1 the relative error of each
    // sem (a noisy denominator inflates z^2 by about 3 eps^2 = 3 %). Over K = 1000 the sampling
    // sd of mean(z^2) is sqrt(2/K) = 0.045, so [0.85, 1.20] is a band of more than 3.5 sd on
    // each side: a false-alarm rate below 1e-3 for a correct estimator (the seed is fixed, so
    // the test is deterministic). Also the fraction of |z| < 1 must be 68 % +- 4 % (3 sd).
    std::mt19937_64 rng(14);
    const int K = 1000;
    double z2 = 0.0;
    int inside = 0;
    for (int k = 0; k < K; ++k) {
        const auto b = st::series_error(ar1(4096, 0.9, rng));
        const double z = b.mean / b.sem;
        z2 += z * z;
        if (std::abs(z) < 1.0) ++inside;
    }
    z2 /= K;
    EXPECT_GT(z2, 0.85);
    EXPECT_LT(z2, 1.20);
    EXPECT_NEAR(static_cast<double>(inside) / K, 0.683, 0.045);
}

TEST(Statistics, JackknifeOfAMeanIsTheBlockedError) {
    // Leave-one-block-out means of B blocks: the jackknife sem equals sd(block means)/sqrt(B).
    std::mt19937_64 rng(15);
    const auto x = ar1(4096, 0.5, rng);
    const std::size_t B = 32, L = x.size() / B;
    std::vector<double> bm(B, 0.0), loo(B);
    double total = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i) {
        bm[i / L] += x[i] / static_cast<double>(L);
        total += x[i];
    }
    for (std::size_t j = 0; j < B; ++j)
        loo[j] = (total - bm[j] * static_cast<double>(L)) / static_cast<double>(x.size() - L);
    EXPECT_NEAR(st::jackknife_sem(loo), st::sem_independent(bm), 1e-14);
    // And it agrees with blocking at the matching level (block size 128 = level 7).
    EXPECT_NEAR(st::blocking_curve(x)[7].sem, st::sem_independent(bm), 1e-12);
}

TEST(Statistics, JackknifeOfANonlinearFunctionMatchesTheDeltaMethod) {
    // f = mean^2 of white noise with mean 3, sd 1, n = 2^14: sem(f) = 2 * 3 * sem(mean).
    std::mt19937_64 rng(16);
    auto x = ar1(1 << 14, 0.0, rng);
    for (auto& v : x) v += 3.0;
    const std::size_t B = 64, L = x.size() / B;
    double total = 0.0;
    std::vector<double> bs(B, 0.0);
    for (std::size_t i = 0; i < x.size(); ++i) {
        bs[i / L] += x[i];
        total += x[i];
    }
    std::vector<double> loo(B);
    for (std::size_t j = 0; j < B; ++j) {
        const double m = (total - bs[j]) / static_cast<double>(x.size() - L);
        loo[j] = m * m;
    }
    const double expect = 6.0 / 128.0;  // 2 mu sigma/sqrt(n)
    // The jackknife with 64 blocks has a relative error of 1/sqrt(2*63) = 9 %: 3 of those.
    EXPECT_NEAR(st::jackknife_sem(loo) / expect, 1.0, 0.27);
}

TEST(Statistics, EdgeCases) {
    EXPECT_TRUE(std::isnan(st::series_error(std::vector<double>{}).sem));
    EXPECT_TRUE(std::isnan(st::series_error(std::vector<double>{1.0}).sem));
    EXPECT_EQ(st::series_error(std::vector<double>(10, 2.0)).sem, 0.0);
    const std::vector<double> with_nan = {1.0, NAN, 2.0, 3.0, NAN, 4.0};
    EXPECT_EQ(st::series_error(with_nan).n, 4u);
    EXPECT_DOUBLE_EQ(st::series_error(with_nan).mean, 2.5);
    EXPECT_TRUE(std::isnan(st::jackknife_sem(std::vector<double>{1.0})));
    EXPECT_TRUE(std::isnan(st::jackknife_sem(std::vector<double>{1.0, NAN})));
    EXPECT_NEAR(st::sem_independent(std::vector<double>{1.0, 2.0, 3.0}), 1.0 / std::sqrt(3.0),
                1e-15);
    bool short_blocks = false;
    EXPECT_EQ(st::block_length(5.0, 4096, 16, short_blocks), 60u);  // 12 tau
    EXPECT_FALSE(short_blocks);
    EXPECT_EQ(st::block_length(5.0, 512, 16, short_blocks), 32u);  // n/16
    EXPECT_TRUE(short_blocks);
}

TEST(Statistics, ShortBlocksAreCorrectedByTheAutocorrelation) {
    // AR(1), rho = 0.9 (tau_int = 9.5): blocks of L = 16 samples keep tau_L/tau_int of the
    // variance of the mean; the correction restores it. Exact deficit for AR(1):
    // tau_L = 1/2 + Sum_{t<L} (1 - t/L) rho^t.
    std::mt19937_64 rng(17);
    const auto x = ar1(1 << 17, 0.9, rng);
    const auto e = st::series_error(x);
    double tau_L = 0.5;
    for (int t = 1; t < 16; ++t) tau_L += (1.0 - t / 16.0) * std::pow(0.9, t);
    const double exact = (0.5 + 0.9 / 0.1) / tau_L;  // tau_int/tau_L, about 1.6
    EXPECT_NEAR(st::block_variance_correction(e, 16) / exact, 1.0, 0.06);
    // And applied to the blocked error at L = 16 it recovers the true error to a few per cent.
    const auto curve = st::blocking_curve(x);
    const double corrected = curve[4].sem * std::sqrt(st::block_variance_correction(e, 16));
    EXPECT_NEAR(corrected / std::sqrt(ar1_var_of_mean(x.size(), 0.9)), 1.0, 0.08);
    // Long blocks need almost none.
    EXPECT_LT(st::block_variance_correction(e, 1024), 1.02);
}

TEST(Statistics, ASlowComponentUnderFastNoiseIsNotMissed) {
    // White noise (sd 1) plus a weak AR(1) with tau_int ~ 100 (rho 0.99, sd 0.15): rho(t) of the
    // sum is below 0.03 at every lag, so Sokal's window closes at once (tau ~ 0.5), while the
    // slow part carries most of the variance of the mean: 2 * 100 * 0.0225 = 4.5 against 1.
    std::mt19937_64 rng(18);
    const std::size_t n = 1 << 15;
    auto x = ar1(n, 0.0, rng);
    const auto slow = ar1(n, 0.99, rng);
    for (std::size_t i = 0; i < n; ++i) x[i] += 0.15 * slow[i];
    const double exact = std::sqrt(ar1_var_of_mean(n, 0.0) + 0.0225 * ar1_var_of_mean(n, 0.99));
    const auto e = st::series_error(x);
    EXPECT_TRUE(e.slow_component);
    EXPECT_GT(e.sem / exact, 0.75) << e.sem << " vs " << exact;
    EXPECT_LT(e.sem / exact, 1.3) << e.sem << " vs " << exact;
}

TEST(Statistics, Chi2SurvivalIsTheTabulatedTail) {
    // The 0.1 % and 5 % points of chi-square tables (Abramowitz and Stegun 26.4), to the 4 - 5
    // digits they are printed with, and the closed forms Q(x; 2) = e^{-x/2}, Q(x; 1) =
    // erfc(sqrt(x/2)).
    EXPECT_NEAR(st::chi2_survival(10.828, 1), 1e-3, 1e-6);
    EXPECT_NEAR(st::chi2_survival(3.841, 1), 0.05, 2e-5);
    EXPECT_NEAR(st::chi2_survival(7.815, 3), 0.05, 2e-5);
    EXPECT_NEAR(st::chi2_survival(24.322, 7), 1e-3, 1e-6);
    EXPECT_NEAR(st::chi2_survival(18.307, 10), 0.05, 2e-5);
    EXPECT_DOUBLE_EQ(st::chi2_survival(3.0, 2), std::exp(-1.5));
    EXPECT_DOUBLE_EQ(st::chi2_survival(0.7, 1), std::erfc(std::sqrt(0.35)));
    EXPECT_EQ(st::chi2_survival(0.0, 4), 1.0);
    EXPECT_TRUE(std::isnan(st::chi2_survival(1.0, 0)));
}

TEST(Statistics, ConsistencyOfTwoValuesIsTheirZSquared) {
    // Two values: xbar is the inverse-variance mean and chi2 = (x1 - x2)^2 / (s1^2 + s2^2).
    const std::vector<double> x{1.0, 1.1}, s{0.03, 0.04};
    const st::Consistency c = st::consistency(x, s);
    EXPECT_EQ(c.dof, 1);
    EXPECT_NEAR(c.chi2, 0.01 / (0.0009 + 0.0016), 1e-12);
    EXPECT_NEAR(c.p_value, std::erfc(std::sqrt(0.5 * c.chi2)), 1e-15);
    EXPECT_NEAR(c.birge_ratio, 2.0, 1e-12);
    // The error the errors claim for xbar, and the one the spread supports.
    EXPECT_NEAR(c.internal_sem, 0.024, 1e-12);  // (1/0.03^2 + 1/0.04^2)^(-1/2)
    EXPECT_NEAR(c.scaled_sem, 0.048, 1e-12);
    // With equal errors the scaled error is the spread's own: sd(x)/sqrt(R), whatever the errors.
    const std::vector<double> y{0.1956, 0.1858, 0.2006, 0.1966}, e(4, 0.0008);
    double m = 0.0, v = 0.0;
    for (double q : y) m += q / 4.0;
    for (double q : y) v += (q - m) * (q - m) / 3.0;
    EXPECT_NEAR(st::consistency(y, e).scaled_sem, std::sqrt(v / 4.0), 1e-15);
    // Nothing to test: one value, or an error missing.
    EXPECT_TRUE(
        std::isnan(st::consistency(std::vector<double>{1.0}, std::vector<double>{0.1}).chi2));
    EXPECT_TRUE(std::isnan(st::consistency(x, std::vector<double>{0.03, 0.0}).p_value));
}

TEST(Statistics, ConsistencyFlagsAsOftenAsItsThresholdAndCatchesAShift) {
    // R = 3 independent AR(1) series of unequal lengths (4096, 8192, 16384; rho 0.9, so 200 -
    // 900 tau_int), each with its own series_error: for correct errors the p-values are
    // uniform, so p < 0.05 in 5 % of 2000 trials (sd 0.5 %). The sems' own errors (10 - 15 %
    // here) fatten chi2's tail a little; the band 3.5 - 7 % allows for that and is still 3 sd
    // from 8.5 %. (With 1024 samples for the shortest, 100 tau_int, the rate was 7.5 %: a
    // consistency check on short windows flags a little more often than its threshold says.)
    // A shift of the shortest series by 5 of its errors must be flagged at p < 1e-3 in most
    // trials: chi2 is then non-central chi-square (2 dof, non-centrality 25 x 6/7 = 21.4), above
    // its 1e-3 point (13.8) with probability 0.84; the bound 0.75 is 10 sd of the fraction below
    // that.
    std::mt19937_64 rng(19);
    const int K = 2000;
    int low = 0, caught = 0;
    for (int k = 0; k < K; ++k) {
        std::vector<double> x, s;
        for (std::size_t n : {4096u, 8192u, 16384u}) {
            const auto e = st::series_error(ar1(n, 0.9, rng));
            x.push_back(e.mean);
            s.push_back(e.sem);
        }
        if (st::consistency(x, s).p_value < 0.05) ++low;
        x[0] += 5.0 * s[0];
        if (st::consistency(x, s).p_value < st::kConsistencyP) ++caught;
    }
    EXPECT_GT(static_cast<double>(low) / K, 0.035);
    EXPECT_LT(static_cast<double>(low) / K, 0.07);
    EXPECT_GT(static_cast<double>(caught) / K, 0.75);
}
