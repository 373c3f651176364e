// The LAMMPS backend of the DEM (dem.backend = "lammps", issue 7): the same model as the native
// engine (dem/engine.*) run by LAMMPS through its C library interface, for boxes too big for one
// machine. bedwave builds the system (atom_style sphere, fully periodic box, pair_style
// gran/hooke/history with the native k_n, k_t, gamma_n, gamma_t = 0, mu, the same dt and the
// same initial particles from dem/initial_state.*), adds gravity and the 1D gas force of SPEC 2.3
// through fix external (pf/callback; the callback runs dem/gas_coupling.* on each rank's atoms
// with MPI_Allreduce between its passes, so U_s satisfies the discrete balance exactly), and
// every dem.snapshot_interval reads positions, velocities, angular velocities and the pair forces
// back for bedwave's own observers (dem/snapshot_sink.hpp). It is a dem::Backend
// (dem/backend.hpp): the run driver (dem/run.cpp: phases, samples, "auto" spin-up and averaging,
// stop on SIGINT/SIGTERM, blow-up checks) is the native engine's.
//
// Under mpiexec every rank of MPI_COMM_WORLD shares the one LAMMPS instance. Every rank receives
// the full snapshot and feeds its own sink (so every rank's observers hold identical data); the
// decisions that steer the run ("auto" spin-up and averaging, samples per snapshot) are rank 0's,
// broadcast; a stop signal on any rank stops every rank at the next segment end.
//
// Checkpoints and --resume as for the native engine, bit-exact with the same rank count (a
// LAMMPS restart file plus the gas, driver and sink state: dem_lammps/lammps_checkpoint.hpp,
// docs/lammps_backend.md). Cohesion (particles.bond_number > 0) is a tabulated pair force
// overlaid on gran/hooke/history (dem_lammps/lammps_cohesion_table.hpp); Lees-Edwards shear
// (box.shear_rate) a triclinic box sheared by fix deform with remap v, the gas drag and the
// observers on the peculiar velocity. Not supported (refused with an InputError naming the key):
// a particles.min_separation so small that the cohesion table would need more than
// CohesionTable::kMaxPoints points (refused when the backend starts). dem.threads is ignored (one
// thread per MPI rank).
#pragma once

#include <memory>

#include "core/scene.hpp"
#include "dem/backend.hpp"
#include "dem/run.hpp"
#include "dem/snapshot_sink.hpp"

namespace bedwave::dem {

// True when this build has the LAMMPS backend (liblammps-dev was found at configure time).
bool lammps_backend_available();

// Refuses, with an InputError naming the key, what the backend cannot run (see above), and a
// build without LAMMPS (key dem.backend). Called by run_dem_lammps; public for tests and for
// callers that validate before starting MPI work.
void check_lammps_scene(const Scene& scene, const DemRunIo& io);

// Initialises MPI now if nobody has (the backend would at its start; no-op without LAMMPS). For
// a caller that opens files first: OpenMPI's singleton start forks a helper that inherits every
// open file descriptor (pipeline/stages.cpp: HDF5's lock on results.h5).
void lammps_prepare_mpi();

// Which processes share the LAMMPS instance.
enum class LammpsRanks {
    World,  // all of MPI_COMM_WORLD (the default; mpiexec -n K runs one K-rank LAMMPS)
    Self,   // this process alone (tests: a 1-rank reference inside a 2-rank job)
};

// Runs the DEM stage of a scene on LAMMPS: the contract of dem::run_dem (dem/run.hpp), same
// DemRunResult fields and time series, same snapshots to sink. Every rank of the chosen group
// must call it. Throws InputError for a scene the backend cannot run, RunError on a LAMMPS error
// or a blow-up.
DemRunResult run_dem_lammps(const Scene& scene, const DemRunIo& io, SnapshotSink* sink);
DemRunResult run_dem_lammps(const Scene& scene, const DemRunIo& io, SnapshotSink* sink,
                            LammpsRanks ranks);

// The backend itself, started from the given particles instead of the scene's initial state
// (tests: a two-particle check against dem::Engine(scene, initial)). Drive it through the
// dem::Backend interface: advance(), then gather() before reading state() and pair_forces().
std::unique_ptr<Backend> make_lammps_backend(const Scene& scene, const ParticleState& initial,
                                             LammpsRanks ranks = LammpsRanks::Self);

}  // namespace bedwave::dem
