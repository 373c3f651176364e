#include "pipeline/stages.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <thread>

#include "continuum/petsc_integrator.hpp"
#include "core/errors.hpp"
#include "core/version.hpp"
#include "dem_lammps/lammps_backend.hpp"
#include "pipeline/headline.hpp"
#include "pipeline/mpi_env.hpp"
#include "pipeline/realizations_auto.hpp"
#include "pipeline/stage_impl.hpp"
#include "pipeline/sweep_realizations.hpp"
#include "pipeline/sweep_runner.hpp"
#include "pipeline/tfm_work_precision.hpp"

namespace bedwave::pipeline {

namespace fs = std::filesystem;

namespace {

bool has_stage(const Scene& s, const std::string& name) {
    return std::find(s.scene.stages.begin(), s.scene.stages.end(), name) != s.scene.stages.end();
}

bool distributes_realizations(const Scene& s) {
    return has_stage(s, "dem") && s.dem.realizations > 1;
}

// OUT: --out, or runs/<scene name without the sweep suffix>.
std::string output_root(const std::vector<SweepPoint>& points, const RunOptions& opt) {
    if (!opt.out_dir.empty()) return opt.out_dir;
    const std::string& name = points.front().scene.scene.name;
    return (fs::path("runs") / sanitize_name(name.substr(0, name.find('[')))).string();
}

// Runs the scene and returns 1 on a failure (reported on stderr), 0 otherwise.
int run_reporting(const Scene& scene, const RunOptions& o) {
    try {
        run_scene(scene, o);
        if (!o.quiet) {
            const std::string h = headline(o.out_dir);
            if (!h.empty())
                std::printf("bedwave: %s -> %s\n%s", scene.scene.name.c_str(), o.out_dir.c_str(),
                            h.c_str());
        }
        return 0;
    } catch (const RunError& e) {
        std::fprintf(stderr, "bedwave: run failed (%s): %s\n", o.out_dir.c_str(), e.what());
        return 1;
    }
}

// A single-point scene under mpirun with more than one rank.
int run_single_mpi(const Scene& scene, RunOptions opt, const MpiWorld& w) {
    if (scene_uses_parallel_engine(scene)) {
        // The engine shares the work over all ranks; only rank 0 writes OUT. The others write
        // to a scratch directory, so no file is written twice.
        if (w.rank == 0) return run_reporting(scene, opt);
        const fs::path scratch =
            fs::temp_directory_path() /
            ("bedwave_rank" + std::to_string(w.rank) + "_" + std::to_string(::getpid()));
        opt.out_dir = scratch.string();
        const int failed = run_reporting(scene, opt);
        std::error_code ec;
        fs::remove_all(scratch, ec);  // rank 0 has the outputs
        return failed;
    }
    // Rank 0's exception is rethrown only after the collectives, so no rank waits forever.
    int failed = 0;
    std::exception_ptr err;
    if (distributes_realizations(scene)) {
        // Realization r on rank r % size, gathered to rank 0, which writes as the serial path.
        opt.realizations = Distribution::Mpi;
        if (w.rank == 0) {
            try {
                failed = run_reporting(scene, opt);
            } catch (...) {
                err = std::current_exception();
                failed = 1;
            }
            join_mpi_realizations_if_missed();
        } else {
            (void)run_realizations(scene, opt.out_dir, opt);
        }
    } else if (w.rank == 0) {
        // Nothing to share: rank 0 runs the scene, the other ranks wait for its exit status.
        try {
            failed = run_reporting(scene, opt);
        } catch (...) {
            err = std::current_exception();
            failed = 1;
        }
    }
    failed = mpi_broadcast_int(failed);
    if (err) std::rethrow_exception(err);
    return failed;
}

}  // namespace

bool scene_uses_parallel_engine(const Scene& scene) {
    return (has_stage(scene, "tfm") && scene.tfm.integrator == "petsc") ||
           (has_stage(scene, "dem") && scene.dem.backend == "lammps");
}

namespace {

// Re-analysis in place: compare.input is OUT/results.h5 (e.g. `--set 'scene.stages=["compare",
// "report"]' --set compare.input=OUT/results.h5 -o OUT` on a finished DEM run). The earlier
// run's summary keys of the stages not run again (dem, tfm) and their wall times are kept, and
// its scene.toml is kept as scene_<first earlier stage>.toml, so the directory still describes
// how its data were made.
bool reanalysis_in_place(const Scene& scene, const fs::path& out) {
    std::error_code ec;
    return !scene.compare.input.empty() && fs::exists(out / "results.h5") &&
           fs::exists(scene.compare.input) &&
           fs::equivalent(scene.compare.input, out / "results.h5", ec);
}

json::Value earlier_summary_to_keep(const Scene& scene, const fs::path& out) {
    json::Value keep = json::Value::object();
    if (!fs::exists(out / "summary.json")) return keep;
    json::Value old;
    try {
        old = json::parse_file((out / "summary.json").string());
    } catch (const std::exception&) {
        return keep;  // unreadable: nothing to keep
    }
    if (!old.is_object()) return keep;
    const auto runs = [&](const std::string& st) { return has_stage(scene, st); };
    const bool tfm_again = runs("tfm") || runs("stability") || runs("continuation");
    if (json::find(old, "dem") && !runs("dem")) keep["dem"] = old.at("dem");
    if (json::find(old, "tfm") && !tfm_again) keep["tfm"] = old.at("tfm");
    if (const json::Value* w = json::find(old, "stage_wall_s"); w && w->is_object()) {
        for (const auto& [st, v] : w->items()) {
            if (!runs(st)) keep["stage_wall_s"][st] = v;
        }
    }
    if (const json::Value* st = json::find(old, "stages")) keep["earlier_stages"] = *st;
    return keep;
}

}  // namespace

void run_scene(const Scene& scene, const RunOptions& opt) {
    const fs::path out = opt.out_dir;
    fs::create_directories(out);
    json::Value kept = json::Value::object();
    // (With --resume too: a compare-only run has nothing to resume, and dropping the earlier
    // stages' summary would lose the DEM's numbers.)
    if (reanalysis_in_place(scene, out)) {
        kept = earlier_summary_to_keep(scene, out);
        if (fs::exists(out / "scene.toml") && json::find(kept, "earlier_stages")) {
            const auto& es = kept.at("earlier_stages");
            const std::string first = es.is_array() && !es.empty() && es.front().is_string()
                                          ? es.front().get<std::string>()
                                          : std::string("earlier");
            const fs::path keep_as = out / ("scene_" + first + ".toml");
            if (!fs::exists(keep_as)) fs::copy_file(out / "scene.toml", keep_as);
        }
    }
    write_text_atomic(out / "scene.toml", write_scene_toml(scene));

    StageContext ctx{scene, opt, out, json::Value::object(), {}, {}};
    if (opt.resume && fs::exists(out / "summary.json")) {
        try {
            const json::Value old = json::parse_file((out / "summary.json").string());
            if (const json::Value* c = json::find_path(old, "dem.realizations_choice"))
                ctx.earlier_realizations_choice = *c;
        } catch (const std::exception&) {  // unreadable: nothing to keep
        }
    }
    for (const auto& [k, v] : kept.items()) ctx.summary[k] = v;
    ctx.summary["scene"] = scene.scene.name;
    ctx.summary["version"] = version();
    ctx.summary["stages"] = json::Value::array();
    for (const auto& st : scene.scene.stages) ctx.summary["stages"].push_back(st);
    ctx.summary["status"] = "running";
    if (!opt.jobs_choice.empty()) {
        ctx.summary["jobs_choice"]["mode"] = "auto";
        ctx.summary["jobs_choice"]["jobs"] = opt.jobs;
        ctx.summary["jobs_choice"]["reason"] = opt.jobs_choice;
    }
    auto flush_summary = [&] {
        write_text_atomic(out / "summary.json", json::dump(ctx.summary) + "\n");
    };
    flush_summary();
    // PETSc initialises MPI, and OpenMPI's singleton start forks a helper process that inherits
    // every open file descriptor, with HDF5's lock on results.h5: the report stage could then
    // not reopen the file after closing it ("H5Fopen failed"). So PETSc starts before the file
    // is open. The LAMMPS backend initialises MPI the same way (cases/paper/raytraced.toml with
    // dem.backend = "lammps" failed in its report stage before).
    if (tfm_stage_runs_petsc(scene)) continuum::petsc_ensure_initialized();
    if (has_stage(scene, "dem") && scene.dem.backend == "lammps") dem::lammps_prepare_mpi();
    ctx.open_results();
    for (const auto& st : scene.scene.stages) {
        const auto t0 = std::chrono::steady_clock::now();
        try {
            run_stage(st, ctx);
        } catch (const RunError& e) {
            ctx.summary["status"] = "failed";
            ctx.summary["failed_stage"] = st;
            ctx.summary["failure"] = e.what();
            flush_summary();
            throw RunError("stage '" + st + "': " + e.what());
        } catch (const InputError& e) {
            // Found only at run time (e.g. too few cells per rank): still a failed run.
            ctx.summary["status"] = "failed";
            ctx.summary["failed_stage"] = st;
            ctx.summary["failure"] = e.what();
            flush_summary();
            throw;
        }
        const double wall =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        ctx.summary["stage_wall_s"][st] = wall;
        flush_summary();
    }
    // Written last: a restarted sweep skips exactly the points whose every stage finished.
    ctx.summary["status"] = "complete";
    flush_summary();
}

int run_scene_file(const std::string& path, const std::vector<Override>& overrides,
                   const RunOptions& opt_in) {
    RunOptions opt = opt_in;
    if (opt.worker.scene_path.empty()) opt.worker.scene_path = path;
    auto points = expand_sweep_file(path, overrides);  // validates every point first
    const std::string base = output_root(points, opt);
    const MpiWorld w = mpi_world();
    // --jobs not given: chosen below (choose_jobs) once the pieces of work are known.
    const bool jobs_chosen = opt.jobs == 0;
    if (jobs_chosen) opt.jobs = 1;
    auto choose_jobs_here = [&](const std::vector<SweepPoint>& pts) {
        if (!jobs_chosen || w.active) return;
        const JobsChoice jc = choose_jobs(pts, std::max(1u, std::thread::hardware_concurrency()));
        if (jc.jobs <= opt.jobs) return;
        opt.jobs = jc.jobs;
        opt.jobs_choice = jc.reason;
        if (!opt.quiet)
            std::fprintf(stderr, "bedwave: --jobs %d: %s\n", jc.jobs, jc.reason.c_str());
    };
    // dem.realizations = "auto" decided (c, on `cores`): recorded, logged, and its pieces side
    // by side unless --jobs was given, which wins (and the reason then says so).
    auto adopt_realizations = [&](const RealizationsChoice& c, unsigned cores) {
        opt.realizations_choice = c.reason;
        if (!jobs_chosen && !w.active && c.jobs > opt.jobs)
            opt.realizations_choice += " (--jobs " + std::to_string(opt.jobs) + " given: " +
                                       (opt.jobs == 1 ? std::string("one after the other")
                                                      : std::to_string(opt.jobs) + " at a time") +
                                       ")";
        if (!w.active && jobs_chosen) opt.jobs = std::max(opt.jobs, c.jobs);
        opt.realizations_cores = static_cast<int>(cores);
        if (!opt.quiet)
            std::fprintf(stderr, "bedwave: dem.realizations = auto: %s\n",
                         opt.realizations_choice.c_str());
    };
    if (w.active && opt.jobs > 1) {
        throw InputError("--jobs", std::to_string(opt.jobs),
                         "1 under mpirun (the MPI ranks are the workers)");
    }
    if (w.rank > 0) opt.quiet = true;
    if (points.size() < 2 && !opt.points.empty()) {
        throw InputError("--points", std::to_string(opt.points.front()),
                         "nothing: this scene has no [sweep] (one run)");
    }

    if (points.size() > 1) {
        // dem.realizations = "auto" per point; its cores go to points side by side.
        const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
        const RealizationsChoice c =
            resolve_sweep_realizations(points, cores, w.active ? w.size : 1);
        if (c.realizations > 0) adopt_realizations(c, cores);
        choose_jobs_here(points);
        Distribution how = Distribution::Serial;
        if (w.active && w.size > 1) {
            how = Distribution::Mpi;
            // Each point runs on one rank: a PETSc integrator must not span the ranks.
            const bool petsc = std::any_of(points.begin(), points.end(), [](const SweepPoint& p) {
                return has_stage(p.scene, "tfm") && p.scene.tfm.integrator == "petsc";
            });
            if (petsc) continuum::petsc_use_comm_self();
            // PARTIAL: dem.backend = "lammps" points would still start LAMMPS on
            // MPI_COMM_WORLD; refuse rather than deadlock until that backend takes a comm.
            for (const auto& p : points) {
                if (has_stage(p.scene, "dem") && p.scene.dem.backend == "lammps") {
                    throw InputError("dem.backend", "\"lammps\"",
                                     "\"native\" in a sweep under mpirun (a LAMMPS sweep: run "
                                     "it without mpirun, with --jobs, or point by point)");
                }
            }
        } else if (opt.jobs > 1) {
            how = Distribution::Jobs;
        }
        return run_sweep(points, base, opt, how);
    }

    if (points.front().scene.dem.realizations_auto && has_stage(points.front().scene, "dem")) {
        // dem.realizations = "auto": decide once here, then run the scene as if the number had
        // been given (the workers and the written scene see the same number).
        const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
        const RealizationsChoice c =
            choose_realizations(points.front().scene, cores, w.active ? w.size : 1);
        std::vector<Override> ov = overrides;
        std::vector<std::string> sets = {"dem.realizations=" + std::to_string(c.realizations)};
        if (c.one_thread) sets.emplace_back("dem.threads=1");
        for (const auto& s : sets) {
            ov.push_back(parse_override(s));
            opt.worker.sets.push_back(s);
        }
        adopt_realizations(c, cores);
        points = expand_sweep_file(path, ov);
    }
    const Scene& scene = points.front().scene;
    opt.out_dir = base;
    if (distributes_realizations(scene)) choose_jobs_here(points);
    if (w.active && w.size > 1) return run_single_mpi(scene, opt, w);
    if (opt.jobs > 1 && distributes_realizations(scene)) opt.realizations = Distribution::Jobs;
    return run_reporting(scene, opt);
}

int run_worker(const std::string& path, const std::vector<Override>& overrides,
               const RunOptions& opt, const WorkerRole& role) {
    if (role.record.empty()) throw InputError("--worker-record", "(missing)", "a file path");
    auto points = expand_sweep_file(path, overrides);
    if (role.point >= 0) {
        // The parent's choice for "auto", made again the same way (same machine, same rule).
        RunOptions wopt = opt;
        const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
        const RealizationsChoice c = resolve_sweep_realizations(points, cores, 1);
        if (c.realizations > 0) {
            wopt.realizations_choice = c.reason;
            wopt.realizations_cores = static_cast<int>(cores);
        }
        return point_worker_main(points, static_cast<std::size_t>(role.point), opt.out_dir, wopt,
                                 role.record);
    }
    if (points.size() != 1) {
        throw InputError("--worker-realization", std::to_string(role.realization),
                         "only for a single-point scene (a sweep distributes its points)");
    }
    return realization_worker_main(points.front().scene, role.realization, opt, role.record);
}

}  // namespace bedwave::pipeline
