// The one place the app chooses the DEM backend (dem.backend): "native" (dem/run.hpp) or
// "lammps" (dem_lammps/lammps_backend.hpp). Both take the same scene, I/O and sink and return
// the same DemRunResult, so stage "dem" is written once for both.
#pragma once

#include "core/scene.hpp"
#include "dem/run.hpp"
#include "dem/snapshot_sink.hpp"

namespace bedwave::pipeline {

// Dispatches on scene.dem.backend. "lammps" under mpiexec must be called by every rank of
// MPI_COMM_WORLD (they share one LAMMPS instance). Throws InputError for an unknown backend or a
// scene the chosen backend refuses.
dem::DemRunResult run_dem_backend(const Scene& scene, const dem::DemRunIo& io,
                                  dem::SnapshotSink* sink);

}  // namespace bedwave::pipeline
