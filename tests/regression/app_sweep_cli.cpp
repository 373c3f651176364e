// Sweeps and ensembles through the command line (issue 7): serial, --jobs 2 local workers and
// mpiexec -n 2 must write the same per-point results (a point's outputs depend on its index
// only), a restarted sweep skips finished points and reruns the others, a failing point is
// reported without losing the rest, and DEM realizations distributed over ranks or workers
// pool to exactly the serial ensemble statistics. A LAMMPS run interrupted by a signal resumes
// to the uninterrupted result.
//
// Tolerances: none. Every point and realization is computed by the same deterministic code on
// one process whoever runs it (IDA; the DEM with threads = 1; PETSc on PETSC_COMM_SELF), so
// numbers must agree bit for bit; only wall times are removed before comparing.
//
// The MPI cases need mpiexec (BEDWAVE_MPIEXEC, set by tests/sweep.cmake); without it they skip.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "core/h5.hpp"
#include "core/json.hpp"
#include "dem_lammps/lammps_backend.hpp"
#include "tests/unit/test_files.hpp"

namespace fs = std::filesystem;
using bedwave::json::Value;

namespace {

const fs::path kData = fs::path(BEDWAVE_SOURCE_DIR) / "tests" / "data";

// Removes a test's directory at the end unless the test failed (then it is kept to look at).
struct Cleanup {
    fs::path dir;
    ~Cleanup() {
        if (!::testing::Test::HasFailure()) fs::remove_all(dir);
    }
};

std::string mpiexec() {
#ifdef BEDWAVE_MPIEXEC
    return BEDWAVE_MPIEXEC;
#else
    return {};
#endif
}

// Runs the command (stderr to err_file); returns its exit code.
int run(const std::string& args, const fs::path& err_file, const std::string& prefix = {}) {
    setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
    setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
    const std::string cmd = prefix + std::string(BEDWAVE_BINARY) + " -q " + args +
                            " > /dev/null 2> " + err_file.string();
    const int st = std::system(cmd.c_str());
    return WIFEXITED(st) ? WEXITSTATUS(st) : 128;
}

std::string mpi_prefix() {
    return mpiexec() + " -n 2 --oversubscribe ";
}

// The value without timing keys (they differ between any two runs).
Value without_timings(const Value& v) {
    if (v.is_object()) {
        Value out = Value::object();
        for (const auto& [k, x] : v.items()) {
            if (k.find("wall") != std::string::npos || k.rfind("particle_steps_per_s", 0) == 0)
                continue;
            out[k] = without_timings(x);
        }
        return out;
    }
    if (v.is_array()) {
        Value out = Value::array();
        for (std::size_t i = 0; i < v.size(); ++i) out.push_back(without_timings(v.at(i)));
        return out;
    }
    return v;
}

// Per point of sweep.json: "dir|status", in index order.
std::vector<std::string> statuses(const fs::path& out) {
    const Value s = bedwave::json::parse_file((out / "sweep.json").string());
    std::vector<std::string> r;
    const Value& pts = s.at("points");
    for (std::size_t i = 0; i < pts.size(); ++i) {
        EXPECT_EQ(pts.at(i).at("index").get<std::int64_t>(), static_cast<long long>(i));
        r.push_back(pts.at(i).at("dir").get<std::string>() + "|" +
                    pts.at(i).at("status").get<std::string>());
    }
    return r;
}

void expect_same_points(const fs::path& a, const fs::path& b) {
    const auto sa = statuses(a), sb = statuses(b);
    ASSERT_EQ(sa, sb);
    for (const auto& s : sa) {
        const std::string dir = s.substr(0, s.find('|'));
        const Value ja =
            without_timings(bedwave::json::parse_file((a / dir / "summary.json").string()));
        const Value jb =
            without_timings(bedwave::json::parse_file((b / dir / "summary.json").string()));
        EXPECT_TRUE(ja == jb) << dir << ":\n"
                              << bedwave::json::dump(ja) << "\nvs\n"
                              << bedwave::json::dump(jb);
    }
}

}  // namespace

TEST(SweepCli, SerialJobsAndMpiGiveIdenticalPoints) {
    const fs::path d = test::fresh_dir("identical");
    const Cleanup cleanup{d};
    const std::string scene = (kData / "sweep_tfm4.toml").string();
    ASSERT_EQ(run("run " + scene + " -o " + (d / "serial").string() + " --jobs 1", d / "e1"), 0)
        << test::read_text(d / "e1");
    ASSERT_EQ(run("run " + scene + " -o " + (d / "jobs").string() + " --jobs 2", d / "e2"), 0)
        << test::read_text(d / "e2");
    const auto st = statuses(d / "serial");
    ASSERT_EQ(st.size(), 4u);
    for (const auto& s : st) EXPECT_NE(s.find("|done"), std::string::npos) << s;
    expect_same_points(d / "serial", d / "jobs");
    // Two workers really ran: the slots recorded in sweep.json are 0 and 1.
    const Value sj = bedwave::json::parse_file((d / "jobs" / "sweep.json").string());
    EXPECT_EQ(sj.at("runner").get<std::string>(), "jobs");
    std::set<long long> slots;
    for (std::size_t i = 0; i < 4; ++i)
        slots.insert(sj.at("points").at(i).at("worker").get<std::int64_t>());
    EXPECT_EQ(slots, (std::set<long long>{0, 1}));
    EXPECT_FALSE(fs::exists(d / "jobs" / ".workers"));  // worker records cleaned up

    if (mpiexec().empty()) GTEST_SKIP() << "no mpiexec";
    ASSERT_EQ(run("run " + scene + " -o " + (d / "mpi").string(), d / "e3", mpi_prefix()), 0)
        << test::read_text(d / "e3");
    expect_same_points(d / "serial", d / "mpi");
    const Value sm = bedwave::json::parse_file((d / "mpi" / "sweep.json").string());
    EXPECT_EQ(sm.at("runner").get<std::string>(), "mpi");
    // Static round-robin: point i on rank i % 2.
    for (std::size_t i = 0; i < 4; ++i) {
        EXPECT_EQ(sm.at("points").at(i).at("worker").get<std::int64_t>(),
                  static_cast<long long>(i % 2));
    }
}

// A PETSc point inside an MPI sweep runs on its rank alone (PETSC_COMM_SELF): same numbers as
// the serial sweep, where PETSc has one rank anyway.
TEST(SweepCli, PetscPointsUnderMpiRunOnOneRankEach) {
    if (mpiexec().empty()) GTEST_SKIP() << "no mpiexec";
    const fs::path d = test::fresh_dir("petsc");
    const Cleanup cleanup{d};
    const std::string args = "run " + (kData / "sweep_tfm4.toml").string() +
                             " --set tfm.integrator=petsc --set tfm.cells=64 -o ";
    ASSERT_EQ(run(args + (d / "serial").string() + " --jobs 1", d / "e1"), 0)
        << test::read_text(d / "e1");
    ASSERT_EQ(run(args + (d / "mpi").string(), d / "e2", mpi_prefix()), 0)
        << test::read_text(d / "e2");
    expect_same_points(d / "serial", d / "mpi");
}

TEST(SweepCli, RestartSkipsFinishedPointsAndRerunsTheOthers) {
    const fs::path d = test::fresh_dir("restart");
    const Cleanup cleanup{d};
    const fs::path out = d / "out";
    const std::string cmd = "run " + (kData / "sweep_tfm4.toml").string() + " -o " + out.string();
    ASSERT_EQ(run(cmd, d / "e1"), 0) << test::read_text(d / "e1");
    const auto st = statuses(out);
    const auto dir_of = [&](std::size_t i) { return out / st[i].substr(0, st[i].find('|')); };
    const std::string summary0 = test::read_text(dir_of(0) / "summary.json");
    const auto h5_time0 = fs::last_write_time(dir_of(0) / "results.h5");
    const std::string summary3 = test::read_text(dir_of(3) / "summary.json");
    // Point 2 lost its summary (interrupted), point 3 says it failed.
    fs::remove(dir_of(2) / "summary.json");
    {
        std::string s = summary3;
        const auto at = s.find("\"complete\"");
        ASSERT_NE(at, std::string::npos);
        s.replace(at, 10, "\"failed\"");
        std::ofstream(dir_of(3) / "summary.json") << s;
    }
    ASSERT_EQ(run(cmd, d / "e2"), 0) << test::read_text(d / "e2");
    EXPECT_EQ(statuses(out),
              (std::vector<std::string>{st[0].substr(0, st[0].find('|')) + "|skipped-done",
                                        st[1].substr(0, st[1].find('|')) + "|skipped-done",
                                        st[2].substr(0, st[2].find('|')) + "|done",
                                        st[3].substr(0, st[3].find('|')) + "|done"}));
    EXPECT_EQ(test::read_text(dir_of(0) / "summary.json"), summary0);  // untouched
    EXPECT_EQ(fs::last_write_time(dir_of(0) / "results.h5"), h5_time0);
    const Value s2 = bedwave::json::parse_file((dir_of(2) / "summary.json").string());
    EXPECT_EQ(s2.at("status").get<std::string>(), "complete");
    // The rerun point 3 gives the numbers it gave the first time.
    EXPECT_TRUE(without_timings(bedwave::json::parse_file((dir_of(3) / "summary.json").string())) ==
                without_timings(bedwave::json::parse(summary3)));

    // Everything finished: a third run with --jobs 2 --resume starts no worker at all.
    ASSERT_EQ(run(cmd + " --jobs 2 --resume", d / "e3"), 0) << test::read_text(d / "e3");
    const Value s3 = bedwave::json::parse_file((out / "sweep.json").string());
    EXPECT_EQ(s3.at("counts").at("skipped-done").get<std::int64_t>(), 4);
    for (std::size_t i = 0; i < 4; ++i)
        EXPECT_EQ(s3.at("points").at(i).at("worker").get<std::int64_t>(), -1);

    // A changed scene is not "finished": the same directory with another disturbance reruns.
    ASSERT_EQ(run(cmd + " --set tfm.perturbation=0.02", d / "e4"), 0) << test::read_text(d / "e4");
    EXPECT_EQ(bedwave::json::parse_file((out / "sweep.json").string())
                  .at("counts")
                  .at("done")
                  .get<std::int64_t>(),
              4);
}

// --points i,j: only these points, in this order (a long set's decisive points first); the
// others are "not-selected" (or "skipped-done" when finished) and a later full run finishes
// them, with every point as a plain run gives it. Bad lists are refused by name before anything
// runs (exit 2).
TEST(SweepCli, PointsRunsTheChosenPointsInTheirOrder) {
    const fs::path d = test::fresh_dir("points");
    const Cleanup cleanup{d};
    const fs::path out = d / "out", ref = d / "ref";
    const std::string scene = (kData / "sweep_tfm4.toml").string();
    for (const std::string jobs : {"1", "2"}) {
        SCOPED_TRACE(jobs);
        fs::remove_all(out);
        ASSERT_EQ(run("run " + scene + " -o " + out.string() + " --jobs " + jobs + " --points 2,0",
                      d / "e1"),
                  0)
            << test::read_text(d / "e1");
        auto st = statuses(out);
        ASSERT_EQ(st.size(), 4u);
        auto status_of = [&](std::size_t i) { return st[i].substr(st[i].find('|') + 1); };
        EXPECT_EQ(status_of(0), "done");
        EXPECT_EQ(status_of(1), "not-selected");
        EXPECT_EQ(status_of(2), "done");
        EXPECT_EQ(status_of(3), "not-selected");
        const Value sj = bedwave::json::parse_file((out / "sweep.json").string());
        EXPECT_EQ(sj.at("counts").at("not-selected").get<std::int64_t>(), 2);
        EXPECT_FALSE(fs::exists(out / st[1].substr(0, st[1].find('|')) / "summary.json"));
        EXPECT_NE(test::read_text(d / "e1").find("2 not selected (--points)"), std::string::npos);
        // Point 3 alone: 0 and 2 are finished, 1 still not run.
        ASSERT_EQ(run("run " + scene + " -o " + out.string() + " --points 3", d / "e2"), 0)
            << test::read_text(d / "e2");
        st = statuses(out);
        EXPECT_EQ(status_of(0), "skipped-done");
        EXPECT_EQ(status_of(1), "not-selected");
        EXPECT_EQ(status_of(2), "skipped-done");
        EXPECT_EQ(status_of(3), "done");
        // The rest: the whole sweep equals one run of it.
        ASSERT_EQ(run("run " + scene + " -o " + out.string(), d / "e3"), 0)
            << test::read_text(d / "e3");
        st = statuses(out);
        EXPECT_EQ(status_of(1), "done");
    }
    ASSERT_EQ(run("run " + scene + " -o " + ref.string(), d / "e4"), 0)
        << test::read_text(d / "e4");
    for (const auto& s : statuses(ref)) {
        const std::string dir = s.substr(0, s.find('|'));
        EXPECT_TRUE(
            without_timings(bedwave::json::parse_file((out / dir / "summary.json").string())) ==
            without_timings(bedwave::json::parse_file((ref / dir / "summary.json").string())))
            << dir;
    }
    // Refused by name: out of range, twice, and a scene without a sweep.
    for (const std::string bad : {"4", "1,1", "-1"}) {
        EXPECT_EQ(
            run("run " + scene + " -o " + (d / "bad").string() + " --points " + bad, d / "e5"), 2)
            << bad;
        const std::string err = test::read_text(d / "e5");
        EXPECT_NE(err.find("--points"), std::string::npos) << err;
        EXPECT_NE(err.find("[0, 3]"), std::string::npos) << err;
    }
    EXPECT_FALSE(fs::exists(d / "bad" / "sweep.json"));
    EXPECT_EQ(run("run " + (kData / "sweep_ensemble.toml").string() + " -o " +
                      (d / "one").string() + " --points 0",
                  d / "e6"),
              2);
    EXPECT_NE(test::read_text(d / "e6").find("no [sweep]"), std::string::npos)
        << test::read_text(d / "e6");
}

TEST(SweepCli, FailingPointIsReportedAndTheOthersFinish) {
    const fs::path d = test::fresh_dir("fail");
    const Cleanup cleanup{d};
    const std::string scene = (kData / "sweep_fail.toml").string();
    std::vector<std::pair<std::string, std::string>> modes = {{"serial", " --jobs 1"},
                                                              {"jobs", " --jobs 2"}};
    for (const auto& [name, extra] : modes) {
        const fs::path out = d / name;
        EXPECT_EQ(run("run " + scene + " -o " + out.string() + extra, d / ("e_" + name)), 1)
            << name;
        const std::string err = test::read_text(d / ("e_" + name));
        EXPECT_NE(err.find("phi_max"), std::string::npos) << err;
        EXPECT_NE(err.find("1 failed"), std::string::npos) << err;
        const Value s = bedwave::json::parse_file((out / "sweep.json").string());
        const Value& pts = s.at("points");
        ASSERT_EQ(pts.size(), 4u);
        for (std::size_t i = 0; i < 4; ++i) {
            const Value& p = pts.at(i);
            const Value sum = bedwave::json::parse_file(
                (out / p.at("dir").get<std::string>() / "summary.json").string());
            if (i == 2) {
                EXPECT_EQ(p.at("status").get<std::string>(), "failed") << name;
                EXPECT_NE(p.at("failure").get<std::string>().find("phi_max"), std::string::npos);
                EXPECT_EQ(sum.at("status").get<std::string>(), "failed");
            } else {
                EXPECT_EQ(p.at("status").get<std::string>(), "done") << name << " point " << i;
                EXPECT_EQ(p.at("failure").get<std::string>(), "");
                EXPECT_EQ(sum.at("status").get<std::string>(), "complete");
            }
        }
        EXPECT_EQ(s.at("counts").at("failed").get<std::int64_t>(), 1);
        EXPECT_EQ(s.at("counts").at("done").get<std::int64_t>(), 3);
    }
    expect_same_points(d / "serial", d / "jobs");
    if (mpiexec().empty()) GTEST_SKIP() << "no mpiexec";
    EXPECT_NE(run("run " + scene + " -o " + (d / "mpi").string(), d / "e_mpi", mpi_prefix()), 0);
    expect_same_points(d / "serial", d / "mpi");
}

// The pooled ensemble statistics of 2 realizations: serial == --jobs 2 == mpiexec -n 2, bit for
// bit (the observers travel as their checkpoint bytes and are restored exactly).
TEST(SweepCli, DistributedRealizationsEqualTheSerialEnsemble) {
    const fs::path d = test::fresh_dir("ensemble");
    const Cleanup cleanup{d};
    const std::string scene = (kData / "sweep_ensemble.toml").string();
    ASSERT_EQ(run("run " + scene + " -o " + (d / "serial").string() + " --jobs 1", d / "e1"), 0)
        << test::read_text(d / "e1");
    std::vector<std::string> others = {"jobs"};
    ASSERT_EQ(run("run " + scene + " -o " + (d / "jobs").string() + " --jobs 2", d / "e2"), 0)
        << test::read_text(d / "e2");
    if (!mpiexec().empty()) {
        ASSERT_EQ(run("run " + scene + " -o " + (d / "mpi").string(), d / "e3", mpi_prefix()), 0)
            << test::read_text(d / "e3");
        others.push_back("mpi");
    }
    const Value ref =
        without_timings(bedwave::json::parse_file((d / "serial" / "summary.json").string()));
    // Both realizations contribute, so the pooling is really exercised.
    EXPECT_EQ(ref.at("dem").at("wave").at("realizations_used").get<std::int64_t>(), 2);
    EXPECT_EQ(ref.at("dem").at("realizations").get<std::int64_t>(), 2);
    // Their consistency check (dem.realization_consistency): each number's chi2 is the one of
    // the values and errors it lists, inverse-variance weighted.
    const Value& rc = ref.at("dem").at("realization_consistency");
    EXPECT_EQ(rc.at("realizations_tested").get<std::int64_t>(), 2);
    for (const auto& [name, v] : rc.at("numbers").items()) {
        const auto x = v.at("values").get<std::vector<double>>();
        const auto s = v.at("sems").get<std::vector<double>>();
        ASSERT_EQ(x.size(), 2u) << name;
        ASSERT_EQ(s.size(), 2u) << name;
        if (!(s[0] > 0.0 && s[1] > 0.0)) continue;  // e.g. a plug fraction of 0 in this tiny box
        const double chi2 = (x[0] - x[1]) * (x[0] - x[1]) / (s[0] * s[0] + s[1] * s[1]);
        EXPECT_NEAR(v.at("chi2").get<double>(), chi2, 1e-12 * (1.0 + chi2)) << name;
    }
    bedwave::H5In a((d / "serial" / "results.h5").string());
    const auto fields = a.list("/dem/profiles");
    ASSERT_GT(fields.size(), 10u);
    for (const auto& o : others) {
        const Value js =
            without_timings(bedwave::json::parse_file((d / o / "summary.json").string()));
        EXPECT_TRUE(js == ref) << o << ":\n" << bedwave::json::dump(js);
        bedwave::H5In b((d / o / "results.h5").string());
        EXPECT_EQ(b.list("/dem/profiles"), fields) << o;
        for (const auto& f : fields) {
            if (!a.is_dataset("/dem/profiles/" + f) || a.shape("/dem/profiles/" + f).size() != 1)
                continue;
            EXPECT_EQ(a.read("/dem/profiles/" + f), b.read("/dem/profiles/" + f)) << o << " " << f;
        }
        for (const char* ts : {"/dem/realizations/0/timeseries/temperature",
                               "/dem/realizations/1/timeseries/temperature",
                               "/dem/timeseries/kinetic_energy", "/dem/wave/mode_spectrum"}) {
            EXPECT_EQ(a.read(ts), b.read(ts)) << o << " " << ts;
        }
        // Each realization's own directory (checkpoints, particle dumps) is where serial puts it.
        EXPECT_TRUE(fs::is_directory(d / o / "realization_1")) << o;
    }
}

// Realizations that disagree (dem.realization_consistency) call for more of them. A finished run
// grows its ensemble in place: `--resume --set dem.realizations=3` continues realizations 0
// and 1 from their checkpoints (each realization's seed is (dem.seed, r), whatever R), runs
// realization 2, and gives what a fresh 3-realization run gives (timings aside).
TEST(SweepCli, MoreRealizationsByResumeEqualTheLargerEnsemble) {
    const fs::path d = test::fresh_dir("ensemble_grow");
    const Cleanup cleanup{d};
    const std::string scene =
        (kData / "sweep_ensemble.toml").string() + " --jobs 1 --set dem.checkpoint_interval=4";
    ASSERT_EQ(run("run " + scene + " -o " + (d / "grown").string(), d / "e1"), 0)
        << test::read_text(d / "e1");
    ASSERT_EQ(
        run("run " + scene + " -o " + (d / "grown").string() + " --resume --set dem.realizations=3",
            d / "e2"),
        0)
        << test::read_text(d / "e2");
    ASSERT_EQ(run("run " + scene + " -o " + (d / "fresh").string() + " --set dem.realizations=3",
                  d / "e3"),
              0)
        << test::read_text(d / "e3");
    const Value grown =
        without_timings(bedwave::json::parse_file((d / "grown" / "summary.json").string()));
    const Value fresh =
        without_timings(bedwave::json::parse_file((d / "fresh" / "summary.json").string()));
    EXPECT_EQ(grown.at("dem").at("realizations").get<std::int64_t>(), 3);
    EXPECT_EQ(
        grown.at("dem").at("realization_consistency").at("realizations_tested").get<std::int64_t>(),
        3);
    EXPECT_TRUE(grown == fresh) << bedwave::json::dump(grown) << "\nvs\n"
                                << bedwave::json::dump(fresh);
    bedwave::H5In a((d / "grown" / "results.h5").string()),
        b((d / "fresh" / "results.h5").string());
    for (const char* f : {"/dem/profiles/phi", "/dem/profiles/T", "/dem/profiles/phi_sem",
                          "/dem/realizations/2/timeseries/temperature"})
        EXPECT_EQ(a.read(f), b.read(f)) << f;
    // The resume said it continued realizations 0 and 1 and started realization 2.
    const std::string log = test::read_text(d / "e2");
    EXPECT_NE(log.find("realization 2 starts from t = 0"), std::string::npos) << log;
    EXPECT_EQ(log.find("realization 0 starts from t = 0"), std::string::npos) << log;
}

// A realization that ran into another number of waves is left out of the average, and its own
// state is analysed alone (dem.wave.per_realization[r].alone). With seed 3 the tiny box's
// realization 1 ends with two waves, realization 0 with one.
TEST(SweepCli, ARealizationLeftOutIsAnalysedAlone) {
    const fs::path d = test::fresh_dir("ensemble_alone");
    const Cleanup cleanup{d};
    ASSERT_EQ(run("run " + (kData / "sweep_ensemble.toml").string() + " -o " + d.string() +
                      " --jobs 1 --set dem.seed=3",
                  d / "e1"),
              0)
        << test::read_text(d / "e1");
    const Value w = bedwave::json::parse_file((d / "summary.json").string()).at("dem").at("wave");
    const Value& per = w.at("per_realization");
    ASSERT_EQ(per.size(), 2u);
    EXPECT_TRUE(per.at(0).at("used").get<bool>());
    EXPECT_FALSE(per.at(0).contains("alone"));
    ASSERT_FALSE(per.at(1).at("used").get<bool>());
    const Value& alone = per.at(1).at("alone");
    // Its own mode, not the average's: the analysis is of realization 1.
    EXPECT_EQ(alone.at("waves_in_box").get<std::int64_t>(),
              per.at(1).at("mode").get<std::int64_t>());
    EXPECT_NE(alone.at("waves_in_box").get<std::int64_t>(),
              w.at("waves_in_box").get<std::int64_t>());
    for (const char* k : {"speed", "amplitude", "phi_plateau"}) {
        EXPECT_TRUE(std::isfinite(alone.at(k).at("value").get<double>())) << k;
        EXPECT_GT(alone.at(k).at("sem").get<double>(), 0.0) << k;
    }
    EXPECT_NE(alone.at("amplitude").at("value").get<double>(), w.at("amplitude").get<double>());
}

// dem.t_average = "auto" with the realizations in workers: how long each averaged and whether
// it reached the target travel back to the parent (they did not: a --jobs run reported
// t_average_used 0 and "stopped at the maximum" whatever happened).
TEST(SweepCli, AutoAveragingOfDistributedRealizationsIsReportedAsSerial) {
    const fs::path d = test::fresh_dir("ensemble_auto");
    const Cleanup cleanup{d};
    const std::string scene =
        (kData / "sweep_ensemble.toml").string() +
        " --set dem.t_average=\"auto\" --set dem.t_average_min=4" +
        " --set dem.t_average_max=8 --set dem.t_average_check=2 --set dem.target_error=0.5";
    ASSERT_EQ(run("run " + scene + " -o " + (d / "serial").string() + " --jobs 1", d / "e1"), 0)
        << test::read_text(d / "e1");
    ASSERT_EQ(run("run " + scene + " -o " + (d / "jobs").string() + " --jobs 2", d / "e2"), 0)
        << test::read_text(d / "e2");
    const Value a =
        without_timings(bedwave::json::parse_file((d / "serial" / "summary.json").string()));
    const Value b =
        without_timings(bedwave::json::parse_file((d / "jobs" / "summary.json").string()));
    const Value& auto_a = a.at("dem").at("t_average_auto");
    EXPECT_GE(auto_a.at("t_average_used").get<double>(), 4.0) << bedwave::json::dump(auto_a);
    EXPECT_TRUE(a == b) << bedwave::json::dump(b.at("dem").at("t_average_auto"));
}

// Ctrl-C (SIGINT to the --jobs parent) stops the sweep cleanly: running DEM points write their
// checkpoint, sweep.json is written, the exit code is non-zero; the same command with --resume
// then finishes with every point equal to an uninterrupted serial sweep (restart = continuous).
// Timing-robust: whether the signal lands mid-point, during a worker's start-up (that worker
// dies and its point reruns from t = 0) or after the end, the resumed sweep must equal the
// reference.
TEST(SweepCli, InterruptedSweepResumesToTheUninterruptedResult) {
    const fs::path d = test::fresh_dir("interrupt");
    const Cleanup cleanup{d};
    const std::string scene = (kData / "sweep_dem4.toml").string();
    ASSERT_EQ(run("run " + scene + " -o " + (d / "ref").string() + " --jobs 1", d / "e1"), 0)
        << test::read_text(d / "e1");
    const fs::path out = d / "cut";
    const std::string cmd =
        std::string(BEDWAVE_BINARY) + " -q run " + scene + " -o " + out.string() + " --jobs 2";
    const std::string shell =
        "( " + cmd + " 2> " + (d / "e2").string() + " & P=$!; sleep 1; kill -INT $P; wait $P )";
    const int st = std::system(shell.c_str());
    const int rc = WIFEXITED(st) ? WEXITSTATUS(st) : 128;
    if (rc != 0) {
        const Value s = bedwave::json::parse_file((out / "sweep.json").string());
        EXPECT_LT(s.at("counts").at("done").get<std::int64_t>(), 4) << test::read_text(d / "e2");
    }
    ASSERT_EQ(run("run " + scene + " -o " + out.string() + " --jobs 2 --resume", d / "e3"), 0)
        << test::read_text(d / "e3");
    for (const auto& s : statuses(out)) {
        EXPECT_TRUE(s.find("|done") != std::string::npos ||
                    s.find("|skipped-done") != std::string::npos)
            << s;
    }
    const auto ref = statuses(d / "ref");
    for (const auto& s : ref) {
        const std::string dir = s.substr(0, s.find('|'));
        const Value a =
            without_timings(bedwave::json::parse_file((d / "ref" / dir / "summary.json").string()));
        const Value b =
            without_timings(bedwave::json::parse_file((out / dir / "summary.json").string()));
        EXPECT_TRUE(a == b) << dir;
        bedwave::H5In ha((d / "ref" / dir / "results.h5").string());
        bedwave::H5In hb((out / dir / "results.h5").string());
        EXPECT_EQ(ha.read("/dem/profiles/phi"), hb.read("/dem/profiles/phi")) << dir;
        EXPECT_EQ(ha.read("/dem/timeseries/temperature"), hb.read("/dem/timeseries/temperature"))
            << dir;
    }
}

// A single scene with nothing to share (one realization, no parallel engine) under mpiexec -n 2:
// rank 0 runs it alone and writes what the serial run writes; the other rank only waits.
TEST(SweepCli, SingleSceneUnderMpiIsTheSerialRun) {
    if (mpiexec().empty()) GTEST_SKIP() << "no mpiexec";
    const fs::path d = test::fresh_dir("single");
    const Cleanup cleanup{d};
    const std::string args =
        "run " + (kData / "sweep_ensemble.toml").string() + " --set dem.realizations=1 -o ";
    ASSERT_EQ(run(args + (d / "serial").string() + " --jobs 1", d / "e1"), 0)
        << test::read_text(d / "e1");
    ASSERT_EQ(run(args + (d / "mpi").string(), d / "e2", mpi_prefix()), 0)
        << test::read_text(d / "e2");
    const Value a =
        without_timings(bedwave::json::parse_file((d / "serial" / "summary.json").string()));
    const Value b =
        without_timings(bedwave::json::parse_file((d / "mpi" / "summary.json").string()));
    EXPECT_TRUE(a == b) << bedwave::json::dump(b);
    EXPECT_EQ(b.at("status").get<std::string>(), "complete");
    EXPECT_FALSE(fs::exists(d / "mpi" / "sweep.json"));  // one point: no sweep file
}

// A run with the LAMMPS backend outside mpiexec makes MPI start a singleton daemon (orted),
// which inherits the open results.h5 and so HDF5's file lock, and outlives bedwave by a fraction
// of a second: until it has gone the file cannot be opened.
bedwave::H5In open_h5_when_unlocked(const fs::path& p) {
    for (int attempt = 0;; ++attempt) {
        try {
            return bedwave::H5In(p.string());
        } catch (const std::exception&) {
            if (attempt == 50) throw;
            ::usleep(100000);
        }
    }
}

// A LAMMPS run (dem.backend = "lammps", issue 17) interrupted by SIGINT keeps its checkpoint
// and its data so far, and `bedwave run --resume` continues it to exactly the uninterrupted
// result: on 1 rank, and on 2 ranks under mpiexec (rank 0 writes and reads the checkpoint).
TEST(SweepCli, LammpsRunInterruptedBySigintResumesToTheUninterruptedResult) {
    if (!bedwave::dem::lammps_backend_available()) GTEST_SKIP() << "built without LAMMPS";
    const fs::path d = test::fresh_dir("lammps_resume");
    const Cleanup cleanup{d};
    const std::string scene = (kData / "lammps_small_tw.toml").string();
    struct Case {
        std::string name, prefix;
        double sleep_s;  // into the run (1 rank ~2.5 s, 2 ranks ~8 s on the build machine)
    };
    std::vector<Case> cases{{"one", "", 1.0}};
    if (!mpiexec().empty()) cases.push_back({"two", mpi_prefix(), 2.5});
    for (const Case& c : cases) {
        const fs::path ref = d / (c.name + "_ref"), out = d / (c.name + "_cut");
        ASSERT_EQ(run("run " + scene + " -o " + ref.string(), d / "e1", c.prefix), 0)
            << test::read_text(d / "e1");
        const std::string cmd =
            c.prefix + std::string(BEDWAVE_BINARY) + " -q run " + scene + " -o " + out.string();
        const std::string shell = "( " + cmd + " 2> " + (d / "e2").string() + " & P=$!; sleep " +
                                  std::to_string(c.sleep_s) + "; kill -INT $P; wait $P )";
        const int st = std::system(shell.c_str());
        const int rc = WIFEXITED(st) ? WEXITSTATUS(st) : 128;
        if (rc == 0 || !fs::exists(out / "checkpoint.bin")) {
            GTEST_SKIP() << c.name << ": the signal did not land inside the DEM stage (exit " << rc
                         << "): " << test::read_text(d / "e2");
        }
        const std::string err = test::read_text(d / "e2");
        // The stop's message: on one rank always. Under mpiexec, Open MPI's mpiexec answers the
        // SIGINT by tearing down its I/O forwarding while the ranks finish their segment, so
        // rank 0's message is sometimes lost (seen in CI: empty stderr, checkpoint written);
        // the checkpoint and the resume below are what is checked there.
        if (c.prefix.empty()) {
            EXPECT_NE(err.find("continue with --resume"), std::string::npos) << err;
        }
        // The data so far: the time series up to the stop.
        EXPECT_GT(
            open_h5_when_unlocked(out / "results.h5").read("/dem/timeseries/temperature").size(),
            0u);
        ASSERT_EQ(run("run " + scene + " -o " + out.string() + " --resume", d / "e3", c.prefix), 0)
            << test::read_text(d / "e3");
        const Value a = without_timings(bedwave::json::parse_file((ref / "summary.json").string()));
        const Value b = without_timings(bedwave::json::parse_file((out / "summary.json").string()));
        EXPECT_TRUE(a == b) << c.name << ":\n"
                            << bedwave::json::dump(a) << "\nvs\n"
                            << bedwave::json::dump(b);
        const bedwave::H5In ha = open_h5_when_unlocked(ref / "results.h5");
        const bedwave::H5In hb = open_h5_when_unlocked(out / "results.h5");
        for (const char* ds : {"/dem/timeseries/temperature", "/dem/timeseries/pressure",
                               "/dem/timeseries/superficial_velocity", "/dem/profiles/phi"})
            EXPECT_EQ(ha.read(ds), hb.read(ds)) << c.name << " " << ds;
    }
}

// --jobs given wins over dem.realizations = "auto" (which on 2 cores would run the
// realizations, or a sweep's points, side by side): --jobs 1 runs them one after the other, as
// docs/scaleout.md says. Before, the auto choice raised --jobs 1 to 2, so two "--jobs 1"
// queues of paper runs put four DEM processes on two cores.
TEST(SweepCli, JobsGivenWinsOverTheAutoRealizations) {
    const fs::path d = test::fresh_dir("jobs_given");
    const Cleanup cleanup{d};
    const std::string scene = (kData / "sweep_ensemble.toml").string();
    const std::string aut = " --set 'dem.realizations=\"auto\"'";
    ASSERT_EQ(run("run " + scene + " -o " + (d / "one").string() + " --jobs 1" + aut, d / "e1"), 0)
        << test::read_text(d / "e1");
    const Value one = bedwave::json::parse_file((d / "one" / "summary.json").string());
    const Value& c1 = one.at("dem").at("realizations_choice");
    EXPECT_EQ(c1.at("at_once").get<std::int64_t>(), 1);
    const unsigned cores = std::thread::hardware_concurrency();
    if (cores >= 2) {
        EXPECT_EQ(c1.at("realizations").get<std::int64_t>(), 2);
        EXPECT_NE(c1.at("reason").get<std::string>().find("--jobs 1 given: one after the other"),
                  std::string::npos)
            << c1.at("reason").get<std::string>();
        // Not given: the choice runs them side by side, with the same numbers.
        ASSERT_EQ(run("run " + scene + " -o " + (d / "auto").string() + aut, d / "e2"), 0)
            << test::read_text(d / "e2");
        const Value two = bedwave::json::parse_file((d / "auto" / "summary.json").string());
        EXPECT_EQ(two.at("dem").at("realizations_choice").at("at_once").get<std::int64_t>(), 2);
        EXPECT_EQ(two.at("dem").at("estimates"), one.at("dem").at("estimates"));
        // Rebuilt in place from its effective scene (realizations = 2 there), with --resume:
        // the summary keeps the choice that was made, and its numbers.
        const std::string again = "run " + (d / "auto" / "scene.toml").string() + " -o " +
                                  (d / "auto").string() + " --resume";
        ASSERT_EQ(run(again, d / "e2b"), 0) << test::read_text(d / "e2b");
        const Value re = bedwave::json::parse_file((d / "auto" / "summary.json").string());
        EXPECT_EQ(re.at("dem").at("realizations_choice"), two.at("dem").at("realizations_choice"));
        EXPECT_EQ(re.at("dem").at("estimates"), two.at("dem").at("estimates"));
    }
    // A sweep of two such points with --jobs 1: the serial runner, not two workers.
    const fs::path sweep = d / "sweep.toml";
    {
        std::ofstream f(sweep);
        f << test::read_text(kData / "sweep_ensemble.toml")
          << "\n[sweep]\n\"box.phi_avg\" = [0.42, 0.44]\n";
    }
    ASSERT_EQ(
        run("run " + sweep.string() + " -o " + (d / "sw").string() + " --jobs 1" + aut, d / "e3"),
        0)
        << test::read_text(d / "e3");
    const Value sj = bedwave::json::parse_file((d / "sw" / "sweep.json").string());
    EXPECT_EQ(sj.at("runner").get<std::string>(), "serial");
}
