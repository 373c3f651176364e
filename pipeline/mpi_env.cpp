#include "pipeline/mpi_env.hpp"

#include <mpi.h>

#include <cstdlib>
#include <limits>

#include "core/errors.hpp"

namespace bedwave::pipeline {

namespace {

void finalize_mpi() {
    int fin = 0;
    MPI_Finalized(&fin);
    if (!fin) MPI_Finalize();
}

void check(int rc, const char* what) {
    if (rc != MPI_SUCCESS) throw RunError(std::string("MPI call failed: ") + what);
}

}  // namespace

bool launched_by_mpirun() {
    // OpenMPI (mpirun/mpiexec), MPICH/Hydra (PMI), Slurm's srun with PMIx.
    for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"}) {
        if (std::getenv(v) != nullptr) return true;
    }
    return false;
}

MpiWorld mpi_world() {
    static const MpiWorld world = [] {
        MpiWorld w;
        if (!launched_by_mpirun()) return w;
        int init = 0;
        MPI_Initialized(&init);
        if (!init) {
            int provided = 0;
            check(MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided),
                  "MPI_Init_thread");
            std::atexit(finalize_mpi);
        }
        w.active = true;
        MPI_Comm_rank(MPI_COMM_WORLD, &w.rank);
        MPI_Comm_size(MPI_COMM_WORLD, &w.size);
        return w;
    }();
    return world;
}

void mpi_barrier() {
    if (mpi_world().active) check(MPI_Barrier(MPI_COMM_WORLD), "MPI_Barrier");
}

std::vector<std::vector<std::uint8_t>> mpi_gather_bytes(const std::vector<std::uint8_t>& mine) {
    const MpiWorld w = mpi_world();
    if (!w.active) return {mine};
    if (mine.size() > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
        throw RunError("MPI gather: a rank's buffer exceeds 2 GiB");
    }
    const int n = static_cast<int>(mine.size());
    std::vector<int> counts(static_cast<std::size_t>(w.size), 0);
    check(MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, MPI_COMM_WORLD), "MPI_Gather");
    std::vector<int> displs(counts.size(), 0);
    long long total = 0;
    for (std::size_t i = 0; i < counts.size(); ++i) {
        displs[i] = static_cast<int>(total);
        total += counts[i];
    }
    if (total > std::numeric_limits<int>::max()) throw RunError("MPI gather: more than 2 GiB");
    std::vector<std::uint8_t> all(static_cast<std::size_t>(w.rank == 0 ? total : 0));
    check(MPI_Gatherv(mine.data(), n, MPI_BYTE, all.data(), counts.data(), displs.data(), MPI_BYTE,
                      0, MPI_COMM_WORLD),
          "MPI_Gatherv");
    std::vector<std::vector<std::uint8_t>> out;
    if (w.rank != 0) return out;
    for (std::size_t i = 0; i < counts.size(); ++i) {
        const auto b = all.begin() + displs[i];
        out.emplace_back(b, b + counts[i]);
    }
    return out;
}

int mpi_broadcast_int(int value) {
    if (mpi_world().active) check(MPI_Bcast(&value, 1, MPI_INT, 0, MPI_COMM_WORLD), "MPI_Bcast");
    return value;
}

}  // namespace bedwave::pipeline
