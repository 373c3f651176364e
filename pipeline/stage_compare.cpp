// Stage "compare": KTGM against the DEM's averaged profiles, per branch (SPEC section 5):
// /compare/... in results.h5 and "compare" in summary.json. The profiles come from this run's
// dem stage or from compare.input (any results.h5 with /dem/profiles).
// With compare.closed_loop = true it then runs the closed loop (compare/closed_loop.hpp): the
// two-fluid model with the measured and fitted closures against the DEM wave,
// /compare/closed_loop/... and summary "compare.closed_loop".
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "closures/scalar.hpp"
#include "compare/analysis.hpp"
#include "compare/closed_loop.hpp"
#include "compare/replica_errors.hpp"
#include "compare/stress_analyses.hpp"
#include "continuum/model.hpp"
#include "core/errors.hpp"
#include "pipeline/stage_impl.hpp"

namespace bedwave::pipeline {

namespace {
void stage_closed_loop(StageContext& ctx, const compare::DemProfiles& prof,
                       const compare::CompareResult& res, const std::string& input);

// dem.errors.variance_correction of the DEM run behind `input` when its results.h5 does not
// carry it (files written before the attribute): this run's summary, or the summary.json next
// to compare.input. NaN when neither has it (the bootstrap errors are then not corrected).
double dem_variance_correction(const StageContext& ctx, const std::string& input) {
    const std::string own = (ctx.out / "results.h5").string();
    json::Value other;
    const json::Value* s = &ctx.summary;
    if (input != own) {
        const auto sj = std::filesystem::path(input).parent_path() / "summary.json";
        if (!std::filesystem::exists(sj)) return std::nan("");
        other = json::parse_file(sj.string());
        s = &other;
    }
    const json::Value* v = json::find_path(*s, "dem.errors.variance_correction");
    return v && v->is_number() ? v->get<double>() : std::nan("");
}

// The DEM run's effective scene: this run's, or the one stored with compare.input (this
// run's when that file carries none).
Scene dem_scene_of(const StageContext& ctx, const std::string& input) {
    if (input == (ctx.out / "results.h5").string()) return ctx.scene;
    const std::string text = compare::read_scene_text(input);
    return text.empty() ? ctx.scene : parse_scene_string(text, {}, input + ":/scene");
}
}  // namespace

void stage_compare(StageContext& ctx) {
    const std::string own = (ctx.out / "results.h5").string();
    const std::string input = ctx.scene.compare.input.empty() ? own : ctx.scene.compare.input;
    compare::DemProfiles prof;
    std::vector<compare::DemProfiles> replicas;
    double variance_correction = std::nan("");
    compare::CompareOptions opt;
    {
        // HDF5 refuses a second handle on a file open for writing: close ours while reading.
        const bool same = input == own;
        if (same) ctx.results.close();
        prof = compare::read_dem_profiles(input);
        replicas = compare::read_dem_replicas(input);
        variance_correction = compare::read_replica_variance_correction(input);
        opt = compare::options_from_scene(ctx.scene);
        if (!ctx.scene.compare.input.empty()) {
            // The DEM's own restitution: the comparison is of that DEM run.
            opt.restitution = compare::options_from_results(input).restitution;
        }
        if (same) ctx.results.open(own, H5Mode::ReadWrite);
    }
    compare::CompareResult res;
    try {
        res = compare::analyse(prof, opt);
    } catch (const closures::DomainError& e) {
        throw InputError("compare.g0_models", "", std::string("known g0 models: ") + e.what());
    }
    compare::write_compare(ctx.results, res);
    json::Value summary = compare::compare_summary(res);
    // Standard errors of every number above: the same analysis on each leave-one-block-out
    // replica of the DEM profiles (compare/replica_errors.hpp). Files without replicas (older
    // runs, a single block) get no "sem".
    if (!replicas.empty()) {
        if (!std::isfinite(variance_correction))
            variance_correction = dem_variance_correction(ctx, input);
        if (!ctx.opt.quiet)
            std::fprintf(stderr, "compare: standard errors from %zu bootstrap resamples\n",
                         replicas.size());
        const compare::CompareErrors err =
            compare::compare_errors(summary, replicas, opt, variance_correction);
        compare::write_compare_sem(ctx.results, res, err);
        summary["sem"] = err.sem;
        summary["errors"] = compare::compare_errors_json(err);
    }
    // The appendix's normal-stress analyses and the tensile strength of a cohesive bed
    // (compare/stress_analyses.hpp), each number with its error from the same replicas.
    {
        const compare::StressOptions sopt = compare::stress_options(dem_scene_of(ctx, input), opt);
        const compare::StressAnalyses sa = compare::analyse_stresses(prof, sopt);
        compare::StressErrors serr;
        if (!replicas.empty())
            serr = compare::stress_errors(sa, replicas, sopt, variance_correction);
        compare::write_stress_analyses(ctx.results, sa, replicas.empty() ? nullptr : &serr);
        const json::Value stresses = compare::stress_summary(sa, serr.sem);
        for (const auto& [k, v] : stresses.items()) summary[k] = v;
    }
    ctx.results.flush();
    ctx.summary["compare"] = std::move(summary);
    ctx.summary["compare"]["input"] = input;
    if (ctx.scene.compare.closed_loop) stage_closed_loop(ctx, prof, res, input);
}

namespace {
void stage_closed_loop(StageContext& ctx, const compare::DemProfiles& prof,
                       const compare::CompareResult& res, const std::string& input) {
    // The DEM scene: this run's, or the one stored with compare.input (its phi_avg, St, e,
    // box); its summary.json (wave numbers, U_s) next to that results.h5 when there is one.
    const std::string own = (ctx.out / "results.h5").string();
    Scene dem_scene = dem_scene_of(ctx, input);
    json::Value dem_summary;
    const json::Value* dem = json::find(ctx.summary, "dem");
    if (input != own) {
        const auto sj = std::filesystem::path(input).parent_path() / "summary.json";
        dem = nullptr;
        if (std::filesystem::exists(sj)) {
            dem_summary = json::parse_file(sj.string());
            dem = json::find(dem_summary, "dem");
        }
    }
    dem_scene.tfm.model = "ktgm";  // the closed loop is of the KTGM closures
    continuum::TfmParams base;
    try {
        base = continuum::TfmParams::from_scene(dem_scene);
    } catch (const closures::DomainError& e) {
        throw InputError("compare.closed_loop", "true",
                         std::string("a DEM scene the two-fluid model accepts: ") + e.what());
    }
    const compare::DemWave wave = compare::dem_wave_from(prof, dem, dem_scene.box.size[2]);
    compare::ClosedLoopOptions opt = compare::ClosedLoopOptions::from_scene(ctx.scene);
    opt.quiet = true;  // many short runs: one line per run instead of progress bars
    opt.verbose = !ctx.opt.quiet;
    const auto sets = compare::closure_sets(&res, ctx.scene.compare.g0_models, opt);
    if (!ctx.opt.quiet)
        std::fprintf(stderr, "compare: closed loop, %zu closure sets x 2 two-fluid runs\n",
                     sets.size());
    const compare::ClosedLoopResult cl = compare::run_closed_loop(base, wave, sets, opt);
    compare::write_closed_loop(ctx.results, cl);
    ctx.results.flush();
    ctx.summary["compare"]["closed_loop"] = compare::closed_loop_summary(cl);
}

}  // namespace

}  // namespace bedwave::pipeline
