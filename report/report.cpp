#include "report/report.hpp"
#include "report/snapshot_picture.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>

#include "compare/analysis.hpp"
#include "core/errors.hpp"
#include "core/format.hpp"
#include "core/h5.hpp"
#include "core/json.hpp"
#include "core/scene.hpp"
#include "report/headline.hpp"
#include "report/report_doc.hpp"

namespace bedwave::report {

using namespace detail;

namespace {

// The figures after the headline ones: each profile alone, the stress and temperature
// tensors, the rate, and the EOS factor against every g0 model.
std::vector<Figure> build_figures(const H5Reader& h5, const json::Value& summary) {
    std::vector<Figure> figs;
    const std::string P = "/dem/profiles/";
    const auto z = h5.get(P + "z");
    auto profile = [&](const std::string& field, const std::string& label) {
        Figure f{"profile_" + field, label + " vs z (co-travelling frame)", "z / d_p", label, {}};
        ErrorBars eb{h5};
        f.series.push_back({label, z, h5.get(P + field), eb(P + field), false});
        f.caption = "The " + label +
                    " profile of the wave alone (as in the stacked figure "
                    "above, at a larger scale). " +
                    eb.caption();
        figs.push_back(std::move(f));
    };
    profile("phi", "phi");
    profile("u_z", "u_z");
    profile("T", "T");
    profile("pressure", "Tr(sigma)/3");
    {
        Figure f{"normal_stresses",
                 "normal stresses sigma_zz and sigma_xx vs z",
                 "z / d_p",
                 "stress",
                 {}};
        ErrorBars eb{h5};
        f.series.push_back({"sigma_zz", z, h5.get(P + "sigma_zz"), eb(P + "sigma_zz")});
        f.series.push_back({"sigma_xx", z, h5.get(P + "sigma_xx"), eb(P + "sigma_xx")});
        f.caption =
            "sigma_zz above sigma_xx where the bed is compacted (paper: sigma_zz > "
            "sigma_xx = sigma_yy in compaction; the headline gives the medians). " +
            eb.caption();
        figs.push_back(std::move(f));
    }
    {
        Figure f{"temperature_tensor",
                 "granular temperature tensor components vs z",
                 "z / d_p",
                 "T_ii",
                 {}};
        ErrorBars eb{h5};
        for (const char* c : {"T_xx", "T_yy", "T_zz"})
            f.series.push_back({c, z, h5.get(P + c), eb(P + c)});
        f.caption =
            "The anisotropy of the velocity fluctuations: T_zz (along the flow) against "
            "the transverse T_xx and T_yy. " +
            eb.caption();
        figs.push_back(std::move(f));
    }
    {
        Figure f{"dudz_over_sqrtT", "(du_z/dz)/sqrt(T) vs z", "z / d_p", "(du_z/dz)/sqrt(T)", {}};
        ErrorBars eb{h5};
        f.series.push_back(
            {"(du_z/dz)/sqrt(T)", z, h5.get(P + "dudz_over_sqrtT"), eb(P + "dudz_over_sqrtT")});
        f.caption =
            "The dimensionless rate of compaction (< 0) and dilation (> 0): KTGM assumes "
            "it small; here it reaches O(1) (paper Fig. dudz). " +
            eb.caption();
        figs.push_back(std::move(f));
    }
    // From /compare: per branch, the measured EOS factor against each g0 model.
    const std::vector<std::string> models = compared_g0_models(summary);
    {
        Figure f{"rdf_factor_vs_phi",
                 "1 + 2(1+e) phi g_contact vs phi, DEM and g0 models",
                 "phi",
                 "1 + 2(1+e) phi g0",
                 {}};
        ErrorBars eb{h5};
        for (const char* b : {"compaction", "dilation"}) {
            const std::string g = std::string("/compare/") + b;
            const auto bphi = h5.get(g + "/phi");
            bool first = true;
            for (std::size_t k = 0; k < models.size(); ++k) {
                const std::string key = g + "/ktgm/" + models[k];
                if (first) {
                    f.series.push_back({std::string("DEM ") + b, bphi,
                                        h5.get(key + "/eos_factor_measured"),
                                        eb(key + "/eos_factor_measured")});
                    f.series.back().style =
                        std::string(b) == "compaction" ? kDemCompactionStyle : kDemDilationStyle;
                    first = false;
                }
                if (std::string(b) == "compaction") {
                    f.series.push_back({models[k], bphi, h5.get(key + "/eos_factor"), {}, true});
                    f.series.back().style = model_style(k);
                }
            }
        }
        f.logscale_y = true;
        f.caption =
            "The paper's Fig. rdf: the measured g at contact put into KTGM's EOS factor, "
            "against the factor of each g0 model; compare with the reduced pressure "
            "above. " +
            eb.caption();
        figs.push_back(std::move(f));
    }
    std::vector<Figure> kept;
    for (auto& f : figs)
        if (has_data(f)) kept.push_back(std::move(f));
    return kept;
}

// ------------------------------------------------------------------ tables

// The member `key` of v with its sem from the parallel tree `sem` (compare.sem), as text.
std::string cell(const json::Value& v, const json::Value* sem, const char* key) {
    const double x = number_at(v, key);
    return sem ? with_error(x, number_at(*sem, key)) : rounded(x, 4);
}

// Discrepancy metrics; with `sem` (compare.sem.branches) each number ± its standard error.
Table stats_table(const json::Value& branches, const json::Value* sem) {
    Table t{{"branch", "g0 model", "quantity", "median |rel err|", "mean |rel err|", "mean rel err",
             "count"},
            {}};
    for (const auto& [b, bv] : branches.items()) {
        const json::Value* models = json::find(bv, "g0_models");
        if (!models) continue;
        for (const auto& [m, mv] : models->items()) {
            for (const char* q : {"pressure", "mu_s", "mu_b_compute", "mu_b_compute2"}) {
                const json::Value* s = json::find(mv, q);
                if (!s) continue;
                const json::Value* e =
                    sem ? json::find_path(*sem, b + ".g0_models." + m + "." + q) : nullptr;
                t.rows.push_back({b, m, q, cell(*s, e, "median_abs_rel_error"),
                                  cell(*s, e, "mean_abs_rel_error"), cell(*s, e, "mean_rel_error"),
                                  value_text(s->at("count"))});
            }
        }
    }
    return t;
}

// Headline numbers with their standard errors: dem.estimates and the per-branch numbers of
// the comparison (compare.sem).
Table headline_table(const json::Value* dem, const json::Value* cmp) {
    Table t{{"number", "value ± standard error", "relative error", "± between realizations"}, {}};
    if (const json::Value* est = dem ? json::find(*dem, "estimates") : nullptr) {
        for (const auto& [k, e] : est->items()) {
            const double v = number_at(e, "value"), se = number_at(e, "sem");
            t.rows.push_back({"dem." + k, with_error(v, se),
                              rounded(number_at(e, "relative_sem"), 2),
                              rounded(number_at(e, "sem_between_realizations"), 2)});
        }
    }
    const json::Value* sem = cmp ? json::find(*cmp, "sem") : nullptr;
    if (const json::Value* br = cmp ? json::find(*cmp, "branches") : nullptr; br && sem) {
        for (const auto& [b, bv] : br->items()) {
            const json::Value* bs = json::find_path(*sem, "branches." + b);
            for (const std::string key :
                 {"median_mu_s_over_sqrtT", "median_mu_b_over_sqrtT", "median_mu_b2_over_sqrtT",
                  "compaction_over_dilation.T_median", "compaction_over_dilation.pressure_median",
                  "compaction_over_dilation.band_T", "compaction_over_dilation.band_pressure"}) {
                const json::Value* v = json::find_path(bv, key);
                if (!v) continue;
                const json::Value* e = bs ? json::find_path(*bs, key) : nullptr;
                const double x = json::number_or_nan(*v);
                const double se = e ? json::number_or_nan(*e) : std::nan("");
                t.rows.push_back({"compare." + b + "." + key, with_error(x, se),
                                  rounded(x != 0.0 ? se / std::fabs(x) : std::nan(""), 2), ""});
            }
        }
    }
    return t;
}

// Error against wall time (SPEC 2.6; summary dem.convergence): the sem of each headline
// observable from 1/8, 1/4, 1/2 and all of the averaging window against the wall time, the
// 1/sqrt(t) line through the last point and the target sem, extended to the projected wall
// time (at most 1000 times the run's) so that the line is seen to meet its target there.
Figure convergence_figure(const json::Value& conv) {
    Figure f{"error_vs_wall_time",
             "standard error vs wall time (log-log)",
             "wall time / s",
             "standard error (block bootstrap)",
             {}};
    f.logscale_x = f.logscale_y = true;
    const std::vector<double> wall = numbers(json::find(conv, "wall_s"));
    const json::Value* obs = json::find(conv, "observables");
    if (!obs || wall.empty()) return f;
    std::string slopes, projected;
    int colour = 0;  // one colour per observable: points, dashed 1/sqrt(t), dotted target
    for (const auto& [name, o] : obs->items()) {
        const std::vector<double> sem = numbers(json::find(o, "sem"));
        if (sem.size() != wall.size()) continue;
        const std::string lc = "lc " + std::to_string(++colour);
        f.series.push_back({name + " sem", wall, sem, {}, true});
        f.series.back().style = lc + " pt 7";
        std::size_t last = sem.size();
        for (std::size_t i = sem.size(); i-- > 0;)
            if (std::isfinite(sem[i]) && sem[i] > 0.0 && wall[i] > 0.0) {
                last = i;
                break;
            }
        slopes +=
            (slopes.empty() ? "" : ", ") + name + " " + rounded(number_at(o, "loglog_slope"), 2);
        const double pw = number_at(o, "projected_wall_s");
        projected += (projected.empty() ? "" : ", ") + name + " " +
                     (is_true(json::find(o, "target_met")) ? std::string("met already")
                                                           : rounded(pw, 2) + " s");
        if (last == sem.size()) continue;
        const double w0 = wall.front(), wl = wall[last], sl = sem[last];
        double w1 = wl;
        if (std::isfinite(pw) && pw > 0.0) w1 = std::clamp(pw, wl, 1e3 * wl);
        auto line = [&](double w) { return sl * std::sqrt(wl / w); };
        f.series.push_back({name + " ~ 1/sqrt(t)", {w0, w1}, {line(w0), line(w1)}, {}, true});
        f.series.back().style = lc + " dt 2 ps 0";
        const double target = number_at(o, "target_sem");
        if (std::isfinite(target) && target > 0.0) {
            f.series.push_back({name + " target", {w0, w1}, {target, target}, {}, true});
            f.series.back().style = lc + " dt 3 ps 0";
        }
    }
    f.caption =
        "The standard error of each headline observable from the first 1/8, 1/4, 1/2 "
        "and all of the averaging window, against the wall time it took (log-log). "
        "With enough data per correlation time the points follow their 1/sqrt(t) line "
        "(slope -1/2; measured: " +
        slopes +
        "). The horizontal lines are the target "
        "standard errors (dem.target_error = " +
        rounded(number_at(conv, "target_error"), 3) +
        " of |value|); a 1/sqrt(t) line meets its target at the projected wall time (" + projected +
        ").";
    return f;
}

// The standard errors of the run (dem.estimates, dem.errors, dem.stationarity,
// dem.convergence, compare.sem): a table of the headline numbers, loud lines when the errors
// are lower bounds or the wave is not stationary, and the error-vs-wall-time figure.
void add_errors_section(const json::Value* dem, const json::Value* cmp, FigureSink& sink,
                        std::vector<Section>& secs) {
    const bool has_dem = dem && (json::find(*dem, "estimates") || json::find(*dem, "convergence"));
    const bool has_cmp = cmp && json::find(*cmp, "sem");
    if (!has_dem && !has_cmp) return;
    Section s{"Standard errors", {}};
    if (const json::Value* e = dem ? json::find(*dem, "errors") : nullptr) {
        s.text("Standard errors by the block bootstrap over the snapshot series: " +
               value_text(e->contains("blocks") ? e->at("blocks") : json::Value()) + " blocks of " +
               rounded(number_at(*e, "block_time"), 3) + " time units, tau_int = " +
               rounded(number_at(*e, "tau_int_time"), 3) + " time units, variance correction " +
               rounded(number_at(*e, "variance_correction"), 3) + ".");
        if (is_true(json::find(*e, "lower_bound")))
            s.text(
                "WARNING: these standard errors are LOWER BOUNDS (dem.errors.lower_bound): the "
                "averaging window is too short for the correlation time of the snapshot "
                "series. Average longer (dem.t_average) before trusting them.");
    }
    if (const json::Value* st = dem ? json::find_path(*dem, "stationarity.stationary") : nullptr;
        st && st->is_boolean() && !st->get<bool>())
        s.text(
            "WARNING: the wave is NOT STATIONARY over the averaging window "
            "(dem.stationarity.stationary = false: the second half differs from the first "
            "by more than 3 standard errors). Its means depend on the window, whatever "
            "their standard errors say.");
    if (const std::string st = dem ? standing_pattern(*dem) : std::string(); !st.empty())
        s.text("WARNING: NO TRAVELLING WAVE: the bed is AT REST, a frozen pattern of voids (" + st +
               "; dem.wave.travelling = false, dem/wave.hpp wave_travel: a pattern resolved to "
               "move less than half a wavelength in its averaging window). The profiles below "
               "are those of a static packing, not of a wave in its co-travelling frame.");
    if (const std::string bad = dem ? inconsistent_realizations(*dem) : std::string(); !bad.empty())
        s.text("WARNING: the REALIZATIONS DISAGREE beyond their standard errors on " + bad +
               " (dem.realization_consistency, p < " +
               shortest(number_at(dem->at("realization_consistency"), "threshold_p")) +
               "). The errors understate the spread between independent runs (a drift, two "
               "states, or an error estimated from too few correlation times); "
               "dem.estimates.<name>.sem_scaled, the error grown by the Birge ratio, is the one "
               "that spread supports. More realizations pin it down: `bedwave run DIR/scene.toml "
               "--out DIR --resume --set dem.realizations=N` continues the finished ones from "
               "their checkpoints and adds the rest (seeds (dem.seed, r) whatever N).");
    Table t = headline_table(dem, cmp);
    if (!t.rows.empty())
        s.add(std::move(t), "standard_errors",
              "Headline numbers, each rounded to its standard error");
    if (has_cmp)
        s.text(
            "Every number of the comparison has its standard error in summary.json "
            "compare.sem (the same tree as compare) and results.h5 /compare/.../*_sem.");
    if (const json::Value* conv = dem ? json::find(*dem, "convergence") : nullptr) {
        const Figure f = convergence_figure(*conv);
        if (!sink.add(s, f) && !has_data(f))
            s.text("dem.convergence has no standard errors to draw.");
    }
    if (const json::Value* w = dem ? json::find(*dem, "windows") : nullptr) {
        sink.add(s, windows_figure({{"", w}}, "time_windows"));
        if (const std::string drift = windows_drift_text(*w); !drift.empty()) s.text(drift);
        Table wt = windows_table(*w);
        if (!wt.rows.empty())
            s.add(std::move(wt), "time_windows", "The wave per time window (dem.windows)");
    }
    secs.push_back(std::move(s));
}

void fit_row(Table& t, const std::string& scope, const std::string& model,
             const std::string& quantity, const json::Value& f) {
    std::string params;
    const json::Value* e = json::find(f, "errors");
    for (const auto& [k, v] : f.at("params").items()) {
        if (!params.empty()) params += "; ";
        params += k + " = " + rounded(json::number_or_nan(v), 4);
        if (e && json::find(*e, k)) params += " ± " + rounded(json::number_or_nan(e->at(k)), 4);
    }
    if (json::find(f, "phi_max"))
        params += "; phi_max = " + rounded(number_at(f, "phi_max"), 4) + " ± " +
                  rounded(number_at(f, "phi_max_std"), 4);
    t.rows.push_back({scope, model, quantity, params, rounded(number_at(f, "chi2_dof"), 4),
                      rounded(number_at(f, "r2"), 4), value_text(f.at("n")),
                      json::find(f, "status") ? value_text(f.at("status")) : ""});
}

Table fits_table(const json::Value& cmp) {
    Table t{{"scope", "g0 model", "quantity", "parameters (± 1 sigma)", "chi2/dof", "r2", "n",
             "status"},
            {}};
    if (const json::Value* br = json::find(cmp, "branches")) {
        for (const auto& [b, bv] : br->items()) {
            const json::Value* models = json::find(bv, "g0_models");
            if (!models) continue;
            for (const auto& [m, mv] : models->items()) {
                const json::Value* fits = json::find(mv, "rate_correction_fits");
                if (!fits) continue;
                for (const auto& [q, f] : fits->items())
                    fit_row(t, b + " (rate correction)", m, q, f);
            }
        }
    }
    if (const json::Value* pm = json::find(cmp, "phi_max_fits")) {
        for (const auto& [scope, sv] : pm->items())
            for (const auto& [m, f] : sv.items())
                fit_row(t, "phi_max fit (" + scope + ")", m, "pressure EOS", f);
    }
    return t;
}

}  // namespace

ReportResult write_report(const std::string& dir, const ReportOptions& options) {
    const fs::path d(dir);
    if (!fs::exists(d / "summary.json") && is_sweep_dir(dir))
        return write_sweep_report(dir, options);
    if (!fs::exists(d / "summary.json")) {
        throw InputError("report dir", '"' + dir + '"',
                         "a finished run directory containing summary.json");
    }
    if (!options.branches.empty()) {
        throw InputError("--branches", '"' + options.branches.front() + '"',
                         "only with a sweep directory (\"" + dir + "\" is one run)");
    }
    const json::Value summary = json::parse_file((d / "summary.json").string());
    std::optional<H5In> in;
    if (fs::exists(d / "results.h5")) in.emplace((d / "results.h5").string());
    H5Reader h5{in ? &*in : nullptr};

    ReportResult res;
    std::vector<Section> secs;
    const std::string scene =
        json::find(summary, "scene") ? value_text(summary.at("scene")) : std::string("(unnamed)");
    // The effective scene of the run (KTGM's stability at this state), when results.h5 has it.
    std::optional<Scene> run_scene;
    if (in) {
        try {
            const std::string text = compare::read_scene_text((d / "results.h5").string());
            if (!text.empty()) run_scene = parse_scene_string(text, {}, "results.h5:/scene");
        } catch (const std::exception&) {
            run_scene.reset();  // an older or foreign scene: no stability in the headline
        }
    }
    FigureSink sink = make_sink(d, options.png, &res);
    const json::Value* dem = json::find(summary, "dem");
    const json::Value* cmp = json::find(summary, "compare");
    // Headline first: the verdict, the wave, KTGM beside the DEM on the branches.
    add_headline_section(summary, run_scene ? &*run_scene : nullptr, secs);
    if (sink.gnuplot_found) {
        add_wave_section(h5, summary, sink, secs);
        add_branch_section(h5, summary, sink, secs);
    }
    add_errors_section(dem, cmp && cmp->is_object() ? cmp : nullptr, sink, secs);
    if (cmp && cmp->is_object()) {
        Section s{"Comparison with KTGM", {}};
        if (json::find(*cmp, "restitution"))
            s.text("Restitution e = " + value_text(cmp->at("restitution")) +
                   "; relative errors are (KTGM - DEM)/DEM at the DEM points of each branch, "
                   "KTGM evaluated at the measured (phi, T). The T relation compares the T that "
                   "KTGM's EOS needs for the measured pressure with the measured T; g at contact "
                   "compares g0 with the measured RDF at contact. mu_b by [compute] and "
                   "[compute2] exists on the compaction branch only. The headline table above "
                   "keeps the best and the worst g0 model of each row.");
        if (const json::Value* br = json::find(*cmp, "branches"))
            s.add(stats_table(*br, json::find_path(*cmp, "sem.branches")), "ktgm_relative_errors",
                  "Relative errors of KTGM per branch, g0 model and quantity (± standard errors)");
        Table ft = fits_table(*cmp);
        if (!ft.rows.empty())
            s.add(std::move(ft), "fits",
                  "Fits: rate corrections Q_DEM = Q_KTGM (1 + a|r| + b r^2) and effective phi_max");
        secs.push_back(std::move(s));
    }
    add_stress_sections(h5, summary, sink, secs);

    // The other figures of the DEM profiles and the comparison.
    std::vector<Figure> figs = build_figures(h5, summary);
    Section fsec{"Profiles and more figures", {}};
    if (figs.empty()) {
        fsec.text("No DEM profile or comparison data in results.h5: no figures here.");
    } else if (!sink.gnuplot_found) {
        fsec.text(
            "gnuplot was not found on PATH: this report has no figures (install gnuplot "
            "and run `bedwave report DIR` again).");
    } else {
        for (const auto& f : figs) sink.add(fsec, f);
    }
    secs.push_back(std::move(fsec));
    // A picture of the last particle snapshot beside the profiles (paper Fig. raytraced), when
    // the run wrote particle snapshots.
    if (fs::exists(d / "particles.h5") && sink.gnuplot_found) {
        Section ps{"Particle snapshot", {}};
        SnapshotPictureOptions po;
        po.png = options.png;
        const SnapshotPictureResult pr = draw_snapshot_picture(dir, sink.figdir.string(), po);
        if (pr.drawn) {
            ps.text("The last particle snapshot (t = " + rounded(pr.time, 4) + ", " +
                    std::to_string(pr.particles) +
                    " particles) seen from the side, spheres "
                    "shaded and coloured by u_z (blue falling, red rising, scale +-" +
                    rounded(pr.umax, 4) + ")" +
                    (pr.shift != 0.0 ? ", shifted into the wave frame" : ", lab frame") +
                    ", beside the co-travelling phi and u_z profiles:");
            ps.figure(po.name);
            res.figures.push_back(po.name);
        } else {
            ps.text("No snapshot picture: " + pr.note + ".");
        }
        secs.push_back(std::move(ps));
    }
    // Two-fluid stages and the closed loop, each only when present.
    add_tfm_sections(h5, summary, sink, secs);
    add_closed_loop_section(h5, summary, sink, secs);
    if (dem && json::find(*dem, "wave") && dem->at("wave").is_object()) {
        Section s{"DEM wave", {}};
        s.text("Every number of summary.json dem.wave (the headline rounds them to their errors).");
        Table t{{"dem.wave key", "value"}, {}};
        flatten(dem->at("wave"), "dem.wave", t);
        s.add(std::move(t), "dem_wave", "summary.json dem.wave");
        secs.push_back(std::move(s));
    }
    {
        Section s{"Run", {}};
        std::string line = "Scene " + scene;
        if (json::find(summary, "version"))
            line += ", bedwave " + value_text(summary.at("version"));
        if (json::find(summary, "stages")) line += ", stages " + value_text(summary.at("stages"));
        if (json::find(summary, "failed_stage"))
            line += "; FAILED in stage " + value_text(summary.at("failed_stage"));
        s.text(line + ".");
        Table t{{"key", "value"}, {}};
        t.rows.push_back({"scene", scene});
        if (json::find(summary, "version"))
            t.rows.push_back({"version", value_text(summary.at("version"))});
        if (json::find(summary, "stages"))
            t.rows.push_back({"stages", value_text(summary.at("stages"))});
        if (json::find(summary, "failed_stage"))
            t.rows.push_back({"failed_stage", value_text(summary.at("failed_stage"))});
        s.add(std::move(t), "run", "Run: scene, version, stages");
        if (const json::Value* w = json::find(summary, "stage_wall_s"); w && w->is_object()) {
            Table tw{{"stage", "wall time / s"}, {}};
            for (const auto& [k, v] : w->items()) tw.rows.push_back({k, value_text(v)});
            s.add(std::move(tw), "stage_wall_times", "Stage wall times");
        }
        secs.push_back(std::move(s));
    }
    write_document(d, "bedwave report: " + scene, std::move(secs), sink, options, res);
    return res;
}

}  // namespace bedwave::report
