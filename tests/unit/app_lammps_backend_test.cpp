// The LAMMPS backend's contract (dem_lammps/lammps_backend.hpp) and the backend dispatch
// (pipeline/dem_backend.hpp): named refusals, the native path unchanged, and a short LAMMPS run
// that conserves momentum (the discrete U_s balance of SPEC 2.3 is exact only if the total gas
// force is N m g: any error would accelerate the whole bed).
#include <gtest/gtest.h>

#include <cmath>
#include <csignal>
#include <filesystem>

#include <unistd.h>

#include "app_lammps_test_util.hpp"
#include "core/errors.hpp"
#include "dem/checkpoint.hpp"
#include "dem/observers.hpp"
#include "dem/run.hpp"
#include "dem_lammps/lammps_backend.hpp"
#include "dem_lammps/lammps_checkpoint.hpp"
#include "pipeline/dem_backend.hpp"

using namespace bedwave;
using bedwave::lammps_test::RecordingSink;
using bedwave::lammps_test::small_tw_scene;

namespace {

void expect_refused(const Scene& s, const dem::DemRunIo& io, const std::string& key,
                    const std::string& fragment) {
    try {
        dem::check_lammps_scene(s, io);
        FAIL() << "no refusal for " << key;
    } catch (const InputError& e) {
        EXPECT_EQ(e.key(), key) << e.what();
        EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
}

// Says "target met" at its yes_at-th question; raises SIGTERM at its stop_at-th snapshot.
class SteeringSink : public dem::SnapshotSink {
  public:
    SteeringSink(int yes_at, int stop_at) : yes_at_(yes_at), stop_at_(stop_at) {}
    bool wants_pair_forces() const override { return false; }
    void on_snapshot(dem::Phase, double, const dem::ParticleState&, const dem::BoxGeometry&,
                     const std::vector<dem::PairForce>*) override {
        if (++snapshots == stop_at_) std::raise(SIGTERM);
    }
    bool spinup_complete(double) override { return false; }
    bool averaging_complete(double) override { return ++asked >= yes_at_; }
    std::vector<std::uint8_t> save_state() const override { return {}; }
    void restore_state(const std::vector<std::uint8_t>&) override {}
    int snapshots = 0, asked = 0;

  private:
    int yes_at_, stop_at_;
};

Scene auto_average_scene(const std::string& backend) {
    Scene s = parse_scene_string(
        "[scene]\nname = \"lammps-auto\"\nstages = [\"dem\"]\n"
        "[box]\nsize = [4.0, 4.0, 6.0]\nphi_avg = 0.44\n"
        "[particles]\nstiffness = 2e4\n[gas]\nstokes = 55.0\n"
        "[dem]\ndt_factor = 0.02\nsnapshot_interval = 0.5\ncheckpoint_interval = 0\n"
        "initial_temperature = 0.1\nseed = 7\nthreads = 1\nt_spinup = 0.5\n"
        "t_average = \"auto\"\nt_average_min = 1.0\nt_average_check = 0.5\n"
        "t_average_max = 5.0\nbackend = \"" +
            backend + "\"\n",
        {}, "auto.toml");
    return s;
}

}  // namespace

TEST(LammpsBackend, AvailabilityMatchesTheBuild) {
#if defined(BEDWAVE_HAVE_LAMMPS)
    EXPECT_TRUE(dem::lammps_backend_available());
#else
    EXPECT_FALSE(dem::lammps_backend_available());
    expect_refused(small_tw_scene(0, 1), {}, "dem.backend", "liblammps-dev");
#endif
}

TEST(LammpsBackend, RefusesWhatItCannotExpressByName) {
    if (!dem::lammps_backend_available()) GTEST_SKIP() << "built without LAMMPS";
    Scene s = small_tw_scene(0, 1);
    dem::DemRunIo io;
    EXPECT_NO_THROW(dem::check_lammps_scene(s, io));
    // Cohesion and Lees-Edwards shear run (tests/verification/app_lammps_cohesion_shear.cpp);
    // a minimum separation too small for the cohesion table is refused by name.
    Scene coh = s;
    coh.particles.bond_number = 1.0;
    EXPECT_NO_THROW(dem::check_lammps_scene(coh, io));
    coh.particles.min_separation = 1e-8;
    expect_refused(coh, io, "particles.min_separation", "cohesion table");
    Scene sh = s;
    sh.box.shear_rate = 0.2;
    EXPECT_NO_THROW(dem::check_lammps_scene(sh, io));
    // A sheared run writes no checkpoints (its `pre no` segments cannot be restarted).
    dem::DemRunIo sh_out;
    sh_out.output_dir = "/tmp/unused";
    sh.dem.checkpoint_interval = 100.0;
    expect_refused(sh, sh_out, "dem.checkpoint_interval", "sheared");
    sh.dem.checkpoint_interval = 0.0;
    EXPECT_NO_THROW(dem::check_lammps_scene(sh, sh_out));
    dem::DemRunIo sh_resume;
    sh_resume.resume = true;
    expect_refused(sh, sh_resume, "--resume", "sheared");
    // Checkpoints and --resume of unsheared runs (cohesive or not) are not refused (issue 17).
    dem::DemRunIo resume;
    resume.resume = true;
    EXPECT_NO_THROW(dem::check_lammps_scene(s, resume));
    Scene ck = s;
    ck.dem.checkpoint_interval = 100.0;
    dem::DemRunIo out;
    out.output_dir = "/tmp/unused";
    EXPECT_NO_THROW(dem::check_lammps_scene(ck, out));
    // The gas coupling interval is the native engine's (fix external runs the gas every step).
    Scene every = s;
    every.dem.coupling_steps = 4;
    expect_refused(every, io, "dem.coupling_steps", "native");
    // The same refusals through the dispatcher (before any MPI or LAMMPS work).
    coh.dem.backend = "lammps";
    EXPECT_THROW(pipeline::run_dem_backend(coh, io, nullptr), InputError);
}

TEST(LammpsBackend, DispatchUnknownBackendIsNamed) {
    Scene s = small_tw_scene(0, 1);
    s.dem.backend = "gromacs";
    try {
        pipeline::run_dem_backend(s, {}, nullptr);
        FAIL();
    } catch (const InputError& e) {
        EXPECT_EQ(e.key(), "dem.backend");
    }
}

TEST(LammpsBackend, DispatchNativeIsTheNativeEngine) {
    // The dispatcher adds nothing on the native path: bit-identical results.
    Scene s = small_tw_scene(0.0, 1.0);
    s.dem.threads = 1;
    dem::DemRunIo io;
    io.quiet = true;
    const auto a = pipeline::run_dem_backend(s, io, nullptr);
    const auto b = dem::run_dem(s, io, nullptr);
    ASSERT_EQ(a.timeseries.t.size(), b.timeseries.t.size());
    EXPECT_EQ(a.steps, b.steps);
    for (std::size_t k = 0; k < a.timeseries.t.size(); ++k) {
        EXPECT_EQ(a.timeseries.temperature[k], b.timeseries.temperature[k]);
        EXPECT_EQ(a.timeseries.superficial_velocity[k], b.timeseries.superficial_velocity[k]);
    }
}

TEST(LammpsBackend, ShortRunConservesMomentumWithGasAndGravity) {
    if (!dem::lammps_backend_available()) GTEST_SKIP() << "built without LAMMPS";
    Scene s = small_tw_scene(0.0, 5.0);
    s.dem.backend = "lammps";
    dem::DemRunIo io;
    io.quiet = true;
    RecordingSink sink;
    const auto r = pipeline::run_dem_backend(s, io, &sink);
    const auto native = dem::run_dem(s, io, nullptr);
    // Same N, dt, t_c, step count and snapshot times as the native engine.
    EXPECT_EQ(r.particles, native.particles);
    EXPECT_EQ(r.dt, native.dt);
    EXPECT_EQ(r.t_collision, native.t_collision);
    EXPECT_EQ(r.steps, native.steps);
    ASSERT_EQ(r.timeseries.t.size(), 10u);
    ASSERT_EQ(sink.t_.size(), 10u);
    EXPECT_TRUE(r.completed);
    EXPECT_TRUE(sink.ok_pairs_);
    EXPECT_EQ(sink.duplicates_, 0);
    std::size_t pairs = 0;
    for (std::size_t k = 0; k < sink.t_.size(); ++k) {
        pairs += sink.pairs_[k];
        EXPECT_DOUBLE_EQ(sink.t_[k], r.timeseries.t[k]);
        // Initial momentum is zero; gravity, pair forces and the gas (total exactly N m g up)
        // cancel, so the mean velocity stays at round-off. A 1 % error of the balance would
        // give |<v>| ~ 0.01 g t, i.e. 1e-2 here.
        EXPECT_LT(sink.mean_v_[k], 1e-9) << "t = " << sink.t_[k];
        EXPECT_GT(r.timeseries.superficial_velocity[k], 0.0);
        EXPECT_GT(r.timeseries.pressure[k], 0.0);
    }
    // A fluidized bed at phi 0.44 has a few contacts at any instant (0 at some snapshots).
    EXPECT_GT(pairs, 0u);
    // Same initial particles and the same forces: at the first snapshot (t = 0.5, a few
    // collisions per particle) the trajectories have not yet decorrelated. Measured: T 1.5e-3
    // and U_s 3e-5 relative apart (the contact arm r/2 vs R, and the force re-evaluation at
    // the segment start: dem_lammps/lammps_run.cpp); a wrong drag or damping constant would
    // be off by tens of per cent.
    EXPECT_NEAR(r.timeseries.temperature[0], native.timeseries.temperature[0],
                2e-2 * native.timeseries.temperature[0]);
    EXPECT_NEAR(r.timeseries.superficial_velocity[0], native.timeseries.superficial_velocity[0],
                1e-3 * native.timeseries.superficial_velocity[0]);
}

TEST(LammpsBackend, FeedsTheWaveObserversLikeTheNativeDriver) {
    // Stage "dem" hands a WaveObserver to the backend: the LAMMPS snapshots must coarse-grain
    // like native ones. The hat coarse graining conserves mass exactly, so the z-mean of every
    // snapshot's phi profile is N (pi/6)/V: the co-travelling mean profile too.
    if (!dem::lammps_backend_available()) GTEST_SKIP() << "built without LAMMPS";
    Scene s = small_tw_scene(1.0, 4.0);
    s.dem.backend = "lammps";
    dem::DemRunIo io;
    io.quiet = true;
    dem::WaveObserver obs(s, 0);
    const auto r = pipeline::run_dem_backend(s, io, &obs);
    const dem::WaveResult w = dem::combine_realizations({&obs});
    ASSERT_FALSE(w.profiles.phi.mean.empty());
    double mean = 0.0;
    for (double v : w.profiles.phi.mean)
        mean += v / static_cast<double>(w.profiles.phi.mean.size());
    EXPECT_NEAR(mean, r.box_average.phi, 1e-9);
    EXPECT_EQ(w.profiles.snapshots, 8u);  // t_average / snapshot_interval
    for (double T : w.profiles.T.mean) EXPECT_GT(T, 0.0);
}

TEST(LammpsBackend, GaussianFilterAndClampedNormalForceFollowNative) {
    // Options the backend maps rather than refuses: the Gaussian coupling filter (the native
    // GasCoupling runs inside the callback) and particles.clamp_normal (LAMMPS limit_damping).
    // Same initial particles, so the first snapshot agrees as in the test above.
    if (!dem::lammps_backend_available()) GTEST_SKIP() << "built without LAMMPS";
    for (const std::string extra : {"gaussian", "clamp_normal"}) {
        Scene s = small_tw_scene(0.0, 1.0);
        if (extra == "gaussian") {
            s.dem.coupling_filter = "gaussian";
            s.dem.coupling_width = 0.75;
        } else {
            s.particles.clamp_normal = true;
        }
        dem::DemRunIo io;
        io.quiet = true;
        const auto native = dem::run_dem(s, io, nullptr);
        s.dem.backend = "lammps";
        RecordingSink sink;
        const auto r = pipeline::run_dem_backend(s, io, &sink);
        ASSERT_EQ(r.timeseries.t.size(), 2u) << extra;
        for (double v : sink.mean_v_) EXPECT_LT(v, 1e-9) << extra;
        EXPECT_NEAR(r.timeseries.temperature[0], native.timeseries.temperature[0],
                    2e-2 * native.timeseries.temperature[0])
            << extra;
        EXPECT_NEAR(r.timeseries.superficial_velocity[0], native.timeseries.superficial_velocity[0],
                    1e-3 * native.timeseries.superficial_velocity[0])
            << extra;
    }
}

TEST(LammpsBackend, AverageAutoStopsWhereTheNativeDriverStops) {
    // dem.t_average = "auto" is the one driver's (dem/run.cpp): the LAMMPS backend asks the
    // sink at the same check points and stops at the same step as the native engine.
    if (!dem::lammps_backend_available()) GTEST_SKIP() << "built without LAMMPS";
    dem::DemRunIo io;
    io.quiet = true;
    SteeringSink lsink(3, -1), nsink(3, -1);  // yes at the third check: 1.0, 1.5, 2.0
    const auto l = pipeline::run_dem_backend(auto_average_scene("lammps"), io, &lsink);
    const auto n = pipeline::run_dem_backend(auto_average_scene("native"), io, &nsink);
    EXPECT_TRUE(l.target_reached);
    EXPECT_TRUE(l.completed);
    EXPECT_EQ(lsink.asked, 3);
    // 4 averaging snapshots (the checks at 2, 3 and 4 of them), of a whole number of steps each.
    const double t_snap =
        static_cast<double>(
            dem::run_schedule(auto_average_scene("lammps").dem, l.dt, true).snapshot_steps) *
        l.dt;
    EXPECT_EQ(l.t_average_used, 4.0 * t_snap);
    EXPECT_EQ(l.steps, n.steps);
    EXPECT_EQ(l.t_average_used, n.t_average_used);
    EXPECT_EQ(l.timeseries.t.size(), 5u);  // 1 spin-up + 4 averaging snapshots
    EXPECT_EQ(l.timeseries.t, n.timeseries.t);
}

TEST(LammpsBackend, StopsOnSigtermWithoutAnOutputDirAndNoCheckpoint) {
    // The driver's stop-on-signal path: after the snapshot the signal arrived in, the run ends
    // with completed = false and says that no checkpoint was written (no output directory;
    // with one, RestartEqualsContinuousRun).
    if (!dem::lammps_backend_available()) GTEST_SKIP() << "built without LAMMPS";
    dem::DemRunIo io;
    io.quiet = true;
    SteeringSink sink(1000, 3);
    const auto r = pipeline::run_dem_backend(auto_average_scene("lammps"), io, &sink);
    EXPECT_FALSE(r.completed);
    EXPECT_NE(r.stop_reason.find("SIGTERM"), std::string::npos) << r.stop_reason;
    EXPECT_NE(r.stop_reason.find("no output dir"), std::string::npos) << r.stop_reason;
    EXPECT_FALSE(r.checkpoint_written);
    EXPECT_EQ(r.timeseries.t.size(), 3u);
    EXPECT_EQ(r.steps,
              3 * dem::run_schedule(auto_average_scene("lammps").dem, r.dt, true).snapshot_steps);
}

namespace {

// Every touching pair is among the pair forces read back.
void expect_every_contact_reported(const lammps_test::TrajectorySink& sink, const Scene& s) {
    for (const auto& r : sink.records)
        EXPECT_EQ(r.pairs.size() / 5, lammps_test::touching_pairs(r, s.box.size))
            << "record " << r.index << " (t = " << r.t << ")";
}

// Runs s into io.output_dir stopped at the 6th record (the first sample after the snapshot at
// t = 1.5: a third of the way into the interval), then resumes it into rest_sink: both parts
// must be the continuous run (cont_sink, cont) bit for bit.
void interrupt_and_resume(const Scene& s, dem::DemRunIo io,
                          const lammps_test::TrajectorySink& cont_sink,
                          const dem::DemRunResult& cont, const std::string& what,
                          lammps_test::TrajectorySink& rest_sink) {
    lammps_test::TrajectorySink first_sink(6);
    const auto first = dem::run_dem_lammps(s, io, &first_sink);
    EXPECT_FALSE(first.completed) << what;
    EXPECT_TRUE(first.checkpoint_written) << what;
    EXPECT_NE(first.stop_reason.find("checkpoint written"), std::string::npos) << first.stop_reason;
    ASSERT_EQ(first_sink.records.size(), 6u) << what;
    EXPECT_LT(first.steps, cont.steps) << what;
    EXPECT_NE(first.steps % dem::run_schedule(s.dem, first.dt, true).snapshot_steps, 0) << what;
    lammps_test::expect_same_trajectory(cont_sink, first_sink,
                                        (what + ", before the interruption").c_str());
    io.resume = true;
    const auto rest = dem::run_dem_lammps(s, io, &rest_sink);
    ASSERT_TRUE(rest.completed) << what;
    ASSERT_EQ(rest_sink.records.size(), 8u) << what;
    EXPECT_EQ(rest_sink.records.front().index, 6) << what;
    lammps_test::expect_same_trajectory(cont_sink, rest_sink, (what + ", resumed").c_str());
    lammps_test::expect_same_result(rest, cont, (what + ", resumed").c_str());
}

// The small TW scene on the LAMMPS backend, a fresh scratch directory named after the test and
// the process, and run options without an output directory (no checkpoints).
struct RestartCase {
    Scene s;
    std::filesystem::path dir;
    dem::DemRunIo none;
};
RestartCase restart_case(const std::string& name) {
    RestartCase c{
        small_tw_scene(1.0, 2.0),
        std::filesystem::temp_directory_path() / (name + "_" + std::to_string(::getpid())),
        {}};
    c.s.dem.backend = "lammps";
    std::filesystem::remove_all(c.dir);
    c.none.quiet = true;
    return c;
}

}  // namespace

TEST(LammpsBackend, RestartEqualsContinuousRun) {
    // Restart equals continuous (issue 17), bit for bit: a LAMMPS run stopped by SIGTERM inside
    // a snapshot interval (between two samples of the averaging phase) and resumed from the
    // checkpoint it wrote (a LAMMPS restart file plus the gas, driver and sink state) ends
    // exactly as the run that was never interrupted, particle by particle and in every pair
    // force; so does one resumed from a periodic checkpoint (at a snapshot). Writing
    // checkpoints does not change the run either. This holds because every LAMMPS segment
    // starts with the full setup (dem_lammps/lammps_run.cpp); with `run N pre no` segments the
    // resumed run differed from the continuous one from its first step at round-off level
    // (the neighbour lists' pair order, hence the rounding of the force sums), amplified by the
    // chaotic dynamics to 4e-2 in the state within 2000 steps (measured on a 150-particle deck
    // outside bedwave; docs/lammps_backend.md "Checkpoints" lists the other causes found).
    if (!dem::lammps_backend_available()) GTEST_SKIP() << "built without LAMMPS";
    auto [s, dir, none] = restart_case("bedwave_lammps_restart_test");
    lammps_test::TrajectorySink cont_sink;
    const auto cont = dem::run_dem_lammps(s, none, &cont_sink);
    ASSERT_TRUE(cont.completed);
    // 2 spin-up snapshots, then 4 averaging intervals of 3 records each.
    ASSERT_EQ(cont_sink.records.size(), 14u);
    expect_every_contact_reported(cont_sink, s);

    // Periodic checkpoints (every snapshot) while the run goes on: the same run.
    Scene sp = s;
    sp.dem.checkpoint_interval = 0.5;
    dem::DemRunIo periodic = none;
    periodic.output_dir = (dir / "periodic").string();
    lammps_test::TrajectorySink per_sink;
    const auto per = dem::run_dem_lammps(sp, periodic, &per_sink);
    ASSERT_TRUE(per.completed);
    lammps_test::expect_same_trajectory(cont_sink, per_sink, "writing checkpoints");
    lammps_test::expect_same_result(per, cont, "writing checkpoints");
    // Its last checkpoint is at the last snapshot but one (t = 2.5): resume from it.
    periodic.resume = true;
    lammps_test::TrajectorySink per_resumed_sink;
    const auto per_resumed = dem::run_dem_lammps(sp, periodic, &per_resumed_sink);
    ASSERT_TRUE(per_resumed.completed);
    EXPECT_EQ(per_resumed_sink.records.size(), 3u);
    lammps_test::expect_same_trajectory(cont_sink, per_resumed_sink, "resumed at a snapshot");
    lammps_test::expect_same_result(per_resumed, cont, "resumed at a snapshot");

    // Interrupted inside an interval, then resumed.
    dem::DemRunIo io = none;
    io.output_dir = (dir / "interrupted").string();
    lammps_test::TrajectorySink rest_sink;
    interrupt_and_resume(s, io, cont_sink, cont, "inside an interval", rest_sink);
    expect_every_contact_reported(rest_sink, s);
    io.resume = true;

    // A LAMMPS checkpoint is refused by the native engine, by name (and the reverse).
    Scene native = s;
    native.dem.backend = "native";
    native.dem.threads = 1;
    try {
        (void)dem::run_dem(native, io, nullptr);
        ADD_FAILURE() << "the native engine resumed a LAMMPS checkpoint";
    } catch (const RunError& e) {
        EXPECT_NE(std::string(e.what()).find("lammps"), std::string::npos) << e.what();
    }
    std::filesystem::remove_all(dir);
}

TEST(LammpsBackend, CohesiveRestartEqualsContinuousRun) {
    // A cohesive LAMMPS run (pair_style hybrid/overlay: gran/hooke/history + the Hamaker table)
    // stopped by SIGTERM inside a snapshot interval and resumed ends bit for bit as the run
    // that went on. The resume gives only the pair_coeff lines after read_restart: a second
    // hybrid/overlay pair_style would make new sub-styles whose history fix gets another ID,
    // and the contact history would be lost (the resume checks the ID, and the trajectories
    // here would differ). clamp_normal: limit_damping must survive the restart too (it does;
    // this test fails when the resumed deck lacks it, measured by giving hybrid/overlay again
    // without limit_damping, with the pair-instance counter set so the history survived).
    if (!dem::lammps_backend_available()) GTEST_SKIP() << "built without LAMMPS";
    auto [s, dir, none] = restart_case("bedwave_lammps_coh_restart_test");
    s.particles.bond_number = 1.0;
    s.particles.clamp_normal = true;
    lammps_test::TrajectorySink cont_sink;
    const auto cont = dem::run_dem_lammps(s, none, &cont_sink);
    ASSERT_TRUE(cont.completed);
    ASSERT_EQ(cont_sink.records.size(), 14u);

    dem::DemRunIo io = none;
    io.output_dir = dir.string();
    lammps_test::TrajectorySink rest_sink;
    interrupt_and_resume(s, io, cont_sink, cont, "cohesive", rest_sink);
    std::filesystem::remove_all(dir);
}

TEST(LammpsBackend, AResumedRunsCheckpointResumesWithTheContactHistory) {
    // A checkpoint written by a run that was itself resumed must resume too, bit for bit. Each
    // LAMMPS instance this process makes moves LAMMPS's pair-instance counter on, so every
    // resume here constructs its pair style at another counter value than the writer did, as a
    // new process resuming a run of a sweep does: the resumed run's checkpoint has to record
    // the base its history fix was made with (from the checkpoint it resumed), not the counter
    // of its own construction. Before that was so, the second resume was refused ("history fix
    // is not NEIGH_HISTORY_HH<k>"), which stopped a paper run of the LAMMPS backend in session
    // 11. A checkpoint with the wrong base written by such an older binary still resumes: the
    // resume reads again at the base that gives the recorded history fix (checked here by
    // writing the wrong base into a copy of the checkpoint).
    if (!dem::lammps_backend_available()) GTEST_SKIP() << "built without LAMMPS";
    const auto [s, dir, none] = restart_case("bedwave_lammps_restart2_test");
    lammps_test::TrajectorySink cont_sink;
    const auto cont = dem::run_dem_lammps(s, none, &cont_sink);
    ASSERT_TRUE(cont.completed);
    ASSERT_EQ(cont_sink.records.size(), 14u);

    dem::DemRunIo io = none;
    io.output_dir = (dir / "run").string();
    lammps_test::TrajectorySink first_sink(6);
    const auto first = dem::run_dem_lammps(s, io, &first_sink);
    ASSERT_FALSE(first.completed);
    ASSERT_TRUE(first.checkpoint_written);
    // Resumed, then stopped again inside the third averaging interval (record 10 of 14).
    io.resume = true;
    lammps_test::TrajectorySink second_sink(10);
    const auto second = dem::run_dem_lammps(s, io, &second_sink);
    ASSERT_FALSE(second.completed);
    ASSERT_TRUE(second.checkpoint_written);
    ASSERT_EQ(second_sink.records.size(), 4u);
    lammps_test::expect_same_trajectory(cont_sink, second_sink, "resumed once");

    // The old binary's checkpoint: the same, with a pair-instance base that does not give the
    // recorded history fix.
    const std::string ckpt = io.output_dir + "/checkpoint.bin";
    dem::Checkpoint c = dem::parse_checkpoint(dem::read_checkpoint_bytes(ckpt), ckpt);
    dem::LammpsCheckpoint k = dem::LammpsCheckpoint::decode(c.backend_state);
    ASSERT_GE(k.history_instance, 0);
    // gran/hooke/history alone: its history fix has the number of the pair style itself, so the
    // resumed run recorded the base of the first run's pair style.
    EXPECT_EQ(k.pair_instance_base, k.history_instance);
    k.pair_instance_base += 5;
    c.backend_state = k.encode();
    dem::DemRunIo old = io;
    old.output_dir = (dir / "old").string();
    std::filesystem::create_directories(old.output_dir);
    dem::write_checkpoint(old.output_dir + "/checkpoint.bin", c);

    for (const auto* run : {&io, &old}) {
        const char* what = run == &io ? "resumed twice" : "resumed from a wrong base";
        lammps_test::TrajectorySink rest_sink;
        const auto rest = dem::run_dem_lammps(s, *run, &rest_sink);
        ASSERT_TRUE(rest.completed) << what;
        ASSERT_EQ(rest_sink.records.size(), 4u) << what;
        EXPECT_EQ(rest_sink.records.front().index, 10) << what;
        lammps_test::expect_same_trajectory(cont_sink, rest_sink, what);
        lammps_test::expect_same_result(rest, cont, what);
    }
    std::filesystem::remove_all(dir);
}
