// The tfm stage's work-precision studies: error of the final wave against run time over grids
// and over integrators and tolerances (pipeline/tfm_work_precision.hpp).
#include "pipeline/tfm_work_precision.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <exception>
#include <iterator>
#include <string>
#include <string_view>
#include <vector>

#include "compare/closed_loop.hpp"
#include "continuum/petsc_integrator.hpp"
#include "core/format.hpp"
#include "pipeline/mpi_env.hpp"

namespace bedwave::pipeline {

namespace {

// What the studies keep of one run of the scene.
struct Rerun {
    double wall = 0.0;
    long steps = 0;
    std::vector<double> phi;  // the last snapshot's
    double speed = 0.0, amplitude = 0.0;
    bool ok = false;      // completed, and ends in a wave
    std::string failure;  // why not ok
};

// no_wave: the failure when the run completes without a wave.
Rerun kept(const continuum::TfmRunResult& r, const std::string& no_wave = "no wave") {
    Rerun k;
    k.wall = r.wall_s;
    k.steps = r.stats.steps;
    k.ok = r.completed && !r.snapshots.empty() && r.wave.present;
    k.failure = !r.completed ? r.failure : (k.ok ? "" : no_wave);
    if (!r.snapshots.empty()) k.phi = r.snapshots.back().phi;
    k.speed = r.wave.speed;
    k.amplitude = r.wave.amplitude;
    return k;
}

// The scene run quietly; a failure (also a thrown one) is kept with its reason.
Rerun rerun(const Scene& s, const std::string& no_wave) {
    continuum::TfmRunOptions o;
    o.quiet = true;
    o.throw_on_failure = false;
    try {
        return kept(continuum::run_tfm(s, o), no_wave);
    } catch (const std::exception& e) {
        Rerun k;
        k.failure = e.what();
        return k;
    }
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Cell averages of pairs: a profile on n cells onto n/2 (finite volumes: conservative).
std::vector<double> restrict_half(const std::vector<double>& f) {
    std::vector<double> c(f.size() / 2);
    for (std::size_t i = 0; i < c.size(); ++i) c[i] = 0.5 * (f[2 * i] + f[2 * i + 1]);
    return c;
}

// One array of a study, the same in results.h5 (grp/name, with its units) and summary.json.
template <class T>
void put(StageContext& ctx, json::Value& js, const std::string& grp, const std::string& name,
         const std::vector<T>& v, std::string_view units) {
    ctx.results.write(grp + "/" + name, v, units);
    js[name] = v;
}

// Tolerance study: rtol and atol of each run are the scene's times these; the reference's
// times kReferenceFactor (10x below the tightest, so that its own error is about a tenth of
// the smallest error measured).
constexpr double kToleranceFactors[] = {10.0, 1.0, 0.1};
constexpr double kReferenceFactor = 0.01;

}  // namespace

bool tfm_stage_runs_petsc(const Scene& s) {
    if (!s.scene.has_stage("tfm")) return false;
    if (s.tfm.integrator == "petsc") return true;
    if (!s.tfm.work_precision || mpi_world().size > 1) return false;
    return std::any_of(s.tfm.work_precision_integrators.begin(),
                       s.tfm.work_precision_integrators.end(), [&](const std::string& label) {
                           TfmConfig t = s.tfm;
                           set_tfm_integrator(t, label);
                           return t.integrator == "petsc";
                       });
}

// The discretisation error of the stage's wave, with its cost: the scene again on cells/2 and
// cells/4 (same integrator and tolerances). d1 = phase-aligned L1 distance between the final
// phi on N and N/2 cells (the finer restricted to the coarser), d2 between N/2 and N/4; the
// observed order p = log2(d2/d1) and the Richardson estimate of the N-cell error d1/(2^p - 1).
// l1_error: each coarser grid's distance to the finest, the finest's the Richardson estimate.
// The same estimate for the speed and the amplitude. A coarse run that fails, or a p <= 0.3
// (not in the asymptotic range), leaves the estimate null and says why. The developed wave is
// an attractor, so the grids' different initial noise does not matter; the time-integration
// error (rtol) is in every number.
void tfm_grid_work_precision(StageContext& ctx, const continuum::TfmRunResult& run) {
    struct Grid {
        int cells = 0;
        Rerun r;
    };
    std::vector<Grid> g{{run.cells, kept(run)}};
    for (int n = run.cells / 2; static_cast<int>(g.size()) < 3 && n >= 16 && n % 2 == 0; n /= 2) {
        Scene s = ctx.scene;
        s.tfm.cells = n;
        g.push_back({n, rerun(s, "no wave on this grid")});
        if (!g.back().r.ok) break;
        if (run.cells % (2 * n) != 0) break;
    }
    const double L = run.params.length;
    std::vector<double> d;  // d[i]: distance between grid i and i+1
    for (std::size_t i = 0; i + 1 < g.size() && g[i].r.ok && g[i + 1].r.ok; ++i)
        d.push_back(compare::aligned_l1_distance(g[i + 1].r.phi, restrict_half(g[i].r.phi), L));
    json::Value& js = ctx.summary["tfm"]["work_precision"];
    std::vector<int> cells;
    std::vector<double> wall, err;
    for (const auto& x : g) {
        cells.push_back(x.cells);
        wall.push_back(x.r.wall);
    }
    auto order = [](double a, double b) {  // a: fine difference, b: coarse difference
        return a > 0.0 && b > 0.0 ? std::log2(b / a) : std::nan("");
    };
    auto richardson = [](double diff, double p) {
        return std::isfinite(p) && p > 0.3 ? diff / (std::pow(2.0, p) - 1.0) : std::nan("");
    };
    double p = std::nan(""), e_fine = std::nan("");
    std::string note;
    if (d.size() == 2) {
        p = order(d[0], d[1]);
        e_fine = richardson(d[0], p);
        if (!std::isfinite(e_fine))
            note = "observed order " + shortest(p) +
                   " <= 0.3: the grids are not in the asymptotic "
                   "range (or the wave is not yet developed: each grid grows from its own noise); "
                   "no Richardson estimate";
    } else {
        note = "needs three grids with a wave: ";
        for (const auto& x : g)
            if (!x.r.ok) note += std::to_string(x.cells) + " cells: " + x.r.failure + "; ";
        if (g.size() < 3) note += "too few cells to halve twice";
    }
    // Error of each grid against the finest (restricted onto it); the finest's own is the
    // Richardson estimate when there is one. This is what the work-precision figure draws.
    err.push_back(e_fine);
    for (std::size_t i = 1; i < g.size(); ++i) {
        std::vector<double> ref = g[0].r.phi;
        for (std::size_t k = 0; k < i; ++k) ref = restrict_half(ref);
        err.push_back(g[i].r.ok ? compare::aligned_l1_distance(g[i].r.phi, ref, L) : std::nan(""));
    }
    const std::string grp = "/tfm/work_precision/" + run.integrator;
    js["integrator"] = run.integrator;
    put(ctx, js, grp, "cells", cells, "1");
    put(ctx, js, grp, "wall_s", wall, "s");
    put(ctx, js, grp, "l1_error", err,
        "1 (phase-aligned L1 distance of phi to the finest grid; finest: Richardson)");
    js["l1_differences"] = d;
    js["observed_order"] = p;
    js["phi_l1_error"] = e_fine;
    const auto scalar_error = [&](double Rerun::*f) {
        if (g.size() < 3 || !g[1].r.ok || !g[2].r.ok) return std::nan("");
        const double a = std::abs(g[0].r.*f - g[1].r.*f), b = std::abs(g[1].r.*f - g[2].r.*f);
        return richardson(a, order(a, b));
    };
    js["speed_error"] = scalar_error(&Rerun::speed);
    js["amplitude_error"] = scalar_error(&Rerun::amplitude);
    if (!note.empty()) js["note"] = note;
    ctx.results.flush();
}

// The time-integration error of the stage's wave, with its cost, per integrator: on the scene's
// own grid, each label of tfm.work_precision_integrators at the scene's rtol and atol times
// kToleranceFactors, against the scene's own integrator at kReferenceFactor times them. The
// errors of the final wave: phase-aligned L1 distance of phi (as the grid study), |c - c_ref|,
// |A - A_ref|. The scene's own integrator at factor 1 is the stage's run, not run again. The
// reference is no point of the curves (its error against itself is zero by construction).
void tfm_tolerance_work_precision(StageContext& ctx, const continuum::TfmRunResult& run) {
    const Scene& scene = ctx.scene;
    const auto& labels = scene.tfm.work_precision_integrators;
    if (labels.empty()) return;
    const auto t0 = std::chrono::steady_clock::now();
    const std::string own = tfm_integrator_label(scene.tfm);
    auto scene_at = [&](const std::string& label, double factor) {
        Scene s = scene;
        set_tfm_integrator(s.tfm, label);
        s.tfm.rtol *= factor;
        s.tfm.atol *= factor;
        return s;
    };
    // PETSc runs are collective over PETSC_COMM_WORLD. Under mpirun with a serial integrator
    // only rank 0 runs this stage (pipeline/stages.cpp), and they would wait for the other ranks.
    const bool petsc_blocked = !tfm_stage_runs_petsc(scene);
    // PetscInitialize is no part of the first PETSc point's cost (run_scene has called it
    // already; this is for callers that have not).
    if (!petsc_blocked) continuum::petsc_ensure_initialized();

    const Scene ref_scene = scene_at(own, kReferenceFactor);
    const Rerun ref = rerun(ref_scene, "no wave at the reference tolerance");
    const double L = run.params.length;
    json::Value& js = ctx.summary["tfm"]["work_precision"]["tolerance"];
    js["cells"] = run.cells;
    js["rtol_factors"] =
        std::vector<double>(std::begin(kToleranceFactors), std::end(kToleranceFactors));
    json::Value& jr = js["reference"];
    jr["integrator"] = own;
    jr["rtol"] = ref_scene.tfm.rtol;
    jr["atol"] = ref_scene.tfm.atol;
    jr["wall_s"] = ref.wall;
    jr["steps"] = ref.steps;
    jr["speed"] = ref.speed;
    jr["amplitude"] = ref.amplitude;
    jr["failure"] = ref.failure;
    const std::string top = "/tfm/work_precision_tolerance";
    for (const auto& label : labels) {
        std::vector<double> rtol, atol, wall, l1, dc, da;
        std::vector<std::int64_t> steps;
        std::vector<std::string> failure;
        std::string failures;
        for (double f : kToleranceFactors) {
            const Scene s = scene_at(label, f);
            Rerun r;
            if (label == own && f == 1.0) {
                r = kept(run);
            } else if (s.tfm.rtol >= 1.0) {
                r.failure = "not run: rtol " + shortest(s.tfm.rtol) + " >= 1";
            } else if (petsc_blocked && s.tfm.integrator == "petsc") {
                r.failure = "not run: under mpirun with tfm.integrator = \"" +
                            scene.tfm.integrator +
                            "\" only rank 0 runs the stage, and PETSc needs every rank";
            } else {
                r = rerun(s, "no wave at this tolerance");
            }
            const bool both = r.ok && ref.ok;
            rtol.push_back(s.tfm.rtol);
            atol.push_back(s.tfm.atol);
            wall.push_back(r.wall);
            steps.push_back(r.steps);
            l1.push_back(both ? compare::aligned_l1_distance(r.phi, ref.phi, L) : std::nan(""));
            dc.push_back(both ? std::abs(r.speed - ref.speed) : std::nan(""));
            da.push_back(both ? std::abs(r.amplitude - ref.amplitude) : std::nan(""));
            failure.push_back(r.failure);
            if (!r.failure.empty())
                failures += "rtol " + shortest(s.tfm.rtol) + ": " + r.failure + "; ";
        }
        const std::string g = top + "/" + label;
        json::Value& ji = js["integrators"][label];
        put(ctx, ji, g, "rtol", rtol, "1");
        put(ctx, ji, g, "atol", atol, "1");
        put(ctx, ji, g, "wall_s", wall, "s");
        put(ctx, ji, g, "steps", steps, "1");
        put(ctx, ji, g, "l1_error", l1,
            "1 (phase-aligned L1 distance of the final phi to the reference run)");
        put(ctx, ji, g, "speed_error", dc, "sqrt(g d_p)");
        put(ctx, ji, g, "amplitude_error", da, "1");
        ji["failure"] = failure;
        ctx.results.set_attribute(g, "failures", failures);
    }
    ctx.results.set_attribute(top, "cells", run.cells);
    ctx.results.set_attribute(top, "reference_integrator", own);
    ctx.results.set_attribute(top, "reference_rtol", ref_scene.tfm.rtol);
    ctx.results.set_attribute(top, "reference_atol", ref_scene.tfm.atol);
    ctx.results.set_attribute(top, "reference_wall_s", ref.wall);
    ctx.results.set_attribute(top, "reference_failure", ref.failure);
    if (!ref.ok)
        js["note"] = "the reference run (" + own + " at rtol " + shortest(ref_scene.tfm.rtol) +
                     ") failed: " + ref.failure + "; no errors";
    js["stage_wall_s"] = seconds_since(t0);
    ctx.results.flush();
}

}  // namespace bedwave::pipeline
