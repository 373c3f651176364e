// Local worker processes for `bedwave run SCENE --jobs K` (issue 7): the parent starts this
// executable again per task (posix_spawn: a fresh process, so each worker has its own OpenMP
// pool and its own PETSc/MPI singleton, never threads sharing one process) with the same
// scene file and --set overrides plus a hidden worker option, keeping at most K alive.
#pragma once

#include <signal.h>

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "pipeline/stages.hpp"

namespace bedwave::pipeline {

// argv of a worker up to (not including) its worker options:
// EXE -q run SCENE --out OUT [--set k=v]... [--resume].
std::vector<std::string> worker_argv(const RunOptions& opt, const std::string& out_dir);

struct WorkerExit {
    std::size_t task = 0;  // index into the task list
    int slot = 0;          // 0..jobs-1: which of the K concurrent workers ran it
    int status = 0;        // exit code, or 128 + signal number when killed by a signal
    double wall_s = 0.0;
};

// Runs common_argv + tasks[i] for every i, in order, at most `jobs` at a time; on_exit is
// called in the parent as each process ends (any order). After a stop signal (StopGuard) no
// further task starts and the running ones get the signal; returns the number of tasks that
// never started. Throws RunError if a process cannot be started (after waiting for the ones
// already running).
std::size_t run_worker_pool(const std::vector<std::string>& common_argv,
                            const std::vector<std::vector<std::string>>& tasks, int jobs,
                            const std::function<void(const WorkerExit&)>& on_exit);

// SIGINT/SIGTERM during a sweep or an ensemble (installed for the guard's scope): no further
// point or worker is started, running workers get the signal forwarded (a DEM run then writes
// its checkpoint and stops), sweep.json is still written and the exit code is non-zero; the
// same command continues (finished points are skipped, --resume continues checkpoints).
class StopGuard {
  public:
    StopGuard();
    ~StopGuard();
    StopGuard(const StopGuard&) = delete;
    StopGuard& operator=(const StopGuard&) = delete;
    // The signal received since the guard was installed, 0 if none.
    static int signal_received();
    // Records a stop seen elsewhere (a DEM run's own handler consumed the signal).
    static void note(int sig);

  private:
    struct sigaction old_int_ {
    }, old_term_{};
};

// "exit code 3" / "killed by signal 9 (Killed)" for a WorkerExit::status.
std::string describe_exit_status(int status);

}  // namespace bedwave::pipeline
