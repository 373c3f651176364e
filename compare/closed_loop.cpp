#include "compare/closed_loop.hpp"
#include "core/periodic.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>

#include "closures/g0.hpp"
#include "closures/scalar.hpp"
#include "continuum/discretisation.hpp"
#include "continuum/integrator.hpp"
#include "continuum/stability.hpp"
#include "continuum/uniform.hpp"
#include "core/errors.hpp"
#include "core/format.hpp"
#include "core/h5.hpp"
#include "core/scene.hpp"
#include "core/wave_shape.hpp"

namespace bedwave::compare {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double num_or_nan(const json::Value* o, std::string_view key) {
    if (!o) return kNaN;
    const json::Value* v = json::find(*o, key);
    return v && v->is_number() ? v->get<double>() : kNaN;
}

using periodic::interp_uniform;
using periodic::mean;

// A profile field given on the DEM's z samples (one period), mapped onto `cells` cell centres
// of [0, L): the DEM period is stretched onto L (they agree up to the coarse grid's rounding).
std::vector<double> onto_grid(const std::vector<double>& zs, const std::vector<double>& f,
                              int cells) {
    const double h = (zs.back() - zs.front()) / static_cast<double>(zs.size() - 1);
    const double period = h * static_cast<double>(zs.size());
    std::vector<double> out(static_cast<std::size_t>(cells));
    for (int i = 0; i < cells; ++i) {
        const double zp = zs.front() - 0.5 * h + (i + 0.5) / cells * period;
        out[static_cast<std::size_t>(i)] = interp_uniform(f, zs.front(), h, zp);
    }
    return out;
}

continuum::RateCoefficients coefficients(const std::optional<FitResult>& f, bool* used) {
    continuum::RateCoefficients c;
    if (f && f->converged && f->params.size() == 2 && std::isfinite(f->params[0]) &&
        std::isfinite(f->params[1])) {
        c.a = f->params[0];
        c.b = f->params[1];
        *used = true;
    }
    return c;
}

const ModelComparison* model_of(const BranchComparison& b, const std::string& g0) {
    for (const auto& m : b.models)
        if (m.ktgm.g0_model == g0) return &m;
    return nullptr;
}

}  // namespace

DemWave dem_wave_from(const DemProfiles& p, const json::Value* dem, double box_length) {
    DemWave w;
    w.z = p.z;
    w.phi = p.phi.mean;
    w.u_z = p.u_z.mean;
    w.T = p.T.mean;
    const json::Value* wave = dem ? json::find(*dem, "wave") : nullptr;
    if (wave) {
        if (const json::Value* pr = json::find(*wave, "present"); pr && pr->is_boolean())
            w.present = pr->get<bool>();
        w.speed = num_or_nan(wave, "speed");
        w.amplitude = num_or_nan(wave, "amplitude");
        w.phi_plateau = num_or_nan(wave, "phi_plateau");
        w.phi_min = num_or_nan(wave, "phi_min");
        w.wavelength = num_or_nan(wave, "wavelength");
        if (!(w.wavelength > 0.0)) {
            const double n = num_or_nan(wave, "waves_in_box");
            if (n >= 1.0) w.wavelength = box_length / n;
        }
    } else if (!p.phi.mean.empty()) {
        // No summary: the wave numbers from the profile itself (SPEC 2.6 definitions).
        const auto [mn, mx] = std::minmax_element(w.phi.begin(), w.phi.end());
        w.amplitude = *mx - *mn;
        w.phi_min = *mn;
        w.phi_plateau = plateau_phi(w.phi, *mx);
        w.speed = kNaN;
        w.present = w.amplitude > 0.01;
    }
    if (!(w.wavelength > 0.0)) w.wavelength = box_length;
    w.superficial_velocity = num_or_nan(dem, "superficial_velocity");
    return w;
}

ClosedLoopOptions ClosedLoopOptions::from_scene(const Scene& s) {
    ClosedLoopOptions o;
    o.k_min = s.stability.k_min;
    o.k_max = s.stability.k_max;
    o.k_points = s.stability.points;
    o.cells = s.compare.closed_loop_cells;
    return o;
}

std::vector<ClosureSet> closure_sets(const CompareResult* cmp,
                                     const std::vector<std::string>& g0_models,
                                     const ClosedLoopOptions& opt) {
    std::vector<ClosureSet> sets;
    for (const auto& g : g0_models) {
        ClosureSet s;
        s.name = "ktgm_" + g;
        s.kind = "ktgm";
        s.g0 = g;
        s.phi_max = closures::g0_model(g).phi_max_default;
        sets.push_back(s);
    }
    if (!cmp) return sets;
    for (const auto& f : cmp->phi_max_all) {
        if (std::find(g0_models.begin(), g0_models.end(), f.g0_model) == g0_models.end()) continue;
        ClosureSet s;
        s.name = "phi_max_" + f.g0_model;
        s.kind = "phi_max";
        s.g0 = f.g0_model;
        if (!f.fit.converged || !std::isfinite(f.phi_max)) {
            s.note = "phi_max fit did not converge (" + f.fit.status + "): not run";
            s.phi_max = kNaN;
        } else {
            s.phi_max = f.phi_max;
        }
        sets.push_back(s);
    }
    for (const auto& g : g0_models) {
        const ModelComparison* mc = model_of(cmp->compaction, g);
        const ModelComparison* md = model_of(cmp->dilation, g);
        if (!mc || !md) continue;
        continuum::ClosureCorrection c;
        c.eps = opt.eps;
        c.floor = opt.floor;
        bool used[5] = {false, false, false, false, false};
        c.pressure.compaction = coefficients(mc->fit_pressure, &used[0]);
        c.pressure.dilation = coefficients(md->fit_pressure, &used[1]);
        c.shear.compaction = coefficients(mc->fit_mu_s, &used[2]);
        c.shear.dilation = coefficients(md->fit_mu_s, &used[3]);
        c.bulk.compaction = coefficients(mc->fit_mu_b, &used[4]);
        ClosureSet s;
        s.name = "rate_" + g;
        s.kind = "rate";
        s.g0 = g;
        s.phi_max = closures::g0_model(g).phi_max_default;
        const char* names[5] = {"p_s compaction", "p_s dilation", "mu_s compaction",
                                "mu_s dilation", "mu_b compaction"};
        std::string missing;
        for (int k = 0; k < 5; ++k)
            if (!used[k]) missing += std::string(missing.empty() ? "" : ", ") + names[k];
        s.note = "mu_b dilation factor 1 (no estimate on that branch)";
        if (!missing.empty()) s.note += "; not fitted (factor 1): " + missing;
        s.correction = c;
        sets.push_back(s);
    }
    return sets;
}

double aligned_l1_distance(const std::vector<double>& phi, const std::vector<double>& ref,
                           double length, double* best_shift) {
    const std::size_t n = phi.size();
    if (n == 0 || ref.size() != n) return kNaN;
    const double h = length / static_cast<double>(n);
    double best = INFINITY, best_s = 0.0;
    const int steps = 8 * static_cast<int>(n);
    for (int k = 0; k < steps; ++k) {
        const double s = k * h / 8.0;
        double acc = 0.0;
        for (std::size_t i = 0; i < n; ++i) {
            const double z = (static_cast<double>(i) + 0.5) * h;
            acc += std::abs(phi[i] - interp_uniform(ref, 0.5 * h, h, z - s));
        }
        acc /= static_cast<double>(n);  // (1/L) Sum |.| dz
        if (acc < best) {
            best = acc;
            best_s = s;
        }
    }
    if (best_shift) *best_shift = best_s;
    return best;
}

namespace {

// dSigma/dv_z at (phi_avg, T0) on r in [-3, 3] (central differences of the double closures;
// see ClosureSetResult::well_posed).
void stress_slope_scan(const continuum::TfmParams& p, double T0, ClosureSetResult& sr) {
    sr.ill_posed_r_min = sr.ill_posed_r_max = kNaN;
    sr.well_posed = true;
    const double sT = std::sqrt(T0), phi = p.phi_avg;
    auto sigma = [&](double vz) {
        return continuum::solid_pressure(p, phi, T0, vz) -
               continuum::longitudinal_viscosity(p, phi, T0, vz) * vz;
    };
    for (int k = -300; k <= 300; ++k) {
        const double r = 0.01 * k, h = 1e-4 * sT;
        const double slope = (sigma((r * sT) + h) - sigma((r * sT) - h)) / (2.0 * h);
        if (slope > 0.0) {
            sr.well_posed = false;
            if (!(sr.ill_posed_r_min <= r)) sr.ill_posed_r_min = r;
            sr.ill_posed_r_max = r;
        }
    }
}

ClosedLoopRun integrate(const std::string& name, const continuum::FiniteVolume1D& fv,
                        const std::vector<double>& u0, const std::string& start,
                        const std::vector<double>& dem_phi, const ClosedLoopOptions& opt) {
    ClosedLoopRun run;
    run.start = start;
    run.started = true;
    continuum::IntegratorOptions io;
    io.rtol = opt.rtol;
    io.atol = opt.atol;
    io.t_end = opt.t_end;
    io.output_interval = opt.output_interval;
    io.max_steps = opt.max_steps_per_output;
    // The integrator directly (not run_tfm) for the step budget: the snapshot callback stops it.
    const auto t0 = std::chrono::steady_clock::now();
    bool over_budget = false;
    auto on_snapshot = [&](const continuum::Snapshot& sn) {
        over_budget = sn.steps > opt.max_total_steps;
        return !over_budget;
    };
    try {
        auto ida = continuum::make_integrator("ida");
        const continuum::IntegrationResult ir = ida->integrate(fv, u0, io, on_snapshot);
        std::vector<continuum::TfmSnapshot> snaps;
        for (const continuum::Snapshot& sn : ir.snapshots) {
            continuum::TfmSnapshot ts;
            ts.t = sn.t;
            ts.j = sn.j;
            for (int i = 0; i < fv.cells(); ++i) ts.phi.push_back(fv.cell(sn.u.data(), i).phi);
            snaps.push_back(std::move(ts));
        }
        double mn = u0[0], mx = u0[0];
        for (int i = 0; i < fv.cells(); ++i) {
            mn = std::min(mn, u0[static_cast<std::size_t>(i * fv.nvar())]);
            mx = std::max(mx, u0[static_cast<std::size_t>(i * fv.nvar())]);
        }
        run.wave = continuum::analyse_wave(snaps, fv.params().length, mx - mn);
        run.completed = ir.completed;
        run.failure = over_budget ? "step budget of " + std::to_string(opt.max_total_steps) +
                                        " IDA steps reached at t = " + shortest(ir.t_reached)
                                  : ir.failure;
        run.t_reached = ir.t_reached;
        run.steps = ir.stats.steps;
        if (!snaps.empty()) run.phi_final = snaps.back().phi;
    } catch (const std::exception& e) {
        run.completed = false;
        run.failure = e.what();
    }
    run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    run.l1 = kNaN;
    if (!run.phi_final.empty() && !dem_phi.empty())
        run.l1 = aligned_l1_distance(run.phi_final, dem_phi, fv.params().length, &run.shift);
    if (opt.verbose)
        std::fprintf(
            stderr, "  %-24s %-12s %s, wave %s, amplitude %.3g, L1 %.3g (%ld steps, %.1f s)\n",
            name.c_str(), start.c_str(), run.completed ? "completed" : "stopped",
            run.wave.present ? "yes" : "no", run.wave.amplitude, run.l1, run.steps, run.wall_s);
    return run;
}

}  // namespace

ClosedLoopResult run_closed_loop(const continuum::TfmParams& base_in, const DemWave& dem,
                                 const std::vector<ClosureSet>& sets,
                                 const ClosedLoopOptions& opt) {
    const auto t0 = std::chrono::steady_clock::now();
    ClosedLoopResult res;
    res.dem = dem;
    res.options = opt;
    res.base = base_in;
    res.base.model = continuum::TfmModel::Ktgm;
    res.base.length = dem.wavelength;
    res.base.correction.reset();
    const continuum::TfmParams& base = res.base;
    const int N = opt.cells;
    const double L = base.length;
    for (int i = 0; i < N; ++i) res.z.push_back((i + 0.5) * L / N);

    // The DEM state on the grid, lab frame, zero mean solids flux (see the header).
    FluxCheck& fc = res.flux;
    fc.j_uniform = continuum::uniform_flux(base, base.phi_avg);
    fc.dem_superficial_velocity = dem.superficial_velocity;
    fc.relative_difference = kNaN;
    fc.j_constraint = kNaN;
    const bool have_profile = dem.z.size() >= 4 && dem.phi.size() == dem.z.size();
    if (have_profile) {
        res.dem_phi = onto_grid(dem.z, dem.phi, N);
        const double scale = base.phi_avg / mean(res.dem_phi);
        for (double& x : res.dem_phi) x *= scale;
        res.dem_v = dem.u_z.size() == dem.z.size() ? onto_grid(dem.z, dem.u_z, N)
                                                   : std::vector<double>(N, 0.0);
        res.dem_T =
            dem.T.size() == dem.z.size() ? onto_grid(dem.z, dem.T, N) : std::vector<double>(N, 0.0);
        for (double& x : res.dem_T) x = std::max(x, 1e-6);
        double flux = 0.0;
        for (int i = 0; i < N; ++i) flux += res.dem_phi[i] * res.dem_v[i] / N;
        fc.dem_mean_solids_flux = flux;
        fc.dem_velocity_frame = "lab";
        if (std::isfinite(dem.speed) &&
            std::abs(flux + dem.speed * base.phi_avg) < std::abs(flux)) {
            fc.dem_velocity_frame = "wave (c added)";
            for (double& v : res.dem_v) v += dem.speed;
            flux += dem.speed * base.phi_avg;
        }
        fc.velocity_shift = flux / base.phi_avg;
        for (double& v : res.dem_v) v -= fc.velocity_shift;
    }

    for (const ClosureSet& set : sets) {
        ClosureSetResult sr;
        sr.set = set;
        continuum::TfmParams p = base;
        try {
            p.ktgm.g0 = closures::g0_model(set.g0).kind;
        } catch (const closures::DomainError&) {
            throw InputError("compare.g0_models", set.g0, closures::g0_names());
        }
        if (!std::isfinite(set.phi_max) || !(set.phi_max > p.phi_avg)) {
            sr.stability_message =
                set.note.empty() ? "phi_max not above phi_avg: not run" : set.note;
            sr.growth_at_lambda = kNaN;
            res.sets.push_back(std::move(sr));
            continue;
        }
        p.ktgm.phi_max = set.phi_max;
        p.fric.phi_max = set.phi_max;
        p.correction = set.correction;
        try {
            p.validate();
            const auto us = continuum::uniform_state(p);
            sr.T0 = us.T;
            sr.j0 = us.j;
            const auto st = continuum::analyse_stability(p, opt.k_min, opt.k_max, opt.k_points);
            sr.stable_all_k = st.stable_all_k;
            sr.lambda_critical = st.lambda_critical;
            sr.stability_message = st.message;
            sr.growth_at_lambda =
                continuum::LinearStability(p).growth_rate(2.0 * closures::kPi / L);
            sr.predicts_instability = sr.growth_at_lambda > 0.0;
            stress_slope_scan(p, us.T, sr);
        } catch (const std::exception& e) {
            sr.stability_message = std::string("uniform state outside the closures: ") + e.what();
            sr.growth_at_lambda = kNaN;
            res.sets.push_back(std::move(sr));
            continue;
        }
        const continuum::FiniteVolume1D fv(p, N);
        if (opt.run_disturbance) {
            std::vector<double> phi(N), v(N, 0.0), T(N, sr.T0);
            for (int i = 0; i < N; ++i)
                phi[i] = p.phi_avg *
                         (1.0 + opt.perturbation * std::cos(2.0 * closures::kPi * res.z[i] / L));
            sr.runs.push_back(
                integrate(set.name, fv, fv.pack(phi, v, T), "disturbance", res.dem_phi, opt));
        }
        if (opt.run_dem_profile && have_profile) {
            const auto [mn, mx] = std::minmax_element(res.dem_phi.begin(), res.dem_phi.end());
            if (*mx >= p.ktgm.phi_max || *mn <= 0.0) {
                ClosedLoopRun run;
                run.start = "dem_profile";
                run.l1 = kNaN;
                run.failure = "DEM profile reaches phi_max = " + std::to_string(p.ktgm.phi_max) +
                              " of this closure set (max phi " + std::to_string(*mx) + ")";
                sr.runs.push_back(run);
            } else {
                sr.runs.push_back(integrate(set.name, fv,
                                            fv.pack(res.dem_phi, res.dem_v, res.dem_T),
                                            "dem_profile", res.dem_phi, opt));
            }
        }
        res.sets.push_back(std::move(sr));
    }
    if (have_profile) {
        // The flux check with the plain closures (q depends on phi only, not on the set).
        const continuum::FiniteVolume1D fv(base, N);
        const auto u = fv.pack(res.dem_phi, res.dem_v, res.dem_T);
        fc.j_constraint = fv.solve_j(u.data());
        res.dem_profile_usable = true;
        if (std::isfinite(dem.superficial_velocity) && dem.superficial_velocity != 0.0)
            fc.relative_difference =
                (fc.j_constraint - dem.superficial_velocity) / dem.superficial_velocity;
    }
    res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return res;
}

// ---------------------------------------------------------------- output

namespace {

std::vector<double> correction_vector(const continuum::RateCorrection& q) {
    return {q.scale, q.compaction.a, q.compaction.b, q.dilation.a, q.dilation.b};
}

double or_nan(const std::optional<double>& x) {
    return x ? *x : kNaN;
}

json::Value number(double x) {
    return std::isfinite(x) ? json::Value(x) : json::Value();
}

}  // namespace

void write_closed_loop(H5Out& out, const ClosedLoopResult& r) {
    const std::string g = "/compare/closed_loop";
    out.create_group(g);
    out.set_attribute(g, "integrator", "ida");
    out.set_attribute(g, "model", "ktgm");
    out.set_attribute(g, "gas_production", r.base.gas_production ? "true" : "false");
    out.write_scalar(g + "/lambda", r.base.length, "d_p");
    out.write_scalar(g + "/phi_avg", r.base.phi_avg, "1");
    out.write_scalar(g + "/stokes", r.base.stokes, "1");
    out.write_scalar(g + "/restitution", r.base.ktgm.restitution, "1");
    out.write_scalar(g + "/cells", r.options.cells);
    out.write_scalar(g + "/t_end", r.options.t_end, "sqrt(d_p/g)");
    out.write_scalar(g + "/max_steps_per_output", r.options.max_steps_per_output);
    out.write_scalar(g + "/wall_s", r.wall_s, "s");
    out.write(g + "/z", r.z, "d_p");
    if (r.dem_profile_usable) {
        out.write(g + "/dem_phi", r.dem_phi, "1");
        out.write(g + "/dem_v", r.dem_v, "sqrt(g d_p) (lab frame, zero mean solids flux)");
        out.write(g + "/dem_T", r.dem_T, "g d_p");
    }
    const DemWave& d = r.dem;
    out.write_scalar(g + "/dem/present", d.present ? 1 : 0);
    out.write_scalar(g + "/dem/speed", d.speed, "sqrt(g d_p)");
    out.write_scalar(g + "/dem/amplitude", d.amplitude, "1");
    out.write_scalar(g + "/dem/phi_plateau", d.phi_plateau, "1");
    out.write_scalar(g + "/dem/phi_min", d.phi_min, "1");
    out.write_scalar(g + "/dem/wavelength", d.wavelength, "d_p");
    const FluxCheck& f = r.flux;
    out.set_attribute(g + "/flux", "dem_velocity_frame", f.dem_velocity_frame);
    out.write_scalar(g + "/flux/j_constraint", f.j_constraint, "sqrt(g d_p)");
    out.write_scalar(g + "/flux/j_uniform", f.j_uniform, "sqrt(g d_p)");
    out.write_scalar(g + "/flux/dem_superficial_velocity", f.dem_superficial_velocity,
                     "sqrt(g d_p)");
    out.write_scalar(g + "/flux/relative_difference", f.relative_difference, "1");
    out.write_scalar(g + "/flux/dem_mean_solids_flux", f.dem_mean_solids_flux, "sqrt(g d_p)");
    out.write_scalar(g + "/flux/velocity_shift", f.velocity_shift, "sqrt(g d_p)");
    for (const ClosureSetResult& s : r.sets) {
        const std::string k = g + "/sets/" + s.set.name;
        out.create_group(k);
        out.set_attribute(k, "kind", s.set.kind);
        out.set_attribute(k, "g0", s.set.g0);
        out.set_attribute(k, "note", s.set.note);
        out.set_attribute(k, "stability_message", s.stability_message);
        out.write_scalar(k + "/phi_max", s.set.phi_max, "1");
        out.write_scalar(k + "/T0", s.T0, "g d_p");
        out.write_scalar(k + "/j0", s.j0, "sqrt(g d_p)");
        out.write_scalar(k + "/growth_at_lambda", s.growth_at_lambda, "sqrt(g/d_p)");
        out.write_scalar(k + "/stable_all_k", s.stable_all_k ? 1 : 0);
        out.write_scalar(k + "/lambda_critical", or_nan(s.lambda_critical), "d_p (NaN: none)");
        out.write_scalar(k + "/predicts_instability", s.predicts_instability ? 1 : 0);
        out.write_scalar(k + "/well_posed", s.well_posed ? 1 : 0);
        out.write_scalar(k + "/ill_posed_r_min", s.ill_posed_r_min, "1 (NaN: none)");
        out.write_scalar(k + "/ill_posed_r_max", s.ill_posed_r_max, "1 (NaN: none)");
        if (s.set.correction) {
            const auto& c = *s.set.correction;
            const char* u = "[scale, a_compaction, b_compaction, a_dilation, b_dilation]";
            out.write(k + "/correction/pressure", correction_vector(c.pressure), u);
            out.write(k + "/correction/mu_s", correction_vector(c.shear), u);
            out.write(k + "/correction/mu_b", correction_vector(c.bulk), u);
            out.set_attribute(k + "/correction", "eps", c.eps);
            out.set_attribute(k + "/correction", "floor", c.floor);
        }
        for (const ClosedLoopRun& run : s.runs) {
            const std::string q = k + "/" + run.start;
            out.create_group(q);
            out.set_attribute(q, "failure", run.failure);
            out.write_scalar(q + "/started", run.started ? 1 : 0);
            out.write_scalar(q + "/completed", run.completed ? 1 : 0);
            out.write_scalar(q + "/present", run.wave.present ? 1 : 0);
            out.write_scalar(q + "/speed", run.wave.speed, "sqrt(g d_p)");
            out.write_scalar(q + "/amplitude", run.wave.amplitude, "1");
            out.write_scalar(q + "/phi_plateau", run.wave.phi_plateau, "1");
            out.write_scalar(q + "/phi_min", run.wave.phi_min, "1");
            out.write_scalar(q + "/l1", run.l1, "1");
            out.write_scalar(q + "/shift", run.shift, "d_p");
            out.write_scalar(q + "/t_reached", run.t_reached, "sqrt(d_p/g)");
            out.write_scalar(q + "/wall_s", run.wall_s, "s");
            out.write_scalar(q + "/steps", run.steps);
            if (!run.phi_final.empty()) out.write(q + "/phi_final", run.phi_final, "1");
        }
    }
}

json::Value closed_loop_summary(const ClosedLoopResult& r) {
    json::Value v = json::Value::object();
    v["lambda"] = r.base.length;
    v["phi_avg"] = r.base.phi_avg;
    v["stokes"] = r.base.stokes;
    v["restitution"] = r.base.ktgm.restitution;
    v["model"] = "ktgm";
    v["gas_production"] = r.base.gas_production;
    v["cells"] = r.options.cells;
    v["t_end"] = r.options.t_end;
    v["max_steps_per_output"] = r.options.max_steps_per_output;
    v["wall_s"] = r.wall_s;
    json::Value& d = v["dem"];
    d["present"] = r.dem.present;
    d["speed"] = number(r.dem.speed);
    d["amplitude"] = number(r.dem.amplitude);
    d["phi_plateau"] = number(r.dem.phi_plateau);
    d["phi_min"] = number(r.dem.phi_min);
    d["wavelength"] = number(r.dem.wavelength);
    json::Value& f = v["flux"];
    f["dem_velocity_frame"] = r.flux.dem_velocity_frame;
    f["j_constraint"] = number(r.flux.j_constraint);
    f["j_uniform"] = number(r.flux.j_uniform);
    f["dem_superficial_velocity"] = number(r.flux.dem_superficial_velocity);
    f["relative_difference"] = number(r.flux.relative_difference);
    f["dem_mean_solids_flux"] = number(r.flux.dem_mean_solids_flux);
    f["velocity_shift"] = number(r.flux.velocity_shift);
    json::Value sets = json::Value::object();
    for (const ClosureSetResult& s : r.sets) {
        json::Value o = json::Value::object();
        o["kind"] = s.set.kind;
        o["g0"] = s.set.g0;
        o["phi_max"] = number(s.set.phi_max);
        o["note"] = s.set.note;
        o["T0"] = s.T0;
        o["j0"] = s.j0;
        json::Value& st = o["stability"];
        st["growth_at_lambda"] = number(s.growth_at_lambda);
        st["stable_all_k"] = s.stable_all_k;
        st["lambda_critical"] = s.lambda_critical ? json::Value(*s.lambda_critical) : json::Value();
        st["predicts_instability"] = s.predicts_instability;
        st["dem_shows_wave"] = r.dem.present;
        st["well_posed"] = s.well_posed;
        st["ill_posed_r_min"] = number(s.ill_posed_r_min);
        st["ill_posed_r_max"] = number(s.ill_posed_r_max);
        st["message"] = s.stability_message;
        if (s.set.correction) {
            const auto& c = *s.set.correction;
            json::Value& cj = o["correction"];
            for (const auto& [name, q] :
                 {std::pair{"pressure", &c.pressure}, std::pair{"mu_s", &c.shear},
                  std::pair{"mu_b", &c.bulk}}) {
                cj[name]["compaction"]["a"] = q->compaction.a;
                cj[name]["compaction"]["b"] = q->compaction.b;
                cj[name]["dilation"]["a"] = q->dilation.a;
                cj[name]["dilation"]["b"] = q->dilation.b;
            }
            cj["eps"] = c.eps;
            cj["floor"] = c.floor;
        }
        json::Value runs = json::Value::object();
        for (const ClosedLoopRun& run : s.runs) {
            json::Value q = json::Value::object();
            q["started"] = run.started;
            q["completed"] = run.completed;
            q["failure"] = run.failure;
            q["present"] = run.wave.present;
            q["speed"] = number(run.wave.speed);
            q["amplitude"] = number(run.wave.amplitude);
            q["phi_plateau"] = number(run.wave.phi_plateau);
            q["phi_min"] = number(run.wave.phi_min);
            q["l1"] = number(run.l1);
            q["t_reached"] = run.t_reached;
            q["wall_s"] = run.wall_s;
            q["steps"] = run.steps;
            runs[run.start] = std::move(q);
        }
        o["runs"] = std::move(runs);
        sets[s.set.name] = std::move(o);
    }
    v["sets"] = std::move(sets);
    v["note"] =
        "rate-corrected sets have F(0) = 1 and F'(0) = 0: their uniform-state stability is that "
        "of the plain set with the same g0";
    return v;
}

}  // namespace bedwave::compare
