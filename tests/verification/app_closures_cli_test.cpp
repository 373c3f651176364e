// `bedwave closures --json` against an independent implementation of SPEC section 3 written
// here from the formulas (not from closures/), to 1e-12 relative; and the command's exit codes.
#include <gtest/gtest.h>

#include "tests/unit/app_cli_test_util.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <string>

#include "core/json.hpp"

namespace {

constexpr double kPi = 3.14159265358979323846;

using Out = test::CliOut;
inline Out run(const std::string& args) {
    return test::run_bedwave(args);
}

// Independent formulas.
double g0_ref(const std::string& m, double phi, double pm) {
    if (m == "carnahan-starling") return (2 - phi) / (2 * std::pow(1 - phi, 3));
    if (m == "bagnold") return 1 / (1 - std::cbrt(phi / pm));
    if (m == "lun-savage") return std::pow(1 - phi / pm, -2.5 * pm);
    if (m == "ma-ahmadi") {
        return (1 + 2.5 * phi + 4.5904 * phi * phi + 4.515439 * phi * phi * phi) /
               std::pow(1 - std::pow(phi / pm, 3), 0.678021);
    }
    // torquato
    if (phi < 0.49) return g0_ref("carnahan-starling", phi, pm);
    return g0_ref("carnahan-starling", 0.49, pm) * (pm - 0.49) / (pm - phi);
}

void expect_rel(double got, double want, const char* what) {
    EXPECT_NEAR(got, want, 1e-12 * std::abs(want)) << what;
}

}  // namespace

TEST(ClosuresCli, AgreesWithIndependentFormulas) {
    struct Case {
        const char* g0;
        double phi, T, e, pm;
    };
    const Case cases[] = {
        {"carnahan-starling", 0.05, 0.3, 0.9, 0.63}, {"carnahan-starling", 0.45, 1e-3, 0.7, 0.63},
        {"bagnold", 0.3, 0.01, 0.9, 0.63},           {"bagnold", 0.6, 2.0, 1.0, 0.63},
        {"lun-savage", 0.52, 0.05, 0.9, 0.63},       {"ma-ahmadi", 0.4, 0.02, 0.8, 0.64356},
        {"torquato", 0.3, 0.1, 0.9, 0.63},           {"torquato", 0.58, 0.1, 0.9, 0.63}};
    for (const auto& c : cases) {
        char args[256];
        std::snprintf(args, sizeof args,
                      "closures --phi %.17g --temperature %.17g --restitution %.17g --g0 %s "
                      "--phi-max %.17g --stokes 55 --json",
                      c.phi, c.T, c.e, c.g0, c.pm);
        const Out o = run(args);
        ASSERT_EQ(o.code, 0) << o.text;
        const auto v = bedwave::json::parse(o.text);
        const double phi = c.phi, T = c.T, e = c.e;
        const double g = g0_ref(c.g0, phi, c.pm);
        expect_rel(v.at("g0").get<double>(), g, "g0");
        expect_rel(v.at("pressure").get<double>(), phi * T * (1 + 2 * (1 + e) * phi * g), "p_s");
        const double mus = 5 * std::sqrt(kPi) / (48 * (1 + e) * g) * std::sqrt(T) *
                               std::pow(1 + 0.8 * (1 + e) * phi * g, 2) +
                           0.8 * phi * phi * g * (1 + e) * std::sqrt(T / kPi);
        expect_rel(v.at("shear_viscosity").get<double>(), mus, "mu_s");
        expect_rel(v.at("bulk_viscosity").get<double>(),
                   4.0 / 3 * phi * phi * g * (1 + e) * std::sqrt(T / kPi), "mu_b");
        const double kappa = 150 * std::sqrt(kPi * T) / (384 * (1 + e) * g) *
                                 std::pow(1 + 1.2 * phi * g * (1 + e), 2) +
                             2 * phi * phi * (1 + e) * g * std::sqrt(T / kPi);
        expect_rel(v.at("conductivity").get<double>(), kappa, "kappa");
        const double gam = 12 * (1 - e * e) * g * phi * phi * std::pow(T, 1.5) / std::sqrt(kPi);
        if (e == 1.0) {
            EXPECT_EQ(v.at("dissipation").get<double>(), 0.0);
        } else {
            expect_rel(v.at("dissipation").get<double>(), gam, "Gamma");
        }
        expect_rel(v.at("drag_beta").get<double>(), 18 * phi * std::pow(1 - phi, -2.65) / 55,
                   "beta");
    }
}

TEST(ClosuresCli, DivergingModelRefusesPhiMaxWithExitCode2) {
    const Out o = run("closures --phi 0.63 --temperature 1 --restitution 0.9 --g0 bagnold --json");
    EXPECT_EQ(o.code, 2) << o.text;
    EXPECT_NE(o.text.find("--phi"), std::string::npos) << o.text;
    EXPECT_NE(o.text.find("0.63"), std::string::npos) << o.text;
}

TEST(ClosuresCli, UnknownModelAndBadRestitution) {
    Out o = run("closures --phi 0.3 --temperature 1 --restitution 0.9 --g0 nonsense");
    EXPECT_EQ(o.code, 2);
    EXPECT_NE(o.text.find("--g0"), std::string::npos) << o.text;
    EXPECT_NE(o.text.find("carnahan-starling"), std::string::npos) << o.text;
    o = run("closures --phi 0.3 --temperature 1 --restitution 1.5");
    EXPECT_EQ(o.code, 2);
    EXPECT_NE(o.text.find("--restitution"), std::string::npos) << o.text;
    o = run("closures --phi 0.3 --restitution 0.9");  // missing --temperature
    EXPECT_EQ(o.code, 2);
}

TEST(Cli, VersionAndUsage) {
    Out o = run("--version");
    EXPECT_EQ(o.code, 0);
    EXPECT_NE(o.text.find("bedwave "), std::string::npos);
    o = run("");
    EXPECT_EQ(o.code, 2);  // a subcommand is required
    o = run("frobnicate");
    EXPECT_EQ(o.code, 2);
}

TEST(Cli, BadSceneExitsWithCode2AndNamesTheKey) {
    const std::string dir = ::testing::TempDir();
    const std::string path = dir + "/bad_scene.toml";
    FILE* f = std::fopen(path.c_str(), "w");
    ASSERT_TRUE(f);
    std::fputs("[particles]\nrestitution = 1.5\n", f);
    std::fclose(f);
    Out o = run("run " + path + " --out " + dir + "/bad_out");
    EXPECT_EQ(o.code, 2) << o.text;
    EXPECT_NE(o.text.find("particles.restitution"), std::string::npos) << o.text;
    o = run("run /no/such/scene.toml");
    EXPECT_EQ(o.code, 2) << o.text;
    o = run("run " + path + " --set particles.restitution=0.5 --set bogus");
    EXPECT_EQ(o.code, 2) << o.text;
    EXPECT_NE(o.text.find("--set"), std::string::npos) << o.text;
}

// `bedwave units`: the paper's own numbers (t_c = 8.2e-6 s at k_n* = 2e5 for d_p ~ 51 um) and
// the way back to SI.
TEST(UnitsCli, PaperCollisionTimeAndRoundTrip) {
    // k_n [N/m] that gives k_n* = 2e5 for d_p = 51 um, rho_s = 2500: k_n* rho_s g d_p^2.
    const double dp = 5.1e-5, rho = 2500, g = 9.81, kn = 2e5 * rho * g * dp * dp;
    char args[512];
    std::snprintf(args, sizeof args,
                  "units --d-p %.17g --rho-s %.17g --mu-g 1.8e-5 --k-n %.17g --hamaker 1e-20 "
                  "--delta-star 4e-10",
                  dp, rho, kn);
    Out o = run(args);
    ASSERT_EQ(o.code, 0) << o.text;
    auto v = bedwave::json::parse(o.text);
    EXPECT_NEAR(v.at("particles.stiffness").get<double>(), 2e5, 1e-7);
    EXPECT_NEAR(v.at("t_collision_s").get<double>(), 8.2e-6, 0.05e-6);  // paper: 8.2e-6 s
    EXPECT_NEAR(v.at("gas.stokes").get<double>(), rho * std::sqrt(g) * std::pow(dp, 1.5) / 1.8e-5,
                1e-9);
    std::snprintf(args, sizeof args,
                  "units --d-p %.17g --rho-s %.17g --to-dimensional --stiffness 2e5 --stokes 55 "
                  "--bond-number 2 --min-separation 8e-6",
                  dp, rho);
    o = run(args);
    ASSERT_EQ(o.code, 0) << o.text;
    v = bedwave::json::parse(o.text);
    EXPECT_NEAR(v.at("k_n").get<double>(), kn, 1e-12 * kn);
    EXPECT_NEAR(v.at("delta_star").get<double>(), 8e-6 * dp, 1e-22);
    o = run("units --d-p 5e-5 --rho-s 2500 --mu-g -1");
    EXPECT_EQ(o.code, 2) << o.text;
    EXPECT_NE(o.text.find("mu_g"), std::string::npos) << o.text;
}
