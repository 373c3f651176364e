// Gas coupling (SPEC 2.3): the discrete U_s balance makes the total gas force exactly the bed
// weight, so total momentum is conserved to round-off with gas and gravity; a homogeneous
// suspension needs U_s = (St/18)(1 - phi)^4.65.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <utility>

#include "../unit/dem_test_util.hpp"
#include "closures/drag.hpp"

namespace bedwave::dem {
namespace {

Scene bed_scene(double phi, const std::string& filter) {
    Scene s;
    s.box.size = {6.0, 6.0, 12.0};
    s.box.phi_avg = phi;
    s.dem.threads = 1;
    s.dem.initial_temperature = 1.0;
    s.dem.coupling_filter = filter;
    return s;
}

double momentum_norm(const Engine& e) {
    const auto p = e.stats().momentum;
    return std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
}

TEST(DemGasCoupling, MomentumConservedWithGasAndGravity) {
    for (const char* filter : {"hat", "gaussian"}) {
        Scene scene = bed_scene(0.35, filter);
        Engine eng(scene, 0);
        const double scale = static_cast<double>(eng.size()) * kMass;  // N m, |v| ~ 1
        ASSERT_LT(momentum_norm(eng) / scale, 1e-14);
        eng.step(3000);
        // Round-off of sums of ~1e3 terms of size N m g dt per step: ~1e-16 * sqrt(steps) * ...
        EXPECT_LT(momentum_norm(eng) / scale, 1e-11) << filter;
        // Without the discrete balance the grid form leaves a net force of a few per cent of
        // the weight: the two forms do differ at this noise level, so the test is not vacuous.
        EXPECT_GT(std::fabs(eng.superficial_velocity() - eng.superficial_velocity_grid()), 0.0);
    }
}

TEST(DemGasCoupling, MomentumConservedWithFiniteReDrag) {
    Scene scene = bed_scene(0.35, "hat");
    scene.gas.drag = "wen-yu";
    Engine eng(scene, 1);
    const double scale = static_cast<double>(eng.size()) * kMass;
    eng.step(2000);
    EXPECT_LT(momentum_norm(eng) / scale, 1e-11);
}

TEST(DemGasCoupling, HomogeneousSuspensionSuperficialVelocity) {
    // Short box (L_z = 3, two hat cells) with a large cross-section so each node averages
    // ~300 particles: the convexity bias of (1 - phi)^-4.65 on the node noise is then ~0.3 %,
    // and the time average over 40 snapshots removes most of the fluctuation. Tolerance 1 %.
    for (const auto& [phi, filter] :
         {std::pair{0.2, "hat"}, std::pair{0.4, "hat"}, std::pair{0.4, "gaussian"}}) {
        Scene scene;
        scene.dem.coupling_filter = filter;
        scene.box.size = {16.0, 16.0, 3.0};
        scene.box.phi_avg = phi;
        scene.dem.initial_temperature = 0.05;
        scene.dem.threads = 1;
        scene.gas.stokes = 55.0;
        Engine eng(scene, 0);
        const double phi_actual = static_cast<double>(eng.size()) * kMass / eng.box().volume();
        const double expected =
            closures::uniform_superficial_velocity(phi_actual, scene.gas.stokes);
        double u = 0, ug = 0;
        const int samples = 40;
        for (int k = 0; k < samples; ++k) {
            eng.step(200);
            u += eng.superficial_velocity();
            ug += eng.superficial_velocity_grid();
        }
        u /= samples;
        ug /= samples;
        std::printf("phi %.2f %-8s U/U0 discrete %.5f grid %.5f\n", phi, filter, u / expected,
                    ug / expected);
        EXPECT_NEAR(u / expected, 1.0, 1e-2) << "phi " << phi << " " << filter;
        EXPECT_NEAR(ug / expected, 1.0, 1e-2) << "phi " << phi << " " << filter;
    }
}

}  // namespace
}  // namespace bedwave::dem
