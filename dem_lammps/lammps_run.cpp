// The LAMMPS backend as a dem::Backend (dem/backend.hpp) for the one run driver of dem/run.cpp:
// spin-up ("auto" through the sink), averaging window (dem.t_average, or "auto"), a snapshot and
// a time-series record every dem.snapshot_interval, the samples between snapshots, and the stop
// on SIGINT/SIGTERM (without a checkpoint), with the stepping done by LAMMPS in segments.
//
// Segments: one per snapshot interval in the spin-up, coarse.samples_per_snapshot per interval
// in the averaging phase; the first is `run N post no` (full setup), the others
// `run N pre no post no`. Each segment's setup re-evaluates the forces at the current state,
// with the full-step velocities (the native engine carries the half-step-velocity forces over):
// the dashpot, drag and U_s of that one step differ by O(dt) every segment, so the trajectories
// of the two backends differ by more than round-off even with the same initial state. They
// agree statistically.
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
#include <limits>
#include <memory>
#include <random>
#include <sstream>

#include "dem/backend.hpp"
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
    const std::string path =
        (std::filesystem::temp_directory_path() /
         ("bedwave_lammps_" + std::to_string(tag) + "_" + std::to_string(counter++) + ".data"))
            .string();
    int ok = 1;
    if (lmp.rank() == 0) {
        std::ofstream d(path);
        d.precision(17);
        d << "bedwave initial state (dem/initial_state.*)\n\n"
          << s.size() << " atoms\n1 atom types\n\n";
        d << "0 " << box.lx << " xlo xhi\n0 " << box.ly << " ylo yhi\n0 " << box.lz
          << " zlo zhi\n\n";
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

// Refuses a box LAMMPS's minimum image cannot hold and what make_initial_state rejects, before
// any LAMMPS work; returns the contact parameters.
ContactParams checked_contact(const Scene& scene) {
    const ContactParams cp = ContactParams::derive(scene.particles);
    const auto& b = scene.box;
    for (std::size_t k = 0; k < 3; ++k) {
        if (!(b.size[k] > 2.0 * cp.cutoff() + 0.02)) {
            throw InputError("box.size", shortest(b.size[k]),
                             "every edge > 2.02 (twice the interaction range, minimum image)");
        }
    }
    if (!(b.gravity >= 0.0)) throw InputError("box.gravity", shortest(b.gravity), ">= 0");
    if (!(scene.dem.initial_temperature >= 0.0))
        throw InputError("dem.initial_temperature", shortest(scene.dem.initial_temperature),
                         ">= 0");
    return cp;
}

MPI_Comm open_comm(LammpsRanks ranks) {
    ensure_mpi_initialized();
    return ranks == LammpsRanks::World ? MPI_COMM_WORLD : MPI_COMM_SELF;
}

// LAMMPS as a DEM backend (dem/backend.hpp). Stepping: one `run` per advance, never split (each
// `run` re-evaluates the forces at its start, so splitting would change the trajectory): the
// driver's stops (snapshots, samples) are the segment ends, and a stop signal is seen at the
// next one. The state is gathered to every rank at each stop (gather()), and the blow-up checks
// scan it at the snapshots. No checkpoints (yet).
class LammpsDem final : public Backend {
  public:
    LammpsDem(const Scene& scene, int realization, LammpsRanks ranks)
        : cp_(checked_contact(scene)),
          dt_(time_step(scene, cp_)),
          box_{scene.box.size[0], scene.box.size[1], scene.box.size[2], 0.0, 0.0},
          n_(particle_count(scene)),
          lmp_(open_comm(ranks)) {
        // Every rank builds the same state (deterministic); rank 0 writes it.
        state_ = initial_particles(scene, box_, n_, realization);
        const std::string data = write_data_file(lmp_, state_, box_);
        try {
            lmp_.commands(input_deck(scene, cp_, dt_, data));
        } catch (...) {
            if (root()) std::filesystem::remove(data);
            throw;
        }
        if (root()) std::filesystem::remove(data);
        gas_ = std::make_unique<LammpsGasFix>(scene, box_, n_, lmp_.comm(), lmp_.handle());
        lammps_set_fix_external_callback(lmp_.handle(), "bw_gas", &LammpsGasFix::callback,
                                         gas_.get());
    }

    double dt() const override { return dt_; }
    double t_collision() const override { return cp_.t_collision; }
    long long steps_done() const override { return steps_; }
    void advance(long long n, bool /*collect*/, bool /*pairs*/) override {
        // The first segment does the full setup; the others skip it (and all the post output).
        lmp_.command("run " + std::to_string(n) + (steps_ == 0 ? " post no" : " pre no post no"));
        steps_ += n;
    }
    long long max_advance() const override { return std::numeric_limits<long long>::max(); }
    void gather() override {
        state_ = gather_particles(lmp_, n_, box_);
        pairs_ = gather_pair_forces(lmp_, state_, box_);
    }

    const ParticleState& state() const override { return state_; }
    const std::vector<PairForce>& pair_forces() const override { return pairs_; }
    const PeriodicBox& box() const override { return box_; }
    std::array<double, 9> virial() const override { return pair_virial(pairs_); }
    double superficial_velocity() const override { return gas_->superficial_velocity(); }
    double superficial_velocity_grid() const override { return gas_->superficial_velocity_grid(); }
    std::optional<BlowUp> blow_up() const override {
        auto b = find_blow_up(state_, pairs_, gas_->phi_reached_one(), steps_, time(), dt_);
        if (b) b->source = "LAMMPS backend, checked at a snapshot";
        return b;
    }

    bool checkpoints_supported() const override { return false; }

    bool root() const override { return lmp_.rank() == 0; }
    int from_root(int v) override {
        MPI_Bcast(&v, 1, MPI_INT, 0, lmp_.comm());
        return v;
    }
    int max_over_ranks(int v) override {
        MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_INT, MPI_MAX, lmp_.comm());
        return v;
    }
    const char* label() const override { return " (lammps)"; }

  private:
    ContactParams cp_;
    double dt_;
    PeriodicBox box_;
    std::size_t n_;
    LammpsInstance lmp_;
    std::unique_ptr<LammpsGasFix> gas_;  // after lmp_: its fix exists once the deck has run
    ParticleState state_;                // the initial state until the first gather
    std::vector<PairForce> pairs_;
    long long steps_ = 0;
};

}  // namespace

DemRunResult run_dem_lammps(const Scene& scene, const DemRunIo& io, SnapshotSink* sink,
                            LammpsRanks ranks) {
    const auto started = std::chrono::steady_clock::now();
    check_lammps_scene(scene, io);
    check_run_config(scene.dem);
    LammpsDem b(scene, io.realization, ranks);
    return run_dem(b, scene, io, sink, started);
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
