// The command line's conventions (issue 12), each as a new user meets it: -q after the
// subcommand, --out naming a file, a box too large for the machine refused before allocation,
// `bedwave units` without the cohesion inputs, numbers printed in their shortest round-trip
// form, and a backend switch that works on its own.
#include <gtest/gtest.h>

#include "tests/unit/app_cli_test_util.hpp"

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/errors.hpp"
#include "core/scene.hpp"
#include "tests/unit/test_files.hpp"

namespace {

namespace fs = std::filesystem;

using Out = test::CliOut;
inline Out run(const std::string& args) {
    return test::run_bedwave(args);
}

bool has(const std::string& text, const std::string& what) {
    return text.find(what) != std::string::npos;
}

// A scene that stops at validation: the closures only (no stage does real work).
const char* kTinyTfm = R"([scene]
name = "tiny"
stages = ["stability"]
[box]
size = [10.0, 10.0, 6.0]
phi_avg = 0.44
[stability]
points = 8
)";

}  // namespace

TEST(CliConventions, QuietIsAcceptedAfterTheSubcommand) {
    const fs::path d = test::fresh_dir("quiet");
    std::ofstream(d / "s.toml") << kTinyTfm;
    for (const char* form : {"-q run", "run -q", "run --quiet"}) {
        const std::string f = form;
        const std::string args = f.substr(0, 2) == "-q" ? "-q run " + (d / "s.toml").string()
                                                        : f + " " + (d / "s.toml").string();
        const Out o = run(args + " --out " + (d / "out").string());
        EXPECT_EQ(o.code, 0) << form << ": " << o.text;
        EXPECT_FALSE(has(o.text, "was not expected")) << form << ": " << o.text;
    }
    EXPECT_EQ(run("closures --phi 0.3 --temperature 1 --restitution 0.9 -q").code, 0);
}

TEST(CliConventions, OutNamingAFileIsBadInput) {
    const fs::path d = test::fresh_dir("outfile");
    std::ofstream(d / "s.toml") << kTinyTfm;
    std::ofstream(d / "afile") << "x";
    const Out o = run("run " + (d / "s.toml").string() + " --out " + (d / "afile").string());
    EXPECT_EQ(o.code, 2) << o.text;
    EXPECT_TRUE(has(o.text, "--out")) << o.text;
    EXPECT_FALSE(has(o.text, "filesystem error")) << o.text;
}

TEST(CliConventions, BoxTooLargeForTheMachineIsRefusedUpFront) {
    // 1e4^3 at phi 0.44 is 8.4e11 particles: refused at scene validation, naming the key, the
    // particle count and the memory, with exit 2 (it used to die in std::bad_alloc, exit 1).
    const std::string scene = R"([scene]
name = "huge"
stages = ["dem"]
[box]
size = [1e4, 1e4, 1e4]
phi_avg = 0.44
)";
    try {
        (void)bedwave::parse_scene_string(scene, {}, "huge.toml");
        FAIL() << "a 1e4^3 box was accepted";
    } catch (const bedwave::InputError& e) {
        EXPECT_EQ(e.key(), "box.size") << e.what();
        EXPECT_TRUE(has(e.what(), "840")) << e.what();  // N = 840 336 ... particles
        EXPECT_TRUE(has(e.what(), "GiB")) << e.what();
    }
    const fs::path d = test::fresh_dir("huge");
    std::ofstream(d / "s.toml") << scene;
    const Out o = run("run " + (d / "s.toml").string() + " --out " + (d / "out").string());
    EXPECT_EQ(o.code, 2) << o.text;
    EXPECT_TRUE(has(o.text, "box.size")) << o.text;
    EXPECT_FALSE(fs::exists(d / "out" / "results.h5"));
    // The same box without a DEM stage allocates no particles: accepted.
    EXPECT_NO_THROW(
        (void)bedwave::parse_scene_string(scene, {{"scene.stages", "[\"stability\"]"}}, "h"));
}

TEST(CliConventions, UnitsWithoutCohesionInputs) {
    const Out o = run("units --d-p 1e-4 --rho-s 1500 --mu-g 1.8e-5 --k-n 1000");
    EXPECT_EQ(o.code, 0) << o.text;
    EXPECT_TRUE(has(o.text, "gas.stokes")) << o.text;
    EXPECT_FALSE(has(o.text, "particles.bond_number")) << o.text;
    const Out coh = run("units --d-p 1e-4 --rho-s 1500 --mu-g 1.8e-5 --k-n 1000 --hamaker 1e-20");
    EXPECT_EQ(coh.code, 2) << coh.text;  // A without delta*
    EXPECT_TRUE(has(coh.text, "delta_star")) << coh.text;
}

TEST(CliConventions, NumbersPrintInTheirShortestRoundTripForm) {
    // p_s = phi T (1 + 2 (1+e) phi g0) at phi = 0.02, T = 1... pick a state whose pressure is a
    // short decimal in double arithmetic is fragile; instead check that no 17-digit tail of a
    // short input shows: the inputs are echoed back.
    const Out o = run("closures --phi 0.3 --temperature 0.2 --restitution 0.9");
    ASSERT_EQ(o.code, 0) << o.text;
    EXPECT_TRUE(has(o.text, "phi = 0.3\n")) << o.text;
    EXPECT_TRUE(has(o.text, "temperature = 0.2\n")) << o.text;
    EXPECT_FALSE(has(o.text, "0000000")) << o.text;
    EXPECT_FALSE(has(o.text, "9999999")) << o.text;
    const Out bad = run("closures --phi 0.3 --temperature 0.2 --restitution 1.2");
    EXPECT_EQ(bad.code, 2) << bad.text;
    EXPECT_TRUE(has(bad.text, "1.2")) << bad.text;
    EXPECT_FALSE(has(bad.text, "1.19999")) << bad.text;
    EXPECT_FALSE(has(bad.text, "1.200000")) << bad.text;
}

TEST(CliConventions, ABackendSwitchAloneIsAccepted) {
    // dem.checkpoint_interval defaults to 100 with either backend (the LAMMPS backend writes
    // checkpoints too, issue 17): setting only dem.backend changes no other default.
    const std::string scene = R"([scene]
name = "lmp"
stages = ["dem"]
[box]
size = [6.0, 6.0, 6.0]
phi_avg = 0.3
[dem]
backend = "lammps"
)";
    const bedwave::Scene s = bedwave::parse_scene_string(scene, {}, "lmp.toml");
    EXPECT_EQ(s.dem.checkpoint_interval, 100.0);
    const bedwave::Scene n =
        bedwave::parse_scene_string(scene, {{"dem.backend", "\"native\""}}, "lmp.toml");
    EXPECT_EQ(n.dem.checkpoint_interval, 100.0);
    const bedwave::Scene set =
        bedwave::parse_scene_string(scene, {{"dem.checkpoint_interval", "50.0"}}, "lmp.toml");
    EXPECT_EQ(set.dem.checkpoint_interval, 50.0);  // an explicit value is kept
}
