// The LAMMPS backend as a dem::Backend (dem/backend.hpp) for the one run driver of dem/run.cpp:
// spin-up ("auto" through the sink), averaging window (dem.t_average, or "auto"), a snapshot and
// a time-series record every dem.snapshot_interval, the samples between snapshots, checkpoints
// and the stop on SIGINT/SIGTERM, with the stepping done by LAMMPS in segments.
//
// Segments: one per snapshot interval in the spin-up, coarse.samples_per_snapshot per interval
// in the averaging phase. The rule depends on the box (docs/lammps_backend.md, "Segments"):
//
// - Without shear every segment is `run N post no`, LAMMPS's full setup (wrap into the box, atom
//   sort, ghosts, neighbour lists built afresh, the forces re-evaluated at the current state
//   with the full-step velocities; the native engine carries the half-step-velocity forces
//   over, so the two backends' trajectories differ by O(dt) every segment and agree
//   statistically). A segment's arithmetic then depends only on the state a restart file
//   holds, so a run resumed from a checkpoint (read_restart, whose first `run` must do the full
//   setup) is bit-identical to the run that went on (LammpsBackend.RestartEqualsContinuousRun,
//   LammpsBackend.CohesiveRestartEqualsContinuousRun). With `pre no` the lists of the last
//   rebuild were kept, whose pair order a restart cannot reproduce.
// - With Lees-Edwards shear the first segment is `run N post no` and the others
//   `run N pre no post no`: the tilt runs one step ahead of the forces (input_deck), and a full
//   setup would re-evaluate the forces of step n with the images of step n+1. A `pre no` run has
//   no setup: LAMMPS keeps its force arrays, as the native engine does. A restart cannot
//   reproduce that (its first run must do the setup), so a sheared run writes no checkpoints
//   (check_lammps_scene refuses dem.checkpoint_interval > 0 and --resume by name).
//
// Checkpoints (dem/checkpoint.hpp, Checkpoint::backend_state in dem_lammps/lammps_checkpoint.hpp):
// write_restart to a temporary file whose bytes rank 0 puts in the checkpoint; a resume writes
// them back, `clear`s the instance and rebuilds it with the same deck, read_restart in place of
// read_data (for a cohesive deck: no pair_style after it, input_deck).
#include "core/format.hpp"
#include "dem_lammps/lammps_backend.hpp"

#include "core/errors.hpp"

#if defined(BEDWAVE_HAVE_LAMMPS)

#define LAMMPS_LIB_MPI 1
#include <library.h>
#include <unistd.h>

#include <algorithm>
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

#include "core/byte_file.hpp"
#include "dem/backend.hpp"
#include "dem/checkpoint.hpp"
#include "dem/contact_law.hpp"
#include "dem/diagnostics.hpp"
#include "dem/engine.hpp"
#include "dem/initial_state.hpp"
#include "dem_lammps/lammps_checkpoint.hpp"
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

// A fresh path in the temporary directory, chosen by the communicator's rank 0 and the same on
// every rank (only rank 0 reads and writes the LAMMPS files: read_data, read_restart and a
// single-file write_restart are done by LAMMPS's rank 0).
std::string shared_temp_path(const LammpsInstance& lmp, const char* ext) {
    static int counter = 0;
    std::string path;
    if (lmp.rank() == 0) {
        path = (std::filesystem::temp_directory_path() /
                ("bedwave_lammps_" + std::to_string(::getpid()) + "_" + std::to_string(counter++) +
                 ext))
                   .string();
    }
    int n = static_cast<int>(path.size());
    MPI_Bcast(&n, 1, MPI_INT, 0, lmp.comm());
    path.resize(static_cast<std::size_t>(n));
    MPI_Bcast(path.data(), n, MPI_CHAR, 0, lmp.comm());
    return path;
}

// LAMMPS data file (atom_style sphere: id type diameter density x y z; velocities with the
// angular velocities), written by the communicator's rank 0.
std::string write_data_file(const LammpsInstance& lmp, const ParticleState& s,
                            const PeriodicBox& box) {
    const std::string path = shared_temp_path(lmp, ".data");
    int ok = 1;
    if (lmp.rank() == 0) {
        std::ofstream d(path);
        d.precision(17);
        d << "bedwave initial state (dem/initial_state.*)\n\n"
          << s.size() << " atoms\n1 atom types\n\n";
        d << "0 " << box.lx << " xlo xhi\n0 " << box.ly << " ylo yhi\n0 " << box.lz << " zlo zhi\n";
        // With Lees-Edwards shear the box is triclinic (tilt xy = the image offset, 0 at the
        // start).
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
    const std::string path = shared_temp_path(lmp, ".table");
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
// Cohesion (table != nullptr): the tabulated central force overlaid on gran/hooke/history
// (hybrid/overlay), so that the contact force and its Coulomb cap stay those of gran alone and
// the attraction is added for every pair inside the cut-off, as in the native evaluator. The
// table's pair_coeff comes first: some LAMMPS versions of hybrid/overlay copy the extra single()
// values (pair/local's p1 p2 p3, the tangential force) only from the sub-style named last for a
// type pair.
//
// source makes the system: "read_data FILE" or, on a resume, "read_restart FILE". read_restart
// keeps the newton setting given before it (the default, on, if none) and stores neither
// fixes, computes nor neighbour settings, so all of them are given again after it. The pair
// style: gran/hooke/history given again with the style already in place only resets its
// settings (limit_damping included; the pair style and the contact history it owns stay those
// of the restart file). hybrid/overlay given again would make new sub-styles, whose history fix
// gets another ID and loses the stored history: after read_restart a cohesive deck gives only
// the pair_coeff lines (the restart file holds the sub-styles and their settings, not the
// table's coefficients). LammpsBackend.CohesiveRestartEqualsContinuousRun checks it, with
// clamp_normal: the resumed cohesive run keeps limit_damping (that test fails when it is lost).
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
// forces over, as the native engine does. (Sheared runs write no checkpoints: see the top.)
constexpr const char* kShearRunSuffix = " start 0 stop 1000000000000";

std::string input_deck(const Scene& scene, const ContactParams& cp, double dt,
                       const std::string& source, bool restart, const PeriodicBox& box,
                       const CohesionTable* table, const std::string& table_path) {
    const char* comm = "newton off\ncomm_modify vel yes\n";
    std::ostringstream in;
    in.precision(17);
    std::ostringstream gran;
    gran.precision(17);
    gran << "gran/hooke/history " << cp.k_n << " " << cp.k_t << " " << cp.gamma_n / kReducedMass
         << " 0.0 " << cp.mu << " 0" << (scene.particles.clamp_normal ? " limit_damping" : "");
    // The rank grid splits x and y only: the travelling wave varies along z, so a z split gives
    // one rank the plug and the other the void (68 % of the particles on one of 2 ranks at the
    // plug start); every rank a full z column is 1.22x faster on 2 ranks (docs/scaleout.md).
    in << "units lj\natom_style sphere\natom_modify map array\ndimension 3\nboundary p p p\n"
       << "processors * * 1\n"
       << comm << source << "\n"
       << comm;
    if (table) {
        if (!restart) {
            in << "pair_style hybrid/overlay " << gran.str() << " table linear " << table->points
               << "\n";
        }
        in << "pair_coeff * * table " << table_path << " " << kCohesionKeyword << "\n"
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

// LAMMPS as a DEM backend (dem/backend.hpp). Stepping: one `run` per advance, never split (a
// `run` with a setup re-evaluates the forces at its start, so splitting would change the
// trajectory): the driver's stops (snapshots, samples) are the segment ends, and a stop signal is
// seen at the next one. The state is gathered to every rank at each stop (gather()), and the
// blow-up checks scan it at the snapshots. Segments and checkpoints: see the top of this file.
class LammpsDem final : public Backend {
  public:
    // initial: the particles to start from (nullptr: the native engine's initial state of this
    // realization).
    LammpsDem(const Scene& scene, int realization, LammpsRanks ranks,
              const ParticleState* initial = nullptr)
        : scene_(scene),
          cp_(checked_contact(scene)),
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
        if (cp_.cohesion()) table_ = CohesionTable::design(cp_);
        const std::string data = write_data_file(lmp_, state_, box_);
        if (const int* counter = lammps_pair_instance_counter()) pair_base_ = *counter;
        build("read_data " + data, data, false);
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
        // No shear: the full setup every segment. Shear: the first segment only. No post output.
        const bool sheared = box_.shear_rate != 0.0;
        try {
            lmp_.command("run " + std::to_string(n) +
                         (sheared && steps_ > 0 ? " pre no post no" : " post no") +
                         (sheared ? kShearRunSuffix : ""));
        } catch (const RunError& e) {
            if (std::string(e.what()).find("table inner cutoff") == std::string::npos) throw;
            throw RunError(std::string(e.what()) +
                           " (LAMMPS backend: a pair overlapped by more than " +
                           shortest(CohesionTable::kMaxOverlap) +
                           ", the range of the cohesion table; the native engine calls an "
                           "overlap of 0.5 a blow-up, the cohesive LAMMPS backend this)");
        }
        steps_ += n;
        if (sheared) {
            // The native offset after steps_ steps (it advances by shear_rate L_y dt a step).
            box_.offset = box_.jump() * dt_ * static_cast<double>(steps_);
            box_.offset -= box_.lx * std::floor(box_.offset / box_.lx);
            check_tilt();
        }
    }
    long long max_advance() const override { return std::numeric_limits<long long>::max(); }
    void gather() override {
        u_report_ = gas_->superficial_velocity();
        u_grid_report_ = gas_->superficial_velocity_grid();
        if (box_.shear_rate == 0.0) {
            // compute pair/local walks an occasional neighbour list, which LAMMPS rebuilds only
            // when the pair style's lists were built after it (Neighbor::build_one). The full
            // setup of the next segment renumbers the atoms (sort, exchange, ghosts) and
            // rebuilds those lists at this same step: a list built here before it would look
            // current at the next stop although its indices are stale, and the pairs it missed
            // would vanish silently. So the setup is done first (`run 0`; a second setup at this
            // step renumbers nothing), with the gas state of the last step kept: U_s as it was,
            // and its lag. (A sheared run's later segments have no setup, and a `run 0` there
            // would replace the carried forces by ones with the images one step ahead.)
            const auto lag = gas_->lagged_superficial_velocity();
            lmp_.command("run 0 post no");
            gas_->restore(lag, gas_->phi_reached_one());
        }
        state_ = gather_particles(lmp_, n_, box_);
        pairs_ = gather_pair_forces(lmp_, state_, box_);
    }

    const ParticleState& state() const override { return state_; }
    const std::vector<PairForce>& pair_forces() const override { return pairs_; }
    const PeriodicBox& box() const override { return box_; }
    std::array<double, 9> virial() const override { return pair_virial(pairs_); }
    double superficial_velocity() const override { return u_report_; }
    double superficial_velocity_grid() const override { return u_grid_report_; }
    std::optional<BlowUp> blow_up() const override {
        auto b = find_blow_up(state_, pairs_, gas_->phi_reached_one(), steps_, time(), dt_);
        if (b) b->source = "LAMMPS backend, checked at a snapshot";
        return b;
    }

    // Without the pair-instance counter a restart would drop the contact history silently; a
    // sheared run's `pre no` segments cannot be restarted (see the top of this file).
    bool checkpoints_supported() const override {
        return pair_base_ >= 0 && box_.shear_rate == 0.0;
    }
    const char* name() const override { return "lammps"; }
    int threads() const override { return lmp_.size(); }  // a resume needs the same rank count
    void save(Checkpoint& c) const override;
    void restore(const Checkpoint& c) override;

    bool root() const override { return lmp_.rank() == 0; }
    int from_root(int v) override { return bcast(v); }
    int max_over_ranks(int v) override {
        MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_INT, MPI_MAX, lmp_.comm());
        return v;
    }
    void broadcast_from_root(std::vector<std::uint8_t>& bytes) override;
    const char* label() const override { return " (lammps)"; }

  private:
    int bcast(int v) const {
        MPI_Bcast(&v, 1, MPI_INT, 0, lmp_.comm());
        return v;
    }
    // Runs the deck with source making the system (restart: read_restart); rank 0 removes file
    // (the data or restart file source reads) and the cohesion table afterwards, also on an
    // error.
    void build(const std::string& source, const std::string& file, bool restart) {
        std::vector<std::string> scratch{file};
        auto remove_scratch = [&] {
            if (root())
                for (const auto& f : scratch) std::filesystem::remove(f);
        };
        try {
            if (table_) scratch.push_back(write_cohesion_table(lmp_, *table_));
            lmp_.commands(input_deck(scene_, cp_, dt_, source, restart, box_,
                                     table_ ? &*table_ : nullptr, table_ ? scratch[1] : ""));
        } catch (...) {
            remove_scratch();
            throw;
        }
        remove_scratch();
    }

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

    Scene scene_;  // the deck is built again on a resume
    ContactParams cp_;
    double dt_;
    PeriodicBox box_;
    std::size_t n_;
    std::optional<CohesionTable> table_;  // particles.bond_number > 0
    // mutable: save() (const for the driver) runs write_restart, which leaves the state the run
    // sees unchanged (the next segment's full setup redoes what it does: wrap, exchange, ghosts).
    mutable LammpsInstance lmp_;
    std::unique_ptr<LammpsGasFix> gas_;  // after lmp_: its fix exists once the deck has run
    ParticleState state_;                // the initial state until the first gather
    std::vector<PairForce> pairs_;
    long long steps_ = 0;
    double u_report_ = 0.0, u_grid_report_ = 0.0;  // U_s of the last step before a gather
    int pair_base_ = -1;  // Pair::instance_total before the deck made the pair style; -1: unknown
};

void LammpsDem::save(Checkpoint& c) const {
    LammpsCheckpoint k;
    k.steps = steps_;
    k.ranks = lmp_.size();
    k.pair_instance_base = pair_base_;
    k.history_instance = lammps_history_instance(lmp_.handle(), false);
    k.u_sup = gas_->lagged_superficial_velocity();
    k.phi_reached_one = gas_->phi_reached_one() ? 1 : 0;
    const std::string path = shared_temp_path(lmp_, ".restart");
    lmp_.command("write_restart " + path);  // collective: rank 0 writes the one file
    std::string why;
    if (root()) {
        try {
            k.restart = read_file_bytes(path);
        } catch (const std::exception& e) {
            why = e.what();
        }
        std::error_code ec;
        std::filesystem::remove(path, ec);
    }
    if (bcast(why.empty() ? 1 : 0) == 0)
        throw RunError("LAMMPS backend checkpoint: " + (root() ? why : "rank 0 failed"));
    c.backend_state = k.encode();  // the restart bytes on rank 0 only: it writes the checkpoint
}

void LammpsDem::restore(const Checkpoint& c) {
    LammpsCheckpoint k = LammpsCheckpoint::decode(c.backend_state);
    int* counter = lammps_pair_instance_counter();
    if (counter == nullptr || k.pair_instance_base < 0)
        throw RunError("LAMMPS backend resume: this LAMMPS cannot restore the contact history");
    if (k.ranks != lmp_.size())
        throw RunError("LAMMPS backend resume: checkpoint of " + std::to_string(k.ranks) +
                       " MPI ranks, this run has " + std::to_string(lmp_.size()));
    // The pair style read_restart makes must get the writer's instance number (see
    // dem_lammps/lammps_checkpoint.hpp); the counter then moves on from the larger value, so
    // pair styles made later in this process stay distinct.
    const int before = *counter;
    // Reads the restart with the pair-instance counter at base; the history fix's k it gave
    // (build removes the restart file: each read writes it again).
    auto read_at = [&](int base) {
        const std::string path = shared_temp_path(lmp_, ".restart");
        std::string why;
        if (root()) {
            try {
                write_file_bytes_atomic(path, k.restart);
            } catch (const std::exception& e) {
                why = e.what();
            }
        }
        if (bcast(why.empty() ? 1 : 0) == 0)
            throw RunError("LAMMPS backend resume: " + (root() ? why : "rank 0 failed"));
        lmp_.command("clear");
        *counter = base;
        try {
            build("read_restart " + path, path, true);
        } catch (...) {
            *counter = std::max(before, *counter);
            throw;
        }
        *counter = std::max(before, *counter);
        return lammps_history_instance(lmp_.handle(), true);
    };
    int base = k.pair_instance_base;
    int got = read_at(base);
    if (k.history_instance >= 0 && got >= 0 && got != k.history_instance) {
        // A checkpoint that a resumed run of an older bedwave wrote recorded that process's own
        // counter, not the one its history fix was made with (pair_base_ was not carried over
        // from the restore): the deck's offset from base to k is fixed, so the base that gives
        // the writer's k follows. Read once more with it.
        base += k.history_instance - got;
        got = read_at(base);
    }
    if (k.history_instance >= 0 && got != k.history_instance) {
        throw RunError(
            "LAMMPS backend resume: the restarted pair style's history fix is not "
            "NEIGH_HISTORY_HH" +
            std::to_string(k.history_instance) +
            " as in the checkpoint: LAMMPS would drop the contact history");
    }
    // A checkpoint this run writes records the base its history fix was made with.
    pair_base_ = base;
    const auto* step =
        static_cast<const std::int64_t*>(lammps_extract_global(lmp_.handle(), "ntimestep"));
    if (step == nullptr || *step != k.steps)
        throw RunError(
            "LAMMPS backend resume: the restart file is at another step than the checkpoint");
    lammps_set_fix_external_callback(lmp_.handle(), "bw_gas", &LammpsGasFix::callback, gas_.get());
    gas_->restore(k.u_sup, k.phi_reached_one != 0);
    steps_ = k.steps;
}

void LammpsDem::broadcast_from_root(std::vector<std::uint8_t>& bytes) {
    std::uint64_t n = bytes.size();
    MPI_Bcast(&n, 1, MPI_UINT64_T, 0, lmp_.comm());
    bytes.resize(static_cast<std::size_t>(n));
    // In pieces below MPI's int count limit.
    constexpr std::uint64_t kPiece = 1ULL << 30;
    for (std::uint64_t off = 0; off < n; off += kPiece) {
        MPI_Bcast(bytes.data() + off, static_cast<int>(std::min(kPiece, n - off)), MPI_BYTE, 0,
                  lmp_.comm());
    }
}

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
