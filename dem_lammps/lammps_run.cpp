// The LAMMPS backend as a dem::Backend (dem/backend.hpp) for the one run driver of dem/run.cpp:
// spin-up ("auto" through the sink), averaging window (dem.t_average, or "auto"), a snapshot and
// a time-series record every dem.snapshot_interval, the samples between snapshots, and the stop
// on SIGINT/SIGTERM (without a checkpoint), with the stepping done by LAMMPS in segments.
//
// Segments: one per snapshot interval in the spin-up, coarse.samples_per_snapshot per interval
// in the averaging phase; the first is `run N post no` (full setup), the others
// `run N pre no post no`. A `pre no` run has no setup: LAMMPS keeps its force arrays, so the
// forces are carried from segment to segment as in the native engine (checked: the fix
// external callback is not called between the segments; issue 17). The trajectories of the two
// backends still differ by more than round-off (the contact arm, the cohesion table; chaos
// amplifies them): they agree statistically.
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
#include <optional>
#include <random>
#include <sstream>

#include "dem/backend.hpp"
#include "dem/contact_law.hpp"
#include "dem/diagnostics.hpp"
#include "dem/engine.hpp"
#include "dem/initial_state.hpp"
#include "dem_lammps/lammps_cohesion_table.hpp"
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

// A scratch file name all ranks share (rank 0's pid, a counter): `what` is its suffix.
std::string scratch_path(const LammpsInstance& lmp, const std::string& what) {
    long long tag = lmp.rank() == 0 ? static_cast<long long>(::getpid()) : 0;
    MPI_Bcast(&tag, 1, MPI_LONG_LONG, 0, lmp.comm());
    static int counter = 0;
    return (std::filesystem::temp_directory_path() /
            ("bedwave_lammps_" + std::to_string(tag) + "_" + std::to_string(counter++) + what))
        .string();
}

// LAMMPS data file (atom_style sphere: id type diameter density x y z; velocities with the
// angular velocities), written by the communicator's rank 0 to a path all ranks share. With
// Lees-Edwards shear the box is triclinic (tilt xy = the image offset, 0 at the start).
std::string write_data_file(const LammpsInstance& lmp, const ParticleState& s,
                            const PeriodicBox& box) {
    const std::string path = scratch_path(lmp, ".data");
    int ok = 1;
    if (lmp.rank() == 0) {
        std::ofstream d(path);
        d.precision(17);
        d << "bedwave initial state (dem/initial_state.*)\n\n"
          << s.size() << " atoms\n1 atom types\n\n";
        d << "0 " << box.lx << " xlo xhi\n0 " << box.ly << " ylo yhi\n0 " << box.lz << " zlo zhi\n";
        if (box.shear_rate != 0.0) d << box.offset << " 0 0 xy xz yz\n";
        d << "\n";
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

// The cohesion table file (dem_lammps/lammps_cohesion_table.hpp), written by rank 0 (the only
// rank pair_coeff reads it on) to the scratch directory; removed once the deck has read it.
constexpr const char* kCohesionKeyword = "BEDWAVE_HAMAKER";

std::string write_cohesion_table(const LammpsInstance& lmp, const CohesionTable& table) {
    const std::string path = scratch_path(lmp, ".table");
    int ok = lmp.rank() == 0 ? (table.write(path, kCohesionKeyword) ? 1 : 0) : 1;
    MPI_Bcast(&ok, 1, MPI_INT, 0, lmp.comm());
    if (!ok) throw RunError("LAMMPS backend: cannot write the cohesion table " + path);
    return path;
}

// The input deck: the native contact law in LAMMPS's parametrisation. gran/hooke/history has
// F_n = k_n delta - m_eff gamma_n v_n with m_eff = m/2 = m*: its gamma_n is ours over m*.
// gamma_t = 0 (dampflag 0): the native tangential law has no dashpot. limit_damping is
// particles.clamp_normal (the total normal force clamped at 0). newton off: pair/local and the
// pair style's own list then store each pair in the list of the same atom (by index), so
// single() finds the contact history of the pair it is asked about.
//
// Cohesion (table != ""): the tabulated central force overlaid on gran/hooke/history
// (hybrid/overlay), so that the contact force and its Coulomb cap stay those of gran alone and
// the attraction is added for every pair inside the cut-off, as in the native evaluator. The
// table's pair_coeff comes first: some LAMMPS versions of hybrid/overlay copy the extra single()
// values (pair/local's p1 p2 p3, the tangential force) only from the sub-style named last for a
// type pair.
//
// Lees-Edwards shear: a triclinic box whose tilt xy is the image offset, sheared by `fix deform
// ... xy vel (shear_rate L_y) remap v` (an atom crossing y gets the velocity jump in x, as do the
// ghost images' velocities: comm_modify vel yes). fix deform sets the box at the end of a step;
// the native engine advances the offset before the drift, so the box of step n's forces must be
// offset(t_n): the tilt runs one step ahead. LammpsDem's constructor evaluates the forces at
// t = 0 with tilt 0 (`run 0`), then sets the tilt to shear_rate L_y dt and re-issues fix deform
// from there; every `run` carries `start 0 stop <far>` (kShearRunSuffix), so that fix deform
// interpolates over one fixed span from the tilt it was issued with and the tilt after step n
// is offset(t_(n+1)) in every segment, those with `pre no` included (LammpsDem::check_tilt
// verifies it). The first segment's full setup re-evaluates the forces at t = 0 with the tilt
// of t = dt: the callback puts the forces of the `run 0` back (dem_lammps/
// lammps_segment_forces.hpp). The later segments (`pre no`) have no setup: LAMMPS carries its
// forces over, as the native engine does.
constexpr const char* kShearRunSuffix = " start 0 stop 1000000000000";

std::string input_deck(const Scene& scene, const ContactParams& cp, double dt,
                       const std::string& data, const PeriodicBox& box, const CohesionTable* table,
                       const std::string& table_path) {
    std::ostringstream in;
    in.precision(17);
    std::ostringstream gran;
    gran.precision(17);
    gran << "gran/hooke/history " << cp.k_n << " " << cp.k_t << " " << cp.gamma_n / kReducedMass
         << " 0.0 " << cp.mu << " 0" << (scene.particles.clamp_normal ? " limit_damping" : "");
    in << "units lj\natom_style sphere\natom_modify map array\ndimension 3\nboundary p p p\n"
       << "newton off\ncomm_modify vel yes\n"
       << "read_data " << data << "\n";
    if (table) {
        in << "pair_style hybrid/overlay " << gran.str() << " table linear " << table->points
           << "\n"
           << "pair_coeff * * table " << table_path << " " << kCohesionKeyword << "\n"
           << "pair_coeff * * gran/hooke/history\n";
    } else {
        in << "pair_style " << gran.str() << "\npair_coeff * *\n";
    }
    in << "neighbor " << kSkin << " bin\nneigh_modify delay 0 every 1 check yes\n"
       << "fix bw_nve all nve/sphere\n"
       << "fix bw_gas all external pf/callback 1 1\n"
       << "timestep " << dt << "\n";
    if (box.shear_rate != 0.0)
        in << "fix bw_shear all deform 1 xy vel " << box.jump() << " remap v\n";
    in << "compute bw_pair all pair/local dist fx fy fz p1 p2 p3\n"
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
// `run` with a setup would re-evaluate the forces; `pre no` runs do not): the
// driver's stops (snapshots, samples) are the segment ends, and a stop signal is seen at the
// next one. The state is gathered to every rank at each stop (gather()), and the blow-up checks
// scan it at the snapshots. No checkpoints (yet).
class LammpsDem final : public Backend {
  public:
    // initial: the particles to start from (nullptr: the native engine's initial state of this
    // realization).
    LammpsDem(const Scene& scene, int realization, LammpsRanks ranks,
              const ParticleState* initial = nullptr)
        : cp_(checked_contact(scene)),
          dt_(time_step(scene, cp_)),
          box_{scene.box.size[0], scene.box.size[1], scene.box.size[2], scene.box.shear_rate, 0.0},
          n_(particle_count(scene)),
          lmp_(open_comm(ranks)) {
        // Every rank builds the same state (deterministic); rank 0 writes it.
        if (initial) {
            if (initial->size() != n_)
                throw InputError("initial state", std::to_string(initial->size()) + " particles",
                                 std::to_string(n_) + " (the scene's N)");
            state_ = *initial;
        } else {
            state_ = initial_particles(scene, box_, n_, realization);
        }
        std::vector<std::string> scratch{write_data_file(lmp_, state_, box_)};
        auto remove_scratch = [&] {
            if (root())
                for (const auto& f : scratch) std::filesystem::remove(f);
        };
        try {
            std::optional<CohesionTable> table;
            if (cp_.cohesion()) {
                table = CohesionTable::design(cp_);
                scratch.push_back(write_cohesion_table(lmp_, *table));
            }
            lmp_.commands(input_deck(scene, cp_, dt_, scratch[0], box_, table ? &*table : nullptr,
                                     table ? scratch[1] : ""));
        } catch (...) {
            remove_scratch();
            throw;
        }
        remove_scratch();
        gas_ = std::make_unique<LammpsGasFix>(scene, box_, n_, lmp_.comm(), lmp_.handle());
        lammps_set_fix_external_callback(lmp_.handle(), "bw_gas", &LammpsGasFix::callback,
                                         gas_.get());
        if (box_.shear_rate != 0.0) {
            // The forces at t = 0 with the tilt 0, carried into the first segment; then the tilt
            // one step ahead (input_deck).
            gas_->segment_forces().save_at(0);
            lmp_.command("run 0 post no");
            std::ostringstream c;
            c.precision(17);
            c << "unfix bw_shear\nchange_box all xy final " << box_.jump() * dt_ << " units box\n"
              << "fix bw_shear all deform 1 xy vel " << box_.jump() << " remap v\n";
            lmp_.commands(c.str());
        }
    }

    double dt() const override { return dt_; }
    double t_collision() const override { return cp_.t_collision; }
    long long steps_done() const override { return steps_; }
    void advance(long long n, bool /*collect*/, bool /*pairs*/) override {
        // The first segment does the full setup; the others skip it (and all the post output).
        try {
            lmp_.command("run " + std::to_string(n) +
                         (steps_ == 0 ? " post no" : " pre no post no") +
                         (box_.shear_rate != 0.0 ? kShearRunSuffix : ""));
        } catch (const RunError& e) {
            if (std::string(e.what()).find("table inner cutoff") == std::string::npos) throw;
            throw RunError(std::string(e.what()) +
                           " (LAMMPS backend: a pair overlapped by more than " +
                           shortest(CohesionTable::kMaxOverlap) +
                           ", the range of the cohesion table; the native engine calls an "
                           "overlap of 0.5 a blow-up, the cohesive LAMMPS backend this)");
        }
        steps_ += n;
        if (box_.shear_rate != 0.0) {
            // The native offset after steps_ steps (it advances by shear_rate L_y dt a step).
            box_.offset = box_.jump() * dt_ * static_cast<double>(steps_);
            box_.offset -= box_.lx * std::floor(box_.offset / box_.lx);
            check_tilt();
        }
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
    // LAMMPS's tilt xy must be the offset of the next step (input_deck): a fix deform that
    // restarted from a later tilt, or interpolated over another span, would shear the box at
    // another rate, silently.
    void check_tilt() const {
        double lo[3], hi[3], xy = 0, yz = 0, xz = 0;
        int periodic[3], changed = 0;
        lammps_extract_box(lmp_.handle(), lo, hi, &xy, &yz, &xz, periodic, &changed);
        double d = xy - (box_.offset + box_.jump() * dt_);
        d -= box_.lx * std::nearbyint(d / box_.lx);
        if (!(std::fabs(d) < 1e-9 * box_.lx)) {
            throw RunError("LAMMPS backend: box tilt xy = " + shortest(xy) +
                           " is not the Lees-Edwards offset of the next step, " +
                           shortest(box_.offset + box_.jump() * dt_) + " (mod L_x), at step " +
                           std::to_string(steps_));
        }
    }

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

void lammps_prepare_mpi() {
    ensure_mpi_initialized();
}

std::unique_ptr<Backend> make_lammps_backend(const Scene& scene, const ParticleState& initial,
                                             LammpsRanks ranks) {
    check_lammps_scene(scene, DemRunIo{});
    return std::make_unique<LammpsDem>(scene, 0, ranks, &initial);
}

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

void lammps_prepare_mpi() {}

std::unique_ptr<Backend> make_lammps_backend(const Scene& scene, const ParticleState&,
                                             LammpsRanks) {
    check_lammps_scene(scene, DemRunIo{});  // throws in this build
    throw RunError("LAMMPS backend unavailable in this build");
}

}  // namespace bedwave::dem

#endif  // BEDWAVE_HAVE_LAMMPS

namespace bedwave::dem {

DemRunResult run_dem_lammps(const Scene& scene, const DemRunIo& io, SnapshotSink* sink) {
    return run_dem_lammps(scene, io, sink, LammpsRanks::World);
}

}  // namespace bedwave::dem
