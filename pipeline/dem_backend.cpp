#include "pipeline/dem_backend.hpp"

#include "core/errors.hpp"
#include "dem_lammps/lammps_backend.hpp"

namespace bedwave::pipeline {

dem::DemRunResult run_dem_backend(const Scene& scene, const dem::DemRunIo& io,
                                  dem::SnapshotSink* sink) {
    // How to add a backend: a branch here with the run_dem signature; the scene parser lists
    // the name in dem.backend's allowed values.
    const std::string& b = scene.dem.backend;
    if (b == "native") return dem::run_dem(scene, io, sink);
    if (b == "lammps") return dem::run_dem_lammps(scene, io, sink);
    throw InputError("dem.backend", "\"" + b + "\"", "\"native\" | \"lammps\"");
}

}  // namespace bedwave::pipeline
