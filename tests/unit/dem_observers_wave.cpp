// WaveObserver end to end on synthetic particle snapshots of a travelling wave: the
// coarse-grained, folded profiles and the speed come back (SPEC 2.5-2.6).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "dem/observers.hpp"
#include "dem_observers_synthetic.hpp"

using namespace bedwave::dem;

namespace {
constexpr double pi = std::numbers::pi;
constexpr double Lz = 18.0;
double P(double z) {
    return 0.4 + 0.15 * std::cos(2 * pi * z / Lz) + 0.05 * std::cos(4 * pi * z / Lz);
}
// P smoothed by the hat: mode n is multiplied by the hat's transfer function
// sinc^2(pi n dz/L).
double P_hat(double z, double dz) {
    auto t = [&](int n) {
        const double a = pi * n * dz / Lz;
        return std::pow(std::sin(a) / a, 2);
    };
    return 0.4 + 0.15 * t(1) * std::cos(2 * pi * z / Lz) + 0.05 * t(2) * std::cos(4 * pi * z / Lz);
}
}  // namespace

TEST(WaveObserver, SyntheticParticleWaveGivesSpeedProfileAndTemperature) {
    bedwave::Scene scene;
    scene.box.size = {10, 10, Lz};
    scene.coarse.observables = {"phi", "velocity", "temperature_tensor", "stress", "rdf"};
    bedwave::test::SyntheticWave w;
    w.box.L = scene.box.size;
    w.density = P;
    const double U = 0.05;
    w.u_z = [&](double z) { return U * std::sin(2 * pi * z / Lz); };
    w.speed = 0.36;
    w.fluctuation = 0.1;
    w.particles = static_cast<std::size_t>(std::lround(0.4 * 1800 / (pi / 6)));
    WaveObserver obs(scene);
    EXPECT_TRUE(obs.wants_pair_forces());
    for (int q = 0; q < 60; ++q) {
        const double t = 0.5 * q;
        const auto s = w.at(t);
        const auto pairs = bedwave::test::SyntheticWave::pairs(s, w.box);
        obs.on_snapshot(Phase::Average, t, s, w.box, &pairs);
    }
    const auto r = obs.result();
    // Particle positions are shifted exactly, but the sampled hat field is not band-limited:
    // the phase carries a tiny aliasing wobble, hence 1e-3 rather than round-off.
    EXPECT_NEAR(r.summary.speed, 0.36, 1e-3);
    EXPECT_EQ(r.summary.waves_in_box, 1);
    EXPECT_TRUE(r.summary.present);
    const double dz = obs.grainer().grid().dz;
    for (std::size_t m = 0; m < r.profiles.z.size(); ++m) {
        const double xi = r.profiles.z[m];
        // Stratified sampling leaves ~1e-3 of particle-number noise in phi.
        EXPECT_NEAR(r.profiles.phi.mean[m], P_hat(xi, dz), 5e-3) << xi;
        // T = a^2 from the +-a fluctuations, plus the spread of u_z under the hat (< 2e-4).
        EXPECT_NEAR(r.profiles.T.mean[m], 0.01, 1e-3) << xi;
        EXPECT_NEAR(r.profiles.u_z.mean[m], U * std::sin(2 * pi * xi / Lz), 3e-3) << xi;
        EXPECT_GT(r.profiles.pressure.mean[m], 0.0);  // repulsive contacts + kinetic part
    }
    EXPECT_NEAR(r.summary.box_phi, w.particles * (pi / 6) / 1800.0, 1e-12);
    // The plug's share: the profile points above kPlugFractionPhi, against the analytic profile's
    // (the 5e-3 noise can move the one or two points nearest each crossing).
    {
        std::size_t above = 0;
        for (double xi : r.profiles.z) above += P_hat(xi, dz) > bedwave::kPlugFractionPhi;
        const double n = static_cast<double>(r.profiles.z.size());
        EXPECT_GT(above, 0u);
        EXPECT_NEAR(r.summary.plug_fraction, static_cast<double>(above) / n, 4.0 / n);
    }
    EXPECT_FALSE(r.profiles.g_contact.empty());
    EXPECT_FALSE(r.profiles.branch.empty());
}

TEST(WaveObserver, ObservablesNotListedAreNotComputed) {
    bedwave::Scene scene;
    scene.coarse.observables = {"phi", "velocity"};
    WaveObserver obs(scene);
    EXPECT_FALSE(obs.wants_pair_forces());
    bedwave::test::SyntheticWave w;
    w.box.L = scene.box.size;
    w.density = P;
    w.u_z = [](double) { return 0.0; };
    for (int q = 0; q < 4; ++q) obs.on_snapshot(Phase::Average, q, w.at(q), w.box, nullptr);
    const auto r = obs.result();
    EXPECT_FALSE(r.profiles.phi.empty());
    EXPECT_FALSE(r.profiles.u_z.empty());
    EXPECT_TRUE(r.profiles.T.empty());
    EXPECT_TRUE(r.profiles.sigma_zz.empty());
    EXPECT_TRUE(r.profiles.g_contact.empty());
    EXPECT_TRUE(r.profiles.branch.empty());  // needs T for the 0.02 sqrt(T) band
    EXPECT_FALSE(r.profiles.dudz.empty());
}
