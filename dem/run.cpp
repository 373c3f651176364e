#include "dem/run.hpp"

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>

#include "core/errors.hpp"
#include "core/progress.hpp"
#include "dem/checkpoint.hpp"
#include "dem/engine.hpp"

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

DemRunResult run_dem(const Scene& scene, const DemRunIo& io, SnapshotSink* sink) {
    const auto wall0 = std::chrono::steady_clock::now();
    const auto& d = scene.dem;
    if (!(d.snapshot_interval > 0.0))
        throw InputError("dem.snapshot_interval", std::to_string(d.snapshot_interval), "> 0");
    if (!(d.t_average >= 0.0))
        throw InputError("dem.t_average", std::to_string(d.t_average), ">= 0");
    if (!(d.t_spinup >= 0.0)) throw InputError("dem.t_spinup", std::to_string(d.t_spinup), ">= 0");
    if (!(d.checkpoint_interval >= 0.0))
        throw InputError("dem.checkpoint_interval", std::to_string(d.checkpoint_interval), ">= 0");

    Engine eng(scene, io.realization);
    const double dt = eng.dt();
    // Everything is counted in steps; the snapshot interval is a whole number of steps.
    const RunSchedule sched = run_schedule(d, dt, sink != nullptr);
    const long long n_snap = sched.snapshot_steps;
    const bool auto_spinup = d.t_spinup_auto && sink != nullptr;
    const long long spin_steps = sched.spinup_steps;
    const long long avg_snaps = sched.average_snapshots;
    const long long ckpt_steps = sched.checkpoint_steps;
    const bool auto_average = d.t_average_auto && sink != nullptr;
    const double t_snap = static_cast<double>(n_snap) * dt;
    const long long min_snaps = std::max<long long>(1, std::llround(d.t_average_min / t_snap));
    const long long check_snaps =
        std::max<long long>(1, std::llround(d.t_average_check / t_snap));
    const bool checkpoints = !io.output_dir.empty();
    const std::string ckpt_path = io.output_dir + "/checkpoint.bin";

    DemRunResult res;
    res.particles = static_cast<long long>(eng.size());
    res.dt = dt;
    res.t_collision = eng.contact().t_collision;
    res.box_average.phi = static_cast<double>(eng.size()) * kMass / eng.box().volume();
    res.spinup_converged = !d.t_spinup_auto || sink != nullptr;

    Checkpoint st;  // the driver's state, also what a checkpoint holds
    st.particles = eng.size();
    st.dt = dt;
    st.seed = d.seed;
    st.realization = io.realization;
    st.threads = eng.threads();
    if (!res.spinup_converged) st.spinup_converged = 0;

    if (io.resume) {
        Checkpoint c = read_checkpoint(ckpt_path);
        if (c.particles != st.particles || c.dt != st.dt || c.seed != st.seed ||
            c.realization != st.realization || c.threads != st.threads) {
            throw RunError("checkpoint " + ckpt_path +
                           " belongs to another run (particles, dt, seed, realization or thread "
                           "count differ); a bit-exact resume needs the same scene and threads");
        }
        eng.restore(c.engine);
        if (sink) sink->restore_state(c.sink_state);
        st = std::move(c);
    }
    // Begin in averaging right away when there is no spin-up.
    if (st.phase == 0 && spin_steps == 0 && !auto_spinup) {
        st.phase = 1;
        st.average_start_step = eng.steps_done();
    }

    auto save = [&] {
        if (!checkpoints) return;
        st.engine = eng.save();
        st.sink_state = sink ? sink->save_state() : std::vector<std::uint8_t>{};
        write_checkpoint(ckpt_path, st);
    };
    if (checkpoints) std::filesystem::create_directories(io.output_dir);

    const double t_end_est = static_cast<double>(spin_steps) * dt + d.t_average;
    Progress progress("dem", t_end_est, io.quiet);
    SignalGuard guard;
    const bool want_pairs = sink && sink->wants_pair_forces();
    long long stepped = 0;
    double step_wall = 0.0;
    double observer_wall = 0.0;  // in the sink's snapshots and samples
    long long last_ckpt = eng.steps_done();
    constexpr long long kChunk = 1000;  // steps between signal checks

    bool done = st.phase == 1 && st.average_snapshots >= avg_snaps;
    bool target_reached = false;
    // coarse.samples_per_snapshot: samples at step offsets j n_snap/m of each averaging interval.
    long long samples = sink ? std::max(1, sink->samples_per_snapshot()) : 1;
    if (samples > n_snap && !scene.coarse.samples_per_snapshot_set) samples = n_snap;  // default
    if (samples > n_snap)
        throw InputError("coarse.samples_per_snapshot", std::to_string(samples),
                         "[1, " + std::to_string(n_snap) + "] (the steps in one snapshot interval)");
    while (!done) {
        const long long next = (eng.steps_done() / n_snap + 1) * n_snap;
        const long long base = next - n_snap;
        while (eng.steps_done() < next) {
            // The next stop: the following sample step (averaging phase only), or the snapshot.
            long long stop = next;
            if (st.phase == 1)
                for (long long j = 1; j < samples; ++j)
                    if (base + j * n_snap / samples > eng.steps_done()) {
                        stop = base + j * n_snap / samples;
                        break;
                    }
            const long long k = std::min(kChunk, stop - eng.steps_done());
            const bool at_stop = eng.steps_done() + k == stop;
            const auto t0 = std::chrono::steady_clock::now();
            eng.step(k, at_stop, at_stop && want_pairs);
            step_wall +=
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            stepped += k;
            if (at_stop && stop < next) {
                const auto s0 = std::chrono::steady_clock::now();
                sink->on_sample(eng.time(), eng.state(), eng.geometry(),
                                want_pairs ? &eng.pair_forces() : nullptr);
                observer_wall +=
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - s0).count();
            }
            if (g_stop_signal != 0 && eng.steps_done() < next) break;
        }
        if (eng.steps_done() < next) {  // interrupted between snapshots
            break;
        }
        const double t = eng.time();
        const BoxStats bs = eng.stats();
        auto& ts = st.timeseries;
        ts.t.push_back(t);
        ts.temperature.push_back(bs.temperature);
        ts.kinetic_energy.push_back(bs.kinetic_energy);
        ts.superficial_velocity.push_back(eng.superficial_velocity());
        ts.superficial_velocity_grid.push_back(eng.superficial_velocity_grid());
        ts.pressure.push_back(bs.pressure);
        const Phase phase = st.phase == 0 ? Phase::Spinup : Phase::Average;
        if (sink) {
            const auto s0 = std::chrono::steady_clock::now();
            sink->on_snapshot(phase, t, eng.state(), eng.geometry(),
                              want_pairs ? &eng.pair_forces() : nullptr);
            observer_wall +=
                std::chrono::duration<double>(std::chrono::steady_clock::now() - s0).count();
        }
        if (st.phase == 0) {
            const bool reached = eng.steps_done() >= spin_steps;
            bool end_spinup = reached;
            if (auto_spinup && sink->spinup_complete(t)) end_spinup = true;
            if (auto_spinup && reached && !sink->spinup_complete(t)) st.spinup_converged = 0;
            if (end_spinup) {
                st.phase = 1;
                st.average_start_step = eng.steps_done();
            }
        } else {
            st.sum_temperature += bs.temperature;
            st.sum_pressure += bs.pressure;
            st.sum_u += eng.superficial_velocity();
            st.sum_u_grid += eng.superficial_velocity_grid();
            ++st.average_snapshots;
            done = st.average_snapshots >= avg_snaps;
            // t_average = "auto": stop at a check point once the sink's errors meet the target
            // (deterministic in the sink's state, so a resumed run stops at the same step).
            if (!done && auto_average && st.average_snapshots >= min_snaps &&
                (st.average_snapshots - min_snaps) % check_snaps == 0 &&
                sink->averaging_complete(t)) {
                done = true;
                target_reached = true;
            }
        }
        progress.update(t, st.phase == 0 ? "spin-up" : "averaging");
        if (ckpt_steps > 0 && eng.steps_done() - last_ckpt >= ckpt_steps && !done) {
            save();
            last_ckpt = eng.steps_done();
        }
        if (g_stop_signal != 0) break;
    }

    res.steps = eng.steps_done();
    res.timeseries = st.timeseries;
    res.spinup_converged = st.spinup_converged != 0;
    res.t_spinup_used =
        st.average_start_step >= 0 ? static_cast<double>(st.average_start_step) * dt : eng.time();
    res.t_average_used = static_cast<double>(st.average_snapshots) * t_snap;
    res.target_reached = target_reached;
    if (st.average_snapshots > 0) {
        const double inv = 1.0 / static_cast<double>(st.average_snapshots);
        res.box_average.temperature = st.sum_temperature * inv;
        res.box_average.pressure = st.sum_pressure * inv;
        res.superficial_velocity = st.sum_u * inv;
        res.superficial_velocity_grid = st.sum_u_grid * inv;
    }
    if (g_stop_signal != 0 && !done) {
        save();
        res.completed = false;
        res.stop_reason = std::string("stopped by ") +
                          (g_stop_signal == SIGINT ? "SIGINT" : "SIGTERM") +
                          " at t = " + std::to_string(eng.time()) +
                          (checkpoints ? "; checkpoint written to " + ckpt_path
                                       : "; no output dir, no checkpoint");
    } else {
        res.completed = true;
        if (checkpoints && d.checkpoint_interval == 0.0) save();
    }
    progress.finish(res.completed ? "" : res.stop_reason);
    res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    res.observer_wall_s = observer_wall;
    res.particle_steps_per_s = step_wall > 0.0 ? static_cast<double>(res.particles) *
                                                     static_cast<double>(stepped) / step_wall
                                               : 0.0;
    return res;
}

}  // namespace bedwave::dem
