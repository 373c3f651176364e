// What the DEM run driver (dem/run.hpp) hands to the observers (dem/observers*): a snapshot
// every dem.snapshot_interval. The driver owns time stepping, spin-up/average phases,
// checkpoints and the box time series; the sink owns coarse graining, the wave frame and the
// ensemble averages. Neither knows the other's internals.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "dem/state.hpp"

namespace bedwave::dem {

enum class Phase { Spinup, Average };

class SnapshotSink {
  public:
    virtual ~SnapshotSink() = default;
    // True when the sink needs the pair forces (stress, RDF-free contact counts): the engine
    // only collects them then (a scene computes only what it needs).
    virtual bool wants_pair_forces() const = 0;
    // One snapshot. pairs is null unless wants_pair_forces(). Called in time order.
    virtual void on_snapshot(Phase phase, double t, const ParticleState& state,
                             const BoxGeometry& box, const std::vector<PairForce>* pairs) = 0;
    // coarse.samples_per_snapshot: in the averaging phase the driver also calls on_sample at
    // samples_per_snapshot() - 1 evenly spaced steps between two snapshots (step offsets
    // j n/m, j = 1..m-1, of the n steps of an interval), with the same arguments as a snapshot.
    // The trajectory does not change (the steps are the same; only what is collected is).
    virtual int samples_per_snapshot() const { return 1; }
    virtual void on_sample(double /*t*/, const ParticleState& /*state*/, const BoxGeometry& /*box*/,
                           const std::vector<PairForce>* /*pairs*/) {}
    // For dem.t_spinup = "auto": asked after each spin-up snapshot; true ends the spin-up.
    virtual bool spinup_complete(double t) = 0;
    // For dem.t_average = "auto": asked at each check point of the averaging phase; true when
    // the headline numbers have reached the target error (the driver then stops averaging).
    virtual bool averaging_complete(double /*t*/) { return false; }
    // Checkpoint support: the sink's accumulated state as bytes, and its restoration, so a
    // resumed run produces bit-identical averages.
    virtual std::vector<std::uint8_t> save_state() const = 0;
    virtual void restore_state(const std::vector<std::uint8_t>& bytes) = 0;
};

}  // namespace bedwave::dem
