// coarse.samples_per_snapshot (variance reduction): samples between snapshots are moved with the
// wave onto the snapshot's position and averaged into its record (dem/wave.hpp add_sample); the
// driver takes them at fixed step offsets without changing the trajectory, and a run
// interrupted between two samples resumes bit for bit.
#include <gtest/gtest.h>

#include <cmath>
#include <csignal>
#include <filesystem>
#include <numbers>
#include <random>

#include "dem/observers.hpp"
#include "dem/run.hpp"
#include "dem/wave.hpp"

namespace bedwave::dem {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

// A cosine wave of phi travelling at speed c (a rising wave moves to +z), and a second field
// (T) with independent noise of standard deviation sigma on every point.
CoarseProfile travelling(const CoarseGrid& g, std::uint32_t mask, double t, double c, double sigma,
                         std::mt19937_64& rng) {
    CoarseProfile p = CoarseProfile::zeros(g, mask);
    std::normal_distribution<double> noise(0.0, sigma);
    auto phi = p.field(CoarseField::phi);
    auto T = p.field(CoarseField::T);
    for (int k = 0; k < g.points; ++k) {
        const double z = g.z(k);
        phi[static_cast<std::size_t>(k)] = 0.45 + 0.1 * std::cos(kTwoPi * (z - c * t) / g.length);
        T[static_cast<std::size_t>(k)] = 0.01 + (sigma > 0.0 ? noise(rng) : 0.0);
    }
    return p;
}

struct Fixture {
    BoxGeometry box;
    CoarseGrid grid;
    std::uint32_t mask = field_bit(CoarseField::phi) | field_bit(CoarseField::T);
    WaveOptions options;
    Fixture() {
        box.L = {10.0, 10.0, 12.0};
        grid = make_coarse_grid(1.5, 10, box);
        options.snapshot_interval = 0.5;
    }
};

std::vector<double> record_field(const WaveAnalyzer& a, std::size_t record, CoarseField f) {
    const auto& slots = a.slots();
    const auto sl = static_cast<std::size_t>(
        std::find(slots.begin(), slots.end(), static_cast<int>(f)) - slots.begin());
    const auto M = static_cast<std::size_t>(a.grid().points);
    const auto& v = a.average_records().at(record).fields;
    return {v.begin() + static_cast<std::ptrdiff_t>(sl * M),
            v.begin() + static_cast<std::ptrdiff_t>((sl + 1) * M)};
}

// Without noise, every sample shifted by the interpolated phase is the snapshot itself, up to
// the linear interpolation on the fine grid (s = 0.15; |f''| s^2/8 = 0.1 (2 pi/12)^2 0.15^2/8
// = 8e-5). The plain mean of the unshifted samples is off by the wave's motion in between
// (c = 1: up to 0.5 length units, an error of order 0.1 * 2 pi/12 * 0.25 = 0.013).
TEST(DemSampling, SamplesMoveWithTheWaveOntoTheSnapshot) {
    Fixture f;
    std::mt19937_64 rng(1);
    const double c = 1.0;
    WaveAnalyzer a(f.grid, f.mask, f.options);
    a.add(Phase::Average, 0.0, travelling(f.grid, f.mask, 0.0, c, 0.0, rng));
    for (int j = 1; j <= 4; ++j)
        a.add_sample(0.1 * j, travelling(f.grid, f.mask, 0.1 * j, c, 0.0, rng));
    EXPECT_EQ(a.pending_samples(), 4u);
    const CoarseProfile snap = travelling(f.grid, f.mask, 0.5, c, 0.0, rng);
    a.add(Phase::Average, 0.5, snap);
    EXPECT_EQ(a.pending_samples(), 0u);
    ASSERT_EQ(a.average_records().size(), 2u);
    const auto phi = record_field(a, 1, CoarseField::phi);
    double worst = 0.0, naive = 0.0;
    for (int k = 0; k < f.grid.points; ++k) {
        const auto kk = static_cast<std::size_t>(k);
        worst = std::max(worst, std::abs(phi[kk] - snap.field(CoarseField::phi)[kk]));
        double plain = snap.field(CoarseField::phi)[kk];
        for (int j = 1; j <= 4; ++j)
            plain += travelling(f.grid, f.mask, 0.1 * j, c, 0.0, rng).field(CoarseField::phi)[kk];
        naive = std::max(naive, std::abs(plain / 5.0 - snap.field(CoarseField::phi)[kk]));
    }
    EXPECT_LT(worst, 1e-4);
    EXPECT_GT(naive, 5e-3);
    // A wave moving the other way (and a phase difference across the branch cut of arg).
    WaveAnalyzer b(f.grid, f.mask, f.options);
    b.add(Phase::Average, 10.0, travelling(f.grid, f.mask, 10.0, -c, 0.0, rng));
    for (int j = 1; j <= 4; ++j)
        b.add_sample(10.0 + 0.1 * j, travelling(f.grid, f.mask, 10.0 + 0.1 * j, -c, 0.0, rng));
    const CoarseProfile back = travelling(f.grid, f.mask, 10.5, -c, 0.0, rng);
    b.add(Phase::Average, 10.5, back);
    const auto phi_b = record_field(b, 1, CoarseField::phi);
    for (int k = 0; k < f.grid.points; ++k)
        EXPECT_NEAR(phi_b[static_cast<std::size_t>(k)],
                    back.field(CoarseField::phi)[static_cast<std::size_t>(k)], 1e-4);
}

// m samples of independent noise: the record's noise falls as 1/sqrt(m). Over 40 records x 80
// points (3200 values) the sample standard deviation is within 2.5 % of its expectation at 1
// sigma, so the 10 % tolerance is a 4-sigma band.
TEST(DemSampling, AveragingSamplesReducesIndependentNoiseBySqrtM) {
    Fixture f;
    std::mt19937_64 rng(7);
    const double sigma = 1e-3, c = 0.4;
    for (int m : {1, 4}) {
        WaveAnalyzer a(f.grid, f.mask, f.options);
        a.add(Phase::Average, 0.0, travelling(f.grid, f.mask, 0.0, c, sigma, rng));
        for (int r = 1; r <= 40; ++r) {
            const double t0 = 0.5 * (r - 1);
            for (int j = 1; j < m; ++j) {
                const double t = t0 + 0.5 * j / m;
                a.add_sample(t, travelling(f.grid, f.mask, t, c, sigma, rng));
            }
            a.add(Phase::Average, 0.5 * r, travelling(f.grid, f.mask, 0.5 * r, c, sigma, rng));
        }
        double ss = 0.0;
        std::size_t n = 0;
        for (std::size_t r = 1; r < a.average_records().size(); ++r)
            for (double v : record_field(a, r, CoarseField::T)) {
                ss += (v - 0.01) * (v - 0.01);
                ++n;
            }
        const double sd = std::sqrt(ss / static_cast<double>(n));
        // The shift's linear interpolation also averages neighbouring points: a sample shifted by
        // a fraction a of a grid step has variance (1 - 2a(1 - a)) sigma^2, so the expected
        // variance for m = 4 lies between sigma^2/4 (a = 0) and (1 + 3/2)/4 / 4 sigma^2.
        if (m == 1) {
            EXPECT_NEAR(sd, sigma, 0.1 * sigma);
        } else {
            EXPECT_LT(sd, 0.55 * sigma * 1.1);
            EXPECT_GT(sd, 0.40 * sigma * 0.9);
        }
    }
}

// A small fluidized bed with everything on (as in dem_invariance.cpp).
Scene bed() {
    Scene s;
    s.box.size = {5.0, 5.0, 9.0};
    s.box.phi_avg = 0.4;
    s.dem.threads = 1;
    s.dem.initial_temperature = 1.0;
    s.particles.bond_number = 0.5;
    s.dem.t_spinup = 0.02;
    s.dem.t_average = 0.04;
    s.dem.snapshot_interval = 0.005;
    s.dem.checkpoint_interval = 0.0;
    s.coarse.dz = 1.5;
    s.coarse.subgrid = 4;
    return s;
}

// The wave observer, with a SIGINT at a chosen sample and a log of the sample times.
class SampledSink : public SnapshotSink {
  public:
    SampledSink(const Scene& s, int stop_at_sample) : obs_(s), stop_at_(stop_at_sample) {}
    bool wants_pair_forces() const override { return obs_.wants_pair_forces(); }
    int samples_per_snapshot() const override { return obs_.samples_per_snapshot(); }
    void on_sample(double t, const ParticleState& st, const BoxGeometry& b,
                   const std::vector<PairForce>* pairs) override {
        EXPECT_NE(pairs, nullptr);
        sample_t.push_back(t);
        obs_.on_sample(t, st, b, pairs);
        if (static_cast<int>(sample_t.size()) == stop_at_) std::raise(SIGINT);
    }
    void on_snapshot(Phase p, double t, const ParticleState& st, const BoxGeometry& b,
                     const std::vector<PairForce>* pairs) override {
        snapshot_t.push_back(t);
        obs_.on_snapshot(p, t, st, b, pairs);
    }
    bool spinup_complete(double t) override { return obs_.spinup_complete(t); }
    std::vector<std::uint8_t> save_state() const override { return obs_.save_state(); }
    void restore_state(const std::vector<std::uint8_t>& b) override { obs_.restore_state(b); }
    const WaveObserver& observer() const { return obs_; }
    std::vector<double> sample_t, snapshot_t;

  private:
    WaveObserver obs_;
    int stop_at_;
};

TEST(DemSampling, DriverSamplesBetweenAveragingSnapshotsWithoutChangingTheTrajectory) {
    Scene one = bed();
    one.coarse.samples_per_snapshot = 1;
    Scene four = bed();
    four.coarse.samples_per_snapshot = 4;
    SampledSink a(one, -1), b(four, -1);
    const DemRunResult ra = run_dem(one, DemRunIo{"", false, 0, true}, &a);
    const DemRunResult rb = run_dem(four, DemRunIo{"", false, 0, true}, &b);
    ASSERT_TRUE(ra.completed && rb.completed);
    EXPECT_TRUE(a.sample_t.empty());
    EXPECT_EQ(ra.timeseries.temperature, rb.timeseries.temperature);
    EXPECT_EQ(ra.timeseries.pressure, rb.timeseries.pressure);
    EXPECT_EQ(ra.timeseries.superficial_velocity, rb.timeseries.superficial_velocity);
    EXPECT_EQ(ra.steps, rb.steps);
    EXPECT_EQ(a.snapshot_t, b.snapshot_t);
    // 8 averaging intervals x 3 samples, none in the spin-up (4 snapshots), each strictly inside
    // its interval at the step offsets j n/4.
    ASSERT_EQ(b.sample_t.size(), 24u);
    const long long n = std::llround(one.dem.snapshot_interval / ra.dt);
    for (std::size_t q = 0; q < b.sample_t.size(); ++q) {
        const std::size_t interval = q / 3;
        const long long j = static_cast<long long>(q % 3) + 1;
        const long long base = (4 + static_cast<long long>(interval)) * n;
        EXPECT_DOUBLE_EQ(b.sample_t[q], static_cast<double>(base + j * n / 4) * ra.dt);
    }
    // The records did take the samples: same count, other values.
    const auto& A = a.observer().analyzer().average_records();
    const auto& B = b.observer().analyzer().average_records();
    ASSERT_EQ(A.size(), 8u);
    ASSERT_EQ(B.size(), 8u);
    EXPECT_NE(A.back().fields, B.back().fields);
    EXPECT_EQ(A.back().t, B.back().t);
}

TEST(DemSampling, RunInterruptedBetweenSamplesResumesBitExact) {
    Scene scene = bed();
    scene.coarse.samples_per_snapshot = 4;
    const auto dir = std::filesystem::temp_directory_path() / "bedwave_dem_sampling_resume";
    std::filesystem::remove_all(dir);
    SampledSink whole(scene, -1);
    const DemRunResult cont = run_dem(scene, DemRunIo{"", false, 0, true}, &whole);
    ASSERT_TRUE(cont.completed);

    SampledSink part(scene, 8);  // the second sample of the third averaging interval
    const DemRunResult rp = run_dem(scene, DemRunIo{dir.string(), false, 0, true}, &part);
    ASSERT_FALSE(rp.completed);
    EXPECT_EQ(part.observer().analyzer().pending_samples(), 2u);
    SampledSink rest(scene, -1);
    const DemRunResult rr = run_dem(scene, DemRunIo{dir.string(), true, 0, true}, &rest);
    ASSERT_TRUE(rr.completed);
    EXPECT_EQ(rr.timeseries.temperature, cont.timeseries.temperature);
    EXPECT_EQ(rest.observer().save_state(), whole.observer().save_state());
    std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace bedwave::dem
