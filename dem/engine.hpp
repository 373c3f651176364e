// The DEM engine: particles in a periodic (optionally Lees-Edwards sheared) box, pair contact
// law with history, cohesion, 1D gas coupling and gravity, advanced by velocity Verlet
// (SPEC 2.1-2.4).
//
// Integration (translation and rotation), one step of length dt:
//   v_h = v(t) + F(t) dt/(2m),  w_h = w(t) + tau(t) dt/(2I),  x(t+dt) = x(t) + v_h dt,
//   F(t+dt) = F(x(t+dt), v_h, w_h),   v(t+dt) = v_h + F(t+dt) dt/(2m)  (same for w).
// The velocity-dependent forces (normal dashpot, tangential slip, drag, u_s of the gas) use
// exactly the half-step velocities v_h, w_h (the LAMMPS convention), so the scheme is
// explicit; it is second order for conservative forces and first order in the dashpot term.
//
// Speed: the physics a scene enables is compile-time: the contact evaluator composed of the
// scene's slot models (dem/contact/models.hpp: normal, damping, tangential, cohesion) and the
// gas and shear flags; the matching specialisation of the step loop (pair loop over
// ContactEvaluator<...>) is picked once from a table generated from the slot lists when the
// engine is built (HOOMD-blue's PotentialPair<Evaluator> idea). Pairs: a full outer Verlet list
// (cutoff + skin, rebuilt rarely, with a spatial renumbering of the particles) is filtered every
// few steps into the contact list (cutoff + inner skin, dem/contact_list.hpp) that the per-step
// loop runs over.
//
// Threads: one OpenMP region for all n steps of step(n) (not one per step), a static partition
// of the particles into contiguous blocks. Each thread owns its rows of the contact list (each
// pair is evaluated in both rows, so a thread writes only its own particles' forces: no
// reduction). A step needs one barrier without gas (the pair loop then reads packed copies of
// positions and velocities double-buffered by step parity) and three with it (the gas grid and
// the U_s balance are global sums; they also separate the reads of other threads' particles
// from the writes). Partial sums are kept per fixed chunk of particles and summed in chunk
// order: the trajectory is bit-identical for any thread count.
//
// On the project's 2-core VM each thread of two runs its share of a step markedly slower than
// one thread runs the whole (1.3-1.5x speed-up at 24000 particles, 0.9-1.5x at 1513; measured
// in docs/performance.md): dem.threads = 0 gives each thread at least 1000 particles.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/scene.hpp"
#include "dem/contact/evaluator.hpp"
#include "dem/contact_law.hpp"
#include "dem/contact_list.hpp"
#include "dem/diagnostics.hpp"
#include "dem/gas_coupling.hpp"
#include "dem/neighbor_list.hpp"
#include "dem/periodic_box.hpp"
#include "dem/state.hpp"

namespace bedwave::dem {

class Engine {
  public:
    // Builds the initial state of the scene (dem.initial_state, seed dem.seed + realization).
    Engine(const Scene& scene, int realization = 0);
    // Starts from a given state (tests); positions must lie in the box.
    Engine(const Scene& scene, const ParticleState& initial);

    // Advances n steps. With collect = true, the last step also records the virial, the
    // spring energy and (if pairs = true) the pair forces for the observers.
    void step(long long n, bool collect = false, bool pairs = false);

    const ParticleState& state() const { return s_; }
    BoxGeometry geometry() const { return st_.box.geometry(); }
    const PeriodicBox& box() const { return st_.box; }
    const ContactParams& contact() const { return cp_; }
    // The contact sub-models the step loop was instantiated with (one per slot).
    const ContactModels& contact_models() const { return models_; }
    double dt() const { return dt_; }
    double time() const { return static_cast<double>(st_.step) * dt_; }
    long long steps_done() const { return st_.step; }
    int threads() const { return threads_; }
    std::size_t size() const { return s_.size(); }
    const NeighborList& neighbors() const { return nl_; }
    const ContactList& contacts() const { return cl_; }
    bool gas_enabled() const { return gas_on_; }
    // The next step runs the gas passes (always with dem.coupling_steps = 1): a checkpoint
    // written here resumes bit for bit.
    bool between_gas_cycles() const { return !gas_on_ || st_.step % gas_every_ == 0; }
    const GasCoupling& gas() const { return gas_; }

    // Statistics of the current state (dem/diagnostics.hpp box_stats); pressure/stress/potential
    // refer to the last collect step.
    BoxStats stats() const;
    // The contact virial Sum l f and the spring energy of the last collect step.
    const std::array<double, 9>& virial() const { return virial_; }
    double potential_energy() const { return potential_; }
    // Pair forces of the last collect step with pairs = true.
    const std::vector<PairForce>& pair_forces() const { return pairs_out_; }
    // Discrete and grid forms of U_s (z component) at the last force evaluation.
    double superficial_velocity() const { return gas_on_ ? gas_.superficial_velocity()[2] : 0.0; }
    std::array<double, 3> superficial_velocity_vector() const {
        return gas_on_ ? gas_.superficial_velocity() : std::array<double, 3>{0, 0, 0};
    }
    double superficial_velocity_grid() const {
        return gas_on_ ? gas_.superficial_velocity_grid() : 0.0;
    }

    // Full dynamic state for checkpoints: particles, forces of the last step (needed by the
    // first half-kick), history, offset, lagged U_s, step counter.
    struct Snapshot {
        ParticleState particles;
        ParticleArray fx, fy, fz, tx, ty, tz;
        std::vector<ContactList::HistoryEntry> history;
        double offset = 0.0;
        std::array<double, 3> u_sup{};
        long long step = 0;
        double moved = 0.0, offset_moved = 0.0;  // list displacement bookkeeping
    };
    Snapshot save() const;
    void restore(const Snapshot& snap);

  private:
    // The state a step advances besides the particles. In step(n) every thread works on its
    // own copy (identical in every thread: the same arithmetic on the same shared values);
    // thread 0 stores it back after the region.
    struct Local {
        PeriodicBox box;
        long long step = 0;
        double moved = 0.0;         // bound on any particle's displacement since the list build
        double offset_moved = 0.0;  // Lees-Edwards offset change since then
        double moved_in = 0.0, offset_moved_in = 0.0;  // the same for the contact list
    };
    void setup(const Scene& scene, std::size_t n);
    void initial_forces();
    void rebuild_list();              // outer and contact lists, serially
    void sort_particles(int parity);  // spatial renumbering (cell order), keeps the history
    void pack(int parity, std::size_t p);
    [[noreturn]] void report_blow_up(long long step) const;

    template <class Physics>
    void run_steps(long long n, bool collect, bool pairs);
    template <class Physics, bool Collect>
    bool one_step(int tid, Local& L, bool pairs);
    template <class Physics, bool Collect, bool Kick>
    // gas_now: the gas passes run (deposit, grid, particle pass); otherwise the coefficients
    // and u_s(z_p) of the last step that ran them are held (dem.coupling_steps > 1), and U_s is
    // solved from them with the current velocities, so the total gas force stays N m g.
    void compute_forces(int tid, int parity, const PeriodicBox& box, bool pairs,
                        bool gas_now = true);
    template <class Physics>
    void initial_forces_impl();
    template <class Physics>
    void gas_deposit(int tid, const PeriodicBox& box, bool deposit = true);

    using RunFn = void (Engine::*)(long long, bool, bool);
    using InitFn = void (Engine::*)();
    RunFn run_ = nullptr;
    InitFn init_forces_ = nullptr;
    template <class Physics>
    static void bind(Engine& e);
    friend struct StepTable;

    ContactParams cp_;
    ContactModels models_;  // of the bound evaluator
    bool history_ = false;  // its tangential model keeps per-pair history
    Local st_;              // box (with the Lees-Edwards offset), step counter, list bookkeeping
    ParticleState s_;
    ParticleArray fx_, fy_, fz_, tx_, ty_, tz_;
    NeighborList nl_;
    ContactList cl_;
    std::vector<ContactList::HistoryEntry> sorted_history_;
    GasCoupling gas_;
    bool gas_on_ = true;
    // dem.coupling_steps: the gas passes run at steps 1, 1 + k, 1 + 2k, ... (step counted from
    // 1), so a run resumed at a multiple of k (every snapshot, the run checks) resumes at one.
    long long gas_every_ = 1;
    double gravity_ = 1.0;
    double dt_ = 0.0;
    double v_bound2_ = 0.0;  // blow-up: |v| dt > 0.1 d_p in one step
    int threads_ = 1;
    // Outer Verlet skin and contact-list skin (d_p). The outer list is rebuilt when a pair may
    // have come closer than cutoff + inner skin, the contact list when one may have crossed
    // its inner skin. Measured on the bench scene (docs/performance.md).
    double skin_ = 0.3;
    double skin_in_ = 0.005;

    // Fixed chunks of particles (a function of N only) for the partial sums, and the thread
    // blocks (whole chunks). Chunks start on multiples of 16 particles: with the 64-byte aligned
    // arrays (doubles and ints) no cache line holds two threads' particles.
    std::vector<std::size_t> chunk_, block_;
    std::vector<int> block_chunk_;  // block t = chunks [block_chunk_[t], block_chunk_[t + 1])

    int chunks() const { return static_cast<int>(chunk_.size()) - 1; }
    int first_chunk(int tid) const;

    struct alignas(32) Packed4 {
        double v[4];
    };
    struct alignas(64) Packed8 {
        double v[8];
    };
    // Packed (x, y, z) and (v, w) (half-step values in a step) for the pair loop, written by
    // each particle's thread in the drift; two copies, by step parity, so a thread may drift
    // its particles of the next step while another still reads this step's copy. One thread,
    // or any number with gas (its barriers separate reads from writes), reads the particle
    // arrays directly.
    std::vector<Packed4> pos_[2];
    std::vector<Packed8> vel_[2];
    bool packed_ = false;  // the copies exist only with threads > 1 and no gas
    ContactList::Positions positions(int parity) const {
        if (packed_) {
            const double* p = pos_[parity].data()->v;
            return {p, p + 1, p + 2, 4};
        }
        return {s_.x.data(), s_.y.data(), s_.z.data(), 1};
    }
    // Per thread and step parity: what the drift and the force pass found (blow-up checks).
    struct alignas(64) Flags {
        double max_v2 = 0.0;
        long long bad_particle = -1;
        double worst_overlap = 0.0;
        std::uint32_t worst_i = 0, worst_j = 0;
        bool gas_bad = false;
    };
    std::vector<Flags> flags_[2];
    long long flag_step_[2] = {0, 0};  // the step each parity's flags belong to
    // Per chunk: collect sums of the last step.
    struct alignas(64) CollectSums {
        std::array<double, 9> virial{};
        double potential = 0.0;
        std::vector<PairForce> pairs;
    };
    std::vector<CollectSums> collect_;
    ParticleArray pvx_;  // peculiar v_x for the gas with shear
    std::array<double, 9> virial_{};
    double potential_ = 0.0;
    std::vector<PairForce> pairs_out_;
    // Per thread: the result of each evaluated contact-list entry of this step, read back at
    // its mirror entry (ContactList::mirror): each pair inside a thread's block is evaluated
    // once. in = 0: the pair was outside the interaction range.
    struct PairStore {
        double fx, fy, fz, tx, ty, tz;
        int in;
    };
    struct alignas(64) PairStoreBlock {
        std::vector<PairStore> v;
    };
    std::vector<PairStoreBlock> pair_store_;
};

// Number of particles of a scene: round(phi_avg V / (pi/6)).
std::size_t particle_count(const Scene& scene);
// dt and t_c from the scene (validates dem.dt_factor in (0, 0.2]).
double time_step(const Scene& scene, const ContactParams& cp);

}  // namespace bedwave::dem
