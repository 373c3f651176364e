#include "compare/replica_errors.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <optional>

#include "core/h5.hpp"
#include "core/statistics.hpp"

namespace bedwave::compare {

namespace {

// An object whose "converged" is false: a fit that failed, whose numbers mean nothing.
bool failed_fit(const json::Value& v) {
    const json::Value* c = json::find(v, "converged");
    return c && c->is_boolean() && !c->get<bool>();
}

json::Value sem_or_null(double s) {
    return std::isfinite(s) ? json::Value(s) : json::Value();
}

// The sem tree of `full` (nullopt: nothing numeric below); reps[j] nullptr = missing there.
std::optional<json::Value> walk(const json::Value& full,
                                const std::vector<const json::Value*>& reps, double scale) {
    if (full.is_number()) {
        const double f = full.get<double>();
        std::vector<double> v;
        v.reserve(reps.size());
        for (const json::Value* r : reps) {
            if (!r || !r->is_number()) return json::Value();
            v.push_back(r->get<double>());
        }
        return std::isfinite(f) ? sem_or_null(scale * stats::bootstrap_sem(v)) : json::Value();
    }
    if (full.is_object()) {
        const bool dead = failed_fit(full);
        json::Value out = json::Value::object();
        std::vector<const json::Value*> child(reps.size());
        for (const auto& [k, m] : full.items()) {
            for (std::size_t j = 0; j < reps.size(); ++j) {
                const json::Value* r = reps[j];
                child[j] = !dead && r && !failed_fit(*r) ? json::find(*r, k) : nullptr;
            }
            if (auto s = walk(m, child, scale)) out[k] = std::move(*s);
        }
        if (out.empty()) return std::nullopt;
        return out;
    }
    if (full.is_array()) {
        json::Value out = json::Value::array();
        bool any = false;
        std::vector<const json::Value*> child(reps.size());
        for (std::size_t i = 0; i < full.size(); ++i) {
            for (std::size_t j = 0; j < reps.size(); ++j) {
                const json::Value* r = reps[j];
                child[j] = r && r->is_array() && r->size() == full.size() ? &(*r)[i] : nullptr;
            }
            auto s = walk(full[i], child, scale);
            any = any || s.has_value();
            out.push_back(s ? std::move(*s) : json::Value());
        }
        if (!any) return std::nullopt;
        return out;
    }
    return std::nullopt;  // string, boolean, null
}

// A sem value as an HDF5 number (null -> NaN).
double number(const json::Value* v) {
    return v && v->is_number() ? v->get<double>() : std::nan("");
}

// params_sem of one fit, in the order of its parameter names, from its node in the sem tree.
std::vector<double> params_sem(const FitResult& f, const json::Value* node) {
    const json::Value* p = node ? json::find(*node, "params") : nullptr;
    std::vector<double> s;
    for (const auto& n : f.names) s.push_back(number(p ? json::find(*p, n) : nullptr));
    return s;
}

}  // namespace

json::Value replica_sem_tree(const json::Value& full, const std::vector<json::Value>& replicas,
                             double scale) {
    std::vector<const json::Value*> reps;
    for (const auto& r : replicas) reps.push_back(&r);
    auto s = walk(full, reps, scale);
    return s ? std::move(*s) : json::Value::object();
}

json::Value value_sem_tree(const json::Value& values, const json::Value* sem) {
    if (values.is_number()) {
        json::Value v = json::Value::object();
        v["value"] = values;
        v["sem"] = sem && sem->is_number() ? *sem : json::Value();
        return v;
    }
    if (values.is_object()) {
        json::Value out = json::Value::object();
        for (const auto& [k, m] : values.items())
            out[k] = value_sem_tree(m, sem ? json::find(*sem, k) : nullptr);
        return out;
    }
    if (values.is_array()) {
        json::Value out = json::Value::array();
        for (std::size_t i = 0; i < values.size(); ++i) {
            const bool has = sem && sem->is_array() && i < sem->size();
            out.push_back(value_sem_tree(values[i], has ? &(*sem)[i] : nullptr));
        }
        return out;
    }
    return values;
}

double effective_variance_correction(double c) {
    return std::isfinite(c) && c >= 1.0 ? c : 1.0;
}

std::vector<double> replica_sem_points(const std::vector<std::size_t>& index,
                                       const std::vector<std::vector<std::size_t>>& rep_index,
                                       const std::vector<const std::vector<double>*>& rep_value,
                                       double scale) {
    const std::size_t B = rep_value.size();
    // Position of each profile point in each replica's branch (-1: not on it there).
    std::size_t top = 0;
    for (std::size_t i : index) top = std::max(top, i + 1);
    std::vector<std::vector<long>> pos(B, std::vector<long>(top, -1));
    for (std::size_t j = 0; j < B; ++j) {
        if (!rep_value[j] || rep_index[j].size() != rep_value[j]->size()) continue;
        for (std::size_t q = 0; q < rep_index[j].size(); ++q)
            if (rep_index[j][q] < top) pos[j][rep_index[j][q]] = static_cast<long>(q);
    }
    std::vector<double> sem(index.size(), std::nan(""));
    std::vector<double> v(B);
    for (std::size_t i = 0; i < index.size(); ++i) {
        bool ok = B >= 2;
        for (std::size_t j = 0; j < B && ok; ++j) {
            const long q = pos[j][index[i]];
            ok = q >= 0;
            if (ok) v[j] = (*rep_value[j])[static_cast<std::size_t>(q)];
        }
        if (ok) sem[i] = scale * stats::bootstrap_sem(v);
    }
    return sem;
}

CompareErrors compare_errors(const json::Value& full_summary,
                             const std::vector<DemProfiles>& replicas,
                             const CompareOptions& options, double variance_correction) {
    const auto t0 = std::chrono::steady_clock::now();
    CompareErrors e;
    e.blocks = replicas.size();
    e.variance_correction = effective_variance_correction(variance_correction);
    std::vector<json::Value> sums;
    for (const auto& rp : replicas) {
        // A replica the analysis refuses (too few points on a branch without that block) has
        // no numbers: every sem becomes null rather than the error of the others.
        try {
            e.replicas.push_back(analyse(rp, options));
            sums.push_back(compare_summary(e.replicas.back()));
            e.replica_ok.push_back(true);
        } catch (const std::exception&) {
            e.replicas.emplace_back();
            sums.emplace_back();
            e.replica_ok.push_back(false);
            ++e.failed_replicas;
        }
    }
    e.sem = replica_sem_tree(full_summary, sums, std::sqrt(e.variance_correction));
    e.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return e;
}

void write_compare_sem(H5Out& out, const CompareResult& full, const CompareErrors& e) {
    if (e.blocks == 0) return;
    const double scale = std::sqrt(e.variance_correction);
    for (const auto& [name, pick] : {std::pair{"compaction", &CompareResult::compaction},
                                     std::pair{"dilation", &CompareResult::dilation}}) {
        const std::string g = std::string("/compare/") + name;
        const BranchComparison& fb = full.*pick;
        std::vector<std::vector<BranchArray>> rep_arrays;
        std::vector<std::vector<std::size_t>> rep_index;
        for (std::size_t j = 0; j < e.blocks; ++j) {
            const BranchComparison& rb = e.replicas[j].*pick;
            rep_arrays.push_back(e.replica_ok[j] ? branch_arrays(rb) : std::vector<BranchArray>{});
            rep_index.push_back(rb.data.index);
        }
        for (const auto& a : branch_arrays(fb)) {
            std::vector<const std::vector<double>*> vals(e.blocks, nullptr);
            for (std::size_t j = 0; j < e.blocks; ++j)
                for (const auto& ra : rep_arrays[j])
                    if (ra.name == a.name) vals[j] = ra.value;
            out.write(g + "/" + a.name + "_sem",
                      replica_sem_points(fb.data.index, rep_index, vals, scale));
        }
        for (const auto& m : fb.models) {
            const std::string k = g + "/ktgm/" + m.ktgm.g0_model;
            const json::Value* fits =
                json::find_path(e.sem, std::string("branches.") + name + ".g0_models." +
                                           m.ktgm.g0_model + ".rate_correction_fits");
            for (const auto& [q, fit] :
                 {std::pair{"pressure", &m.fit_pressure}, std::pair{"mu_s", &m.fit_mu_s},
                  std::pair{"mu_b", &m.fit_mu_b}}) {
                if (!*fit) continue;
                out.write(k + "/fits/" + q + "/params_sem",
                          params_sem(**fit, fits ? json::find(*fits, q) : nullptr));
            }
        }
    }
    for (const auto& [scope, fits] :
         {std::pair{"dilation", &full.phi_max_dilation}, std::pair{"all", &full.phi_max_all}}) {
        for (const auto& f : *fits) {
            const std::string p = std::string("/compare/phi_max_fits/") + scope + "/" + f.g0_model;
            const json::Value* node =
                json::find_path(e.sem, std::string("phi_max_fits.") + scope + "." + f.g0_model);
            out.write(p + "/params_sem", params_sem(f.fit, node));
            out.write_scalar(p + "/phi_max_sem",
                             number(node ? json::find(*node, "phi_max") : nullptr));
        }
    }
    out.set_attribute("/compare", "bootstrap_blocks", static_cast<long long>(e.blocks));
    out.set_attribute("/compare", "variance_correction", e.variance_correction);
}

json::Value compare_errors_json(const CompareErrors& e) {
    json::Value v = json::Value::object();
    v["method"] =
        "block bootstrap: analyse() on each resample of the DEM profiles "
        "(/dem/bootstrap), sem = sqrt(c) sd over the resamples";
    v["resamples"] = e.blocks;
    v["variance_correction"] = e.variance_correction;
    v["failed_replicas"] = e.failed_replicas;
    v["wall_s"] = e.wall_s;
    return v;
}

}  // namespace bedwave::compare
