// The points of a [sweep] (issue 7): each point i runs into OUT/<i>_<label>/ exactly as a
// single scene would (results.h5, summary.json, ...), serially, over MPI ranks (point i on
// rank i % size: static, so the assignment is reproducible and needs no master rank) or by
// --jobs local workers (dynamic: the next point goes to the first free worker). A point's
// outputs depend on i only (its scene, seed and directory), never on who ran it, so serial
// and parallel sweeps write identical per-point results.
//
// OUT/sweep.json (written by rank 0 / the --jobs parent; rewritten after every point when
// serial or --jobs, once at the end under MPI):
//   {"scene": name, "runner": "serial"|"mpi"|"jobs", "workers": K, "wall_s": total,
//    "counts": {"done": n, "failed": n, "skipped-done": n},
//    "points": [{"index", "label", "dir" (relative to OUT), "status", "failure", "wall_s",
//                "worker" (rank or worker slot; -1: not run, skipped by the parent)}, ...]}
// status: "done" (ran and finished), "failed" (failure says why), "skipped-done" (a previous
// run finished it: summary.json "status" is "complete" and scene.toml is this invocation's
// effective scene, apart from the version line), "not-selected" (--points left it out of this
// invocation, and it is not finished), "pending" (only in an intermediate file).
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/json.hpp"
#include "core/scene.hpp"
#include "pipeline/stages.hpp"

namespace bedwave::pipeline {

struct PointRecord {
    std::size_t index = 0;
    std::string label;
    std::string dir;  // relative to the sweep's OUT
    std::string status =
        "pending";  // "done" | "failed" | "skipped-done" | "not-selected" | "pending"
    std::string failure;
    double wall_s = 0.0;
    int worker = 0;
};

json::Value to_json(const PointRecord& r);
PointRecord point_record_from_json(const json::Value& v);

// Writes via p.tmp and rename, so a reader never sees half a file. Throws RunError.
void write_text_atomic(const std::filesystem::path& p, const std::string& text);

// File-system safe name: [A-Za-z0-9._-] kept, anything else '_'.
std::string sanitize_name(const std::string& s);
// "<i>_<sanitized label>".
std::string point_dir_name(std::size_t i, const std::string& label);

// dir holds a finished run of exactly this scene (see "skipped-done" above). The scene's name
// and the build's version do not count: both are labels.
bool point_is_complete(const std::filesystem::path& dir, const Scene& scene);

// A complete run of this scene (name aside) in root, root/*/ or root/*/*/ for the first root
// that has one (directories in sorted order; hidden ones skipped), or none.
std::optional<std::filesystem::path> find_complete_run(const std::vector<std::string>& roots,
                                                       const Scene& scene);

// --reuse: every point not complete in base that has a complete run of its scene under the
// roots gets a copy of it (all files but checkpoint.bin, plus reused_from.txt naming the
// source), logged on stderr; the sweep then skips it as "skipped-done". Returns the count.
int reuse_complete_runs(const std::vector<SweepPoint>& points, const std::filesystem::path& base,
                        const std::vector<std::string>& roots);

// Runs point i into base/point_dir_name(i, label), or skips it when complete. Never throws
// for a failed run (the record says failed and why; the message is also on stderr).
PointRecord run_point(const SweepPoint& point, std::size_t i, const std::filesystem::path& base,
                      const RunOptions& opt);

// Runs all points distributed as `how` says and writes base/sweep.json. Returns the number of
// failed points (on every rank under MPI).
int run_sweep(const std::vector<SweepPoint>& points, const std::filesystem::path& base,
              const RunOptions& opt, Distribution how);

// Entry point of a --worker-point process: runs point i and writes its record (JSON) to
// record_path. Returns 0 (a failed point is in the record, not in the exit code).
int point_worker_main(const std::vector<SweepPoint>& points, std::size_t i,
                      const std::filesystem::path& base, const RunOptions& opt,
                      const std::string& record_path);

}  // namespace bedwave::pipeline
