// Forces carried into a run's full setup at a step that was computed already. A `run` with the
// default `pre yes` re-evaluates the forces at its first step (a `pre no` run does not: LAMMPS
// keeps its force arrays). The LAMMPS backend needs that once: the sheared box computes the
// forces at t = 0 with tilt 0 (`run 0`), then moves the tilt one step ahead for fix deform
// (dem_lammps/lammps_run.cpp, input_deck) and runs with a full setup, whose re-evaluation would
// see the images across y one shear_rate L_y dt ahead. The fix external callback
// (dem_lammps/lammps_gas_fix.*) saves, at the step it is told, the pair forces and torques
// LAMMPS has summed (atom f and torque at post_force) and the external force it adds; called
// again at that same step (the setup) it puts them back, by atom ID, instead of computing. On
// several ranks the setup may have moved an atom to another rank; then every rank computes the
// forces instead (with the images one step ahead: one force evaluation off, at t = 0).
#pragma once

#if defined(BEDWAVE_HAVE_LAMMPS)

#include <cstddef>
#include <cstdint>
#include <vector>

namespace bedwave::dem {

class SegmentForces {
  public:
    // The callback at this step saves (the last step of the segment about to run).
    void save_at(std::int64_t step) { save_step_ = step; }
    // True when the callback at `step` is a re-evaluation of the saved step.
    bool is_saved(std::int64_t step) const { return step == saved_step_; }

    // At post_force of the saving step: the atoms' pair force f, torque and the external force.
    void save(std::int64_t step, int nlocal, const int* ids, double** f, double** torque,
              double** f_ext);
    // Where each of this rank's atoms was saved (by atom ID); false when one was not saved on
    // this rank (it migrated in a full setup). The caller decides over all ranks.
    bool locate(int nlocal, const int* ids, std::vector<std::size_t>& slot) const;
    // At the re-evaluation: f, torque and f_ext of the saved step, from the slots of locate().
    void restore(const std::vector<std::size_t>& slot, double** f, double** torque,
                 double** f_ext) const;
    std::int64_t save_step() const { return save_step_; }

  private:
    std::int64_t save_step_ = -1, saved_step_ = -1;
    std::vector<int> ids_;
    std::vector<double> values_;  // per atom: f, torque, f_ext
};

}  // namespace bedwave::dem

#endif  // BEDWAVE_HAVE_LAMMPS
