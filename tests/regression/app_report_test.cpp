// The report stage (report/report.hpp, `bedwave report DIR`) on a synthetic run directory:
// the synthetic profiles of tests/unit/compare_synthetic.hpp written as the dem stage writes
// them, compared by the compare library, then reported. Checks the sections and tables, that
// the HTML is self-contained (no src=, every href= an in-document '#' reference), that every
// figure exists (when gnuplot is on PATH), and the exit codes of `bedwave report`.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

#include "compare/analysis.hpp"
#include "compare/profiles.hpp"
#include "report/report.hpp"
#include "core/errors.hpp"
#include "core/h5.hpp"
#include "core/json.hpp"
#include "tests/unit/compare_synthetic.hpp"

using namespace bedwave;
namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

int run_cli(const std::string& args) {
    const std::string cmd = std::string(BEDWAVE_BINARY) + " " + args + " > /dev/null 2>&1";
    const int status = std::system(cmd.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// A run directory with summary.json and results.h5 as `bedwave run` with stages
// ["dem", "compare"] writes them (docs/outputs.md), from the synthetic profiles.
fs::path make_run_dir() {
    const fs::path d = fs::temp_directory_path() /
                       ("bedwave_report_" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    compare::test::Synthetic syn;
    syn.n = 120;
    syn.T_ratio_comp = 1.5;
    const compare::DemProfiles s = syn.build();
    const std::string h5 = (d / "results.h5").string();
    {
        H5Out out(h5);
        const std::string b = "/dem/profiles/";
        out.write(b + "z", s.z);
        auto put = [&](const std::string& name, const compare::ProfileField& f, double rel) {
            out.write(b + name, f.mean);
            std::vector<double> sd;
            for (double x : f.mean) sd.push_back(rel * std::fabs(x));
            out.write(b + name + "_std", sd);
        };
        put("phi", s.phi, 0.01);
        put("u_z", s.u_z, 0.1);
        put("T", s.T, 0.05);
        put("T_xx", s.T, 0.05);  // isotropic synthetic temperature
        put("T_yy", s.T, 0.05);
        put("T_zz", s.T, 0.05);
        put("sigma_xx", s.sigma_xx, 0.02);
        put("sigma_yy", s.sigma_yy, 0.02);
        put("sigma_zz", s.sigma_zz, 0.02);
        put("pressure", s.pressure, 0.02);
        put("g_contact", s.g_contact, 0.03);
        put("dudz", s.dudz, 0.2);
        put("dudz_over_sqrtT", s.dudz_over_sqrtT, 0.2);
        std::vector<int> br;
        for (std::size_t i = 0; i < s.size(); ++i) {
            const double r = s.dudz_over_sqrtT.mean[i];
            br.push_back(r < -0.02 ? -1 : (r > 0.02 ? 1 : 0));
        }
        out.write(b + "branch", br);
    }
    compare::CompareOptions opt;
    opt.restitution = 0.8;
    opt.g0_models = {"carnahan-starling", "bagnold"};
    const compare::CompareResult res = compare::analyse(compare::read_dem_profiles(h5), opt);
    {
        H5Out out(h5, H5Mode::ReadWrite);
        compare::write_compare(out, res);
    }
    json::Value sum = json::Value::object();
    sum["scene"] = "synthetic <&> \"wave\"";  // must come out escaped in the HTML
    sum["version"] = "test";
    sum["stages"] = json::Value::array();
    sum["stages"].push_back("dem");
    sum["stages"].push_back("compare");
    sum["dem"]["wave"]["present"] = true;
    sum["dem"]["wave"]["speed"] = 0.4;
    sum["dem"]["wave"]["amplitude"] = 0.2;
    sum["dem"]["wave"]["branches"]["compaction_points"] = 50;
    sum["stage_wall_s"]["dem"] = 1.5;
    sum["stage_wall_s"]["compare"] = 0.01;
    sum["compare"] = compare::compare_summary(res);
    json::write_file((d / "summary.json").string(), sum);
    return d;
}

}  // namespace

TEST(AppReport, SectionsTablesSelfContainedHtmlAndFigures) {
    const fs::path d = make_run_dir();
    const report::ReportResult r = report::write_report(d.string());
    const std::string md = slurp(d / "report.md");
    const std::string html = slurp(d / "report.html");
    ASSERT_FALSE(md.empty());
    ASSERT_FALSE(html.empty());
    for (const char* h : {"Run", "DEM wave", "Comparison with KTGM", "Figures"}) {
        EXPECT_NE(md.find(std::string("## ") + h + "\n"), std::string::npos) << h;
        // Headings carry the table-of-contents anchor: <h2 id="sec-N">.
        EXPECT_NE(html.find(std::string("\">") + h + "</h2>"), std::string::npos) << h;
    }
    // Tables: wave keys (nested ones flattened), stage wall times, metrics, fits.
    for (const char* cell : {"dem.wave.speed", "dem.wave.branches.compaction_points",
                             "median \\|rel err\\|", "chi2/dof", "carnahan-starling", "bagnold",
                             "mu_b_compute2", "phi_max fit (dilation)", "wall time / s"}) {
        EXPECT_NE(md.find(cell), std::string::npos) << cell;
    }
    EXPECT_NE(html.find("<th>median |rel err|</th>"), std::string::npos);
    // Escaping: the scene name's <&>" appear only escaped.
    EXPECT_NE(html.find("synthetic &lt;&amp;&gt; &quot;wave&quot;"), std::string::npos);
    EXPECT_EQ(html.find("synthetic <&>"), std::string::npos);
    // Self-contained: nothing loaded from elsewhere.
    EXPECT_EQ(html.find("src="), std::string::npos);
    for (std::size_t at = html.find("href="); at != std::string::npos;
         at = html.find("href=", at + 1)) {
        ASSERT_LT(at + 6, html.size());
        EXPECT_EQ(html[at + 6], '#') << html.substr(at, 40);
    }
    EXPECT_EQ(r.sections.size(), 4u);
    // A file with snapshot spreads only (no *_sem, as written before the jackknife) says so.
    if (r.gnuplot_found) {
        EXPECT_NE(md.find("error bars: snapshot standard deviation (no standard error in this "
                          "file)"),
                  std::string::npos);
    }

    if (std::system("command -v gnuplot > /dev/null 2>&1") != 0) {
        EXPECT_FALSE(r.gnuplot_found);
        EXPECT_NE(md.find("gnuplot was not found"), std::string::npos);
        GTEST_SKIP() << "gnuplot not on PATH: figure part skipped";
    }
    ASSERT_TRUE(r.gnuplot_found);
    // Every figure whose data the synthetic directory has.
    for (const char* f : {"profile_phi", "profile_u_z", "profile_T", "profile_pressure",
                          "normal_stresses", "temperature_tensor", "T_vs_phi", "pressure_vs_phi",
                          "reduced_pressure_vs_phi", "dudz_over_sqrtT", "rdf_factor_vs_phi",
                          "mu_s_over_sqrtT", "mu_b_over_sqrtT"}) {
        EXPECT_NE(std::find(r.figures.begin(), r.figures.end(), f), r.figures.end()) << f;
        EXPECT_TRUE(fs::exists(d / "figures" / (std::string(f) + ".svg"))) << f;
        EXPECT_TRUE(fs::exists(d / "figures" / (std::string(f) + ".png"))) << f;
        EXPECT_NE(md.find(std::string("figures/") + f + ".svg"), std::string::npos) << f;
    }
    // One inline <svg> per figure in the HTML.
    std::size_t n_svg = 0;
    for (std::size_t at = html.find("<svg"); at != std::string::npos; at = html.find("<svg", at + 1))
        ++n_svg;
    EXPECT_EQ(n_svg, r.figures.size());

    // The command line on the same directory: 0; a directory without summary.json: 2.
    EXPECT_EQ(run_cli("report " + d.string()), 0);
    const fs::path empty = d / "empty";
    fs::create_directories(empty);
    EXPECT_EQ(run_cli("report " + empty.string()), 2);
    EXPECT_THROW(report::write_report(empty.string()), InputError);
    fs::remove_all(d);
}

// Only what ran: a dem-only summary (no compare) has no comparison section and no /compare
// figures.
TEST(AppReport, OnlySectionsForWhatRan) {
    const fs::path d = fs::temp_directory_path() /
                       ("bedwave_report_min_" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    json::Value sum = json::Value::object();
    sum["scene"] = "minimal";
    sum["version"] = "test";
    json::write_file((d / "summary.json").string(), sum);
    const report::ReportResult r = report::write_report(d.string());
    const std::string md = slurp(d / "report.md");
    EXPECT_EQ(md.find("## Comparison with KTGM"), std::string::npos);
    EXPECT_EQ(md.find("## DEM wave"), std::string::npos);
    EXPECT_NE(md.find("## Run"), std::string::npos);
    EXPECT_TRUE(r.figures.empty());
    fs::remove_all(d);
}

// [report] formats = ["md"], png = false: no report.html, SVG figures only.
TEST(AppReport, FormatsAndPngOptions) {
    const fs::path d = make_run_dir();
    report::ReportOptions opt;
    opt.html = false;
    opt.png = false;
    const report::ReportResult r = report::write_report(d.string(), opt);
    EXPECT_TRUE(fs::exists(d / "report.md"));
    EXPECT_FALSE(fs::exists(d / "report.html"));
    if (r.gnuplot_found) {
        ASSERT_FALSE(r.figures.empty());
        for (const auto& f : r.figures) {
            EXPECT_TRUE(fs::exists(d / "figures" / (f + ".svg"))) << f;
            EXPECT_FALSE(fs::exists(d / "figures" / (f + ".png"))) << f;
        }
    }
    fs::remove_all(d);
}
