// The report's sections on the stress analyses of compare/stress_analyses.hpp (issue 15 item
// 4), one per analysis that applies: the Burnett estimate against the measured normal-stress
// difference, the normal-stress differences (with the shear viscosity of a sheared bed), and
// the tensile strength of a cohesive bed against Rumpf. Every number is summary.json's
// {value, sem}; every sentence that concludes is decided from those numbers and their
// standard errors ("resolved" = beyond two standard errors, as in the verdict).
#include <cmath>
#include <string>
#include <vector>

#include "core/format.hpp"
#include "report/headline.hpp"
#include "report/report_doc.hpp"

namespace bedwave::report::detail {

namespace {

std::string vs(const Measured& m) {
    return with_error(m.value, m.sem);
}

std::string text_at(const json::Value& summary, const std::string& path) {
    const json::Value* v = json::find_path(summary, path);
    return v && v->is_string() ? v->get<std::string>() : std::string();
}

// Rows "name | value ± sem" of every {value, sem} below `path`, with dotted names.
void value_rows(const json::Value& v, const std::string& prefix, Table& t) {
    if (!v.is_object()) return;
    if (v.contains("value") && v.contains("sem")) {
        t.rows.push_back(
            {prefix, with_error(json::number_at(v, "value"), json::number_at(v, "sem"))});
        return;
    }
    for (const auto& [k, m] : v.items()) value_rows(m, prefix.empty() ? k : prefix + "." + k, t);
}

Table numbers_table(const json::Value& summary, const std::string& path) {
    Table t{{"summary.json " + path, "value ± standard error"}, {}};
    if (const json::Value* v = json::find_path(summary, path)) value_rows(*v, "", t);
    return t;
}

// y with NaN where keep(y) is false.
template <class Keep>
std::vector<double> masked(std::vector<double> y, Keep keep) {
    for (double& x : y)
        if (!keep(x)) x = std::nan("");
    return y;
}

std::vector<double> magnitudes(std::vector<double> y) {
    for (double& x : y) x = std::fabs(x);
    return y;
}

// A dense profile as a line over its ± standard-error band.
Series band(std::string label, std::vector<double> z, std::vector<double> y,
            std::vector<double> err, const char* colour) {
    Series s{std::move(label), std::move(z), std::move(y), std::move(err), true};
    s.band = true;
    s.style = std::string("lc rgb '") + colour + "'";
    return s;
}

Series line(std::string label, std::vector<double> x, std::vector<double> y, std::string style) {
    Series s{std::move(label), std::move(x), std::move(y), {}, true};
    s.style = std::move(style);
    s.markers = false;
    return s;
}

// -------------------------------------------------------------------- Burnett

void burnett_section(const H5Reader& h5, const json::Value& summary, FigureSink& sink,
                     std::vector<Section>& secs) {
    const std::string B = "compare.burnett.";
    if (!is_true_at(summary, "compare.burnett.applies")) return;
    Section s{"Normal-stress difference against the Burnett estimate", {}};
    const Measured est = measured(summary, B + "max_abs_estimate");
    const Measured mes = measured(summary, B + "max_abs_measured");
    const Measured r = measured(summary, B + "ratio_of_maxima");
    // Judged on the log scale: the ratio's resamples have a long upper tail.
    const Measured lr = measured(summary, B + "log10_ratio_of_maxima");
    const Measured rc = measured(summary, B + "median_ratio.compaction");
    const Measured rd = measured(summary, B + "median_ratio.dilation");
    std::string t =
        "The paper's appendix asks whether sigma_zz - sigma_xx is a Burnett-order effect. The "
        "dominant Burnett term of Sela and Goldhirsch (1998, eq. 46) for this flow is C phi "
        "lambda^2 (du_z/dz)^2, here with C = " +
        rounded(json::number_at(*json::find_path(summary, "compare.burnett"), "C"), 3) +
        " (the paper: of order unity) and Enskog's mean free path lambda = 1/(6 sqrt(2) phi "
        "g0(phi)), g0 Carnahan-Starling, evaluated on the averaged profile. Over z, the largest "
        "estimate is " +
        vs(est) + " and the largest |sigma_zz - sigma_xx| " + vs(mes) +
        " (rho_s g d_p): measured over estimate " + vs(r) + " (log10 " + vs(lr) +
        "); per point, the median of |sigma_zz - sigma_xx| / estimate is " + vs(rc) +
        " on the compaction branch and " + vs(rd) + " on the dilation branch. ";
    if (lr.above(1.0))
        t += "The Burnett estimate is " + vs(r) +
             " times smaller than the measured difference, at least an order of magnitude "
             "(log10 above 1) beyond two standard errors: the difference is not Burnett order.";
    else if (lr.above(0.0))
        t += "The Burnett estimate is " + vs(r) +
             " times smaller than the measured difference, but not resolved to be an order of "
             "magnitude smaller: with C known only to be of order unity, this run does not "
             "rule Burnett-order effects out.";
    else if (lr.below(0.0))
        t += "The Burnett estimate exceeds the measured difference (ratio " + vs(r) +
             "): in this run a Burnett-order effect of that size could account for it.";
    else
        t += "The ratio " + vs(r) + " is not resolved from 1: this run cannot tell.";
    s.text(t);
    // The paper's case (i): the normalised difference, compared between ideal and realistic
    // particles (two runs; the sweep report of cases/paper/ideal.toml sets them side by side).
    const Measured q = measured(summary, B + "normalised_difference.compaction");
    const Measured qd = measured(summary, B + "normalised_difference.dilation");
    const double e = json::number_at(*json::find(summary, "compare"), "restitution");
    s.text("(sigma_zz - sigma_xx)/(Tr(sigma)/3), z-mean over the compaction branch: " + vs(q) +
           " (dilation branch " + vs(qd) + "), at e = " + rounded(e, 3) +
           ". The paper found this ratio 'not a strong function of inelasticity' (ideal e = 1, "
           "mu = 0 against e = 0.9, mu = 0.1), which Burnett-order theory would make a rapidly "
           "increasing function of it: compare this number between such runs.");
    {
        Figure f{"burnett_estimate",
                 "|sigma_zz - sigma_xx| and the Burnett estimate C phi lambda^2 (du_z/dz)^2 vs z",
                 "z / d_p (co-travelling)",
                 "stress / (rho_s g d_p)",
                 {}};
        ErrorBars eb{h5};
        const std::string g = "/compare/burnett/";
        const auto z = h5.get(g + "z");
        const auto m = h5.get(g + "measured");
        const auto err = eb(g + "measured");
        Series pos{"sigma_zz - sigma_xx > 0", z, masked(m, [](double x) { return x > 0.0; }), err};
        pos.style = kDemCompactionStyle;
        Series neg{"sigma_zz - sigma_xx < 0 (magnitude)", z,
                   magnitudes(masked(m, [](double x) { return x < 0.0; })), err};
        neg.style = kDemDilationStyle;
        f.series.push_back(std::move(pos));
        f.series.push_back(std::move(neg));
        f.series.push_back(
            line("Burnett estimate (C = 1)", z, h5.get(g + "estimate"), model_style(1)));
        f.logscale_y = true;
        f.caption =
            "The measured normal-stress difference (points; open where sigma_zz < sigma_xx) "
            "and the Burnett-order estimate of the same profile (line), on a log scale: the "
            "vertical gap is the ratio measured/estimate of the text. The estimate vanishes "
            "where du_z/dz does (the plateau and the branch ends), so the line dips there. " +
            eb.caption();
        sink.add(s, f);
    }
    s.add(numbers_table(summary, "compare.burnett"), "burnett",
          "Burnett estimate against the measured normal-stress difference (± standard errors)");
    secs.push_back(std::move(s));
}

// ---------------------------------------------------- normal-stress differences, shear

void shear_part(const H5Reader& h5, const json::Value& summary, FigureSink& sink, Section& s) {
    const std::string S = "compare.normal_stresses.shear.";
    if (!is_true_at(summary, "compare.normal_stresses.shear.applies")) {
        const std::string why = text_at(summary, S + "reason");
        if (!why.empty())
            s.text("The shear viscosity of a sheared bed is not computed: " + why + ".");
        return;
    }
    const double rate =
        json::number_at(*json::find_path(summary, "compare.normal_stresses.shear"), "shear_rate");
    const Measured mu = measured(summary, S + "mean_mu_shear");
    std::string t = "Sheared bed (Lees-Edwards, du_x/dy = " + rounded(rate, 3) +
                    "): the shear viscosity mu_shear = -sigma_xy/(du_x/dy) (the stress is "
                    "compression-positive, so simple shear has sigma_xy < 0 and mu_shear > 0), "
                    "z-mean " +
                    vs(mu) + ". ";
    if (mu.below(0.0))
        t += "It is negative beyond two standard errors: the sheared bed does not resist the "
             "shear as a viscous fluid would. ";
    const json::Value* models = json::find_path(summary, "compare.normal_stresses.shear.ktgm");
    std::vector<std::string> names;
    if (models && models->is_object()) {
        t += "Against KTGM's mu_s at the local (phi, T), DEM over KTGM (ratio of the z-means; "
             "median of the per-point ratio):";
        for (const auto& [m, mv] : models->items()) {
            names.push_back(m);
            const Measured ratio = measured(summary, S + "ktgm." + m + ".ratio_of_means");
            const Measured med = measured(summary, S + "ktgm." + m + ".median_ratio");
            t += " " + m + " " + vs(ratio) + " (" + vs(med) + ")";
            if (ratio.above(1.0))
                t += ", KTGM too low";
            else if (ratio.below(1.0))
                t += ", KTGM too high";
            else
                t += ", agreeing within two standard errors";
            t += ";";
        }
        t.back() = '.';
    }
    s.text(t);
    if (const Measured lr = measured(summary, S + "burnett_xx_yy.log10_ratio_of_maxima");
        lr.known()) {
        const std::string B = S + "burnett_xx_yy.";
        std::string b =
            "Is sigma_xx - sigma_yy a Burnett-order effect of the shear? The appendix's form with "
            "the applied rate, C phi lambda^2 (du_x/dy)^2 (C and lambda as above), is at most " +
            vs(measured(summary, B + "max_abs_estimate")) + " over z, the measured |sigma_xx - " +
            "sigma_yy| at most " + vs(measured(summary, B + "max_abs_measured")) +
            ": measured over estimate " + vs(measured(summary, B + "ratio_of_maxima")) +
            " (log10 " + vs(lr) + "); per point, the median of |sigma_xx - sigma_yy| / estimate " +
            "is " + vs(measured(summary, B + "median_ratio.compaction")) +
            " on the compaction branch and " + vs(measured(summary, B + "median_ratio.dilation")) +
            " on the dilation branch. ";
        if (lr.above(1.0))
            b += "At least an order of magnitude beyond two standard errors: the xx - yy "
                 "difference is not Burnett order (the appendix's other candidate, collisional "
                 "anisotropy, remains).";
        else if (lr.below(1.0))
            b += "Within an order of magnitude: with C known only to be of order unity, this run "
                 "does not rule a Burnett-order xx - yy difference out.";
        else
            b += "Whether by an order of magnitude is not resolved.";
        s.text(b);
    }
    Figure f{"shear_viscosity",
             "shear viscosity of the sheared bed -sigma_xy/(du_x/dy) vs z, DEM and KTGM mu_s",
             "z / d_p (co-travelling)",
             "mu / (rho_s d_p sqrt(g d_p))",
             {}};
    ErrorBars eb{h5};
    const std::string g = "/compare/normal_stresses/";
    const auto z = h5.get(g + "z");
    Series d{"DEM -sigma_xy/(du_x/dy)", z, h5.get(g + "shear/mu_shear"), eb(g + "shear/mu_shear")};
    d.style = kDemCompactionStyle;
    f.series.push_back(std::move(d));
    for (std::size_t k = 0; k < names.size(); ++k)
        f.series.push_back(line("KTGM mu_s " + names[k], z,
                                h5.get(g + "shear/ktgm/" + names[k] + "/mu_s"), model_style(k)));
    f.range_from_values = true;
    f.caption =
        "The DEM's shear viscosity in the co-travelling frame (points) and KTGM's mu_s at the "
        "measured phi and T of each point (one line per g0 model; none where phi >= phi_max). " +
        eb.caption();
    sink.add(s, f);
}

void normal_stress_section(const H5Reader& h5, const json::Value& summary, FigureSink& sink,
                           std::vector<Section>& secs) {
    const std::string N = "compare.normal_stresses.";
    if (!is_true_at(summary, "compare.normal_stresses.applies")) return;
    Section s{"Normal-stress differences", {}};
    const bool sheared = is_true_at(summary, "compare.normal_stresses.shear.applies");
    const Measured zc = measured(summary, N + "zz_minus_xx.compaction");
    const Measured yc = measured(summary, N + "xx_minus_yy.compaction");
    const Measured rc = measured(summary, N + "xx_yy_over_zz_xx.compaction");
    const Measured ra = measured(summary, N + "xx_yy_over_zz_xx.all");
    std::string t = "z-means on the compaction branch: sigma_zz - sigma_xx " + vs(zc) +
                    ", sigma_xx - sigma_yy " + vs(yc) + "; |sigma_xx - sigma_yy| / |sigma_zz - " +
                    "sigma_xx| of the means " + vs(rc) + " on the compaction branch, " + vs(ra) +
                    " over the whole profile. ";
    if (rc.below(1.0 / 3.0))
        t += "sigma_xx - sigma_yy is much smaller than sigma_zz - sigma_xx on the compaction "
             "branch (below a third beyond two standard errors).";
    else if (rc.above(1.0 / 3.0))
        t += "sigma_xx - sigma_yy is not much smaller than sigma_zz - sigma_xx on the "
             "compaction branch (above a third beyond two standard errors).";
    else
        t += "Whether sigma_xx - sigma_yy is much smaller than sigma_zz - sigma_xx on the "
             "compaction branch is not resolved.";
    t += sheared ? " This is the paper's case (ii): in a sheared bed xx and yy could differ by "
                   "Burnett-order effects or collisional anisotropy, and that difference is "
                   "set beside the one compaction and dilation make."
                 : " Without shear x and y are equivalent, so this checks the symmetry only; "
                   "the paper's case (ii) is a sheared run (box.shear_rate != 0).";
    s.text(t);
    {
        Figure f{"normal_stress_differences",
                 "normal-stress differences sigma_zz - sigma_xx and sigma_xx - sigma_yy vs z",
                 "z / d_p (co-travelling)",
                 "stress / (rho_s g d_p)",
                 {}};
        ErrorBars eb{h5};
        const std::string g = "/compare/normal_stresses/";
        const auto z = h5.get(g + "z");
        f.series.push_back(band("sigma_zz - sigma_xx", z, h5.get(g + "zz_minus_xx"),
                                eb(g + "zz_minus_xx"), "#1f3b73"));
        f.series.push_back(band("sigma_xx - sigma_yy", z, h5.get(g + "xx_minus_yy"),
                                eb(g + "xx_minus_yy"), "#d62728"));
        f.caption =
            "The two normal-stress differences of the averaged wave, ± one standard error as a "
            "band. sigma_zz - sigma_xx follows compaction and dilation; sigma_xx - sigma_yy is "
            "what the two transverse directions differ by. " +
            eb.caption();
        sink.add(s, f);
    }
    shear_part(h5, summary, sink, s);
    s.add(numbers_table(summary, "compare.normal_stresses"), "normal_stress_differences",
          "Normal-stress differences (z-means per branch and over the profile) and the shear "
          "viscosity (± standard errors)");
    secs.push_back(std::move(s));
}

// -------------------------------------------------------------------- tensile

void tensile_section(const H5Reader& h5, const json::Value& summary, FigureSink& sink,
                     std::vector<Section>& secs) {
    const std::string T = "compare.tensile.";
    if (!is_true_at(summary, "compare.tensile.applies")) return;
    const json::Value& node = *json::find_path(summary, "compare.tensile");
    Section s{"Tensile strength of the cohesive bed", {}};
    const Measured pmin = measured(summary, T + "min_pressure");
    const Measured phi = measured(summary, T + "phi_at_min");
    const Measured z = measured(summary, T + "z_at_min");
    const Measured ru = measured(summary, T + "rumpf");
    const Measured rp = measured(summary, T + "rumpf_at_plateau");
    const Measured pp = measured(summary, T + "phi_plateau");
    std::string t = "Bo = " + rounded(json::number_at(node, "bond_number"), 3) +
                    ", so the largest bond force is F_max = Bo pi/6 = " +
                    rounded(json::number_at(node, "force_at_contact"), 4) +
                    ". The most negative Tr(sigma)/3 of the averaged profile is " + vs(pmin) +
                    ", at z = " + vs(z) + " (" + text_at(summary, T + "branch_at_min") +
                    " branch), phi = " + vs(phi) +
                    ". Rumpf's tensile strength (9/8)((1 - eps)/eps) F_max/d^2, eps = 1 - phi, "
                    "is " +
                    vs(ru) + " at that phi and " + vs(rp) + " at the plateau phi " + vs(pp) + ". ";
    if (!is_true_at(summary, "compare.tensile.tensile")) {
        t += "Tr(sigma)/3 never goes negative: the bed is not in tension in this run, so there "
             "is no tensile strength to compare with Rumpf's.";
    } else {
        const Measured m = measured(summary, T + "measured");
        const Measured r = measured(summary, T + "ratio");
        const Measured lr = measured(summary, T + "log10_ratio");  // judged on this scale
        const double f3 = std::log10(3.0);  // "about an order of magnitude": ten within 3x
        t += "The measured tensile strength -min Tr(sigma)/3 is " + vs(m);
        if (!m.above(0.0)) {
            t += ", not resolved from zero: the tension is within the noise of this run.";
        } else {
            t += " (the bed is in tension beyond two standard errors); Rumpf over measured " +
                 vs(r) + " (log10 " + vs(lr) + "). ";
            if (lr.above(0.0)) {
                t += "The measured strength is " + vs(r) + " times smaller than Rumpf's";
                if (lr.above(1.0 - f3) && lr.below(1.0 + f3))
                    t += ", about an order of magnitude, as the paper found (the bed breaks "
                         "along its weakest plane, not all bonds at once).";
                else if (lr.above(1.0 + f3))
                    t += ", more than the paper's order of magnitude.";
                else if (lr.below(1.0 - f3))
                    t += ", less than the paper's order of magnitude.";
                else
                    t += "; whether by about an order of magnitude is not resolved.";
            } else if (lr.below(0.0)) {
                t += "The measured strength exceeds Rumpf's estimate.";
            } else {
                t += "Measured and Rumpf's strength agree within two standard errors.";
            }
        }
    }
    s.text(t);
    {
        Figure f{"tensile_pressure",
                 "Tr(sigma)/3 vs z and -Rumpf's tensile strength",
                 "z / d_p (co-travelling)",
                 "Tr(sigma)/3 / (rho_s g d_p)",
                 {}};
        ErrorBars eb{h5};
        const std::string P = "/dem/profiles/";
        const auto zz = h5.get(P + "z");
        f.series.push_back(
            band("DEM Tr(sigma)/3", zz, h5.get(P + "pressure"), eb(P + "pressure"), "#1f3b73"));
        if (!zz.empty()) {
            const double lo = zz.front(), hi = zz.back();
            f.series.push_back(line("zero", {lo, hi}, {0.0, 0.0}, "lc rgb '#555555' dt 3 lw 1"));
            if (ru.known())
                f.series.push_back(line("-Rumpf at phi(min)", {lo, hi}, {-ru.value, -ru.value},
                                        model_style(1) + " dt 2"));
            if (rp.known())
                f.series.push_back(line("-Rumpf at the plateau phi", {lo, hi},
                                        {-rp.value, -rp.value}, model_style(2) + " dt 4"));
        }
        f.caption =
            "The mean normal stress of the averaged wave (± one standard error as a band) and "
            "minus Rumpf's tensile strength at the phi of the most negative point and at the "
            "plateau phi (dashed): where Tr(sigma)/3 < 0 the assembly is in tension, and it "
            "breaks up at its most negative value, which the paper reads as the bed's "
            "tensile strength. " +
            eb.caption();
        sink.add(s, f);
    }
    s.add(numbers_table(summary, "compare.tensile"), "tensile",
          "Tensile strength against Rumpf (± standard errors)");
    secs.push_back(std::move(s));
}

}  // namespace

void add_stress_sections(const H5Reader& h5, const json::Value& summary, FigureSink& sink,
                         std::vector<Section>& secs) {
    burnett_section(h5, summary, sink, secs);
    normal_stress_section(h5, summary, sink, secs);
    tensile_section(h5, summary, sink, secs);
}

}  // namespace bedwave::report::detail
