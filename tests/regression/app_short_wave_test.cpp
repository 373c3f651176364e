// A short DEM wave run through the command line (about a minute on one core), with the compare
// and report stages after it (their standard errors, issue 13): checks the
// output contract of SPEC section 6 (summary.json and results.h5 keys other tools rely on) and
// that a rising wave with one void forms, with speed and amplitude inside a tolerance band.
//
// The band: this scene (10 x 10 x 6, phi 0.44, St 55, 60 + 20 time units, dt_factor 0.04,
// i.e. 25 steps per contact) gave speed 0.445, amplitude 0.31 and plateau 0.58; the quickstart
// (dt_factor 0.02, 60 + 150) gave 0.41, 0.37, 0.61. At t = 30 the wave is still growing
// (amplitude 0.14), so the band is wide around the developed values: speed 0.2 ... 0.8,
// amplitude 0.2 ... 0.5, plateau > 0.54. A drifting bed, a missing wave, several voids or a sign
// error in the frame (speed < 0) all fall outside it. To regenerate the reference numbers, run the
// scene below with `bedwave run` and read summary.json.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "core/h5.hpp"
#include "core/json.hpp"

namespace fs = std::filesystem;

TEST(ShortWave, OneRisingVoidAndTheOutputContract) {
    const fs::path dir = fs::path(::testing::TempDir()) / "bedwave_short_wave";
    fs::remove_all(dir);
    fs::create_directories(dir);
    const fs::path scene = dir / "scene_in.toml";
    {
        std::ofstream o(scene);
        o << "[scene]\nname = \"short-wave\"\nstages = [\"dem\", \"compare\", \"report\"]\n"
             "[box]\nsize = [10.0, 10.0, 6.0]\nphi_avg = 0.44\n"
             "[dem]\ndt_factor = 0.04\nt_spinup = 60.0\nt_average = 20.0\n"
             "snapshot_interval = 0.5\nthreads = 1\nseed = 3\n";
    }
    const fs::path out = dir / "out";
    const std::string cmd = std::string(BEDWAVE_BINARY) + " --quiet run " + scene.string() +
                            " --out " + out.string() + " 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;

    const auto s = bedwave::json::parse_file((out / "summary.json").string());
    EXPECT_EQ(s.at("scene").get<std::string>(), "short-wave");
    EXPECT_TRUE(s.contains("version"));
    const auto& d = s.at("dem");
    for (const char* k :
         {"particles", "steps", "dt", "t_collision", "wall_s", "particle_steps_per_s",
          "superficial_velocity", "superficial_velocity_grid"}) {
        EXPECT_TRUE(d.contains(k)) << k;
    }
    EXPECT_EQ(d.at("particles").get<std::int64_t>(), 504);  // round(0.44 * 600 / (pi/6))
    // The gas every step unless the scene says otherwise (dem.coupling_steps).
    EXPECT_EQ(d.at("coupling_steps").get<std::int64_t>(), 1);
    EXPECT_EQ(d.at("gas_dt").get<double>(), d.at("dt").get<double>());
    for (const char* k : {"phi", "temperature", "pressure"}) {
        EXPECT_TRUE(d.at("box_average").contains(k)) << k;
    }
    // One realization: the consistency check has nothing to test, says so with NaNs (null) and
    // passes; sem_scaled is the sem.
    const auto& rc = d.at("realization_consistency");
    EXPECT_EQ(rc.at("realizations_tested").get<std::int64_t>(), 0);
    EXPECT_TRUE(rc.at("consistent").get<bool>());
    EXPECT_TRUE(rc.at("numbers").at("speed").at("p_value").is_null());
    for (const char* k : {"speed", "amplitude", "phi_plateau"})
        EXPECT_EQ(d.at("estimates").at(k).at("sem_scaled").get<double>(),
                  d.at("estimates").at(k).at("sem").get<double>())
            << k;
    const auto& w = d.at("wave");
    for (const char* k : {"present", "speed", "amplitude", "phi_plateau", "phi_min", "waves_in_box",
                          "wavelength", "mode_spectrum", "mode_changed"}) {
        EXPECT_TRUE(w.contains(k)) << k;
    }
    EXPECT_TRUE(w.at("present").get<bool>());
    EXPECT_EQ(w.at("waves_in_box").get<std::int64_t>(), 1);
    EXPECT_NEAR(w.at("wavelength").get<double>(), 6.0, 1e-9);
    const double speed = w.at("speed").get<double>();
    const double amp = w.at("amplitude").get<double>();
    EXPECT_GT(speed, 0.2);
    EXPECT_LT(speed, 0.8);
    EXPECT_GT(amp, 0.2);
    EXPECT_LT(amp, 0.5);
    EXPECT_GT(w.at("phi_plateau").get<double>(), 0.54);  // a dense plug
    EXPECT_GT(w.at("branches").at("compaction_points").get<std::int64_t>(), 0);
    EXPECT_GT(w.at("branches").at("dilation_points").get<std::int64_t>(), 0);
    // The discrete U_s balance keeps the bed from drifting: its time mean stays near the
    // homogeneous value (the wave changes it by tens of per cent, not by factors).
    const double us = d.at("superficial_velocity").get<double>();
    const double us0 = d.at("superficial_velocity_uniform").get<double>();
    EXPECT_GT(us, 0.3 * us0);
    EXPECT_LT(us, 3.0 * us0);

    bedwave::H5In h5((out / "results.h5").string());
    EXPECT_TRUE(h5.has_attribute("/", "scene"));
    for (const char* p :
         {"/dem/timeseries/t", "/dem/timeseries/temperature", "/dem/timeseries/kinetic_energy",
          "/dem/timeseries/superficial_velocity", "/dem/timeseries/phase"}) {
        EXPECT_TRUE(h5.exists(p)) << p;
    }
    const auto z = h5.read("/dem/profiles/z");
    for (const char* f : {"phi", "u_z", "T", "T_xx", "T_yy", "T_zz", "sigma_xx", "sigma_yy",
                          "sigma_zz", "pressure", "g_contact", "dudz"}) {
        const std::string p = std::string("/dem/profiles/") + f;
        ASSERT_TRUE(h5.exists(p)) << p;
        ASSERT_TRUE(h5.exists(p + "_std")) << p;
        EXPECT_EQ(h5.read(p).size(), z.size()) << p;
    }
    // Mass in the co-travelling profile: the mean of phi over one wavelength is phi_avg.
    const auto phi = h5.read("/dem/profiles/phi");
    double mean = 0;
    for (double x : phi) mean += x / static_cast<double>(phi.size());
    EXPECT_NEAR(mean, d.at("box_average").at("phi").get<double>(), 2e-3);
    EXPECT_TRUE(fs::exists(out / "scene.toml"));

    // Standard errors through compare and report (issue 13): compare.sem has the shape of
    // compare, with numbers where "compare" has them; /compare/<branch>/*_sem beside the
    // values; the report draws standard errors and the error-vs-wall-time figure.
    const auto& c = s.at("compare");
    ASSERT_TRUE(c.contains("sem"));
    EXPECT_GE(c.at("errors").at("resamples").get<std::int64_t>(), 2);
    EXPECT_EQ(c.at("errors").at("failed_replicas").get<std::int64_t>(), 0);
    EXPECT_DOUBLE_EQ(c.at("errors").at("variance_correction").get<double>(),
                     d.at("errors").at("variance_correction").get<double>());
    for (const char* b : {"compaction", "dilation"}) {
        const auto& sb = c.at("sem").at("branches").at(b);
        const double sem = sb.at("median_mu_s_over_sqrtT").get<double>();
        EXPECT_GT(sem, 0.0) << b;
        EXPECT_TRUE(std::isfinite(sem)) << b;
        for (const auto& [m, mv] : c.at("branches").at(b).at("g0_models").items()) {
            ASSERT_TRUE(sb.at("g0_models").contains(m)) << b << " " << m;
            EXPECT_GE(
                sb.at("g0_models").at(m).at("pressure").at("median_abs_rel_error").get<double>(),
                0.0)
                << b << " " << m;
        }
        const std::string g = std::string("/compare/") + b + "/";
        for (const char* f : {"phi", "pressure", "mu_s_over_sqrtT"}) {
            ASSERT_TRUE(h5.exists(g + f + "_sem")) << g << f;
            EXPECT_EQ(h5.read(g + f + "_sem").size(), h5.read(g + f).size()) << g << f;
        }
    }
    EXPECT_TRUE(h5.exists("/compare/compaction/mu_b_over_sqrtT_sem"));
    // The stress analyses (compare/stress_analyses.hpp): the Burnett estimate and the
    // normal-stress differences apply to every run, each number {value, sem} with a finite,
    // positive sem; an unsheared bed without cohesion says why it has no shear viscosity and
    // no tensile strength.
    for (const char* k :
         {"burnett.ratio_of_maxima", "burnett.log10_ratio_of_maxima", "burnett.max_abs_estimate",
          "burnett.normalised_difference.compaction", "normal_stresses.zz_minus_xx.compaction",
          "normal_stresses.xx_minus_yy.all"}) {
        const auto* v = bedwave::json::find_path(c, k);
        ASSERT_TRUE(v && v->is_object()) << k;
        const double sem = bedwave::json::number_at(*v, "sem");
        EXPECT_TRUE(std::isfinite(sem) && sem > 0.0) << k;
    }
    EXPECT_FALSE(c.at("normal_stresses").at("shear").at("applies").get<bool>());
    EXPECT_NE(c.at("normal_stresses")
                  .at("shear")
                  .at("reason")
                  .get<std::string>()
                  .find("box.shear_rate = 0"),
              std::string::npos);
    EXPECT_FALSE(c.at("tensile").at("applies").get<bool>());
    EXPECT_NE(c.at("tensile").at("reason").get<std::string>().find("particles.bond_number = 0"),
              std::string::npos);
    EXPECT_EQ(h5.read("/compare/burnett/measured_sem").size(), z.size());
    EXPECT_EQ(h5.read_attribute_int("/compare/tensile", "applies"), 0);
    EXPECT_TRUE(h5.has_attribute("/dem/bootstrap", "variance_correction"));
    std::ifstream md_in(out / "report.md");
    const std::string md((std::istreambuf_iterator<char>(md_in)), std::istreambuf_iterator<char>());
    EXPECT_NE(md.find("## Standard errors"), std::string::npos);
    EXPECT_EQ(md.find("## Verdict"), md.find("## "));       // the verdict first (issue 14)
    EXPECT_NE(md.find("dem.speed | "), std::string::npos);  // value ± sem table
    EXPECT_NE(md.find(" ± "), std::string::npos);
    if (std::system("command -v gnuplot > /dev/null 2>&1") == 0) {
        EXPECT_TRUE(fs::exists(out / "figures" / "error_vs_wall_time.svg"));
        EXPECT_NE(md.find("figures/error_vs_wall_time.svg"), std::string::npos);
        // The captions say it as a sentence since issue 14 ("Error bars: ...").
        EXPECT_NE(md.find("Error bars: standard errors (block bootstrap)"), std::string::npos);
        EXPECT_EQ(md.find("no standard error in this file"), std::string::npos);
        // The figure's data: the sem of each observable at the four window fractions.
        std::ifstream dat(out / "figures" / "error_vs_wall_time.dat");
        const std::string text((std::istreambuf_iterator<char>(dat)),
                               std::istreambuf_iterator<char>());
        for (const char* o :
             {"# speed sem", "# amplitude sem", "# phi_plateau sem", "# speed target"})
            EXPECT_NE(text.find(o), std::string::npos) << o;
    }
}
