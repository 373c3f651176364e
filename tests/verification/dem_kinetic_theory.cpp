// Dry granular gases against kinetic theory and the integrator's order (SPEC 7):
// energy conservation for e = 1, mu = 0 at second order in dt; the equation of state of
// elastic hard spheres p = phi T (1 + 4 phi g0_CS); Haff's homogeneous cooling law.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "../unit/dem_test_util.hpp"

namespace bedwave::dem {
namespace {

double g0_cs(double phi) {
    return (2.0 - phi) / (2.0 * std::pow(1.0 - phi, 3));
}

// Mean relative deviation |E(t) - E(0)|/E(0) of E = kinetic + spring energy, sampled 400 times,
// every 0.16 t_c (the same instants for every dt), over 64 t_c (~2 collisions per particle).
// The instantaneous error of velocity Verlet is O(dt^2) during a contact; individual grazing
// contacts make the error of a single halving noisy, so the order is fitted over a factor 8.
double energy_error(double dt_factor) {
    Scene scene = test::dry_scene(5.0, 1.0, 0.0);
    scene.box.phi_avg = 0.3;
    scene.dem.initial_temperature = 1.0;
    scene.dem.dt_factor = dt_factor;
    Engine eng(scene, 0);
    eng.step(1, true);
    const auto s0 = eng.stats();
    const double e0 = s0.kinetic_energy + s0.potential_energy;
    const long long every = std::llround(0.16 / dt_factor);
    double sum = 0.0;
    const int samples = 400;
    for (int k = 0; k < samples; ++k) {
        eng.step(every, true);
        const auto s = eng.stats();
        sum += std::fabs(s.kinetic_energy + s.potential_energy - e0) / e0;
    }
    return sum / samples;
}

TEST(DemKineticTheory, EnergyConservedAtSecondOrder) {
    const double coarse = energy_error(0.08), mid = energy_error(0.02), fine = energy_error(0.01);
    std::printf("mean |dE|/E: dt_factor 0.08 %.3e  0.02 %.3e  0.01 %.3e\n", coarse, mid, fine);
    EXPECT_LT(mid, 1e-4);  // the scene default dt_factor 0.02
    const double order = std::log2(coarse / fine) / 3.0;
    EXPECT_GT(order, 1.7);
    EXPECT_LT(order, 2.6);
}

TEST(DemKineticTheory, ElasticGasPressureIsCarnahanStarling) {
    // Box pressure Tr(sigma)/3 (kinetic + contact virial) of an elastic frictionless gas,
    // sampled every 20 steps over ~12 time units; statistical error from 10 block means.
    // k_n = 2e5 at T = 1: the spheres overlap ~0.3 % of d_p in a collision, which lowers the
    // effective diameter and the collisional pressure by about that much: allowance 1 %.
    for (double phi : {0.1, 0.25, 0.4}) {
        Scene scene = test::dry_scene(6.0, 1.0, 0.0);
        scene.box.phi_avg = phi;
        scene.dem.initial_temperature = 1.0;
        scene.dem.dt_factor = 0.05;
        Engine eng(scene, 0);
        eng.step(2000);  // forget the initial (relaxed, non-equilibrium) structure
        const int blocks = 10, per_block = 600;
        std::vector<double> z(blocks, 0.0);
        for (int b = 0; b < blocks; ++b) {
            for (int k = 0; k < per_block; ++k) {
                eng.step(20, true);
                const auto s = eng.stats();
                z[b] += s.pressure / (phi * s.temperature);
            }
            z[b] /= per_block;
        }
        double mean = 0, var = 0;
        for (double v : z) mean += v / blocks;
        for (double v : z) var += (v - mean) * (v - mean) / (blocks - 1);
        const double err = std::sqrt(var / blocks);
        const double phi_a = static_cast<double>(eng.size()) * kMass / eng.box().volume();
        const double expected = 1.0 + 4.0 * phi_a * g0_cs(phi_a);
        std::printf("phi %.3f  p/(phi T) = %.4f +- %.4f  CS %.4f\n", phi_a, mean, err, expected);
        EXPECT_NEAR(mean, expected, 3.0 * err + 0.01 * expected) << "phi " << phi_a;
    }
}

TEST(DemKineticTheory, HaffCooling) {
    // e = 0.9, mu = 0, phi 0.1: T(t) = T0/(1 + t/t0)^2, 1/t0 = 4(1 - e^2) g0 phi sqrt(T0/pi)
    // (SPEC 7), up to t = t0/2 (T falls to 0.44 T0), well before clustering. A soft spring
    // (k_n = 2e3, overlaps ~2 %) keeps the run short; the Enskog rate has ~5 % corrections
    // (velocity correlations, non-Gaussian distribution), so the tolerance is 5 %.
    Scene scene = test::dry_scene(10.0, 0.9, 0.0, 2e3);
    scene.box.phi_avg = 0.1;
    scene.dem.initial_temperature = 1.0;
    scene.dem.dt_factor = 0.05;
    Engine eng(scene, 0);
    const double phi = static_cast<double>(eng.size()) * kMass / eng.box().volume();
    const double t0 = 1.0 / (4.0 * (1.0 - 0.81) * g0_cs(phi) * phi / std::sqrt(kPi));
    const double t_end = 0.5 * t0;
    const int samples = 10;
    const long long every = std::llround(t_end / samples / eng.dt());
    for (int k = 1; k <= samples; ++k) {
        eng.step(every);
        const double t = eng.time();
        const double haff = 1.0 / ((1.0 + t / t0) * (1.0 + t / t0));
        EXPECT_NEAR(eng.stats().temperature / haff, 1.0, 0.05) << "t = " << t;
        if (k == samples)
            std::printf("t/t0 %.2f  T/T_Haff %.4f\n", t / t0, eng.stats().temperature / haff);
    }
}

}  // namespace
}  // namespace bedwave::dem
