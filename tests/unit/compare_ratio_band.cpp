// The compaction/dilation ratios as one number (compare/metrics.hpp, issue 13): the geometric
// mean over the middle half of the branch's phi range, and the ratio at stated phi. Analytic
// cases: a ratio exp(a + b phi) is linear in log ratio, which the interpolation reproduces
// exactly, so the band mean is exp(a + b phi_mid) and the stated values are exp(a + b phi_k).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "compare/metrics.hpp"

using namespace bedwave::compare;

namespace {

constexpr double kA = 1.5, kB = 3.0;    // T ratio exp(kA + kB phi)
constexpr double kPa = 2.0, kPb = 4.0;  // pressure ratio exp(kPa + kPb phi)

// A compaction branch at the given phi whose dilation partner has T = pressure = 1, so that
// the ratios are the compaction values themselves.
struct Case {
    Branch c;
    BulkEstimate bulk;
};
Case make_case(const std::vector<double>& phi) {
    Case k;
    for (std::size_t i = 0; i < phi.size(); ++i) {
        k.c.index.push_back(i);
        k.c.phi.push_back(phi[i]);
        k.c.T.push_back(std::exp(kA + kB * phi[i]));
        k.c.pressure.push_back(std::exp(kPa + kPb * phi[i]));
        k.c.g_contact.push_back(1.0);
        k.bulk.T_dil.push_back(1.0);
        k.bulk.pressure_dil.push_back(1.0);
        k.bulk.in_range.push_back(1);
    }
    return k;
}
std::vector<double> uniform(double lo, double hi, std::size_t n) {
    std::vector<double> v;
    for (std::size_t i = 0; i < n; ++i)
        v.push_back(lo + (hi - lo) * static_cast<double>(i) / static_cast<double>(n - 1));
    return v;
}

}  // namespace

TEST(CompareRatioBand, GeometricMeanOverTheMiddleHalfAndStatedPhi) {
    const Case k = make_case(uniform(0.1, 0.6, 26));
    const RatioStats r = compaction_dilation_ratios(k.c, k.bulk);
    EXPECT_NEAR(r.band_phi_lo, 0.225, 1e-14);
    EXPECT_NEAR(r.band_phi_hi, 0.475, 1e-14);
    // The mean of a linear function on a uniform grid is its midpoint value.
    EXPECT_NEAR(r.band_T / std::exp(kA + kB * 0.35), 1.0, 1e-12);
    EXPECT_NEAR(r.band_pressure / std::exp(kPa + kPb * 0.35), 1.0, 1e-12);
    ASSERT_EQ(r.T_at_stated_phi.size(), kStatedPhi.size());
    for (std::size_t j = 0; j < kStatedPhi.size(); ++j) {
        EXPECT_NEAR(r.T_at_stated_phi[j] / std::exp(kA + kB * kStatedPhi[j]), 1.0, 1e-12);
        EXPECT_NEAR(r.pressure_at_stated_phi[j] / std::exp(kPa + kPb * kStatedPhi[j]), 1.0, 1e-12);
    }
}

// The reason the band exists: crowd the points at the top of the branch (a plug) and the median
// over the points follows them, while the band, an integral over phi, does not move.
TEST(CompareRatioBand, PointsCrowdedInThePlugMoveTheMedianNotTheBand) {
    std::vector<double> phi = uniform(0.1, 0.6, 26);
    const RatioStats spread = compaction_dilation_ratios(make_case(phi).c, make_case(phi).bulk);
    for (double p : uniform(0.58, 0.6, 60)) phi.push_back(p);
    const Case crowded = make_case(phi);
    const RatioStats r = compaction_dilation_ratios(crowded.c, crowded.bulk);
    EXPECT_GT(r.T_median / spread.T_median, 2.0);  // exp(3 (0.59 - 0.35)) = 2.05
    EXPECT_NEAR(r.band_T / spread.band_T, 1.0, 1e-12);
    EXPECT_NEAR(r.band_pressure / spread.band_pressure, 1.0, 1e-12);
}

// Stated phi outside the branch's range are NaN (no extrapolation); the band follows the range
// where both ratios are known; points with a non-finite or non-positive ratio are left out.
TEST(CompareRatioBand, OutsideTheRangeIsNaN) {
    Case k = make_case(uniform(0.35, 0.6, 11));
    k.bulk.in_range.back() = 0;  // the top point has no dilation partner: the range ends below
    k.c.T[0] = -1.0;             // a non-positive ratio is no point of the log interpolation
    const RatioStats r = compaction_dilation_ratios(k.c, k.bulk);
    EXPECT_TRUE(std::isnan(r.T_at_stated_phi[0]));  // 0.3 < 0.35
    EXPECT_TRUE(std::isfinite(r.T_at_stated_phi[1]));
    // T known on [0.375, 0.575], pressure on [0.35, 0.575]: the band is the middle of the first.
    EXPECT_NEAR(r.band_phi_lo, 0.375 + 0.25 * 0.2, 1e-12);
    EXPECT_NEAR(r.band_phi_hi, 0.375 + 0.75 * 0.2, 1e-12);
}

TEST(CompareRatioBand, FewerThanTwoPointsGiveNaN) {
    const Case k = make_case({0.4});
    const RatioStats r = compaction_dilation_ratios(k.c, k.bulk);
    EXPECT_TRUE(std::isnan(r.band_T));
    EXPECT_TRUE(std::isnan(r.band_pressure));
    EXPECT_TRUE(std::isnan(r.band_phi_lo));
    EXPECT_TRUE(std::isnan(r.T_at_stated_phi[1]));
}
