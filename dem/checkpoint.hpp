// Binary checkpoint of a DEM run (dem/run.cpp): header with a format version and the scene
// fingerprint, the engine's dynamic state (particles, last forces, contact history, Lees-Edwards
// offset, lagged U_s, step), the driver's phase and accumulators, the time series so far and
// the sink's saved state. Written atomically (tmp file, then rename). No random-number state is
// needed: the RNG is only used to build the initial state.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "dem/engine.hpp"
#include "dem/run.hpp"

namespace bedwave::dem {

inline constexpr std::uint32_t kCheckpointVersion = 2;  // 2: particle ids, list bookkeeping

struct Checkpoint {
    // Fingerprint: a resume must match these exactly.
    std::uint64_t particles = 0;
    double dt = 0.0;
    std::uint64_t seed = 0;
    std::int32_t realization = 0;
    std::int32_t threads = 0;
    // Driver state.
    std::int32_t phase = 0;  // 0 spin-up, 1 averaging
    std::int64_t average_start_step = -1;
    std::int64_t average_snapshots = 0;
    double sum_temperature = 0, sum_pressure = 0, sum_u = 0, sum_u_grid = 0;
    std::int32_t spinup_converged = 1;
    DemTimeSeries timeseries;
    Engine::Snapshot engine;
    std::vector<std::uint8_t> sink_state;
};

void write_checkpoint(const std::string& path, const Checkpoint& c);
Checkpoint read_checkpoint(const std::string& path);  // RunError if missing or corrupt

}  // namespace bedwave::dem
