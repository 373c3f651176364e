// Gravity and the 1D gas force of SPEC 2.3 for the LAMMPS backend, applied through
// `fix external ... pf/callback 1 1`. The physics is dem/gas_coupling.* (GasCoupling), called on
// each rank's local atoms; the two sums it needs over all particles are MPI_Allreduce'd between
// its passes:
//   deposit (local) -> Allreduce of the grid buffer (weight, weight v per node) -> finish_grid
//   -> particle_pass (local) -> Allreduce of the 7 balance sums -> solve_superficial_velocity
//   -> add_forces (local),
// so U_s is the discrete balance over all N particles and the total vertical gas force is N m g
// exactly (the horizontal one zero), on any number of ranks: two reductions per step. The callback
// runs in LAMMPS's post_force, after the first half-kick and drift: velocities are the half-step
// ones, as in the native engine (dem/engine.hpp). The callback can also carry the forces of a
// step into a later setup at that step (SegmentForces). With Lees-Edwards shear the gas sees the
// peculiar velocity v_x - shear_rate (y - L_y/2), as in the native engine.
#pragma once

#if defined(BEDWAVE_HAVE_LAMMPS)

#include <mpi.h>

#include <array>
#include <cstdint>
#include <vector>

#include "core/scene.hpp"
#include "dem/gas_coupling.hpp"
#include "dem/periodic_box.hpp"
#include "dem_lammps/lammps_segment_forces.hpp"

namespace bedwave::dem {

class LammpsGasFix {
  public:
    // n_total: N of the whole box (the balance's N m g and the grid form's phi_avg).
    LammpsGasFix(const Scene& scene, const PeriodicBox& box, std::size_t n_total, MPI_Comm comm,
                 void* lmp);

    // The fix external callback (FixExternalFnPtr of LAMMPS_SMALLBIG): self is this object.
    static void callback(void* self, std::int64_t step, int nlocal, int* ids, double** x,
                         double** f_ext);

    // U_s at the last force evaluation (discrete and grid forms, z components): equal on every
    // rank.
    double superficial_velocity() const { return gas_on_ ? gas_.superficial_velocity()[2] : 0.0; }
    double superficial_velocity_grid() const {
        return gas_on_ ? gas_.superficial_velocity_grid() : 0.0;
    }
    // Forces carried into a full setup at a step computed already
    // (dem_lammps/lammps_segment_forces.hpp): the caller says which step to save.
    SegmentForces& segment_forces() { return carry_; }

    // True once some particle saw a coarse-grained phi >= 1 (collective: equal on every rank).
    bool phi_reached_one() const { return phi_bad_; }
    // What a checkpoint keeps across steps: the lagged U_s (the finite-Re drag uses the last
    // step's) and the phi >= 1 flag; everything else is recomputed every step.
    std::array<double, 3> lagged_superficial_velocity() const {
        return gas_on_ ? gas_.superficial_velocity() : std::array<double, 3>{};
    }
    void restore(const std::array<double, 3>& u_sup, bool phi_reached_one) {
        if (gas_on_) gas_.set_superficial_velocity(u_sup);
        phi_bad_ = phi_reached_one;
    }
    // (The total gas force is not reduced here: a third reduction per step would only
    // duplicate what momentum conservation tests, tests/unit/app_lammps_backend_test.cpp.)

  private:
    void apply(int nlocal, double** x, double** f_ext);

    GasCoupling gas_;
    bool gas_on_ = true;
    double weight_ = 0.0;    // m g of one particle
    double n_weight_ = 0.0;  // N m g
    double lz_ = 0.0;
    double shear_rate_ = 0.0, ly_ = 0.0;  // Lees-Edwards (peculiar v_x for the drag)
    MPI_Comm comm_;
    void* lmp_;
    bool phi_bad_ = false;
    SegmentForces carry_;
    std::vector<double> z_, vx_, vy_, vz_, fx_, fy_, fz_;
};

}  // namespace bedwave::dem

#endif  // BEDWAVE_HAVE_LAMMPS
