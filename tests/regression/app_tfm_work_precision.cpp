// The tfm stage reports its discretisation and time-integration errors with their cost (issue
// 13 item 6).
//  - Grids: a scene whose bed grows into a wave (isothermal, phi 0.44, L 5, as
//    ContinuumRunTfm.Unstable...) run through `bedwave run` with 64 cells to t = 200
//    (developed) writes /tfm/work_precision and summary tfm.work_precision for 64, 32 and 16
//    cells, and the report draws the work-precision figure.
//  - Tolerances: the same run (default: the scene's own integrator, IDA) at rtol x 10, 1, 1/10
//    against IDA at rtol/100 (/tfm/work_precision_tolerance, tfm.work_precision.tolerance);
//    and a cheaper scene (T = 0.01, L 18, t = 300, 64 cells) with all three integrators.
// About 30 s together on the shared 2-core machine (measured 2026-12-17: 14 s + 15 s).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "tests/unit/app_cli_test_util.hpp"

#include "core/h5.hpp"
#include "core/json.hpp"
#include "tests/unit/test_files.hpp"

namespace fs = std::filesystem;
namespace json = bedwave::json;

namespace {

// The tolerance study of one integrator: every array has one entry per tolerance (the scene's
// rtol and atol x 10, 1, 1/10), and no point is the reference itself (error zero by
// construction) or an error where the run failed. Returns the L1 errors.
std::vector<double> check_tolerance_curve(const json::Value& tol, const std::string& label,
                                          double rtol) {
    const json::Value& c = tol.at("integrators").at(label);
    for (const char* k : {"rtol", "atol", "wall_s", "steps", "l1_error", "speed_error",
                          "amplitude_error", "failure"})
        EXPECT_EQ(c.at(k).size(), 3u) << label << " " << k;
    const double f[] = {10.0, 1.0, 0.1};
    std::vector<double> l1;
    for (std::size_t i = 0; i < 3; ++i) {
        EXPECT_NEAR(c.at("rtol")[i].get<double>(), f[i] * rtol, 1e-12 * rtol) << label;
        EXPECT_EQ(c.at("failure")[i].get<std::string>(), "") << label << " rtol " << f[i] * rtol;
        EXPECT_GT(c.at("wall_s")[i].get<double>(), 0.0) << label;
        EXPECT_GT(c.at("steps")[i].get<long long>(), 0) << label;
        EXPECT_NE(c.at("rtol")[i].get<double>(), tol.at("reference").at("rtol").get<double>());
        for (const char* k : {"l1_error", "speed_error", "amplitude_error"})
            EXPECT_TRUE(c.at(k)[i].is_number()) << label << " " << k << "[" << i << "]";
        l1.push_back(c.at("l1_error")[i].is_number() ? c.at("l1_error")[i].get<double>() : 0.0);
        EXPECT_GT(l1.back(), 0.0) << label << ": a zero error is the reference against itself";
    }
    // Tighter tolerances take more steps.
    EXPECT_LT(c.at("steps")[0].get<long long>(), c.at("steps")[2].get<long long>()) << label;
    return l1;
}

}  // namespace

TEST(TfmWorkPrecision, StageWritesErrorAgainstRunTimeAndTheReportDrawsIt) {
    const fs::path dir = test::fresh_dir("bedwave_tfm_wp");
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
    const auto s = json::parse_file((dir / "out" / "summary.json").string());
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
    // Only the grid study's integrator below /tfm/work_precision: the tolerance study is a
    // sibling group, not a member another reader would take for an integrator.
    EXPECT_EQ(h5.list("/tfm/work_precision"), std::vector<std::string>{"ida"});

    // The tolerance study, by default the scene's own integrator. Its rtol = 1e-6 point is the
    // stage's run itself (same steps), the reference IDA at 1e-8. Measured 2026-12-17: L1
    // 1.0e-3, 5.1e-5, 3.9e-6 at rtol 1e-5, 1e-6, 1e-7 (20x per decade); 10x per decade is
    // asserted.
    const auto& tol = wp.at("tolerance");
    EXPECT_EQ(tol.at("integrators").size(), 1u);
    EXPECT_EQ(tol.at("cells").get<int>(), 64);
    EXPECT_EQ(tol.at("reference").at("integrator").get<std::string>(), "ida");
    EXPECT_DOUBLE_EQ(tol.at("reference").at("rtol").get<double>(), 1e-8);
    EXPECT_DOUBLE_EQ(tol.at("reference").at("atol").get<double>(), 1e-11);
    EXPECT_EQ(tol.at("reference").at("failure").get<std::string>(), "");
    const auto l1 = check_tolerance_curve(tol, "ida", 1e-6);
    EXPECT_EQ(tol.at("integrators").at("ida").at("steps")[1].get<long long>(),
              s.at("tfm").at("solver").at("steps").get<long long>());
    EXPECT_LT(l1[1], l1[0] / 10.0);
    EXPECT_LT(l1[2], l1[1] / 10.0);
    const std::string g = "/tfm/work_precision_tolerance";
    EXPECT_EQ(h5.list(g), std::vector<std::string>{"ida"});
    EXPECT_EQ(h5.read(g + "/ida/l1_error").size(), 3u);
    EXPECT_DOUBLE_EQ(h5.read(g + "/ida/l1_error").at(2), l1[2]);
    EXPECT_EQ(h5.read_attribute_string(g, "reference_integrator"), "ida");
    EXPECT_TRUE(fs::exists(dir / "out" / "figures" / "tfm_work_precision_tolerance.svg") ||
                fs::exists(dir / "out" / "figures" / "tfm_work_precision_tolerance.gp"));
}

// Every integrator on a cheaper wave (still growing at t = 300, amplitude 0.11), against IDA at
// rtol/100. Measured 2026-12-17 (L1 at rtol 1e-5, 1e-6, 1e-7; wall 0.1-3.4 s a run): ida 6.0e-5,
// 2.1e-5, 1.5e-6; petsc-bdf 1.2e-3, 2.6e-4, 2.0e-4; petsc-arkimex 7.0e-4, 8.3e-5, 8.3e-6. Each
// falls as the tolerance tightens; asserted: monotone, and the tightest at least 4x below the
// loosest. (The amplitude error of petsc-bdf is not monotone: 2.9e-5, 3.9e-4, 6.3e-5.)
TEST(TfmWorkPrecision, ToleranceStudyOverEveryIntegrator) {
    const fs::path dir = test::fresh_dir("bedwave_tfm_wp_tol");
    std::ofstream(dir / "s.toml") << R"([scene]
name = "tfm-wp-tol"
stages = ["tfm"]
[box]
size = [10.0, 10.0, 18.0]
phi_avg = 0.44
[tfm]
model = "isothermal"
g0 = "carnahan-starling"
temperature = 0.01
cells = 64
t_end = 300.0
output_interval = 1.0
perturbation = 1e-2
work_precision_integrators = ["ida", "petsc-bdf", "petsc-arkimex"]
)";
    const auto r = test::run_bedwave("-q run " + (dir / "s.toml").string() + " --out " +
                                     (dir / "out").string());
    ASSERT_EQ(r.code, 0) << r.text;
    const auto s = json::parse_file((dir / "out" / "summary.json").string());
    ASSERT_TRUE(s.at("tfm").at("wave").at("present").get<bool>());
    const auto& tol = s.at("tfm").at("work_precision").at("tolerance");
    ASSERT_EQ(tol.at("integrators").size(), 3u);
    for (const char* label : {"ida", "petsc-bdf", "petsc-arkimex"}) {
        const auto l1 = check_tolerance_curve(tol, label, 1e-6);
        EXPECT_LT(l1[1], l1[0]) << label;
        EXPECT_LT(l1[2], l1[1]) << label;
        EXPECT_LT(l1[2], l1[0] / 4.0) << label;
    }
    bedwave::H5In h5((dir / "out" / "results.h5").string());
    EXPECT_EQ(h5.list("/tfm/work_precision_tolerance").size(), 3u);
}

// A label that is no integrator is bad input: exit 2, naming the key and the allowed labels.
TEST(TfmWorkPrecision, UnknownIntegratorIsBadInput) {
    const fs::path dir = test::fresh_dir("bedwave_tfm_wp_bad");
    std::ofstream(dir / "s.toml") << "[scene]\nname = \"bad\"\nstages = [\"tfm\"]\n";
    const auto r = test::run_bedwave("-q run " + (dir / "s.toml").string() + " --out " +
                                     (dir / "out").string() +
                                     " --set 'tfm.work_precision_integrators=[\"ida\", \"rk4\"]'");
    EXPECT_EQ(r.code, 2) << r.text;
    EXPECT_NE(r.text.find("tfm.work_precision_integrators"), std::string::npos) << r.text;
    EXPECT_NE(r.text.find("rk4"), std::string::npos) << r.text;
    EXPECT_NE(r.text.find("petsc-bdf"), std::string::npos) << r.text;
    EXPECT_FALSE(fs::exists(dir / "out" / "summary.json"));
}
