// Running a scene: each stage of [scene].stages in order, writing OUT/scene.toml,
// OUT/results.h5 and OUT/summary.json (SPEC section 6). Data written by a stage is flushed
// before the next starts, so a failure keeps everything finished so far.
#pragma once

#include <string>
#include <vector>

#include "core/json.hpp"
#include "core/scene.hpp"

namespace bedwave::app {

struct RunOptions {
    std::string out_dir;
    bool resume = false;
    bool quiet = false;
};

// Runs one scene (one sweep point). Throws RunError if a stage fails; outputs so far stay.
void run_scene(const Scene& scene, const RunOptions& opt);

// Runs every point of a scene file (a [sweep] expands into OUT/<index>_<label>/...).
// Returns the number of failed points (each reported on stderr).
int run_scene_file(const std::string& path, const std::vector<Override>& overrides,
                   const RunOptions& opt);

}  // namespace bedwave::app
