#include "dem_lammps/lammps_gas_fix.hpp"

#if defined(BEDWAVE_HAVE_LAMMPS)

#define LAMMPS_LIB_MPI 1
#include <library.h>

#include <algorithm>
#include <cmath>

#include "dem/contact_law.hpp"

namespace bedwave::dem {

LammpsGasFix::LammpsGasFix(const Scene& scene, const PeriodicBox& box, std::size_t n_total,
                           MPI_Comm comm, void* lmp)
    : gas_on_(scene.gas.enabled), comm_(comm), lmp_(lmp) {
    weight_ = kMass * scene.box.gravity;
    n_weight_ = static_cast<double>(n_total) * weight_;
    lz_ = box.lz;
    shear_rate_ = box.shear_rate;
    ly_ = box.ly;
    // One partial slot (tid 0): LAMMPS runs one thread per rank here.
    if (gas_on_) gas_.configure(scene, box, n_total, 1);
}

void LammpsGasFix::callback(void* self, std::int64_t step, int nlocal, int* ids, double** x,
                            double** f_ext) {
    auto* me = static_cast<LammpsGasFix*>(self);
    auto** f = static_cast<double**>(lammps_extract_atom(me->lmp_, "f"));
    auto** torque = static_cast<double**>(lammps_extract_atom(me->lmp_, "torque"));
    SegmentForces& carry = me->carry_;
    if (carry.is_saved(step)) {
        // A run's setup at a step already computed (dem_lammps/lammps_segment_forces.hpp): that
        // step's forces, if every rank has its atoms' ones.
        std::vector<std::size_t> slot;
        int ok = carry.locate(nlocal, ids, slot) ? 1 : 0;
        MPI_Allreduce(MPI_IN_PLACE, &ok, 1, MPI_INT, MPI_MIN, me->comm_);
        if (ok) {
            carry.restore(slot, f, torque, f_ext);
            return;
        }
    }
    me->apply(nlocal, x, f_ext);
    if (step == carry.save_step()) carry.save(step, nlocal, ids, f, torque, f_ext);
}

void LammpsGasFix::apply(int nlocal, double** x, double** f_ext) {
    const auto n = static_cast<std::size_t>(std::max(nlocal, 0));
    if (!gas_on_) {
        for (std::size_t i = 0; i < n; ++i) {
            f_ext[i][0] = 0.0;
            f_ext[i][1] = 0.0;
            f_ext[i][2] = -weight_;
        }
        return;
    }
    // LAMMPS wraps positions only when it re-neighbours, so an atom may sit slightly outside
    // [0, L_z): the coupling grid needs z in the box.
    auto** v = static_cast<double**>(lammps_extract_atom(lmp_, "v"));
    for (auto* a : {&z_, &vx_, &vy_, &vz_, &fx_, &fy_, &fz_}) a->assign(n, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
        double z = x[i][2];
        z -= lz_ * std::floor(z / lz_);
        if (!(z < lz_)) z = 0.0;  // z = L_z after rounding
        z_[i] = z;
        // With Lees-Edwards shear the gas shares the mean flow: the drag acts on the peculiar
        // velocity (as in the native engine). y need not be wrapped: v_x - shear_rate (y - L_y/2)
        // is the same for an atom and its Lees-Edwards image.
        vx_[i] = v[i][0] - shear_rate_ * (x[i][1] - 0.5 * ly_);
        vy_[i] = v[i][1];
        vz_[i] = v[i][2];
    }
    gas_.resize_particles(n);
    gas_.deposit(0, n, 0, z_.data(), vx_.data(), vy_.data(), vz_.data());
    MPI_Allreduce(MPI_IN_PLACE, gas_.grid_buffer(0), 4 * gas_.nodes(), MPI_DOUBLE, MPI_SUM, comm_);
    gas_.finish_grid(1, 0);
    const bool ok = gas_.particle_pass(0, n, 0, 0, vx_.data(), vy_.data(), vz_.data());
    // The 7 balance sums and the phi >= 1 flag in one reduction.
    double sums[GasCoupling::kBalanceSums + 1];
    std::copy(gas_.balance_sums(0), gas_.balance_sums(0) + GasCoupling::kBalanceSums, sums);
    sums[GasCoupling::kBalanceSums] = ok ? 0.0 : 1.0;
    MPI_Allreduce(MPI_IN_PLACE, sums, GasCoupling::kBalanceSums + 1, MPI_DOUBLE, MPI_SUM, comm_);
    std::copy(sums, sums + GasCoupling::kBalanceSums, gas_.balance_sums(0));
    if (sums[GasCoupling::kBalanceSums] > 0.0) phi_bad_ = true;
    gas_.solve_superficial_velocity(1, 0, n_weight_);
    gas_.add_forces(0, n, 0, vx_.data(), vy_.data(), vz_.data(), fx_.data(), fy_.data(),
                    fz_.data());
    for (std::size_t i = 0; i < n; ++i) {
        f_ext[i][0] = fx_[i];
        f_ext[i][1] = fy_[i];
        f_ext[i][2] = fz_[i] - weight_;
    }
}

}  // namespace bedwave::dem

#endif  // BEDWAVE_HAVE_LAMMPS
