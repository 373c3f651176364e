// What the DEM run driver (dem/run.hpp run_dem(Backend&, ...)) needs from a DEM backend: the
// native engine (dem/native_backend.hpp) and LAMMPS (dem_lammps/) both implement it, and the
// driver (spin-up, snapshots and the samples between them, the time series, "auto" spin-up and
// averaging, checkpoints, stop on SIGINT/SIGTERM, blow-up checks) is written once for both.
//
// A backend may be collective over MPI ranks (LAMMPS): then every rank holds a Backend and runs
// the driver, every rank must make the same calls in the same order, and the driver routes each
// decision that steers the run through from_root / max_over_ranks so the ranks agree.
//
// How to add a backend: implement this class (a wrapper that builds it and calls run_dem, as
// dem/run.cpp's run_dem(scene, io, sink) does), and add a branch to pipeline/dem_backend.cpp.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "dem/diagnostics.hpp"
#include "dem/periodic_box.hpp"
#include "dem/state.hpp"

namespace bedwave::dem {

struct Checkpoint;  // dem/checkpoint.hpp

class Backend {
  public:
    virtual ~Backend() = default;

    std::size_t size() const { return state().size(); }
    virtual double dt() const = 0;
    virtual double t_collision() const = 0;  // duration of a binary contact
    virtual long long steps_done() const = 0;
    double time() const { return static_cast<double>(steps_done()) * dt(); }

    // Advances n steps (n <= max_advance()). collect = true: the last step is one the driver
    // observes (snapshot or sample): the virial is recorded and, with pairs = true, the pair
    // forces. A blow-up the backend finds while stepping is thrown as RunError
    // (dem/diagnostics.hpp throw_blow_up).
    virtual void advance(long long n, bool collect, bool pairs) = 0;
    // The longest advance: the driver splits the steps to its next stop into pieces of at most
    // this many, and checks for a stop signal between pieces. A backend whose segments change
    // the trajectory (LAMMPS re-evaluates the forces at the start of each `run`) says "no limit".
    virtual long long max_advance() const = 0;
    // Whether a checkpoint written now resumes bit for bit: the native engine between two gas
    // passes (dem.coupling_steps > 1) holds coefficients that a checkpoint does not carry, so a
    // stop signal there waits for the next cycle's end (at most one snapshot interval).
    virtual bool resumable_now() const { return true; }
    // Makes the state of the last collect step readable here (LAMMPS: collective gathers to
    // every rank; native: nothing). The driver calls it at every stop before reading.
    virtual void gather() {}

    // The state of the last collect step, after gather().
    virtual const ParticleState& state() const = 0;
    virtual const std::vector<PairForce>& pair_forces() const = 0;  // with pairs = true
    virtual const PeriodicBox& box() const = 0;
    BoxGeometry geometry() const { return box().geometry(); }
    // The inputs of the box statistics (dem/diagnostics.hpp box_stats): the contact virial and
    // the spring energy of the last collect step.
    virtual std::array<double, 9> virial() const = 0;
    virtual double potential_energy() const { return 0.0; }
    BoxStats stats() const { return box_stats(state(), box(), virial(), potential_energy()); }
    // U_s (z component) at the last force evaluation: the discrete form (the one used) and the
    // grid (continuum) form.
    virtual double superficial_velocity() const = 0;
    virtual double superficial_velocity_grid() const = 0;
    // A blow-up in the gathered state, for a backend that does not check every step itself
    // (the native engine does, inside advance). Called by the driver at each snapshot.
    virtual std::optional<BlowUp> blow_up() const { return std::nullopt; }

    // Checkpoints (dem/checkpoint.hpp). A backend without them says so; the driver then writes
    // none and save/restore are never called. A collective backend's checkpoint is rank 0's:
    // save is called on every rank (it may be collective) but only rank 0's is written, and on
    // a resume rank 0 reads the file and every rank restores from its bytes.
    virtual bool checkpoints_supported() const = 0;
    virtual const char* name() const = 0;       // part of a checkpoint's fingerprint
    virtual int threads() const { return 1; }   // part of a checkpoint's fingerprint
    virtual void save(Checkpoint& c) const;     // fills c.engine or c.backend_state
    virtual void restore(const Checkpoint& c);  // from c.engine or c.backend_state

    // Collectives (identity on one process): rank 0's value on every rank, and the largest
    // value of all ranks.
    virtual bool root() const { return true; }
    virtual int from_root(int v) { return v; }
    virtual int max_over_ranks(int v) { return v; }
    virtual void broadcast_from_root(std::vector<std::uint8_t>& /*bytes*/) {}
    // Appended to the progress phase ("spin-up", "averaging"), e.g. " (lammps)".
    virtual const char* label() const { return ""; }
};

}  // namespace bedwave::dem
