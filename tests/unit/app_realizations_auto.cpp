// dem.realizations = "auto" (issue 13 item 2): the scene key, and the choice between
// realizations side by side and threads, by box size, cores, backend and MPI ranks.
#include <gtest/gtest.h>

#include "core/errors.hpp"
#include "core/scene.hpp"
#include "pipeline/realizations_auto.hpp"

namespace {

bedwave::Scene scene_with(const std::string& size, const std::string& extra = "") {
    return bedwave::parse_scene_string(
        "[scene]\nname = \"a\"\nstages = [\"dem\"]\n[box]\nsize = " + size +
            "\nphi_avg = 0.44\n[dem]\nrealizations = \"auto\"\n" + extra,
        {}, "a.toml");
}

}  // namespace

TEST(RealizationsAuto, SceneKeyTakesAutoOrAnInteger) {
    const auto s = scene_with("[10.0, 10.0, 6.0]");
    EXPECT_TRUE(s.dem.realizations_auto);
    const auto n = bedwave::parse_scene_string("[scene]\nname = \"a\"\n[dem]\nrealizations = 3\n",
                                               {}, "a.toml");
    EXPECT_FALSE(n.dem.realizations_auto);
    EXPECT_EQ(n.dem.realizations, 3);
    try {
        (void)bedwave::parse_scene_string("[scene]\nname = \"a\"\n[dem]\nrealizations = \"many\"\n",
                                          {}, "a.toml");
        FAIL() << "\"many\" accepted";
    } catch (const bedwave::InputError& e) {
        EXPECT_EQ(e.key(), "dem.realizations");
        EXPECT_NE(std::string(e.what()).find("\"auto\""), std::string::npos) << e.what();
    }
    // The written scene keeps "auto" and reads back the same.
    const auto again = bedwave::parse_scene_string(bedwave::write_scene_toml(s), {}, "w.toml");
    EXPECT_TRUE(again.dem.realizations_auto);
}

TEST(RealizationsAuto, SmallBoxesUseTheCoresForRealizations) {
    using bedwave::pipeline::choose_realizations;
    const auto small = scene_with("[10.0, 10.0, 6.0]");  // 504 particles
    auto c = choose_realizations(small, 2, 1);
    EXPECT_EQ(c.realizations, 2);
    EXPECT_EQ(c.jobs, 2);
    EXPECT_TRUE(c.one_thread);
    EXPECT_NE(c.reason.find("504 particles"), std::string::npos) << c.reason;
    EXPECT_EQ(choose_realizations(small, 1, 1).realizations, 1);   // one core
    EXPECT_EQ(choose_realizations(small, 64, 1).realizations, 8);  // capped
    EXPECT_EQ(choose_realizations(small, 2, 4).realizations, 4);   // one per MPI rank
    EXPECT_EQ(choose_realizations(small, 2, 4).jobs, 1);
    const auto big = scene_with("[40.0, 40.0, 40.0]");  // 53 782 particles: threads pay
    c = choose_realizations(big, 2, 1);
    EXPECT_EQ(c.realizations, 1);
    EXPECT_FALSE(c.one_thread);
    const auto lmp = scene_with("[10.0, 10.0, 6.0]", "backend = \"lammps\"\n");
    EXPECT_EQ(choose_realizations(lmp, 2, 1).realizations, 1);
}

// In a sweep "auto" used to stay unresolved, and every point ran one realization. Now each
// point gets the choice for its own box, fixed in its scene (so the --jobs workers and the
// written scenes agree), and the sweep's cores go to points side by side.
TEST(RealizationsAuto, EverySweepPointGetsItsOwnChoice) {
    using bedwave::pipeline::resolve_sweep_realizations;
    const std::string toml =
        "[scene]\nname = \"a\"\nstages = [\"dem\"]\n[box]\nphi_avg = 0.44\n"
        "[dem]\nrealizations = \"auto\"\n[sweep]\n"
        "\"box.size\" = [[10.0, 10.0, 6.0], [40.0, 40.0, 40.0]]\n";
    auto points = bedwave::expand_sweep_string(toml, {}, "a.toml");
    ASSERT_EQ(points.size(), 2u);
    const auto c = resolve_sweep_realizations(points, 2, 1);
    EXPECT_FALSE(points[0].scene.dem.realizations_auto);
    EXPECT_EQ(points[0].scene.dem.realizations, 2);  // 504 particles: realizations pay
    EXPECT_EQ(points[0].scene.dem.threads, 1);
    EXPECT_EQ(points[1].scene.dem.realizations, 1);  // 53 782 particles: threads pay
    EXPECT_NE(points[1].scene.dem.threads, 1);
    EXPECT_EQ(c.realizations, 2);
    EXPECT_EQ(c.jobs, 2);
    EXPECT_NE(c.reason.find("504 particles"), std::string::npos) << c.reason;
    EXPECT_NE(c.reason.find("; "), std::string::npos) << c.reason;  // both reasons
    // The written scene of a point holds the number, not "auto".
    const auto again =
        bedwave::parse_scene_string(bedwave::write_scene_toml(points[0].scene), {}, "w.toml");
    EXPECT_FALSE(again.dem.realizations_auto);
    EXPECT_EQ(again.dem.realizations, 2);

    // Under mpirun each point sits on one rank: one realization, said so.
    auto mpi = bedwave::expand_sweep_string(toml, {}, "a.toml");
    const auto m = resolve_sweep_realizations(mpi, 2, 4);
    EXPECT_EQ(mpi[0].scene.dem.realizations, 1);
    EXPECT_NE(m.reason.find("mpirun"), std::string::npos) << m.reason;

    // Points that give a number are left alone.
    auto fixed = bedwave::expand_sweep_string(
        "[scene]\nname = \"a\"\nstages = [\"dem\"]\n[dem]\nrealizations = 3\n[sweep]\n"
        "\"box.phi_avg\" = [0.4, 0.44]\n",
        {}, "a.toml");
    EXPECT_EQ(resolve_sweep_realizations(fixed, 2, 1).realizations, 0);
    EXPECT_EQ(fixed[1].scene.dem.realizations, 3);
}

// A sweep of box sizes that all run one thread each says its reason once, with the range of
// the particle counts (the boVFs log said it three times, once per phi_avg).
TEST(RealizationsAuto, ASweepSaysEachReasonOnceWithTheRangeOfParticles) {
    using bedwave::pipeline::resolve_sweep_realizations;
    auto points = bedwave::expand_sweep_string(
        "[scene]\nname = \"a\"\nstages = [\"dem\"]\n[box]\nsize = [10.0, 10.0, 18.0]\n"
        "[dem]\nrealizations = \"auto\"\n[sweep]\n\"box.phi_avg\" = [0.40, 0.44, 0.48]\n",
        {}, "a.toml");
    ASSERT_EQ(points.size(), 3u);
    const auto c = resolve_sweep_realizations(points, 2, 1);
    const std::string range = std::to_string(points[0].scene.derived.particles) + " - " +
                              std::to_string(points[2].scene.derived.particles) + " particles";
    EXPECT_NE(c.reason.find(range), std::string::npos) << c.reason;
    EXPECT_EQ(c.reason.find("; "), std::string::npos) << c.reason;  // one reason
    EXPECT_EQ(c.reason.find("realizations per point"), c.reason.rfind("realizations per point"));
    // One point: its count alone.
    auto one = bedwave::expand_sweep_string(
        "[scene]\nname = \"a\"\nstages = [\"dem\"]\n[dem]\nrealizations = \"auto\"\n"
        "[sweep]\n\"gas.stokes\" = [55.0, 28.0]\n",
        {}, "a.toml");
    const auto o = resolve_sweep_realizations(one, 2, 1);
    const std::string alone = "at " + std::to_string(one[0].scene.derived.particles);
    EXPECT_NE(o.reason.find(alone + " particles"), std::string::npos) << o.reason;
    EXPECT_EQ(o.reason.find(" - "), std::string::npos) << o.reason;
}

// --jobs not given (issue 17 item 2): independent pieces side by side where each runs on one
// thread, one after the other where threads pay or LAMMPS runs them.
TEST(JobsAuto, PiecesSideBySideWhereEachRunsOnOneThread) {
    using bedwave::SweepPoint;
    using bedwave::pipeline::choose_jobs;
    auto one = [](const bedwave::Scene& s) {
        return std::vector<SweepPoint>{SweepPoint{"", {}, s}};
    };
    auto scene_with = [](const std::string& size, const std::string& dem) {
        return bedwave::parse_scene_string(
            "[scene]\nname = \"a\"\nstages = [\"dem\"]\n[box]\nsize = " + size +
                "\nphi_avg = 0.44\n[dem]\n" + dem,
            {}, "a.toml");
    };
    // 1513 particles, 2 realizations: side by side on 2 cores (the engine would give each one
    // thread), capped by the pieces on more cores.
    const auto vfs = scene_with("[10.0, 10.0, 18.0]", "realizations = 2\n");
    auto c = choose_jobs(one(vfs), 2);
    EXPECT_EQ(c.jobs, 2);
    EXPECT_NE(c.reason.find("2 realizations side by side on 2 cores"), std::string::npos)
        << c.reason;
    EXPECT_EQ(choose_jobs(one(vfs), 8).jobs, 2);
    EXPECT_EQ(choose_jobs(one(vfs), 1).jobs, 1);  // one core
    // One realization: nothing to run side by side.
    EXPECT_EQ(choose_jobs(one(scene_with("[10.0, 10.0, 18.0]", "realizations = 1\n")), 2).jobs, 1);
    // 2965 particles: dem.threads = 0 gives each two threads, so one at a time; with
    // dem.threads = 1 given, side by side again.
    const auto wide = scene_with("[14.0, 14.0, 18.0]", "realizations = 2\n");
    c = choose_jobs(one(wide), 2);
    EXPECT_EQ(c.jobs, 1);
    EXPECT_NE(c.reason.find("2 threads"), std::string::npos) << c.reason;
    EXPECT_EQ(
        choose_jobs(one(scene_with("[14.0, 14.0, 18.0]", "realizations = 2\nthreads = 1\n")), 2)
            .jobs,
        2);
    // LAMMPS runs its realizations one after the other.
    EXPECT_EQ(
        choose_jobs(
            one(scene_with("[10.0, 10.0, 18.0]", "realizations = 2\nbackend = \"lammps\"\n")), 2)
            .jobs,
        1);
    // A sweep: its points, capped by the cores; a point with a large box keeps them serial.
    std::vector<SweepPoint> sweep;
    for (int i = 0; i < 3; ++i) sweep.push_back(SweepPoint{std::to_string(i), {}, vfs});
    c = choose_jobs(sweep, 2);
    EXPECT_EQ(c.jobs, 2);
    EXPECT_NE(c.reason.find("sweep points"), std::string::npos) << c.reason;
    sweep.push_back(SweepPoint{"big", {}, scene_with("[40.0, 40.0, 40.0]", "realizations = 1\n")});
    EXPECT_EQ(choose_jobs(sweep, 2).jobs, 1);
}
