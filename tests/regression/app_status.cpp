// `bedwave status DIR` (app/status_cmd.hpp): a finished two-realization run of a tiny box with
// checkpoints every 4 time units is found with its realizations, and each checkpoint says
// where its run stood (phase, time, start of the averaging, particles); an empty directory is
// refused by name.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "app/status_cmd.hpp"
#include "core/errors.hpp"
#include "tests/unit/test_files.hpp"

using namespace bedwave;
namespace fs = std::filesystem;

TEST(AppStatus, CheckpointsSayWhereEachRealizationStands) {
    const fs::path d = test::fresh_dir("bedwave_status");
    const fs::path scene = fs::path(BEDWAVE_SOURCE_DIR) / "tests" / "data" / "sweep_ensemble.toml";
    const std::string cmd = std::string(BEDWAVE_BINARY) + " -q run '" + scene.string() + "' -o '" +
                            (d / "run").string() +
                            "' --jobs 1 --set dem.checkpoint_interval=4 > /dev/null 2>&1";
    const int rc = std::system(cmd.c_str());
    ASSERT_TRUE(WIFEXITED(rc) && WEXITSTATUS(rc) == 0);
    const auto runs = app::find_run_status(d.string());
    // The run itself (summary.json) and its two realizations (checkpoints).
    ASSERT_EQ(runs.size(), 3u);
    EXPECT_EQ(runs[0].dir, (d / "run").string());
    EXPECT_EQ(runs[0].status, "complete");
    for (std::size_t r = 1; r < 3; ++r) {
        SCOPED_TRACE(runs[r].dir);
        EXPECT_EQ(fs::path(runs[r].dir).filename(), "realization_" + std::to_string(r - 1));
        EXPECT_TRUE(runs[r].has_checkpoint);
        EXPECT_TRUE(runs[r].error.empty()) << runs[r].error;
        // The scene spins up 8 and averages 8 time units: the checkpoints of t = 12 (or later)
        // are in the averaging phase, which began at t = 8 (to a step).
        EXPECT_EQ(runs[r].phase, "averaging");
        EXPECT_GE(runs[r].t, 12.0 - 1e-6);
        EXPECT_LE(runs[r].t, 16.0 + 1e-6);
        EXPECT_NEAR(runs[r].t_average_start, 8.0, 0.01);
        EXPECT_GT(runs[r].snapshots, 0);
        EXPECT_EQ(runs[r].particles, 81);
        // The parent's scene.toml: t_spinup + t_average of tests/data/sweep_ensemble.toml.
        EXPECT_DOUBLE_EQ(runs[r].t_end_max, 16.0);
        EXPECT_GE(runs[r].checkpoint_age_s, 0.0);
        EXPECT_LT(runs[r].checkpoint_age_s, 3600.0);
        // The run is complete: the realization ended at t = 16 (its last averaging window),
        // whatever its last checkpoint says.
        EXPECT_NEAR(runs[r].finished_t, 16.0, 0.01);
    }
    EXPECT_LT(runs[0].finished_t, 0.0);  // not a realization
    // Through the command line: exit 0; an empty directory is exit 2.
    const std::string ok = std::string(BEDWAVE_BINARY) + " status '" + d.string() + "' > /dev/null";
    const int s1 = std::system(ok.c_str());
    EXPECT_TRUE(WIFEXITED(s1) && WEXITSTATUS(s1) == 0);
    fs::create_directories(d / "empty");
    EXPECT_THROW(app::status_command((d / "empty").string()), InputError);
    const std::string bad =
        std::string(BEDWAVE_BINARY) + " status '" + (d / "empty").string() + "' > /dev/null 2>&1";
    const int s2 = std::system(bad.c_str());
    EXPECT_TRUE(WIFEXITED(s2) && WEXITSTATUS(s2) == 2);
    fs::remove_all(d);
}
