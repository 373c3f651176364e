// Throughput of the LAMMPS backend vs the native engine (docs/lammps_backend.md). Not a test:
// the benchmark is DISABLED_ and runs only when asked for, e.g.
//   BEDWAVE_BENCH_BOX=10,10,18 BEDWAVE_BENCH_STEPS=2000 BEDWAVE_BENCH_THREADS=1
//     test_app_lammps_bench --gtest_also_run_disabled_tests   (environment, then the command)
//   mpiexec -n 2 test_app_lammps_bench --gtest_also_run_disabled_tests   (LAMMPS on 2 ranks)
// Scene: the 1D-TW scene (phi 0.44, St 55, e 0.9, mu 0.1, k_n 2e5, dt = 0.02 t_c, gas and
// gravity), random start; particle-steps per wall second of the stepping only (the native
// driver's and the LAMMPS `run` commands' time; LAMMPS's includes its neighbour setup and the
// gas callback with its MPI reductions).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>

#include "dem/run.hpp"
#include "dem_lammps/lammps_backend.hpp"

using namespace bedwave;

namespace {
std::string env_or(const char* name, const char* fallback) {
    const char* v = std::getenv(name);
    return v ? v : fallback;
}
}  // namespace

TEST(LammpsBench, DISABLED_ParticleStepsPerSecond) {
    if (!dem::lammps_backend_available()) GTEST_SKIP() << "built without LAMMPS";
    std::string box = env_or("BEDWAVE_BENCH_BOX", "10,10,18");
    const long long steps = std::atoll(env_or("BEDWAVE_BENCH_STEPS", "2000").c_str());
    const int threads = std::atoi(env_or("BEDWAVE_BENCH_THREADS", "1").c_str());
    const char* ranks_env = std::getenv("OMPI_COMM_WORLD_SIZE");
    const int ranks = ranks_env ? std::atoi(ranks_env) : 1;
    const int rank =
        std::getenv("OMPI_COMM_WORLD_RANK") ? std::atoi(std::getenv("OMPI_COMM_WORLD_RANK")) : 0;
    // dt from the scene's collision time (k_n 2e5, e 0.9): t_average = steps dt.
    Scene s0 = parse_scene_string("[scene]\nstages = [\"dem\"]\n[box]\nsize = [" + box + "]\n");
    const double dt = s0.derived.dt;
    std::ostringstream toml;
    toml.precision(17);
    toml << "[scene]\nstages = [\"dem\"]\n[box]\nsize = [" << box << "]\nphi_avg = 0.44\n"
         << "[dem]\nt_spinup = 0\nt_average = " << static_cast<double>(steps) * dt
         << "\nsnapshot_interval = " << static_cast<double>(steps) * dt
         << "\ncheckpoint_interval = 0\nthreads = " << threads << "\n";
    Scene s = parse_scene_string(toml.str());
    dem::DemRunIo io;
    io.quiet = true;
    s.dem.backend = "lammps";
    const auto l = dem::run_dem_lammps(s, io, nullptr);
    if (rank == 0) {
        std::printf("box %s N %lld steps %lld: LAMMPS on %d rank(s) %.4g particle-steps/s\n",
                    box.c_str(), l.particles, l.steps, ranks, l.particle_steps_per_s);
    }
    if (ranks == 1) {
        s.dem.backend = "native";
        const auto n = dem::run_dem(s, io, nullptr);
        std::printf("box %s N %lld steps %lld: native on %d thread(s) %.4g particle-steps/s\n",
                    box.c_str(), n.particles, n.steps, threads, n.particle_steps_per_s);
        std::printf("ratio native/LAMMPS %.3g\n", n.particle_steps_per_s / l.particle_steps_per_s);
    }
}
