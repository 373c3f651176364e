#include "compare/stress_analyses.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <numeric>

#include "closures/burnett.hpp"
#include "closures/rumpf.hpp"
#include "compare/branches.hpp"
#include "compare/ktgm_eval.hpp"
#include "compare/metrics.hpp"
#include "compare/replica_errors.hpp"
#include "core/contact_formulas.hpp"
#include "core/format.hpp"
#include "core/h5.hpp"
#include "core/scene.hpp"
#include "core/wave_shape.hpp"

namespace bedwave::compare {

StressOptions stress_options(const Scene& dem_scene, const CompareOptions& c) {
    StressOptions o;
    o.restitution = c.restitution;
    o.shear_rate = dem_scene.box.shear_rate;
    o.bond_number = dem_scene.particles.bond_number;
    o.g0_models = c.g0_models;
    o.phi_max = c.phi_max;
    o.rate_threshold = c.rate_threshold;
    return o;
}

namespace {

constexpr const char* kStress = "rho_s g d_p";
constexpr const char* kViscosity = "rho_s d_p sqrt(g d_p)";

// Largest |x| of the finite values (NaN when none).
double finite_max_abs(const std::vector<double>& v) {
    double m = kNoValue;
    for (double x : v)
        if (std::isfinite(x) && !(std::fabs(x) <= m)) m = std::fabs(x);
    return m;
}

// stat() of v over the compaction points, the dilation points, and all: every point when
// `all_points`, else the points of either branch.
template <class Stat>
ByScope by_scope(const std::vector<double>& v, const std::vector<int>& labels, Stat stat,
                 bool all_points) {
    std::vector<double> c, d, a;
    for (std::size_t i = 0; i < v.size() && i < labels.size(); ++i) {
        if (labels[i] < 0) c.push_back(v[i]);
        if (labels[i] > 0) d.push_back(v[i]);
        if (all_points || labels[i] != 0) a.push_back(v[i]);
    }
    return {stat(c), stat(d), stat(a)};
}

ByScope scope_means(const std::vector<double>& v, const std::vector<int>& labels) {
    return by_scope(
        v, labels, [](const std::vector<double>& x) { return finite_mean(x); }, true);
}

ByScope abs_ratio(const ByScope& num, const ByScope& den) {
    return {std::fabs(num.compaction) / std::fabs(den.compaction),
            std::fabs(num.dilation) / std::fabs(den.dilation),
            std::fabs(num.all) / std::fabs(den.all)};
}

double log10_or_nan(double x) {
    return x > 0.0 ? std::log10(x) : kNoValue;
}

bool has(const ProfileField& f, std::size_t n) {
    return f.mean.size() == n;
}

// C phi lambda^2 rate^2 (closures/burnett.hpp), NaN where phi is outside (0, 1).
double burnett_or_nan(double phi, double rate, double C) {
    return phi > 0.0 && phi < 1.0 ? closures::burnett_normal_stress_difference(phi, rate, C)
                                  : kNoValue;
}

AgainstEstimate against_estimate(const std::vector<double>& estimate,
                                 const std::vector<double>& measured,
                                 const std::vector<int>& labels) {
    AgainstEstimate a;
    for (std::size_t i = 0; i < estimate.size(); ++i)
        a.ratio.push_back(estimate[i] > 0.0 ? std::fabs(measured[i]) / estimate[i] : kNoValue);
    a.max_abs_estimate = finite_max_abs(estimate);
    a.max_abs_measured = finite_max_abs(measured);
    a.ratio_of_maxima = a.max_abs_measured / a.max_abs_estimate;
    a.log10_ratio_of_maxima = log10_or_nan(a.ratio_of_maxima);
    a.median_ratio = by_scope(
        a.ratio, labels, [](const std::vector<double>& x) { return finite_median(x); }, false);
    return a;
}

BurnettAnalysis burnett(const DemProfiles& p, const std::vector<int>& labels, double C) {
    BurnettAnalysis b;
    b.C = C;
    const std::size_t n = p.size();
    if (!has(p.sigma_xx, n) || !has(p.sigma_zz, n)) {
        b.reason =
            "the profiles have no sigma_xx and sigma_zz (coarse.observables without "
            "\"stress\")";
        return b;
    }
    b.applies = true;
    for (std::size_t i = 0; i < n; ++i) {
        const double phi = p.phi.mean[i];
        const double m = p.sigma_zz.mean[i] - p.sigma_xx.mean[i];
        const double pr = p.pressure.mean[i];
        b.mean_free_path.push_back(phi > 0.0 && phi < 1.0 ? closures::mean_free_path(phi)
                                                          : kNoValue);
        b.estimate.push_back(burnett_or_nan(phi, p.dudz.mean[i], C));
        b.measured.push_back(m);
        b.measured_over_pressure.push_back(pr != 0.0 ? m / pr : kNoValue);
    }
    static_cast<AgainstEstimate&>(b) = against_estimate(b.estimate, b.measured, labels);
    for (std::size_t i = 0; i < n; ++i) {
        if (!std::isfinite(b.ratio[i])) continue;
        b.points_compaction += labels[i] < 0 ? 1 : 0;
        b.points_dilation += labels[i] > 0 ? 1 : 0;
    }
    b.normalised_difference = scope_means(b.measured_over_pressure, labels);
    return b;
}

ShearViscosityAnalysis shear_viscosity(const DemProfiles& p, const StressOptions& o) {
    ShearViscosityAnalysis s;
    s.shear_rate = o.shear_rate;
    const std::size_t n = p.size();
    if (o.shear_rate == 0.0) {
        s.reason =
            "box.shear_rate = 0: no imposed shear (the shear viscosity is measured in a "
            "Lees-Edwards run, box.shear_rate = du_x/dy != 0)";
        return s;
    }
    if (!has(p.sigma_xy, n)) {
        s.reason = "the profiles have no sigma_xy (a results.h5 written without it)";
        return s;
    }
    s.applies = true;
    for (double sxy : p.sigma_xy.mean) s.mu_shear.push_back(-sxy / o.shear_rate);
    s.mean_mu_shear = finite_mean(s.mu_shear);
    std::vector<std::size_t> every(n);
    std::iota(every.begin(), every.end(), std::size_t{0});
    const Branch all = branch_of_points(p, std::move(every), BranchKind::Compaction);
    for (const auto& name : o.g0_models) {
        const KtgmPrediction k = evaluate_ktgm(all, name, o.restitution, o.phi_max);
        KtgmShearViscosity m;
        m.g0_model = name;
        m.mu_s = k.shear_viscosity;
        m.valid = k.valid;
        double dem = 0.0, ktgm = 0.0;
        for (std::size_t i = 0; i < n; ++i) {
            const double r = k.valid[i] ? s.mu_shear[i] / m.mu_s[i] : kNoValue;
            m.ratio.push_back(std::isfinite(r) ? r : kNoValue);
            if (!std::isfinite(r)) continue;
            dem += s.mu_shear[i];
            ktgm += m.mu_s[i];
            ++m.points;
        }
        if (m.points > 0) {
            m.mean_mu_s = ktgm / static_cast<double>(m.points);
            m.ratio_of_means = dem / ktgm;
        }
        m.median_ratio = finite_median(m.ratio);
        s.ktgm.push_back(std::move(m));
    }
    return s;
}

NormalStressAnalysis normal_stresses(const DemProfiles& p, const std::vector<int>& labels,
                                     const StressOptions& o) {
    NormalStressAnalysis a;
    const std::size_t n = p.size();
    if (!has(p.sigma_xx, n) || !has(p.sigma_yy, n) || !has(p.sigma_zz, n)) {
        a.reason =
            "the profiles have no sigma_xx, sigma_yy and sigma_zz (coarse.observables "
            "without \"stress\")";
        a.shear.reason = a.reason;
        return a;
    }
    a.applies = true;
    for (std::size_t i = 0; i < n; ++i) {
        a.zz_minus_xx.push_back(p.sigma_zz.mean[i] - p.sigma_xx.mean[i]);
        a.xx_minus_yy.push_back(p.sigma_xx.mean[i] - p.sigma_yy.mean[i]);
    }
    a.mean_zz_minus_xx = scope_means(a.zz_minus_xx, labels);
    a.mean_xx_minus_yy = scope_means(a.xx_minus_yy, labels);
    a.xx_yy_over_zz_xx = abs_ratio(a.mean_xx_minus_yy, a.mean_zz_minus_xx);
    a.shear = shear_viscosity(p, o);
    if (a.shear.applies) {
        // The Burnett-order sigma_xx - sigma_yy of the imposed shear (see the header, 2.).
        for (double phi : p.phi.mean)
            a.shear.burnett_xx_yy.push_back(burnett_or_nan(phi, o.shear_rate, o.burnett_C));
        a.shear.xx_yy_against_burnett =
            against_estimate(a.shear.burnett_xx_yy, a.xx_minus_yy, labels);
    }
    return a;
}

double rumpf_or_nan(double phi, double force) {
    return phi > 0.0 && phi < 1.0 ? closures::rumpf_tensile_strength(phi, force) : kNoValue;
}

TensileAnalysis tensile_strength(const DemProfiles& p, const std::vector<int>& labels,
                                 const StressOptions& o) {
    TensileAnalysis t;
    t.bond_number = o.bond_number;
    t.force_at_contact = contact::cohesion_force_at_contact(o.bond_number);
    if (!(o.bond_number > 0.0)) {
        t.reason =
            "particles.bond_number = 0: no cohesion, so no tensile strength to compare "
            "with Rumpf's";
        return t;
    }
    const auto& pr = p.pressure.mean;
    std::size_t at = pr.size();
    for (std::size_t i = 0; i < pr.size(); ++i)
        if (std::isfinite(pr[i]) && (at == pr.size() || pr[i] < pr[at])) at = i;
    if (at == pr.size()) {
        t.reason = "the profile has no finite Tr(sigma)/3";
        return t;
    }
    t.applies = true;
    t.at = at;
    t.min_pressure = pr[at];
    t.z_at_min = p.z[at];
    t.phi_at_min = p.phi.mean[at];
    t.branch_at_min = labels[at];
    t.tensile = t.min_pressure < 0.0;
    t.measured = -t.min_pressure;
    t.rumpf = rumpf_or_nan(t.phi_at_min, t.force_at_contact);
    t.phi_plateau = plateau_phi(p.phi.mean);
    t.rumpf_at_plateau = rumpf_or_nan(t.phi_plateau, t.force_at_contact);
    t.ratio = t.measured > 0.0 ? t.rumpf / t.measured : kNoValue;
    t.log10_ratio = log10_or_nan(t.ratio);
    for (double phi : p.phi.mean) t.rumpf_profile.push_back(rumpf_or_nan(phi, t.force_at_contact));
    return t;
}

json::Value scope_json(const ByScope& s) {
    json::Value v = json::Value::object();
    v["compaction"] = s.compaction;
    v["dilation"] = s.dilation;
    v["all"] = s.all;
    return v;
}

// src into dst, objects merged key by key (src's numbers win).
void merge(json::Value& dst, const json::Value& src) {
    for (const auto& [k, v] : src.items()) {
        if (v.is_object() && dst.contains(k) && dst[k].is_object()) {
            merge(dst[k], v);
        } else {
            dst[k] = v;
        }
    }
}

// A subtree of `v` by key, or an empty object.
json::Value sub(const json::Value& v, const char* key) {
    const json::Value* s = json::find(v, key);
    return s ? *s : json::Value::object();
}

// The per-point arrays under /compare/, one table for the values and their sems.
struct StressArray {
    std::string path;  // below /compare/
    const std::vector<double>* value = nullptr;
    const char* units = "1";
};

std::vector<StressArray> stress_arrays(const StressAnalyses& a) {
    std::vector<StressArray> t;
    if (a.burnett.applies) {
        const BurnettAnalysis& b = a.burnett;
        t.push_back({"burnett/mean_free_path", &b.mean_free_path, "d_p"});
        t.push_back({"burnett/estimate", &b.estimate, kStress});
        t.push_back({"burnett/measured", &b.measured, kStress});
        t.push_back({"burnett/measured_over_pressure", &b.measured_over_pressure, "1"});
        t.push_back({"burnett/ratio", &b.ratio, "1"});
    }
    if (a.normal.applies) {
        t.push_back({"normal_stresses/zz_minus_xx", &a.normal.zz_minus_xx, kStress});
        t.push_back({"normal_stresses/xx_minus_yy", &a.normal.xx_minus_yy, kStress});
    }
    if (a.normal.shear.applies) {
        const ShearViscosityAnalysis& s = a.normal.shear;
        t.push_back({"normal_stresses/shear/mu_shear", &s.mu_shear, kViscosity});
        for (const auto& m : s.ktgm) {
            const std::string k = "normal_stresses/shear/ktgm/" + m.g0_model + "/";
            t.push_back({k + "mu_s", &m.mu_s, kViscosity});
            t.push_back({k + "ratio", &m.ratio, "1"});
        }
        t.push_back({"normal_stresses/shear/burnett_xx_yy", &s.burnett_xx_yy, kStress});
        t.push_back(
            {"normal_stresses/shear/burnett_xx_yy_ratio", &s.xx_yy_against_burnett.ratio, "1"});
    }
    if (a.tensile.applies) t.push_back({"tensile/rumpf", &a.tensile.rumpf_profile, kStress});
    return t;
}

// The AgainstEstimate numbers of summary.json (their sems come from the replicas).
void put_against_estimate(json::Value& o, const AgainstEstimate& a) {
    o["max_abs_estimate"] = a.max_abs_estimate;
    o["max_abs_measured"] = a.max_abs_measured;
    o["ratio_of_maxima"] = a.ratio_of_maxima;
    o["log10_ratio_of_maxima"] = a.log10_ratio_of_maxima;
    o["median_ratio"] = scope_json(a.median_ratio);
}

std::string branch_text(int label) {
    return label < 0 ? "compaction" : (label > 0 ? "dilation" : "neither");
}

}  // namespace

StressAnalyses analyse_stresses(const DemProfiles& p, const StressOptions& o) {
    p.validate();
    StressAnalyses a;
    a.options = o;
    a.z = p.z;
    a.branch = profile_labels(p, o.rate_threshold);
    a.burnett = burnett(p, a.branch, o.burnett_C);
    a.normal = normal_stresses(p, a.branch, o);
    a.tensile = tensile_strength(p, a.branch, o);
    return a;
}

json::Value stress_numbers(const StressAnalyses& a) {
    json::Value v = json::Value::object();
    if (a.burnett.applies) {
        const BurnettAnalysis& b = a.burnett;
        json::Value& o = v["burnett"];
        put_against_estimate(o, b);
        o["normalised_difference"] = scope_json(b.normalised_difference);
    }
    if (a.normal.applies) {
        const NormalStressAnalysis& n = a.normal;
        json::Value& o = v["normal_stresses"];
        o["zz_minus_xx"] = scope_json(n.mean_zz_minus_xx);
        o["xx_minus_yy"] = scope_json(n.mean_xx_minus_yy);
        o["xx_yy_over_zz_xx"] = scope_json(n.xx_yy_over_zz_xx);
        if (n.shear.applies) {
            json::Value& s = o["shear"];
            s["mean_mu_shear"] = n.shear.mean_mu_shear;
            for (const auto& m : n.shear.ktgm) {
                json::Value& k = s["ktgm"][m.g0_model];
                k["mean_mu_s"] = m.mean_mu_s;
                k["ratio_of_means"] = m.ratio_of_means;
                k["median_ratio"] = m.median_ratio;
            }
            put_against_estimate(s["burnett_xx_yy"], n.shear.xx_yy_against_burnett);
        }
    }
    if (a.tensile.applies) {
        const TensileAnalysis& t = a.tensile;
        json::Value& o = v["tensile"];
        o["min_pressure"] = t.min_pressure;
        o["z_at_min"] = t.z_at_min;
        o["phi_at_min"] = t.phi_at_min;
        // In every replica, tensile or not: the error of a strength near zero is that of the
        // minimum (the ratio is NaN in a replica without tension, so then has no error).
        o["measured"] = t.measured;
        o["rumpf"] = t.rumpf;
        o["phi_plateau"] = t.phi_plateau;
        o["rumpf_at_plateau"] = t.rumpf_at_plateau;
        o["ratio"] = t.ratio;
        o["log10_ratio"] = t.log10_ratio;
    }
    return v;
}

StressErrors stress_errors(const StressAnalyses& full, const std::vector<DemProfiles>& replicas,
                           const StressOptions& options, double variance_correction) {
    StressErrors e;
    e.resamples = replicas.size();
    e.variance_correction = effective_variance_correction(variance_correction);
    std::vector<json::Value> numbers;
    for (const auto& rp : replicas) {
        // A replica the analyses refuse has no numbers: its sems become null (as in
        // compare_errors()).
        try {
            e.replicas.push_back(analyse_stresses(rp, options));
            numbers.push_back(stress_numbers(e.replicas.back()));
            e.replica_ok.push_back(true);
        } catch (const std::exception&) {
            e.replicas.emplace_back();
            numbers.emplace_back();
            e.replica_ok.push_back(false);
            ++e.failed_replicas;
        }
    }
    e.sem = replica_sem_tree(stress_numbers(full), numbers, std::sqrt(e.variance_correction));
    return e;
}

void write_stress_analyses(H5Out& out, const StressAnalyses& a, const StressErrors* errors) {
    const std::string C = "/compare/";
    struct Group {
        const char* name;
        bool applies;
        const std::string& reason;
        bool has_z;
    };
    const Group groups[] = {
        {"burnett", a.burnett.applies, a.burnett.reason, true},
        {"normal_stresses", a.normal.applies, a.normal.reason, true},
        {"normal_stresses/shear", a.normal.shear.applies, a.normal.shear.reason, false},
        {"tensile", a.tensile.applies, a.tensile.reason, true}};
    for (const Group& g : groups) {
        out.set_attribute(C + g.name, "applies", g.applies ? 1 : 0);
        if (!g.applies) out.set_attribute(C + g.name, "reason", g.reason);
        if (g.applies && g.has_z) out.write(C + g.name + "/z", a.z, "d_p");
    }
    if (a.burnett.applies) {
        out.set_attribute(C + "burnett", "C", a.burnett.C);
        out.set_attribute(C + "burnett", "g0", "carnahan-starling");
    }
    if (a.normal.shear.applies) {
        out.set_attribute(C + "normal_stresses/shear", "shear_rate", a.normal.shear.shear_rate);
        for (const auto& m : a.normal.shear.ktgm)
            out.write(C + "normal_stresses/shear/ktgm/" + m.g0_model + "/valid", m.valid);
    }
    if (a.tensile.applies) {
        out.set_attribute(C + "tensile", "bond_number", a.tensile.bond_number);
        out.set_attribute(C + "tensile", "force_at_contact", a.tensile.force_at_contact);
    }
    const bool with_sem = errors && errors->resamples >= 2;
    const double scale = with_sem ? std::sqrt(errors->variance_correction) : 1.0;
    std::vector<std::vector<StressArray>> rep_arrays;
    if (with_sem)
        for (std::size_t j = 0; j < errors->resamples; ++j)
            rep_arrays.push_back(errors->replica_ok[j] ? stress_arrays(errors->replicas[j])
                                                       : std::vector<StressArray>{});
    std::vector<std::size_t> every(a.z.size());
    std::iota(every.begin(), every.end(), std::size_t{0});
    const std::vector<std::vector<std::size_t>> rep_index(rep_arrays.size(), every);
    for (const auto& arr : stress_arrays(a)) {
        out.write(C + arr.path, *arr.value, arr.units);
        if (!with_sem) continue;
        std::vector<const std::vector<double>*> vals(rep_arrays.size(), nullptr);
        for (std::size_t j = 0; j < rep_arrays.size(); ++j)
            for (const auto& r : rep_arrays[j])
                if (r.path == arr.path && r.value->size() == every.size()) vals[j] = r.value;
        out.write(C + arr.path + "_sem", replica_sem_points(every, rep_index, vals, scale),
                  arr.units);
    }
}

json::Value stress_summary(const StressAnalyses& a, const json::Value& sem) {
    const json::Value paired = value_sem_tree(stress_numbers(a), &sem);
    json::Value out = json::Value::object();
    {
        const BurnettAnalysis& b = a.burnett;
        json::Value o = json::Value::object();
        o["applies"] = b.applies;
        if (!b.applies) {
            o["reason"] = b.reason;
        } else {
            o["estimate"] =
                "C phi lambda^2 (du_z/dz)^2, lambda = 1/(6 sqrt(2) phi g0(phi)) (Enskog, "
                "g0 Carnahan-Starling); ratio = |sigma_zz - sigma_xx| / estimate";
            o["C"] = b.C;
            o["points"]["compaction"] = b.points_compaction;
            o["points"]["dilation"] = b.points_dilation;
            merge(o, sub(paired, "burnett"));
        }
        out["burnett"] = std::move(o);
    }
    {
        const NormalStressAnalysis& n = a.normal;
        json::Value o = json::Value::object();
        o["applies"] = n.applies;
        if (!n.applies) o["reason"] = n.reason;
        merge(o, sub(paired, "normal_stresses"));
        json::Value s = json::Value::object();
        s["applies"] = n.shear.applies;
        if (!n.shear.applies) {
            s["reason"] = n.shear.reason;
        } else {
            s["shear_rate"] = n.shear.shear_rate;
            s["mu_shear"] = "-sigma_xy / shear_rate (compression-positive stress)";
            s["burnett_xx_yy_estimate"] =
                "C phi lambda^2 (du_x/dy)^2 with the applied shear rate (compare.burnett's C "
                "and lambda); ratio = |sigma_xx - sigma_yy| / estimate";
        }
        merge(s, sub(o, "shear"));
        for (const auto& m : n.shear.ktgm) s["ktgm"][m.g0_model]["points"] = m.points;
        o["shear"] = std::move(s);
        out["normal_stresses"] = std::move(o);
    }
    {
        const TensileAnalysis& t = a.tensile;
        json::Value o = json::Value::object();
        o["applies"] = t.applies;
        if (!t.applies) {
            o["reason"] = t.reason;
        } else {
            o["bond_number"] = t.bond_number;
            o["force_at_contact"] = t.force_at_contact;
            o["tensile"] = t.tensile;
            o["branch_at_min"] = branch_text(t.branch_at_min);
            if (!t.tensile)
                o["note"] =
                    "not tensile: Tr(sigma)/3 never goes negative on the averaged "
                    "profile (its minimum is " +
                    rounded(t.min_pressure, 4) +
                    "), so there is no tensile strength to compare with Rumpf's";
            merge(o, sub(paired, "tensile"));
            if (!t.tensile) {
                for (const char* k : {"measured", "ratio", "log10_ratio"}) o.erase(k);
            }
        }
        out["tensile"] = std::move(o);
    }
    return out;
}

}  // namespace bedwave::compare
