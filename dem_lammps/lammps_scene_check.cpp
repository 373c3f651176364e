// What the LAMMPS backend cannot express, refused before any MPI or LAMMPS work (so every rank
// refuses the same scene identically). Built with and without LAMMPS.
#include <cstdio>
#include <string>

#include "core/errors.hpp"
#include "core/format.hpp"
#include "dem/contact_law.hpp"
#include "dem_lammps/lammps_backend.hpp"
#include "dem_lammps/lammps_cohesion_table.hpp"

namespace bedwave::dem {

bool lammps_backend_available() {
#if defined(BEDWAVE_HAVE_LAMMPS)
    return true;
#else
    return false;
#endif
}

void check_lammps_scene(const Scene& scene, const DemRunIo& io) {
    if (!lammps_backend_available()) {
        throw InputError("dem.backend", "\"lammps\"",
                         "\"native\" (this bedwave was built without LAMMPS: install the Debian "
                         "packages liblammps-dev and lammps, and reconfigure)");
    }
    if (scene.dem.coupling_steps != 1 && scene.gas.enabled) {
        throw InputError("dem.coupling_steps", std::to_string(scene.dem.coupling_steps),
                         "1 with dem.backend = \"lammps\" (its fix external runs the gas passes "
                         "every step; the coupling interval is the native engine's)");
    }
    if (scene.particles.bond_number > 0.0) {
        // Throws InputError on particles.min_separation when the table would be too large.
        (void)CohesionTable::design(ContactParams::derive(scene.particles));
    }
    // A sheared run carries its forces across segments without a setup (`run N pre no`,
    // dem_lammps/lammps_run.cpp), which a LAMMPS restart cannot reproduce: no checkpoints.
    if (scene.box.shear_rate != 0.0) {
        if (io.resume) {
            throw InputError("--resume", "set",
                             "not with dem.backend = \"lammps\" and box.shear_rate != 0 (a "
                             "sheared LAMMPS run writes no checkpoints: docs/lammps_backend.md)");
        }
        if (scene.dem.checkpoint_interval > 0.0 && !io.output_dir.empty()) {
            throw InputError("dem.checkpoint_interval", shortest(scene.dem.checkpoint_interval),
                             "0 with dem.backend = \"lammps\" and box.shear_rate != 0 (a sheared "
                             "LAMMPS run cannot be restarted bit-exactly, so it writes no "
                             "checkpoints: docs/lammps_backend.md)");
        }
    }
}

}  // namespace bedwave::dem
