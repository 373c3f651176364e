// dem.coupling_steps = k (CFD-DEM's coupling interval): the gas passes run every k steps, and
// between them the drag coefficients and u_s(z_p) of the last pass are held while U_s is solved
// with the current velocities. What must hold: the total gas force stays N m g, so the
// momentum is conserved as with k = 1; threads and restarts stay bit-exact (the cycle is
// counted from the step number, and a stop signal waits for a cycle's end); the difference
// from the every-step gas (k = 1, the paper's) is first order in k; and a k that does not
// divide the snapshot steps, or the LAMMPS backend, or a resume with another k, is refused by
// name.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>

#include "core/errors.hpp"
#include "core/scene.hpp"
#include "dem/checkpoint.hpp"
#include "dem/engine.hpp"
#include "dem/run.hpp"
#include "dem/snapshot_sink.hpp"
#include "dem_test_util.hpp"

namespace bedwave::dem {
namespace {

using test::bit_equal;
using test::by_id;

// A small fluidized bed with gas, gravity and friction; large: above the size where the
// engine renumbers particles in space (their gas coefficients must follow them).
Scene gas_scene(int coupling_steps, int threads = 1, bool large = false) {
    Scene s;
    s.box.size =
        large ? std::array<double, 3>{8.0, 8.0, 11.0} : std::array<double, 3>{5.0, 5.0, 9.0};
    s.box.phi_avg = 0.4;
    s.dem.threads = threads;
    s.dem.initial_temperature = 1.0;
    s.dem.coupling_steps = coupling_steps;
    derive(s);
    return s;
}

// The largest difference of any velocity component, particles matched by id.
double max_velocity_difference(const ParticleState& a, const ParticleState& b) {
    double m = 0.0;
    for (auto f : {&ParticleState::vx, &ParticleState::vy, &ParticleState::vz}) {
        const auto va = by_id(a, a.*f), vb = by_id(b, b.*f);
        for (std::size_t i = 0; i < va.size(); ++i) m = std::max(m, std::fabs(va[i] - vb[i]));
    }
    return m;
}

}  // namespace

TEST(DemCouplingSteps, ThreadsAndAnEngineRestartStayBitExact) {
    for (int k : {3, 4}) {
        Scene one = gas_scene(k, 1, true), two = gas_scene(k, 2, true);
        one.dem.initial_temperature = two.dem.initial_temperature = 20.0;  // renumberings
        // k = 3 under Lees-Edwards shear: the held steps take the peculiar velocity too.
        if (k == 3) one.box.shear_rate = two.box.shear_rate = 0.3;
        Engine a(one, 0), b(two, 0);
        a.step(600);
        b.step(600);
        EXPECT_EQ(b.threads(), 2);
        EXPECT_TRUE(bit_equal(a.state(), b.state())) << "k " << k;
        EXPECT_EQ(a.superficial_velocity(), b.superficial_velocity());
        const auto& ids = a.state().id;
        EXPECT_FALSE(std::is_sorted(ids.begin(), ids.end()));  // renumbered between passes

        // A restart at a cycle's end (step 300 = 100 k or 75 k) continues bit for bit.
        Engine first(one, 0), second(one, 7);
        first.step(300);
        EXPECT_TRUE(first.between_gas_cycles());
        const Engine::Snapshot snap = first.save();
        second.step(50);
        second.restore(snap);
        second.step(300);
        EXPECT_TRUE(bit_equal(a.state(), second.state())) << "k " << k;
        // Not at a cycle's end: the engine says so (the driver then steps on before it stops),
        // and a state saved there (as an every-step run would) is refused by name.
        first.step(1);
        EXPECT_FALSE(first.between_gas_cycles());
        Engine third(one, 0);
        try {
            third.restore(first.save());
            ADD_FAILURE() << "a state inside a gas cycle was restored";
        } catch (const RunError& e) {
            EXPECT_NE(std::string(e.what()).find("dem.coupling_steps"), std::string::npos);
        }
    }
}

TEST(DemCouplingSteps, TheTotalMomentumIsConservedAsWithTheEveryStepGas) {
    // Gas (exactly N m g in total) against gravity, contacts in pairs: the total momentum of
    // the particles stays where it started, to round-off, at every step, held or not.
    // Measured: at most 3.7e-14 (172 particles, 228 steps, every k); tolerance 1e-11 N. With
    // U_s held as well (the first version), it moved by 3.4e-5 within 25 steps at k = 4, and
    // the mean superficial velocity of the 18-box wave fell by 1 % (3 standard errors) at k =
    // 27 (docs/numerics.md).
    for (int k : {1, 4, 16}) {
        Engine e(gas_scene(k), 0);
        auto momentum = [&] {
            std::array<double, 3> p{0, 0, 0};
            for (std::size_t i = 0; i < e.size(); ++i) {
                p[0] += e.state().vx[i];
                p[1] += e.state().vy[i];
                p[2] += e.state().vz[i];
            }
            return p;
        };
        const auto p0 = momentum();
        for (int chunk = 0; chunk < 8; ++chunk) {
            e.step(25 + chunk);  // ends inside cycles and at their ends
            const auto p = momentum();
            for (int d = 0; d < 3; ++d)
                EXPECT_NEAR(p[d], p0[d], 1e-11 * static_cast<double>(e.size()))
                    << "k " << k << " component " << d << " after chunk " << chunk;
        }
    }
}

TEST(DemCouplingSteps, TheDifferenceFromTheEveryStepGasIsFirstOrderInTheInterval) {
    // From one state, 200 steps (4 collision times) with the gas every 1, 2, 4, 8, 16 steps.
    // Held between passes are u_s(z_p), phi_p, the drag coefficients and U_s, which change on
    // the scale of the particles' drift over the coupling grid and of their drag time (St
    // (1 - phi)^3.65 / 18, about 0.5 here, against k dt <= 16 x 7.2e-5): so the velocity
    // difference from k = 1 is small and grows in proportion to k - 1 (a first-order hold).
    // Measured: 3.3e-5, 1.0e-4, 2.3e-4, 5.1e-4 for k = 2, 4, 8, 16, ratios 3.0, 2.3, 2.2
    // against (k - 1) ratios 3, 2.33, 2.14. Tolerance on the ratios: [1.4, 3.5], for the
    // collisions' amplification of the difference. Not longer: by step 400 a contact that
    // starts one step apart (a discrete event) gives every k > 1 the same 2.6e-3.
    std::array<double, 4> diff{};
    const Engine ref = [] {
        Engine e(gas_scene(1), 0);
        e.step(200);
        return e;
    }();
    const double v_scale = [&] {
        double m = 0.0;
        for (double v : ref.state().vz) m = std::max(m, std::fabs(v));
        return m;
    }();
    ASSERT_GT(v_scale, 0.1);
    const std::array<int, 4> ks = {2, 4, 8, 16};
    for (std::size_t i = 0; i < ks.size(); ++i) {
        Engine e(gas_scene(ks[i]), 0);
        e.step(200);
        diff[i] = max_velocity_difference(ref.state(), e.state());
    }
    for (std::size_t i = 0; i < ks.size(); ++i) {
        EXPECT_GT(diff[i], 0.0) << "k " << ks[i];  // the hold does change the trajectory
        EXPECT_LT(diff[i], 1e-3 * v_scale) << "k " << ks[i];
    }
    for (std::size_t i = 1; i < ks.size(); ++i) {
        const double ratio = diff[i] / diff[i - 1];
        EXPECT_GT(ratio, 1.4) << "k " << ks[i] << " over " << ks[i - 1];
        EXPECT_LT(ratio, 3.5) << "k " << ks[i] << " over " << ks[i - 1];
    }
}

namespace {

// Raises SIGINT at the n-th sample between snapshots (in the averaging phase), which falls
// inside a gas cycle for the k used below.
class SampleInterrupt : public SnapshotSink {
  public:
    explicit SampleInterrupt(int stop_at) : stop_at_(stop_at) {}
    bool wants_pair_forces() const override { return false; }
    int samples_per_snapshot() const override { return 5; }
    void on_snapshot(Phase, double, const ParticleState&, const BoxGeometry&,
                     const std::vector<PairForce>*) override {
        ++snapshots_;
    }
    void on_sample(double, const ParticleState&, const BoxGeometry&,
                   const std::vector<PairForce>*) override {
        if (++samples_ == stop_at_) std::raise(SIGINT);
    }
    bool spinup_complete(double) override { return false; }
    std::vector<std::uint8_t> save_state() const override {
        return {static_cast<std::uint8_t>(snapshots_), static_cast<std::uint8_t>(samples_)};
    }
    void restore_state(const std::vector<std::uint8_t>& b) override {
        snapshots_ = b.at(0);
        samples_ = b.at(1);
    }
    int snapshots_ = 0, samples_ = 0;

  private:
    int stop_at_;
};

}  // namespace

TEST(DemCouplingSteps, AStopSignalInsideAGasCycleWaitsForItsEndAndResumesBitExactly) {
    Scene scene = gas_scene(1);
    scene.dem.snapshot_interval = 0.005;
    derive(scene);
    const long long snap = std::llround(scene.dem.snapshot_interval / scene.derived.dt);
    // The scene is built by hand: take k as a divisor of the snapshot steps that is not a
    // divisor of the sample offsets (snap / 5), so a sample falls inside a cycle.
    int k = 0;
    for (int c = 3; c < 40 && k == 0; ++c)
        if (snap % c == 0 && (snap / 5) % c != 0) k = c;
    ASSERT_GT(k, 0) << "no suitable k for " << snap << " snapshot steps";
    scene.dem.coupling_steps = k;
    scene.dem.t_spinup = 0.01;
    scene.dem.t_average = 0.03;
    scene.dem.checkpoint_interval = 0.0;
    const auto dir = std::filesystem::temp_directory_path() / "bedwave_coupling_steps_test";
    std::filesystem::remove_all(dir);

    SampleInterrupt never(-1);
    const DemRunResult cont = run_dem(scene, DemRunIo{"", false, 0, true}, &never);
    ASSERT_TRUE(cont.completed);

    SampleInterrupt stop(3);
    const DemRunResult part = run_dem(scene, DemRunIo{dir.string(), false, 0, true}, &stop);
    ASSERT_FALSE(part.completed);
    EXPECT_EQ(part.steps % k, 0) << "stopped at step " << part.steps << ", k " << k;
    ASSERT_TRUE(std::filesystem::exists(dir / "checkpoint.bin"));

    // A resume with another k (here the every-step gas) is refused by name, before anything is
    // overwritten: it would go on with a coupling that the run's outputs do not record.
    {
        Scene other = scene;
        other.dem.coupling_steps = 1;
        SampleInterrupt none(-1);
        try {
            (void)run_dem(other, DemRunIo{dir.string(), true, 0, true}, &none);
            FAIL() << "a checkpoint of k = " << k << " resumed with k = 1";
        } catch (const RunError& e) {
            const std::string what = e.what();
            EXPECT_NE(what.find("dem.coupling_steps = " + std::to_string(k)), std::string::npos)
                << what;
        }
    }
    SampleInterrupt rest(-1);
    const DemRunResult resumed = run_dem(scene, DemRunIo{dir.string(), true, 0, true}, &rest);
    ASSERT_TRUE(resumed.completed);
    test::expect_same_run(resumed, cont);
    std::filesystem::remove_all(dir);
}

TEST(DemCouplingSteps, AnIntervalThatDoesNotDivideTheSnapshotStepsIsRefusedByName) {
    const std::string base =
        "[scene]\nname = \"a\"\nstages = [\"dem\"]\n[dem]\nsnapshot_interval = 0.2\n";
    const Scene ok = parse_scene_string(base, {}, "a.toml");
    const long long snap = std::llround(0.2 / ok.derived.dt);
    int bad = 2;
    while (snap % bad == 0) ++bad;
    try {
        (void)parse_scene_string(base + "coupling_steps = " + std::to_string(bad) + "\n", {},
                                 "a.toml");
        FAIL() << "coupling_steps " << bad << " accepted with " << snap << " snapshot steps";
    } catch (const InputError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("dem.coupling_steps"), std::string::npos) << what;
        EXPECT_NE(what.find(std::to_string(snap)), std::string::npos) << what;
    }
    // A divisor is taken, and 0 is out of range.
    int good = 2;
    while (snap % good != 0) ++good;
    EXPECT_EQ(
        parse_scene_string(base + "coupling_steps = " + std::to_string(good) + "\n", {}, "a.toml")
            .dem.coupling_steps,
        good);
    EXPECT_THROW((void)parse_scene_string(base + "coupling_steps = 0\n", {}, "a.toml"), InputError);
}

// The checkpoint carries k (format 4), and a format-3 checkpoint (before k existed: the
// paper runs of sessions 11 - 13 were written so) is read as k = 1.
TEST(DemCouplingSteps, TheCheckpointCarriesTheIntervalAndAnOlderOneReadsAsOne) {
    const auto dir = std::filesystem::temp_directory_path() / "bedwave_coupling_steps_format";
    std::filesystem::create_directories(dir);
    const std::string path = (dir / "checkpoint.bin").string();
    Checkpoint c;
    c.particles = 7;
    c.dt = 0.25;
    c.seed = 11;
    c.coupling_steps = 3;
    c.sink_state = {1, 2, 3};
    write_checkpoint(path, c);
    std::vector<std::uint8_t> bytes = read_checkpoint_bytes(path);
    EXPECT_EQ(parse_checkpoint(bytes, path).coupling_steps, 3);
    // Format 3: the same bytes without k (the 4 bytes before the 8-byte end marker), version 3.
    ASSERT_GT(bytes.size(), 8u + 4u + 12u);
    std::uint32_t version = 0;
    std::memcpy(&version, bytes.data() + 8, sizeof version);
    ASSERT_EQ(version, kCheckpointVersion);
    version = 3;
    std::memcpy(bytes.data() + 8, &version, sizeof version);
    bytes.erase(bytes.end() - 12, bytes.end() - 8);
    const Checkpoint old = parse_checkpoint(bytes, path);
    EXPECT_EQ(old.coupling_steps, 1);
    EXPECT_EQ(old.particles, 7u);
    EXPECT_EQ(old.seed, 11u);
    EXPECT_EQ(old.sink_state, c.sink_state);
    std::filesystem::remove_all(dir);
}

}  // namespace bedwave::dem
