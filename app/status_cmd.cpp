#include "app/status_cmd.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>

#include "core/errors.hpp"
#include "core/json.hpp"
#include "core/scene.hpp"
#include "dem/checkpoint.hpp"

namespace bedwave::app {

namespace fs = std::filesystem;

namespace {

// The longest the run's scene lets it go (derived.t_run: t_spinup, or t_spinup_max when "auto",
// plus t_average, its maximum when "auto") from DIR/scene.toml, or the parent's for a
// realization directory. -1 when none parses. Each scene file is parsed once per command.
using EndCache = std::map<fs::path, double>;

double planned_end(const fs::path& d, EndCache& cache) {
    for (const fs::path& f : {d / "scene.toml", d.parent_path() / "scene.toml"}) {
        if (!fs::exists(f)) continue;
        if (const auto it = cache.find(f); it != cache.end()) return it->second;
        double t = -1.0;
        try {
            t = parse_scene_file(f.string()).derived.t_run;
        } catch (const std::exception&) {
        }
        cache.emplace(f, t);
        return t;
    }
    return -1.0;
}

// realization_<i> of a run with a summary.json: the end of that realization's last averaging
// window there, or -1.
double finished_at(const fs::path& d) {
    const std::string name = d.filename().string();
    const std::string prefix = "realization_";
    const fs::path summary = d.parent_path() / "summary.json";
    if (name.rfind(prefix, 0) != 0 || !fs::exists(summary)) return -1.0;
    try {
        const std::size_t i = std::stoul(name.substr(prefix.size()));
        const json::Value s = json::parse_file(summary.string());
        const json::Value* per = json::find_path(s, "dem.wave.per_realization");
        if (!per || !per->is_array() || i >= per->size()) return -1.0;
        const json::Value* ends = json::find(per->at(i), "window_t_end");
        if (!ends || !ends->is_array() || ends->empty()) return -1.0;
        return ends->back().get<double>();
    } catch (const std::exception&) {
        return -1.0;
    }
}

RunStatus status_of(const fs::path& d, EndCache& cache) {
    RunStatus r;
    r.dir = d.string();
    r.t_end_max = planned_end(d, cache);
    if (fs::exists(d / "summary.json")) {
        try {
            const json::Value s = json::parse_file((d / "summary.json").string());
            if (const json::Value* st = json::find(s, "status"); st && st->is_string())
                r.status = st->get<std::string>();
        } catch (const std::exception&) {
            r.status = "(unreadable summary.json)";
        }
    }
    r.finished_t = finished_at(d);
    const fs::path ck = d / "checkpoint.bin";
    if (!fs::exists(ck)) return r;
    r.has_checkpoint = true;
    std::error_code ec;
    const auto written = fs::last_write_time(ck, ec);
    if (!ec)
        r.checkpoint_age_s =
            std::chrono::duration<double>(fs::file_time_type::clock::now() - written).count();
    try {
        const dem::Checkpoint c =
            dem::parse_checkpoint(dem::read_checkpoint_bytes(ck.string()), ck.string());
        r.phase = c.phase == 1 ? "averaging" : "spin-up";
        r.t = c.timeseries.t.empty() ? 0.0 : c.timeseries.t.back();
        r.t_average_start =
            c.average_start_step >= 0 ? static_cast<double>(c.average_start_step) * c.dt : -1.0;
        r.snapshots = static_cast<long long>(c.average_snapshots);
        r.particles = static_cast<long long>(c.particles);
    } catch (const std::exception& e) {
        r.error = e.what();
    }
    return r;
}

bool is_run_dir(const fs::path& d) {
    return fs::exists(d / "checkpoint.bin") || fs::exists(d / "summary.json");
}

void collect(const fs::path& d, int depth, std::vector<RunStatus>& out, EndCache& cache) {
    if (is_run_dir(d)) out.push_back(status_of(d, cache));
    if (depth == 0) return;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(d, ec)) {
        if (!e.is_directory() || e.path().filename().string().rfind('.', 0) == 0) continue;
        collect(e.path(), depth - 1, out, cache);
    }
}

}  // namespace

std::vector<RunStatus> find_run_status(const std::string& dir) {
    std::vector<RunStatus> out;
    EndCache cache;
    if (fs::is_directory(dir)) collect(dir, 3, out, cache);
    std::sort(out.begin(), out.end(),
              [](const RunStatus& a, const RunStatus& b) { return a.dir < b.dir; });
    return out;
}

int status_command(const std::string& dir) {
    const std::vector<RunStatus> runs = find_run_status(dir);
    if (runs.empty()) {
        throw InputError("status dir", '"' + dir + '"',
                         "a directory holding run directories (a checkpoint.bin or a "
                         "summary.json in it or in its subdirectories)");
    }
    for (const RunStatus& r : runs) {
        if (r.finished_t >= 0.0) {
            std::printf(
                "%s: finished, averaged to t = %.1f (the run's summary.json); %lld "
                "particles\n",
                r.dir.c_str(), r.finished_t, r.particles);
            continue;
        }
        std::printf("%s: %s", r.dir.c_str(), r.status.empty() ? "(no summary)" : r.status.c_str());
        if (!r.error.empty()) {
            std::printf("; checkpoint unreadable: %s", r.error.c_str());
        } else if (r.has_checkpoint) {
            std::printf("; checkpoint at t = %.1f", r.t);
            // A complete run may have stopped early at its target error: no percentage then.
            if (r.t_end_max > 0.0 && r.status == "complete")
                std::printf(" (its scene allowed at most %.0f)", r.t_end_max);
            else if (r.t_end_max > 0.0)
                std::printf(" of at most %.0f (%.0f %%)", r.t_end_max, 100.0 * r.t / r.t_end_max);
            if (r.checkpoint_age_s >= 0.0)
                std::printf(", written %.0f min ago", r.checkpoint_age_s / 60.0);
            std::printf(", %s", r.phase.c_str());
            if (r.t_average_start >= 0.0)
                std::printf(" since t = %.1f (%.1f time units, %lld snapshots)", r.t_average_start,
                            r.t - r.t_average_start, r.snapshots);
            std::printf(", %lld particles", r.particles);
        }
        std::printf("\n");
    }
    return 0;
}

}  // namespace bedwave::app
