// The pieces of the sweep machinery that carry results between processes (issue 7): the
// realization outcome bytes (DemRunResult + observer state) and the sweep.json point record
// round-trip exactly, and a point counts as finished only with status "complete" and the same
// effective scene (apart from the build's version line).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "core/errors.hpp"
#include "core/scene.hpp"
#include "pipeline/stages.hpp"
#include "pipeline/sweep_realizations.hpp"
#include "pipeline/sweep_runner.hpp"

namespace fs = std::filesystem;
using namespace bedwave;
using namespace bedwave::pipeline;

namespace {

Scene tiny_scene() {
    return parse_scene_string(
        "[scene]\nname = \"rec\"\nstages = [\"dem\"]\n[box]\nsize = [4.0, 4.0, 6.0]\n"
        "phi_avg = 0.44\n[dem]\nrealizations = 3\nthreads = 1\n");
}

}  // namespace

TEST(SweepRecords, RealizationOutcomeRoundTripsExactly) {
    const Scene s = tiny_scene();
    RealizationOutcome o;
    o.index = 2;
    o.worker = 1;
    o.run.particles = 81;
    o.run.steps = 123456789012LL;
    o.run.dt = 0.1 / 3.0;
    o.run.t_collision = 1.0 / 7.0;
    o.run.superficial_velocity = -0.25;
    o.run.box_average = {0.44, 1e-3, 2.5e-2};
    o.run.timeseries.t = {0.5, 1.0, 1.5};
    o.run.timeseries.pressure = {1.0 / 3.0, 2.0 / 3.0, 1.0};
    o.run.t_spinup_used = 8.0;
    o.run.spinup_converged = false;
    o.run.completed = true;
    o.run.stop_reason = "none \"quoted\"";
    o.observer = std::make_shared<dem::WaveObserver>(s, 2);
    const auto bytes = encode_outcome(o);
    const RealizationOutcome b = decode_outcome(bytes, s);
    EXPECT_EQ(b.index, 2);
    EXPECT_EQ(b.worker, 1);
    EXPECT_EQ(b.run.particles, 81);
    EXPECT_EQ(b.run.steps, 123456789012LL);
    EXPECT_EQ(b.run.dt, o.run.dt);  // bit-exact, not approximately
    EXPECT_EQ(b.run.t_collision, o.run.t_collision);
    EXPECT_EQ(b.run.superficial_velocity, -0.25);
    EXPECT_EQ(b.run.box_average.pressure, 2.5e-2);
    EXPECT_EQ(b.run.timeseries.t, o.run.timeseries.t);
    EXPECT_EQ(b.run.timeseries.pressure, o.run.timeseries.pressure);
    EXPECT_TRUE(b.run.timeseries.temperature.empty());
    EXPECT_FALSE(b.run.spinup_converged);
    EXPECT_TRUE(b.run.completed);
    EXPECT_EQ(b.run.stop_reason, o.run.stop_reason);
    ASSERT_TRUE(b.observer);
    EXPECT_EQ(b.observer->save_state(), o.observer->save_state());
    // Realization 2's observer state announced as realization 1 is refused (foreign state).
    RealizationOutcome wrong = o;
    wrong.index = 1;
    const auto wb = encode_outcome(wrong);
    EXPECT_THROW((void)decode_outcome(wb, s), RunError);
    // Truncated bytes are a RunError, never undefined behaviour.
    std::vector<std::uint8_t> cut(bytes.begin(),
                                  bytes.begin() + static_cast<long>(bytes.size() / 2));
    EXPECT_THROW(decode_outcome(cut, s), RunError);
    // A failed realization carries its message and no observer.
    RealizationOutcome f;
    f.index = 0;
    f.error = "blow-up at t = 3";
    f.input_error = true;
    const RealizationOutcome fb = decode_outcome(encode_outcome(f), s);
    EXPECT_EQ(fb.error, "blow-up at t = 3");
    EXPECT_TRUE(fb.input_error);
    EXPECT_FALSE(fb.observer);
}

TEST(SweepRecords, PointRecordJsonRoundTrip) {
    PointRecord r;
    r.index = 7;
    r.label = "box.phi_avg=0.4,gas.stokes=28";
    r.dir = point_dir_name(7, r.label);
    r.status = "failed";
    r.failure = "stage 'tfm': \"phi\" reached phi_max\n";
    r.wall_s = 12.5;
    r.worker = 3;
    EXPECT_EQ(r.dir, "7_box.phi_avg_0.4_gas.stokes_28");
    const PointRecord b = point_record_from_json(json::parse(json::dump(to_json(r))));
    EXPECT_EQ(b.index, 7u);
    EXPECT_EQ(b.label, r.label);
    EXPECT_EQ(b.dir, r.dir);
    EXPECT_EQ(b.status, "failed");
    EXPECT_EQ(b.failure, r.failure);
    EXPECT_EQ(b.wall_s, 12.5);
    EXPECT_EQ(b.worker, 3);
}

TEST(SweepRecords, CompleteMeansStatusCompleteAndTheSameScene) {
    const fs::path d =
        fs::path(::testing::TempDir()) / ("bedwave_sweep_complete_" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    struct Cleanup {
        fs::path dir;
        ~Cleanup() { fs::remove_all(dir); }
    } cleanup{d};
    const Scene s = tiny_scene();
    EXPECT_FALSE(point_is_complete(d, s));  // nothing there
    std::string toml = write_scene_toml(s);
    std::ofstream(d / "scene.toml") << toml;
    std::ofstream(d / "summary.json") << "{\"status\": \"running\"}";
    EXPECT_FALSE(point_is_complete(d, s));
    std::ofstream(d / "summary.json") << "{\"status\": \"complete\"}";
    EXPECT_TRUE(point_is_complete(d, s));
    // Another build's version line does not matter ...
    const auto at = toml.find("version = ");
    ASSERT_NE(at, std::string::npos);
    std::string other = toml;
    other.insert(at + 11, "9.9.9-other+");
    std::ofstream(d / "scene.toml") << other;
    EXPECT_TRUE(point_is_complete(d, s));
    // A key added to the schema since the run (absent from its scene.toml, so at its
    // default) does not matter either: the stored scene is read back by this build.
    {
        std::string older = toml;
        const auto k = older.find("\nclosed_loop = ");
        ASSERT_NE(k, std::string::npos);
        older.erase(k + 1, older.find('\n', k + 1) - k);
        ASSERT_EQ(older.find("\nclosed_loop = "), std::string::npos);
        std::ofstream(d / "scene.toml") << older;
        EXPECT_TRUE(point_is_complete(d, s));
        std::ofstream(d / "scene.toml") << toml;
    }
    // ... another scene does.
    Scene s2 = s;
    s2.dem.seed = 99;
    EXPECT_FALSE(point_is_complete(d, s2));
    // Unreadable summary: run it again rather than trust it.
    std::ofstream(d / "summary.json") << "{\"status\": ";
    EXPECT_FALSE(point_is_complete(d, s));
}

TEST(SweepRecords, ReuseCopiesAFinishedRunOfTheSameSceneUnderAnotherName) {
    const fs::path d =
        fs::path(::testing::TempDir()) / ("bedwave_sweep_reuse_" + std::to_string(::getpid()));
    fs::remove_all(d);
    struct Cleanup {
        fs::path dir;
        ~Cleanup() { fs::remove_all(dir); }
    } cleanup{d};
    // A finished run in another set: the same physics, another name, a checkpoint left over.
    Scene done = tiny_scene();
    done.scene.name = "another-set/0_x=1";
    const fs::path src = d / "runs" / "other_set" / "0_x=1";
    fs::create_directories(src / "realization_0");
    std::ofstream(src / "scene.toml") << write_scene_toml(done);
    std::ofstream(src / "summary.json") << "{\"status\": \"complete\"}";
    std::ofstream(src / "results.h5") << "data";
    std::ofstream(src / "realization_0" / "checkpoint.bin") << "big";
    // A decoy: the same name and a different seed.
    Scene other = tiny_scene();
    other.dem.seed = 99;
    const fs::path decoy = d / "runs" / "aaa" / "0_y";
    fs::create_directories(decoy);
    std::ofstream(decoy / "scene.toml") << write_scene_toml(other);
    std::ofstream(decoy / "summary.json") << "{\"status\": \"complete\"}";

    const Scene want = tiny_scene();
    ASSERT_NE(want.scene.name, done.scene.name);
    const auto found = find_complete_run({(d / "runs").string()}, want);
    ASSERT_TRUE(found.has_value());
    EXPECT_EQ(*found, src);
    EXPECT_EQ(find_complete_run({(d / "runs").string()}, other), decoy);
    Scene nowhere = tiny_scene();
    nowhere.dem.seed = 7;
    EXPECT_FALSE(find_complete_run({(d / "runs").string()}, nowhere).has_value());

    // Point 0 is found and copied (without the checkpoint); point 1 has no finished run.
    std::vector<SweepPoint> points(2);
    points[0].label = "x=1";
    points[0].scene = want;
    points[1].label = "x=2";
    points[1].scene = nowhere;
    const fs::path base = d / "sweep";
    fs::create_directories(base / point_dir_name(0, "x=1"));
    std::ofstream(base / point_dir_name(0, "x=1") / "stale.txt") << "unfinished";
    EXPECT_EQ(reuse_complete_runs(points, base, {(d / "runs").string()}), 1);
    const fs::path p0 = base / point_dir_name(0, "x=1");
    EXPECT_TRUE(point_is_complete(p0, want));
    EXPECT_TRUE(fs::exists(p0 / "results.h5"));
    EXPECT_TRUE(fs::is_directory(p0 / "realization_0"));
    EXPECT_FALSE(fs::exists(p0 / "realization_0" / "checkpoint.bin"));
    EXPECT_FALSE(fs::exists(p0 / "stale.txt"));  // the unfinished run it replaced
    EXPECT_TRUE(fs::exists(p0 / "reused_from.txt"));
    EXPECT_FALSE(fs::exists(base / point_dir_name(1, "x=2")));
    // Complete now: a second pass copies nothing.
    EXPECT_EQ(reuse_complete_runs(points, base, {(d / "runs").string()}), 0);
}

TEST(SweepRecords, ParallelEngineRule) {
    Scene s = tiny_scene();
    EXPECT_FALSE(scene_uses_parallel_engine(s));
    s.tfm.integrator = "petsc";
    EXPECT_FALSE(scene_uses_parallel_engine(s));  // no tfm stage: PETSc never runs
    s.scene.stages = {"dem", "tfm"};
    EXPECT_TRUE(scene_uses_parallel_engine(s));
    s.tfm.integrator = "ida";
    s.dem.backend = "lammps";
    EXPECT_TRUE(scene_uses_parallel_engine(s));
}
