// The verdict of a run (report/headline.hpp) and the report section that opens with it.
#include "report/headline.hpp"

#include <algorithm>
#include <cmath>

#include "closures/g0.hpp"
#include "closures/registry.hpp"
#include "continuum/model.hpp"
#include "continuum/stability.hpp"
#include "core/format.hpp"
#include "core/scene.hpp"
#include "report/report_doc.hpp"

namespace bedwave::report {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double number_path(const json::Value& v, const std::string& path) {
    const json::Value* x = json::find_path(v, path);
    return x && (x->is_number() || x->is_null()) ? json::number_or_nan(*x) : kNaN;
}

std::string vs(const Measured& m) {
    return with_error(m.value, m.sem);
}

// A ratio with 1 = "no effect" (compaction over dilation, DEM over KTGM): holds when it is
// resolved above 1, fails when resolved below 1, and is not resolved otherwise (a ratio within
// two standard errors of 1 neither shows the effect nor rules it out).
Verdict above_one(const Measured& m) {
    if (!m.differs_from(1.0)) return Verdict::undetermined;
    return m.value > 1.0 ? Verdict::holds : Verdict::fails;
}

// An effect in either direction (path dependence): holds when resolved from 1.
Verdict differs_from_one(const Measured& m) {
    return m.differs_from(1.0) ? Verdict::holds : Verdict::undetermined;
}

Verdict both(Verdict a, Verdict b) {
    if (a == Verdict::fails || b == Verdict::fails) return Verdict::fails;
    if (a == Verdict::holds && b == Verdict::holds) return Verdict::holds;
    return Verdict::undetermined;
}

// The claims of the appendix and of the cohesion section (SPEC 8) from the stress analyses
// (compare/stress_analyses.hpp), each only when its analysis ran.
void stress_claims(const json::Value& summary, std::vector<Claim>& out) {
    auto applies = [&](const char* path) { return detail::is_true_at(summary, path); };
    if (applies("compare.burnett.applies")) {
        const Measured r = measured(summary, "compare.burnett.ratio_of_maxima");
        const Measured lr = measured(summary, "compare.burnett.log10_ratio_of_maxima");
        if (r.known())
            out.push_back({"sigma_zz - sigma_xx is not a Burnett-order effect (appendix)",
                           "largest |sigma_zz - sigma_xx| over the largest Burnett estimate C "
                           "phi lambda^2 (du_z/dz)^2 (C = 1): " +
                               vs(r) + " (log10 " + vs(lr) + ")",
                           "log10 of the ratio above 1 beyond two standard errors (below 0: "
                           "does not hold)",
                           lr.above(1.0)   ? Verdict::holds
                           : lr.below(0.0) ? Verdict::fails
                                           : Verdict::undetermined});
    }
    if (applies("compare.normal_stresses.shear.applies")) {
        const Measured r = measured(summary, "compare.normal_stresses.xx_yy_over_zz_xx.compaction");
        const Measured a = measured(summary, "compare.normal_stresses.xx_yy_over_zz_xx.all");
        if (r.known())
            out.push_back(
                {"A sheared bed keeps sigma_zz - sigma_xx much larger than sigma_xx - "
                 "sigma_yy (appendix)",
                 "|sigma_xx - sigma_yy| / |sigma_zz - sigma_xx| of the z-means: " + vs(r) +
                     " on the compaction branch, " + vs(a) + " over the profile",
                 "the compaction-branch ratio below 1/3 beyond two standard errors "
                 "(above 1/3: does not hold)",
                 r.below(1.0 / 3.0)   ? Verdict::holds
                 : r.above(1.0 / 3.0) ? Verdict::fails
                                      : Verdict::undetermined});
    }
    if (applies("compare.tensile.applies")) {
        const Measured p = measured(summary, "compare.tensile.min_pressure");
        const json::Value* b = json::find_path(summary, "compare.tensile.branch_at_min");
        const std::string where = b && b->is_string() ? b->get<std::string>() : "";
        if (p.known())
            out.push_back({"A cohesive bed is in tension (Tr(sigma)/3 < 0) in the dilation region",
                           "most negative Tr(sigma)/3 " + vs(p) + " (" + where + " branch)",
                           "the minimum below 0 beyond two standard errors and on the dilation "
                           "branch (above 0, or tensile elsewhere: does not hold)",
                           p.below(0.0)   ? (where == "dilation" ? Verdict::holds : Verdict::fails)
                           : p.above(0.0) ? Verdict::fails
                                          : Verdict::undetermined});
        const Measured r = measured(summary, "compare.tensile.ratio");
        const Measured lr = measured(summary, "compare.tensile.log10_ratio");
        const double f3 = std::log10(3.0);  // ten within a factor 3
        if (r.known() && p.below(0.0))
            out.push_back({"The tensile strength is about an order of magnitude below Rumpf's",
                           "Rumpf's (9/8)((1 - eps)/eps) F_max at the phi of the minimum over "
                           "the measured -min Tr(sigma)/3: " +
                               vs(r) + " (log10 " + vs(lr) + ")",
                           "log10 of the ratio within 1 +- log10(3) (ten within a factor 3) "
                           "beyond two standard errors; outside it beyond two standard errors: "
                           "does not hold",
                           lr.above(1.0 - f3) && lr.below(1.0 + f3)   ? Verdict::holds
                           : lr.below(1.0 - f3) || lr.above(1.0 + f3) ? Verdict::fails
                                                                      : Verdict::undetermined});
    }
}

}  // namespace

bool Measured::differs_from(double ref) const {
    return std::isfinite(value) && std::isfinite(sem) && sem > 0.0 &&
           std::fabs(value - ref) > 2.0 * sem;
}

bool Measured::above(double ref) const {
    return std::isfinite(value) && std::isfinite(sem) && value - 2.0 * sem > ref;
}

bool Measured::below(double ref) const {
    return std::isfinite(value) && std::isfinite(sem) && value + 2.0 * sem < ref;
}

Measured measured(const json::Value& summary, const std::string& path) {
    Measured m;
    // A number stored with its error, {value, sem} (dem.estimates, the stress analyses).
    if (const json::Value* e = json::find_path(summary, path); e && e->is_object()) {
        m.value = json::number_at(*e, "value");
        m.sem = json::number_at(*e, "sem");
        if (const double s = json::number_at(*e, "sem_scaled"); s > m.sem) {
            m.sem = s;
            m.scaled = true;
        }
        return m;
    }
    if (path.rfind("dem.estimates.", 0) == 0) return m;
    m.value = number_path(summary, path);
    if (path.rfind("compare.", 0) == 0) {
        std::string sem_path = "compare.sem.";
        sem_path += path.substr(8);
        m.sem = number_path(summary, sem_path);
    }
    return m;
}

std::string verdict_text(Verdict v) {
    switch (v) {
        case Verdict::holds:
            return "holds";
        case Verdict::fails:
            return "does not hold";
        default:
            return "not resolved";
    }
}

std::vector<std::string> compared_g0_models(const json::Value& summary) {
    std::vector<std::string> out;
    for (const char* b : {"compaction", "dilation"}) {
        std::string p = "compare.branches.";
        p += b;
        p += ".g0_models";
        if (const json::Value* m = json::find_path(summary, p); m && m->is_object())
            for (const auto& [name, v] : m->items())
                if (std::find(out.begin(), out.end(), name) == out.end()) out.push_back(name);
    }
    return out;
}

std::vector<Claim> evaluate_claims(const json::Value& summary) {
    std::vector<Claim> out;
    // A bed at rest (a frozen pattern, dem.wave.travelling = false) has no wave and no
    // branches of one: it touches none of the claims, which are about travelling waves.
    if (const json::Value* dem = json::find(summary, "dem"); dem && !standing_pattern(*dem).empty())
        return out;
    const std::string C = "compare.branches.compaction.";
    // 1. Waves rise as plugs.
    if (const json::Value* present = json::find_path(summary, "dem.wave.present");
        present && present->is_boolean()) {
        Measured c = measured(summary, "dem.estimates.speed");
        if (!c.known()) c.value = number_path(summary, "dem.wave.speed");
        Measured plateau = measured(summary, "dem.estimates.phi_plateau");
        if (!plateau.known()) plateau.value = number_path(summary, "dem.wave.phi_plateau");
        Claim k{"Waves rise as plugs", "",
                "a wave is present and its speed is positive "
                "(rising) beyond two standard errors",
                Verdict::undetermined};
        if (!present->get<bool>()) {
            k.number = "no wave (amplitude below three times the snapshot spread)";
            k.verdict = Verdict::fails;
        } else {
            k.number = "speed " + vs(c) + " (positive = rising), plateau phi " + vs(plateau);
            if (c.differs_from(0.0)) k.verdict = c.value > 0 ? Verdict::holds : Verdict::fails;
        }
        out.push_back(std::move(k));
    }
    // 2. Two branches, compaction much larger. Judged by the geometric mean over the middle of
    // the branch (compare/metrics.hpp: a median over the points can sit on the steep rise to
    // the plug and be undetermined, vfs 0.52); the median is shown beside it. Summaries
    // written before the band existed are judged by the median.
    const std::string R = C + "compaction_over_dilation.";
    const Measured T_median = measured(summary, R + "T_median");
    const Measured p_median = measured(summary, R + "pressure_median");
    const Measured T_band = measured(summary, R + "band_T");
    const Measured p_band = measured(summary, R + "band_pressure");
    if (T_band.known() && p_band.known()) {
        const json::Value* band = json::find_path(summary, R + "band_phi");
        std::string where = "over the middle of the branch";
        if (band && band->is_array() && band->size() == 2)
            where += " (phi " + fmt::format("{:.2f}", json::number_or_nan((*band)[0])) + " - " +
                     fmt::format("{:.2f}", json::number_or_nan((*band)[1])) + ")";
        out.push_back(
            {"T and Tr(sigma)/3 lie on two branches; the compaction values are much "
             "larger",
             "compaction/dilation at equal phi, geometric mean " + where + ": T " + vs(T_band) +
                 ", Tr(sigma)/3 " + vs(p_band) + "; median over the points: T " + vs(T_median) +
                 ", Tr(sigma)/3 " + vs(p_median),
             "both ratios over the middle of the branch above 1 beyond two standard errors",
             both(above_one(T_band), above_one(p_band))});
    } else if (T_median.known() && p_median.known()) {
        out.push_back(
            {"T and Tr(sigma)/3 lie on two branches; the compaction values are much "
             "larger",
             "compaction/dilation at equal phi (median): T " + vs(T_median) + ", Tr(sigma)/3 " +
                 vs(p_median),
             "both ratios above 1 beyond two standard errors",
             both(above_one(T_median), above_one(p_median))});
    }
    // 3 and 4. Path dependence of the reduced pressure and of the RDF at contact: judged off
    // the plateau (compare/metrics.hpp), where the branches can differ; the median over all
    // points is shown beside it.
    auto path_claim = [&](const std::string& claim, const std::string& what,
                          const std::string& key) {
        const Measured all = measured(summary, C + "compaction_over_dilation." + key);
        const Measured off =
            measured(summary, C + "compaction_over_dilation." + key + "_off_plateau");
        if (!all.known() && !off.known()) return;
        const Measured& judged = off.known() ? off : all;
        std::string n = what + ", compaction/dilation at equal phi (median)";
        n += off.known() ? ": " + vs(off) +
                               " off the plateau (phi < the largest compaction phi "
                               "- 0.05), " +
                               vs(all) + " over all compaction points"
                         : ": " + vs(all);
        out.push_back({claim, n,
                       std::string("the ratio differs from 1 by more than two standard errors") +
                           (off.known() ? " off the plateau" : ""),
                       differs_from_one(judged)});
    };
    path_claim("Tr(sigma)/(3 phi T) stays path dependent", "Tr(sigma)/(3 phi T)",
               "reduced_pressure_median");
    path_claim("The RDF at contact is path dependent", "g at contact", "g_contact_median");
    // 5. Normal stresses on the compaction branch.
    const Measured zz = measured(summary, C + "median_sigma_zz_over_xx");
    const Measured yy = measured(summary, C + "median_sigma_yy_over_xx");
    if (zz.known() && yy.known()) {
        Verdict v = Verdict::undetermined;
        if (zz.differs_from(1.0) && zz.value < 1.0) {
            v = Verdict::fails;
        } else if (zz.differs_from(1.0)) {
            v = std::fabs(yy.value - 1.0) < (zz.value - 1.0) / 3.0 ? Verdict::holds
                                                                   : Verdict::fails;
        }
        out.push_back({"sigma_zz > sigma_xx = sigma_yy in compaction",
                       "median on the compaction branch: sigma_zz/sigma_xx " + vs(zz) +
                           ", sigma_yy/sigma_xx " + vs(yy),
                       "sigma_zz/sigma_xx above 1 beyond two standard errors, and |sigma_yy/"
                       "sigma_xx - 1| below a third of sigma_zz/sigma_xx - 1",
                       v});
    }
    // 6. The rate is O(1).
    const double rc = number_path(summary, "dem.wave.branches.max_abs_rate_compaction");
    const double rd = number_path(summary, "dem.wave.branches.max_abs_rate_dilation");
    if (std::isfinite(rc) && std::isfinite(rd)) {
        Verdict v = Verdict::undetermined;
        if (rc >= 0.5 && rd >= 0.5) v = Verdict::holds;
        if (rc < 0.1 && rd < 0.1) v = Verdict::fails;
        out.push_back({"(du_z/dz)/sqrt(T) is O(1), not small",
                       "largest |du_z/dz|/sqrt(T): compaction " + rounded(rc, 3) + ", dilation " +
                           rounded(rd, 3),
                       "at least 0.5 on both branches (below 0.1 on both: does not hold)", v});
    }
    // 7. The measured bulk viscosity exceeds the shear viscosity.
    const Measured ratio = measured(summary, C + "mu_b_over_mu_s");
    if (ratio.known()) {
        const Measured ratio2 = measured(summary, C + "mu_b2_over_mu_s");
        std::string n = "mu_b/mu_s (ratio of the branch medians of mu/sqrt(T)): " + vs(ratio) +
                        " by [compute], " + vs(ratio2) + " by [compute2]";
        if (ratio2.known() && above_one(ratio2) != Verdict::holds)
            n += " (the second estimate does not exceed 1: the paper's 'irrespective of the "
                 "estimate' does not hold here)";
        out.push_back({"The bulk viscosity on the compaction branch exceeds the shear viscosity", n,
                       "mu_b/mu_s by [compute] (the paper's first, more robust estimate) above 1 "
                       "beyond two standard errors; [compute2] is shown, not judged",
                       above_one(ratio)});
    }
    // 8 and 9. KTGM's own mu_b/mu_s, and the factor by which the DEM exceeds it.
    const std::vector<std::string> models = compared_g0_models(summary);
    std::string own, factors;
    int below = 0, counted = 0;
    Verdict exceeds = Verdict::holds;
    bool any_factor = false;
    for (const auto& m : models) {
        const std::string k = C + "g0_models." + m + ".";
        const double r = number_path(summary, k + "mu_b_over_mu_s");
        if (!std::isfinite(r)) continue;
        ++counted;
        below += r < 1.0 ? 1 : 0;
        own += (own.empty() ? "" : ", ") + m + " " + rounded(r, 3);
        const Measured f = measured(summary, k + "mu_b_over_mu_s_dem_factor");
        if (!f.known()) continue;
        any_factor = true;
        factors += (factors.empty() ? "" : ", ") + m + " " + vs(f);
        const Verdict v = above_one(f);
        if (v == Verdict::fails)
            exceeds = Verdict::fails;
        else if (v == Verdict::undetermined && exceeds == Verdict::holds)
            exceeds = v;
    }
    if (counted > 0) {
        out.push_back({"KTGM has mu_b < mu_s (the paper's contrast)",
                       "KTGM's own mu_b/mu_s at the DEM's compaction points: " + own +
                           " (with Gidaspow's mu_s and mu_b = (4/3) phi^2 g0 (1+e) sqrt(T/pi) "
                           "the ratio exceeds 1 above phi ~ 0.36)",
                       "KTGM's mu_b/mu_s below 1 for every g0 model at these points",
                       below == counted ? Verdict::holds : Verdict::fails});
    }
    if (any_factor) {
        out.push_back(
            {"The measured mu_b/mu_s exceeds KTGM's own mu_b/mu_s at the same "
             "(phi, T)",
             "DEM/KTGM factor: " + factors,
             "the factor above 1 beyond two standard errors for every g0 model", exceeds});
    }
    stress_claims(summary, out);
    return out;
}

StabilityVerdict ktgm_stability(const Scene& scene, const std::vector<std::string>& g0_models) {
    StabilityVerdict v;
    continuum::TfmParams base = continuum::TfmParams::from_scene(scene);
    base.model = continuum::TfmModel::Ktgm;
    base.correction.reset();
    v.L = base.length;
    v.phi_avg = base.phi_avg;
    v.stokes = base.stokes;
    v.restitution = base.ktgm.restitution;
    v.gas_production = base.gas_production;
    for (const auto& g : g0_models) {
        StabilityRow row;
        row.g0 = g;
        try {
            const auto& model = closures::g0_model(g);
            continuum::TfmParams p = base;
            p.ktgm.g0 = model.kind;
            p.ktgm.phi_max = model.phi_max_default;
            p.fric.phi_max = model.phi_max_default;
            row.phi_max = model.phi_max_default;
            p.validate();
            const auto st = continuum::analyse_stability(p, scene.stability);
            row.stable_all_k = st.stable_all_k;
            row.lambda_critical = st.lambda_critical;
            row.message = st.message;
            row.growth_at_L = continuum::LinearStability(p).growth_rate(2.0 * closures::kPi / v.L);
            row.computed = true;
        } catch (const std::exception& e) {
            row.message = std::string("uniform state outside the closures: ") + e.what();
        }
        v.rows.push_back(std::move(row));
    }
    return v;
}

std::vector<KtgmDistance> ktgm_distance(const json::Value& summary) {
    std::vector<KtgmDistance> out;
    const std::vector<std::string> models = compared_g0_models(summary);
    const std::pair<const char*, const char*> quantities[] = {
        {"pressure", "pressure Tr(sigma)/3 (p_s at the measured phi, T)"},
        {"T_relation", "T relation (T from KTGM's EOS and the measured pressure)"},
        {"mu_s", "shear viscosity mu_s"},
        {"mu_b_compute", "bulk viscosity mu_b ([compute])"},
        {"g_contact", "g at contact (g0)"}};
    for (const char* b : {"compaction", "dilation"}) {
        for (const auto& [key, label] : quantities) {
            KtgmDistance d;
            d.branch = b;
            d.quantity = label;
            d.key = key;
            double lo = INFINITY, hi = -INFINITY;
            for (const auto& m : models) {
                std::string base = "compare.branches.";
                base += b;
                base += ".g0_models." + m + "." + key + ".";
                const Measured e = measured(summary, base + "median_abs_rel_error");
                if (!std::isfinite(e.value)) continue;
                const double sgn = number_path(summary, base + "mean_rel_error");
                if (e.value < lo) {
                    lo = e.value;
                    d.best = m;
                    d.best_error = e;
                    d.best_signed = sgn;
                }
                if (e.value > hi) {
                    hi = e.value;
                    d.worst = m;
                    d.worst_error = e;
                    d.worst_signed = sgn;
                }
            }
            if (!d.best.empty()) out.push_back(std::move(d));
        }
    }
    return out;
}

std::string inconsistent_realizations(const json::Value& dem) {
    const json::Value* numbers = json::find_path(dem, "realization_consistency.numbers");
    if (!numbers || !numbers->is_object()) return "";
    std::string out;
    for (const auto& [name, v] : numbers->items()) {
        const json::Value* ok = json::find(v, "consistent");
        if (!ok || !ok->is_boolean() || ok->get<bool>()) continue;
        if (!out.empty()) out += ", ";
        out += name + " (chi2 " + rounded(json::number_at(v, "chi2"), 3) + ", " +
               shortest(json::number_at(v, "dof")) + " dof, Birge ratio " +
               rounded(json::number_at(v, "birge_ratio"), 2) + ")";
    }
    return out;
}

std::string standing_pattern(const json::Value& dem) {
    const json::Value* wave = json::find(dem, "wave");
    if (!wave || !detail::is_true(json::find(*wave, "present"))) return "";
    const json::Value* moving = json::find(*wave, "travelling");
    if (!moving || !moving->is_boolean() || moving->get<bool>()) return "";
    auto est = [&](const char* name) {
        const json::Value* e = json::find_path(dem, std::string("estimates.") + name);
        return e ? with_error(json::number_at(*e, "value"), json::number_at(*e, "sem"))
                 : rounded(json::number_at(*wave, name), 3);
    };
    return "it moved " +
           with_error(json::number_at(*wave, "travelled_wavelengths"),
                      json::number_at(*wave, "travelled_wavelengths_sem")) +
           " of a wavelength in " + rounded(json::number_at(*wave, "travel_duration"), 4) +
           " time units (speed " + est("speed") + "), box T " + [&] {
               // Two digits in exponent form: the T of a packing at rest is ~1e-8.
               const json::Value* e = json::find_path(dem, "estimates.box_temperature");
               const double v =
                   e ? json::number_at(*e, "value") : json::number_at(*wave, "box_temperature");
               const double u = e ? json::number_at(*e, "sem") : std::nan("");
               return rounded(v, 2) + (std::isfinite(u) ? " ± " + rounded(u, 1) : "");
           }();
}

}  // namespace bedwave::report

namespace bedwave::report::detail {

namespace {

std::string side(double signed_mean) {
    if (!std::isfinite(signed_mean)) return "";
    return signed_mean > 0 ? " (KTGM high)" : " (KTGM low)";
}

std::string lambda_text(const StabilityRow& r) {
    if (!r.computed) return "n/a";
    if (r.lambda_critical) return rounded(*r.lambda_critical, 3);
    return r.stable_all_k ? "none (stable for all k)" : "none in the k range";
}

// What the realizations showed when they were not all one state (dem.wave.per_realization,
// realizations_excluded, mode_changed): which were averaged, with which mode, and which not.
// Empty when every realization kept the mode that was averaged.
std::string realization_modes_text(const json::Value& wave) {
    const std::vector<RealizationState> per =
        realization_states(json::find(wave, "per_realization"));
    const double excluded = json::number_at(wave, "realizations_excluded");
    const bool mode_changed = is_true(json::find(wave, "mode_changed"));
    if (per.empty() || (!(excluded > 0) && !mode_changed)) return "";
    std::string t;
    int used = 0;
    std::string others;
    for (std::size_t q = 0; q < per.size(); ++q) {
        const RealizationState& r = per[q];
        if (r.used) {
            ++used;
        } else {
            others += (others.empty() ? "" : "; ") + std::string("realization ") +
                      std::to_string(q) + " ended with " + r.mode +
                      (r.mode == "1" ? " wave" : " waves") + " in the box";
        }
        std::string modes;
        for (const std::string& m : r.window_modes) modes += (modes.empty() ? "" : ", ") + m;
        if (!modes.empty())
            t += (t.empty() ? "" : "; ") + std::string("realization ") + std::to_string(q) + ": " +
                 modes;
    }
    std::string out;
    if (excluded > 0) {
        out = "Not every realization showed the same state: " + std::to_string(used) + " of " +
              std::to_string(per.size()) + " averaged (the majority's number of waves in the box)";
        if (!others.empty()) out += ", not " + others;
        out += ". The waves in the box per averaging window were ";
    } else {
        out = "The number of waves in the box changed during the averaging window: per window ";
    }
    out += t + " (dem.wave.per_realization)";
    if (mode_changed)
        out +=
            "; where it changed, only a realization's trailing windows with its final number "
            "are averaged";
    return out + ". ";
}

}  // namespace

void add_headline_section(const json::Value& summary, const Scene* scene,
                          std::vector<Section>& secs) {
    Section s{"Verdict", {}};
    const json::Value* dem = json::find(summary, "dem");
    const json::Value* wave = dem ? json::find(*dem, "wave") : nullptr;
    // A wave pattern that did not travel (standing_pattern): a bed at rest, said as such below.
    const std::string standing = dem ? standing_pattern(*dem) : std::string();
    auto est = [&](const char* name) {
        std::string p = "dem.estimates.";
        p += name;
        Measured m = measured(summary, p);
        if (!m.known() && wave) m.value = json::number_at(*wave, name);
        return m;
    };
    std::string para;
    Table t{{"", "value ± standard error", "where from"}, {}};
    if (wave) {
        const bool yes = is_true(json::find(*wave, "present"));
        const Measured c = est("speed"), a = est("amplitude"), pl = est("phi_plateau");
        const double L = scene ? scene->box.size[2] : std::nan("");
        const double k = json::number_at(*wave, "waves_in_box");
        para += !yes               ? "The DEM shows no wave"
                : standing.empty() ? "The DEM shows a travelling wave"
                                   : "The DEM shows NO TRAVELLING WAVE: the bed is at rest, a "
                                     "frozen pattern (" +
                                         standing +
                                         "; dem.wave.travelling = false), not a wave. Its "
                                         "numbers describe a static packing: amplitude " +
                                         vs(a) + ", plateau phi " + vs(pl);
        if (yes && standing.empty()) {
            para += ": speed " + vs(c) + (c.value > 0 ? " (rising)" : " (falling)") +
                    ", amplitude " + vs(a) + ", plateau phi " + vs(pl);
        }
        if (std::isfinite(k)) {
            // Without a wave the dominant mode is the noise's: said as such, with the amplitude
            // that fell short of the threshold (three times the snapshots' spread).
            para += yes ? " (" + rounded(k, 3) + (k == 1 ? " wave" : " waves") + " in the box"
                        : " (amplitude " + vs(a) + "; the noise's dominant mode is " +
                              rounded(k, 3) + " in the box";
            if (std::isfinite(L)) para += " of length " + rounded(L, 4);
            para += ")";
        }
        const json::Value* r = dem ? json::find(*dem, "realizations") : nullptr;
        if (r && r->is_number_integer())
            para += ", " + std::to_string(r->get<int>()) +
                    (r->get<int>() == 1 ? " realization" : " realizations");
        para += ". " + realization_modes_text(*wave);
        t.rows.push_back({"DEM wave speed (positive = rising)", vs(c), "dem.estimates.speed"});
        t.rows.push_back(
            {"DEM wave amplitude max phi - min phi", vs(a), "dem.estimates.amplitude"});
        t.rows.push_back({"DEM plateau phi", vs(pl), "dem.estimates.phi_plateau"});
        if (is_true_at(summary, "dem.errors.lower_bound"))
            para +=
                "The standard errors are lower bounds (the averaging window is short for its "
                "correlation time: dem.errors.lower_bound). ";
        // Not the paper's coupling: said where the numbers are.
        if (const json::Value* every = dem ? json::find(*dem, "coupling_steps") : nullptr;
            every && every->is_number_integer() && every->get<int>() > 1)
            para += "The gas was coupled every " + std::to_string(every->get<int>()) +
                    " steps (dem.coupling_steps; the drag coefficients held between, U_s "
                    "solved every step), not every step as in the paper. ";
    }
    // KTGM's linear stability.
    const std::vector<std::string> models = compared_g0_models(summary);
    std::optional<StabilityVerdict> stab;
    std::string stab_note;
    if (scene) {
        try {
            std::vector<std::string> g = models;
            if (g.empty()) g = scene->compare.g0_models;
            stab = ktgm_stability(*scene, g);
        } catch (const std::exception& e) {
            stab_note = e.what();
        }
    }
    Table st{{"g0 model", "phi_max", "lambda_c", "growth max Re s at k = 2 pi/L",
              "uniform state at this L"},
             {}};
    if (stab) {
        std::vector<std::string> unstable, stable;
        for (const auto& r : stab->rows) {
            std::string at_L = "n/a (" + r.message + ")";
            if (r.computed) {
                at_L = r.unstable_at_L() ? "unstable" : "stable";
                (r.unstable_at_L() ? unstable : stable).push_back(r.g0);
            }
            st.rows.push_back({r.g0, rounded(r.phi_max, 5), lambda_text(r),
                               r.computed ? rounded(r.growth_at_L, 3) : "n/a", at_L});
        }
        std::string ktgm = "KTGM (model ktgm, phi_avg " + rounded(stab->phi_avg, 4) + ", St " +
                           rounded(stab->stokes, 4) + ", e " + rounded(stab->restitution, 3) +
                           ", gas production " + (stab->gas_production ? "on" : "off") + ") ";
        auto names = [](const std::vector<std::string>& v) {
            std::string o;
            for (const auto& x : v) o += (o.empty() ? "" : ", ") + x;
            return o;
        };
        if (!unstable.empty() && stable.empty()) {
            ktgm += "predicts the uniform state unstable at L = " + rounded(stab->L, 4) +
                    " for every g0 model";
        } else if (unstable.empty() && !stable.empty()) {
            ktgm += "predicts the uniform state linearly stable at L = " + rounded(stab->L, 4) +
                    " for every g0 model";
        } else if (!unstable.empty()) {
            ktgm += "predicts the uniform state unstable at L = " + rounded(stab->L, 4) + " with " +
                    names(unstable) + ", stable with " + names(stable);
        } else {
            ktgm += "could not be evaluated at this state";
        }
        const bool dem_wave = wave && is_true(json::find(*wave, "present"));
        if (!standing.empty())
            ktgm +=
                " (a bed at rest is not the fluidized uniform state of this analysis: not "
                "compared)";
        else if (dem_wave && unstable.empty() && !stable.empty())
            ktgm += ": it misses the instability the DEM shows";
        else if (dem_wave && !unstable.empty())
            ktgm += unstable.size() == stab->rows.size()
                        ? ": it agrees with the DEM that the bed is unstable"
                        : ": only some g0 models agree with the DEM";
        para += ktgm + ". ";
        std::string lc, none;
        for (const auto& r : stab->rows) {
            if (r.lambda_critical)
                lc += (lc.empty() ? "" : ", ") + r.g0 + " " + rounded(*r.lambda_critical, 3);
            else if (r.computed)
                none += (none.empty() ? "" : ", ") + r.g0;
        }
        if (!none.empty()) lc += (lc.empty() ? "none for " : "; none for ") + none;
        t.rows.push_back({"KTGM uniform state at L = " + rounded(stab->L, 4),
                          unstable.empty() ? "stable (every g0 model)"
                          : stable.empty()
                              ? "unstable (every g0 model)"
                              : "unstable: " + names(unstable) + "; stable: " + names(stable),
                          "continuum::analyse_stability, computed here"});
        t.rows.push_back({"KTGM lambda_c (Hopf point; unstable for lambda > lambda_c)",
                          lc.empty() ? "none in the k range" : lc, "per g0 model (table below)"});
    } else if (!stab_note.empty()) {
        para += "KTGM's linear stability could not be evaluated: " + stab_note + ". ";
    }
    // How far KTGM is from the DEM.
    const std::vector<KtgmDistance> dist = ktgm_distance(summary);
    Table dt{{"branch", "quantity", "best g0: median |rel err| ± sem",
              "worst g0: median |rel err| ± sem"},
             {}};
    for (const auto& d : dist) {
        dt.rows.push_back({d.branch, d.quantity,
                           d.best + " " + vs(d.best_error) + side(d.best_signed),
                           d.worst + " " + vs(d.worst_error) + side(d.worst_signed)});
    }
    const bool resting = !standing.empty();
    if (resting && !dist.empty())
        para +=
            "The branch comparison below sets KTGM against the branches of a static packing, "
            "which it does not describe; it is no test of the closures. Being at rest, the bed "
            "touches none of the paper's claims. ";
    if (!dist.empty() && !resting) {
        const auto best = std::min_element(
            dist.begin(), dist.end(),
            [](const auto& a, const auto& b) { return a.best_error.value < b.best_error.value; });
        const auto worst = std::max_element(
            dist.begin(), dist.end(),
            [](const auto& a, const auto& b) { return a.worst_error.value < b.worst_error.value; });
        para += "At the DEM's own (phi, T), KTGM comes closest for the " + best->quantity +
                " on the " + best->branch + " branch (" + best->best +
                ", median |relative error| " + vs(best->best_error) + ") and is farthest for the " +
                worst->quantity + " on the " + worst->branch + " branch (" + worst->worst + ", " +
                vs(worst->worst_error) + "). ";
    }
    // Claims.
    const std::vector<Claim> claims = evaluate_claims(summary);
    Table ct{{"claim of the paper", "this run", "verdict", "rule"}, {}};
    int holds = 0;
    for (const auto& c : claims) {
        ct.rows.push_back({c.claim, c.number, verdict_text(c.verdict), c.rule});
        holds += c.verdict == Verdict::holds ? 1 : 0;
    }
    if (!claims.empty()) {
        para += "Of the " + std::to_string(claims.size()) +
                " claims of the paper this run touches, " + std::to_string(holds) + " hold";
        std::string not_held;
        for (const auto& c : claims)
            if (c.verdict != Verdict::holds)
                not_held +=
                    (not_held.empty() ? "" : "; ") + c.claim + " (" + verdict_text(c.verdict) + ")";
        if (!not_held.empty()) para += "; not: " + not_held;
        para += ".";
    }
    if (para.empty()) return;
    s.text(para);
    s.text(
        "Numbers are rounded to their standard error (block bootstrap over the snapshot "
        "series, docs/numerics.md); a claim holds when its number is resolved beyond two "
        "standard errors.");
    if (!t.rows.empty()) s.add(std::move(t), "verdict", "Verdict", true);
    if (!dt.rows.empty()) {
        s.text(
            "How far KTGM is from the DEM, per branch and quantity: the median over the branch "
            "points of |KTGM - DEM|/DEM, KTGM evaluated at the measured (phi, T), for the best "
            "and the worst g0 model (high/low: the sign of the mean error).");
        s.add(std::move(dt), "ktgm_distance", "How far KTGM is from the DEM", true);
    }
    if (!st.rows.empty()) {
        s.text(
            "KTGM's linear stability of the uniform state at this phi_avg, St and e, for each g0 "
            "model at its phi_max (continuum::analyse_stability on the scene's [stability] k "
            "range; the box admits k = 2 pi n / L):");
        s.add(std::move(st), "ktgm_stability", "KTGM linear stability", true);
    }
    if (!ct.rows.empty()) {
        s.text("The claims of the paper (SPEC section 8) that this run touches:");
        s.add(std::move(ct), "claims", "Claims of the paper", true);
    }
    secs.push_back(std::move(s));
}

}  // namespace bedwave::report::detail
