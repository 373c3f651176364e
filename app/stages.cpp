#include "app/stages.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "app/stage_impl.hpp"
#include "core/errors.hpp"
#include "core/version.hpp"

namespace bedwave::app {

namespace fs = std::filesystem;

namespace {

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

std::string sanitize(const std::string& s) {
    std::string r;
    for (char c : s) {
        r += (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '_')
                 ? c
                 : '_';
    }
    return r;
}

}  // namespace

void run_scene(const Scene& scene, const RunOptions& opt) {
    const fs::path out = opt.out_dir;
    fs::create_directories(out);
    write_text_atomic(out / "scene.toml", write_scene_toml(scene));

    StageContext ctx{scene, opt, out, json::Value::object(), {}, {}};
    ctx.summary["scene"] = scene.scene.name;
    ctx.summary["version"] = version();
    ctx.summary["stages"] = json::Value::array();
    for (const auto& st : scene.scene.stages) ctx.summary["stages"].push_back(st);
    auto flush_summary = [&] {
        write_text_atomic(out / "summary.json", json::dump(ctx.summary) + "\n");
    };
    flush_summary();
    ctx.open_results();
    for (const auto& st : scene.scene.stages) {
        const auto t0 = std::chrono::steady_clock::now();
        try {
            run_stage(st, ctx);
        } catch (const RunError& e) {
            ctx.summary["failed_stage"] = st;
            ctx.summary["failure"] = e.what();
            flush_summary();
            throw RunError("stage '" + st + "': " + e.what());
        }
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        ctx.summary["stage_wall_s"][st] = wall;
        flush_summary();
    }
}

// Rank of this process when started by mpirun (OpenMPI or MPICH/PMI), 0 otherwise.
static int launcher_rank() {
    for (const char* v : {"OMPI_COMM_WORLD_RANK", "PMI_RANK", "PMIX_RANK"}) {
        if (const char* r = std::getenv(v)) return std::atoi(r);
    }
    return 0;
}

int run_scene_file(const std::string& path, const std::vector<Override>& overrides,
                   const RunOptions& opt_in) {
    RunOptions opt = opt_in;
    // Under mpirun every rank runs the scene (the PETSc integrator shares the work); only rank 0
    // writes OUT. The other ranks write to a scratch directory, so no file is written twice.
    // PARTIAL (issue 7): sweeps and DEM realizations are not distributed over ranks yet.
    if (const int rank = launcher_rank(); rank > 0) {
        opt.out_dir = (fs::temp_directory_path() /
                       ("bedwave_rank" + std::to_string(rank) + "_" + std::to_string(::getpid())))
                          .string();
        opt.quiet = true;
    }
    const auto points = expand_sweep_file(path, overrides);  // validates every point first
    const std::string base = opt.out_dir.empty()
                                 ? (fs::path("runs") / sanitize(points.front().scene.scene.name.substr(
                                                           0, points.front().scene.scene.name.find('['))))
                                       .string()
                                 : opt.out_dir;
    int failed = 0;
    for (std::size_t i = 0; i < points.size(); ++i) {
        RunOptions o = opt;
        o.out_dir = points.size() == 1
                        ? base
                        : (fs::path(base) / (std::to_string(i) + "_" + sanitize(points[i].label)))
                              .string();
        try {
            run_scene(points[i].scene, o);
        } catch (const RunError& e) {
            std::fprintf(stderr, "bedwave: run failed (%s): %s\n", o.out_dir.c_str(), e.what());
            ++failed;
        }
    }
    if (points.size() > 1) {
        std::fprintf(stderr, "bedwave: %zu sweep points, %d failed\n", points.size(), failed);
    }
    return failed;
}

}  // namespace bedwave::app
