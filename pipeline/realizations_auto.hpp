// dem.realizations = "auto": how many independent realizations to run side by side.
//
// On this project's 2-core machine two threads give 1.0x on the 1513-particle box, 1.15x at
// 3000, 1.3-1.5x at 6000-24000 and 2.4x at 97000 particles (docs/performance.md), while two
// realizations on two cores give about 2x the results per wall hour. So below
// kThreadsPayParticles the cores go to realizations (one thread each, as worker processes),
// which halves the squared standard error at no extra wall time; above it one realization uses
// the threads. The choice is logged on stderr and recorded in summary.json.
#pragma once

#include <string>
#include <vector>

#include "core/scene.hpp"

namespace bedwave::pipeline {

inline constexpr long long kThreadsPayParticles = 20000;
inline constexpr int kMaxAutoRealizations = 8;

struct RealizationsChoice {
    int realizations = 1;
    int jobs = 1;             // worker processes side by side
    bool one_thread = false;  // each realization on one thread (dem.threads = 1)
    std::string reason;
};

// `cores`: the machine's cores (std::thread::hardware_concurrency); `mpi`: under mpirun with
// more than one rank (the ranks are then the workers: one realization per rank).
RealizationsChoice choose_realizations(const Scene& scene, unsigned cores, int mpi_ranks);

// dem.realizations = "auto" in a sweep: every point with a DEM stage and "auto" gets the choice
// for its own particle count, written into its scene (dem.realizations = R, "auto" cleared,
// dem.threads = 1 when one thread each), so that the --jobs parent, its workers and the
// written scenes all see the same numbers. The returned choice is the sweep's: jobs = the most
// any point wants (the points then run side by side, each its realizations one after the
// other: the same cores, the same results per hour), realizations the most any point got, the
// reasons joined. Under mpirun (mpi_ranks > 1) each point runs on one rank and gets 1
// realization, said so. Points without "auto" are untouched; none with it: realizations 0.
RealizationsChoice resolve_sweep_realizations(std::vector<SweepPoint>& points, unsigned cores,
                                              int mpi_ranks);

// --jobs not given ("auto", issue 17 item 2): how many local worker processes a run starts.
// Independent pieces (the sweep points, or one scene's dem.realizations) run side by side, one
// per core, when every DEM piece would run on one thread anyway (dem.threads = 1, or 0 with
// fewer than 2 x 1000 particles: the engine's own rule, dem/engine.cpp), since two threads do
// not pay on such boxes and two processes do (1.78x results per hour on the vfs 0.44 point).
// Otherwise, and for the LAMMPS backend, one piece at a time. Who runs a piece never changes its
// numbers (docs/scaleout.md), so this is a choice of speed only. `pieces`: the sweep points, or
// the realizations of one scene.
struct JobsChoice {
    int jobs = 1;
    std::string reason;
};
JobsChoice choose_jobs(const std::vector<SweepPoint>& points, unsigned cores);

}  // namespace bedwave::pipeline
