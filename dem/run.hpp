// The DEM run driver, one for every backend (dem/backend.hpp): spin-up (fixed dem.t_spinup, or
// "auto" via the sink), averaging window dem.t_average (or "auto"), a snapshot for the observers
// and one time-series record every dem.snapshot_interval with coarse.samples_per_snapshot - 1
// samples between, blow-up checks, checkpoints every dem.checkpoint_interval and on
// SIGINT/SIGTERM, and bit-exact resume from OUT/checkpoint.bin (same build, same thread count),
// for the backends that write checkpoints (the native one).
#pragma once

#include <chrono>
#include <string>
#include <vector>

#include "core/scene.hpp"
#include "dem/snapshot_sink.hpp"

namespace bedwave::dem {

struct DemRunIo {
    std::string output_dir;  // where checkpoint.bin goes; "" = no checkpoints
    bool resume = false;     // continue from output_dir/checkpoint.bin
    int realization = 0;     // seed = dem.seed + realization (independent realizations)
    bool quiet = false;      // no progress on stderr
};

// Box time series, one entry per snapshot from t = snapshot_interval on.
struct DemTimeSeries {
    std::vector<double> t;
    std::vector<double> temperature;           // fluctuation about the box mean (peculiar velocity)
    std::vector<double> kinetic_energy;        // translational + rotational, lab frame
    std::vector<double> superficial_velocity;  // discrete form (the one used)
    std::vector<double> superficial_velocity_grid;  // grid (continuum) form
    std::vector<double> pressure;  // Tr(sigma)/3 of the whole box, kinetic + contact
};

struct DemBoxAverage {
    double phi = 0.0;          // actual N (pi/6) / V
    double temperature = 0.0;  // mean over the averaging window
    double pressure = 0.0;
};

struct DemRunResult {
    long long particles = 0;
    long long steps = 0;  // steps taken in total (including before a resume)
    double dt = 0.0;
    double t_collision = 0.0;
    double wall_s = 0.0;                // wall time of this invocation
    double particle_steps_per_s = 0.0;  // of this invocation's stepping
    double observer_wall_s = 0.0;  // of it, in the sink's snapshots and samples (coarse graining)
    double superficial_velocity = 0.0;       // discrete form, mean over the averaging window
    double superficial_velocity_grid = 0.0;  // grid form, mean over the averaging window
    DemBoxAverage box_average;
    DemTimeSeries timeseries;
    double t_spinup_used = 0.0;
    bool spinup_converged = true;  // false: "auto" hit dem.t_spinup_max (or had no sink)
    bool completed = false;
    std::string stop_reason;          // why it stopped early ("" when completed)
    bool checkpoint_written = false;  // a stopped run left OUT/checkpoint.bin to resume from
    // dem.t_average = "auto": the averaging time used, and whether the target was reached
    // (false: stopped at dem.t_average_max, or no sink to judge it).
    double t_average_used = 0.0;
    bool target_reached = false;
};

// The step counts of a run, shared by every DEM backend so they all take their snapshots and
// end at the same steps: the snapshot interval as a whole number of steps (>= 1); the spin-up
// as a whole number of snapshot intervals (dem.t_spinup, or with "auto" and a sink the upper
// bound dem.t_spinup_max); the averaging window as a number of snapshots; the checkpoint
// interval in steps (0 = only at exit/signal).
struct RunSchedule {
    long long snapshot_steps = 1;
    long long spinup_steps = 0;
    long long average_snapshots = 0;
    long long checkpoint_steps = 0;
};
RunSchedule run_schedule(const DemConfig& d, double dt, bool have_sink);

class Backend;  // dem/backend.hpp

// The checks of dem's run keys (snapshot_interval > 0, t_average, t_spinup and
// checkpoint_interval >= 0): InputError naming the key. run_dem calls it; the wrappers call it
// before building a backend.
void check_run_config(const DemConfig& d);

// Runs the DEM stage of a scene on backend b. Every rank of a collective backend calls it with
// its own sink (rank 0's decides). started: when the caller began (DemRunResult::wall_s counts
// from it, so it includes building the backend).
DemRunResult run_dem(Backend& b, const Scene& scene, const DemRunIo& io, SnapshotSink* sink,
                     std::chrono::steady_clock::time_point started);

// Runs the DEM stage of a scene on the native engine. sink may be null (no observers; "auto"
// spin-up then falls back to the fixed dem.t_spinup and says so in spinup_converged). Throws
// InputError for a bad scene, RunError on a blow-up or an unusable checkpoint.
DemRunResult run_dem(const Scene& scene, const DemRunIo& io, SnapshotSink* sink);

}  // namespace bedwave::dem
