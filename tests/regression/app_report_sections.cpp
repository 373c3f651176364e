// The report's two-fluid, closed-loop and sweep parts (report/report.hpp) and the
// broken-reference check, on synthetic run directories:
//  - a run with dem + compare + closed loop (a real, short closed loop on the synthetic
//    profiles of tests/unit/compare_synthetic.hpp) + tfm / stability / continuation /
//    work-precision data: every new section, table and figure is there, the closed-loop numbers
//    in the report are the ones in summary.json and results.h5, and the references resolve;
//  - a 2-point sweep directory, with and without sweep.json: points table, links, cross-point
//    figures;
//  - check_report_references catches planted breaks (dangling anchor, missing file, external
//    URL and load, unbalanced SVG, missing PNG of a listed figure).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

#include "compare/analysis.hpp"
#include "compare/closed_loop.hpp"
#include "compare/profiles.hpp"
#include "compare/stress_analyses.hpp"
#include "core/errors.hpp"
#include "core/format.hpp"
#include "core/h5.hpp"
#include "core/json.hpp"
#include "report/report.hpp"
#include "tests/unit/compare_synthetic.hpp"
#include "tests/unit/test_files.hpp"

using namespace bedwave;
namespace fs = std::filesystem;

namespace {

bool gnuplot() {
    return std::system("command -v gnuplot > /dev/null 2>&1") == 0;
}

// A run directory: synthetic DEM profiles (phase of phi shifted by `phase`, phi offset `dphi`)
// compared; with_tfm adds tfm/stability/continuation/work-precision data; with_loop runs the
// closed loop (short: 24 cells, t_end 4).
void make_run(const fs::path& d, double dphi, bool with_tfm, bool with_loop,
              double restitution = 0.9) {
    fs::create_directories(d);
    compare::test::Synthetic syn;
    syn.n = 60;
    syn.T_ratio_comp = 1.5;
    compare::DemProfiles s = syn.build();
    for (double& x : s.phi.mean) x += dphi;
    const std::string h5 = (d / "results.h5").string();
    json::Value sum = json::Value::object();
    sum["scene"] = "synthetic";
    sum["version"] = "test";
    {
        H5Out out(h5);
        compare::test::write_profile_means(out, s);
    }
    compare::CompareOptions opt;
    opt.restitution = restitution;
    opt.g0_models = {"carnahan-starling", "bagnold"};
    const auto prof = compare::read_dem_profiles(h5);
    const compare::CompareResult res = compare::analyse(prof, opt);
    sum["dem"]["wave"]["present"] = true;
    sum["dem"]["wave"]["speed"] = 0.4;
    sum["dem"]["wave"]["amplitude"] = 0.2;
    sum["dem"]["wave"]["phi_plateau"] = 0.55 + dphi;
    sum["dem"]["wave"]["wavelength"] = syn.L;
    sum["dem"]["box_average"]["phi"] = 0.45 + dphi;
    sum["compare"] = compare::compare_summary(res);
    H5Out out(h5, H5Mode::ReadWrite);
    compare::write_compare(out, res);
    // The stress analyses (no replicas: every sem null), as the compare stage adds them.
    compare::StressOptions so;
    so.restitution = restitution;
    so.g0_models = opt.g0_models;
    const compare::StressAnalyses sa = compare::analyse_stresses(prof, so);
    compare::write_stress_analyses(out, sa, nullptr);
    const json::Value stresses = compare::stress_summary(sa, json::Value::object());
    for (const auto& [k, v] : stresses.items()) sum["compare"][k] = v;
    if (with_loop) {
        continuum::TfmParams base;
        base.phi_avg = 0.45 + dphi;
        base.stokes = 55.0;
        base.ktgm.restitution = 0.9;
        compare::ClosedLoopOptions o;
        o.cells = 24;
        o.t_end = 4.0;
        o.output_interval = 0.5;
        const auto dem = compare::dem_wave_from(prof, json::find(sum, "dem"), syn.L);
        const auto sets = compare::closure_sets(&res, opt.g0_models, o);
        const auto cl = compare::run_closed_loop(base, dem, sets, o);
        compare::write_closed_loop(out, cl);
        sum["compare"]["closed_loop"] = compare::closed_loop_summary(cl);
    }
    if (with_tfm) {
        std::vector<double> z, phi;
        for (int i = 0; i < 20; ++i) z.push_back(0.5 * i + 0.25);
        for (int r = 0; r < 3; ++r)
            for (int i = 0; i < 20; ++i) phi.push_back(0.45 + 0.02 * r * std::cos(0.6 * i));
        out.write("/tfm/z", z);
        out.write("/tfm/t", std::vector<double>{0.0, 5.0, 10.0});
        out.write_2d("/tfm/phi", phi, 3, 20);
        std::vector<double> k, g, c;
        for (int i = 1; i <= 30; ++i) {
            k.push_back(0.1 * i);
            g.push_back(0.05 - 0.02 * k.back());
            c.push_back(0.8);
        }
        out.write("/tfm/stability/k", k);
        out.write("/tfm/stability/growth_rate", g);
        out.write("/tfm/stability/phase_speed", c);
        out.write("/tfm/continuation/lambda", std::vector<double>{4.0, 6.0, 9.0});
        out.write("/tfm/continuation/amplitude", std::vector<double>{0.01, 0.1, 0.2});
        out.write("/tfm/continuation/speed", std::vector<double>{0.8, 0.7, 0.6});
        out.write("/tfm/continuation/phi_plateau", std::vector<double>{0.46, 0.5, 0.55});
        out.write("/tfm/work_precision/ida/wall_s", std::vector<double>{0.1, 0.4, 1.6});
        out.write("/tfm/work_precision/ida/l1_error", std::vector<double>{1e-2, 3e-3, 8e-4});
        for (const char* label : {"ida", "petsc-bdf"}) {
            const std::string grp = std::string("/tfm/work_precision_tolerance/") + label;
            out.write(grp + "/rtol", std::vector<double>{1e-5, 1e-6, 1e-7});
            out.write(grp + "/atol", std::vector<double>{1e-8, 1e-9, 1e-10});
            out.write(grp + "/wall_s", std::vector<double>{0.2, 0.5, 1.2});
            out.write(grp + "/steps", std::vector<int>{700, 1400, 2900});
            out.write(grp + "/l1_error", std::vector<double>{6e-5, 2e-5, std::nan("")});
            out.write(grp + "/speed_error", std::vector<double>{1e-5, 2e-6, std::nan("")});
            out.write(grp + "/amplitude_error", std::vector<double>{4e-5, 9e-6, std::nan("")});
        }
        json::Value& tol = sum["tfm"]["work_precision"]["tolerance"];
        tol["cells"] = 20;
        tol["reference"]["integrator"] = "ida";
        tol["reference"]["rtol"] = 1e-8;
        tol["reference"]["wall_s"] = 2.5;
        tol["integrators"]["petsc-bdf"]["failure"] =
            json::Value::array({"", "", "tfm stopped: too many steps"});
        sum["tfm"]["solver"]["steps"] = 120;
        sum["tfm"]["wave"]["present"] = true;
        sum["tfm"]["wave"]["amplitude"] = 0.04;
        sum["tfm"]["stability"]["stable_all_k"] = false;
        sum["tfm"]["stability"]["lambda_critical"] = 2.5;
        sum["tfm"]["continuation"]["points"] = 3;
    }
    json::write_file((d / "summary.json").string(), sum);
}

}  // namespace

TEST(AppReportSections, TwoFluidAndClosedLoop) {
    const fs::path d = test::fresh_dir("bedwave_report_tfm");
    make_run(d, 0.0, true, true);
    const report::ReportResult r = report::write_report(d.string());
    const std::string md = test::read_text(d / "report.md");
    for (const char* h :
         {"Two-fluid model", "Two-fluid stability", "Two-fluid continuation",
          "Two-fluid work-precision", "Closed loop: two-fluid model with the measured closures",
          "Normal-stress difference against the Burnett estimate", "Normal-stress differences"}) {
        EXPECT_NE(md.find(std::string("## ") + h + "\n"), std::string::npos) << h;
        EXPECT_NE(std::find(r.sections.begin(), r.sections.end(), h), r.sections.end()) << h;
    }
    for (const char* cell : {"ktgm_carnahan-starling", "ktgm_bagnold", "phi_max_bagnold",
                             "rate_bagnold", "dem_profile", "disturbance", "L1 to DEM",
                             "flux.j_constraint", "tfm.stability.lambda_critical",
                             "| petsc-bdf | 1e-07 | 1e-10 | 1.2 | 2900 | n/a | n/a | n/a | tfm "
                             "stopped: too many steps |",
                             "against ida at rtol 1e-08"})
        EXPECT_NE(md.find(cell), std::string::npos) << cell;
    // The tolerance runs are in their own table, not again as tfm key rows.
    EXPECT_EQ(md.find("tfm.work_precision.tolerance."), std::string::npos);
    // Every closed-loop number shown is the one in summary.json and in results.h5.
    const json::Value sum = json::parse_file((d / "summary.json").string());
    const json::Value& run =
        json::at_path(sum, "compare.closed_loop.sets.ktgm_bagnold.runs.dem_profile");
    H5In in((d / "results.h5").string());
    const double l1_h5 = in.read("/compare/closed_loop/sets/ktgm_bagnold/dem_profile/l1").at(0);
    if (run.at("l1").is_number()) {
        EXPECT_DOUBLE_EQ(run.at("l1").get<double>(), l1_h5);
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.4g", l1_h5);
        EXPECT_NE(md.find(std::string("| ") + buf + " |"), std::string::npos) << buf;
    } else {
        EXPECT_TRUE(std::isnan(l1_h5));
    }
    EXPECT_TRUE(r.reference_problems.empty())
        << (r.reference_problems.empty() ? "" : r.reference_problems.front());
    if (!gnuplot()) GTEST_SKIP() << "gnuplot not on PATH: figure part skipped";
    for (const char* f :
         {"tfm_phi_final", "tfm_amplitude_vs_t", "tfm_growth_rate", "tfm_phase_speed",
          "continuation_amplitude_vs_lambda", "continuation_speed_vs_lambda",
          "continuation_plateau_vs_lambda", "tfm_work_precision", "tfm_work_precision_tolerance",
          "closed_loop_phi_ktgm_dem_profile", "closed_loop_phi_rate_disturbance",
          "burnett_estimate", "normal_stress_differences"}) {
        EXPECT_NE(std::find(r.figures.begin(), r.figures.end(), f), r.figures.end()) << f;
        EXPECT_TRUE(fs::exists(d / "figures" / (std::string(f) + ".svg"))) << f;
    }
    // The DEM point is on the continuation axes (second data block of the figure).
    EXPECT_NE(test::read_text(d / "figures" / "continuation_amplitude_vs_lambda.dat")
                  .find("# DEM\n10 0.2"),
              std::string::npos);
    fs::remove_all(d);
}

namespace {

// Reads a run's summary.json, lets edit change it, and writes it back.
template <class Edit>
void edit_summary(const fs::path& summary, Edit edit) {
    json::Value sum = json::parse_file(summary.string());
    edit(sum);
    json::write_file(summary.string(), sum);
}

// Gives the run's summary.json the realizations' states (dem.wave.per_realization) and the
// counts and flag that go with them.
void set_realization_states(const fs::path& summary, int used, int excluded, bool mode_changed,
                            const char* per_realization) {
    edit_summary(summary, [&](json::Value& sum) {
        json::Value& w = sum["dem"]["wave"];
        w["realizations_used"] = used;
        w["realizations_excluded"] = excluded;
        w["mode_changed"] = mode_changed;
        w["per_realization"] = json::Value::parse(per_realization);
    });
}

}  // namespace

// One realization whose number of waves changed during its averaging window (no other to
// exclude): the headline says so, window by window, without "not every realization".
TEST(AppReportHeadline, AModeChangeInOneRealizationIsSaid) {
    const fs::path d = test::fresh_dir("bedwave_report_mode_change");
    make_run(d, 0.0, false, false);
    set_realization_states(d / "summary.json", 1, 0, true,
                           R"([{"mode": 2, "used": true, "snapshots": 100,
                                "window_t_begin": [0, 50], "window_t_end": [50, 100],
                                "window_modes": [1, 2]}])");
    report::write_report(d.string());
    const std::string md = test::read_text(d / "report.md");
    EXPECT_NE(md.find("The number of waves in the box changed during the averaging window: per "
                      "window realization 0: 1, 2 (dem.wave.per_realization); where it changed"),
              std::string::npos);
    EXPECT_EQ(md.find("Not every realization"), std::string::npos);
    fs::remove_all(d);
}

// No wave (the homogenized sheared bed): the headline gives the amplitude that fell short and
// calls the dominant mode the noise's, not "2 waves in the box".
TEST(AppReportHeadline, NoWaveCallsTheModeTheNoises) {
    const fs::path d = test::fresh_dir("bedwave_report_no_wave");
    make_run(d, 0.0, false, false);
    edit_summary(d / "summary.json", [](json::Value& sum) {
        sum["dem"]["wave"]["present"] = false;
        sum["dem"]["wave"]["waves_in_box"] = 2;
        sum["dem"]["estimates"]["amplitude"] =
            json::Value::parse(R"({"value": 0.0083, "sem": 0.0006})");
    });
    report::write_report(d.string());
    const std::string md = test::read_text(d / "report.md");
    EXPECT_NE(md.find("The DEM shows no wave (amplitude 0.0083 ± 0.0006; the noise's dominant "
                      "mode is 2 in the box"),
              std::string::npos);
    EXPECT_EQ(md.find("The DEM shows no wave (2 waves"), std::string::npos);
    fs::remove_all(d);
}

// A run whose gas was coupled every k > 1 steps says so in its headline; one with the gas
// every step (the paper's, dem.coupling_steps = 1) says nothing about it.
TEST(AppReportHeadline, AGasCouplingIntervalIsSaid) {
    const fs::path d = test::fresh_dir("bedwave_report_coupling_steps");
    make_run(d, 0.0, false, false);
    edit_summary(d / "summary.json", [](json::Value& sum) { sum["dem"]["coupling_steps"] = 1; });
    report::write_report(d.string());
    EXPECT_EQ(test::read_text(d / "report.md").find("The gas was coupled every"),
              std::string::npos);
    edit_summary(d / "summary.json", [](json::Value& sum) { sum["dem"]["coupling_steps"] = 30; });
    report::write_report(d.string());
    EXPECT_NE(test::read_text(d / "report.md")
                  .find("The gas was coupled every 30 steps (dem.coupling_steps"),
              std::string::npos);
    fs::remove_all(d);
}

TEST(AppReportSweep, TwoPointSweepWithAndWithoutSweepJson) {
    const fs::path d = test::fresh_dir("bedwave_report_sweep");
    make_run(d / "0_box.phi_avg=0.40", -0.05, false, false);
    make_run(d / "1_box.phi_avg=0.45", 0.0, false, false, 1.0);
    // Point 1's two realizations ran into two states (dem.wave.per_realization): its headline
    // and the sweep's row say which one was averaged and which was left out.
    set_realization_states(d / "1_box.phi_avg=0.45" / "summary.json", 1, 1, false,
                           R"([{"mode": 1, "used": true, "snapshots": 400,
                                "window_t_begin": [0, 50], "window_t_end": [50, 100],
                                "window_modes": [1, 1]},
                               {"mode": 2, "used": false, "snapshots": 100,
                                "window_t_begin": [0, 50], "window_t_end": [50, 100],
                                "window_modes": [1, 2]}])");
    // Point 1 is sheared: its stress row carries the shear analyses' numbers.
    edit_summary(d / "1_box.phi_avg=0.45" / "summary.json", [](json::Value& sum) {
        sum["compare"]["normal_stresses"]["shear"] = json::Value::parse(R"({"applies": true,
            "shear_rate": 0.2, "mean_mu_shear": {"value": 0.081, "sem": 0.006},
            "burnett_xx_yy": {"log10_ratio_of_maxima": {"value": 1.71, "sem": 0.05}}})");
    });
    // Point 1 has its own report: the sweep links to it; point 0 links to its summary.json.
    report::write_report((d / "1_box.phi_avg=0.45").string());
    {
        const std::string md1 = test::read_text(d / "1_box.phi_avg=0.45" / "report.md");
        EXPECT_NE(md1.find("Not every realization showed the same state: 1 of 2 averaged (the "
                           "majority's number of waves in the box), not realization 1 ended with 2 "
                           "waves in the box. The waves in the box per averaging window were "
                           "realization 0: 1, 1; realization 1: 1, 2"),
                  std::string::npos);
    }
    ASSERT_TRUE(report::is_sweep_dir(d.string()));
    auto check = [&](const report::ReportResult& r, bool with_json) {
        EXPECT_EQ(r.points, 2u);
        const std::string md = test::read_text(d / "report.md");
        for (const char* h :
             {"Sweep", "Points", "Stress analyses across the points", "Figures across the points"})
            EXPECT_NE(md.find(std::string("## ") + h + "\n"), std::string::npos) << h;
        // The paper's case (i) across the points: the normalised difference at the lowest and
        // the highest e (no replicas here, so no error and no conclusion beyond the numbers).
        EXPECT_NE(md.find("at e = 0.9 (point box.phi_avg=0.40) and"), std::string::npos);
        EXPECT_NE(md.find("at e = 1 (point box.phi_avg=0.45): they differ by"), std::string::npos);
        EXPECT_NE(md.find("without standard errors not judged"), std::string::npos);
        EXPECT_NE(md.find("](1_box.phi_avg=0.45/report.html)"), std::string::npos);
        EXPECT_NE(md.find("](0_box.phi_avg=0.40/summary.json)"), std::string::npos);
        // Point 0's row: index, label, status (sweep.json's, or the scan's note), phi_avg.
        const std::string row = std::string("| 0 | box.phi_avg=0.40 | ") +
                                (with_json ? "done" : "(no sweep.json)") + " | 0.4 |";
        EXPECT_NE(md.find(row), std::string::npos) << row;
        EXPECT_NE(md.find("| 1 of 2 (left out: waves in box 2) |"), std::string::npos);
        // The sheared point's Burnett test of xx - yy and its viscosity, side by side.
        EXPECT_NE(md.find("| log10 measured/Burnett of xx - yy (shear) | mu_shear |"),
                  std::string::npos);
        EXPECT_NE(md.find("| 1.71 ± 0.05 | 0.081 ± 0.006 |"), std::string::npos);
        EXPECT_TRUE(r.reference_problems.empty())
            << (r.reference_problems.empty() ? "" : r.reference_problems.front());
        if (!gnuplot()) return;
        for (const char* f :
             {"sweep_T_vs_phi", "sweep_pressure_vs_phi", "sweep_reduced_pressure_vs_phi",
              "sweep_mu_s_over_sqrtT", "sweep_mu_b_over_sqrtT", "sweep_amplitude_vs_phi_avg",
              "sweep_phi_plateau_vs_phi_avg"})
            EXPECT_NE(std::find(r.figures.begin(), r.figures.end(), f), r.figures.end()) << f;
        // Both points are in the cross-point figure.
        const std::string dat = test::read_text(d / "figures" / "sweep_T_vs_phi.dat");
        EXPECT_NE(dat.find("# phi_avg = 0.4 compaction"), std::string::npos);
        EXPECT_NE(dat.find("# phi_avg = 0.45 dilation"), std::string::npos);
    };
    check(report::write_report(d.string()), false);
    json::Value sw = json::Value::object();
    sw["scene"] = "synthetic-sweep";
    sw["runner"] = "serial";
    sw["points"] = json::Value::array();
    for (int i = 0; i < 2; ++i) {
        json::Value p = json::Value::object();
        p["index"] = i;
        p["label"] = i == 0 ? "box.phi_avg=0.40" : "box.phi_avg=0.45";
        p["dir"] = i == 0 ? "0_box.phi_avg=0.40" : "1_box.phi_avg=0.45";
        p["status"] = "done";
        p["failure"] = "";
        sw["points"].push_back(p);
    }
    json::write_file((d / "sweep.json").string(), sw);
    check(report::write_report(d.string()), true);
    // Through the command line too.
    const std::string cmd =
        std::string(BEDWAVE_BINARY) + " report '" + d.string() + "' > /dev/null 2>&1";
    const int status = std::system(cmd.c_str());
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
    fs::remove_all(d);
}

// Adds dem.estimates.{amplitude, phi_plateau, speed} = {value, sem} (and the wavelength) to a
// make_run point's summary.json.
void set_estimates(const fs::path& d, double amplitude, double sem, double wavelength) {
    json::Value sum = json::parse_file((d / "summary.json").string());
    for (const char* k : {"amplitude", "phi_plateau", "speed"}) {
        const double v = std::string(k) == "amplitude" ? amplitude : 0.5;
        sum["dem"]["estimates"][k]["value"] = v;
        sum["dem"]["estimates"][k]["sem"] = sem;
    }
    sum["dem"]["wave"]["wavelength"] = wavelength;
    json::write_file((d / "summary.json").string(), sum);
}

// dem.windows of a point (dem.time_windows = 2): the speed 0.5 then `speed2`, the plug
// fraction 0.3 then 0.5, each +- 0.01.
void set_windows(const fs::path& d, double speed2) {
    json::Value sum = json::parse_file((d / "summary.json").string());
    json::Value& w = sum["dem"]["windows"];
    w["count"] = 2;
    w["t_begin"] = json::Value(std::vector<double>{200.0, 700.0});
    w["t_end"] = json::Value(std::vector<double>{700.0, 1200.0});
    w["speed"]["value"] = json::Value(std::vector<double>{0.5, speed2});
    w["plug_fraction"]["value"] = json::Value(std::vector<double>{0.3, 0.5});
    for (const char* k : {"speed", "plug_fraction"})
        w[k]["sem"] = json::Value(std::vector<double>{0.01, 0.01});
    json::write_file((d / "summary.json").string(), sum);
}

// A sweep over one key other than phi_avg (the stokes, bos, stiffness sets): the profiles of
// every point on one z axis, the wave numbers with their standard errors against the key, and
// no figure against the one phi_avg. A sweep of wavelengths (the amps and lambda sets): the
// amplitude against the wavelength, with the two-fluid continuation branch of a point that has
// one.
// The figures name a point by its phi_avg only where that names it: in a sweep of phi_avg and
// something else (the amps set: six boxes per phi_avg) by its label.
TEST(AppReportSweep, PointsSharingAPhiAvgAreNamedByTheirLabels) {
    const fs::path d = test::fresh_dir("bedwave_report_sweep_legend");
    make_run(d / "0_phi=0.40,L=4.5", -0.05, false, false);
    make_run(d / "1_phi=0.45,L=4.5", 0.0, false, false);
    make_run(d / "2_phi=0.45,L=12", 0.0, false, false);
    (void)report::write_report(d.string());
    if (gnuplot()) {
        const std::string prof = test::read_text(d / "figures" / "sweep_profiles.dat");
        for (const char* name : {"# phi=0.40,L=4.5", "# phi=0.45,L=4.5", "# phi=0.45,L=12"})
            EXPECT_NE(prof.find(name), std::string::npos) << name << "\n" << prof.substr(0, 400);
        EXPECT_EQ(prof.find("# phi_avg = 0.45"), std::string::npos);
    }
    // Distinct phi_avg: named by it.
    fs::remove_all(d / "2_phi=0.45,L=12");
    (void)report::write_report(d.string());
    if (gnuplot()) {
        const std::string prof = test::read_text(d / "figures" / "sweep_profiles.dat");
        EXPECT_NE(prof.find("# phi_avg = 0.45"), std::string::npos) << prof.substr(0, 400);
    }
    fs::remove_all(d);
}

TEST(AppReportSweep, SetFiguresAgainstTheSweptKeyAndTheWavelength) {
    const fs::path d = test::fresh_dir("bedwave_report_sweep_key");
    make_run(d / "0_gas.stokes=55", 0.0, true, false);
    make_run(d / "1_gas.stokes=14", 0.0, false, false);
    set_estimates(d / "0_gas.stokes=55", 0.2, 0.004, 18.0);
    set_estimates(d / "1_gas.stokes=14", 0.15, 0.003, 18.0);
    const report::ReportResult r = report::write_report(d.string());
    const std::string md = test::read_text(d / "report.md");
    // The points table carries value +- standard error.
    EXPECT_NE(md.find("| " + with_error(0.2, 0.004) + " |"), std::string::npos) << md;
    EXPECT_NE(md.find("| " + with_error(0.15, 0.003) + " |"), std::string::npos);
    if (gnuplot()) {
        auto has = [&](const char* f) {
            return std::find(r.figures.begin(), r.figures.end(), f) != r.figures.end();
        };
        EXPECT_TRUE(has("sweep_profiles"));
        EXPECT_TRUE(has("sweep_amplitude_vs_key"));
        EXPECT_TRUE(has("sweep_speed_vs_key"));
        EXPECT_FALSE(has("sweep_amplitude_vs_phi_avg"));  // one phi_avg: nothing to draw
        EXPECT_FALSE(has("sweep_amplitude_vs_wavelength"));
        const std::string prof = test::read_text(d / "figures" / "sweep_profiles.dat");
        EXPECT_NE(prof.find("# gas.stokes=55"), std::string::npos);
        EXPECT_NE(prof.find("# gas.stokes=14"), std::string::npos);
        const std::string key = test::read_text(d / "figures" / "sweep_amplitude_vs_key.dat");
        // x = the key's value, y = the amplitude, the error bar = its standard error (sorted).
        EXPECT_NE(key.find("14 0.15 0.003\n55 0.2 0.004\n"), std::string::npos) << key;
        EXPECT_FALSE(has("sweep_windows"));  // no point has dem.windows
    }
    // Time windows (the multiplicity set): every point's windows on one figure, and each
    // point's first window against its last, decided at 3 standard errors.
    set_windows(d / "0_gas.stokes=55", 0.51);
    set_windows(d / "1_gas.stokes=14", 0.40);
    {
        const report::ReportResult rw = report::write_report(d.string());
        const std::string mw = test::read_text(d / "report.md");
        EXPECT_NE(mw.find("gas.stokes=55: First window against the last: speed " +
                          with_error(0.5, 0.01) + " -> " + with_error(0.51, 0.01) + " (z = 0.71)"),
                  std::string::npos)
            << mw;
        EXPECT_NE(mw.find("speed " + with_error(0.5, 0.01) + " -> " + with_error(0.4, 0.01) +
                          " (z = -7.1, changes)"),
                  std::string::npos);
        if (gnuplot()) {
            EXPECT_NE(std::find(rw.figures.begin(), rw.figures.end(), "sweep_windows"),
                      rw.figures.end())
                << test::read_text(d / "figures" / "sweep_windows.log");
            const std::string wd = test::read_text(d / "figures" / "sweep_windows.dat");
            // x = the window's middle, y = the speed, the error bar = its standard error.
            EXPECT_NE(wd.find("# gas.stokes=14\n450 0.5 0.01\n950 0.4 0.01\n"), std::string::npos)
                << wd;
        }
    }
    // Now the second point has twice the wavelength: amplitude vs wavelength, with the branch.
    set_estimates(d / "1_gas.stokes=14", 0.15, 0.003, 36.0);
    const report::ReportResult r2 = report::write_report(d.string());
    if (gnuplot()) {
        EXPECT_NE(std::find(r2.figures.begin(), r2.figures.end(), "sweep_amplitude_vs_wavelength"),
                  r2.figures.end());
        const std::string w = test::read_text(d / "figures" / "sweep_amplitude_vs_wavelength.dat");
        EXPECT_NE(w.find("# DEM phi_avg = 0.45\n18 0.2 0.004\n36 0.15 0.003\n"), std::string::npos)
            << w;
        EXPECT_NE(w.find("# two-fluid branch phi_avg = 0.45\n4 0.01\n6 0.1\n9 0.2\n"),
                  std::string::npos)
            << w;
    }
    // Branches of other two-fluid runs (bedwave report DIR --branches RUN ...): drawn beside
    // the DEM's; refused for a run without a continuation, and for a single-run report.
    const fs::path tfm = test::fresh_dir("bedwave_report_sweep_branch");
    make_run(tfm / "iso", 0.0, true, false);
    {  // its scene, for the branch's phi_avg (the DEM points are compared with their own)
        H5Out out((tfm / "iso" / "results.h5").string(), H5Mode::ReadWrite);
        out.set_attribute("/", "scene", std::string("[box]\nphi_avg = 0.45\n"));
    }
    report::ReportOptions opt;
    opt.branches = {(tfm / "iso").string()};
    const report::ReportResult r3 = report::write_report(d.string(), opt);
    if (gnuplot()) {
        const std::string w = test::read_text(d / "figures" / "sweep_amplitude_vs_wavelength.dat");
        EXPECT_NE(w.find("# two-fluid iso phi_avg = "), std::string::npos) << w;
        EXPECT_NE(w.find("4 0.01\n6 0.1\n9 0.2\n\n\n# two-fluid iso"), std::string::npos) << w;
        EXPECT_FALSE(r3.figures.empty());
        // The branch of the DEM's phi_avg is drawn in the DEM series' colour.
        const std::string gp = test::read_text(d / "figures" / "sweep_amplitude_vs_wavelength.gp");
        auto line_with = [&](const std::string& title) {
            const auto at = gp.find("title '" + title + "'");
            if (at == std::string::npos) return std::string();
            const auto from = gp.rfind('\n', at);
            return gp.substr(from == std::string::npos ? 0 : from, at - from);
        };
        const std::string dem_line = line_with("DEM phi_avg = 0.45");
        const std::string branch_line = line_with("two-fluid iso phi_avg = 0.45");
        EXPECT_NE(dem_line.find("lc rgb '#0072b2'"), std::string::npos) << gp;
        EXPECT_NE(branch_line.find("lc rgb '#0072b2'"), std::string::npos) << gp;
    }
    // ... and compared in numbers at each point's own wavelength: both lie beyond the branch.
    {
        const std::string beyond = test::read_text(d / "report.md");
        EXPECT_NE(beyond.find("Each DEM point against the two-fluid branch of its phi_avg"),
                  std::string::npos);
        EXPECT_NE(beyond.find("none: the branch spans wavelength 4 - 9"), std::string::npos)
            << beyond;
    }
    // A point at wavelength 7.5: the branch there is 0.1 + 0.5 x 0.1 = 0.15 (linear between its
    // points), so the DEM's 0.2 +- 0.004 is 1.33 +- 0.027 times it and 12.5 of its errors above.
    set_estimates(d / "0_gas.stokes=55", 0.2, 0.004, 7.5);
    (void)report::write_report(d.string(), opt);
    {
        const std::string on = test::read_text(d / "report.md");
        EXPECT_NE(on.find("| 7.5 |  | " + with_error(0.2, 0.004) +
                          " | unstable (lambda > lambda_c = 2.5) | 0.15 | " +
                          with_error(0.2 / 0.15, 0.004 / 0.15) + " | 12.5 |"),
                  std::string::npos)
            << on;
    }
    // A point whose bed came to rest (dem.wave.travelling = false) is not a wave: it is left
    // out of the wave figures and not compared with the branch, and the report says which.
    {
        const fs::path p0 = d / "0_gas.stokes=55";
        json::Value sum = json::parse_file((p0 / "summary.json").string());
        sum["dem"]["wave"]["present"] = true;
        sum["dem"]["wave"]["travelling"] = false;
        sum["dem"]["wave"]["travelled_wavelengths"] = 0.002;
        sum["dem"]["wave"]["travelled_wavelengths_sem"] = 0.001;
        sum["dem"]["wave"]["travel_duration"] = 1000.0;
        json::write_file((p0 / "summary.json").string(), sum);
        (void)report::write_report(d.string(), opt);
        const std::string rest = test::read_text(d / "report.md");
        EXPECT_NE(rest.find("| 7.5 |  | " + with_error(0.2, 0.004) +
                            " | unstable (lambda > lambda_c = 2.5) | not compared: the DEM bed "
                            "is at rest"),
                  std::string::npos)
            << rest;
        EXPECT_NE(rest.find("Left out of the wave figures and the branch comparison: point 0 "
                            "(gas.stokes=55)"),
                  std::string::npos)
            << rest;
        EXPECT_NE(rest.find("| at rest (not travelling) |"), std::string::npos) << rest;
        if (gnuplot()) {
            const std::string w =
                test::read_text(d / "figures" / "sweep_amplitude_vs_wavelength.dat");
            EXPECT_EQ(w.find("7.5 0.2 0.004"), std::string::npos) << w;
            EXPECT_NE(w.find("36 0.15 0.003"), std::string::npos) << w;
        }
    }
    opt.branches = {(d / "1_gas.stokes=14").string()};  // a DEM run: no /tfm/continuation
    EXPECT_THROW(report::write_report(d.string(), opt), InputError);
    opt.branches = {(tfm / "iso").string()};
    EXPECT_THROW(report::write_report((d / "0_gas.stokes=55").string(), opt), InputError);
    fs::remove_all(tfm);
    fs::remove_all(d);
}

TEST(AppReportRefs, CleanReportPassesAndPlantedBreaksAreCaught) {
    const fs::path d = test::fresh_dir("bedwave_report_refs");
    make_run(d, 0.0, true, false);
    const report::ReportResult r = report::write_report(d.string());
    ASSERT_TRUE(report::check_report_references(d.string()).empty());
    const std::string html = test::read_text(d / "report.html");
    auto problems_with = [&](const std::string& planted) {
        std::string h = html;
        h.insert(h.find("</body>"), planted);
        test::write_text(d / "report.html", h);
        const auto p = report::check_report_references(d.string());
        test::write_text(d / "report.html", html);
        return p;
    };
    EXPECT_EQ(problems_with("<a href=\"#no-such-anchor\">x</a>").size(), 1u);
    EXPECT_EQ(problems_with("<a href=\"missing.html\">x</a>").size(), 1u);
    EXPECT_FALSE(problems_with("<a href=\"https://example.org/x\">x</a>").empty());
    EXPECT_FALSE(problems_with("<img src=\"figures/x.png\">").empty());
    EXPECT_FALSE(problems_with("<svg><g><path d='M0 0'/></svg>").empty());  // <g> not closed
    EXPECT_FALSE(problems_with("<svg><g></g>").empty());                    // no </svg>
    EXPECT_TRUE(problems_with("<svg xmlns=\"http://www.w3.org/2000/svg\"><g/></svg>").empty());
    // An id used twice in the page (as gnuplot's SVGs would without the per-figure prefix).
    EXPECT_EQ(problems_with("<p id=\"twice\">a</p><p id='twice'>b</p>").size(), 1u);
    EXPECT_EQ(problems_with("<p id=\"sec-1\">a</p>").size(), 1u);  // an id of the page
    // A table's CSV link to a file that is not there.
    EXPECT_EQ(problems_with("<a href=\"figures/no_such_table.csv\">x</a>").size(), 1u);
    if (gnuplot() && !r.figures.empty()) {
        // A figure listed in report.md without its PNG.
        const fs::path png = d / "figures" / (r.figures.front() + ".png");
        ASSERT_TRUE(fs::exists(png));
        fs::remove(png);
        const auto p = report::check_report_references(d.string());
        ASSERT_EQ(p.size(), 1u);
        EXPECT_NE(p.front().find(r.figures.front() + ".png"), std::string::npos) << p.front();
        EXPECT_TRUE(report::check_report_references(d.string(), false).empty());
    }
    fs::remove_all(d);
}

// The "compare" stage with compare.closed_loop through the command line, on synthetic DEM
// profiles given by compare.input: the closed loop runs, its numbers are the same in
// summary.json and results.h5, the report has its section; with the key false (the default)
// nothing of it is computed.
TEST(AppClosedLoopStage, CompareStageRunsTheClosedLoopOnlyWhenAsked) {
    const fs::path d = test::fresh_dir("bedwave_cl_stage");
    make_run(d / "dem", 0.0, false, false);
    auto scene = [&](bool closed_loop) {
        const fs::path p = d / (closed_loop ? "on.toml" : "off.toml");
        test::write_text(
            p, std::string("[scene]\nname = \"cl-stage\"\nstages = [\"compare\", \"report\"]\n"
                           "[box]\nsize = [10.0, 10.0, 10.0]\nphi_avg = 0.45\n"
                           "[compare]\ng0_models = [\"carnahan-starling\"]\nclosed_loop = ") +
                   (closed_loop ? "true" : "false") + "\ninput = \"" +
                   (d / "dem" / "results.h5").string() + "\"\n");
        return p;
    };
    auto run = [&](const fs::path& toml, const fs::path& out) {
        const std::string cmd = std::string(BEDWAVE_BINARY) + " run '" + toml.string() +
                                "' --out '" + out.string() + "' > '" + out.string() + ".log' 2>&1";
        const int status = std::system(cmd.c_str());
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    };
    ASSERT_EQ(run(scene(true), d / "on"), 0) << test::read_text(d / "on.log");
    const json::Value sum = json::parse_file((d / "on" / "summary.json").string());
    const json::Value* sets =
        json::find(sum, "compare") ? json::find(sum.at("compare"), "closed_loop") : nullptr;
    ASSERT_NE(sets, nullptr);
    const json::Value& s = sets->at("sets");
    ASSERT_NE(json::find(s, "ktgm_carnahan-starling"), nullptr);
    ASSERT_NE(json::find(s, "rate_carnahan-starling"), nullptr);
    EXPECT_EQ(json::find(s, "phi_max_carnahan-starling"), nullptr);  // CS does not diverge: no fit
    // The DEM wave numbers come from the summary.json next to compare.input.
    EXPECT_DOUBLE_EQ(json::at_path(*sets, "dem.amplitude").get<double>(), 0.2);
    EXPECT_DOUBLE_EQ(sets->at("lambda").get<double>(), 10.0);
    H5In in((d / "on" / "results.h5").string());
    const json::Value& run0 = json::at_path(s, "ktgm_carnahan-starling.runs.dem_profile");
    const double amp_h5 =
        in.read("/compare/closed_loop/sets/ktgm_carnahan-starling/dem_profile/amplitude").at(0);
    EXPECT_DOUBLE_EQ(run0.at("amplitude").get<double>(), amp_h5);
    EXPECT_NE(test::read_text(d / "on" / "report.md").find("## Closed loop"), std::string::npos);
    ASSERT_EQ(run(scene(false), d / "off"), 0) << test::read_text(d / "off.log");
    const json::Value off = json::parse_file((d / "off" / "summary.json").string());
    EXPECT_EQ(json::find(off.at("compare"), "closed_loop"), nullptr);
    EXPECT_FALSE(H5In((d / "off" / "results.h5").string()).exists("/compare/closed_loop"));
    fs::remove_all(d);
}

// Re-analysis in place (compare.input = OUT/results.h5, -o OUT): the earlier run's "dem"
// summary and its stage wall times survive, its scene.toml is kept as scene_<stage>.toml, and
// the DEM data in results.h5 are not truncated.
TEST(AppReanalysis, CompareInPlaceKeepsTheDemSummaryAndScene) {
    const fs::path d = test::fresh_dir("bedwave_reanalysis");
    make_run(d / "run", 0.0, false, false);
    {
        json::Value sum = json::parse_file((d / "run" / "summary.json").string());
        sum["stages"] = json::Value::array();
        sum["stages"].push_back("dem");
        sum["stage_wall_s"]["dem"] = 123.0;
        test::write_text(d / "run" / "summary.json", json::dump(sum));
        test::write_text(d / "run" / "scene.toml", "# the DEM scene\n");
    }
    const json::Value before = json::parse_file((d / "run" / "summary.json").string());
    ASSERT_NE(json::find(before, "dem"), nullptr);
    const fs::path toml = d / "again.toml";
    test::write_text(toml,
                     std::string("[scene]\nname = \"again\"\nstages = [\"compare\"]\n"
                                 "[box]\nsize = [10.0, 10.0, 10.0]\nphi_avg = 0.45\n"
                                 "[compare]\ng0_models = [\"carnahan-starling\"]\ninput = \"") +
                         (d / "run" / "results.h5").string() + "\"\n");
    const std::string cmd = std::string(BEDWAVE_BINARY) + " run '" + toml.string() + "' --out '" +
                            (d / "run").string() + "' > '" + (d / "log").string() + "' 2>&1";
    const int status = std::system(cmd.c_str());
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << test::read_text(d / "log");
    const json::Value after = json::parse_file((d / "run" / "summary.json").string());
    ASSERT_NE(json::find(after, "dem"), nullptr);
    EXPECT_EQ(json::dump(after.at("dem")), json::dump(before.at("dem")));
    EXPECT_DOUBLE_EQ(json::at_path(after, "stage_wall_s.dem").get<double>(), 123.0);
    EXPECT_NE(json::find(after, "compare"), nullptr);
    EXPECT_EQ(test::read_text(d / "run" / "scene_dem.toml"), "# the DEM scene\n");
    EXPECT_TRUE(H5In((d / "run" / "results.h5").string()).exists("/dem/profiles/phi"));
    // Again with --resume (session 7's reruns were made so, and lost the dem block).
    const int again =
        std::system((std::string(BEDWAVE_BINARY) + " run '" + toml.string() + "' --out '" +
                     (d / "run").string() + "' --resume > '" + (d / "log").string() + "' 2>&1")
                        .c_str());
    ASSERT_TRUE(WIFEXITED(again) && WEXITSTATUS(again) == 0) << test::read_text(d / "log");
    const json::Value resumed = json::parse_file((d / "run" / "summary.json").string());
    ASSERT_NE(json::find(resumed, "dem"), nullptr);
    EXPECT_EQ(json::dump(resumed.at("dem")), json::dump(before.at("dem")));
    fs::remove_all(d);
}
