// Running a scene: each stage of [scene].stages in order, writing OUT/scene.toml,
// OUT/results.h5 and OUT/summary.json (SPEC section 6). Data written by a stage is flushed
// before the next starts, so a failure keeps everything finished so far. summary.json's
// "status" is "running" while the stages run, "failed" after a failed stage and "complete"
// when every stage finished (a restarted sweep skips the points that say "complete").
#pragma once

#include <string>
#include <vector>

#include "core/json.hpp"
#include "core/scene.hpp"

namespace bedwave::pipeline {

// Who runs the independent pieces (sweep points, DEM realizations) of one invocation.
enum class Distribution {
    Serial,  // this process, one after the other
    Mpi,     // the ranks of MPI_COMM_WORLD (started by mpirun), static round-robin
    Jobs     // local worker processes of this executable (--jobs K)
};

// How a --jobs parent starts this executable again as a worker: the same scene file and
// --set overrides, so the worker expands exactly the same points.
struct WorkerCommand {
    std::string exe;  // default: /proc/self/exe
    std::string scene_path;
    std::vector<std::string> sets;  // "key=value", as given to --set
};

struct RunOptions {
    std::string out_dir;
    bool resume = false;
    bool quiet = false;
    int jobs = 1;  // --jobs K (local worker processes); 0: not given, chosen (choose_jobs)
    std::string jobs_choice;  // why, when chosen: summary.json "jobs_choice"
    Distribution realizations = Distribution::Serial;  // how stage "dem" runs realizations
    WorkerCommand worker;
    // dem.realizations = "auto": what was chosen and why (pipeline/realizations_auto.hpp); recorded
    // in summary.json "dem.realizations_choice". Empty when the scene gave a number.
    std::string realizations_choice;
    int realizations_cores = 0;
    // --reuse DIR (sweeps): a point that is not complete in OUT is copied from a complete run of
    // the same scene (its name aside) under DIR, DIR/*/ or DIR/*/*/ before anything runs
    // (pipeline/sweep_runner.hpp, reuse_complete_runs).
    std::vector<std::string> reuse;
    // --points i,j,... (sweeps): run only these points of the sweep, in this order (the user's
    // priorities: the decisive points of a long set first); the others keep what they have and
    // are "not-selected" in sweep.json unless finished. Empty: every point, in index order.
    std::vector<long> points;
};

// True when the scene's engine is itself parallel over MPI_COMM_WORLD (tfm.integrator =
// "petsc" with a tfm stage; dem.backend = "lammps" with a dem stage). Under mpirun such a
// single-point scene runs on all ranks together, only rank 0 writing OUT.
bool scene_uses_parallel_engine(const Scene& scene);

// Runs one scene (one sweep point). Throws RunError if a stage fails; outputs so far stay.
void run_scene(const Scene& scene, const RunOptions& opt);

// Runs every point of a scene file (a [sweep] expands into OUT/<index>_<label>/..., with
// OUT/sweep.json listing every point's status; see pipeline/sweep_runner.hpp). Under mpirun or
// with opt.jobs > 1 the points (or, for one point, its DEM realizations) are distributed.
// Returns the number of failed points (each reported on stderr); the same on every rank.
int run_scene_file(const std::string& path, const std::vector<Override>& overrides,
                   const RunOptions& opt);

// The hidden roles of a --jobs parent's children (pipeline/sweep_workers.hpp): run sweep point
// `point` into OUT/<point>_<label>/ (OUT = opt.out_dir, the sweep's root), or realization
// `realization` of a single-point scene into OUT/realization_<r>/, and write the outcome to
// `record` for the parent. Returns the exit code.
struct WorkerRole {
    long point = -1;
    int realization = -1;
    std::string record;
};
int run_worker(const std::string& path, const std::vector<Override>& overrides,
               const RunOptions& opt, const WorkerRole& role);

}  // namespace bedwave::pipeline
