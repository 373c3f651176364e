// Stages "tfm" (time integration), "stability" (dispersion relation, Hopf point) and
// "continuation" (travelling-wave branch from the Hopf point): /tfm/... in results.h5 and
// "tfm" in summary.json (SPEC section 6).
#include <chrono>
#include <cmath>

#include "closures/scalar.hpp"
#include "continuum/continuation.hpp"
#include "continuum/stability.hpp"
#include "continuum/tfm_run.hpp"
#include "continuum/uniform.hpp"
#include "core/errors.hpp"
#include "core/format.hpp"
#include "pipeline/stage_impl.hpp"
#include "pipeline/tfm_work_precision.hpp"

namespace bedwave::pipeline {

namespace {

continuum::TfmParams params_of(const Scene& s) {
    try {
        return continuum::TfmParams::from_scene(s);
    } catch (const closures::DomainError& e) {
        throw InputError("tfm", "",
                         std::string("a state where the closures are defined: ") + e.what());
    }
}

void uniform_json(StageContext& ctx, const continuum::TfmParams& p) {
    const auto u = continuum::uniform_state(p);
    json::Value& js = ctx.summary["tfm"]["uniform"];
    js["superficial_velocity"] = u.j;
    js["temperature"] = u.T;
    js["cold"] = u.cold;
    ctx.summary["tfm"]["model"] = ctx.scene.tfm.model;
    ctx.summary["tfm"]["g0"] = ctx.scene.tfm.g0;
    ctx.summary["tfm"]["gas_production"] = ctx.scene.tfm.gas_production;
}

void add_wall(StageContext& ctx, double w) {
    json::Value& t = ctx.summary["tfm"];
    const double before = t.contains("wall_s") ? t.at("wall_s").get<double>() : 0.0;
    t["wall_s"] = before + w;
}

}  // namespace

void stage_tfm(StageContext& ctx) {
    const auto p = params_of(ctx.scene);
    uniform_json(ctx, p);
    continuum::TfmRunOptions opt;
    opt.quiet = ctx.opt.quiet;
    opt.throw_on_failure = false;  // write what was computed, then fail the stage
    const auto r = continuum::run_tfm(ctx.scene, opt);
    continuum::write_tfm_results(ctx.results, r);
    ctx.results.flush();
    json::Value& js = ctx.summary["tfm"];
    const double wall_before = js.contains("wall_s") ? js.at("wall_s").get<double>() : 0.0;
    const json::Value run_summary = continuum::tfm_summary(r);  // owned: iterated below
    for (const auto& [k, v] : run_summary.items()) js[k] = v;
    js["wall_s"] = wall_before + r.wall_s;
    js["integrator"] = r.integrator;
    js["completed"] = r.completed;
    if (!r.completed) {
        js["failure"] = r.failure;
        js["t_reached"] = r.t_reached;
        throw RunError("two-fluid run stopped at t = " + std::to_string(r.t_reached) + ": " +
                       r.failure);
    }
    if (!r.snapshots.empty()) {
        const auto& last = r.snapshots.back();
        ctx.tfm_final = TfmFinal{last.phi, last.v, last.T, last.j, r.wave.speed, r.wave.present};
    }
    if (ctx.scene.tfm.work_precision && r.wave.present && !r.snapshots.empty()) {
        const auto t0 = std::chrono::steady_clock::now();
        tfm_grid_work_precision(ctx, r);
        const double w =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        ctx.summary["tfm"]["work_precision"]["stage_wall_s"] = w;  // the grid study's
        tfm_tolerance_work_precision(ctx, r);
    }
}

void stage_stability(StageContext& ctx) {
    const auto p = params_of(ctx.scene);
    uniform_json(ctx, p);
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = continuum::analyse_stability(p, ctx.scene.stability);
    add_wall(ctx, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    std::vector<double> k, growth, speed;
    for (const auto& s : r.samples) {
        k.push_back(s.k);
        growth.push_back(s.growth);
        speed.push_back(s.phase_speed);
    }
    auto& h5 = ctx.results;
    h5.write("/tfm/stability/k", k, "1/d_p");
    h5.write("/tfm/stability/growth_rate", growth, "sqrt(g/d_p)");
    h5.write("/tfm/stability/phase_speed", speed, "sqrt(g d_p)");
    h5.set_attribute("/tfm/stability", "message", r.message);
    json::Value& js = ctx.summary["tfm"]["stability"];
    js["stable_all_k"] = r.stable_all_k;
    js["unstable_all_k"] = r.unstable_all_k;
    js["ill_posed"] = r.ill_posed;
    js["k_critical"] = r.k_critical ? json::Value(*r.k_critical) : json::Value();
    js["lambda_critical"] = r.lambda_critical ? json::Value(*r.lambda_critical) : json::Value();
    js["phase_speed_critical"] = r.k_critical ? json::Value(r.phase_speed_critical) : json::Value();
    js["k_range"] = json::Value::array({r.k_min, r.k_max});
    js["message"] = r.message;
}

void stage_continuation(StageContext& ctx) {
    const auto p = params_of(ctx.scene);
    uniform_json(ctx, p);
    const auto opt = continuum::ContinuationOptions::from_scene(ctx.scene);
    auto b = continuum::continue_from_hopf(p, ctx.scene.tfm.cells, opt);
    std::string source = "hopf";
    if (b.points.empty() && ctx.tfm_final && ctx.tfm_final->present) {
        // No Hopf point, but time integration found a finite-amplitude wave at L = box.size[2]:
        // continue from it both ways (the subcritical branch, if it is one).
        const auto& f = *ctx.tfm_final;
        const auto start = continuum::wave_from_profiles(p, f.phi, f.v, f.T, f.j, f.speed);
        auto down = continuum::continue_from_wave(start, -1, opt);
        auto up = continuum::continue_from_wave(start, +1, opt);
        continuum::Branch merged = up;
        merged.points.assign(down.points.rbegin(), down.points.rend());
        merged.points.insert(merged.points.end(), up.points.begin(), up.points.end());
        merged.stop_reason =
            "from the tfm stage's wave: down: " + down.stop_reason + "; up: " + up.stop_reason;
        merged.wall_s = down.wall_s + up.wall_s;
        merged.stability_message = b.stability_message;
        b = std::move(merged);
        source = "tfm-wave";
    }
    add_wall(ctx, b.wall_s);
    std::vector<double> lam, amp, c, plat, pmin, j, growth;
    std::vector<int> stable;
    for (const auto& pt : b.points) {
        stable.push_back(pt.stable ? (*pt.stable ? 1 : 0) : -1);
        growth.push_back(pt.growth);
        lam.push_back(pt.lambda);
        amp.push_back(pt.amplitude);
        c.push_back(pt.speed);
        plat.push_back(pt.phi_plateau);
        pmin.push_back(pt.phi_min);
        j.push_back(pt.j);
    }
    auto& h5 = ctx.results;
    h5.write("/tfm/continuation/lambda", lam, "d_p");
    h5.write("/tfm/continuation/amplitude", amp, "1");
    h5.write("/tfm/continuation/speed", c, "sqrt(g d_p)");
    h5.write("/tfm/continuation/phi_plateau", plat, "1");
    h5.write("/tfm/continuation/phi_min", pmin, "1");
    h5.write("/tfm/continuation/j", j, "sqrt(g d_p)");
    h5.write("/tfm/continuation/stable", stable, "1 stable, 0 unstable, -1 not computed");
    h5.write("/tfm/continuation/growth", growth, "sqrt(g/d_p) (max Re s in the wave's box)");
    h5.set_attribute("/tfm/continuation", "stop_reason", b.stop_reason);
    h5.set_attribute("/tfm/continuation", "source", source);
    json::Value& js = ctx.summary["tfm"]["continuation"];
    js["points"] = static_cast<long long>(b.points.size());
    js["lambda_critical"] = b.lambda_critical ? json::Value(*b.lambda_critical) : json::Value();
    js["stop_reason"] = b.stop_reason;
    js["source"] = source;
    js["message"] = b.stability_message;
    js["wall_s"] = b.wall_s;
    // The wave of the scene's own wavelength (box.size[2]) when the branch reaches it: the
    // "tfm.wave" keys of SPEC 6 when no time integration ran.
    if (!ctx.scene.scene.has_stage("tfm") && !b.points.empty()) {
        const double L = ctx.scene.box.size[2];
        const continuum::BranchPoint* best = nullptr;
        for (const auto& pt : b.points) {
            if (!best || std::abs(pt.lambda - L) < std::abs(best->lambda - L)) best = &pt;
        }
        if (best && std::abs(best->lambda - L) <= 0.05 * L) {
            json::Value& w = ctx.summary["tfm"]["wave"];
            w["present"] = true;
            w["speed"] = best->speed;
            w["amplitude"] = best->amplitude;
            w["phi_plateau"] = best->phi_plateau;
            w["phi_min"] = best->phi_min;
            w["wavelength"] = best->lambda;
            w["source"] = "continuation";
        }
    }
}

}  // namespace bedwave::pipeline
