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
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

#include "closures/g0.hpp"
#include "closures/ktgm.hpp"
#include "compare/analysis.hpp"
#include "compare/profiles.hpp"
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

int run_cli(const std::string& args) {
    const std::string cmd = std::string(BEDWAVE_BINARY) + " " + args + " > /dev/null 2>&1";
    const int status = std::system(cmd.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// A run directory with summary.json and results.h5 as `bedwave run` with stages
// ["dem", "compare"] writes them (docs/outputs.md), from the synthetic profiles.
fs::path make_run_dir() {
    const fs::path d = fs::temp_directory_path() / ("bedwave_report_" + std::to_string(::getpid()));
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
    const std::string md = test::read_text(d / "report.md");
    const std::string html = test::read_text(d / "report.html");
    ASSERT_FALSE(md.empty());
    ASSERT_FALSE(html.empty());
    // Issue 14: the verdict first, the key/value tables of the run at the end.
    for (const char* h : {"Verdict", "Run", "DEM wave", "Comparison with KTGM",
                          "Profiles and more figures", "Tables"}) {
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
    // Self-contained: nothing loaded from elsewhere; the only links out of the page are the
    // tables' CSV files beside the figures (issue 14), and they exist.
    EXPECT_EQ(html.find("src="), std::string::npos);
    for (std::size_t at = html.find("href="); at != std::string::npos;
         at = html.find("href=", at + 1)) {
        ASSERT_LT(at + 6, html.size());
        if (html[at + 6] == '#') continue;
        const std::string target = html.substr(at + 6, html.find('"', at + 6) - at - 6);
        EXPECT_EQ(target.rfind("figures/", 0), 0u) << target;
        EXPECT_EQ(fs::path(target).extension(), ".csv") << target;
        EXPECT_TRUE(fs::exists(d / target)) << target;
    }
    const std::vector<std::string> want =
        r.gnuplot_found
            ? std::vector<std::string>{"Verdict",
                                       "The wave",
                                       "KTGM on the branches",
                                       "Comparison with KTGM",
                                       "Profiles and more figures",
                                       "DEM wave",
                                       "Run",
                                       "Tables"}
            : std::vector<std::string>{
                  "Verdict", "Comparison with KTGM", "Profiles and more figures", "DEM wave", "Run",
                  "Tables"};
    EXPECT_EQ(r.sections, want);
    // A file with snapshot spreads only (no *_sem, as written before the jackknife) says so.
    if (r.gnuplot_found) {
        EXPECT_NE(md.find("snapshot standard deviation (no standard error in this file)"),
                  std::string::npos);
    }

    if (std::system("command -v gnuplot > /dev/null 2>&1") != 0) {
        EXPECT_FALSE(r.gnuplot_found);
        EXPECT_NE(md.find("gnuplot was not found"), std::string::npos);
        GTEST_SKIP() << "gnuplot not on PATH: figure part skipped";
    }
    ASSERT_TRUE(r.gnuplot_found);
    // Every figure whose data the synthetic directory has.
    for (const char* f :
         {"profile_phi", "profile_u_z", "profile_T", "profile_pressure", "normal_stresses",
          "temperature_tensor", "T_vs_phi", "pressure_vs_phi", "reduced_pressure_vs_phi",
          "dudz_over_sqrtT", "rdf_factor_vs_phi", "mu_s_over_sqrtT", "mu_b_over_sqrtT"}) {
        EXPECT_NE(std::find(r.figures.begin(), r.figures.end(), f), r.figures.end()) << f;
        EXPECT_TRUE(fs::exists(d / "figures" / (std::string(f) + ".svg"))) << f;
        EXPECT_TRUE(fs::exists(d / "figures" / (std::string(f) + ".png"))) << f;
        EXPECT_NE(md.find(std::string("figures/") + f + ".svg"), std::string::npos) << f;
    }
    // One inline <svg> per figure in the HTML.
    std::size_t n_svg = 0;
    for (std::size_t at = html.find("<svg"); at != std::string::npos;
         at = html.find("<svg", at + 1))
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
    const fs::path d =
        fs::temp_directory_path() / ("bedwave_report_min_" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    json::Value sum = json::Value::object();
    sum["scene"] = "minimal";
    sum["version"] = "test";
    json::write_file((d / "summary.json").string(), sum);
    const report::ReportResult r = report::write_report(d.string());
    const std::string md = test::read_text(d / "report.md");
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

namespace {

// Cells of the <table> that follows `at` in html (entities undone), header row first.
std::vector<std::vector<std::string>> html_table_at(const std::string& html, std::size_t at) {
    std::vector<std::vector<std::string>> rows;
    const std::size_t begin = html.find("<table>", at), end = html.find("</table>", begin);
    if (begin == std::string::npos || end == std::string::npos) return rows;
    auto unescape = [](std::string v) {
        const std::pair<const char*, const char*> ents[] = {
            {"&lt;", "<"}, {"&gt;", ">"}, {"&quot;", "\""}, {"&#39;", "'"}, {"&amp;", "&"}};
        for (const auto& [e, c] : ents)
            for (std::size_t p = v.find(e); p != std::string::npos; p = v.find(e, p + 1))
                v.replace(p, std::string(e).size(), c);
        return v;
    };
    for (std::size_t r = html.find("<tr>", begin); r != std::string::npos && r < end;
         r = html.find("<tr>", r + 1)) {
        const std::size_t re = html.find("</tr>", r);
        std::vector<std::string> row;
        for (std::size_t c = html.find("<t", r + 4); c != std::string::npos && c < re;
             c = html.find("<t", c + 1)) {
            const std::size_t open = html.find('>', c) + 1;
            const std::size_t close = html.find("</t", open);
            row.push_back(unescape(html.substr(open, close - open)));
            c = close;
        }
        rows.push_back(std::move(row));
    }
    return rows;
}

// RFC 4180 rows of a CSV file.
std::vector<std::vector<std::string>> csv_rows(const std::string& text) {
    std::vector<std::vector<std::string>> rows(1);
    std::string cell;
    bool quoted = false;
    for (std::size_t i = 0; i < text.size(); ++i) {
        const char c = text[i];
        if (quoted) {
            if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
                cell += '"';
                ++i;
            } else if (c == '"') {
                quoted = false;
            } else {
                cell += c;
            }
        } else if (c == '"') {
            quoted = true;
        } else if (c == ',') {
            rows.back().push_back(std::move(cell));
            cell.clear();
        } else if (c == '\n') {
            rows.back().push_back(std::move(cell));
            cell.clear();
            rows.emplace_back();
        } else {
            cell += c;
        }
    }
    if (rows.back().empty()) rows.pop_back();
    return rows;
}

// Index blocks of a figure's .dat: label -> (x, y) pairs.
std::vector<std::pair<std::string, std::vector<std::pair<double, double>>>> dat_blocks(
    const std::string& text) {
    std::vector<std::pair<std::string, std::vector<std::pair<double, double>>>> out;
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line)) {
        if (line.rfind("# ", 0) == 0) {
            out.push_back({line.substr(2), {}});
        } else if (!line.empty() && !out.empty()) {
            std::istringstream l(line);
            double x = 0, y = 0;
            l >> x >> y;
            out.back().second.push_back({x, y});
        }
    }
    return out;
}

}  // namespace

// Issue 14 on the synthetic run directory with standard errors: the verdict table holds the
// numbers of summary.json rounded to their errors, every table's CSV has the cells of its
// HTML table, the ids of the whole page are unique, and the KTGM curves of the branch figures
// are the closures at their points.
TEST(AppReport, HeadlineCsvTablesUniqueIdsAndKtgmCurves) {
    const fs::path d = make_run_dir();
    json::Value sum = json::parse_file((d / "summary.json").string());
    const std::pair<const char*, std::pair<double, double>> est[] = {
        {"speed", {0.40912, 0.0023}},
        {"amplitude", {0.2034, 0.0011}},
        {"phi_plateau", {0.61056, 0.00146}}};
    for (const auto& [k, vs] : est) {
        sum["dem"]["estimates"][k]["value"] = vs.first;
        sum["dem"]["estimates"][k]["sem"] = vs.second;
    }
    json::write_file((d / "summary.json").string(), sum);
    const report::ReportResult r = report::write_report(d.string());
    EXPECT_TRUE(r.reference_problems.empty());
    for (const auto& p : r.reference_problems) ADD_FAILURE() << p;
    ASSERT_FALSE(r.sections.empty());
    EXPECT_EQ(r.sections.front(), "Verdict");
    EXPECT_EQ(r.sections.back(), "Tables");
    const std::string html = test::read_text(d / "report.html");
    // The headline numbers are summary.json's, rounded to their errors.
    const auto verdict = html_table_at(html, html.find("id=\"tab-verdict\""));
    ASSERT_GE(verdict.size(), 4u);
    EXPECT_EQ(verdict[1][1], "0.4091 ± 0.0023");
    EXPECT_EQ(verdict[2][1], "0.2034 ± 0.0011");
    EXPECT_EQ(verdict[3][1], "0.6106 ± 0.0015");
    for (std::size_t i = 0; i < 3; ++i) {
        const auto& e = sum["dem"]["estimates"][est[i].first];
        EXPECT_EQ(verdict[i + 1][1], with_error(e["value"].get<double>(), e["sem"].get<double>()));
    }
    // Every CSV equals its table, cell by cell; every table of the page has one.
    std::size_t tables = 0;
    for (const auto& entry : fs::directory_iterator(d / "figures")) {
        if (entry.path().extension() != ".csv") continue;
        const std::string name = entry.path().stem().string();
        const std::size_t at = html.find("id=\"tab-" + name + "\"");
        ASSERT_NE(at, std::string::npos) << name;
        EXPECT_EQ(csv_rows(test::read_text(entry.path())), html_table_at(html, at)) << name;
        ++tables;
    }
    std::size_t in_page = 0;
    for (std::size_t at = html.find("<table>"); at != std::string::npos;
         at = html.find("<table>", at + 1))
        ++in_page;
    EXPECT_EQ(tables, in_page);
    EXPECT_GE(tables, 5u);
    // Non-headline tables are collapsed at the end.
    EXPECT_GT(html.find("<details id=\"tab-ktgm_relative_errors\">"), html.find(">Tables</h2>"));
    // Unique ids across the whole page (gnuplot writes the same ids into every SVG).
    std::set<std::string> ids;
    for (const char* q : {"\"", "'"}) {
        const std::string pat = std::string(" id=") + q;
        for (std::size_t at = html.find(pat); at != std::string::npos;
             at = html.find(pat, at + 1)) {
            const std::size_t b = at + pat.size(), e = html.find(q, b);
            EXPECT_TRUE(ids.insert(html.substr(b, e - b)).second) << html.substr(b, e - b);
        }
    }
    EXPECT_GT(ids.size(), 100u);
    if (!r.gnuplot_found) GTEST_SKIP() << "gnuplot not on PATH: figure part skipped";
    // The KTGM curves: p_s at the measured (phi, T) of each compaction point, and the EOS
    // factor 1 + 2(1+e) phi g0(phi) on its grid, from the closures (e = 0.8 in make_run_dir).
    const H5In in((d / "results.h5").string());
    const auto cphi = in.read("/compare/compaction/phi"), cT = in.read("/compare/compaction/T");
    closures::KtgmParams kp;
    kp.restitution = 0.8;
    kp.g0 = closures::G0Kind::CarnahanStarling;
    bool seen_p = false, seen_eos = false;
    for (const auto& [label, pts] :
         dat_blocks(test::read_text(d / "figures" / "pressure_vs_phi.dat"))) {
        if (label != "KTGM carnahan-starling") continue;  // the compaction curve (keyed)
        seen_p = true;
        ASSERT_EQ(pts.size(), cphi.size());
        for (const auto& [x, y] : pts) {
            const auto j = static_cast<std::size_t>(std::min_element(cphi.begin(), cphi.end(),
                                                                     [&](double a, double b) {
                                                                         return std::fabs(a - x) <
                                                                                std::fabs(b - x);
                                                                     }) -
                                                    cphi.begin());
            EXPECT_NEAR(y, closures::pressure(cphi[j], cT[j], kp), 1e-5 * std::fabs(y)) << x;
        }
    }
    for (const auto& [label, pts] :
         dat_blocks(test::read_text(d / "figures" / "reduced_pressure_vs_phi.dat"))) {
        if (label != "KTGM carnahan-starling") continue;
        seen_eos = true;
        ASSERT_GT(pts.size(), 50u);
        for (const auto& [x, y] : pts)
            EXPECT_NEAR(y, 1.0 + 2.0 * 1.8 * x * closures::g0(kp.g0, x, kp.phi_max), 1e-5 * y) << x;
    }
    EXPECT_TRUE(seen_p);
    EXPECT_TRUE(seen_eos);
    fs::remove_all(d);
}
