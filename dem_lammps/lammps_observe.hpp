// Reading the LAMMPS state back for bedwave's observers: particles (by atom ID, so index k is
// particle k - the native engine's id[k] = k at the start) and the pair forces of the current
// configuration, then the box statistics of dem/run.cpp's time series.
//
// Pair forces come from `compute pair/local dist fx fy fz p1 p2 p3` (normal part fx.., which
// with cohesion is the sum over hybrid/overlay's sub-styles, gran/hooke/history's contact force
// and the table's attraction, for every pair inside the cohesion cut-off; plus the tangential
// part p1..p3 of gran/hooke/history's single(), taken for touching pairs only) and `compute
// property/local patom1 patom2`, which walk the same neighbour list in the same order; each row is
// checked against the distance recomputed from the gathered positions (a mismatch is a RunError,
// not a silent error). They are evaluated at the snapshot's full-step velocities (the native engine
// records its pair forces at the half-step velocities of its last force evaluation): the dashpot
// parts differ by O(dt), the spring parts not at all.
#pragma once

#if defined(BEDWAVE_HAVE_LAMMPS)

#include <vector>

#include "dem/engine.hpp"
#include "dem/periodic_box.hpp"
#include "dem/state.hpp"
#include "dem_lammps/lammps_instance.hpp"

namespace bedwave::dem {

// Collective: every rank gets the whole state, positions wrapped into [0, L) (with Lees-Edwards
// shear across y as the native box wraps: x shifted by the offset, v_x by the jump).
ParticleState gather_particles(LammpsInstance& lmp, std::size_t n, const PeriodicBox& box);

// Collective: every rank gets every interacting pair once (touching, or inside the cohesion
// cut-off; i < j, l = r_i - r_j minimum image with the box's Lees-Edwards offset, f on i from j).
// Needs the computes "bw_pair" and "bw_prop" of the backend's input.
std::vector<PairForce> gather_pair_forces(LammpsInstance& lmp, const ParticleState& s,
                                          const PeriodicBox& box);

}  // namespace bedwave::dem

#endif  // BEDWAVE_HAVE_LAMMPS
