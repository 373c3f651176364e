// Estimators of SPEC 5 on synthetic profiles built from known mu_s and mu_b
// (tests/unit/compare_synthetic.hpp): they must return the coefficients the stresses were built
// with. p_s and T are linear in phi, so linear interpolation at equal phi is exact and the only
// error is round-off (tolerance 1e-9 relative; the division by du_z/dz near the threshold
// amplifies round-off by at most ~1/0.02).
#include <gtest/gtest.h>

#include <cmath>

#include "compare/estimators.hpp"
#include "tests/unit/compare_synthetic.hpp"

using namespace bedwave::compare;

TEST(CompareEstimators, ShearViscosityRecovered) {
    const BranchSplit b = split_branches(test::Synthetic{}.build());
    for (const Branch* br : {&b.compaction, &b.dilation}) {
        const ShearEstimate s = estimate_shear_viscosity(*br);
        ASSERT_GT(br->size(), 50u);
        for (std::size_t j = 0; j < br->size(); ++j) {
            const double want = test::Synthetic::mu_s(br->phi[j], br->T[j]);
            EXPECT_NEAR(s.mu_s[j], want, 1e-9 * want);
            EXPECT_NEAR(s.mu_s_over_sqrtT[j], 0.5 * br->phi[j], 1e-9);
            EXPECT_EQ(s.mu_s_std[j], 0.0);  // no stds in the input
        }
    }
}

// Same T on both branches: [compute] and [compute2] coincide and both give mu_b.
TEST(CompareEstimators, BulkViscosityBothEstimatesEqualT) {
    const BranchSplit b = split_branches(test::Synthetic{}.build());
    const BulkEstimate e = estimate_bulk_viscosity(b.compaction, b.dilation);
    std::size_t checked = 0;
    for (std::size_t j = 0; j < b.compaction.size(); ++j) {
        if (!e.in_range[j]) {
            EXPECT_TRUE(std::isnan(e.mu_b[j]));
            continue;
        }
        const double phi = b.compaction.phi[j], T = b.compaction.T[j];
        const double want = test::Synthetic::mu_b(phi, T);
        EXPECT_NEAR(e.mu_b[j], want, 1e-9 * want + 1e-12);
        EXPECT_NEAR(e.mu_b2[j], want, 1e-9 * want + 1e-12);
        EXPECT_NEAR(e.mu_b_over_sqrtT[j], 0.3 * phi * phi, 1e-9);
        EXPECT_NEAR(e.pressure_dil[j], test::Synthetic::p_s(phi), 1e-12);
        ++checked;
    }
    // Nearly every compaction point lies inside the dilation phi range (same sine, two halves).
    EXPECT_GT(checked, b.compaction.size() * 9 / 10);
}

// Compaction hotter by 30 %, Tr/3|comp = Tr/3|dil (T_comp/T_dil) - mu_b du/dz: [compute2]
// recovers mu_b, [compute] is off by exactly -0.3 p_s / (du_z/dz) (sign: du/dz < 0).
TEST(CompareEstimators, Compute2AccountsForTemperature) {
    test::Synthetic s;
    s.T_ratio_comp = 1.3;
    const BranchSplit b = split_branches(s.build());
    const BulkEstimate e = estimate_bulk_viscosity(b.compaction, b.dilation);
    std::size_t checked = 0;
    for (std::size_t j = 0; j < b.compaction.size(); ++j) {
        if (!e.in_range[j]) continue;
        const double phi = b.compaction.phi[j], T = b.compaction.T[j], d = b.compaction.dudz[j];
        const double want = test::Synthetic::mu_b(phi, T);
        EXPECT_NEAR(e.T_dil[j] * 1.3, T, 1e-12);
        EXPECT_NEAR(e.mu_b2[j], want, 1e-9 * want + 1e-12);
        EXPECT_NEAR(e.mu_b[j], want - 0.3 * test::Synthetic::p_s(phi) / d,
                    1e-9 * std::fabs(e.mu_b[j]));
        ++checked;
    }
    EXPECT_GT(checked, 100u);
}

// First-order uncertainty: with only du_z/dz uncertain, sigma(mu) = |mu| sigma_d/|d|.
TEST(CompareEstimators, UncertaintyPropagation) {
    BranchSplit b = split_branches(test::Synthetic{}.build());
    Branch& c = b.compaction;
    for (std::size_t j = 0; j < c.size(); ++j) c.dudz_std[j] = 0.1 * std::fabs(c.dudz[j]);
    const ShearEstimate s = estimate_shear_viscosity(c);
    const BulkEstimate e = estimate_bulk_viscosity(c, b.dilation);
    for (std::size_t j = 0; j < c.size(); ++j) {
        EXPECT_NEAR(s.mu_s_std[j], 0.1 * s.mu_s[j], 1e-12);
        if (e.in_range[j]) {
            EXPECT_NEAR(e.mu_b_std[j], 0.1 * std::fabs(e.mu_b[j]), 1e-12);
        }
    }
    // A pressure std of 0.01 adds sqrt(2) 0.01/|d| in quadrature to [compute] (p_dil and p_comp).
    for (std::size_t j = 0; j < c.size(); ++j) c.dudz_std[j] = 0.0;
    for (auto* br : {&c, &b.dilation}) br->pressure_std.assign(br->size(), 0.01);
    const BulkEstimate e2 = estimate_bulk_viscosity(c, b.dilation);
    for (std::size_t j = 0; j < c.size(); ++j) {
        if (e2.in_range[j]) {
            EXPECT_NEAR(e2.mu_b_std[j], std::sqrt(2.0) * 0.01 / std::fabs(c.dudz[j]), 1e-12);
        }
    }
}

// Below the rate threshold the estimate is NaN; outside the dilation range, NaN + in_range = 0.
TEST(CompareEstimators, ExclusionsAndRange) {
    BranchSplit b = split_branches(test::Synthetic{}.build());
    Branch& c = b.compaction;
    c.dudz[0] = 1e-6;  // far below 0.02 sqrt(T)
    c.phi[1] = 0.9;    // outside the dilation branch's phi range
    const ShearEstimate s = estimate_shear_viscosity(c);
    const BulkEstimate e = estimate_bulk_viscosity(c, b.dilation);
    EXPECT_TRUE(std::isnan(s.mu_s[0]));
    EXPECT_TRUE(std::isnan(e.mu_b[0]));
    EXPECT_EQ(e.in_range[1], 0);
    EXPECT_TRUE(std::isnan(e.mu_b[1]));
    EXPECT_TRUE(std::isnan(e.mu_b2[1]));
}
