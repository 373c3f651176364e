#include "dem/run.hpp"

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>

#include "core/errors.hpp"
#include "core/progress.hpp"
#include "dem/backend.hpp"
#include "dem/checkpoint.hpp"
#include "dem/native_backend.hpp"

namespace bedwave::dem {

namespace {

volatile std::sig_atomic_t g_stop_signal = 0;

extern "C" void on_stop_signal(int sig) {
    g_stop_signal = sig;
}

// Installs the SIGINT/SIGTERM handlers for the run and restores the previous ones after.
class SignalGuard {
  public:
    SignalGuard() {
        g_stop_signal = 0;
        old_int_ = std::signal(SIGINT, on_stop_signal);
        old_term_ = std::signal(SIGTERM, on_stop_signal);
    }
    ~SignalGuard() {
        std::signal(SIGINT, old_int_);
        std::signal(SIGTERM, old_term_);
    }
    SignalGuard(const SignalGuard&) = delete;
    SignalGuard& operator=(const SignalGuard&) = delete;

  private:
    void (*old_int_)(int);
    void (*old_term_)(int);
};

long long steps_for(double t, double dt) {
    return std::max<long long>(1, std::llround(t / dt));
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

RunSchedule run_schedule(const DemConfig& d, double dt, bool have_sink) {
    RunSchedule r;
    r.snapshot_steps = steps_for(d.snapshot_interval, dt);
    // Spin-up length as a whole number of snapshot intervals (rounded to the nearest), so a
    // spin-up of 2 with snapshots every 0.5 takes exactly 4 snapshots whatever dt rounding does.
    const double t_snap = static_cast<double>(r.snapshot_steps) * dt;
    const double t_spin = d.t_spinup_auto && have_sink ? d.t_spinup_max : d.t_spinup;
    r.spinup_steps = std::llround(t_spin / t_snap) * r.snapshot_steps;
    r.average_snapshots = std::llround(d.t_average / t_snap);
    r.checkpoint_steps = d.checkpoint_interval > 0.0 ? steps_for(d.checkpoint_interval, dt) : 0;
    return r;
}

void check_run_config(const DemConfig& d) {
    if (!(d.snapshot_interval > 0.0))
        throw InputError("dem.snapshot_interval", std::to_string(d.snapshot_interval), "> 0");
    if (!(d.t_average >= 0.0))
        throw InputError("dem.t_average", std::to_string(d.t_average), ">= 0");
    if (!(d.t_spinup >= 0.0)) throw InputError("dem.t_spinup", std::to_string(d.t_spinup), ">= 0");
    if (!(d.checkpoint_interval >= 0.0))
        throw InputError("dem.checkpoint_interval", std::to_string(d.checkpoint_interval), ">= 0");
}

DemRunResult run_dem(Backend& b, const Scene& scene, const DemRunIo& io, SnapshotSink* sink,
                     std::chrono::steady_clock::time_point started) {
    const auto& d = scene.dem;
    check_run_config(d);
    const double dt = b.dt();
    // Rank 0's sink steers the run; a collective backend's ranks follow it.
    const bool have_sink = b.from_root(sink != nullptr ? 1 : 0) != 0;
    // Everything is counted in steps; the snapshot interval is a whole number of steps.
    const RunSchedule sched = run_schedule(d, dt, have_sink);
    const long long n_snap = sched.snapshot_steps;
    const bool auto_spinup = d.t_spinup_auto && have_sink;
    const long long spin_steps = sched.spinup_steps;
    const long long avg_snaps = sched.average_snapshots;
    const long long ckpt_steps = sched.checkpoint_steps;
    const bool auto_average = d.t_average_auto && have_sink;
    const double t_snap = static_cast<double>(n_snap) * dt;
    const long long min_snaps = std::max<long long>(1, std::llround(d.t_average_min / t_snap));
    const long long check_snaps = std::max<long long>(1, std::llround(d.t_average_check / t_snap));
    // Rank 0's choice: save is collective for a collective backend.
    const bool checkpoints =
        b.from_root(!io.output_dir.empty() && b.checkpoints_supported() ? 1 : 0) != 0;
    const std::string ckpt_path = io.output_dir + "/checkpoint.bin";

    DemRunResult res;
    res.particles = static_cast<long long>(b.size());
    res.dt = dt;
    res.t_collision = b.t_collision();
    res.box_average.phi = static_cast<double>(b.size()) * kMass / b.box().volume();
    res.spinup_converged = !d.t_spinup_auto || have_sink;

    Checkpoint st;  // the driver's state, also what a checkpoint holds
    st.particles = b.size();
    st.dt = dt;
    st.seed = d.seed;
    st.realization = io.realization;
    st.threads = b.threads();
    st.coupling_steps = d.coupling_steps;
    if (!res.spinup_converged) st.spinup_converged = 0;

    st.backend = b.name();
    // Rank 0's run directory decides (under mpiexec the other ranks write to scratch).
    if (b.from_root(io.resume ? 1 : 0) != 0) {
        if (!b.checkpoints_supported())
            throw InputError("--resume", "set", "a DEM backend that writes checkpoints");
        // Rank 0 reads, every rank parses the same bytes: every rank accepts or refuses alike.
        std::vector<std::uint8_t> bytes;
        if (b.root()) bytes = read_checkpoint_bytes(ckpt_path);
        b.broadcast_from_root(bytes);
        if (bytes.empty()) throw RunError("cannot resume: no checkpoint at " + ckpt_path);
        Checkpoint c = parse_checkpoint(bytes, ckpt_path);
        bytes = {};
        if (c.backend != st.backend) {
            throw RunError("checkpoint " + ckpt_path + " was written by the " + c.backend +
                           " DEM backend; this run uses dem.backend = \"" + st.backend + "\"");
        }
        if (c.particles != st.particles || c.dt != st.dt || c.seed != st.seed ||
            c.realization != st.realization || c.threads != st.threads) {
            throw RunError("checkpoint " + ckpt_path +
                           " belongs to another run (particles, dt, seed, realization or thread "
                           "count differ; with LAMMPS the thread count is the MPI rank count); a "
                           "bit-exact resume needs the same scene and threads");
        }
        if (c.coupling_steps != st.coupling_steps) {
            // Another k would go on with a different coupling unrecorded in the run's outputs.
            throw RunError("checkpoint " + ckpt_path + " was written with dem.coupling_steps = " +
                           std::to_string(c.coupling_steps) + "; this run has " +
                           std::to_string(st.coupling_steps) +
                           ": resume with the same value, or start the run again");
        }
        b.restore(c);
        if (sink) sink->restore_state(c.sink_state);
        st = std::move(c);
    }
    // Begin in averaging right away when there is no spin-up.
    if (st.phase == 0 && spin_steps == 0 && !auto_spinup) {
        st.phase = 1;
        st.average_start_step = b.steps_done();
    }

    auto save = [&] {
        if (!checkpoints) return;
        b.save(st);  // collective for a collective backend
        st.sink_state = sink ? sink->save_state() : std::vector<std::uint8_t>{};
        int ok = 1;
        std::string why;
        if (b.root()) {
            try {
                write_checkpoint(ckpt_path, st);
            } catch (const std::exception& e) {
                ok = 0;
                why = e.what();
            }
        }
        st.backend_state = {};  // can be large (LAMMPS: its restart file)
        // A failure on rank 0 stops every rank (none may wait in a collective).
        if (b.from_root(ok) == 0)
            throw RunError(b.root() ? why : "rank 0 could not write " + ckpt_path);
    };
    if (checkpoints && b.root()) std::filesystem::create_directories(io.output_dir);

    const double t_end_est = static_cast<double>(spin_steps) * dt + d.t_average;
    Progress progress("dem", t_end_est, io.quiet || !b.root());
    SignalGuard guard;
    const bool want_pairs = sink && sink->wants_pair_forces();
    long long stepped = 0;
    double step_wall = 0.0;
    double observer_wall = 0.0;  // in the sink's snapshots and samples (gathers included)
    long long last_ckpt = b.steps_done();
    int stop_signal = 0;  // the signal every rank has agreed to stop on

    bool done = st.phase == 1 && st.average_snapshots >= avg_snaps;
    bool target_reached = false;
    // coarse.samples_per_snapshot: samples at step offsets j n_snap/m of each averaging interval.
    const long long samples = samples_per_snapshot(
        static_cast<int>(b.from_root(sink ? std::max(1, sink->samples_per_snapshot()) : 1)),
        scene.coarse.samples_per_snapshot_set, n_snap);
    const std::string label = b.label();
    while (!done) {
        const long long next = (b.steps_done() / n_snap + 1) * n_snap;
        const long long base = next - n_snap;
        while (b.steps_done() < next) {
            // The next stop: the following sample step (averaging phase only), or the snapshot.
            long long stop = next;
            if (st.phase == 1)
                for (long long j = 1; j < samples; ++j)
                    if (base + j * n_snap / samples > b.steps_done()) {
                        stop = base + j * n_snap / samples;
                        break;
                    }
            const long long k = std::min(b.max_advance(), stop - b.steps_done());
            const bool at_stop = b.steps_done() + k == stop;
            const auto t0 = std::chrono::steady_clock::now();
            b.advance(k, at_stop, at_stop && want_pairs);
            step_wall += seconds_since(t0);
            stepped += k;
            if (at_stop && stop < next) {
                const auto s0 = std::chrono::steady_clock::now();
                b.gather();
                if (sink)
                    sink->on_sample(b.time(), b.state(), b.geometry(),
                                    want_pairs ? &b.pair_forces() : nullptr);
                observer_wall += seconds_since(s0);
            }
            stop_signal = b.max_over_ranks(g_stop_signal);
            if (stop_signal != 0 && b.steps_done() < next && b.resumable_now()) break;
        }
        if (b.steps_done() < next) {  // interrupted between snapshots
            break;
        }
        b.gather();
        if (auto bu = b.blow_up()) throw_blow_up(*bu);
        const double t = b.time();
        const BoxStats bs = b.stats();
        auto& ts = st.timeseries;
        ts.t.push_back(t);
        ts.temperature.push_back(bs.temperature);
        ts.kinetic_energy.push_back(bs.kinetic_energy);
        ts.superficial_velocity.push_back(b.superficial_velocity());
        ts.superficial_velocity_grid.push_back(b.superficial_velocity_grid());
        ts.pressure.push_back(bs.pressure);
        const Phase phase = st.phase == 0 ? Phase::Spinup : Phase::Average;
        if (sink) {
            const auto s0 = std::chrono::steady_clock::now();
            sink->on_snapshot(phase, t, b.state(), b.geometry(),
                              want_pairs ? &b.pair_forces() : nullptr);
            observer_wall += seconds_since(s0);
        }
        if (st.phase == 0) {
            const bool reached = b.steps_done() >= spin_steps;
            const bool complete =
                auto_spinup && b.from_root(sink && sink->spinup_complete(t) ? 1 : 0) != 0;
            if (auto_spinup && reached && !complete) st.spinup_converged = 0;
            if (reached || complete) {
                st.phase = 1;
                st.average_start_step = b.steps_done();
            }
        } else {
            st.sum_temperature += bs.temperature;
            st.sum_pressure += bs.pressure;
            st.sum_u += b.superficial_velocity();
            st.sum_u_grid += b.superficial_velocity_grid();
            ++st.average_snapshots;
            done = st.average_snapshots >= avg_snaps;
            // t_average = "auto": stop at a check point once the sink's errors meet the target
            // (deterministic in the sink's state, so a resumed run stops at the same step).
            if (!done && auto_average && st.average_snapshots >= min_snaps &&
                (st.average_snapshots - min_snaps) % check_snaps == 0 &&
                b.from_root(sink && sink->averaging_complete(t) ? 1 : 0) != 0) {
                done = true;
                target_reached = true;
            }
        }
        progress.update(t, (st.phase == 0 ? "spin-up" : "averaging") + label);
        if (ckpt_steps > 0 && b.steps_done() - last_ckpt >= ckpt_steps && !done) {
            save();
            last_ckpt = b.steps_done();
        }
        stop_signal = b.max_over_ranks(g_stop_signal);
        if (stop_signal != 0) break;
    }

    res.steps = b.steps_done();
    res.timeseries = st.timeseries;
    res.spinup_converged = st.spinup_converged != 0;
    res.t_spinup_used =
        st.average_start_step >= 0 ? static_cast<double>(st.average_start_step) * dt : b.time();
    res.t_average_used = static_cast<double>(st.average_snapshots) * t_snap;
    res.target_reached = target_reached;
    if (st.average_snapshots > 0) {
        const double inv = 1.0 / static_cast<double>(st.average_snapshots);
        res.box_average.temperature = st.sum_temperature * inv;
        res.box_average.pressure = st.sum_pressure * inv;
        res.superficial_velocity = st.sum_u * inv;
        res.superficial_velocity_grid = st.sum_u_grid * inv;
    }
    if (stop_signal != 0 && !done) {
        save();
        res.completed = false;
        res.checkpoint_written = checkpoints && b.root();  // a collective backend's: rank 0's
        res.stop_reason = std::string("stopped by ") +
                          (stop_signal == SIGINT ? "SIGINT" : "SIGTERM") +
                          " at t = " + std::to_string(b.time()) +
                          (res.checkpoint_written      ? "; checkpoint written to " + ckpt_path
                           : checkpoints               ? "; checkpoint written by rank 0"
                           : b.checkpoints_supported() ? "; no output dir, no checkpoint"
                                                       : "; this backend writes no checkpoints");
    } else {
        res.completed = true;
        if (checkpoints && d.checkpoint_interval == 0.0) save();
    }
    progress.finish(res.completed ? "" : res.stop_reason);
    res.wall_s = seconds_since(started);
    res.observer_wall_s = observer_wall;
    res.particle_steps_per_s = step_wall > 0.0 ? static_cast<double>(res.particles) *
                                                     static_cast<double>(stepped) / step_wall
                                               : 0.0;
    return res;
}

DemRunResult run_dem(const Scene& scene, const DemRunIo& io, SnapshotSink* sink) {
    const auto started = std::chrono::steady_clock::now();
    check_run_config(scene.dem);
    NativeBackend b(scene, io.realization);
    return run_dem(b, scene, io, sink, started);
}

}  // namespace bedwave::dem
