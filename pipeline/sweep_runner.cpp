#include "pipeline/sweep_runner.hpp"

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "core/errors.hpp"
#include "pipeline/mpi_env.hpp"
#include "pipeline/sweep_workers.hpp"

namespace bedwave::pipeline {

namespace fs = std::filesystem;

namespace {

std::string read_text(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    if (!in) return {};
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

// scene.toml without the lines that carry the build's version (a rebuilt binary must not
// rerun a finished sweep) and without the scene's name (a label: the same physics under
// another name is the same run, which --reuse relies on).
std::string comparable_scene_text(const std::string& toml) {
    std::istringstream in(toml);
    std::string line, out, table;
    while (std::getline(in, line)) {
        if (line.rfind('[', 0) == 0) table = line;
        if (line.rfind("version", 0) == 0 ||
            (line.rfind('#', 0) == 0 && line.find("version") != std::string::npos) ||
            (table == "[scene]" && line.rfind("name = ", 0) == 0)) {
            continue;
        }
        out += line;
        out += '\n';
    }
    return out;
}

bool run_is_complete(const fs::path& dir, const std::string& comparable) {
    try {
        if (!fs::exists(dir / "summary.json") || !fs::exists(dir / "scene.toml")) return false;
        const json::Value s = json::parse_file((dir / "summary.json").string());
        const json::Value* st = json::find(s, "status");
        if (st == nullptr || !st->is_string() || st->get<std::string>() != "complete") return false;
        // Read back and written again by this build, so that a key added since (written
        // with its default) does not make every finished run look like another scene.
        const std::string stored = read_text(dir / "scene.toml");
        if (comparable_scene_text(stored) == comparable) return true;
        const Scene back = parse_scene_string(stored, {}, (dir / "scene.toml").string());
        return comparable_scene_text(write_scene_toml(back)) == comparable;
    } catch (const std::exception&) {
        return false;  // unreadable, or a key this build no longer has: run it again
    }
}

// Copies a finished run into dir: every file but the checkpoints (the run is complete; they
// are large and a copy would only be read by a --resume that never happens).
void copy_run(const fs::path& from, const fs::path& to) {
    fs::create_directories(to);
    for (auto it = fs::recursive_directory_iterator(from); it != fs::recursive_directory_iterator();
         ++it) {
        const fs::path rel = fs::relative(it->path(), from);
        if (it->is_directory()) {
            fs::create_directories(to / rel);
        } else if (it->is_regular_file() && it->path().filename() != "checkpoint.bin") {
            fs::copy_file(it->path(), to / rel, fs::copy_options::overwrite_existing);
        }
    }
    write_text_atomic(to / "reused_from.txt", fs::absolute(from).string() + "\n");
}

const char* runner_name(Distribution how) {
    switch (how) {
        case Distribution::Mpi:
            return "mpi";
        case Distribution::Jobs:
            return "jobs";
        case Distribution::Serial:
            break;
    }
    return "serial";
}

void write_sweep_json(const fs::path& base, const std::vector<SweepPoint>& points,
                      const std::vector<PointRecord>& recs, Distribution how, int workers,
                      double wall) {
    json::Value js = json::Value::object();
    const std::string& name = points.front().scene.scene.name;
    js["scene"] = name.substr(0, name.find('['));
    js["runner"] = runner_name(how);
    js["workers"] = workers;
    js["wall_s"] = wall;
    int done = 0, failed = 0, skipped = 0, pending = 0, unselected = 0;
    js["points"] = json::Value::array();
    for (const auto& r : recs) {
        done += r.status == "done";
        failed += r.status == "failed";
        skipped += r.status == "skipped-done";
        pending += r.status == "pending";
        unselected += r.status == "not-selected";
        js["points"].push_back(to_json(r));
    }
    js["counts"]["done"] = done;
    js["counts"]["failed"] = failed;
    js["counts"]["skipped-done"] = skipped;
    if (pending > 0) js["counts"]["pending"] = pending;
    if (unselected > 0) js["counts"]["not-selected"] = unselected;
    write_text_atomic(base / "sweep.json", json::dump(js) + "\n");
}

PointRecord blank_record(const SweepPoint& p, std::size_t i) {
    PointRecord r;
    r.index = i;
    r.label = p.label;
    r.dir = point_dir_name(i, p.label);
    return r;
}

}  // namespace

void write_text_atomic(const fs::path& p, const std::string& text) {
    const fs::path tmp = p.string() + ".tmp";
    {
        std::ofstream o(tmp, std::ios::binary);
        if (!o) throw RunError("cannot write " + tmp.string());
        o << text;
        if (!o) throw RunError("cannot write " + tmp.string());
    }
    fs::rename(tmp, p);
}

json::Value to_json(const PointRecord& r) {
    json::Value v = json::Value::object();
    v["index"] = static_cast<long long>(r.index);
    v["label"] = r.label;
    v["dir"] = r.dir;
    v["status"] = r.status;
    v["failure"] = r.failure;
    v["wall_s"] = r.wall_s;
    v["worker"] = r.worker;
    return v;
}

PointRecord point_record_from_json(const json::Value& v) {
    PointRecord r;
    r.index = static_cast<std::size_t>(v.at("index").get<std::int64_t>());
    r.label = v.at("label").get<std::string>();
    r.dir = v.at("dir").get<std::string>();
    r.status = v.at("status").get<std::string>();
    r.failure = v.at("failure").get<std::string>();
    r.wall_s = v.at("wall_s").get<double>();
    r.worker = static_cast<int>(v.at("worker").get<std::int64_t>());
    return r;
}

std::string sanitize_name(const std::string& s) {
    std::string r;
    for (char c : s) {
        r += (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '_')
                 ? c
                 : '_';
    }
    return r;
}

std::string point_dir_name(std::size_t i, const std::string& label) {
    return std::to_string(i) + "_" + sanitize_name(label);
}

bool point_is_complete(const fs::path& dir, const Scene& scene) {
    return run_is_complete(dir, comparable_scene_text(write_scene_toml(scene)));
}

std::optional<fs::path> find_complete_run(const std::vector<std::string>& roots,
                                          const Scene& scene) {
    const std::string want = comparable_scene_text(write_scene_toml(scene));
    for (const auto& root : roots) {
        std::vector<fs::path> dirs = {root};
        std::error_code ec;
        for (const auto& a : fs::directory_iterator(root, ec)) {
            if (!a.is_directory() || a.path().filename().string().rfind('.', 0) == 0) continue;
            dirs.push_back(a.path());
            for (const auto& b : fs::directory_iterator(a.path(), ec)) {
                if (b.is_directory()) dirs.push_back(b.path());
            }
        }
        std::sort(dirs.begin(), dirs.end());  // the same choice on every file system
        for (const auto& d : dirs) {
            if (run_is_complete(d, want)) return d;
        }
    }
    return std::nullopt;
}

int reuse_complete_runs(const std::vector<SweepPoint>& points, const fs::path& base,
                        const std::vector<std::string>& roots) {
    int reused = 0;
    for (std::size_t i = 0; i < points.size(); ++i) {
        const fs::path dir = base / point_dir_name(i, points[i].label);
        if (point_is_complete(dir, points[i].scene)) continue;
        const auto from = find_complete_run(roots, points[i].scene);
        if (!from) continue;
        if (fs::exists(dir)) fs::remove_all(dir);  // an unfinished run of the same point
        copy_run(*from, dir);
        std::fprintf(stderr, "bedwave: sweep point %zu (%s): reused %s (the same scene)\n", i,
                     points[i].label.c_str(), from->string().c_str());
        ++reused;
    }
    return reused;
}

PointRecord run_point(const SweepPoint& point, std::size_t i, const fs::path& base,
                      const RunOptions& opt) {
    PointRecord r = blank_record(point, i);
    const fs::path dir = base / r.dir;
    if (point_is_complete(dir, point.scene)) {
        r.status = "skipped-done";
        return r;
    }
    RunOptions o = opt;
    o.out_dir = dir.string();
    o.realizations = Distribution::Serial;  // the point is the unit of distribution
    // --resume continues a point that has outputs; one that never started starts fresh.
    o.resume = opt.resume && fs::exists(dir / "results.h5");
    const auto t0 = std::chrono::steady_clock::now();
    try {
        run_scene(point.scene, o);
        r.status = "done";
    } catch (const std::exception& e) {
        // Any failure (also an InputError only the run could detect) fails this point alone.
        r.status = "failed";
        r.failure = e.what();
        std::fprintf(stderr, "bedwave: run failed (%s): %s\n", o.out_dir.c_str(), e.what());
        // A DEM run installs its own SIGINT/SIGTERM handler (checkpoint, then stop), so the
        // sweep's guard never saw the signal: its stop message is how the sweep learns of it.
        if (r.failure.find("stopped by SIGINT") != std::string::npos) StopGuard::note(SIGINT);
        if (r.failure.find("stopped by SIGTERM") != std::string::npos) StopGuard::note(SIGTERM);
    }
    r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
}

int point_worker_main(const std::vector<SweepPoint>& points, std::size_t i, const fs::path& base,
                      const RunOptions& opt, const std::string& record_path) {
    if (i >= points.size()) {
        throw InputError("--worker-point", std::to_string(i),
                         "[0, " + std::to_string(points.size()) + ")");
    }
    const PointRecord r = run_point(points[i], i, base, opt);
    write_text_atomic(record_path, json::dump(to_json(r)) + "\n");
    return 0;
}

std::vector<std::size_t> selected_points(const std::vector<long>& chosen, std::size_t n) {
    std::vector<std::size_t> order;
    if (chosen.empty()) {
        for (std::size_t i = 0; i < n; ++i) order.push_back(i);
        return order;
    }
    std::vector<bool> seen(n, false);
    for (const long i : chosen) {
        if (i < 0 || static_cast<std::size_t>(i) >= n || seen[static_cast<std::size_t>(i)]) {
            std::string list;
            for (const long j : chosen) {
                if (!list.empty()) list += ',';
                list += std::to_string(j);
            }
            throw InputError("--points", list,
                             "indices of this sweep's points in [0, " + std::to_string(n - 1) +
                                 "] (sweep.json \"index\"), each at most once");
        }
        seen[static_cast<std::size_t>(i)] = true;
        order.push_back(static_cast<std::size_t>(i));
    }
    return order;
}

int run_sweep(const std::vector<SweepPoint>& points, const fs::path& base, const RunOptions& opt,
              Distribution how) {
    const auto t0 = std::chrono::steady_clock::now();
    auto elapsed = [&] {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    };
    const std::size_t n = points.size();
    // --points: these, in this order (checked before anything is written); else all.
    const std::vector<std::size_t> order = selected_points(opt.points, n);
    std::vector<PointRecord> recs;
    for (std::size_t i = 0; i < n; ++i) recs.push_back(blank_record(points[i], i));
    const StopGuard stop_guard;  // Ctrl-C / SIGTERM: finish what runs, write sweep.json, stop
    const MpiWorld w = how == Distribution::Mpi ? mpi_world() : MpiWorld{};
    const bool root = w.rank == 0;
    if (root) fs::create_directories(base);
    if (root && !opt.reuse.empty()) reuse_complete_runs(points, base, opt.reuse);
    int workers = 1;
    // The points --points left out: finished ones say so, the others are not run this time.
    if (order.size() < n) {
        std::vector<bool> in(n, false);
        for (const std::size_t i : order) in[i] = true;
        for (std::size_t i = 0; i < n; ++i) {
            if (in[i]) continue;
            recs[i].status = point_is_complete(base / recs[i].dir, points[i].scene)
                                 ? "skipped-done"
                                 : "not-selected";
            recs[i].worker = -1;
        }
    }

    if (how == Distribution::Serial) {
        for (std::size_t k = 0; k < order.size() && StopGuard::signal_received() == 0; ++k) {
            const std::size_t i = order[k];
            recs[i] = run_point(points[i], i, base, opt);
            write_sweep_json(base, points, recs, how, workers, elapsed());
        }
    } else if (how == Distribution::Mpi) {
        workers = w.size;
        mpi_barrier();  // base exists before any rank writes into it
        json::Value mine = json::Value::array();
        for (std::size_t k = static_cast<std::size_t>(w.rank);
             k < order.size() && StopGuard::signal_received() == 0;
             k += static_cast<std::size_t>(w.size)) {
            const std::size_t i = order[k];
            PointRecord r = run_point(points[i], i, base, opt);
            r.worker = w.rank;
            mine.push_back(to_json(r));
        }
        const std::string text = json::dump(mine, 0);
        const auto all = mpi_gather_bytes(std::vector<std::uint8_t>(text.begin(), text.end()));
        for (const auto& bytes : all) {
            const json::Value arr = json::parse(std::string(bytes.begin(), bytes.end()));
            for (std::size_t k = 0; k < arr.size(); ++k) {
                PointRecord r = point_record_from_json(arr.at(k));
                recs[r.index] = r;
            }
        }
    } else {
        workers = opt.jobs;
        const fs::path rec_dir = base / ".workers";
        fs::create_directories(rec_dir);
        std::vector<std::vector<std::string>> tasks;
        std::vector<std::size_t> task_point;
        for (const std::size_t i : order) {
            if (point_is_complete(base / recs[i].dir, points[i].scene)) {
                recs[i].status = "skipped-done";
                recs[i].worker = -1;  // decided by the parent, no worker started
                continue;
            }
            tasks.push_back({"--worker-point", std::to_string(i), "--worker-record",
                             (rec_dir / ("point_" + std::to_string(i) + ".json")).string()});
            task_point.push_back(i);
        }
        write_sweep_json(base, points, recs, how, workers, elapsed());
        run_worker_pool(
            worker_argv(opt, base.string()), tasks, opt.jobs, [&](const WorkerExit& ex) {
                const std::size_t i = task_point[ex.task];
                const fs::path rec = rec_dir / ("point_" + std::to_string(i) + ".json");
                try {
                    recs[i] = point_record_from_json(json::parse_file(rec.string()));
                } catch (const std::exception&) {
                    // The worker died before writing its record (crash, kill, bad input).
                    recs[i].status = "failed";
                    recs[i].failure = "worker " + describe_exit_status(ex.status) +
                                      " without a record (see its messages on stderr)";
                    recs[i].wall_s = ex.wall_s;
                    std::fprintf(stderr, "bedwave: run failed (%s): %s\n",
                                 (base / recs[i].dir).string().c_str(), recs[i].failure.c_str());
                }
                recs[i].worker = ex.slot;
                std::error_code ec;
                fs::remove(rec, ec);
                write_sweep_json(base, points, recs, how, workers, elapsed());
            });
        std::error_code ec;
        fs::remove(rec_dir, ec);  // only when empty
    }

    // Points not run (stopped by a signal) count as failed for the exit code.
    int failed = 0;
    if (root) {
        write_sweep_json(base, points, recs, how, workers, elapsed());
        int skipped = 0, pending = 0, unselected = 0;
        for (const auto& r : recs) {
            failed += r.status == "failed";
            skipped += r.status == "skipped-done";
            pending += r.status == "pending";
            unselected += r.status == "not-selected";
        }
        std::string left_out;
        if (unselected > 0) {
            left_out = ", ";
            left_out += std::to_string(unselected);
            left_out += " not selected (--points)";
        }
        std::fprintf(stderr,
                     "bedwave: %zu sweep points, %d failed, %d skipped (finished before)%s%s\n", n,
                     failed, skipped, left_out.c_str(), failed > 0 ? "; see sweep.json" : "");
        if (pending > 0) {
            std::fprintf(stderr,
                         "bedwave: stopped by a signal: %d points not run; the same command "
                         "continues the sweep\n",
                         pending);
        }
        failed += pending;
    }
    return how == Distribution::Mpi ? mpi_broadcast_int(failed) : failed;
}

}  // namespace bedwave::pipeline
