#include <gtest/gtest.h>

#include <cmath>

#include "compare/branches.hpp"
#include "tests/unit/compare_synthetic.hpp"

using namespace bedwave::compare;

// Labels from the SPEC 2.6 rule match the sign of the known du_z/dz, and the |rate| threshold
// removes exactly the points near the turning points.
TEST(CompareBranches, SplitMatchesKnownDerivative) {
    const test::Synthetic s;
    const DemProfiles p = s.build();
    const BranchSplit b = split_branches(p);
    EXPECT_TRUE(b.labels_recomputed);
    std::size_t comp = 0, dil = 0;
    for (int i = 0; i < s.n; ++i) {
        const double zi = i * s.dz();
        const double d = s.dudz(zi);
        EXPECT_NEAR(p.dudz.mean[static_cast<std::size_t>(i)], d, 1e-12);
        const double T = p.T.mean[static_cast<std::size_t>(i)];
        if (std::fabs(d) < 0.02 * std::sqrt(T)) continue;
        (d < 0 ? comp : dil)++;
    }
    EXPECT_EQ(b.compaction.size(), comp);
    EXPECT_EQ(b.dilation.size(), dil);
    EXPECT_LT(b.compaction.size() + b.dilation.size(),
              static_cast<std::size_t>(s.n));  // some neither
    EXPECT_GT(b.compaction.size(), 100u);
    for (std::size_t j = 0; j < b.compaction.size(); ++j) {
        EXPECT_LT(b.compaction.dudz[j], 0.0);
        EXPECT_NEAR(b.compaction.rate[j], b.compaction.dudz[j] / std::sqrt(b.compaction.T[j]),
                    1e-14);
        if (j > 0) {
            EXPECT_LE(b.compaction.phi[j - 1], b.compaction.phi[j]);  // ordered by phi
        }
    }
    for (std::size_t j = 0; j < b.dilation.size(); ++j) EXPECT_GT(b.dilation.dudz[j], 0.0);
}

// Stored labels take precedence over the rule (the DEM observer's labels are authoritative).
TEST(CompareBranches, StoredLabelsAreUsed) {
    DemProfiles p = test::Synthetic{}.build();
    p.branch.assign(p.size(), 0);
    p.branch[3] = -1;
    p.branch[7] = +1;
    p.branch[9] = +1;
    const BranchSplit b = split_branches(p);
    EXPECT_FALSE(b.labels_recomputed);
    ASSERT_EQ(b.compaction.size(), 1u);
    EXPECT_EQ(b.compaction.index[0], 3u);
    EXPECT_EQ(b.dilation.size(), 2u);
}

TEST(CompareBranches, LabelRule) {
    EXPECT_EQ(branch_label(-0.1, 0.01), -1);
    EXPECT_EQ(branch_label(0.1, 0.01), 1);
    EXPECT_EQ(branch_label(0.0019, 0.01), 0);  // 0.02 sqrt(0.01) = 0.002
    EXPECT_EQ(branch_label(-0.0021, 0.01), -1);
}

// Derived per-point quantities: Tr(sigma)/(3 phi T) and sigma_zz - sigma_xx = -2 mu_s du_z/dz.
TEST(CompareBranches, DerivedQuantities) {
    const BranchSplit b = split_branches(test::Synthetic{}.build());
    for (const Branch* br : {&b.compaction, &b.dilation}) {
        for (std::size_t j = 0; j < br->size(); ++j) {
            EXPECT_NEAR(br->reduced_pressure[j], br->pressure[j] / (br->phi[j] * br->T[j]), 1e-12);
            const double ms = test::Synthetic::mu_s(br->phi[j], br->T[j]);
            EXPECT_NEAR(br->normal_difference[j], -2.0 * ms * br->dudz[j], 1e-12);
        }
    }
}
