// The run driver of the LAMMPS backend: dem/run.cpp's phases (spin-up, "auto" spin-up through
// the sink, averaging window, a snapshot and a time-series record every dem.snapshot_interval),
// with the stepping done by LAMMPS in segments of one snapshot interval.
//
// Segments: the first is `run N post no` (full setup); the others `run N pre no post no`. Each
// segment's setup re-evaluates the forces at the current state, with the full-step velocities
// (the native engine carries the half-step-velocity forces over): the dashpot, drag and U_s of
// that one step differ by O(dt) every snapshot interval, so the trajectories of the two backends
// differ by more than round-off even with the same initial state. They agree statistically.
#include "core/format.hpp"
#include "dem_lammps/lammps_backend.hpp"

#include "core/errors.hpp"

#if defined(BEDWAVE_HAVE_LAMMPS)

#define LAMMPS_LIB_MPI 1
#include <library.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "core/progress.hpp"
#include "dem/contact_law.hpp"
#include "dem/diagnostics.hpp"
#include "dem/engine.hpp"
#include "dem/initial_state.hpp"
#include "dem_lammps/lammps_gas_fix.hpp"
#include "dem_lammps/lammps_instance.hpp"
#include "dem_lammps/lammps_observe.hpp"

namespace bedwave::dem {

namespace {

// Verlet skin of LAMMPS's neighbour list (distance units = d_p). LAMMPS's default for lj units
// is 0.3; 0.1 keeps the lists short for these dense packings while rebuilds stay rare.
constexpr double kSkin = 0.1;

// The initial particles of the native engine for this realization (dem/engine.cpp, Engine(scene,
// realization)): the same seed sequence and the same make_initial_state.
ParticleState initial_particles(const Scene& scene, const PeriodicBox& box, std::size_t n,
                                int realization) {
    std::seed_seq seq{static_cast<std::uint64_t>(scene.dem.seed),
                      static_cast<std::uint64_t>(realization), std::uint64_t{0x6265647761766500}};
    std::mt19937_64 rng(seq);
    return make_initial_state(scene, box, n, rng);
}

// LAMMPS data file (atom_style sphere: id type diameter density x y z; velocities with the
// angular velocities), written by the communicator's rank 0 to a path all ranks share.
std::string write_data_file(const LammpsInstance& lmp, const ParticleState& s,
                            const PeriodicBox& box) {
    long long tag = lmp.rank() == 0 ? static_cast<long long>(::getpid()) : 0;
    MPI_Bcast(&tag, 1, MPI_LONG_LONG, 0, lmp.comm());
    static int counter = 0;
    const std::string path = (std::filesystem::temp_directory_path() /
                              ("bedwave_lammps_" + std::to_string(tag) + "_" +
                               std::to_string(counter++) + ".data"))
                                 .string();
    int ok = 1;
    if (lmp.rank() == 0) {
        std::ofstream d(path);
        d.precision(17);
        d << "bedwave initial state (dem/initial_state.*)\n\n" << s.size() << " atoms\n1 atom types\n\n";
        d << "0 " << box.lx << " xlo xhi\n0 " << box.ly << " ylo yhi\n0 " << box.lz << " zlo zhi\n\n";
        // Diameter 1 and density 1: mass pi/6, the bedwave units (rho_s = d_p = 1).
        d << "Atoms # sphere\n\n";
        for (std::size_t i = 0; i < s.size(); ++i)
            d << i + 1 << " 1 1 1 " << s.x[i] << " " << s.y[i] << " " << s.z[i] << "\n";
        d << "\nVelocities\n\n";
        for (std::size_t i = 0; i < s.size(); ++i)
            d << i + 1 << " " << s.vx[i] << " " << s.vy[i] << " " << s.vz[i] << " " << s.wx[i]
              << " " << s.wy[i] << " " << s.wz[i] << "\n";
        ok = d.good() ? 1 : 0;
    }
    MPI_Bcast(&ok, 1, MPI_INT, 0, lmp.comm());
    if (!ok) throw RunError("LAMMPS backend: cannot write the data file " + path);
    return path;
}

// The input deck: the native contact law in LAMMPS's parametrisation. gran/hooke/history has
// F_n = k_n delta - m_eff gamma_n v_n with m_eff = m/2 = m*: its gamma_n is ours over m*.
// gamma_t = 0 (dampflag 0): the native tangential law has no dashpot. limit_damping is
// particles.clamp_normal (the total normal force clamped at 0). newton off: pair/local and the
// pair style's own list then store each pair in the list of the same atom (by index), so
// single() finds the contact history of the pair it is asked about.
std::string input_deck(const Scene& scene, const ContactParams& cp, double dt,
                       const std::string& data) {
    std::ostringstream in;
    in.precision(17);
    in << "units lj\natom_style sphere\natom_modify map array\ndimension 3\nboundary p p p\n"
       << "newton off\ncomm_modify vel yes\n"
       << "read_data " << data << "\n"
       << "pair_style gran/hooke/history " << cp.k_n << " " << cp.k_t << " "
       << cp.gamma_n / kReducedMass << " 0.0 " << cp.mu << " 0"
       << (scene.particles.clamp_normal ? " limit_damping" : "") << "\n"
       << "pair_coeff * *\n"
       << "neighbor " << kSkin << " bin\nneigh_modify delay 0 every 1 check yes\n"
       << "fix bw_nve all nve/sphere\n"
       << "fix bw_gas all external pf/callback 1 1\n"
       << "timestep " << dt << "\n"
       << "compute bw_pair all pair/local dist fx fy fz p1 p2 p3\n"
       << "compute bw_prop all property/local patom1 patom2\n"
       << "thermo_modify lost error\n";
    return in.str();
}

}  // namespace

DemRunResult run_dem_lammps(const Scene& scene, const DemRunIo& io, SnapshotSink* sink,
                            LammpsRanks ranks) {
    check_lammps_scene(scene, io);
    const auto wall0 = std::chrono::steady_clock::now();
    const auto& d = scene.dem;
    if (!(d.snapshot_interval > 0.0))
        throw InputError("dem.snapshot_interval", shortest(d.snapshot_interval), "> 0");
    if (!(d.t_average >= 0.0)) throw InputError("dem.t_average", shortest(d.t_average), ">= 0");
    if (!(d.t_spinup >= 0.0)) throw InputError("dem.t_spinup", shortest(d.t_spinup), ">= 0");
    const ContactParams cp = ContactParams::derive(scene.particles);
    const double dt = time_step(scene, cp);
    const auto& b = scene.box;
    for (int k = 0; k < 3; ++k) {
        if (!(b.size[static_cast<std::size_t>(k)] > 2.0 * cp.cutoff() + 0.02)) {
            throw InputError("box.size", shortest(b.size[static_cast<std::size_t>(k)]),
                             "every edge > 2.02 (twice the interaction range, minimum image)");
        }
    }
    if (!(b.gravity >= 0.0)) throw InputError("box.gravity", shortest(b.gravity), ">= 0");
    if (!(d.initial_temperature >= 0.0))
        throw InputError("dem.initial_temperature", shortest(d.initial_temperature), ">= 0");
    const PeriodicBox box{b.size[0], b.size[1], b.size[2], 0.0, 0.0};
    const std::size_t n = particle_count(scene);

    ensure_mpi_initialized();
    LammpsInstance lmp(ranks == LammpsRanks::World ? MPI_COMM_WORLD : MPI_COMM_SELF);
    const bool root = lmp.rank() == 0;
    {
        // Every rank builds the same state (deterministic); rank 0 writes it.
        const ParticleState init = initial_particles(scene, box, n, io.realization);
        const std::string data = write_data_file(lmp, init, box);
        try {
            lmp.commands(input_deck(scene, cp, dt, data));
        } catch (...) {
            if (root) std::filesystem::remove(data);
            throw;
        }
        if (root) std::filesystem::remove(data);
    }
    LammpsGasFix gas(scene, box, n, lmp.comm(), lmp.handle());
    lammps_set_fix_external_callback(lmp.handle(), "bw_gas", &LammpsGasFix::callback, &gas);

    // The same step counts as the native driver (dem/run.hpp).
    const RunSchedule sched = run_schedule(d, dt, sink != nullptr);
    const long long n_snap = sched.snapshot_steps;
    const bool auto_spinup = d.t_spinup_auto && sink != nullptr;
    const long long spin_steps = sched.spinup_steps;
    const long long avg_snaps = sched.average_snapshots;

    DemRunResult res;
    res.particles = static_cast<long long>(n);
    res.dt = dt;
    res.t_collision = cp.t_collision;
    res.box_average.phi = static_cast<double>(n) * kMass / box.volume();
    res.spinup_converged = !d.t_spinup_auto || sink != nullptr;

    int phase = 0;  // 0 spin-up, 1 averaging
    long long steps = 0, average_snapshots = 0, average_start = -1;
    double sum_t = 0, sum_p = 0, sum_u = 0, sum_ug = 0;
    if (spin_steps == 0 && !auto_spinup) {
        phase = 1;
        average_start = 0;
    }
    const double t_end_est = static_cast<double>(spin_steps) * dt + d.t_average;
    Progress progress("dem", t_end_est, io.quiet || !root);
    const bool want_pairs = sink && sink->wants_pair_forces();
    double step_wall = 0.0;
    double observer_wall = 0.0;  // in the sink's samples (gathers included) and snapshots
    bool done = phase == 1 && average_snapshots >= avg_snaps;
    // coarse.samples_per_snapshot: in the averaging phase each interval runs in m segments,
    // with a sample (dem/snapshot_sink.hpp) at the end of each but the last.
    int samples_int = sink ? std::max(1, sink->samples_per_snapshot()) : 1;
    MPI_Bcast(&samples_int, 1, MPI_INT, 0, lmp.comm());  // every rank runs the same segments
    long long samples = samples_int;
    if (samples > n_snap && !scene.coarse.samples_per_snapshot_set) samples = n_snap;  // default
    if (samples > n_snap)
        throw InputError("coarse.samples_per_snapshot", std::to_string(samples),
                         "[1, " + std::to_string(n_snap) + "] (the steps in one snapshot interval)");
    while (!done) {
        const long long base = steps;
        const long long parts = phase == 1 ? samples : 1;
        for (long long j = 1; j <= parts; ++j) {
            const long long stop = base + j * n_snap / parts;
            const auto t0 = std::chrono::steady_clock::now();
            lmp.command("run " + std::to_string(stop - steps) +
                        (steps == 0 ? " post no" : " pre no post no"));
            step_wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            steps = stop;
            if (j < parts) {  // the gathers are collective: every rank takes part
                const auto s0 = std::chrono::steady_clock::now();
                const ParticleState s = gather_particles(lmp, n, box);
                const std::vector<PairForce> pairs = gather_pair_forces(lmp, s, box);
                if (sink)
                    sink->on_sample(static_cast<double>(steps) * dt, s, box.geometry(),
                                    want_pairs ? &pairs : nullptr);
                observer_wall +=
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - s0).count();
            }
        }
        const double t = static_cast<double>(steps) * dt;
        const ParticleState s = gather_particles(lmp, n, box);
        const std::vector<PairForce> pairs = gather_pair_forces(lmp, s, box);
        // The native engine checks every step; LAMMPS is checked at the snapshots.
        if (auto bu = find_blow_up(s, pairs, gas.phi_reached_one(), steps, t, dt)) {
            bu->source = "LAMMPS backend, checked at a snapshot";
            throw_blow_up(*bu);
        }
        const BoxStats bs = box_stats(s, box, pair_virial(pairs), 0.0);
        auto& ts = res.timeseries;
        ts.t.push_back(t);
        ts.temperature.push_back(bs.temperature);
        ts.kinetic_energy.push_back(bs.kinetic_energy);
        ts.superficial_velocity.push_back(gas.superficial_velocity());
        ts.superficial_velocity_grid.push_back(gas.superficial_velocity_grid());
        ts.pressure.push_back(bs.pressure);
        if (sink) {
            const auto s0 = std::chrono::steady_clock::now();
            sink->on_snapshot(phase == 0 ? Phase::Spinup : Phase::Average, t, s, box.geometry(),
                              want_pairs ? &pairs : nullptr);
            observer_wall +=
                std::chrono::duration<double>(std::chrono::steady_clock::now() - s0).count();
        }
        if (phase == 0) {
            const bool reached = steps >= spin_steps;
            // Rank 0's sink decides; every rank follows (the ranks must run the same commands).
            int complete = auto_spinup && sink->spinup_complete(t) ? 1 : 0;
            MPI_Bcast(&complete, 1, MPI_INT, 0, lmp.comm());
            if (auto_spinup && reached && !complete) res.spinup_converged = false;
            if (reached || complete) {
                phase = 1;
                average_start = steps;
            }
        } else {
            sum_t += bs.temperature;
            sum_p += bs.pressure;
            sum_u += gas.superficial_velocity();
            sum_ug += gas.superficial_velocity_grid();
            ++average_snapshots;
            done = average_snapshots >= avg_snaps;
        }
        progress.update(t, phase == 0 ? "spin-up (lammps)" : "averaging (lammps)");
    }
    res.steps = steps;
    res.t_spinup_used = static_cast<double>(average_start >= 0 ? average_start : steps) * dt;
    if (average_snapshots > 0) {
        const double inv = 1.0 / static_cast<double>(average_snapshots);
        res.box_average.temperature = sum_t * inv;
        res.box_average.pressure = sum_p * inv;
        res.superficial_velocity = sum_u * inv;
        res.superficial_velocity_grid = sum_ug * inv;
    }
    res.completed = true;
    res.observer_wall_s = observer_wall;
    progress.finish();
    res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    res.particle_steps_per_s =
        step_wall > 0.0 ? static_cast<double>(n) * static_cast<double>(steps) / step_wall : 0.0;
    return res;
}

}  // namespace bedwave::dem

#else  // no LAMMPS in this build: the backend is refused by name

namespace bedwave::dem {

DemRunResult run_dem_lammps(const Scene& scene, const DemRunIo& io, SnapshotSink*, LammpsRanks) {
    check_lammps_scene(scene, io);  // throws InputError("dem.backend", ...) in this build
    throw RunError("LAMMPS backend unavailable in this build");
}

}  // namespace bedwave::dem

#endif  // BEDWAVE_HAVE_LAMMPS

namespace bedwave::dem {

DemRunResult run_dem_lammps(const Scene& scene, const DemRunIo& io, SnapshotSink* sink) {
    return run_dem_lammps(scene, io, sink, LammpsRanks::World);
}

}  // namespace bedwave::dem
