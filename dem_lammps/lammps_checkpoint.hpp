// The LAMMPS backend's part of a DEM checkpoint (Checkpoint::backend_state, dem/checkpoint.hpp):
// LAMMPS's own binary restart file (write_restart: particles with their velocities, angular
// velocities, image flags and the contact history of gran/hooke/history, which LAMMPS keeps in
// the per-atom restart data of its internal fix NEIGH_HISTORY_HH<k>), plus what bedwave keeps
// beside LAMMPS: its step counter and the gas state that lasts from one step to the next. The
// driver's state (phase, accumulators, time series) and the sink's are the common part of the
// Checkpoint, as for the native engine.
//
// Layout (dem/observers_bytes.hpp ByteWriter, native byte order):
//   u64 magic "BWLMPCK1", i64 steps, i32 ranks, i32 pair instance base, i32 history fix
//   instance, f64[3] lagged U_s, i32 phi >= 1 flag, bytes restart file.
//
// The contact history survives a restart only if the resumed pair style gets the writer's
// instance number k (read_restart hands the stored per-atom history to the fix of the same ID
// and silently drops it otherwise), and k comes from a process-wide counter
// (LAMMPS_NS::Pair::instance_total) that every pair style ever made in the process advances:
// see lammps_pair_instance_counter.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace bedwave::dem {

struct LammpsCheckpoint {
    std::int64_t steps = 0;
    std::int32_t ranks = 1;
    // Pair::instance_total just before the writer made its pair style: a resume sets the
    // counter to it before read_restart, so the pair styles read_restart makes get the writer's
    // numbers (also for a hybrid style with several sub-styles, made in the same order).
    std::int32_t pair_instance_base = 0;
    // k of the writer's NEIGH_HISTORY_HH<k> (-1: none yet), checked after read_restart.
    std::int32_t history_instance = -1;
    std::array<double, 3> u_sup{};
    std::int32_t phi_reached_one = 0;
    std::vector<std::uint8_t> restart;  // the file written by write_restart

    std::vector<std::uint8_t> encode() const;
    // RunError if bytes are not a LAMMPS backend state (e.g. a native engine's checkpoint).
    static LammpsCheckpoint decode(const std::vector<std::uint8_t>& bytes);
};

#if defined(BEDWAVE_HAVE_LAMMPS)

// LAMMPS_NS::Pair::instance_total, a public static member of LAMMPS's C++ API, found by its
// symbol in liblammps (its header pair.h cannot be included: the fmt headers it pulls in do not
// match Debian's libfmt). nullptr if this LAMMPS does not export it: the backend then writes no
// checkpoints rather than ones that lose the contact history.
int* lammps_pair_instance_counter();

// k of the contact-history fix NEIGH_HISTORY_HH<k> of the instance's granular pair style (made
// at the first run; before it LAMMPS holds a placeholder NEIGH_HISTORY_HH_DUMMY<k>, which
// dummy = true looks for instead). -1 if there is none.
int lammps_history_instance(void* lmp, bool dummy);

#endif  // BEDWAVE_HAVE_LAMMPS

}  // namespace bedwave::dem
