// `bedwave status DIR`: where the runs under DIR stand, read from their checkpoints and
// summaries without touching them (a long background run's workers print nothing: -q).
#pragma once

#include <string>
#include <vector>

namespace bedwave::app {

// One run directory found under DIR: its checkpoint (DIR/checkpoint.bin) and/or summary.json.
struct RunStatus {
    std::string dir;
    std::string status;  // summary.json "status" ("running", "complete", "failed"), or ""
    bool has_checkpoint = false;
    std::string phase;              // "spin-up" or "averaging" (from the checkpoint)
    double t = 0.0;                 // the last time series point of the checkpoint
    double t_average_start = -1.0;  // where averaging began (-1: still spinning up)
    long long snapshots = 0;        // averaged snapshots so far
    long long particles = 0;
    // The latest the run can end: t_spinup (t_spinup_max when "auto") + t_average
    // (t_average_max when "auto") of the scene.toml in the run's directory or its parent (a
    // realization's); -1 when there is none.
    double t_end_max = -1.0;
    double checkpoint_age_s = -1.0;  // seconds since the checkpoint was written (alive?)
    // A realization directory of a run whose summary.json exists: where that realization's
    // averaging ended (dem.wave.per_realization[i].window_t_end, its last window), which its
    // last checkpoint (t) need not be; -1 otherwise.
    double finished_t = -1.0;
    std::string error;  // the checkpoint could not be read: why
};

// Every run directory under dir (dir itself, and down to three levels: sweep points and their
// realizations), sorted by path; hidden directories skipped.
std::vector<RunStatus> find_run_status(const std::string& dir);

// Prints one line per run directory; InputError (exit 2) when dir holds none.
int status_command(const std::string& dir);

}  // namespace bedwave::app
