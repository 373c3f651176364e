// Invariances of the engine and the driver: 1, 2 and 3 threads bit-identical, restart (engine
// snapshot and run_dem checkpoint after SIGINT) bit-equal to a continuous run, and blow-up
// detection that names the step, particle and cause.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "core/errors.hpp"
#include "dem/run.hpp"
#include "dem_test_util.hpp"

namespace bedwave::dem {
namespace {

using test::bit_equal;
using test::by_id;

// A small fluidized bed with everything on: friction, cohesion, gas, gravity. The large
// variant (~600 particles) is above the size where the engine renumbers particles in space.
Scene full_scene(int threads, bool large = false) {
    Scene s;
    s.box.size =
        large ? std::array<double, 3>{8.0, 8.0, 11.0} : std::array<double, 3>{5.0, 5.0, 9.0};
    s.box.phi_avg = 0.4;
    s.dem.threads = threads;
    s.dem.initial_temperature = 1.0;
    s.particles.bond_number = 0.5;  // cohesion too
    return s;
}

double max_abs_diff(const ParticleState& a, const ParticleState& b,
                    ParticleArray ParticleState::*field) {
    const auto va = by_id(a, a.*field), vb = by_id(b, b.*field);
    double m = 0.0;
    for (std::size_t i = 0; i < va.size(); ++i) m = std::max(m, std::fabs(va[i] - vb[i]));
    return m;
}

TEST(DemInvariance, OneTwoAndThreeThreadsGiveBitIdenticalTrajectories) {
    // Forces are summed per particle over its own row of the contact list, and the gas and
    // stress sums per fixed chunk of particles, so the thread count does not change a single
    // bit of the trajectory, the stress or the pair forces.
    for (bool large : {false, true}) {
        Engine one(full_scene(1, large), 0), two_a(full_scene(2, large), 0),
            two_b(full_scene(2, large), 0), three(full_scene(3, large), 0);
        ASSERT_TRUE(bit_equal(one.state(), two_a.state()));  // same initial state
        // The last step collects the stress and the pair forces (summed per chunk too).
        for (auto* e : {&one, &two_a, &two_b, &three}) e->step(500, true, true);
        EXPECT_EQ(two_a.threads(), 2);
        EXPECT_EQ(three.threads(), 3);
        EXPECT_TRUE(bit_equal(two_a.state(), two_b.state()));
        EXPECT_TRUE(bit_equal(one.state(), two_a.state())) << "large " << large;
        EXPECT_TRUE(bit_equal(one.state(), three.state())) << "large " << large;
        EXPECT_EQ(one.superficial_velocity(), two_a.superficial_velocity());
        EXPECT_EQ(one.superficial_velocity(), three.superficial_velocity());
        EXPECT_EQ(max_abs_diff(one.state(), two_a.state(), &ParticleState::vz), 0.0);
        for (const Engine* e : {&two_a, &three}) {
            EXPECT_EQ(one.stats().stress, e->stats().stress);
            EXPECT_EQ(one.stats().potential_energy, e->stats().potential_energy);
            ASSERT_EQ(one.pair_forces().size(), e->pair_forces().size());
            ASSERT_FALSE(one.pair_forces().empty());
            for (std::size_t k = 0; k < one.pair_forces().size(); ++k) {
                EXPECT_EQ(one.pair_forces()[k].i, e->pair_forces()[k].i);
                EXPECT_EQ(one.pair_forces()[k].f, e->pair_forces()[k].f);
            }
        }
    }
}

TEST(DemInvariance, EngineRestartIsBitExact) {
    for (int threads : {1, 2}) {
        // Large: the restart must also reproduce the spatial renumbering at later rebuilds.
        Scene scene = full_scene(threads, true);
        scene.box.shear_rate = 0.3;
        scene.dem.initial_temperature = 20.0;  // several rebuilds (and renumberings) in the run
        Engine cont(scene, 0), first(scene, 0);
        cont.step(800);
        first.step(300);
        const Engine::Snapshot snap = first.save();
        Engine second(scene, 5);  // another state, with its own contact history, overwritten
        second.step(300);         // by the snapshot (none of its history may survive)
        second.restore(snap);
        second.step(500);
        EXPECT_TRUE(bit_equal(cont.state(), second.state())) << threads << " threads";
        EXPECT_GT(cont.neighbors().builds(), first.neighbors().builds() + 1);
        // The particles were renumbered (so the restart reproduced the renumbering too).
        const auto& ids = cont.state().id;
        EXPECT_FALSE(std::is_sorted(ids.begin(), ids.end()));
        EXPECT_EQ(cont.superficial_velocity(), second.superficial_velocity());
    }
}

// A sink that stops the run with SIGINT at a chosen snapshot (as a user's Ctrl-C would).
class InterruptingSink : public SnapshotSink {
  public:
    explicit InterruptingSink(int stop_at) : stop_at_(stop_at) {}
    bool wants_pair_forces() const override { return true; }
    void on_snapshot(Phase, double, const ParticleState&, const BoxGeometry&,
                     const std::vector<PairForce>* pairs) override {
        ++count_;
        if (pairs) pair_total_ += static_cast<double>(pairs->size());
        if (count_ == stop_at_) std::raise(SIGINT);
    }
    bool spinup_complete(double) override { return false; }
    std::vector<std::uint8_t> save_state() const override {
        return {static_cast<std::uint8_t>(count_)};
    }
    void restore_state(const std::vector<std::uint8_t>& b) override { count_ = b.at(0); }
    int count_ = 0;
    double pair_total_ = 0.0;

  private:
    int stop_at_;
};

TEST(DemInvariance, RunDemCheckpointOnSigintAndResumeIsBitExact) {
    Scene scene = full_scene(1);
    scene.dem.t_spinup = 0.02;
    scene.dem.t_average = 0.04;
    scene.dem.snapshot_interval = 0.005;
    scene.dem.checkpoint_interval = 0.0;
    const auto dir = std::filesystem::temp_directory_path() / "bedwave_dem_restart_test";
    std::filesystem::remove_all(dir);

    InterruptingSink never(-1);
    const DemRunResult cont = run_dem(scene, DemRunIo{"", false, 0, true}, &never);
    ASSERT_TRUE(cont.completed);
    EXPECT_EQ(cont.timeseries.t.size(), 12u);  // 4 spin-up + 8 averaging snapshots
    EXPECT_GT(never.pair_total_, 0.0);

    InterruptingSink stop(6);
    const DemRunResult part = run_dem(scene, DemRunIo{dir.string(), false, 0, true}, &stop);
    EXPECT_FALSE(part.completed);
    EXPECT_NE(part.stop_reason.find("SIGINT"), std::string::npos) << part.stop_reason;
    EXPECT_EQ(part.timeseries.t.size(), 6u);
    ASSERT_TRUE(std::filesystem::exists(dir / "checkpoint.bin"));
    EXPECT_TRUE(part.checkpoint_written);

    InterruptingSink rest(-1);
    const DemRunResult resumed = run_dem(scene, DemRunIo{dir.string(), true, 0, true}, &rest);
    ASSERT_TRUE(resumed.completed);
    EXPECT_EQ(rest.count_, 12);  // the sink's state came back with the checkpoint
    test::expect_same_run(resumed, cont);
    std::filesystem::remove_all(dir);
}

// A sink whose spin-up criterion is met at a fixed time.
class TimedSpinupSink : public SnapshotSink {
  public:
    explicit TimedSpinupSink(double t_done) : t_done_(t_done) {}
    bool wants_pair_forces() const override { return false; }
    void on_snapshot(Phase phase, double, const ParticleState&, const BoxGeometry&,
                     const std::vector<PairForce>* pairs) override {
        EXPECT_EQ(pairs, nullptr);
        (phase == Phase::Spinup ? spinup_ : average_) += 1;
    }
    bool spinup_complete(double t) override { return t >= t_done_ - 1e-12; }
    std::vector<std::uint8_t> save_state() const override { return {}; }
    void restore_state(const std::vector<std::uint8_t>&) override {}
    int spinup_ = 0, average_ = 0;

  private:
    double t_done_;
};

TEST(DemInvariance, AutoSpinupEndsWhenTheSinkSaysSoAndIsBounded) {
    Scene scene = full_scene(1);
    scene.dem.t_spinup_auto = true;
    scene.dem.t_spinup_max = 0.05;
    scene.dem.t_average = 0.02;
    scene.dem.snapshot_interval = 0.005;
    TimedSpinupSink early(0.015);
    const DemRunResult r = run_dem(scene, DemRunIo{"", false, 0, true}, &early);
    EXPECT_TRUE(r.completed);
    EXPECT_TRUE(r.spinup_converged);
    EXPECT_EQ(early.spinup_, 3);
    EXPECT_EQ(early.average_, 4);
    ASSERT_EQ(r.timeseries.t.size(), 7u);
    EXPECT_EQ(r.t_spinup_used, r.timeseries.t[2]);  // the snapshot that met the criterion
    EXPECT_EQ(r.timeseries.t.size(), 7u);
    TimedSpinupSink never(1e9);
    const DemRunResult capped = run_dem(scene, DemRunIo{"", false, 0, true}, &never);
    EXPECT_FALSE(capped.spinup_converged);  // hit dem.t_spinup_max
    EXPECT_NEAR(capped.t_spinup_used, 0.05, 0.01);
    EXPECT_GT(capped.particle_steps_per_s, 0.0);
    EXPECT_NEAR(capped.box_average.phi, 0.4, 0.01);
}

TEST(DemInvariance, ResumeRefusesAnotherRunsCheckpoint) {
    Scene scene = full_scene(1);
    scene.dem.t_spinup = 0.0;
    scene.dem.t_average = 0.01;
    scene.dem.snapshot_interval = 0.005;
    const auto dir = std::filesystem::temp_directory_path() / "bedwave_dem_refuse_test";
    std::filesystem::remove_all(dir);
    scene.dem.checkpoint_interval = 0.0;
    run_dem(scene, DemRunIo{dir.string(), false, 0, true}, nullptr);
    scene.dem.seed = 99;
    EXPECT_THROW(run_dem(scene, DemRunIo{dir.string(), true, 0, true}, nullptr), RunError);
    std::filesystem::remove_all(dir);
}

TEST(DemInvariance, BlowUpNamesStepParticleAndCause) {
    Scene scene = test::dry_scene(6.0, 0.9, 0.1);
    scene.box.phi_avg = 0.4;
    scene.dem.dt_factor = 0.2;
    scene.dem.initial_temperature = 1e8;  // |v| ~ 1e4: a particle crosses 0.1 d_p per step
    Engine eng(scene, 0);
    try {
        eng.step(100);
        FAIL() << "no blow-up detected";
    } catch (const RunError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("step 1"), std::string::npos) << m;
        EXPECT_NE(m.find("particle"), std::string::npos) << m;
        EXPECT_NE(m.find("dem.dt_factor"), std::string::npos) << m;
    }
}

TEST(DemInvariance, OverlapBlowUpNamesThePair) {
    // Soft spheres rammed together: the overlap exceeds 0.5 d_p before any speed bound.
    Scene scene = test::dry_scene(10.0, 0.9, 0.0, 10.0);
    scene.dem.dt_factor = 0.01;
    Engine eng(scene, test::pair_state(10.0, 0.01, 10.0, 0.0));
    try {
        eng.step(200000);
        FAIL() << "no blow-up detected";
    } catch (const RunError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("particles 0 and 1 overlap"), std::string::npos) << m;
        EXPECT_NE(m.find("particles.stiffness"), std::string::npos) << m;
    }
}

TEST(DemInvariance, DtFactorAboveLimitIsRefused) {
    Scene scene = test::dry_scene();
    scene.dem.dt_factor = 0.25;
    try {
        Engine eng(scene, 0);
        FAIL();
    } catch (const InputError& e) {
        EXPECT_EQ(e.key(), "dem.dt_factor");
    }
}

}  // namespace
}  // namespace bedwave::dem
