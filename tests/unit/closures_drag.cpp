// Drag (closures/drag.hpp): Wen-Yu in the Stokes limit, full Wen-Yu with Rowe's C_D, the
// slip -> 0 limit, the homogeneous superficial velocity, the drag registry and AD derivatives.
#include <gtest/gtest.h>

#include <Eigen/Core>  // AutoDiff needs Core first (Eigen 3.4)
#include <unsupported/Eigen/AutoDiff>

#include <cmath>
#include <string>

#include "closures/drag.hpp"
#include "closures_reference.hpp"

namespace c = bedwave::closures;

TEST(Drag, WenYuStokesLiteralValues) {
    // 18 phi (1 - phi)^(-2.65) / St at St = 55 (independent Python evaluation).
    EXPECT_NEAR(c::beta_wen_yu_stokes(0.05, 55.0), 0.01874615769003856, 1e-16);
    EXPECT_NEAR(c::beta_wen_yu_stokes(0.3, 55.0), 0.252651141227584, 1e-15);
    EXPECT_NEAR(c::beta_wen_yu_stokes(0.55, 55.0), 1.4936861139587618, 1e-14);
    for (double phi : {0.01, 0.2, 0.44, 0.6}) {
        for (double st : {14.0, 28.0, 55.0}) {
            EXPECT_NEAR(c::beta_wen_yu_stokes(phi, st), ref::beta_stokes(phi, st),
                        1e-14 * ref::beta_stokes(phi, st));
        }
    }
}

TEST(Drag, FullWenYuLiteralValuesAndReference) {
    const double st = 55.0, r = 1.4e-3;
    // Re = (1 - phi) r St |slip|: 0.00539, 0.539 and 6930 (the C_D = 0.44 regime).
    EXPECT_NEAR(c::beta_wen_yu(0.3, 0.1, st, r), 0.253698785890867, 1e-15);
    EXPECT_NEAR(c::beta_wen_yu(0.3, 10.0, st, r), 0.27743757267585567, 1e-15);
    EXPECT_NEAR(c::beta_wen_yu(0.1, 1e5, st, r), 5.497203761353198, 1e-13);
    for (double phi : {0.05, 0.3, 0.55}) {
        for (double slip : {1e-3, 0.5, 20.0, 3e4}) {
            const double want = ref::beta_wen_yu(phi, slip, st, r);
            EXPECT_NEAR(c::beta_wen_yu(phi, slip, st, r), want, 1e-13 * want) << phi << " " << slip;
        }
    }
    // Rowe's C_D itself: 24/Re (1 + 0.15 Re^0.687) below Re = 1000, 0.44 above.
    EXPECT_NEAR(c::rowe_cd(1.0), 24.0 * 1.15, 1e-14);
    EXPECT_NEAR(c::rowe_cd(999.0), 24.0 / 999.0 * (1.0 + 0.15 * std::pow(999.0, 0.687)), 1e-15);
    EXPECT_EQ(c::rowe_cd(1000.0), 0.44);
    EXPECT_EQ(c::rowe_cd(5e4), 0.44);
}

TEST(Drag, WenYuTendsToStokesAsSlipVanishes) {
    const double st = 55.0, r = 1.4e-3;
    for (double phi : {0.05, 0.3, 0.55}) {
        const double stokes = c::beta_wen_yu_stokes(phi, st);
        double prev_excess = INFINITY;
        for (double slip : {10.0, 1.0, 1e-2, 1e-4, 1e-6, 1e-8}) {
            // beta / beta_stokes = 1 + 0.15 Re^0.687 exactly, so the excess shrinks with slip.
            const double re = (1.0 - phi) * r * st * slip;
            const double ratio = c::beta_wen_yu(phi, slip, st, r) / stokes;
            EXPECT_NEAR(ratio, 1.0 + 0.15 * std::pow(re, 0.687), 1e-13) << phi << " " << slip;
            EXPECT_LT(ratio - 1.0, prev_excess);
            prev_excess = ratio - 1.0;
        }
        EXPECT_LT(prev_excess, 1e-7);
        EXPECT_EQ(c::beta_wen_yu(phi, 0.0, st, r), stokes);  // evaluated exactly at zero slip
    }
}

TEST(Drag, UniformSuperficialVelocityCarriesTheBed) {
    // In a uniform bed at rest the drag beta U_s/(1 - phi)^2 balances the weight phi
    // (SPEC 2.3 homogeneous check): U_s = (St/18)(1 - phi)^4.65.
    for (double phi : {0.1, 0.36, 0.44, 0.52}) {
        for (double st : {14.0, 55.0}) {
            const double us = c::uniform_superficial_velocity(phi, st);
            EXPECT_NEAR(us, st / 18.0 * std::pow(1.0 - phi, 4.65), 1e-14 * us);
            const double drag = c::beta_wen_yu_stokes(phi, st) * us / std::pow(1.0 - phi, 2);
            EXPECT_NEAR(drag, phi, 1e-14);
        }
    }
}

TEST(Drag, RegistryByName) {
    EXPECT_EQ(c::drag_kind("wen-yu-stokes"), c::DragKind::WenYuStokes);
    EXPECT_EQ(c::drag_kind("wen-yu"), c::DragKind::WenYu);
    try {
        c::drag_kind("gidaspow");
        FAIL() << "unknown drag law accepted";
    } catch (const c::DomainError& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("gidaspow"), std::string::npos) << msg;
        EXPECT_NE(msg.find("wen-yu-stokes"), std::string::npos) << msg;
    }
}

TEST(Drag, AutoDiffDerivativesMatchFiniteDifferences) {
    using Ad = Eigen::AutoDiffScalar<Eigen::VectorXd>;
    const double st = 55.0, r = 1.4e-3;
    for (double phi : {0.02, 0.3, 0.6}) {
        const Ad f(phi, 2, 0);
        // Stokes form in phi.
        const Ad b = c::beta_wen_yu_stokes(f, st);
        const double fd = ref::central_difference(
            [&](double x) { return c::beta_wen_yu_stokes(x, st); }, phi, 1e-6 * phi);
        EXPECT_TRUE(ref::close(b.derivatives()(0), fd, 1e-7)) << phi;
        // Full Wen-Yu in (phi, slip), in the Rowe branch and the C_D = 0.44 branch.
        for (double slip : {0.3, 40.0, 3e4}) {
            const Ad s(slip, 2, 1);
            const Ad w = c::beta_wen_yu(f, s, st, r);
            EXPECT_NEAR(w.value(), c::beta_wen_yu(phi, slip, st, r), 1e-14 * w.value());
            const double d_phi = ref::central_difference(
                [&](double x) { return c::beta_wen_yu(x, slip, st, r); }, phi, 1e-6 * phi);
            const double d_s = ref::central_difference(
                [&](double x) { return c::beta_wen_yu(phi, x, st, r); }, slip, 1e-6 * slip);
            EXPECT_TRUE(ref::close(w.derivatives()(0), d_phi, 1e-6))
                << phi << " " << slip << " " << w.derivatives()(0) << " " << d_phi;
            EXPECT_TRUE(ref::close(w.derivatives()(1), d_s, 1e-6, 1e-12))
                << phi << " " << slip << " " << w.derivatives()(1) << " " << d_s;
        }
    }
}
