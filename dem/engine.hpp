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
// Speed: the physics a scene enables (friction, cohesion, gas, shear) is a set of compile-time
// flags; the matching specialisation of the step (pair loop over ContactEvaluator<...>) is
// picked once from a table when the engine is built (HOOMD-blue's PotentialPair<Evaluator>
// idea). Threads: one OpenMP region per step with a static partition of particles (rows of the
// balanced half list, dem/neighbor_list.hpp) into contiguous blocks; each thread accumulates
// pair forces in its own buffer and the buffers are summed in thread order. A half list with
// per-thread buffers does each pair once (a full list would do it twice); the fixed partition
// and fixed reduction order make runs deterministic for a given thread count (1 and 2 threads
// agree to round-off, not bit for bit).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/scene.hpp"
#include "dem/contact_law.hpp"
#include "dem/gas_coupling.hpp"
#include "dem/neighbor_list.hpp"
#include "dem/periodic_box.hpp"
#include "dem/state.hpp"

namespace bedwave::dem {

// Box-wide quantities at the current step.
struct BoxStats {
    double kinetic_energy = 0.0;  // translational + rotational, lab frame
    double kinetic_translational = 0.0;
    double temperature = 0.0;          // (1/3N) Sum |v~ - <v~>|^2, v~ peculiar velocity
    double pressure = 0.0;             // Tr(sigma)/3, kinetic + contact (needs a collect step)
    std::array<double, 9> stress{};    // sigma_ab, compression positive (needs a collect step)
    double potential_energy = 0.0;     // springs (needs a collect step)
    std::array<double, 3> momentum{};  // Sum m v
};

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
    BoxGeometry geometry() const { return box_.geometry(); }
    const PeriodicBox& box() const { return box_; }
    const ContactParams& contact() const { return cp_; }
    double dt() const { return dt_; }
    double time() const { return static_cast<double>(step_) * dt_; }
    long long steps_done() const { return step_; }
    int threads() const { return threads_; }
    std::size_t size() const { return s_.size(); }
    const NeighborList& neighbors() const { return nl_; }
    bool gas_enabled() const { return gas_on_; }
    const GasCoupling& gas() const { return gas_; }

    // Statistics of the current state; pressure/stress/potential refer to the last collect step.
    BoxStats stats() const;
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
        std::vector<double> fx, fy, fz, tx, ty, tz;
        std::vector<NeighborList::HistoryEntry> history;
        double offset = 0.0;
        std::array<double, 3> u_sup{};
        long long step = 0;
        double moved = 0.0, offset_moved = 0.0;  // list displacement bookkeeping
    };
    Snapshot save() const;
    void restore(const Snapshot& snap);

  private:
    void setup(const Scene& scene, std::size_t n);
    void initial_forces();
    void rebuild_list();
    void sort_particles();  // spatial renumbering (cell order), keeps the contact history
    std::vector<NeighborList::HistoryEntry> sorted_history_;
    [[noreturn]] void report_blow_up(long long step) const;

    template <class Physics, bool Collect>
    void step_impl(bool pairs);
    template <class Physics, bool Collect>
    void forces_impl(int tid, std::size_t b, std::size_t e, bool pairs);

    using StepFn = void (Engine::*)(bool);
    StepFn step_plain_ = nullptr, step_collect_ = nullptr;
    StepFn init_forces_ = nullptr;
    template <class Physics>
    void initial_forces_impl(bool);
    template <class Physics>
    static void bind(Engine& e);
    friend struct StepTable;

    ContactParams cp_;
    PeriodicBox box_;
    ParticleState s_;
    std::vector<double> fx_, fy_, fz_, tx_, ty_, tz_;
    double moved_ = 0.0;         // bound on any particle's displacement since the list build
    double offset_moved_ = 0.0;  // Lees-Edwards offset change since then
    NeighborList nl_;
    GasCoupling gas_;
    bool gas_on_ = true;
    double gravity_ = 1.0;
    double dt_ = 0.0;
    double v_bound2_ = 0.0;  // blow-up: |v| dt > 0.1 d_p in one step
    long long step_ = 0;
    int threads_ = 1;
    // Verlet skin: 0.05-0.08 measured fastest on the bench scene (0.15 is ~10 % slower).
    double skin_ = 0.08;

    // Per-thread scratch (index tid): packed force buffers, the
    // largest squared displacement, the first bad particle, the largest overlap, collect sums.
    struct alignas(32) Packed4 {
        double v[4];
    };
    struct alignas(64) Packed8 {
        double v[8];
    };
    std::vector<std::vector<Packed8>> tbuf_;  // per thread: (f, tau) of every particle
    std::vector<Packed4> pos_;                // (x, y, z) copy for the pair loop
    std::vector<Packed8> vel_;                // (v, w) copy (half-step values in a step)
    void pack(std::size_t p) {
        pos_[p] = Packed4{{s_.x[p], s_.y[p], s_.z[p], 0.0}};
        vel_[p] = Packed8{{s_.vx[p], s_.vy[p], s_.vz[p], s_.wx[p], s_.wy[p], s_.wz[p], 0.0, 0.0}};
    }
    struct ThreadSlot {
        double max_v2 = 0.0;
        long long bad_particle = -1;
        double worst_overlap = 0.0;
        std::uint32_t worst_i = 0, worst_j = 0;
        bool gas_bad = false;
        std::array<double, 9> virial{};
        double potential = 0.0;
        std::vector<PairForce> pairs;
        char pad[64];  // keeps two threads' slots off one cache line
    };
    std::vector<ThreadSlot> slots_;
    std::vector<double> pvx_;  // peculiar v_x for the gas with shear
    std::array<double, 9> virial_{};
    double potential_ = 0.0;
    std::vector<PairForce> pairs_out_;
};

// Number of particles of a scene: round(phi_avg V / (pi/6)).
std::size_t particle_count(const Scene& scene);
// dt and t_c from the scene (validates dem.dt_factor in (0, 0.2]).
double time_step(const Scene& scene, const ContactParams& cp);

}  // namespace bedwave::dem
