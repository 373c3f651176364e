// Binary checkpoint of a DEM run (dem/run.cpp): header with a format version and the scene
// fingerprint, the engine's dynamic state (particles, last forces, contact history, Lees-Edwards
// offset, lagged U_s, step), the driver's phase and accumulators, the time series so far and
// the sink's saved state. Written atomically (tmp file, then rename). No random-number state is
// needed: the RNG is only used to build the initial state.
//
// A backend other than the native engine keeps its dynamic state in backend_state (opaque here:
// the LAMMPS backend's layout is dem_lammps/lammps_checkpoint.hpp) and leaves engine empty.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "dem/engine.hpp"
#include "dem/run.hpp"

namespace bedwave::dem {

// 2: particle ids, list bookkeeping; 3: the backend's name and state (version 2 is still read:
// a native checkpoint, empty backend_state); 4: dem.coupling_steps (versions 2 and 3 are read
// as 1, the only value their writers had or the paper runs used with them).
inline constexpr std::uint32_t kCheckpointVersion = 4;

struct Checkpoint {
    // Fingerprint: a resume must match these exactly.
    std::uint64_t particles = 0;
    double dt = 0.0;
    std::uint64_t seed = 0;
    std::int32_t realization = 0;
    std::int32_t threads = 0;         // the LAMMPS backend: its MPI rank count
    std::string backend = "native";   // Backend::name() of the writer
    std::int32_t coupling_steps = 1;  // dem.coupling_steps: the gas every k steps
    // Driver state.
    std::int32_t phase = 0;  // 0 spin-up, 1 averaging
    std::int64_t average_start_step = -1;
    std::int64_t average_snapshots = 0;
    double sum_temperature = 0, sum_pressure = 0, sum_u = 0, sum_u_grid = 0;
    std::int32_t spinup_converged = 1;
    DemTimeSeries timeseries;
    Engine::Snapshot engine;
    std::vector<std::uint8_t> sink_state;
    std::vector<std::uint8_t> backend_state;  // a backend other than native: its own state
};

void write_checkpoint(const std::string& path, const Checkpoint& c);

// Reading in two steps, so that a collective backend's rank 0 reads the file and broadcasts it
// (dem/run.cpp): the file's bytes (empty if it is missing or unreadable), and the checkpoint
// they hold (RunError naming path if they are not one).
std::vector<std::uint8_t> read_checkpoint_bytes(const std::string& path);
Checkpoint parse_checkpoint(const std::vector<std::uint8_t>& bytes, const std::string& path);

}  // namespace bedwave::dem
