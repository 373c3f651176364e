// The sweep report (report/report.hpp): DIR/report.{html,md} for a sweep directory
// DIR/<i>_<label>/ (each a run directory with summary.json and results.h5). The points come from
// DIR/sweep.json (pipeline/sweep_runner.hpp: points[] with index, label, dir, status, failure) when
// it exists, else from the subdirectories holding a summary.json (sorted by their numeric
// prefix). Sections: Sweep (the runner's numbers), Points (one row per point: status, phi_avg,
// DEM wave, branch means, tfm-stage wave, closed-loop outcome of plain KTGM; a link to the
// point's report, or to
// its summary.json when it has none), Figures across the points (the paper's comparison figures
// with every point: T and Tr(sigma)/3 vs phi by branch, Tr(sigma)/(3 phi T), mu_s/sqrt(T),
// mu_b/sqrt(T) (both estimates), DEM amplitude and plateau phi vs phi_avg with the two-fluid
// and closed-loop values where present). Every number comes from a point's summary.json or
// results.h5.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include "compare/analysis.hpp"
#include "compare/profiles.hpp"
#include "core/errors.hpp"
#include "core/format.hpp"
#include "core/scene.hpp"
#include "report/headline.hpp"
#include "report/report_doc.hpp"

namespace bedwave::report {

using namespace detail;

namespace {

struct Point {
    long index = -1;
    std::string label, dir, status, failure;
    json::Value summary;  // null when the point has no summary.json
    std::optional<H5In> h5;
    double phi_avg = std::nan("");
    std::string legend;  // the point's name in the figures' keys
};

long numeric_prefix(const std::string& name) {
    char* end = nullptr;
    const long v = std::strtol(name.c_str(), &end, 10);
    return end != name.c_str() && *end == '_' ? v : -1;
}

std::vector<Point> find_points(const fs::path& d, json::Value* sweep) {
    std::vector<Point> pts;
    if (fs::exists(d / "sweep.json")) {
        *sweep = json::parse_file((d / "sweep.json").string());
        if (const json::Value* arr = json::find(*sweep, "points"); arr && arr->is_array()) {
            for (const auto& p : *arr) {
                Point q;
                if (const json::Value* v = json::find(p, "index"); v && v->is_number())
                    q.index = static_cast<long>(v->get<double>());
                if (const json::Value* v = json::find(p, "label"); v && v->is_string())
                    q.label = v->get<std::string>();
                if (const json::Value* v = json::find(p, "dir"); v && v->is_string())
                    q.dir = v->get<std::string>();
                if (const json::Value* v = json::find(p, "status"); v && v->is_string())
                    q.status = v->get<std::string>();
                if (const json::Value* v = json::find(p, "failure"); v && v->is_string())
                    q.failure = v->get<std::string>();
                if (!q.dir.empty()) pts.push_back(std::move(q));
            }
        }
    }
    if (pts.empty() && fs::is_directory(d)) {
        for (const auto& e : fs::directory_iterator(d)) {
            if (!e.is_directory() || !fs::exists(e.path() / "summary.json")) continue;
            Point q;
            q.dir = e.path().filename().string();
            q.index = numeric_prefix(q.dir);
            const auto us = q.dir.find('_');
            q.label = us == std::string::npos ? q.dir : q.dir.substr(us + 1);
            q.status = "(no sweep.json)";
            pts.push_back(std::move(q));
        }
        std::sort(pts.begin(), pts.end(), [](const Point& a, const Point& b) {
            return a.index != b.index ? a.index < b.index : a.dir < b.dir;
        });
    }
    return pts;
}

void load(const fs::path& d, Point& p) {
    const fs::path pd = d / p.dir;
    if (fs::exists(pd / "summary.json"))
        p.summary = json::parse_file((pd / "summary.json").string());
    if (fs::exists(pd / "results.h5")) {
        try {
            p.h5.emplace((pd / "results.h5").string());
        } catch (const std::exception&) {
            p.h5.reset();  // an unreadable file (a point still running): no data from it
        }
    }
    // phi_avg: the point's effective scene (results.h5 attribute), else its box average.
    if (p.h5) {
        try {
            const std::string text = compare::read_scene_text((pd / "results.h5").string());
            if (!text.empty()) p.phi_avg = parse_scene_string(text, {}, p.dir).box.phi_avg;
        } catch (const std::exception&) {
        }
    }
    if (!std::isfinite(p.phi_avg) && p.summary.is_object())
        if (const json::Value* v = json::find_path(p.summary, "dem.box_average.phi"))
            p.phi_avg = json::number_or_nan(*v);
}

std::string vs_text(const Measured& m) {
    return with_error(m.value, m.sem);
}

std::string path_text(const json::Value& s, const char* path) {
    const json::Value* v = s.is_object() ? json::find_path(s, path) : nullptr;
    return v ? value_text(*v) : "";
}

double path_number(const json::Value& s, const char* path) {
    const json::Value* v = s.is_object() ? json::find_path(s, path) : nullptr;
    return v && (v->is_number() || v->is_null()) ? json::number_or_nan(*v) : std::nan("");
}

// The stress analyses of every point side by side (compare/stress_analyses.hpp): the paper's
// case (i) compares (sigma_zz - sigma_xx)/(Tr(sigma)/3) between ideal and realistic particles
// (cases/paper/ideal.toml), its cohesion section the tensile strength between Bond numbers
// (cases/paper/bos.toml). Nothing when no point has them.
void add_stress_points(const std::vector<Point>& pts, std::vector<Section>& secs) {
    auto cell = [](const json::Value& sm, const std::string& path) {
        if (!sm.is_object()) return std::string();
        const Measured m = measured(sm, path);
        return m.known() ? with_error(m.value, m.sem) : std::string();
    };
    auto applies = [](const json::Value& sm, const char* path) {
        const json::Value* v = sm.is_object() ? json::find_path(sm, path) : nullptr;
        return v && v->is_boolean() && v->get<bool>();
    };
    const std::string Q = "compare.burnett.normalised_difference.compaction";
    Table t{
        {"index", "label", "e", "du_x/dy", "Bo", "(sigma_zz - sigma_xx)/(Tr(sigma)/3) compaction",
         "log10 measured/Burnett", "|xx - yy|/|zz - xx| compaction", "mu_shear", "tensile strength",
         "log10 Rumpf/measured"},
        {}};
    // The compaction-branch normalised difference at the lowest and the highest e.
    const Point *lo = nullptr, *hi = nullptr;
    for (const Point& p : pts) {
        const json::Value& sm = p.summary;
        if (!applies(sm, "compare.burnett.applies")) continue;
        const double e = path_number(sm, "compare.restitution");
        const bool sheared = applies(sm, "compare.normal_stresses.shear.applies");
        const bool cohesive = applies(sm, "compare.tensile.applies");
        t.rows.push_back(
            {p.index >= 0 ? std::to_string(p.index) : "", p.label, rounded(e, 3),
             sheared ? rounded(path_number(sm, "compare.normal_stresses.shear.shear_rate"), 3)
                     : "0",
             cohesive ? rounded(path_number(sm, "compare.tensile.bond_number"), 3) : "0",
             cell(sm, Q), cell(sm, "compare.burnett.log10_ratio_of_maxima"),
             cell(sm, "compare.normal_stresses.xx_yy_over_zz_xx.compaction"),
             sheared ? cell(sm, "compare.normal_stresses.shear.mean_mu_shear") : "",
             cohesive ? cell(sm, "compare.tensile.measured") : "",
             cohesive ? cell(sm, "compare.tensile.log10_ratio") : ""});
        if (!measured(sm, Q).known() || !std::isfinite(e)) continue;
        if (!lo || e < path_number(lo->summary, "compare.restitution")) lo = &p;
        if (!hi || e > path_number(hi->summary, "compare.restitution")) hi = &p;
    }
    if (t.rows.empty()) return;
    Section s{"Stress analyses across the points", {}};
    std::string text =
        "The appendix's normal-stress analyses and the tensile strength of each point "
        "(compare.burnett, compare.normal_stresses, compare.tensile of its summary.json; ± "
        "standard errors; a blank where the analysis does not apply).";
    if (lo && hi && lo != hi &&
        path_number(lo->summary, "compare.restitution") <
            path_number(hi->summary, "compare.restitution")) {
        const Measured a = measured(lo->summary, Q), b = measured(hi->summary, Q);
        const Measured d{b.value - a.value, std::hypot(a.sem, b.sem)};
        text += " (sigma_zz - sigma_xx)/(Tr(sigma)/3) on the compaction branch is " + vs_text(a) +
                " at e = " + rounded(path_number(lo->summary, "compare.restitution"), 3) +
                " (point " + lo->label + ") and " + vs_text(b) +
                " at e = " + rounded(path_number(hi->summary, "compare.restitution"), 3) +
                " (point " + hi->label + "): ";
        text += !std::isfinite(d.sem) || !(d.sem > 0.0)
                    ? "they differ by " + vs_text(d) + "; without standard errors not judged."
                : d.differs_from(0.0)
                    ? "they differ by " + vs_text(d) +
                          " beyond two standard errors, so here the normal-stress difference "
                          "depends on the inelasticity."
                    : "they agree within two standard errors (difference " + vs_text(d) +
                          "): no dependence on the inelasticity is resolved, as the paper "
                          "found ('not a strong function of inelasticity').";
    }
    s.text(text);
    s.add(std::move(t), "sweep_stress_analyses", "Stress analyses of every point", true);
    secs.push_back(std::move(s));
}

std::string point_name(const Point& p) {
    return p.legend;
}

// Per point: branch split of a /dem/profiles field against phi.
void by_branch(const Point& p, const std::string& field, Figure& f, bool reduced = false) {
    if (!p.h5) return;
    const H5Reader h{&*p.h5};
    const auto phi = h.get("/dem/profiles/phi"), br = h.get("/dem/profiles/branch");
    auto y = h.get("/dem/profiles/" + field);
    if (reduced) {
        const auto T = h.get("/dem/profiles/T");
        if (T.size() != y.size() || phi.size() != y.size()) return;
        for (std::size_t i = 0; i < y.size(); ++i) y[i] /= phi[i] * T[i];
    }
    if (phi.size() != y.size() || br.size() != y.size()) return;
    // The standard error of the field as its error bar (not for the derived reduced pressure).
    const auto sem = reduced ? std::vector<double>{} : h.get("/dem/profiles/" + field + "_sem");
    const bool bars = sem.size() == y.size();
    Series c{point_name(p) + " compaction", {}, {}, {}, false},
        dl{point_name(p) + " dilation", {}, {}, {}, false};
    for (std::size_t i = 0; i < y.size(); ++i) {
        Series& s = br[i] < -0.5 ? c : dl;
        if (std::abs(br[i]) < 0.5) continue;
        s.x.push_back(phi[i]);
        s.y.push_back(y[i]);
        if (bars) s.err.push_back(sem[i]);
    }
    f.series.push_back(std::move(c));
    f.series.push_back(std::move(dl));
}

// Per point: /compare/<branch>/<field> against /compare/<branch>/phi.
void compare_field(const Point& p, const std::string& branch, const std::string& field,
                   const std::string& label, Figure& f) {
    if (!p.h5) return;
    const H5Reader h{&*p.h5};
    const std::string g = "/compare/" + branch;
    auto y = h.get(g + "/" + field);
    if (field.find("mu_") == 0) {
        // Viscosity estimates only where they are conditioned (compare/analysis.hpp), and below
        // phi = 0.6: at the plateau the stress grows without bound while du_z/dz stays finite
        // and the few points there would set the scale of the whole figure.
        y = compare::mask_ill_conditioned(std::move(y), h.get(g + "/dudz_over_sqrtT"));
        const auto phi = h.get(g + "/phi");
        for (std::size_t i = 0; i < y.size() && i < phi.size(); ++i) {
            if (!(phi[i] <= 0.6)) y[i] = std::nan("");
        }
    }
    f.series.push_back({point_name(p) + " " + label, h.get(g + "/phi"), std::move(y), {}, false});
}

}  // namespace

bool is_sweep_dir(const std::string& dir) {
    const fs::path d(dir);
    if (!fs::is_directory(d) || fs::exists(d / "summary.json")) return false;
    if (fs::exists(d / "sweep.json")) return true;
    for (const auto& e : fs::directory_iterator(d))
        if (e.is_directory() && fs::exists(e.path() / "summary.json")) return true;
    return false;
}

ReportResult write_sweep_report(const std::string& dir, const ReportOptions& options) {
    const fs::path d(dir);
    json::Value sweep;
    std::vector<Point> pts = find_points(d, &sweep);
    if (pts.empty()) {
        throw InputError("report dir", '"' + dir + '"',
                         "a run directory with summary.json, or a sweep directory with "
                         "sweep.json or <i>_<label>/summary.json points");
    }
    for (Point& p : pts) load(d, p);
    {
        double lo = INFINITY, hi = -INFINITY;
        for (const Point& p : pts)
            if (std::isfinite(p.phi_avg)) {
                lo = std::min(lo, p.phi_avg);
                hi = std::max(hi, p.phi_avg);
            }
        // The legend name of a point: its phi_avg, or its label when the sweep varies
        // something else (four points at one phi_avg named "phi_avg = 0.44" name nothing).
        const bool by_label = !(hi - lo > 1e-9);
        for (Point& p : pts)
            p.legend =
                by_label && !p.label.empty() ? p.label : "phi_avg = " + rounded(p.phi_avg, 4);
    }
    ReportResult res;
    res.points = pts.size();
    std::vector<Section> secs;
    std::string scene = "(sweep)";
    if (const json::Value* s = json::find(sweep, "scene"))
        scene = value_text(*s);
    else if (pts.front().summary.is_object() && json::find(pts.front().summary, "scene"))
        scene = value_text(pts.front().summary.at("scene"));
    {
        Section s{"Sweep", {}};
        Table t{{"key", "value"}, {}};
        t.rows.push_back({"directory", dir});
        t.rows.push_back({"points", std::to_string(pts.size())});
        if (sweep.is_object()) {
            for (const char* k : {"scene", "runner", "workers", "wall_s"})
                if (json::find(sweep, k)) t.rows.push_back({k, value_text(sweep.at(k))});
            if (const json::Value* c = json::find(sweep, "counts")) flatten(*c, "counts", t);
        } else {
            t.rows.push_back({"sweep.json", "absent: points found by scanning subdirectories"});
        }
        s.add(std::move(t), "sweep", "Sweep", true);
        secs.push_back(std::move(s));
    }
    {
        Section s{"Points", {}};
        s.text(
            "One row per point (values from the point's summary.json; compaction/dilation "
            "ratios at equal phi, the median over the branch's points and the geometric mean over "
            "the middle half of its phi range; closed loop: the first plain-KTGM set ktgm_<g0> "
            "started from the DEM profile).");
        Table t{
            {"index", "label", "status", "phi_avg", "DEM wave", "amplitude", "plateau phi", "speed",
             "waves in box", "T comp/dil", "Tr(sigma)/3 comp/dil", "T comp/dil mid-branch",
             "Tr(sigma)/3 comp/dil mid-branch", "median mu_b/sqrt(T) compaction",
             "median mu_s/sqrt(T) dilation", "TFM wave", "TFM amplitude", "closed loop"},
            {}};
        for (const Point& p : pts) {
            const json::Value& sm = p.summary;
            std::string closed;
            if (const json::Value* sets =
                    sm.is_object() ? json::find_path(sm, "compare.closed_loop.sets") : nullptr) {
                for (const auto& [name, sv] : sets->items()) {
                    if (name.rfind("ktgm_", 0) != 0) continue;
                    const json::Value* r = json::find_path(sv, "runs.dem_profile");
                    if (!r) continue;
                    closed = name + ": wave " + value_text(r->at("present")) + ", L1 " +
                             rounded(number_at(*r, "l1"), 4);
                    break;
                }
            }
            std::string status = p.status;
            if (!p.failure.empty()) status += ": " + p.failure;
            t.rows.push_back(
                {p.index >= 0 ? std::to_string(p.index) : "", p.label, status,
                 rounded(p.phi_avg, 4), path_text(sm, "dem.wave.present"),
                 rounded(path_number(sm, "dem.wave.amplitude"), 4),
                 rounded(path_number(sm, "dem.wave.phi_plateau"), 4),
                 rounded(path_number(sm, "dem.wave.speed"), 4),
                 path_text(sm, "dem.wave.waves_in_box"),
                 rounded(path_number(
                             sm, "compare.branches.compaction.compaction_over_dilation.T_median"),
                         4),
                 rounded(
                     path_number(
                         sm,
                         "compare.branches.compaction.compaction_over_dilation.pressure_median"),
                     4),
                 rounded(
                     path_number(sm, "compare.branches.compaction.compaction_over_dilation.band_T"),
                     4),
                 rounded(path_number(sm,
                                     "compare.branches.compaction.compaction_over_dilation.band_"
                                     "pressure"),
                         4),
                 rounded(path_number(sm, "compare.branches.compaction.median_mu_b_over_sqrtT"), 4),
                 rounded(path_number(sm, "compare.branches.dilation.median_mu_s_over_sqrtT"), 4),
                 path_text(sm, "tfm.wave.present"),
                 rounded(path_number(sm, "tfm.wave.amplitude"), 4), closed});
        }
        s.add(std::move(t), "sweep_points", "Points of the sweep", true);
        for (const Point& p : pts) {
            const fs::path pd = d / p.dir;
            const std::string label =
                "point " + (p.index >= 0 ? std::to_string(p.index) : p.dir) + " (" + p.label + ")";
            if (fs::exists(pd / "report.html")) {
                s.link(label + ": report", p.dir + "/report.html");
            } else if (fs::exists(pd / "summary.json")) {
                s.link(label + ": summary.json (no report; run `bedwave report " + p.dir + "`)",
                       p.dir + "/summary.json");
            } else {
                s.text(label + ": no summary.json (" + p.status + ")");
            }
        }
        secs.push_back(std::move(s));
    }
    add_stress_points(pts, secs);
    FigureSink sink = make_sink(d, options.png, &res);
    {
        Section s{"Figures across the points", {}};
        if (!sink.gnuplot_found)
            s.text(
                "gnuplot was not found on PATH: no figures (install gnuplot and run "
                "`bedwave report DIR` again).");
        Figure T{"sweep_T_vs_phi", "T vs phi by branch, every point", "phi", "T", {}};
        Figure P{"sweep_pressure_vs_phi",
                 "Tr(sigma)/3 vs phi by branch, every point",
                 "phi",
                 "Tr(sigma)/3",
                 {}};
        Figure R{"sweep_reduced_pressure_vs_phi",
                 "Tr(sigma)/(3 phi T) vs phi by branch, every point",
                 "phi",
                 "Tr(sigma)/(3 phi T)",
                 {}};
        Figure MS{
            "sweep_mu_s_over_sqrtT",
            "mu_s/sqrt(T) vs phi by branch, every point (phi <= 0.6, |du_z/dz|/sqrt(T) >= 0.1)",
            "phi",
            "mu_s/sqrt(T)",
            {}};
        Figure MB{"sweep_mu_b_over_sqrtT",
                  "mu_b/sqrt(T) vs phi, compaction ([compute], [compute2]), every point (phi <= "
                  "0.6, |rate| >= 0.1)",
                  "phi",
                  "mu_b/sqrt(T)",
                  {}};
        MS.range_from_values = MB.range_from_values = true;
        // The reduced pressure spans 1 (dilute dilation) to 1e4 (the plateau): log axis.
        R.logscale_y = true;
        for (const Point& p : pts) {
            by_branch(p, "T", T);
            by_branch(p, "pressure", P);
            by_branch(p, "pressure", R, true);
            compare_field(p, "compaction", "mu_s_over_sqrtT", "compaction", MS);
            compare_field(p, "dilation", "mu_s_over_sqrtT", "dilation", MS);
            compare_field(p, "compaction", "mu_b_over_sqrtT", "[compute]", MB);
            compare_field(p, "compaction", "mu_b2_over_sqrtT", "[compute2]", MB);
        }
        for (const Figure* f : {&T, &P, &R, &MS, &MB}) sink.add(s, *f);
        // Wave numbers against phi_avg: DEM, the tfm stage, and the closed loop's plain sets.
        for (const auto& [key, label] :
             {std::pair{"amplitude", "amplitude"}, std::pair{"phi_plateau", "plateau phi"}}) {
            Figure f{std::string("sweep_") + key + "_vs_phi_avg",
                     std::string("wave ") + label + " vs phi_avg",
                     "phi_avg",
                     label,
                     {}};
            Series dem{"DEM", {}, {}, {}, true}, tfm{"two-fluid (tfm stage)", {}, {}, {}, true};
            std::vector<Series> closed;
            for (const Point& p : pts) {
                if (!p.summary.is_object() || !std::isfinite(p.phi_avg)) continue;
                const double yd = path_number(p.summary, (std::string("dem.wave.") + key).c_str());
                if (std::isfinite(yd)) {
                    dem.x.push_back(p.phi_avg);
                    dem.y.push_back(yd);
                }
                const double yt = path_number(p.summary, (std::string("tfm.wave.") + key).c_str());
                if (std::isfinite(yt)) {
                    tfm.x.push_back(p.phi_avg);
                    tfm.y.push_back(yt);
                }
                const json::Value* sets = json::find_path(p.summary, "compare.closed_loop.sets");
                if (!sets) continue;
                for (const auto& [name, sv] : sets->items()) {
                    const json::Value* r = json::find_path(sv, "runs.dem_profile");
                    if (!r) continue;
                    const double y = number_at(*r, key);
                    if (!std::isfinite(y)) continue;
                    auto it = std::find_if(closed.begin(), closed.end(), [&](const Series& c) {
                        return c.label == "closed loop " + name;
                    });
                    if (it == closed.end()) {
                        closed.push_back({"closed loop " + name, {}, {}, {}, true});
                        it = closed.end() - 1;
                    }
                    it->x.push_back(p.phi_avg);
                    it->y.push_back(y);
                }
            }
            f.series.push_back(std::move(dem));
            f.series.push_back(std::move(tfm));
            for (auto& c : closed) f.series.push_back(std::move(c));
            sink.add(s, f);
        }
        secs.push_back(std::move(s));
    }
    // The sweep's name without a point's label ("paper-vfs[box.phi_avg=0.36]" -> "paper-vfs").
    write_document(d, "bedwave sweep report: " + scene.substr(0, scene.find('[')), secs, sink,
                   options, res);
    return res;
}

}  // namespace bedwave::report
