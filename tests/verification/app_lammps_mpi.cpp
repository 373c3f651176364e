// The LAMMPS backend on 2 MPI ranks equals it on 1 rank, statistically (issue 7). Run by
// tests/lammps.cmake as `mpiexec -n 2 test_app_lammps_mpi`; without a launcher it skips.
//
// Both ranks run the small 1D-TW scene on one 2-rank LAMMPS instance (MPI_COMM_WORLD); then
// rank 0 runs it alone (LammpsRanks::Self) while rank 1 waits. The two runs start from the same
// particles and apply the same forces, but the MPI reductions of the gas sums and LAMMPS's
// per-rank force accumulation add in another order: the trajectories differ by round-off,
// which the chaotic dynamics amplifies within a few time units. Hence: the first snapshot
// agrees to 1e-6 (round-off not yet amplified), the window statistics within their errors.
#include <gtest/gtest.h>
#include <mpi.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include <unistd.h>

#include "../unit/app_lammps_test_util.hpp"
#include "core/errors.hpp"
#include "dem_lammps/lammps_backend.hpp"

using namespace bedwave;
using namespace bedwave::lammps_test;

TEST(LammpsMpi, TwoRanksAgreeWithOneRank) {
    if (!dem::lammps_backend_available()) GTEST_SKIP() << "built without LAMMPS";
    const char* size_env = std::getenv("OMPI_COMM_WORLD_SIZE");
    if (size_env == nullptr || std::atoi(size_env) != 2)
        GTEST_SKIP() << "needs mpiexec -n 2 (registered as app_lammps_mpi2)";
    Scene s = small_tw_scene(10.0, 30.0);
    s.dem.backend = "lammps";
    dem::DemRunIo io;
    io.quiet = true;
    RecordingSink sink2;
    const auto two = dem::run_dem_lammps(s, io, &sink2, dem::LammpsRanks::World);
    int rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    // Every rank got the full snapshots and the same box statistics.
    EXPECT_EQ(two.particles, 81);
    double t_last = two.timeseries.temperature.back(), t_root = t_last;
    MPI_Bcast(&t_root, 1, MPI_DOUBLE, 0, MPI_COMM_WORLD);
    EXPECT_EQ(t_last, t_root);
    for (double v : sink2.mean_v_) EXPECT_LT(v, 1e-9);  // momentum, as on one rank
    if (rank == 0) {
        RecordingSink sink1;
        const auto one = dem::run_dem_lammps(s, io, &sink1, dem::LammpsRanks::Self);
        ASSERT_EQ(one.timeseries.t.size(), two.timeseries.t.size());
        EXPECT_EQ(one.steps, two.steps);
        EXPECT_NEAR(one.timeseries.temperature[0], two.timeseries.temperature[0],
                    1e-6 * one.timeseries.temperature[0]);
        EXPECT_NEAR(one.timeseries.superficial_velocity[0], two.timeseries.superficial_velocity[0],
                    1e-6 * one.timeseries.superficial_velocity[0]);
        const auto& a = one.timeseries;
        const auto& b = two.timeseries;
        auto window = [](const std::vector<double>& x) {
            return std::vector<double>(x.begin() + 20, x.end());
        };
        struct Q {
            const char* name;
            const std::vector<double>& x1;
            const std::vector<double>& x2;
            double floor;
        };
        // Blocks of 5 time units (see app_lammps_crossval.cpp); 4 combined standard errors
        // plus a floor for block errors underestimated with 6 blocks.
        for (const Q& q :
             {Q{"temperature", a.temperature, b.temperature, 0.05},
              Q{"superficial_velocity", a.superficial_velocity, b.superficial_velocity, 0.005},
              Q{"pressure", a.pressure, b.pressure, 0.05}}) {
            const MeanError m1 = block_mean(window(q.x1), 0, 6),
                            m2 = block_mean(window(q.x2), 0, 6);
            std::printf("%-22s 1 rank %.6g +- %.2g   2 ranks %.6g +- %.2g\n", q.name, m1.mean,
                        m1.error, m2.mean, m2.error);
            EXPECT_LE(std::fabs(m1.mean - m2.mean),
                      4.0 * std::hypot(m1.error, m2.error) + q.floor * std::fabs(m1.mean))
                << q.name;
        }
        std::printf("particle-steps/s: 1 rank %.3g, 2 ranks %.3g\n", one.particle_steps_per_s,
                    two.particle_steps_per_s);
    }
    MPI_Barrier(MPI_COMM_WORLD);
}

TEST(LammpsMpi, RestartEqualsContinuousOnTwoRanks) {
    // Restart equals continuous on 2 ranks (issue 17), bit for bit: a 2-rank run stopped by
    // SIGTERM on rank 0 inside a snapshot interval (the stop reaches rank 1 through the driver's
    // reduction) writes one checkpoint (rank 0's: LAMMPS's write_restart gathers the atoms of
    // both ranks), and the 2-rank run resumed from it (rank 0 reads it and broadcasts it;
    // read_restart deals the atoms out again) ends exactly as the uninterrupted 2-rank run, on
    // every rank. A resume on another rank count is refused by name.
    if (!dem::lammps_backend_available()) GTEST_SKIP() << "built without LAMMPS";
    const char* size_env = std::getenv("OMPI_COMM_WORLD_SIZE");
    if (size_env == nullptr || std::atoi(size_env) != 2)
        GTEST_SKIP() << "needs mpiexec -n 2 (registered as app_lammps_mpi2)";
    Scene s = small_tw_scene(1.0, 2.0);
    s.dem.backend = "lammps";
    dem::DemRunIo none;
    none.quiet = true;
    TrajectorySink cont_sink;
    const auto cont = dem::run_dem_lammps(s, none, &cont_sink, dem::LammpsRanks::World);
    ASSERT_TRUE(cont.completed);
    ASSERT_EQ(cont_sink.records.size(), 14u);

    // (MPI is initialised by the first LAMMPS instance.)
    int rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    long long tag = static_cast<long long>(::getpid());
    MPI_Bcast(&tag, 1, MPI_LONG_LONG, 0, MPI_COMM_WORLD);
    const auto dir = std::filesystem::temp_directory_path() /
                     ("bedwave_lammps_mpi_restart_" + std::to_string(tag));
    if (rank == 0) std::filesystem::remove_all(dir);
    MPI_Barrier(MPI_COMM_WORLD);

    dem::DemRunIo io = none;
    io.output_dir = dir.string();  // the same on both ranks: only rank 0 writes
    TrajectorySink first_sink(6, rank == 0);
    const auto first = dem::run_dem_lammps(s, io, &first_sink, dem::LammpsRanks::World);
    EXPECT_FALSE(first.completed);
    EXPECT_EQ(first.checkpoint_written, rank == 0);  // rank 0's is the one
    ASSERT_EQ(first_sink.records.size(), 6u);
    io.resume = true;
    TrajectorySink rest_sink;
    const auto rest = dem::run_dem_lammps(s, io, &rest_sink, dem::LammpsRanks::World);
    ASSERT_TRUE(rest.completed);
    ASSERT_EQ(rest_sink.records.size(), 8u);
    const std::string what = "2 ranks, rank " + std::to_string(rank);
    expect_same_trajectory(cont_sink, rest_sink, what.c_str());
    expect_same_result(rest, cont, what.c_str());

    if (rank == 0) {
        // The same checkpoint on 1 rank: another rank count, refused before any stepping.
        TrajectorySink one_sink;
        try {
            (void)dem::run_dem_lammps(s, io, &one_sink, dem::LammpsRanks::Self);
            ADD_FAILURE() << "a 2-rank checkpoint resumed on 1 rank";
        } catch (const RunError& e) {
            EXPECT_NE(std::string(e.what()).find("MPI rank count"), std::string::npos) << e.what();
        }
        EXPECT_TRUE(one_sink.records.empty());
        std::filesystem::remove_all(dir);
    }
    MPI_Barrier(MPI_COMM_WORLD);
}
