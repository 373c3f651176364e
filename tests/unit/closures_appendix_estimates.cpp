// The estimates the appendix analyses compare the DEM stresses with: Enskog's mean free path
// and the Burnett-order normal-stress difference (closures/burnett.hpp), Rumpf's tensile
// strength (closures/rumpf.hpp). Hand values, limits, refusals, and the AD derivative.
#include <gtest/gtest.h>

#include <Eigen/Core>  // AutoDiff needs Core first (Eigen 3.4)
#include <unsupported/Eigen/AutoDiff>

#include <cmath>

#include "closures/burnett.hpp"
#include "closures/rumpf.hpp"

namespace c = bedwave::closures;

// At phi = 1/2 Carnahan-Starling gives g0 = (3/2)/(2/8) = 6, so lambda = 1/(6 sqrt 2 * 1/2 * 6)
// = 1/(18 sqrt 2) = sqrt(2)/36; at phi = 0.3, g0 = 1.7/0.686 (closures_g0.cpp's value).
TEST(MeanFreePath, HandValues) {
    EXPECT_NEAR(c::mean_free_path(0.5), std::sqrt(2.0) / 36.0, 1e-15);
    EXPECT_NEAR(c::mean_free_path(0.5), 0.039283710065919304, 1e-15);
    const double g = 1.7 / 0.686;
    EXPECT_NEAR(c::mean_free_path(0.3), 1.0 / (6.0 * std::sqrt(2.0) * 0.3 * g), 1e-15);
    EXPECT_NEAR(c::mean_free_path(0.3), 0.15852132414835668, 1e-15);
}

TEST(MeanFreePath, DiluteLimitIsTheBoltzmannGas) {
    // lambda -> 1/(sqrt 2 pi n d^2) = 1/(6 sqrt 2 phi): g0 -> 1 + 2.5 phi.
    for (double phi : {1e-6, 1e-4}) {
        const double boltzmann = 1.0 / (6.0 * std::sqrt(2.0) * phi);
        EXPECT_NEAR(c::mean_free_path(phi) / boltzmann, 1.0, 3.0 * phi) << phi;
    }
    // Shorter than a diameter in every dense state the DEM has (the paper: "much smaller than
    // unity" there).
    EXPECT_LT(c::mean_free_path(0.2), 0.5);
}

TEST(MeanFreePath, RefusesEmptyAndOverfullStates) {
    EXPECT_THROW(c::mean_free_path(0.0), c::DomainError);
    EXPECT_THROW(c::mean_free_path(-0.1), c::DomainError);
    EXPECT_THROW(c::mean_free_path(std::nan("")), c::DomainError);
    EXPECT_THROW(c::mean_free_path(1.0), c::DomainError);  // g0 refuses phi >= 1
    // A diverging g0 refuses at its phi_max; Carnahan-Starling does not.
    EXPECT_THROW(c::mean_free_path(0.63, c::G0Kind::LunSavage, 0.63), c::DomainError);
    EXPECT_NO_THROW(c::mean_free_path(0.63));
}

// C phi lambda^2 (du_z/dz)^2 at phi = 1/2: lambda^2 = 2/1296 = 1/648, so at du_z/dz = 0.2
// the estimate is 0.5 * 0.04 / 648 = 1/32400.
TEST(BurnettEstimate, HandValueAndScaling) {
    EXPECT_NEAR(c::burnett_normal_stress_difference(0.5, 0.2), 1.0 / 32400.0, 1e-18);
    EXPECT_EQ(c::kBurnettC, 1.0);
    EXPECT_NEAR(c::burnett_normal_stress_difference(0.5, 0.2, 3.0), 3.0 / 32400.0, 1e-18);
    // Even in the rate (a compaction and a dilation of equal rate give the same estimate).
    EXPECT_DOUBLE_EQ(c::burnett_normal_stress_difference(0.3, -0.7),
                     c::burnett_normal_stress_difference(0.3, 0.7));
    EXPECT_DOUBLE_EQ(c::burnett_normal_stress_difference(0.3, 0.0), 0.0);
    const double l = c::mean_free_path(0.3);
    EXPECT_NEAR(c::burnett_normal_stress_difference(0.3, 0.7), 0.3 * l * l * 0.49, 1e-16);
}

TEST(BurnettEstimate, AutoDiffRateDerivative) {
    using Ad = Eigen::AutoDiffScalar<Eigen::Matrix<double, 1, 1>>;
    const Ad phi(0.4, Eigen::Matrix<double, 1, 1>::Zero());
    const Ad r(0.3, Eigen::Matrix<double, 1, 1>::Constant(1.0));
    const Ad est = c::burnett_normal_stress_difference(phi, r);
    const double l = c::mean_free_path(0.4);
    EXPECT_NEAR(est.value(), 0.4 * l * l * 0.09, 1e-16);
    EXPECT_NEAR(est.derivatives()(0), 2.0 * 0.4 * l * l * 0.3, 1e-15);  // 2 C phi lambda^2 r
}

// (9/8) (phi/(1 - phi)) F: at phi = 1/2 and Bo = 2 (F = pi/3), 3 pi/8; at phi = 0.6, (9/8)(3/2).
TEST(RumpfTensileStrength, HandValues) {
    const double pi = 3.14159265358979323846;
    EXPECT_NEAR(c::rumpf_tensile_strength(0.5, 2.0 * pi / 6.0), 3.0 * pi / 8.0, 1e-15);
    EXPECT_NEAR(c::rumpf_tensile_strength(0.6, 1.0), 27.0 / 16.0, 1e-15);
    // Linear in the bond force; grows without bound towards phi = 1 (eps -> 0).
    EXPECT_NEAR(c::rumpf_tensile_strength(0.3, 4.0), 4.0 * c::rumpf_tensile_strength(0.3, 1.0),
                1e-15);
    EXPECT_GT(c::rumpf_tensile_strength(0.6, 1.0), c::rumpf_tensile_strength(0.5, 1.0));
    for (double bad : {0.0, 1.0, -0.2, 1.5, std::nan("")})
        EXPECT_THROW(c::rumpf_tensile_strength(bad, 1.0), c::DomainError) << bad;
}
