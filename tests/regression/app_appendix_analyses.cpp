// The stress analyses of the compare stage (compare/stress_analyses.hpp) on a real, short DEM
// run through the command line: a sheared (Lees-Edwards du_x/dy = 0.2) cohesive (Bo = 2) bed
// in a 6 x 6 x 6 box, 10 + 10 time units (about 3 s on one core with the report). Every
// analysis applies there; each of its numbers comes out with a finite, positive standard error
// from the dem stage's bootstrap replicas, the per-point arrays and their sems are in
// results.h5, the report has a section for each, and the sheared bed resists the shear
// (mu_shear > 0, the sign convention of SPEC 2.5 on real data). A compare-only rerun on that
// results.h5 takes the shear rate and Bond number from the DEM's stored scene, not from the
// scene that runs the comparison.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>
#include <string>

#include "core/h5.hpp"
#include "core/json.hpp"

namespace fs = std::filesystem;
namespace json = bedwave::json;

namespace {

const char* const kScene = R"([scene]
name = "appendix-short"
stages = ["dem", "compare", "report"]
[particles]
restitution = 0.9
friction = 0.1
stiffness = 2e5
bond_number = 2.0
[gas]
stokes = 55.0
[box]
size = [6.0, 6.0, 6.0]
phi_avg = 0.44
shear_rate = 0.2
[dem]
dt_factor = 0.04
initial_state = "wave"
t_spinup = 10.0
t_average = 10.0
snapshot_interval = 0.5
seed = 1
threads = 1
[compare]
g0_models = ["carnahan-starling", "lun-savage"]
)";

fs::path run_dir() {
    return fs::path(::testing::TempDir()) / "bedwave_appendix_analyses";
}

json::Value summary() {
    return json::parse_file((run_dir() / "out" / "summary.json").string());
}

// A {value, sem} with a finite value and a finite, positive sem.
void expect_with_error(const json::Value& s, const std::string& path) {
    const json::Value* v = json::find_path(s, path);
    ASSERT_NE(v, nullptr) << path;
    ASSERT_TRUE(v->is_object()) << path;
    const double x = json::number_at(*v, "value"), e = json::number_at(*v, "sem");
    EXPECT_TRUE(std::isfinite(x)) << path;
    EXPECT_TRUE(std::isfinite(e)) << path;
    EXPECT_GT(e, 0.0) << path;
}

void every_number_has_a_standard_error() {
    const json::Value s = summary();
    const std::string B = "compare.burnett.", N = "compare.normal_stresses.",
                      T = "compare.tensile.";
    ASSERT_TRUE(json::at_path(s, B + "applies").get<bool>());
    EXPECT_EQ(json::at_path(s, B + "C").get<double>(), 1.0);
    for (const char* k :
         {"max_abs_estimate", "max_abs_measured", "ratio_of_maxima", "log10_ratio_of_maxima",
          "median_ratio.compaction", "median_ratio.dilation", "normalised_difference.compaction",
          "normalised_difference.dilation", "normalised_difference.all"})
        expect_with_error(s, B + k);
    ASSERT_TRUE(json::at_path(s, N + "applies").get<bool>());
    for (const char* q : {"zz_minus_xx", "xx_minus_yy", "xx_yy_over_zz_xx"})
        for (const char* b : {"compaction", "dilation", "all"})
            expect_with_error(s, N + q + "." + b);
    ASSERT_TRUE(json::at_path(s, N + "shear.applies").get<bool>());
    EXPECT_EQ(json::at_path(s, N + "shear.shear_rate").get<double>(), 0.2);
    expect_with_error(s, N + "shear.mean_mu_shear");
    for (const char* k :
         {"max_abs_estimate", "max_abs_measured", "ratio_of_maxima", "log10_ratio_of_maxima",
          "median_ratio.compaction", "median_ratio.dilation"})
        expect_with_error(s, N + "shear.burnett_xx_yy." + k);
    for (const char* m : {"carnahan-starling", "lun-savage"}) {
        const std::string k = N + "shear.ktgm." + m + ".";
        for (const char* q : {"mean_mu_s", "ratio_of_means", "median_ratio"})
            expect_with_error(s, k + q);
        EXPECT_GT(json::at_path(s, k + "points").get<std::int64_t>(), 0) << m;
    }
    ASSERT_TRUE(json::at_path(s, T + "applies").get<bool>());
    EXPECT_EQ(json::at_path(s, T + "bond_number").get<double>(), 2.0);
    EXPECT_NEAR(json::at_path(s, T + "force_at_contact").get<double>(), std::numbers::pi / 3.0,
                1e-15);
    for (const char* k : {"min_pressure", "phi_at_min", "rumpf", "phi_plateau", "rumpf_at_plateau"})
        expect_with_error(s, T + k);
    // "tensile" is the sign of the minimum; without tension there is no strength to compare.
    const bool tensile = json::at_path(s, T + "tensile").get<bool>();
    EXPECT_EQ(tensile, json::at_path(s, T + "min_pressure.value").get<double>() < 0.0);
    if (tensile) {
        expect_with_error(s, T + "measured");
    } else {
        EXPECT_FALSE(json::find_path(s, T + "measured"));
        EXPECT_FALSE(json::find_path(s, T + "ratio"));
        EXPECT_NE(json::at_path(s, T + "note").get<std::string>().find("not tensile"),
                  std::string::npos);
    }
    // The compare stage's own keys are still there, with their sem tree.
    EXPECT_TRUE(json::find_path(s, "compare.sem.branches.compaction.median_mu_s_over_sqrtT"));
}

// Compression-positive stress: a bed sheared at du_x/dy > 0 has sigma_xy < 0 and so a positive
// shear viscosity, resolved in this run (0.16 +- 0.02 measured).
void sheared_bed_resists_the_shear() {
    const json::Value s = summary();
    const json::Value& mu = json::at_path(s, "compare.normal_stresses.shear.mean_mu_shear");
    EXPECT_GT(json::number_at(mu, "value"), 3.0 * json::number_at(mu, "sem"));
}

void profiles_and_their_errors_in_results() {
    const bedwave::H5In h5((run_dir() / "out" / "results.h5").string());
    const std::size_t n = h5.read("/dem/profiles/z").size();
    for (const char* p :
         {"/compare/burnett/z", "/compare/burnett/estimate", "/compare/burnett/measured",
          "/compare/burnett/estimate_sem", "/compare/burnett/measured_sem",
          "/compare/burnett/ratio_sem", "/compare/normal_stresses/zz_minus_xx_sem",
          "/compare/normal_stresses/xx_minus_yy_sem", "/compare/normal_stresses/shear/mu_shear_sem",
          "/compare/normal_stresses/shear/ktgm/lun-savage/ratio_sem",
          "/compare/normal_stresses/shear/burnett_xx_yy",
          "/compare/normal_stresses/shear/burnett_xx_yy_ratio_sem", "/compare/tensile/rumpf",
          "/compare/tensile/rumpf_sem"}) {
        ASSERT_TRUE(h5.exists(p)) << p;
        EXPECT_EQ(h5.read(p).size(), n) << p;
    }
    const auto sem = h5.read("/compare/burnett/measured_sem");
    std::size_t positive = 0;
    for (double x : sem) positive += std::isfinite(x) && x > 0.0 ? 1 : 0;
    EXPECT_EQ(positive, n);
    for (const char* g : {"/compare/burnett", "/compare/normal_stresses",
                          "/compare/normal_stresses/shear", "/compare/tensile"})
        EXPECT_EQ(h5.read_attribute_int(g, "applies"), 1) << g;
    EXPECT_EQ(h5.read_attribute_double("/compare/normal_stresses/shear", "shear_rate"), 0.2);
}

void report_has_a_section_for_each() {
    std::ifstream in(run_dir() / "out" / "report.md");
    const std::string md((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    for (const char* h :
         {"## Normal-stress difference against the Burnett estimate",
          "## Normal-stress differences", "## Tensile strength of the cohesive bed"})
        EXPECT_NE(md.find(h), std::string::npos) << h;
    EXPECT_NE(md.find("A sheared bed keeps sigma_zz - sigma_xx much larger"), std::string::npos);
    EXPECT_NE(md.find("sigma_zz - sigma_xx is not a Burnett-order effect"), std::string::npos);
    EXPECT_NE(md.find("Is sigma_xx - sigma_yy a Burnett-order effect of the shear?"),
              std::string::npos);
    if (std::system("command -v gnuplot > /dev/null 2>&1") == 0) {
        for (const char* f : {"burnett_estimate", "normal_stress_differences", "shear_viscosity",
                              "tensile_pressure"})
            EXPECT_TRUE(fs::exists(run_dir() / "out" / "figures" / (std::string(f) + ".svg"))) << f;
    }
}

// compare.input: the shear rate and Bo are the DEM run's (stored in its results.h5), whatever
// the comparing scene says.
void compare_input_uses_the_dem_scene() {
    const fs::path d = run_dir();
    fs::remove_all(d / "again");
    const std::string cmd = std::string(BEDWAVE_BINARY) + " --quiet run " +
                            (d / "scene.toml").string() + " --out " + (d / "again").string() +
                            " --set 'scene.stages=[\"compare\"]' --set compare.input=" +
                            (d / "out" / "results.h5").string() +
                            " --set box.shear_rate=0 --set particles.bond_number=0 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    const json::Value s = json::parse_file((d / "again" / "summary.json").string());
    EXPECT_TRUE(json::at_path(s, "compare.normal_stresses.shear.applies").get<bool>());
    EXPECT_TRUE(json::at_path(s, "compare.tensile.applies").get<bool>());
    // The same analysis of the same file: the same numbers.
    EXPECT_EQ(json::at_path(s, "compare.normal_stresses.shear.mean_mu_shear"),
              json::at_path(summary(), "compare.normal_stresses.shear.mean_mu_shear"));
}

}  // namespace

// One run for every check (ctest runs each TEST of a file as its own process).
TEST(AppendixAnalyses, ShortShearedCohesiveRun) {
    const fs::path d = run_dir();
    fs::remove_all(d);
    fs::create_directories(d);
    std::ofstream(d / "scene.toml") << kScene;
    const std::string cmd = std::string(BEDWAVE_BINARY) + " --quiet run " +
                            (d / "scene.toml").string() + " --out " + (d / "out").string() +
                            " 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    {
        SCOPED_TRACE("summary.json");
        every_number_has_a_standard_error();
        sheared_bed_resists_the_shear();
    }
    {
        SCOPED_TRACE("results.h5");
        profiles_and_their_errors_in_results();
    }
    {
        SCOPED_TRACE("report.md");
        report_has_a_section_for_each();
    }
    {
        SCOPED_TRACE("compare.input");
        compare_input_uses_the_dem_scene();
    }
}
