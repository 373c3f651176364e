// The LAMMPS backend's contract (dem_lammps/lammps_backend.hpp) and the backend dispatch
// (pipeline/dem_backend.hpp): named refusals, the native path unchanged, and a short LAMMPS run
// that conserves momentum (the discrete U_s balance of SPEC 2.3 is exact only if the total gas
// force is N m g: any error would accelerate the whole bed).
#include <gtest/gtest.h>

#include <cmath>
#include <csignal>

#include "app_lammps_test_util.hpp"
#include "core/errors.hpp"
#include "dem/observers.hpp"
#include "dem/run.hpp"
#include "dem_lammps/lammps_backend.hpp"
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
    dem::DemRunIo resume;
    resume.resume = true;
    expect_refused(s, resume, "--resume", "checkpoints");
    Scene ck = s;
    ck.dem.checkpoint_interval = 100.0;
    dem::DemRunIo out;
    out.output_dir = "/tmp/unused";
    expect_refused(ck, out, "dem.checkpoint_interval", "checkpoints");
    // Without an output directory no checkpoint would be written: nothing to refuse.
    EXPECT_NO_THROW(dem::check_lammps_scene(ck, io));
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

TEST(LammpsBackend, StopsOnSigtermWithoutACheckpoint) {
    // The driver's stop-on-signal path: after the snapshot the signal arrived in, the run ends
    // with completed = false and says that no checkpoint was written.
    if (!dem::lammps_backend_available()) GTEST_SKIP() << "built without LAMMPS";
    dem::DemRunIo io;
    io.quiet = true;
    SteeringSink sink(1000, 3);
    const auto r = pipeline::run_dem_backend(auto_average_scene("lammps"), io, &sink);
    EXPECT_FALSE(r.completed);
    EXPECT_NE(r.stop_reason.find("SIGTERM"), std::string::npos) << r.stop_reason;
    EXPECT_NE(r.stop_reason.find("no checkpoints"), std::string::npos) << r.stop_reason;
    EXPECT_FALSE(r.checkpoint_written);
    EXPECT_EQ(r.timeseries.t.size(), 3u);
    EXPECT_EQ(r.steps,
              3 * dem::run_schedule(auto_average_scene("lammps").dem, r.dt, true).snapshot_steps);
}
