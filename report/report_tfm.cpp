// Report sections of the two-fluid stages (tfm, stability, continuation, work-precision) and of
// the closed loop (compare/closed_loop.hpp); see report/report.hpp for the list. Each section
// only when its data are in summary.json / results.h5.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/format.hpp"
#include "report/report_doc.hpp"

namespace bedwave::report::detail {

namespace {

// Row r of a (rows x cols) dataset read flat; empty when out of range.
std::vector<double> row_of(const std::vector<double>& flat, std::size_t cols, std::size_t r) {
    if (cols == 0 || (r + 1) * cols > flat.size()) return {};
    return {flat.begin() + static_cast<std::ptrdiff_t>(r * cols),
            flat.begin() + static_cast<std::ptrdiff_t>((r + 1) * cols)};
}

// The members of obj that are not objects named in `skip`, flattened with prefix.
Table flat_table(const json::Value& obj, const std::string& prefix,
                 const std::vector<std::string>& skip, const std::string& key_header) {
    Table t{{key_header, "value"}, {}};
    for (const auto& [k, v] : obj.items()) {
        if (std::find(skip.begin(), skip.end(), k) != skip.end()) continue;
        if (v.is_object()) {
            flatten(v, prefix + "." + k, t);
        } else {
            t.rows.push_back({prefix + "." + k, value_text(v)});
        }
    }
    return t;
}

// The DEM wave as a point on (lambda, quantity) axes, when summary.json has it.
Series dem_point(const json::Value& summary, const char* key) {
    const json::Value* w = json::find_path(summary, "dem.wave");
    Series s{"DEM", {}, {}, {}, false};
    if (!w) return s;
    const double lam = number_at(*w, "wavelength"), y = number_at(*w, key);
    if (std::isfinite(lam) && std::isfinite(y)) {
        s.x.push_back(lam);
        s.y.push_back(y);
    }
    return s;
}

// The tolerance work-precision of the tfm stage (pipeline/tfm_work_precision.hpp): one curve per
// integrator label, and a table of every run with its failure.
constexpr const char* kToleranceGroup = "/tfm/work_precision_tolerance";

void add_tolerance_work_precision(const H5Reader& h5, const json::Value& summary, FigureSink& sink,
                                  Section& s) {
    const auto labels = h5.list(kToleranceGroup);
    if (labels.empty()) return;
    const json::Value* tol = json::find_path(summary, "tfm.work_precision.tolerance");
    const json::Value* ref = tol ? json::find(*tol, "reference") : nullptr;
    const json::Value* ref_name = ref ? json::find(*ref, "integrator") : nullptr;
    const std::string ref_text = ref_name ? value_text(*ref_name) + " at rtol " +
                                                rounded(number_at(*ref, "rtol"), 4) + " (" +
                                                rounded(number_at(*ref, "wall_s"), 4) + " s)"
                                          : "the scene's integrator at rtol/100";
    const json::Value* cells = tol ? json::find(*tol, "cells") : nullptr;
    Figure f{"tfm_work_precision_tolerance",
             "work-precision over tolerances: L1 error of phi vs wall time, per integrator",
             "wall time / s",
             "L1 error to the reference",
             {}};
    f.logscale_x = f.logscale_y = true;
    Table t{{"integrator", "rtol", "atol", "wall s", "steps", "L1 error", "|c - c_ref|",
             "|A - A_ref|", "failure"},
            {}};
    const json::Value* runs = tol ? json::find(*tol, "integrators") : nullptr;
    for (const auto& label : labels) {
        const std::string g = std::string(kToleranceGroup) + "/" + label;
        const auto rtol = h5.get(g + "/rtol"), atol = h5.get(g + "/atol"),
                   wall = h5.get(g + "/wall_s"), steps = h5.get(g + "/steps"),
                   l1 = h5.get(g + "/l1_error"), dc = h5.get(g + "/speed_error"),
                   da = h5.get(g + "/amplitude_error");
        f.series.push_back({label, wall, l1, {}, true});
        const json::Value* fail =
            runs && json::find(*runs, label) ? json::find(runs->at(label), "failure") : nullptr;
        for (std::size_t i = 0; i < rtol.size(); ++i) {
            const auto at = [&](const std::vector<double>& v) {
                return i < v.size() ? rounded(v[i], 4) : std::string("n/a");
            };
            const std::string why =
                fail && fail->is_array() && i < fail->size() ? value_text(fail->at(i)) : "";
            const std::string n = i < steps.size() && std::isfinite(steps[i])
                                      ? std::to_string(std::llround(steps[i]))
                                      : std::string("n/a");
            t.rows.push_back({label, at(rtol), at(atol), at(wall), n, at(l1), at(dc), at(da), why});
        }
    }
    f.caption = "On the scene's own grid (" + (cells ? value_text(*cells) : std::string("N")) +
                " cells): each integrator at rtol and atol x 10, 1, 1/10 of the scene's, the error "
                "of the final wave against " +
                ref_text +
                ". Lower left is better: at equal "
                "error the leftmost curve is the cheapest integrator. A curve that falls to the "
                "right is controlled by its tolerance; one that stays flat is limited by something "
                "else (the reference, or the wave's own sensitivity). Compare the level with the "
                "grid figure: time-integration errors far below the grid's mean the tolerance is "
                "tighter than the grid needs.";
    sink.add(s, f);
    s.text("Every run of the tolerance study (/tfm/work_precision_tolerance; reference: " +
           ref_text + "):");
    s.add(std::move(t));
}

}  // namespace

void add_tfm_sections(const H5Reader& h5, const json::Value& summary, FigureSink& sink,
                      std::vector<Section>& secs) {
    const json::Value* tfm = json::find(summary, "tfm");
    const bool ran_tfm = h5.has("/tfm/phi") || (tfm && json::find(*tfm, "solver"));
    if (ran_tfm) {
        Section s{"Two-fluid model", {}};
        if (tfm && tfm->is_object()) {
            s.text(
                "The tfm stage (time integration; speeds in the lab frame, positive = "
                "rising). Gas production J_prod is part of the model when "
                "tfm.gas_production is true (the DEM has no such source).");
            // The tolerance study has its own table in the work-precision section.
            json::Value shown = *tfm;
            if (json::Value* wp =
                    shown.contains("work_precision") ? &shown["work_precision"] : nullptr;
                wp && wp->is_object())
                wp->erase("tolerance");
            s.add(flat_table(shown, "tfm", {"stability", "continuation"}, "tfm key"));
        }
        const auto z = h5.get("/tfm/z"), t = h5.get("/tfm/t"), phi = h5.get("/tfm/phi");
        const std::size_t cols = z.size(), rows = cols ? phi.size() / cols : 0;
        if (rows > 0) {
            Figure f{"tfm_phi_final",
                     "two-fluid phi profile: first and last snapshot",
                     "z / d_p",
                     "phi",
                     {}};
            f.series.push_back({"t = " + rounded(t.empty() ? 0.0 : t.front(), 4),
                                z,
                                row_of(phi, cols, 0),
                                {},
                                true});
            f.series.push_back({"t = " + rounded(t.empty() ? 0.0 : t.back(), 4),
                                z,
                                row_of(phi, cols, rows - 1),
                                {},
                                true});
            sink.add(s, f);
            if (t.size() == rows) {
                Figure a{"tfm_amplitude_vs_t",
                         "two-fluid wave amplitude max phi - min phi vs t",
                         "t / sqrt(d_p/g)",
                         "max phi - min phi",
                         {}};
                std::vector<double> amp;
                for (std::size_t r = 0; r < rows; ++r) {
                    const auto p = row_of(phi, cols, r);
                    const auto [mn, mx] = std::minmax_element(p.begin(), p.end());
                    amp.push_back(*mx - *mn);
                }
                a.series.push_back({"amplitude", t, amp, {}, true});
                sink.add(s, a);
            }
        }
        secs.push_back(std::move(s));
    }
    const json::Value* st = tfm ? json::find(*tfm, "stability") : nullptr;
    if (st || h5.has("/tfm/stability/k")) {
        Section s{"Two-fluid stability", {}};
        s.text(
            "Linear stability of the uniform state: s(k) of modes exp(i k z + s t); the Hopf "
            "point is where max Re s changes sign.");
        if (st && st->is_object()) {
            Table t{{"tfm.stability key", "value"}, {}};
            flatten(*st, "tfm.stability", t);
            s.add(std::move(t));
        }
        const auto k = h5.get("/tfm/stability/k");
        Figure g{"tfm_growth_rate",
                 "growth rate max Re s(k) of the uniform state",
                 "k d_p",
                 "max Re s",
                 {}};
        g.series.push_back({"max Re s", k, h5.get("/tfm/stability/growth_rate"), {}, true});
        g.series.push_back({"0", k, std::vector<double>(k.size(), 0.0), {}, true});
        sink.add(s, g);
        Figure c{"tfm_phase_speed",
                 "phase speed -Im s / k of the leading mode",
                 "k d_p",
                 "phase speed",
                 {}};
        c.series.push_back({"phase speed", k, h5.get("/tfm/stability/phase_speed"), {}, true});
        sink.add(s, c);
        secs.push_back(std::move(s));
    }
    const json::Value* co = tfm ? json::find(*tfm, "continuation") : nullptr;
    if (co || h5.has("/tfm/continuation/lambda")) {
        Section s{"Two-fluid continuation", {}};
        s.text(
            "Travelling-wave branch in the wavelength lambda (pseudo-arclength), with the "
            "DEM wave on the same axes.");
        if (co && co->is_object()) {
            Table t{{"tfm.continuation key", "value"}, {}};
            flatten(*co, "tfm.continuation", t);
            s.add(std::move(t));
        }
        const auto lam = h5.get("/tfm/continuation/lambda");
        const std::pair<const char*, const char*> q[] = {
            {"amplitude", "amplitude"}, {"speed", "speed"}, {"phi_plateau", "plateau"}};
        for (const auto& [field, shortname] : q) {
            Figure f{std::string("continuation_") + shortname + "_vs_lambda",
                     std::string("two-fluid branch: ") + field + " vs lambda, and the DEM wave",
                     "lambda / d_p",
                     field,
                     {}};
            f.series.push_back(
                {"TFM branch", lam, h5.get(std::string("/tfm/continuation/") + field), {}, true});
            f.series.push_back(dem_point(summary, field));
            sink.add(s, f);
        }
        secs.push_back(std::move(s));
    }
    const auto integrators = h5.list("/tfm/work_precision");
    const auto tolerance_runs = h5.list(kToleranceGroup);
    if (!integrators.empty() || !tolerance_runs.empty()) {
        Section s{"Two-fluid work-precision", {}};
        s.text(
            "Error of the travelling wave against a fine reference vs wall time "
            "(/tfm/work_precision).");
        Figure f{"tfm_work_precision",
                 "work-precision: phase-aligned L1 error of phi vs wall time",
                 "wall time / s",
                 "L1 error",
                 {}};
        f.logscale_x = f.logscale_y = true;
        for (const auto& name : integrators) {
            const std::string g = "/tfm/work_precision/" + name;
            f.series.push_back({name, h5.get(g + "/wall_s"), h5.get(g + "/l1_error"), {}, false});
        }
        f.caption =
            "Grids N, N/2, N/4 of the scene (its integrator and tolerances): each coarser "
            "grid against the finest, the finest by its Richardson estimate (absent when "
            "the grids are not in the asymptotic range). Where these errors lie far above "
            "the tolerance figure's, the grid, not the tolerance, limits the wave.";
        sink.add(s, f);
        add_tolerance_work_precision(h5, summary, sink, s);
        secs.push_back(std::move(s));
    }
}

void add_closed_loop_section(const H5Reader& h5, const json::Value& summary, FigureSink& sink,
                             std::vector<Section>& secs) {
    const json::Value* cl = json::find_path(summary, "compare.closed_loop");
    if (!cl || !cl->is_object()) return;
    Section s{"Closed loop: two-fluid model with the measured closures", {}};
    s.text("The two-fluid (ktgm) model run with each closure set at the DEM's phi_avg = " +
           rounded(number_at(*cl, "phi_avg"), 4) +
           ", St = " + rounded(number_at(*cl, "stokes"), 4) +
           ", e = " + rounded(number_at(*cl, "restitution"), 4) + " and wavelength lambda = " +
           rounded(number_at(*cl, "lambda"), 4) + " (" + value_text(cl->at("cells")) +
           " cells, IDA, t_end = " + rounded(number_at(*cl, "t_end"), 4) + ", gas production " +
           value_text(cl->at("gas_production")) +
           "), started from a small disturbance and from "
           "the DEM's averaged profile. Sets: ktgm_<g0> plain KTGM; phi_max_<g0> with the fitted "
           "effective phi_max; rate_<g0> with the fitted rate corrections Q_KTGM (1 + a|r| + b "
           "r^2) per branch. L1 = (1/lambda) Int |phi_TFM - phi_DEM| dz after the best phase "
           "shift. Ill-posed r range: rates r = (dv/dz)/sqrt(T) where the corrected stress "
           "rises with dv/dz at the uniform state (backward diffusion; 'none' = well-posed on "
           "[-3, 3]). Wall time " +
           rounded(number_at(*cl, "wall_s"), 4) + " s.");
    if (const json::Value* note = json::find(*cl, "note"))
        s.text("Note: " + value_text(*note) + ".");
    if (const json::Value* f = json::find(*cl, "flux")) {
        s.text(
            "Flux check of the DEM start (mixture flux j from the constraint for the DEM "
            "state against the DEM's superficial velocity U_s):");
        Table t{{"compare.closed_loop.flux key", "value"}, {}};
        flatten(*f, "flux", t);
        s.add(std::move(t));
    }
    Table t{{"closure set", "phi_max", "growth at 2 pi/lambda", "lambda_c", "predicts instability",
             "ill-posed r range", "start", "completed", "wave", "speed", "amplitude", "plateau phi",
             "L1 to DEM", "note"},
            {}};
    if (const json::Value* d = json::find(*cl, "dem")) {
        const json::Value* pr = json::find(*d, "present");
        t.rows.push_back({"DEM", "", "", "",
                          pr ? (pr->get<bool>() ? "(DEM shows a wave)" : "(no DEM wave)") : "", "",
                          "", "", pr ? value_text(*pr) : "", rounded(number_at(*d, "speed"), 4),
                          rounded(number_at(*d, "amplitude"), 4),
                          rounded(number_at(*d, "phi_plateau"), 4), "", ""});
    }
    if (const json::Value* sets = json::find(*cl, "sets")) {
        for (const auto& [name, sv] : sets->items()) {
            const json::Value* st = json::find(sv, "stability");
            const std::string growth = st ? rounded(number_at(*st, "growth_at_lambda"), 4) : "n/a";
            const std::string lc = st ? rounded(number_at(*st, "lambda_critical"), 4) : "n/a";
            const std::string pred = st && json::find(*st, "predicts_instability")
                                         ? value_text(st->at("predicts_instability"))
                                         : "n/a";
            const std::string note = json::find(sv, "note") ? value_text(sv.at("note")) : "";
            std::string ill = "none";
            if (st && json::find(*st, "well_posed") && !st->at("well_posed").get<bool>())
                ill = rounded(number_at(*st, "ill_posed_r_min"), 4) + " .. " +
                      rounded(number_at(*st, "ill_posed_r_max"), 4);
            const json::Value* runs = json::find(sv, "runs");
            if (!runs || runs->empty()) {
                std::string why = note;
                if (st && json::find(*st, "message")) {
                    why += ' ';
                    why += value_text(st->at("message"));
                }
                t.rows.push_back({name, rounded(number_at(sv, "phi_max"), 4), growth, lc, pred, ill,
                                  "-", "", "", "", "", "", "", why});
                continue;
            }
            for (const auto& [start, r] : runs->items()) {
                std::string why = note;
                if (const json::Value* f = json::find(r, "failure"); f && !value_text(*f).empty())
                    why += (why.empty() ? "" : "; ") + value_text(*f);
                if (ill != "none" && value_text(r.at("present")) == "true")
                    why += std::string(why.empty() ? "" : "; ") +
                           "ill-posed set: the wave may be a grid-scale artefact";
                t.rows.push_back(
                    {name, rounded(number_at(sv, "phi_max"), 4), growth, lc, pred, ill, start,
                     value_text(r.at("completed")), value_text(r.at("present")),
                     // The phase speed of a decayed disturbance is no wave speed.
                     value_text(r.at("present")) == "true" ? rounded(number_at(r, "speed"), 4)
                                                           : std::string("(decayed)"),
                     rounded(number_at(r, "amplitude"), 4), rounded(number_at(r, "phi_plateau"), 4),
                     rounded(number_at(r, "l1"), 4), why});
            }
        }
    }
    s.text("Outcomes (wave = a wave exists at the end; speed lab frame, positive = rising):");
    s.add(std::move(t));
    // Profiles: each set's final phi, shifted onto the DEM profile, per kind and start.
    const std::string g = "/compare/closed_loop";
    const auto z = h5.get(g + "/z"), dem_phi = h5.get(g + "/dem_phi");
    const double L = h5.scalar(g + "/lambda");
    const auto set_names = h5.list(g + "/sets");
    for (const char* kind : {"ktgm", "phi_max", "rate"}) {
        for (const char* start : {"dem_profile", "disturbance"}) {
            Figure f{std::string("closed_loop_phi_") + kind + "_" + start,
                     std::string("closed loop, ") + kind + " sets, " +
                         (std::string(start) == "dem_profile" ? "DEM start" : "disturbance") +
                         ": final phi (aligned) vs DEM",
                     "z / d_p (DEM co-travelling frame)",
                     "phi",
                     {}};
            bool any = false;
            for (const auto& name : set_names) {
                if (name.rfind(std::string(kind) + "_", 0) != 0) continue;
                if (std::string(kind) == "ktgm" && name.rfind("ktgm_", 0) != 0) continue;
                const std::string q = g + "/sets/" + name + "/" + start;
                const auto phi = h5.get(q + "/phi_final");
                if (phi.size() != z.size() || !std::isfinite(L)) continue;
                const double shift = h5.scalar(q + "/shift");
                std::vector<double> x;
                for (double zi : z)
                    x.push_back(std::fmod(zi - (std::isfinite(shift) ? shift : 0.0) + 2 * L, L));
                f.series.push_back({name, x, phi, {}, true});
                any = true;
            }
            if (!any) continue;
            if (dem_phi.size() == z.size())
                f.series.insert(f.series.begin(), Series{"DEM", z, dem_phi, {}, false});
            sink.add(s, f);
        }
    }
    secs.push_back(std::move(s));
}

}  // namespace bedwave::report::detail
