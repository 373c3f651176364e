// Travelling waves of the two-fluid model as a periodic boundary-value problem (SPEC 4).
//
// In the frame xi = z - c t a wave of speed c is a steady state of the finite-volume system:
//   R(u, j, c) = 0            N*nvar equations (FiniteVolume1D::rhs with frame speed c)
//   g(u, j) = 0               the mixture-flux constraint (total drag = weight)
// with unknowns u (N*nvar), j and c. Three of these are not independent or not fixed:
//  - mass: sum_i R_phi,i = 0 identically (telescoping fluxes), so the phi row of cell 0 is
//    replaced by  mean(phi) = phi_avg;
//  - Galilean invariance: (v + d, j + d, c + d) is again a solution (drag sees j - v, transport
//    sees v - c), and sum_i R_m,i = G/dz - g N (mean phi - phi_avg), G the constraint residual
//    and g gravity, so one momentum row is implied by the constraint and the mass row (exactly:
//    midpoint sources and the constraint use the same quadrature). The momentum row of cell 0
//    is replaced by mean(phi v) = 0: zero net solid flux, the frame of the DEM (whose total
//    momentum is zero) and the one a time integration from rest keeps (the constraint makes
//    total momentum an invariant);
//  - translation invariance: the phase condition  sum_i phi_ref'(z_i)(phi_i - phi_ref,i) = 0
//    (normalised by |phi_ref'|), phi_ref the initial guess (or the continuation predictor).
//    The discrete co-moving system is invariant under whole-cell shifts only; what remains is a
//    one-parameter family of discrete waves along which c and the cell-sampled amplitude vary
//    at the level of the discretisation error (~1e-6 and ~1e-4 at N = 64): the phase condition
//    picks one member.
// Newton (continuum/newton.cpp, Eigen::SparseLU with COLAMD and a backtracking line search
// that also backs off when a trial state leaves the closures' domain, phi >= phi_max or
// T <= 0): the Jacobian from coloured finite differences of rhs (continuum/fd_jacobian.hpp),
// the analytic j column and constraint row (FiniteVolume1D), finite-difference c (and, for
// continuation, L) columns, and analytic mass/momentum/phase rows.
#pragma once

#include <complex>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/Sparse>

#include "continuum/discretisation.hpp"
#include "continuum/fd_jacobian.hpp"
#include "continuum/model.hpp"
#include "continuum/newton.hpp"

namespace bedwave::continuum {

struct TravellingWaveOptions {
    int max_iterations = 40;
    double tolerance = 1e-10;  // max-norm of every residual row (incl. the replaced ones)
    double fd_step = 1.5e-8;   // relative finite-difference step (sqrt of machine epsilon)
    int max_backtracks = 12;   // line search halvings per Newton step
};

// A converged (or failed) wave and its diagnostics.
struct TravellingWave {
    TfmParams params;  // params.length = the wavelength lambda of this solution
    int cells = 0;
    std::vector<double> u;  // conserved state, cell-interleaved (FiniteVolume1D layout)
    double j = 0.0, c = 0.0;
    // Diagnostics (SPEC 2.6 definitions on the cell values).
    double amplitude = 0.0;    // max phi - min phi
    double phi_plateau = 0.0;  // mean phi where phi >= max phi - 0.01
    double phi_min = 0.0, phi_max = 0.0;
    double residual = 0.0;  // max-norm of R (all rows), g/L and the extra conditions
    int newton_iterations = 0;
    double wall_s = 0.0;
    bool converged = false;
    std::string message;

    double wavelength() const { return params.length; }
    std::vector<double> z() const;  // cell centres
    std::vector<double> phi() const;
    std::vector<double> v() const;
    std::vector<double> T() const;  // T_iso for the isothermal model
    void update_diagnostics();      // amplitude, plateau, min, max from u
};

// The extended system F(y) = 0, y = [u, j, c] (fixed L) or [u, j, c, L] (free L, with one
// extra linear row a . y = b supplied by the caller: arclength or amplitude condition).
// Exposed for the continuation code and for tests.
class WaveSystem {
  public:
    WaveSystem(const TfmParams& params, int cells);

    int cells() const { return cells_; }
    int nvar() const { return nvar_; }
    int state_size() const { return cells_ * nvar_; }  // n
    int index_j() const { return state_size(); }
    int index_c() const { return state_size() + 1; }
    int index_L() const { return state_size() + 2; }
    const TfmParams& params() const { return params_; }

    // phi_ref for the phase condition (cell values, size N; it need not be converged).
    void set_phase_reference(const std::vector<double>& phi_ref);

    // F (size n + 2) at y = [u, j, c] and length L. Throws closures::DomainError outside the
    // closures' domain.
    void residual(const double* y, double L, Eigen::VectorXd& F) const;
    // dF/d[u, j, c] (n+2 square) and, when dF_dL is non-null, the L column. F = residual(y, L).
    Eigen::SparseMatrix<double> jacobian(const double* y, double L, const Eigen::VectorXd& F,
                                         Eigen::VectorXd* dF_dL, double fd_step) const;
    // The unreplaced residual: max-norm of every rhs row, the constraint / L and the three
    // extra conditions. This is what "converged to 1e-10" refers to.
    double full_residual(const double* y, double L) const;

    const FiniteVolume1D& grid(double L) const;  // cached for the last L

  private:
    TfmParams params_;
    int cells_, nvar_;
    std::vector<double> phase_dir_;  // phi_ref' / |phi_ref'|
    std::vector<double> phi_ref_;
    std::optional<ColouredJacobian> fd_;  // dR/du (pattern and colouring of the grid)
    mutable std::optional<FiniteVolume1D> grid_;
    mutable double grid_L_ = -1.0;
};

// Optional extra row for a free-L solve: a . (y - y0) = 0 in the full y = [u, j, c, L].
struct ExtraRow {
    Eigen::VectorXd a;   // size n + 3
    Eigen::VectorXd y0;  // size n + 3
};

// Damped Newton on the wave system. With `extra` the unknowns are [u, j, c, L] (y has n+3
// entries) and the extra row closes the system; without it L = params.length is fixed and y
// has n+2 entries. On return y holds the last iterate.
NewtonReport newton_solve(const WaveSystem& sys, Eigen::VectorXd& y, double L_fixed,
                          const ExtraRow* extra, const TravellingWaveOptions& opt);

// The (n + 3) x (n + 3) bordered matrix of the extended system: J (n + 2 square), the column
// dF/dL appended as column n + 2, and `row` (size n + 3) as row n + 2. Used by the Newton
// solver (with an ExtraRow) and by continuation (tangent computation).
Eigen::SparseMatrix<double> bordered_jacobian(const Eigen::SparseMatrix<double>& J,
                                              const Eigen::VectorXd& dFdL,
                                              const Eigen::VectorXd& row);

// Solve at fixed wavelength params.length from a guess (u, j, c); the phase reference is the
// guess's phi. Does not throw for a failed solve: converged = false with the reason.
TravellingWave solve_travelling_wave(const TfmParams& params, int cells,
                                     const std::vector<double>& u_guess, double j_guess,
                                     double c_guess, const TravellingWaveOptions& opt = {});

// A guess from cell profiles, e.g. the last snapshot of run_tfm (TfmSnapshot phi, v, T, j) with
// its WaveSummary speed: the start of continue_from_wave for waves found by time integration
// (subcritical ones in particular). cells = phi.size(); T is ignored by the isothermal model.
TravellingWave wave_from_profiles(const TfmParams& params, const std::vector<double>& phi,
                                  const std::vector<double>& v, const std::vector<double>& T,
                                  double j, double c);

// Guess near a Hopf point: the uniform state plus amplitude * Re(w exp(i k z)), with w the
// critical eigenvector in conserved variables (phi entry 1, so `amplitude` is the phi
// amplitude, half of max - min), k = 2 pi / params.length, c the given phase speed.
TravellingWave linear_wave_guess(const TfmParams& params, int cells,
                                 const Eigen::VectorXcd& conserved_eigenvector, double amplitude,
                                 double phase_speed);

// ---- stability of a wave in its periodic box ----------------------------------------------------
// Linearise the DAE du/dt = R(u, j, c), 0 = g(u, j) about the wave in its co-moving frame:
// eliminating dj = -(dg/du du) / (dg/dj) gives A = dR/du - dR/dj (dg/du) / (dg/dj) (dense,
// coloured central differences of rhs, continuum/fd_jacobian.hpp). Perturbations that change the
// total mass or the total momentum are excluded: both are invariants of the box (mass exactly;
// momentum because the constraint makes the total drag equal the weight), and the subspace {sum
// dphi = 0, sum d(phi v) = 0} is invariant under A, so its spectrum is that of Q^T A Q with Q an
// orthonormal basis of the subspace. What remains near zero is the translation mode (approximately
// neutral: the co-moving discretisation is invariant under whole-cell shifts only); it is removed
// as the eigenvalue of smallest modulus when remove_translation is set. Only perturbations that fit
// the box (wavenumbers 2 pi m / L) are covered: this is the stability the DEM's periodic box sees,
// not the full Floquet-Bloch one. CAVEAT: the limited (van Albada) fluxes are not differentiable
// where a slope changes sign (at the wave's extrema, and everywhere at the uniform state, where a
// one-cell perturbation sees the first-order scheme), so the linearisation is only approximate
// there. The size of the translation eigenvalue (exactly 0 for a smooth scheme) measures that
// error; `stable` is left undecided (empty) when |max_growth| is below it.
struct WaveSpectrum {
    std::vector<std::complex<double>> eigenvalues;  // decreasing real part, translation removed
    std::complex<double> translation_eigenvalue{0.0, 0.0};
    double max_growth = 0.0;   // max Re s of the remaining modes
    double uncertainty = 0.0;  // max(tolerance, |translation_eigenvalue|)
    // max_growth < -uncertainty: stable; > uncertainty: unstable; otherwise undecided (empty).
    std::optional<bool> stable;
};
WaveSpectrum wave_spectrum(const TravellingWave& wave, bool remove_translation = true,
                           double tolerance = 1e-6);

}  // namespace bedwave::continuum
