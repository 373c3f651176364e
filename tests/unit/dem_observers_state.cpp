// Checkpoint round trip of the observers: an interrupted and restored run gives the same
// averages as the uninterrupted one, bit for bit (SPEC 2.4 restart, 2.6).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>

#include "core/errors.hpp"
#include "dem/observers.hpp"
#include "dem_observers_synthetic.hpp"

using namespace bedwave::dem;

namespace {

constexpr double pi = std::numbers::pi;

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
    return a.size() == b.size() &&
           (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}
bool same_bits(double a, double b) {
    return std::memcmp(&a, &b, sizeof(double)) == 0;
}

void feed(WaveObserver& obs, const bedwave::test::SyntheticWave& w, int from, int to) {
    for (int q = from; q < to; ++q) {
        const double t = 0.5 * q;
        const auto s = w.at(t);
        const auto pairs = bedwave::test::SyntheticWave::pairs(s, w.box);
        obs.on_snapshot(q < 20 ? Phase::Spinup : Phase::Average, t, s, w.box, &pairs);
    }
}

bedwave::test::SyntheticWave wave(const bedwave::Scene& scene) {
    bedwave::test::SyntheticWave w;
    w.box.L = scene.box.size;
    w.density = [](double z) { return 0.4 + 0.1 * std::cos(2 * pi * z / 12.0); };
    w.u_z = [](double z) { return 0.05 * std::sin(2 * pi * z / 12.0); };
    w.particles = 700;
    return w;
}

}  // namespace

TEST(WaveObserverState, RestoredRunEqualsUninterruptedRunBitForBit) {
    bedwave::Scene scene;
    scene.box.size = {8, 8, 12};
    const auto w = wave(scene);
    WaveOptions o;
    o.window = 5.0;  // short windows so spin-up and mode windows are exercised
    WaveObserver whole(scene, 0, o);
    feed(whole, w, 0, 60);

    WaveObserver first(scene, 0, o);
    feed(first, w, 0, 35);
    const auto bytes = first.save_state();
    WaveObserver resumed(scene, 0, o);
    resumed.restore_state(bytes);
    EXPECT_EQ(resumed.spinup_complete(17.0), first.spinup_complete(17.0));
    feed(resumed, w, 35, 60);

    const auto a = whole.result(), b = resumed.result();
    EXPECT_EQ(a.profiles.snapshots, 40u);
    EXPECT_TRUE(same_bits(a.profiles.z, b.profiles.z));
    const auto fa = a.profiles.fields(), fb = b.profiles.fields();
    ASSERT_EQ(fa.size(), fb.size());
    for (std::size_t q = 0; q < fa.size(); ++q) {
        EXPECT_EQ(fa[q].first, fb[q].first);
        EXPECT_TRUE(same_bits(fa[q].second->mean, fb[q].second->mean)) << fa[q].first;
        EXPECT_TRUE(same_bits(fa[q].second->std, fb[q].second->std)) << fa[q].first;
    }
    EXPECT_EQ(a.profiles.branch, b.profiles.branch);
    EXPECT_TRUE(same_bits(a.summary.speed, b.summary.speed));
    EXPECT_TRUE(same_bits(a.summary.mode_spectrum, b.summary.mode_spectrum));
    EXPECT_TRUE(same_bits(a.summary.amplitude, b.summary.amplitude));
    EXPECT_EQ(a.summary.waves_in_box, b.summary.waves_in_box);
    EXPECT_EQ(whole.save_state(), resumed.save_state());
    EXPECT_EQ(whole.analyzer().spinup_windows().size(), resumed.analyzer().spinup_windows().size());
}

TEST(WaveObserverState, ForeignOrTruncatedStateIsRejected) {
    bedwave::Scene scene;
    scene.box.size = {8, 8, 12};
    WaveObserver a(scene, 0);
    feed(a, wave(scene), 0, 22);
    auto bytes = a.save_state();
    WaveObserver other_realization(scene, 1);
    EXPECT_THROW(other_realization.restore_state(bytes), bedwave::RunError);
    bedwave::Scene finer = scene;
    finer.coarse.dz = 1.0;
    WaveObserver other_grid(finer, 0);
    EXPECT_THROW(other_grid.restore_state(bytes), bedwave::RunError);
    bytes.pop_back();
    WaveObserver same(scene, 0);
    EXPECT_THROW(same.restore_state(bytes), bedwave::RunError);
}
