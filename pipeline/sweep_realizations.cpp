#include "pipeline/sweep_realizations.hpp"

#include <cstdio>

#include "core/byte_file.hpp"
#include "core/errors.hpp"
#include "dem/observers_bytes.hpp"
#include "pipeline/mpi_env.hpp"
#include "pipeline/sweep_runner.hpp"
#include "pipeline/sweep_workers.hpp"

namespace bedwave::pipeline {

namespace fs = std::filesystem;

namespace {

constexpr std::uint32_t kOutcomeMagic = 0x42575232;  // "BWR2": with the "auto" averaging

void put_string(dem::ByteWriter& w, const std::string& s) {
    w.put_vector(std::vector<char>(s.begin(), s.end()));
}
std::string get_string(dem::ByteReader& r) {
    const auto v = r.get_vector<char>();
    return {v.begin(), v.end()};
}

// Set when this rank has joined the MPI realization gather (at most once per process).
bool g_mpi_gather_joined = false;

RealizationOutcome failed_outcome(int r, std::string why, int worker) {
    RealizationOutcome o;
    o.index = r;
    o.error = std::move(why);
    o.worker = worker;
    return o;
}

}  // namespace

std::vector<std::uint8_t> encode_outcome(const RealizationOutcome& o) {
    dem::ByteWriter w;
    w.put(kOutcomeMagic);
    w.put<std::int32_t>(o.index);
    w.put<std::int32_t>(o.worker);
    w.put<std::uint8_t>(o.input_error ? 1 : 0);
    put_string(w, o.error);
    const dem::DemRunResult& r = o.run;
    w.put(r.particles);
    w.put(r.steps);
    w.put(r.dt);
    w.put(r.t_collision);
    w.put(r.wall_s);
    w.put(r.particle_steps_per_s);
    w.put(r.observer_wall_s);
    w.put(r.superficial_velocity);
    w.put(r.superficial_velocity_grid);
    w.put(r.box_average);
    w.put_vector(r.timeseries.t);
    w.put_vector(r.timeseries.temperature);
    w.put_vector(r.timeseries.kinetic_energy);
    w.put_vector(r.timeseries.superficial_velocity);
    w.put_vector(r.timeseries.superficial_velocity_grid);
    w.put_vector(r.timeseries.pressure);
    w.put(r.t_spinup_used);
    w.put<std::uint8_t>(r.spinup_converged ? 1 : 0);
    w.put<std::uint8_t>(r.completed ? 1 : 0);
    put_string(w, r.stop_reason);
    w.put(r.t_average_used);
    w.put<std::uint8_t>(r.target_reached ? 1 : 0);
    w.put_bytes(o.observer && o.error.empty() ? o.observer->save_state()
                                              : std::vector<std::uint8_t>{});
    return w.take();
}

RealizationOutcome decode_outcome(const std::vector<std::uint8_t>& bytes, const Scene& scene) {
    dem::ByteReader rd(bytes, "realization outcome");
    if (rd.get<std::uint32_t>() != kOutcomeMagic) rd.fail();
    RealizationOutcome o;
    o.index = rd.get<std::int32_t>();
    o.worker = rd.get<std::int32_t>();
    o.input_error = rd.get<std::uint8_t>() != 0;
    o.error = get_string(rd);
    dem::DemRunResult& r = o.run;
    r.particles = rd.get<long long>();
    r.steps = rd.get<long long>();
    r.dt = rd.get<double>();
    r.t_collision = rd.get<double>();
    r.wall_s = rd.get<double>();
    r.particle_steps_per_s = rd.get<double>();
    r.observer_wall_s = rd.get<double>();
    r.superficial_velocity = rd.get<double>();
    r.superficial_velocity_grid = rd.get<double>();
    r.box_average = rd.get<dem::DemBoxAverage>();
    r.timeseries.t = rd.get_vector<double>();
    r.timeseries.temperature = rd.get_vector<double>();
    r.timeseries.kinetic_energy = rd.get_vector<double>();
    r.timeseries.superficial_velocity = rd.get_vector<double>();
    r.timeseries.superficial_velocity_grid = rd.get_vector<double>();
    r.timeseries.pressure = rd.get_vector<double>();
    r.t_spinup_used = rd.get<double>();
    r.spinup_converged = rd.get<std::uint8_t>() != 0;
    r.completed = rd.get<std::uint8_t>() != 0;
    r.stop_reason = get_string(rd);
    r.t_average_used = rd.get<double>();
    r.target_reached = rd.get<std::uint8_t>() != 0;
    const auto state = rd.get_vector<std::uint8_t>();
    if (!rd.done()) rd.fail();
    if (o.error.empty()) {
        o.observer = std::make_shared<dem::WaveObserver>(scene, o.index);
        o.observer->restore_state(state);
    }
    return o;
}

fs::path realization_dir(const fs::path& point_out, int R, int r) {
    return R == 1 ? point_out : point_out / ("realization_" + std::to_string(r));
}

std::vector<RealizationOutcome> run_realizations(const Scene& scene, const fs::path& point_out,
                                                 const RunOptions& opt) {
    const int R = scene.dem.realizations;
    std::vector<RealizationOutcome> out;
    if (opt.realizations == Distribution::Mpi) {
        const MpiWorld w = mpi_world();
        g_mpi_gather_joined = true;
        // Realization r on rank r % size; each rank ships its outcomes as one buffer:
        // [count][len, outcome bytes]...
        dem::ByteWriter mine;
        std::vector<std::vector<std::uint8_t>> encoded;
        for (int r = w.rank; r < R; r += w.size) {
            RealizationOutcome o = run_realization(scene, r, point_out, opt);
            o.worker = w.rank;
            encoded.push_back(encode_outcome(o));
        }
        mine.put<std::uint64_t>(encoded.size());
        for (const auto& e : encoded) mine.put_bytes(e);
        const auto all = mpi_gather_bytes(mine.take());
        if (w.rank != 0) return {};
        std::vector<RealizationOutcome> by_index(static_cast<std::size_t>(R));
        std::vector<bool> seen(static_cast<std::size_t>(R), false);
        for (const auto& buf : all) {
            dem::ByteReader rd(buf, "gathered realizations");
            const auto count = rd.get<std::uint64_t>();
            for (std::uint64_t k = 0; k < count; ++k) {
                RealizationOutcome o = decode_outcome(rd.get_vector<std::uint8_t>(), scene);
                if (o.index < 0 || o.index >= R) rd.fail();
                seen[static_cast<std::size_t>(o.index)] = true;
                by_index[static_cast<std::size_t>(o.index)] = std::move(o);
            }
        }
        for (int r = 0; r < R; ++r) {
            if (!seen[static_cast<std::size_t>(r)]) {
                by_index[static_cast<std::size_t>(r)] =
                    failed_outcome(r, "no outcome came back from its rank", r % w.size);
            }
        }
        return by_index;
    }
    if (opt.realizations == Distribution::Jobs && opt.jobs > 1 && R > 1) {
        const fs::path rec_dir = point_out / ".workers";
        fs::create_directories(rec_dir);
        std::vector<std::vector<std::string>> tasks;
        for (int r = 0; r < R; ++r) {
            tasks.push_back({"--worker-realization", std::to_string(r), "--worker-record",
                             (rec_dir / ("realization_" + std::to_string(r) + ".bin")).string()});
        }
        std::vector<RealizationOutcome> by_index(static_cast<std::size_t>(R));
        for (int r = 0; r < R; ++r) {
            by_index[static_cast<std::size_t>(r)] =
                failed_outcome(r, "not started: the ensemble was stopped by a signal", -1);
        }
        const StopGuard stop_guard;
        run_worker_pool(
            worker_argv(opt, point_out.string()), tasks, opt.jobs, [&](const WorkerExit& ex) {
                const int r = static_cast<int>(ex.task);
                const fs::path rec = rec_dir / ("realization_" + std::to_string(r) + ".bin");
                RealizationOutcome o;
                try {
                    o = decode_outcome(read_file_bytes(rec.string()), scene);
                } catch (const std::exception&) {
                    o = failed_outcome(r,
                                       "worker " + describe_exit_status(ex.status) +
                                           " without an outcome (see stderr)",
                                       ex.slot);
                }
                o.worker = ex.slot;
                std::error_code ec;
                fs::remove(rec, ec);
                by_index[static_cast<std::size_t>(r)] = std::move(o);
            });
        std::error_code ec;
        fs::remove(rec_dir, ec);
        return by_index;
    }
    for (int r = 0; r < R; ++r) {
        out.push_back(run_realization(scene, r, point_out, opt));
        const auto& o = out.back();
        if (!o.error.empty() || !o.run.completed) break;  // the serial loop stops at a failure
    }
    return out;
}

void join_mpi_realizations_if_missed() {
    if (g_mpi_gather_joined) return;
    g_mpi_gather_joined = true;
    dem::ByteWriter none;
    none.put<std::uint64_t>(0);
    (void)mpi_gather_bytes(none.take());
}

int realization_worker_main(const Scene& scene, int r, const RunOptions& opt,
                            const std::string& record_path) {
    if (r < 0 || r >= scene.dem.realizations) {
        throw InputError("--worker-realization", std::to_string(r),
                         "[0, " + std::to_string(scene.dem.realizations) + ")");
    }
    const RealizationOutcome o = run_realization(scene, r, opt.out_dir, opt);
    write_file_bytes_atomic(record_path, encode_outcome(o));
    return 0;
}

}  // namespace bedwave::pipeline
