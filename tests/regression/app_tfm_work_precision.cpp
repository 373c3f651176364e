// The tfm stage reports its discretisation error with its cost (issue 13 item 6): a scene whose
// bed grows into a wave (isothermal, phi 0.44, L 5, as ContinuumRunTfm.Unstable...) run through
// `bedwave run` with 64 cells to t = 200 (developed) writes /tfm/work_precision and summary tfm.work_precision for 64,
// 32 and 16 cells, and the report draws the work-precision figure.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/h5.hpp"
#include "core/json.hpp"

namespace fs = std::filesystem;

TEST(TfmWorkPrecision, StageWritesErrorAgainstRunTimeAndTheReportDrawsIt) {
    const fs::path dir = fs::path(::testing::TempDir()) / "bedwave_tfm_wp";
    fs::remove_all(dir);
    fs::create_directories(dir);
    std::ofstream(dir / "s.toml") << R"([scene]
name = "tfm-wp"
stages = ["tfm", "report"]
[box]
size = [10.0, 10.0, 5.0]
phi_avg = 0.44
[gas]
stokes = 55.0
[tfm]
model = "isothermal"
temperature = 1e-3
g0 = "lun-savage"
cells = 64
rtol = 1e-6
atol = 1e-9
t_end = 200.0
output_interval = 1.0
perturbation = 1e-3
)";
    const std::string cmd = std::string(BEDWAVE_BINARY) + " -q run " + (dir / "s.toml").string() +
                            " --out " + (dir / "out").string() + " 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    const auto s = bedwave::json::parse_file((dir / "out" / "summary.json").string());
    ASSERT_TRUE(s.at("tfm").at("wave").at("present").get<bool>());
    const auto& wp = s.at("tfm").at("work_precision");
    ASSERT_EQ(wp.at("cells").size(), 3u);
    EXPECT_EQ(wp.at("cells")[0].get<int>(), 64);
    EXPECT_EQ(wp.at("cells")[2].get<int>(), 16);
    for (const auto& w : wp.at("wall_s")) EXPECT_GT(w.get<double>(), 0.0);
    // Either a Richardson estimate with an order above 0.3, smaller than the difference to the
    // next grid, or a note saying why there is none.
    if (wp.at("phi_l1_error").is_number()) {
        EXPECT_GT(wp.at("observed_order").get<double>(), 0.3);
        EXPECT_LT(wp.at("phi_l1_error").get<double>(), wp.at("l1_differences")[0].get<double>());
    } else {
        EXPECT_TRUE(wp.contains("note"));
    }
    // The coarser grids' errors against the finest are numbers. (On this scene, T = 1e-3 with
    // sharp fronts, 64 cells differ from 32 by 0.12 in L1 and 32 from 16 by only 0.013: none
    // of these grids resolves the fronts, the order comes out negative, and the stage says so
    // instead of extrapolating: measured 2026-12-17.)
    EXPECT_TRUE(wp.at("l1_error")[1].is_number());
    EXPECT_TRUE(wp.at("l1_error")[2].is_number());
    EXPECT_EQ(wp.at("l1_differences")[0].get<double>(), wp.at("l1_error")[1].get<double>());
    bedwave::H5In h5((dir / "out" / "results.h5").string());
    EXPECT_TRUE(h5.is_group("/tfm/work_precision/ida"));
    EXPECT_TRUE(fs::exists(dir / "out" / "figures" / "tfm_work_precision.svg") ||
                fs::exists(dir / "out" / "figures" / "tfm_work_precision.gp"));
}
