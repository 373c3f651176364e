// The figures of the report in the style of the paper (issue 14): the wave as four stacked
// panels on one z axis, and the branch figures, each with the KTGM curve of every g0 model
// beside the DEM points and their standard errors.
//
// KTGM on the branch figures. Where the closure depends on T (p_s, and the T relation), it is
// drawn at the DEM's own (phi, T) of each branch point, one curve per branch (solid
// compaction, dashed dilation): the values /compare/<branch>/ktgm/<g0>/... of the compare stage.
// Where it depends on phi alone (1 + 2(1+e) phi g0, g0, mu_s/sqrt(T), mu_b/sqrt(T),
// mu_b/mu_s: T cancels), it is one curve per model on a phi grid over the branches' range,
// from the closures directly (closures/ktgm.hpp).
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "closures/g0.hpp"
#include "closures/ktgm.hpp"
#include "closures/registry.hpp"
#include "compare/analysis.hpp"
#include "core/format.hpp"
#include "report/headline.hpp"
#include "report/report_doc.hpp"

namespace bedwave::report::detail {

const char* const kDemCompactionStyle = "lc rgb '#000000' pt 7 ps 0.55";
const char* const kDemDilationStyle = "lc rgb '#8a8a8a' pt 6 ps 0.6";

std::string model_style(std::size_t k) {
    static const char* const colours[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e",
                                          "#9467bd", "#8c564b", "#17becf"};
    std::string s = "lc rgb '";
    s += colours[k % (sizeof colours / sizeof colours[0])];
    s += "'";
    return s;
}

std::vector<double> ErrorBars::operator()(const std::string& path) {
    if (h5.has(path + "_sem")) {
        used_sem = true;
        return h5.get(path + "_sem");
    }
    std::vector<double> sd = h5.get(path + "_std");
    used_std = used_std || !sd.empty();
    return sd;
}

std::string ErrorBars::caption() const {
    if (used_std)
        return used_sem ? "Error bars: standard errors (block bootstrap) where the file has "
                          "them, else snapshot standard deviation (no standard error in this "
                          "file)."
                        : "Error bars: snapshot standard deviation (no standard error in this "
                          "file).";
    return used_sem ? "Error bars: standard errors (block bootstrap)." : "";
}

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The phi range of both branches' points.
std::pair<double, double> branch_phi_range(const H5Reader& h5) {
    double lo = INFINITY, hi = -INFINITY;
    for (const char* b : {"compaction", "dilation"}) {
        std::string g = "/compare/";
        g += b;
        for (double p : h5.get(g + "/phi"))
            if (std::isfinite(p)) {
                lo = std::min(lo, p);
                hi = std::max(hi, p);
            }
    }
    return {lo, hi};
}

// A closure of phi alone on a grid of `n` points over [lo, hi], stopping short of the model's
// phi_max (where the diverging forms refuse). Empty when the model is unknown.
Series phi_curve(const std::string& model, double e, double lo, double hi,
                 double (*f)(double phi, const closures::KtgmParams& p), std::size_t k) {
    Series s{"KTGM " + model, {}, {}, {}, true};
    s.style = model_style(k) + " dt 1";
    closures::KtgmParams p;
    try {
        const auto& m = closures::g0_model(model);
        p.g0 = m.kind;
        p.phi_max = m.phi_max_default;
    } catch (const std::exception&) {
        return s;
    }
    p.restitution = e;
    if (!(lo < hi)) return s;
    const double top = std::min(hi, p.phi_max - 2e-3);
    const int n = 120;
    for (int i = 0; i <= n; ++i) {
        const double phi = lo + (top - lo) * i / n;
        if (!(phi < p.phi_max)) break;
        s.x.push_back(phi);
        s.y.push_back(f(phi, p));
    }
    return s;
}

// One phi_curve per g0 model, in the models' order (their colours follow it).
void add_phi_curves(Figure& f, const std::vector<std::string>& models, double e, double lo,
                    double hi, double (*fn)(double phi, const closures::KtgmParams& p)) {
    for (std::size_t k = 0; k < models.size(); ++k)
        f.series.push_back(phi_curve(models[k], e, lo, hi, fn, k));
}

double eos_factor(double phi, const closures::KtgmParams& p) {
    return 1.0 + 2.0 * (1.0 + p.restitution) * phi * closures::g0(p.g0, phi, p.phi_max);
}
double g0_of(double phi, const closures::KtgmParams& p) {
    return closures::g0(p.g0, phi, p.phi_max);
}
double mu_s_reduced(double phi, const closures::KtgmParams& p) {
    return closures::shear_viscosity(phi, 1.0, p);  // mu_s / sqrt(T)
}
double mu_b_reduced(double phi, const closures::KtgmParams& p) {
    return closures::bulk_viscosity(phi, 1.0, p);  // mu_b / sqrt(T)
}
double mu_ratio(double phi, const closures::KtgmParams& p) {
    return closures::bulk_viscosity(phi, 1.0, p) / closures::shear_viscosity(phi, 1.0, p);
}

// The DEM points of /compare/<branch>/<field> against phi with their error bars; viscosity
// estimates masked where ill-conditioned (compare::mask_ill_conditioned).
Series dem_points(const H5Reader& h5, ErrorBars& eb, const std::string& branch,
                  const std::string& field, const std::string& label, bool mask) {
    const std::string g = "/compare/" + branch;
    std::vector<double> y = h5.get(g + "/" + field);
    if (mask) y = compare::mask_ill_conditioned(std::move(y), h5.get(g + "/dudz_over_sqrtT"));
    Series s{label, h5.get(g + "/phi"), std::move(y), eb(g + "/" + field), false};
    s.style = branch == "compaction" ? kDemCompactionStyle : kDemDilationStyle;
    return s;
}

// KTGM at the DEM points of one branch, /compare/<branch>/ktgm/<model>/<field> (or computed
// by `f` from the branch arrays), a line per model; the dilation curve has no key entry.
Series branch_curve(const std::string& branch, const std::string& model, std::size_t k,
                    std::vector<double> phi, std::vector<double> y) {
    Series s{branch == "compaction" ? "KTGM " + model : "", std::move(phi), std::move(y), {}, true};
    s.style = model_style(k) + (branch == "compaction" ? " dt 1" : " dt 2");
    s.markers = false;
    return s;
}

// argmax of v (NaN-skipping); v.size() when none.
std::size_t argmax(const std::vector<double>& v) {
    std::size_t best = v.size();
    for (std::size_t i = 0; i < v.size(); ++i)
        if (std::isfinite(v[i]) && (best == v.size() || v[i] > v[best])) best = i;
    return best;
}

std::string branch_at(const std::vector<double>& branch, std::size_t i) {
    if (i >= branch.size()) return "";
    return branch[i] < -0.5 ? "compaction" : (branch[i] > 0.5 ? "dilation" : "neither");
}

}  // namespace

void add_wave_section(const H5Reader& h5, const json::Value& summary, FigureSink& sink,
                      std::vector<Section>& secs) {
    const std::string P = "/dem/profiles/";
    const auto z = h5.get(P + "z");
    if (z.empty()) return;
    Section s{"The wave", {}};
    Figure f{"wave", "the DEM wave in its co-travelling frame", "z / d_p (co-travelling)", "", {}};
    ErrorBars eb{h5};
    const std::pair<const char*, const char*> fields[] = {
        {"phi", "phi"}, {"u_z", "u_z"}, {"T", "T"}, {"pressure", "Tr(sigma)/3"}};
    for (const auto& [field, label] : fields) {
        Panel p{label, {}};
        Series band{std::string("DEM ") + label, z, h5.get(P + field), eb(P + field), true};
        band.band = true;
        band.style = "lc rgb '#1f3b73'";
        p.series.push_back(std::move(band));
        f.panels.push_back(std::move(p));
    }
    const Measured speed = measured(summary, "dem.estimates.speed");
    const json::Value* w = json::find_path(summary, "dem.wave");
    const double cv = speed.known() ? speed.value : (w ? json::number_at(*w, "speed") : kNaN);
    f.arrow_label = std::isfinite(cv)
                        ? std::string("wave travels to ") + (cv >= 0 ? "+z" : "-z") +
                              " (c = " + with_error(cv, speed.sem) + "); gravity to -z"
                        : std::string("gravity to -z");
    // The compaction branch shaded: contiguous runs of branch = -1, each from half a grid step
    // before its first point to half a step after its last.
    {
        const auto brr = h5.get(P + "branch");
        if (brr.size() == z.size() && z.size() > 1) {
            const double h = z[1] - z[0];
            for (std::size_t i = 0; i < z.size();) {
                if (!(brr[i] < -0.5)) {
                    ++i;
                    continue;
                }
                std::size_t j = i;
                while (j + 1 < z.size() && brr[j + 1] < -0.5) ++j;
                f.shaded.push_back({z[i] - 0.5 * h, z[j] + 0.5 * h});
                i = j + 1;
            }
        }
    }
    // What to see, from the data: where T and the stress peak, and on which branch.
    const auto T = h5.get(P + "T"), pr = h5.get(P + "pressure"), phi = h5.get(P + "phi");
    const auto br = h5.get(P + "branch");
    std::string what =
        "The four fields of the averaged wave on one z axis, one wavelength; the "
        "wave travels to the right (+z), gravity points left. The tinted "
        "background marks the compaction branch (du_z/dz < 0: particles raining "
        "through the void land on the plug below it), the rest is dilation or "
        "neither; the bands around the lines are ± one standard error. ";
    const std::size_t iT = argmax(T), ip = argmax(pr), iphi = argmax(phi);
    if (iT < z.size() && ip < z.size() && iphi < z.size()) {
        what += "Here T peaks at z = " + rounded(z[iT], 3) + " (" + branch_at(br, iT) +
                " branch) and Tr(sigma)/3 at z = " + rounded(z[ip], 3) + " (" + branch_at(br, ip) +
                "); phi is largest at z = " + rounded(z[iphi], 3) + ".";
    }
    if (!eb.caption().empty() && eb.used_std) what += " " + eb.caption();
    f.caption = what;
    if (sink.add(s, f)) secs.push_back(std::move(s));
}

void add_branch_section(const H5Reader& h5, const json::Value& summary, FigureSink& sink,
                        std::vector<Section>& secs) {
    if (!h5.has("/compare/compaction/phi") && !h5.has("/compare/dilation/phi")) return;
    Section s{"KTGM on the branches", {}};
    const std::vector<std::string> models = compared_g0_models(summary);
    double e = 0.9;
    if (const json::Value* r = json::find_path(summary, "compare.restitution"); r && r->is_number())
        e = r->get<double>();
    const auto [lo, hi] = branch_phi_range(h5);
    s.text(
        "Each figure sets the DEM's compaction points (filled) and dilation points (open), "
        "with their standard errors, beside the KTGM curve of every g0 model (one colour per "
        "model, e = " +
        rounded(e, 3) +
        "). Where KTGM depends on T it is evaluated at the "
        "measured T of each branch point: solid on compaction, dashed on dilation.");
    const char* branches[] = {"compaction", "dilation"};
    auto add_dem = [&](Figure& f, ErrorBars& eb, const std::string& field, bool mask,
                       const std::string& prefix = "DEM ") {
        for (const char* b : branches)
            f.series.push_back(dem_points(h5, eb, b, field, prefix + b, mask));
    };
    // T: the DEM's T against KTGM's EOS read for T at the measured pressure.
    {
        Figure f{"T_vs_phi",
                 "granular temperature T vs phi: DEM and KTGM's EOS at the measured pressure",
                 "phi",
                 "T",
                 {}};
        ErrorBars eb{h5};
        add_dem(f, eb, "T", false);
        for (std::size_t k = 0; k < models.size(); ++k)
            for (const char* b : branches) {
                const std::string g = std::string("/compare/") + b;
                const auto phi = h5.get(g + "/phi"), p = h5.get(g + "/pressure"),
                           ef = h5.get(g + "/ktgm/" + models[k] + "/eos_factor");
                if (phi.size() != p.size() || ef.size() != p.size()) continue;
                std::vector<double> T(p.size());
                for (std::size_t i = 0; i < p.size(); ++i) T[i] = p[i] / (phi[i] * ef[i]);
                f.series.push_back(branch_curve(b, models[k], k, phi, T));
            }
        f.logscale_y = true;
        f.caption =
            "The DEM's T (points) against the T that KTGM's equation of state p_s = phi "
            "T (1 + 2(1+e) phi g0) needs to give the measured Tr(sigma)/3 (curves). The "
            "compaction branch is hotter than the dilation branch at equal phi; where a "
            "curve lies below the points KTGM's EOS overpredicts the pressure at the "
            "measured T. " +
            eb.caption();
        sink.add(s, f);
    }
    // Tr(sigma)/3 against p_s at the measured (phi, T).
    {
        Figure f{"pressure_vs_phi",
                 "Tr(sigma)/3 vs phi: DEM and KTGM p_s at the measured (phi, T)",
                 "phi",
                 "Tr(sigma)/3",
                 {}};
        ErrorBars eb{h5};
        add_dem(f, eb, "pressure", false);
        for (std::size_t k = 0; k < models.size(); ++k)
            for (const char* b : branches) {
                const std::string g = std::string("/compare/") + b;
                f.series.push_back(branch_curve(b, models[k], k, h5.get(g + "/phi"),
                                                h5.get(g + "/ktgm/" + models[k] + "/p_s")));
            }
        f.logscale_y = true;
        f.caption =
            "The measured mean normal stress (points) and KTGM's p_s evaluated at each "
            "point's measured phi and T (curves). Compaction and dilation differ at equal "
            "phi by the factor of the headline; KTGM follows the branches only through T. " +
            eb.caption();
        sink.add(s, f);
    }
    // The reduced pressure against the EOS factor.
    {
        Figure f{"reduced_pressure_vs_phi",
                 "Tr(sigma)/(3 phi T) vs phi: DEM and KTGM 1 + 2(1+e) phi g0",
                 "phi",
                 "Tr(sigma)/(3 phi T)",
                 {}};
        ErrorBars eb{h5};
        add_dem(f, eb, "reduced_pressure", false);
        add_phi_curves(f, models, e, lo, hi, eos_factor);
        f.logscale_y = true;
        f.caption =
            "Pressure scaled by phi T: KTGM's EOS makes it a function of phi alone "
            "(curves). If the EOS held, both branches would lie on one curve; the gap "
            "between compaction and dilation points at equal phi is the path dependence "
            "that p_s(phi, T) cannot describe. " +
            eb.caption();
        sink.add(s, f);
    }
    // g at contact.
    {
        Figure f{"g_contact_vs_phi",
                 "radial distribution at contact vs phi: DEM and g0 models",
                 "phi",
                 "g at contact",
                 {}};
        ErrorBars eb{h5};
        add_dem(f, eb, "g_contact", false);
        add_phi_curves(f, models, e, lo, hi, g0_of);
        f.logscale_y = true;
        f.caption =
            "The DEM's g at contact (extrapolated from five shells) against the "
            "equilibrium g0 of each model. A gap between the branches at equal phi is the "
            "path dependence of the structure that every g0(phi) misses. " +
            eb.caption();
        sink.add(s, f);
    }
    // mu_s / sqrt(T).
    {
        Figure f{"mu_s_over_sqrtT",
                 "mu_s/sqrt(T) vs phi: DEM estimate [mu_s] and KTGM (|du_z/dz|/sqrt(T) >= 0.1)",
                 "phi",
                 "mu_s/sqrt(T)",
                 {}};
        ErrorBars eb{h5};
        add_dem(f, eb, "mu_s_over_sqrtT", true);
        add_phi_curves(f, models, e, lo, hi, mu_s_reduced);
        f.range_from_values = true;
        f.caption =
            "The effective shear viscosity from sigma_zz - Tr(sigma)/3 = -(4/3) mu_s "
            "du_z/dz, scaled by sqrt(T), against KTGM's (a function of phi alone). A "
            "Newtonian KTGM would put both branches on its curve; on the dilation branch "
            "the estimate is near zero or negative. Points with |du_z/dz|/sqrt(T) < 0.1 "
            "are left out (the estimate divides by the rate). " +
            eb.caption();
        sink.add(s, f);
    }
    // mu_b / sqrt(T).
    {
        Figure f{"mu_b_over_sqrtT",
                 "mu_b/sqrt(T) vs phi on the compaction branch: estimates [compute], [compute2] "
                 "and KTGM",
                 "phi",
                 "mu_b/sqrt(T)",
                 {}};
        ErrorBars eb{h5};
        Series a = dem_points(h5, eb, "compaction", "mu_b_over_sqrtT", "DEM [compute]", true);
        Series b = dem_points(h5, eb, "compaction", "mu_b2_over_sqrtT", "DEM [compute2]", true);
        b.style = "lc rgb '#000000' pt 4 ps 0.6";
        f.series.push_back(std::move(a));
        f.series.push_back(std::move(b));
        add_phi_curves(f, models, e, lo, hi, mu_b_reduced);
        f.range_from_values = true;
        f.caption =
            "The bulk viscosity on the compaction branch by the paper's two estimates "
            "(the dilation branch at equal phi standing in for p_s), scaled by sqrt(T), "
            "against KTGM's mu_b = (4/3) phi^2 g0 (1+e) sqrt(T/pi). " +
            eb.caption();
        sink.add(s, f);
    }
    // mu_b / mu_s: the measured ratio against KTGM's own.
    {
        Figure f{"mu_b_over_mu_s",
                 "mu_b/mu_s vs phi on the compaction branch: the DEM and KTGM (its own ratio)",
                 "phi",
                 "mu_b/mu_s",
                 {}};
        ErrorBars eb{h5};
        const std::string g = "/compare/compaction";
        std::vector<double> y = h5.get(g + "/mu_b_over_mu_s");
        std::vector<double> err = eb(g + "/mu_b_over_mu_s");
        if (y.empty()) {  // a file from before the ratio: from the two estimates, no error bars
            const auto rate = h5.get(g + "/dudz_over_sqrtT");
            const auto mb = compare::mask_ill_conditioned(h5.get(g + "/mu_b"), rate);
            const auto ms = compare::mask_ill_conditioned(h5.get(g + "/mu_s"), rate);
            if (mb.size() == ms.size())
                for (std::size_t i = 0; i < mb.size(); ++i) y.push_back(mb[i] / ms[i]);
            err.clear();
        }
        Series d{"DEM [compute] / [mu_s]", h5.get(g + "/phi"), std::move(y), std::move(err), false};
        d.style = kDemCompactionStyle;
        f.series.push_back(std::move(d));
        add_phi_curves(f, models, e, lo, hi, mu_ratio);
        if (lo < hi) {
            Series one{"mu_b = mu_s", {lo, hi}, {1.0, 1.0}, {}, true};
            one.style = "lc rgb '#555555' dt 3 lw 1";
            one.markers = false;
            f.series.push_back(std::move(one));
        }
        f.range_from_values = true;
        std::string factor;
        const Measured r = measured(summary, "compare.branches.compaction.mu_b_over_mu_s");
        if (r.known())
            factor =
                " Over the branch, the medians give mu_b/mu_s = " + with_error(r.value, r.sem) +
                " (headline).";
        f.caption =
            "KTGM's own mu_b/mu_s (curves, independent of T) exceeds 1 above phi ~ 0.36 "
            "with Gidaspow's mu_s, so the paper's 'KTGM has mu_b < mu_s' holds only for "
            "dilute states; what sets the DEM apart is how far its ratio (points, per "
            "branch point) lies above KTGM's at the same phi." +
            factor + " " + eb.caption();
        sink.add(s, f);
    }
    if (!s.blocks.empty()) secs.push_back(std::move(s));
}

}  // namespace bedwave::report::detail
