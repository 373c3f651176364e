// One-dimensional, incompressible, inertialess gas coupled to the particles (SPEC 2.3, paper
// eqs. [oneDeq], [1Dcont], [simpleNS], [3dperiodic]). The force on particle p is
//
//   F_p = c_p [ (u_s(z_p) - v_p) - (u_s(z_p) - U_s)/(1 - phi_p)^2 ],
//   c_p = (V_p/phi_p) beta(phi_p),
//
// with phi and the coarse-grained solid velocity u_s (a 3-vector) deposited on a 1D coupling
// grid with a filter ("hat": cloud-in-cell on nodes dem.coupling_dz apart, the paper's;
// "gaussian": standard deviation dem.coupling_width on nodes width/4 apart) and interpolated
// back to z_p with the same filter. U_s (a vector) comes from the discrete balance
//
//   U_s,z = [ N m g - Sum_p c_p (u_s,z - v_p,z) + Sum_p q_p u_s,z ] / Sum_p q_p,
//   q_p = c_p/(1-phi_p)^2,
//
// (horizontal components with a zero target), so the total gas force is exactly (0, 0, N m g)
// and the total solid momentum is conserved to round-off. The grid (continuum) form
//   U_grid = ( g phi_avg L + Int beta u_s,z/(1-phi)^2 dz ) / Int beta/(1-phi)^2 dz
// is computed alongside for the report (SPEC 2.3 explains why it is not used).
//
// The work is split into passes over particle ranges so the engine can run them inside its
// OpenMP region. Partial sums go to slots (the engine uses one per fixed chunk of particles,
// a layout that depends on N only) reduced in slot order, so the result does not depend on the
// number of threads.
#pragma once

#include <array>
#include <vector>

#include "closures/drag.hpp"
#include "core/scene.hpp"
#include "dem/periodic_box.hpp"
#include "dem/state.hpp"

namespace bedwave::dem {

class GasCoupling {
  public:
    enum class Filter { Hat, Gaussian };

    // Reads gas.*, dem.coupling_*; box for L_z and the area. threads: copies of the node
    // fields; slots: partial-sum buffers (default one per thread).
    void configure(const Scene& scene, const PeriodicBox& box, std::size_t particles, int threads,
                   int slots = 0);

    bool finite_re() const { return drag_ == closures::DragKind::WenYu; }
    int nodes() const { return k_; }
    double spacing() const { return h_; }
    Filter filter() const { return filter_; }

    // Pass 1 (particle range [b, e)): filter weights of each particle and its deposit into
    // the grid buffer of `slot`. vx is the velocity used (peculiar with shear).
    void deposit(std::size_t b, std::size_t e, int slot, const double* z, const double* vx,
                 const double* vy, const double* vz);
    // Pass 2 (every thread, after a barrier): reduces the grid buffers of slots 0..slots-1 in
    // order into this thread's copy of phi_k and u_k; thread 0 also forms the grid form of U_s.
    void finish_grid(int slots, int tid);
    // Pass 3 (range [b, e), by thread tid): phi_p, u_s(z_p), c_p, q_p and the partial sums of
    // the balance into `slot`. Returns false if some phi_p >= 1 (the caller reports it).
    bool particle_pass(std::size_t b, std::size_t e, int slot, int tid, const double* vx,
                       const double* vy, const double* vz);
    // Pass 3 between gas passes (dem.coupling_steps > 1, range [b, e)): the seven balance sums
    // from the held c_p, q_p and u_s(z_p) of the last particle pass with the current velocity,
    // so that pass 4 makes the total gas force exactly (0, 0, N m g) at every step.
    void held_pass(std::size_t b, std::size_t e, int slot, const double* vx, const double* vy,
                   const double* vz);
    // Pass 4 (every thread, after a barrier): U_s from the discrete balance (slots summed in
    // order) into this thread's copy (thread 0 publishes it). n_weight = N m g.
    void solve_superficial_velocity(int slots, int tid, double n_weight);
    // Pass 5 (per thread): adds the gas force to f.
    void add_forces(std::size_t b, std::size_t e, int tid, const double* vx, const double* vy,
                    const double* vz, double* fx, double* fy, double* fz) const;

    const std::array<double, 3>& superficial_velocity() const { return u_sup_; }
    double superficial_velocity_grid() const { return u_grid_; }
    // Sets U_s (used to lag the finite-Re drag; restored from checkpoints).
    void set_superficial_velocity(const std::array<double, 3>& u) { u_sup_ = u; }
    // phi on the coupling nodes at the last force evaluation.
    std::vector<double> phi_nodes() const {
        return std::vector<double>(nodes_.begin(), nodes_.begin() + k_);
    }
    double phi_at_particle(std::size_t p) const { return phi_p_[p]; }
    // Renumbers the per-particle filter data of the last deposit and the results of the last
    // particle pass: new index q holds old particle order[q] (the engine's spatial sort).
    void permute_particles(const std::vector<std::size_t>& order);

    // For callers that own the particles elsewhere (the LAMMPS backend, dem_lammps/): the
    // per-particle scratch sized for n particles (a rank's local atoms, which change as atoms
    // migrate; phi_avg keeps the total N given to configure), and the raw sums that a caller
    // combining several processes reduces between the passes (MPI_Allreduce with MPI_SUM):
    // after deposit, this thread's grid buffer (4 K values: weight, weight v_x, v_y, v_z per
    // node), and after particle_pass, its 7 balance sums (Sum c(u - v) [3], Sum q u [3],
    // Sum q). The native engine does not use these.
    void resize_particles(std::size_t n) {
        k0_.resize(n);
        w_.resize(n * static_cast<std::size_t>(nw_));
        for (auto* v : {&phi_p_, &ux_p_, &uy_p_, &uz_p_, &c_p_, &q_p_}) v->resize(n);
    }
    double* grid_buffer(int slot) { return buf_.data() + static_cast<std::size_t>(slot) * stride_; }
    double* balance_sums(int slot) { return partial_.data() + static_cast<std::size_t>(8 * slot); }
    static constexpr int kBalanceSums = 7;

  private:
    template <bool Hat, bool FiniteRe>
    bool particle_pass_impl(std::size_t b, std::size_t e, int slot, int tid, const double* vx,
                            const double* vy, const double* vz);
    double beta_over_phi(double phi, double slip) const;  // beta(phi)/phi
    double wen_yu_factor(double phi) const;  // (1 - phi)^(-2.65), tabulated (Stokes drag)
    void build_table();
    std::vector<double> tab_g_, tab_dg_;
    double tab_h_ = 0.0;

    Filter filter_ = Filter::Hat;
    closures::DragKind drag_ = closures::DragKind::WenYuStokes;
    double stokes_ = 55.0, density_ratio_ = 1.4e-3, gravity_ = 1.0;
    double lz_ = 18.0, area_ = 100.0, sigma_ = 0.75, phi_avg_ = 0.0;
    int k_ = 12;      // nodes
    double h_ = 1.5;  // node spacing
    int nw_ = 2;      // filter nodes per particle
    // Cache-line aligned: threads write disjoint particle ranges that start on a line.
    std::vector<int, CacheAligned<int>> k0_;  // first node of each particle's stencil
    ParticleArray w_;                         // nw_ weights per particle (they sum to 1)
    std::size_t stride_ = 48;                 // 4 K rounded up to whole cache lines
    ParticleArray buf_;                       // per slot: 4 K (weight, weight * v)
    ParticleArray nodes_;                     // per thread: phi_k, u_x,k, u_y,k, u_z,k (K each)
    struct alignas(64) U {
        std::array<double, 3> u{};
    };
    std::vector<U> u_thread_;  // per thread: U_s of this step
    ParticleArray phi_p_, ux_p_, uy_p_, uz_p_, c_p_, q_p_;
    ParticleArray partial_;  // per slot: 7 sums (8 with padding: one cache line)
    std::array<double, 3> u_sup_ = {0, 0, 0};
    double u_grid_ = 0.0;
};

}  // namespace bedwave::dem
