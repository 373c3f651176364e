// What the slot models of the contact law see of a pair, and what the evaluator returns
// (dem/contact/evaluator.hpp composes the models; dem/contact/models.hpp lists them).
#pragma once

namespace bedwave::dem {

// One pair i, j inside the cut-off: the unit normal n = (r_i - r_j)/r, the centre distance r,
// the relative velocity v_i - v_j (with the Lees-Edwards jump) and the sum w_i + w_j of the
// angular velocities.
struct PairGeometry {
    double nx, ny, nz;
    double r;
    double dvx, dvy, dvz;
    double wsx, wsy, wsz;
};

// The force on i (on j it is the negative), the torque on i (equal on j for equal spheres) and
// the overlap (for blow-up detection).
struct PairResult {
    double fx, fy, fz;
    double tx, ty, tz;
    double overlap;
    double f_contact_normal;  // signed normal contact force (spring + dashpot), for energies
};

}  // namespace bedwave::dem
