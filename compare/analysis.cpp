#include "compare/analysis.hpp"

#include <cmath>
#include <cstdint>

#include "closures/g0.hpp"
#include "core/h5.hpp"
#include "core/scene.hpp"

namespace bedwave::compare {

CompareOptions options_from_scene(const Scene& scene) {
    CompareOptions o;
    o.restitution = scene.particles.restitution;
    o.g0_models = scene.compare.g0_models;
    o.fits = scene.compare.fits;
    return o;
}

CompareOptions options_from_results(const std::string& results_h5) {
    const std::string text = read_scene_text(results_h5);
    if (text.empty()) return CompareOptions{};
    return options_from_scene(parse_scene_string(text, {}, results_h5 + ":/scene"));
}

namespace {

ModelComparison compare_model(const BranchComparison& b, const std::string& name,
                              const CompareOptions& o) {
    ModelComparison m;
    m.ktgm = evaluate_ktgm(b.data, name, o.restitution, o.phi_max);
    m.rel_pressure = relative_errors(m.ktgm.pressure, b.data.pressure);
    m.rel_mu_s = relative_errors(m.ktgm.shear_viscosity, b.shear.mu_s);
    m.pressure = error_stats(m.rel_pressure);
    m.mu_s = error_stats(m.rel_mu_s);
    const auto& d = b.data;
    for (std::size_t i = 0; i < d.size(); ++i) {
        m.T_eos.push_back(d.pressure[i] / (d.phi[i] * m.ktgm.eos_factor[i]));
        m.mu_b_over_mu_s.push_back(m.ktgm.bulk_viscosity[i] / m.ktgm.shear_viscosity[i]);
    }
    m.rel_T = relative_errors(m.T_eos, d.T);
    m.rel_g0 = relative_errors(m.ktgm.g0, d.g_contact);
    m.T_relation = error_stats(m.rel_T);
    m.g_contact = error_stats(m.rel_g0);
    if (b.bulk) {
        m.rel_mu_b = relative_errors(m.ktgm.bulk_viscosity, b.bulk->mu_b);
        m.rel_mu_b2 = relative_errors(m.ktgm.bulk_viscosity, b.bulk->mu_b2);
        m.mu_b = error_stats(m.rel_mu_b);
        m.mu_b2 = error_stats(m.rel_mu_b2);
    }
    if (o.fits) {
        m.fit_pressure =
            fit_rate_correction(d.phi, d.rate, d.pressure, d.pressure_std, m.ktgm.pressure);
        m.fit_mu_s = fit_rate_correction(d.phi, d.rate, b.shear.mu_s, b.shear.mu_s_std,
                                         m.ktgm.shear_viscosity);
        if (b.bulk) {
            m.fit_mu_b = fit_rate_correction(d.phi, d.rate, b.bulk->mu_b, b.bulk->mu_b_std,
                                             m.ktgm.bulk_viscosity);
        }
    }
    return m;
}

double ratio_of_medians(const std::vector<double>& a, const std::vector<double>& b,
                        const std::vector<double>& sqrtT, const std::vector<bool>& use) {
    std::vector<double> x, y;
    for (std::size_t i = 0; i < use.size(); ++i) {
        if (!use[i]) continue;
        x.push_back(a[i] / sqrtT[i]);
        y.push_back(b[i] / sqrtT[i]);
    }
    return finite_median(x) / finite_median(y);
}

void append(std::vector<double>& a, const std::vector<double>& b) {
    a.insert(a.end(), b.begin(), b.end());
}

}  // namespace

CompareResult analyse(const DemProfiles& profiles, const CompareOptions& o) {
    CompareResult r;
    r.options = o;
    BranchSplit split = split_branches(profiles, o.rate_threshold);
    r.labels_recomputed = split.labels_recomputed;
    r.compaction.data = std::move(split.compaction);
    r.dilation.data = std::move(split.dilation);
    for (auto* b : {&r.compaction, &r.dilation}) {
        b->shear = estimate_shear_viscosity(b->data, o.rate_threshold);
        b->mean_rate = finite_mean(b->data.rate);
    }
    r.compaction.bulk =
        estimate_bulk_viscosity(r.compaction.data, r.dilation.data, o.interp, o.rate_threshold);
    r.compaction.ratios =
        compaction_dilation_ratios(r.compaction.data, *r.compaction.bulk, &r.dilation.data);
    {
        BranchComparison& c = r.compaction;
        const auto ms = mask_ill_conditioned(c.shear.mu_s, c.data.rate);
        const auto mb = mask_ill_conditioned(c.bulk->mu_b, c.data.rate);
        const auto mb2 = mask_ill_conditioned(c.bulk->mu_b2, c.data.rate);
        for (std::size_t i = 0; i < c.data.size(); ++i) {
            c.mu_b_over_mu_s.push_back(mb[i] / ms[i]);
            c.mu_b2_over_mu_s.push_back(mb2[i] / ms[i]);
        }
    }
    for (auto* b : {&r.compaction, &r.dilation}) {
        for (const auto& name : o.g0_models) b->models.push_back(compare_model(*b, name, o));
    }
    if (o.fits) {
        std::vector<double> phi_all = r.compaction.data.phi, g_all = r.compaction.data.g_contact,
                            sg_all = r.compaction.data.g_contact_std;
        append(phi_all, r.dilation.data.phi);
        append(g_all, r.dilation.data.g_contact);
        append(sg_all, r.dilation.data.g_contact_std);
        for (const auto& name : o.g0_models) {
            const auto& model = closures::g0_model(name);
            if (!model.diverges) continue;
            const double pm0 = o.phi_max.value_or(model.phi_max_default);
            const auto& dl = r.dilation.data;
            r.phi_max_dilation.push_back(
                fit_phi_max(dl.phi, dl.g_contact, dl.g_contact_std, o.restitution, name, pm0));
            r.phi_max_all.push_back(fit_phi_max(phi_all, g_all, sg_all, o.restitution, name, pm0));
        }
    }
    return r;
}

ViscosityRatio viscosity_ratio(const BranchComparison& c) {
    ViscosityRatio v;
    const double nan = std::nan("");
    v.dem = v.dem2 = nan;
    if (!c.bulk) return v;
    const std::size_t n = c.data.size();
    const auto ms = mask_ill_conditioned(c.shear.mu_s, c.data.rate);
    const auto mb = mask_ill_conditioned(c.bulk->mu_b, c.data.rate);
    std::vector<double> sqrtT(n);
    std::vector<bool> use(n);
    for (std::size_t i = 0; i < n; ++i) {
        sqrtT[i] = std::sqrt(c.data.T[i]);
        use[i] = std::isfinite(ms[i]) && std::isfinite(mb[i]) && std::isfinite(sqrtT[i]);
        v.points += use[i] ? 1 : 0;
    }
    v.dem = ratio_of_medians(mb, ms, sqrtT, use);
    v.dem2 = ratio_of_medians(mask_ill_conditioned(c.bulk->mu_b2, c.data.rate), ms, sqrtT, use);
    for (const auto& m : c.models) {
        std::vector<bool> ok = use;
        for (std::size_t i = 0; i < n; ++i)
            ok[i] = ok[i] && std::isfinite(m.ktgm.bulk_viscosity[i]) &&
                    std::isfinite(m.ktgm.shear_viscosity[i]);
        v.ktgm.push_back(
            ratio_of_medians(m.ktgm.bulk_viscosity, m.ktgm.shear_viscosity, sqrtT, ok));
    }
    return v;
}

std::vector<BranchArray> branch_arrays(const BranchComparison& b) {
    const Branch& d = b.data;
    std::vector<BranchArray> a = {
        {"phi", &d.phi, &d.phi_std},
        {"T", &d.T, &d.T_std},
        {"pressure", &d.pressure, &d.pressure_std},
        {"reduced_pressure", &d.reduced_pressure, &d.reduced_pressure_std},
        {"sigma_zz_minus_p", &d.sigma_zz_minus_p, &d.sigma_zz_minus_p_std},
        {"normal_difference", &d.normal_difference, &d.normal_difference_std},
        {"g_contact", &d.g_contact, &d.g_contact_std},
        {"dudz", &d.dudz, &d.dudz_std},
        {"dudz_over_sqrtT", &d.rate, &d.rate_std},
        {"mu_s", &b.shear.mu_s, &b.shear.mu_s_std},
        {"mu_s_over_sqrtT", &b.shear.mu_s_over_sqrtT, &b.shear.mu_s_over_sqrtT_std},
        {"sigma_zz_over_xx", &d.sigma_zz_over_xx, nullptr},
        {"sigma_yy_over_xx", &d.sigma_yy_over_xx, nullptr}};
    if (b.bulk) {
        const BulkEstimate& e = *b.bulk;
        a.push_back({"pressure_dil", &e.pressure_dil, nullptr});
        a.push_back({"T_dil", &e.T_dil, nullptr});
        a.push_back({"mu_b", &e.mu_b, &e.mu_b_std});
        a.push_back({"mu_b_over_sqrtT", &e.mu_b_over_sqrtT, &e.mu_b_over_sqrtT_std});
        a.push_back({"mu_b2", &e.mu_b2, &e.mu_b2_std});
        a.push_back({"mu_b2_over_sqrtT", &e.mu_b2_over_sqrtT, &e.mu_b2_over_sqrtT_std});
    }
    if (b.ratios) {
        a.push_back({"T_ratio", &b.ratios->T_ratio, nullptr});
        a.push_back({"pressure_ratio", &b.ratios->pressure_ratio, nullptr});
        a.push_back({"reduced_pressure_ratio", &b.ratios->reduced_pressure_ratio, nullptr});
        a.push_back({"g_contact_ratio", &b.ratios->g_contact_ratio, nullptr});
    }
    if (!b.mu_b_over_mu_s.empty()) {
        a.push_back({"mu_b_over_mu_s", &b.mu_b_over_mu_s, nullptr});
        a.push_back({"mu_b2_over_mu_s", &b.mu_b2_over_mu_s, nullptr});
    }
    for (const auto& m : b.models) {
        const std::string k = "ktgm/" + m.ktgm.g0_model + "/";
        a.push_back({k + "g0", &m.ktgm.g0, nullptr});
        a.push_back({k + "p_s", &m.ktgm.pressure, nullptr});
        a.push_back({k + "mu_s", &m.ktgm.shear_viscosity, nullptr});
        a.push_back({k + "mu_b", &m.ktgm.bulk_viscosity, nullptr});
        a.push_back({k + "eos_factor", &m.ktgm.eos_factor, nullptr});
        a.push_back({k + "eos_factor_measured", &m.ktgm.eos_factor_measured,
                     &m.ktgm.eos_factor_measured_std});
        a.push_back({k + "rel_error_pressure", &m.rel_pressure, nullptr});
        a.push_back({k + "rel_error_mu_s", &m.rel_mu_s, nullptr});
        a.push_back({k + "T_eos", &m.T_eos, nullptr});
        a.push_back({k + "rel_error_T", &m.rel_T, nullptr});
        a.push_back({k + "rel_error_g0", &m.rel_g0, nullptr});
        a.push_back({k + "mu_b_over_mu_s", &m.mu_b_over_mu_s, nullptr});
        if (b.bulk) {
            a.push_back({k + "rel_error_mu_b", &m.rel_mu_b, nullptr});
            a.push_back({k + "rel_error_mu_b2", &m.rel_mu_b2, nullptr});
        }
    }
    return a;
}

// ---------------------------------------------------------------- HDF5 output

namespace {

void write_fit(H5Out& out, const std::string& path, const FitResult& f) {
    out.write(path + "/params", f.params);
    out.write(path + "/errors", f.errors);
    if (!f.covariance.empty()) {
        out.write_2d(path + "/covariance", f.covariance, f.params.size(), f.params.size());
    }
    std::string names;
    for (const auto& n : f.names) names += (names.empty() ? "" : ",") + n;
    out.set_attribute(path, "names", names);
    out.set_attribute(path, "chi2_dof", f.chi2_dof);
    out.set_attribute(path, "r2", f.r2);
    out.set_attribute(path, "n", static_cast<std::int64_t>(f.n));
    out.set_attribute(path, "converged", f.converged ? 1 : 0);
    out.set_attribute(path, "weighted", f.weighted ? 1 : 0);
    out.set_attribute(path, "status", f.status);
}

void write_branch(H5Out& out, const std::string& g, const BranchComparison& b) {
    const Branch& d = b.data;
    std::vector<std::int64_t> idx(d.index.begin(), d.index.end());
    out.write(g + "/index", idx);
    for (const auto& a : branch_arrays(b)) {
        out.write(g + "/" + a.name, *a.value);
        if (a.std) out.write(g + "/" + a.name + "_std", *a.std);
    }
    if (b.bulk) out.write(g + "/in_dilation_range", b.bulk->in_range);
    for (const auto& m : b.models) {
        const std::string k = g + "/ktgm/" + m.ktgm.g0_model;
        out.write(k + "/valid", m.ktgm.valid);
        out.set_attribute(k, "phi_max", m.ktgm.phi_max);
        if (m.fit_pressure) write_fit(out, k + "/fits/pressure", *m.fit_pressure);
        if (m.fit_mu_s) write_fit(out, k + "/fits/mu_s", *m.fit_mu_s);
        if (m.fit_mu_b) write_fit(out, k + "/fits/mu_b", *m.fit_mu_b);
    }
}

}  // namespace

void write_compare(H5Out& out, const CompareResult& r) {
    out.create_group("/compare");
    out.set_attribute("/compare", "restitution", r.options.restitution);
    out.set_attribute("/compare", "rate_threshold", r.options.rate_threshold);
    out.set_attribute("/compare", "labels_recomputed", r.labels_recomputed ? 1 : 0);
    write_branch(out, "/compare/compaction", r.compaction);
    write_branch(out, "/compare/dilation", r.dilation);
    for (const auto& [scope, fits] :
         {std::pair{"dilation", &r.phi_max_dilation}, std::pair{"all", &r.phi_max_all}}) {
        for (const auto& f : *fits) {
            const std::string p = std::string("/compare/phi_max_fits/") + scope + "/" + f.g0_model;
            write_fit(out, p, f.fit);
            out.write_scalar(p + "/phi_max", f.phi_max);
            out.write_scalar(p + "/phi_max_std", f.phi_max_std);
        }
    }
}

// ---------------------------------------------------------------- summary.json

namespace {

json::Value stats_json(const ErrorStats& s) {
    json::Value v = json::Value::object();
    v["median_abs_rel_error"] = s.median_abs;
    v["mean_abs_rel_error"] = s.mean_abs;
    v["mean_rel_error"] = s.mean_signed;
    v["count"] = s.count;
    return v;
}

json::Value fit_json(const FitResult& f) {
    json::Value v = json::Value::object();
    json::Value p = json::Value::object(), e = json::Value::object();
    for (std::size_t k = 0; k < f.params.size(); ++k) {
        p[f.names[k]] = f.params[k];
        e[f.names[k]] = f.errors[k];
    }
    v["params"] = std::move(p);
    v["errors"] = std::move(e);
    v["chi2_dof"] = f.chi2_dof;
    v["r2"] = f.r2;
    v["n"] = f.n;
    v["converged"] = f.converged;
    v["weighted"] = f.weighted;
    v["status"] = f.status;
    return v;
}

json::Value branch_json(const BranchComparison& b) {
    json::Value v = json::Value::object();
    v["points"] = b.data.size();
    v["mean_rate"] = b.mean_rate;
    std::size_t mu_s_points = 0;
    for (double x : b.shear.mu_s) mu_s_points += std::isfinite(x) ? 1 : 0;
    v["mu_s_points"] = mu_s_points;
    // The estimators divide by du_z/dz, which passes through zero at the ends of each branch:
    // a few points there dominate the mean (and can flip its sign). The median is the robust
    // summary, over the points with |du_z/dz|/sqrt(T) >= kMinRateForViscosity; the means (all
    // points) are kept for continuity.
    v["mean_mu_s_over_sqrtT"] = finite_mean(b.shear.mu_s_over_sqrtT);
    const auto conditioned = [&](const std::vector<double>& x) {
        return mask_ill_conditioned(x, b.data.rate);
    };
    v["median_mu_s_over_sqrtT"] = finite_median(conditioned(b.shear.mu_s_over_sqrtT));
    if (b.bulk) {
        v["mean_mu_b_over_sqrtT"] = finite_mean(b.bulk->mu_b_over_sqrtT);
        v["mean_mu_b2_over_sqrtT"] = finite_mean(b.bulk->mu_b2_over_sqrtT);
        v["median_mu_b_over_sqrtT"] = finite_median(conditioned(b.bulk->mu_b_over_sqrtT));
        v["median_mu_b2_over_sqrtT"] = finite_median(conditioned(b.bulk->mu_b2_over_sqrtT));
    }
    if (b.ratios) {
        json::Value r = json::Value::object();
        r["count"] = b.ratios->count;
        r["T_median"] = b.ratios->T_median;
        r["T_mean"] = b.ratios->T_mean;
        r["pressure_median"] = b.ratios->pressure_median;
        r["pressure_mean"] = b.ratios->pressure_mean;
        r["reduced_pressure_median"] = b.ratios->reduced_pressure_median;
        r["g_contact_median"] = b.ratios->g_contact_median;
        r["reduced_pressure_median_off_plateau"] = b.ratios->reduced_pressure_median_off_plateau;
        r["g_contact_median_off_plateau"] = b.ratios->g_contact_median_off_plateau;
        r["band_T"] = b.ratios->band_T;
        r["band_pressure"] = b.ratios->band_pressure;
        r["band_phi"] = json::Value::array({b.ratios->band_phi_lo, b.ratios->band_phi_hi});
        r["stated_phi"] = json::Value::array();
        for (double p : kStatedPhi) r["stated_phi"].push_back(p);
        r["T_at_stated_phi"] = json::Value::array();
        for (double x : b.ratios->T_at_stated_phi) r["T_at_stated_phi"].push_back(x);
        r["pressure_at_stated_phi"] = json::Value::array();
        for (double x : b.ratios->pressure_at_stated_phi) r["pressure_at_stated_phi"].push_back(x);
        v["compaction_over_dilation"] = std::move(r);
    }
    v["median_sigma_zz_over_xx"] = finite_median(b.data.sigma_zz_over_xx);
    v["median_sigma_yy_over_xx"] = finite_median(b.data.sigma_yy_over_xx);
    ViscosityRatio vr;
    if (b.bulk) {
        vr = viscosity_ratio(b);
        v["mu_b_over_mu_s"] = vr.dem;
        v["mu_b2_over_mu_s"] = vr.dem2;
        v["mu_b_over_mu_s_points"] = vr.points;
    }
    json::Value models = json::Value::object();
    for (std::size_t mi = 0; mi < b.models.size(); ++mi) {
        const ModelComparison& m = b.models[mi];
        json::Value mv = json::Value::object();
        mv["phi_max"] = m.ktgm.phi_max;
        std::size_t masked = 0;
        for (int ok : m.ktgm.valid) masked += ok ? 0 : 1;
        mv["masked_points"] = masked;
        mv["pressure"] = stats_json(m.pressure);
        mv["mu_s"] = stats_json(m.mu_s);
        if (b.bulk) {
            mv["mu_b_compute"] = stats_json(m.mu_b);
            mv["mu_b_compute2"] = stats_json(m.mu_b2);
        }
        mv["T_relation"] = stats_json(m.T_relation);
        mv["g_contact"] = stats_json(m.g_contact);
        if (b.bulk && mi < vr.ktgm.size()) {
            mv["mu_b_over_mu_s"] = vr.ktgm[mi];
            mv["mu_b_over_mu_s_dem_factor"] = vr.dem / vr.ktgm[mi];
            mv["mu_b2_over_mu_s_dem_factor"] = vr.dem2 / vr.ktgm[mi];
        }
        json::Value fits = json::Value::object();
        if (m.fit_pressure) fits["pressure"] = fit_json(*m.fit_pressure);
        if (m.fit_mu_s) fits["mu_s"] = fit_json(*m.fit_mu_s);
        if (m.fit_mu_b) fits["mu_b"] = fit_json(*m.fit_mu_b);
        if (!fits.empty()) mv["rate_correction_fits"] = std::move(fits);
        models[m.ktgm.g0_model] = std::move(mv);
    }
    v["g0_models"] = std::move(models);
    return v;
}

}  // namespace

json::Value compare_summary(const CompareResult& r) {
    json::Value v = json::Value::object();
    v["restitution"] = r.options.restitution;
    v["labels_recomputed"] = r.labels_recomputed;
    v["branches"]["compaction"] = branch_json(r.compaction);
    v["branches"]["dilation"] = branch_json(r.dilation);
    if (!r.phi_max_dilation.empty()) {
        for (const auto& [scope, fits] :
             {std::pair{"dilation", &r.phi_max_dilation}, std::pair{"all", &r.phi_max_all}}) {
            for (const auto& f : *fits) {
                json::Value fv = fit_json(f.fit);
                fv["phi_max"] = f.phi_max;
                fv["phi_max_std"] = f.phi_max_std;
                v["phi_max_fits"][scope][f.g0_model] = std::move(fv);
            }
        }
    }
    return v;
}

std::vector<double> mask_ill_conditioned(std::vector<double> v, const std::vector<double>& rate) {
    if (rate.size() != v.size()) return v;
    for (std::size_t i = 0; i < v.size(); ++i) {
        if (!(std::abs(rate[i]) >= kMinRateForViscosity)) v[i] = std::nan("");
    }
    return v;
}

}  // namespace bedwave::compare
