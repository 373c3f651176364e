// Conservative finite-volume semi-discretisation of the two-fluid model (model.hpp) on a
// periodic grid of N cells, dz = L/N.
//
// State u: N*nvar entries, cell-interleaved [phi, phi v, (phi T)] per cell (conserved
// variables). Scheme (second order in smooth regions):
//  - convective part d_z((v - c) U) + d_z p_s: MUSCL reconstruction of the primitive variables
//    (phi, v, T) with the van Albada slope s = ab(a+b)/(a^2+b^2) for ab > 0, else 0 (TVD, so
//    reconstructed phi and T stay inside their neighbours' range: positivity; van Albada rather
//    than minmod because it is continuous and nearly smooth, which Newton in the implicit
//    integrators prefers), and the Rusanov (local Lax-Friedrichs) flux with speed
//    a = max(|v_L - c|, |v_R - c|) + max(c_s,i, c_s,i+1), c_s from sound_speed_squared().
//    The pressure p_s is part of the momentum flux, so its gradient is a flux difference and
//    the discrete total momentum changes only through the sources.
//  - viscous and conductive fluxes central: lambda_{i+1/2} (v_{i+1} - v_i)/dz with the face
//    coefficient the mean of the two cells (likewise kappa d_z T).
//  - energy equation work terms (ktgm): -p_s d_z v with the central d_z v in the cell, and the
//    viscous heating lambda_v (d_z v)^2 as the mean of the two face values.
//  - sources (drag - weight, -Gamma - J_vis + J_prod) at cell centres (midpoint rule).
// R includes + c d_z u (frame moving at speed c), so a travelling wave of speed c is steady.
#pragma once

#include <utility>
#include <vector>

#include "continuum/model.hpp"

namespace bedwave::continuum {

// Primitive values of one cell.
struct CellState {
    double phi = 0.0, v = 0.0, T = 0.0;
};

class FiniteVolume1D {
  public:
    // Ghost cells each side needed by the stencil (MUSCL: two).
    static constexpr int kGhost = 2;

    FiniteVolume1D(const TfmParams& params, int cells);

    int cells() const { return n_; }
    double dz() const { return dz_; }
    int nvar() const { return nvar_; }
    int size() const { return n_ * nvar_; }
    const TfmParams& params() const { return p_; }

    // Semi-discrete right-hand side du/dt = R(u, j) in a frame moving at speed c (c = 0: lab):
    // R includes + c d_z u so that a travelling wave of speed c is a steady state.
    // Throws closures::DomainError (caught by callers) if phi leaves (0, phi_max) or T <= 0.
    void rhs(const double* u, double j, double c, double* dudt) const;

    // Same on a window of n_local cells: u_ghosted holds kGhost cells, the n_local owned cells,
    // kGhost cells (the layout of a PETSc DMDA local vector with stencil width kGhost).
    // dudt gets n_local*nvar entries. first_cell is the global index of the first owned cell
    // (for error messages only).
    void rhs_window(const double* u_ghosted, int n_local, double j, double c, double* dudt,
                    int first_cell = 0) const;

    // Algebraic constraint g(u, j) = Int q (j - v) dz - g phi_avg L, q = beta/(1-phi)^2
    // (zero fixes j). Linear in j.
    double constraint(const double* u, double j) const;
    // The j that zeroes the constraint: j = (g phi_avg L + Int q v dz) / Int q dz.
    double solve_j(const double* u) const;
    // Partial sums over n_local cells (no ghosts) for a distributed solve_j:
    // sum_q = Sum q dz, sum_qv = Sum q v dz.
    void constraint_sums(const double* u, int n_local, double* sum_q, double* sum_qv) const;
    // dg/du (size() entries, row of the Jacobian) and dg/dj.
    void constraint_gradient(const double* u, double j, double* dg_du) const;
    double constraint_dj(const double* u) const;

    // Sparse pattern of dR/du: (row, col) pairs, sorted by column then row. Every cell couples
    // with the cells within kGhost (periodic), full nvar x nvar blocks.
    std::vector<std::pair<int, int>> jacobian_pattern() const;
    // Column colouring of that pattern (structurally orthogonal groups for finite differences):
    // colour[col] in [0, ncolours). ncolours = (2 kGhost + 1) nvar when N is a multiple of
    // 2 kGhost + 1, a few more otherwise.
    std::vector<int> jacobian_colouring(int* ncolours) const;
    // dR/dj column (size() entries): only the sources depend on j.
    void rhs_dj(const double* u, double j, double* col) const;

    // Conversions between u and primitive values.
    CellState cell(const double* u, int i) const;
    void set_cell(double* u, int i, const CellState& s) const;
    // u from profiles (T ignored by the isothermal model; pass empty T then).
    std::vector<double> pack(const std::vector<double>& phi, const std::vector<double>& v,
                             const std::vector<double>& T) const;
    // Cell-centre coordinate z_i = (i + 1/2) dz.
    double z(int i) const { return (i + 0.5) * dz_; }
    // Typical magnitude of each conserved variable in state u (nvar values), the floor of the
    // finite-difference increments of the integrators: phi_mean, phi_mean * V, phi_mean * T_s
    // with V = max(mean |v|, j0, 1e-3) and T_s = max(mean T, 1e-6). A plain mean of |u| fails
    // for the momentum of a bed at rest (zero), where it would give increments of 1e-16.
    std::vector<double> typical_magnitudes(const double* u) const;
    // Totals Int phi dz and Int phi v dz (mass and momentum).
    double total_mass(const double* u) const;
    double total_momentum(const double* u) const;

  private:
    TfmParams p_;
    int n_, nvar_;
    double dz_;
};

}  // namespace bedwave::continuum
