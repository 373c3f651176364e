// Initial states (SPEC 2.4): relaxed random packings up to phi 0.6 within seconds, the plug
// slab, the seeded wave, and the velocity distribution (temperature exact, zero momentum).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <complex>

#include "dem/initial_state.hpp"
#include "dem/neighbor_list.hpp"
#include "dem_test_util.hpp"

namespace bedwave::dem {
namespace {

double largest_overlap(const ParticleState& s, const PeriodicBox& box) {
    double worst = 0.0;
    for (const auto& [a, b] : brute_force_pairs(s, box, 1.0)) {
        double dx = s.x[a] - s.x[b], dy = s.y[a] - s.y[b], dz = s.z[a] - s.z[b];
        box.minimum_image<false>(dx, dy, dz);
        worst = std::max(worst, 1.0 - std::sqrt(dx * dx + dy * dy + dz * dz));
    }
    return worst;
}

TEST(DemInitialState, DenseRandomPackingRelaxesWithinSeconds) {
    Scene scene = test::dry_scene();
    scene.box.size = {10.0, 10.0, 8.7};
    scene.box.phi_avg = 0.6;  // ~1000 particles, beyond random sequential insertion (0.38)
    const PeriodicBox box{10.0, 10.0, 8.7};
    std::mt19937_64 rng(11);
    const auto t0 = std::chrono::steady_clock::now();
    const ParticleState s = make_initial_state(scene, box, particle_count(scene), rng);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_GT(s.size(), 990u);
    EXPECT_LT(largest_overlap(s, box), kRelaxedOverlap);
    EXPECT_LT(wall, 20.0);  // "within seconds" with margin for a loaded test machine
}

TEST(DemInitialState, VelocitiesHaveTheTemperatureAndNoMomentum) {
    Scene scene = test::dry_scene(6.0);
    scene.box.phi_avg = 0.3;
    scene.dem.initial_temperature = 0.7;
    Engine eng(scene, 3);
    const auto st = eng.stats();
    EXPECT_NEAR(st.temperature, 0.7, 1e-12);
    for (double p : st.momentum) EXPECT_LT(std::fabs(p), 1e-12);
    // Seeded: another realization differs, the same one repeats.
    Engine same(scene, 3), other(scene, 4);
    EXPECT_EQ(same.state().x, eng.state().x);
    EXPECT_NE(other.state().x, eng.state().x);
}

TEST(DemInitialState, PlugIsADenseSlabBelowAVoid) {
    Scene scene = test::dry_scene(6.0);
    scene.box.size = {6.0, 6.0, 18.0};
    scene.box.phi_avg = 0.3;
    scene.dem.initial_state = "plug";
    Engine eng(scene, 0);
    const auto& s = eng.state();
    const double h = static_cast<double>(s.size()) * kMass / (36.0 * kPlugStartPhi);  // 9 here
    for (double z : s.z) EXPECT_LT(z, h + 1e-9);
    EXPECT_LT(largest_overlap(s, eng.box()), kRelaxedOverlap);
}

TEST(DemInitialState, WaveSeedsOneFourierMode) {
    // Density 1 + 0.5 cos(2 pi z/L_z): first Fourier coefficient 0.25 per particle before the
    // relaxation, which smooths the densest part; require a clear mode 1 with the right phase
    // (densest at z = 0) and much weaker mode 2.
    Scene scene = test::dry_scene(6.0);
    scene.box.size = {6.0, 6.0, 18.0};
    scene.box.phi_avg = 0.3;
    scene.dem.initial_state = "wave";
    Engine eng(scene, 0);
    const auto& s = eng.state();
    std::complex<double> c1 = 0, c2 = 0;
    for (double z : s.z) {
        c1 += std::polar(1.0, -2.0 * kPi * z / 18.0);
        c2 += std::polar(1.0, -4.0 * kPi * z / 18.0);
    }
    const double n = static_cast<double>(s.size());
    EXPECT_GT(c1.real() / n, 0.15);
    EXPECT_LT(std::abs(c1.imag()) / n, 0.08);  // ~3 sigma of sqrt(1/(2N))
    EXPECT_LT(std::abs(c2) / n, 0.1);
}

}  // namespace
}  // namespace bedwave::dem
