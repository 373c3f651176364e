#include <gtest/gtest.h>

#include <cmath>

#include "compare/interpolation.hpp"

using namespace bedwave::compare;

TEST(CompareInterpolation, LinearDataExactBothKinds) {
    const std::vector<double> x = {0.5, 0.1, 0.3, 0.2, 0.4};  // unsorted on purpose
    std::vector<double> y;
    for (double xi : x) y.push_back(1.0 + 3.0 * xi);
    for (auto kind : {InterpKind::Linear, InterpKind::Steffen}) {
        const PhiInterpolator f(x, y, kind);
        for (double xi = 0.1; xi <= 0.5; xi += 0.013) EXPECT_NEAR(f(xi), 1.0 + 3.0 * xi, 1e-13);
        EXPECT_TRUE(std::isnan(f(0.0999)));  // no extrapolation
        EXPECT_TRUE(std::isnan(f(0.5001)));
        EXPECT_FALSE(f.in_range(0.6));
    }
}

// Duplicate abscissae (a plateau) are averaged; non-finite pairs dropped.
TEST(CompareInterpolation, DuplicatesAveraged) {
    const PhiInterpolator f({0.1, 0.2, 0.2, 0.3, NAN}, {1.0, 2.0, 4.0, 3.0, 7.0});
    EXPECT_NEAR(f(0.2), 3.0, 1e-14);
    EXPECT_NEAR(f(0.15), 2.0, 1e-14);
    EXPECT_DOUBLE_EQ(f.x_max(), 0.3);
}

// Linear interpolation of y = x^2 on spacing h errs by at most h^2/8 max|y''| = h^2/4.
TEST(CompareInterpolation, QuadraticErrorBound) {
    std::vector<double> x, y;
    const double h = 0.01;
    for (int i = 0; i <= 50; ++i) {
        x.push_back(0.3 + i * h);
        y.push_back(x.back() * x.back());
    }
    const PhiInterpolator lin(x, y), stf(x, y, InterpKind::Steffen);
    double worst = 0.0, worst_s = 0.0;
    for (double xi = 0.3; xi <= 0.8; xi += 0.0007) {
        worst = std::max(worst, std::fabs(lin(xi) - xi * xi));
        worst_s = std::max(worst_s, std::fabs(stf(xi) - xi * xi));
    }
    EXPECT_LE(worst, h * h / 4.0 * (1.0 + 1e-9));
    EXPECT_GT(worst, h * h / 8.0);  // the bound is attained near mid-intervals
    EXPECT_LT(worst_s, worst);      // cubic Steffen beats linear on smooth data
}

TEST(CompareInterpolation, TooFewPoints) {
    const PhiInterpolator f({0.2}, {1.0});
    EXPECT_FALSE(f.usable());
    EXPECT_TRUE(std::isnan(f(0.2)));
}
