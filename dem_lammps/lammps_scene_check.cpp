// What the LAMMPS backend cannot express, refused before any MPI or LAMMPS work (so every rank
// refuses the same scene identically). Built with and without LAMMPS.
#include <cstdio>
#include <string>

#include "core/errors.hpp"
#include "core/format.hpp"
#include "dem_lammps/lammps_backend.hpp"

namespace bedwave::dem {

bool lammps_backend_available() {
#if defined(BEDWAVE_HAVE_LAMMPS)
    return true;
#else
    return false;
#endif
}

void check_lammps_scene(const Scene& scene, const DemRunIo& /*io*/) {
    if (!lammps_backend_available()) {
        throw InputError("dem.backend", "\"lammps\"",
                         "\"native\" (this bedwave was built without LAMMPS: install the Debian "
                         "packages liblammps-dev and lammps, and reconfigure)");
    }
    if (scene.particles.bond_number > 0.0) {
        // Cohesion would need a tabulated pair added to gran/hooke/history (pair_style hybrid
        // /overlay): not implemented.
        throw InputError("particles.bond_number", shortest(scene.particles.bond_number),
                         "0 with dem.backend = \"lammps\" (cohesion is not implemented in the "
                         "LAMMPS backend; use dem.backend = \"native\")");
    }
    if (scene.box.shear_rate != 0.0) {
        // Lees-Edwards would need fix deform with remap v and the gas drag on the peculiar
        // velocity: not implemented.
        throw InputError("box.shear_rate", shortest(scene.box.shear_rate),
                         "0 with dem.backend = \"lammps\" (Lees-Edwards shear is not implemented "
                         "in the LAMMPS backend; use dem.backend = \"native\")");
    }
}

}  // namespace bedwave::dem
