// MPI for the command line's own work distribution (sweep points and DEM realizations over
// ranks). MPI is initialised only when the process was started by a launcher (mpirun/mpiexec:
// OpenMPI, MPICH/Hydra or PMIx environment variables); without a launcher nothing here touches
// MPI and a run behaves exactly as a plain serial run.
//
// Coexistence with PETSc (continuum/petsc_integrator.*): whoever initialises MPI first owns
// MPI_Finalize. mpi_world() initialises MPI before PETSc does, so PetscInitialize finds MPI
// running and PetscFinalize leaves it alone; the MPI_Finalize registered here with atexit runs
// after PETSc's own atexit handler (registered later, so run earlier). If PETSc initialised
// MPI first, mpi_world() only queries it and PETSc finalises.
//
// All collectives below are over MPI_COMM_WORLD and must be called by every rank.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace bedwave::pipeline {

struct MpiWorld {
    bool active = false;  // started by a launcher (MPI initialised)
    int rank = 0;
    int size = 1;
};

// True when a launcher environment variable says this process is one rank of an MPI job.
bool launched_by_mpirun();

// Initialises MPI once (guarded, thread level FUNNELED: only the main thread calls MPI, the
// DEM's OpenMP threads never do) if launched_by_mpirun(); otherwise {false, 0, 1}.
MpiWorld mpi_world();

// Collectives (no-ops returning the local value when !mpi_world().active).
void mpi_barrier();
// Every rank's buffer at rank 0 (index = rank), empty vector elsewhere.
std::vector<std::vector<std::uint8_t>> mpi_gather_bytes(const std::vector<std::uint8_t>& mine);
// Rank 0's value on every rank.
int mpi_broadcast_int(int value);

}  // namespace bedwave::pipeline
