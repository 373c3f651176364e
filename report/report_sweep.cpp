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
    // Its wave pattern stood still (dem.wave.travelling = false): a bed at rest, kept out of
    // the figures and the branch comparison of wave numbers.
    bool at_rest = false;
};

// box.phi_avg of the effective scene stored in results.h5 (attribute "scene"), NaN when the
// file has none or it does not parse.
double stored_phi_avg(const fs::path& h5, const std::string& name) {
    try {
        const std::string text = compare::read_scene_text(h5.string());
        if (!text.empty()) return parse_scene_string(text, {}, name).box.phi_avg;
    } catch (const std::exception&) {
    }
    return std::nan("");
}

// A two-fluid continuation branch from another run directory (ReportOptions::branches).
struct ExternalBranch {
    std::string name;  // the directory's name
    double phi_avg = std::nan("");
    std::vector<double> lambda, amplitude, speed, phi_plateau;
    std::vector<double> stable;      // 1 stable, 0 unstable, -1 not computed (per point)
    double lambda_c = std::nan("");  // the Hopf point (summary tfm.stability), NaN if absent
};

ExternalBranch load_branch(const std::string& dir) {
    const fs::path d(dir), h5 = d / "results.h5";
    ExternalBranch b;
    b.name = d.filename().empty() ? d.parent_path().filename().string() : d.filename().string();
    if (fs::exists(h5)) {
        const H5In in(h5.string());
        const H5Reader h{&in};
        b.lambda = h.get("/tfm/continuation/lambda");
        b.amplitude = h.get("/tfm/continuation/amplitude");
        b.speed = h.get("/tfm/continuation/speed");
        b.phi_plateau = h.get("/tfm/continuation/phi_plateau");
        b.stable = h.get("/tfm/continuation/stable");
    }
    if (fs::exists(d / "summary.json")) {
        try {
            const json::Value sm = json::parse_file((d / "summary.json").string());
            if (const json::Value* v = json::find_path(sm, "tfm.stability.lambda_critical"))
                b.lambda_c = json::number_or_nan(*v);
        } catch (const std::exception&) {
        }
    }
    if (b.lambda.empty() || b.lambda.size() != b.amplitude.size()) {
        throw InputError("--branches", '"' + dir + '"',
                         "a run directory whose results.h5 has /tfm/continuation (a scene with "
                         "the \"continuation\" stage that found a branch)");
    }
    b.phi_avg = stored_phi_avg(h5, dir);
    return b;
}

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
    if (const json::Value* dem = p.summary.is_object() ? json::find(p.summary, "dem") : nullptr)
        p.at_rest = !standing_pattern(*dem).empty();
    if (fs::exists(pd / "results.h5")) {
        try {
            p.h5.emplace((pd / "results.h5").string());
        } catch (const std::exception&) {
            p.h5.reset();  // an unreadable file (a point still running): no data from it
        }
    }
    // phi_avg: the point's effective scene (results.h5 attribute), else its box average.
    if (p.h5) p.phi_avg = stored_phi_avg(pd / "results.h5", p.dir);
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

// "u of n" realizations averaged, with the number of waves of each one left out
// (dem.wave.per_realization; older summaries: realizations_used and realizations_excluded).
std::string realizations_text(const json::Value& s) {
    const std::vector<RealizationState> per = realization_states(
        s.is_object() ? json::find_path(s, "dem.wave.per_realization") : nullptr);
    if (!per.empty()) {
        int used = 0;
        std::string others;
        for (const RealizationState& r : per) {
            if (r.used) {
                ++used;
            } else {
                others += (others.empty() ? "" : ", ") + r.mode;
            }
        }
        std::string t = std::to_string(used) + " of " + std::to_string(per.size());
        if (!others.empty()) t += " (left out: waves in box " + others + ")";
        return t;
    }
    const double u = path_number(s, "dem.wave.realizations_used"),
                 x = path_number(s, "dem.wave.realizations_excluded");
    if (!std::isfinite(u)) return "";
    return rounded(u, 3) + " of " + rounded(u + (std::isfinite(x) ? x : 0.0), 3);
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
    const std::string Q = "compare.burnett.normalised_difference.compaction";
    Table t{{"index", "label", "e", "du_x/dy", "Bo",
             "(sigma_zz - sigma_xx)/(Tr(sigma)/3) compaction", "log10 measured/Burnett",
             "|xx - yy|/|zz - xx| compaction", "log10 measured/Burnett of xx - yy (shear)",
             "mu_shear", "tensile strength", "log10 Rumpf/measured"},
            {}};
    // The compaction-branch normalised difference at the lowest and the highest e.
    const Point *lo = nullptr, *hi = nullptr;
    for (const Point& p : pts) {
        const json::Value& sm = p.summary;
        if (!is_true_at(sm, "compare.burnett.applies")) continue;
        const double e = path_number(sm, "compare.restitution");
        const bool sheared = is_true_at(sm, "compare.normal_stresses.shear.applies");
        const bool cohesive = is_true_at(sm, "compare.tensile.applies");
        t.rows.push_back(
            {p.index >= 0 ? std::to_string(p.index) : "", p.label, rounded(e, 3),
             sheared ? rounded(path_number(sm, "compare.normal_stresses.shear.shear_rate"), 3)
                     : "0",
             cohesive ? rounded(path_number(sm, "compare.tensile.bond_number"), 3) : "0",
             cell(sm, Q), cell(sm, "compare.burnett.log10_ratio_of_maxima"),
             cell(sm, "compare.normal_stresses.xx_yy_over_zz_xx.compaction"),
             sheared ? cell(sm, "compare.normal_stresses.shear.burnett_xx_yy.log10_ratio_of_maxima")
                     : "",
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

// "value ± sem" of dem.estimates.<name> (older summaries: dem.wave.<name> alone).
std::string wave_number(const json::Value& sm, const char* name) {
    const Measured m =
        sm.is_object() ? measured(sm, std::string("dem.estimates.") + name) : Measured{};
    if (m.known()) return with_error(m.value, m.sem) + (m.scaled ? " *" : "");
    return rounded(path_number(sm, (std::string("dem.wave.") + name).c_str()), 4);
}

// "value ± sem" of a compare.<path> number with its compare.sem.<path>.
std::string compare_number(const json::Value& sm, const char* path) {
    const Measured m = sm.is_object() ? measured(sm, path) : Measured{};
    if (!m.known()) return "";
    return std::isfinite(m.sem) ? with_error(m.value, m.sem) : rounded(m.value, 4);
}

// The paper's profile figure of a set: every point's co-travelling phi, u_z, T and
// Tr(sigma)/3 on one z axis, each a line in a band of +- its standard error.
Figure profiles_figure(const std::vector<Point>& pts) {
    Figure f{"sweep_profiles",
             "the co-travelling profiles of every point (bands: +- standard error)",
             "z / d_p (co-travelling)",
             "",
             {}};
    const std::pair<const char*, const char*> fields[] = {
        {"phi", "phi"}, {"u_z", "u_z"}, {"T", "T"}, {"pressure", "Tr(sigma)/3"}};
    for (const auto& [field, label] : fields) {
        Panel panel{label, {}};
        for (const Point& p : pts) {
            if (!p.h5) continue;
            const H5Reader h{&*p.h5};
            auto z = h.get("/dem/profiles/z"), y = h.get(std::string("/dem/profiles/") + field);
            if (z.empty() || z.size() != y.size()) continue;
            auto sem = h.get(std::string("/dem/profiles/") + field + "_sem");
            if (sem.size() != y.size()) sem.clear();
            Series c{point_name(p), std::move(z), std::move(y), std::move(sem), true};
            c.band = !c.err.empty();
            c.markers = false;
            panel.series.push_back(std::move(c));
        }
        if (!panel.series.empty()) f.panels.push_back(std::move(panel));
    }
    f.arrow_label = "gravity to -z";
    f.key_panel = 2;  // T: flat outside its peak
    return f;
}

// The swept number of a point whose label is one "key=value" with a numeric value (the
// x axis of the wave numbers in a one-key sweep), NaN otherwise.
double single_swept_value(const Point& p, std::string* key) {
    const auto eq = p.label.find('=');
    if (eq == std::string::npos || p.label.find('=', eq + 1) != std::string::npos)
        return std::nan("");
    char* end = nullptr;
    const std::string v = p.label.substr(eq + 1);
    const double x = std::strtod(v.c_str(), &end);
    if (end == v.c_str() || *end != '\0') return std::nan("");
    *key = p.label.substr(0, eq);
    return x;
}

// The branch's amplitudes at wavelength L: every crossing of L (a branch that folds crosses it
// more than once), linear between its points, each with the stability of the nearer point.
struct BranchAt {
    double amplitude;
    double stable;  // 1, 0, -1 as /tfm/continuation/stable
};
std::vector<BranchAt> branch_at(const ExternalBranch& b, double L) {
    std::vector<BranchAt> out;
    for (std::size_t i = 0; i + 1 < b.lambda.size(); ++i) {
        const double l0 = b.lambda[i], l1 = b.lambda[i + 1];
        if (!((l0 - L) * (l1 - L) <= 0.0) || l0 == l1) continue;
        if (l1 == L && i + 2 < b.lambda.size()) continue;  // counted once, at the next segment
        const double w = (L - l0) / (l1 - l0);
        const std::size_t near = w < 0.5 ? i : i + 1;
        out.push_back({b.amplitude[i] + w * (b.amplitude[i + 1] - b.amplitude[i]),
                       near < b.stable.size() ? b.stable[near] : -1.0});
    }
    return out;
}

// The paper's amps comparison as numbers: each DEM point against the two-fluid branch of its
// phi_avg at the point's own wavelength (the measured one: a box may hold two waves). The
// difference is in DEM standard errors (sem_scaled where the realizations disagree).
Table branch_comparison_table(const std::vector<Point>& pts,
                              const std::vector<ExternalBranch>& external) {
    Table t{{"phi_avg", "box length", "DEM wavelength", "waves in box", "DEM amplitude",
             "two-fluid uniform state there", "two-fluid amplitude at that wavelength",
             "DEM / two-fluid", "DEM - two-fluid (DEM sems)"},
            {}};
    for (const Point& p : pts) {
        if (!p.summary.is_object()) continue;
        const auto b = std::find_if(external.begin(), external.end(), [&](const ExternalBranch& e) {
            return std::abs(e.phi_avg - p.phi_avg) < 1e-9;
        });
        if (b == external.end()) continue;
        const Measured m = measured(p.summary, "dem.estimates.amplitude");
        const double L = path_number(p.summary, "dem.wave.wavelength");
        if (!m.known() || !std::isfinite(L)) continue;
        const double waves = path_number(p.summary, "dem.wave.waves_in_box");
        const bool counted = std::isfinite(waves);
        // The linear stability of the two-fluid uniform state at the DEM's wavelength: unstable
        // above the Hopf point lambda_c. A finite DEM amplitude where it is stable is the
        // paper's "finite amplitudes at small wavelengths".
        const std::string uniform =
            !std::isfinite(b->lambda_c) ? ""
            : L < b->lambda_c
                ? "linearly stable (lambda < lambda_c = " + rounded(b->lambda_c, 4) + ")"
                : "unstable (lambda > lambda_c = " + rounded(b->lambda_c, 4) + ")";
        if (p.at_rest) {
            t.rows.push_back({rounded(p.phi_avg, 4), counted ? rounded(L * waves, 4) : "",
                              rounded(L, 4), counted ? shortest(waves) : "",
                              wave_number(p.summary, "amplitude"), uniform,
                              "not compared: the DEM bed is at rest (a frozen pattern, "
                              "dem.wave.travelling = false)",
                              "", ""});
            continue;
        }
        const std::vector<BranchAt> at = branch_at(*b, L);
        std::string tfm, ratio, diff;
        for (const BranchAt& a : at) {
            if (!tfm.empty()) tfm += "; ";
            tfm += rounded(a.amplitude, 3) + (a.stable == 1.0   ? " (stable)"
                                              : a.stable == 0.0 ? " (unstable)"
                                                                : "");
        }
        if (at.empty()) {
            const auto [lo, hi] = std::minmax_element(b->lambda.begin(), b->lambda.end());
            tfm = "none: the branch spans wavelength " + rounded(*lo, 3) + " - " + rounded(*hi, 3);
            if (std::isfinite(b->lambda_c) && L < *lo) tfm += "; only the uniform state";
        } else {
            // Against the stable crossing of largest amplitude, else the largest.
            const BranchAt* best = nullptr;
            for (const BranchAt& a : at)
                if (!best || (a.stable == 1.0 && best->stable != 1.0) ||
                    ((a.stable == 1.0) == (best->stable == 1.0) && a.amplitude > best->amplitude))
                    best = &a;
            ratio = best->amplitude > 0.0
                        ? with_error(m.value / best->amplitude, m.sem / best->amplitude)
                        : "";
            diff = std::isfinite(m.sem) && m.sem > 0.0
                       ? rounded((m.value - best->amplitude) / m.sem, 3)
                       : "";
        }
        t.rows.push_back({rounded(p.phi_avg, 4), counted ? rounded(L * waves, 4) : "",
                          rounded(L, 4), counted ? shortest(waves) : "",
                          wave_number(p.summary, "amplitude"), uniform, tfm, ratio, diff});
    }
    return t;
}

// Wave amplitude, plateau and speed with their standard errors against the swept key (one
// numeric key) or, when the points' wavelengths differ, against the wavelength with one
// series per phi_avg and the two-fluid continuation branch of that phi_avg where a point
// has /tfm/continuation (the paper's amps figure). Empty figures when neither applies.
std::vector<Figure> wave_number_figures(const std::vector<Point>& pts,
                                        const std::vector<ExternalBranch>& external) {
    std::vector<Figure> out;
    std::string key;
    bool one_key = true;
    double lmin = INFINITY, lmax = -INFINITY;
    for (const Point& p : pts) {
        std::string k;
        if (!std::isfinite(single_swept_value(p, &k)) || (!key.empty() && k != key))
            one_key = false;
        if (key.empty()) key = k;
        const double l = path_number(p.summary, "dem.wave.wavelength");
        if (std::isfinite(l)) {
            lmin = std::min(lmin, l);
            lmax = std::max(lmax, l);
        }
    }
    const bool by_wavelength = lmax - lmin > 1e-9;
    if (key == "box.phi_avg") one_key = false;  // drawn against phi_avg already
    if (!one_key && !by_wavelength) return out;
    for (const auto& [name, label] :
         {std::pair{"amplitude", "amplitude"}, std::pair{"phi_plateau", "plateau phi"},
          std::pair{"speed", "speed"}}) {
        Figure f{std::string("sweep_") + name + (by_wavelength ? "_vs_wavelength" : "_vs_key"),
                 std::string("wave ") + label + " (+- standard error) vs " +
                     (by_wavelength ? std::string("wavelength") : key),
                 by_wavelength ? "wavelength / d_p" : key,
                 label,
                 {}};
        f.pad_x = true;
        std::vector<std::pair<double, Series>> groups;  // by phi_avg
        std::vector<double> with_branch;
        // One colour per phi_avg: the DEM series and the two-fluid branches of a phi_avg share
        // it (the first phi_avg seen gets series_colour(0), ...; an unknown phi_avg a new one).
        std::vector<double> colour_phis;
        auto colour_of = [&](double g) {
            std::size_t i = 0;
            while (i < colour_phis.size() && !(std::abs(colour_phis[i] - g) < 1e-9)) ++i;
            if (i == colour_phis.size()) colour_phis.push_back(g);
            return series_colour(i);
        };
        for (const Point& p : pts) {
            const Measured m = measured(p.summary, std::string("dem.estimates.") + name);
            std::string k;
            const double x = by_wavelength ? path_number(p.summary, "dem.wave.wavelength")
                                           : single_swept_value(p, &k);
            if (!m.known() || !std::isfinite(x) || p.at_rest) continue;
            const double g = by_wavelength ? p.phi_avg : 0.0;
            auto it = std::find_if(groups.begin(), groups.end(),
                                   [&](const auto& q) { return std::abs(q.first - g) < 1e-9; });
            if (it == groups.end()) {
                groups.push_back(
                    {g, Series{by_wavelength ? "DEM phi_avg = " + rounded(g, 4) : "DEM",
                               {},
                               {},
                               {},
                               true}});
                it = groups.end() - 1;
                it->second.style = colour_of(g);
            }
            it->second.x.push_back(x);
            it->second.y.push_back(m.value);
            it->second.err.push_back(std::isfinite(m.sem) ? m.sem : 0.0);
            // The two-fluid branch of this phi_avg, once.
            if (by_wavelength && p.h5 &&
                std::none_of(with_branch.begin(), with_branch.end(),
                             [&](double v) { return std::abs(v - g) < 1e-9; })) {
                const H5Reader h{&*p.h5};
                auto lam = h.get("/tfm/continuation/lambda");
                auto y = h.get(std::string("/tfm/continuation/") + name);
                if (!lam.empty() && lam.size() == y.size()) {
                    Series b{"two-fluid branch phi_avg = " + rounded(g, 4),
                             std::move(lam),
                             std::move(y),
                             {},
                             true};
                    b.markers = false;
                    b.style = colour_of(g);
                    f.series.push_back(std::move(b));
                    with_branch.push_back(g);
                }
            }
        }
        if (by_wavelength) {
            for (const ExternalBranch& e : external) {
                const std::string field = name;
                const std::vector<double>& y = field == "amplitude" ? e.amplitude
                                               : field == "speed"   ? e.speed
                                                                    : e.phi_plateau;
                if (y.size() != e.lambda.size()) continue;
                Series b{"two-fluid " + e.name + " phi_avg = " + rounded(e.phi_avg, 4),
                         e.lambda,
                         y,
                         {},
                         true};
                b.markers = false;
                b.style = "dt 2 " + colour_of(e.phi_avg);
                f.series.push_back(std::move(b));
            }
        }
        for (auto& [g, series] : groups) f.series.insert(f.series.begin(), std::move(series));
        if (!f.series.empty()) out.push_back(std::move(f));
    }
    return out;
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
    // Whether the points differ in phi_avg (the finite ones).
    const bool phi_varies = [&] {
        double lo = INFINITY, hi = -INFINITY;
        for (const Point& p : pts)
            if (std::isfinite(p.phi_avg)) {
                lo = std::min(lo, p.phi_avg);
                hi = std::max(hi, p.phi_avg);
            }
        return hi - lo > 1e-9;
    }();
    // The legend name of a point: its phi_avg, or its label when the sweep varies something
    // else too (four points at one phi_avg named "phi_avg = 0.44" name nothing; the amps set
    // varies phi_avg and the box, three points per phi_avg).
    const bool phi_names_points = [&] {
        for (std::size_t i = 0; i < pts.size(); ++i)
            for (std::size_t j = i + 1; j < pts.size(); ++j)
                if (std::abs(pts[i].phi_avg - pts[j].phi_avg) <= 1e-9) return false;
        return true;
    }();
    for (Point& p : pts)
        p.legend = (!phi_varies || !phi_names_points) && !p.label.empty()
                       ? p.label
                       : "phi_avg = " + rounded(p.phi_avg, 4);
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
            "started from the DEM profile). Wave numbers and mid-branch ratios are value ± "
            "standard error (dem.estimates, compare.sem) where the point has one. A wave number "
            "marked * has its error grown by the Birge ratio (dem.estimates.<name>.sem_scaled): "
            "that point's realizations disagree beyond their own errors "
            "(dem.realization_consistency); the figures draw the same errors.");
        Table t{{"index", "label", "status", "phi_avg", "DEM wave", "amplitude", "plateau phi",
                 "speed", "waves in box", "realizations averaged", "T comp/dil",
                 "Tr(sigma)/3 comp/dil", "T comp/dil mid-branch", "Tr(sigma)/3 comp/dil mid-branch",
                 "median mu_b/sqrt(T) compaction", "median mu_s/sqrt(T) dilation", "TFM wave",
                 "TFM amplitude", "closed loop"},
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
                 rounded(p.phi_avg, 4),
                 p.at_rest ? "at rest (not travelling)" : path_text(sm, "dem.wave.present"),
                 wave_number(sm, "amplitude"), wave_number(sm, "phi_plateau"),
                 wave_number(sm, "speed"), path_text(sm, "dem.wave.waves_in_box"),
                 realizations_text(sm),
                 rounded(path_number(
                             sm, "compare.branches.compaction.compaction_over_dilation.T_median"),
                         4),
                 rounded(
                     path_number(
                         sm,
                         "compare.branches.compaction.compaction_over_dilation.pressure_median"),
                     4),
                 compare_number(sm, "compare.branches.compaction.compaction_over_dilation.band_T"),
                 compare_number(sm,
                                "compare.branches.compaction.compaction_over_dilation.band_"
                                "pressure"),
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
        sink.add(s, profiles_figure(pts));
        // The wave per time window of every point that has them (dem.time_windows > 1): the
        // multiplicity study's figure (where each start goes), and each point's drift.
        std::vector<std::pair<std::string, const json::Value*>> windows;
        for (const Point& p : pts)
            if (const json::Value* w =
                    p.summary.is_object() ? json::find_path(p.summary, "dem.windows") : nullptr)
                windows.emplace_back(p.legend, w);
        if (!windows.empty()) {
            sink.add(s, windows_figure(windows, "sweep_windows"));
            for (const auto& [legend, w] : windows)
                if (const std::string t = windows_drift_text(*w); !t.empty())
                    s.text(legend + ": " + t);
        }
        std::vector<ExternalBranch> external;
        for (const auto& b : options.branches) external.push_back(load_branch(b));
        std::string resting;
        for (const Point& p : pts)
            if (p.at_rest)
                resting += (resting.empty() ? "" : ", ") + std::string("point ") +
                           (p.index >= 0 ? std::to_string(p.index) : p.dir) + " (" + p.label + ")";
        if (!resting.empty())
            s.text("Left out of the wave figures and the branch comparison: " + resting +
                   ", whose bed came to rest (a frozen pattern that did not travel, "
                   "dem.wave.travelling = false): its profile is in the profile figure, but a "
                   "static packing has no wave speed or wave amplitude.");
        for (const Figure& f : wave_number_figures(pts, external)) sink.add(s, f);
        if (Table bt = branch_comparison_table(pts, external); !bt.rows.empty()) {
            s.text(
                "Each DEM point against the two-fluid branch of its phi_avg (--branches), at the "
                "point's measured wavelength: the branch's amplitude at every crossing of that "
                "wavelength (a folded branch crosses it more than once), and the DEM's "
                "difference from its stable crossing in DEM standard errors (* : grown by the "
                "Birge ratio, the realizations disagree). Where no branch reaches the "
                "wavelength and it lies below the Hopf point, the two-fluid model has only the "
                "uniform state: a finite DEM amplitude there is the paper's imperfect "
                "bifurcation.");
            s.add(std::move(bt), "sweep_dem_vs_branches",
                  "DEM amplitudes against the two-fluid branches", true);
        }
        for (const Figure* f : {&T, &P, &R, &MS, &MB}) sink.add(s, *f);
        // Wave numbers against phi_avg: DEM, the tfm stage, and the closed loop's plain sets
        // (when the sweep varies phi_avg: one x value draws nothing).
        for (const auto& [key, label] :
             {std::pair{"amplitude", "amplitude"}, std::pair{"phi_plateau", "plateau phi"}}) {
            if (!phi_varies) break;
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
                if (std::isfinite(yd) && !p.at_rest) {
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
