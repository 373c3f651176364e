// Linear stability of the uniform state of the two-fluid model (SPEC section 4).
//
// Perturb the uniform state (phi0, v = 0, T0, j0) by w' exp(i k z + s t), w = (phi, v, T)
// (primitive variables; T only for ktgm). The mixture flux is not perturbed for k != 0: the
// linearised constraint is Int [q'(phi0) j0 phi' - q0 v' + q0 j'] dz = 0, and the integrals of
// phi' and v' over a period vanish for a Fourier mode with k != 0, so j' = 0.
// Linearising SPEC 4 gives the pencil  s M w' = L(k) w'  with
//
//   M = | 1          0     0         |      (continuity, momentum, (3/2) energy)
//       | 0          phi0  0         |
//       | (3/2) T0   0     (3/2)phi0 |
//
//   L = | 0                    -i k phi0                       0                  |
//       | -i k p_phi + m_phi   -k^2 lambda_v + m_v             -i k p_T           |
//       | Q_phi                -i k ((3/2) phi0 T0 + pk0) + Q_v -k^2 kappa + Q_T  |
//
// p = solid_pressure (p_s plus the frictional part when enabled); pk0 is the kinetic-collisional
// pressure alone, because the model (discretisation.cpp) lets only that part do work on the
// fluctuations (frictional work goes to heat); lambda_v = mu_b + 4/3 mu_s,
// m = momentum_source = q(phi)(j - v) - g phi, Q = energy_source = -Gamma - J_vis + J_prod, all
// from continuum/model.hpp; the partial derivatives (p_phi, m_v, Q_T, ...) come from forward-
// mode automatic differentiation (Eigen AutoDiffScalar), so the pencil uses exactly the
// closures the finite-volume code integrates. The viscous heating lambda_v (d_z v)^2 is
// quadratic and drops out. M is invertible (phi0 > 0), so s are the eigenvalues of M^-1 L(k)
// (Eigen::ComplexEigenSolver). The isothermal model keeps the first two rows and columns.
//
// Isothermal closed form (SPEC 4, re-derived here; it is consistent with the PDE). With
// q = beta/(1-phi)^2 = 18 phi (1-phi)^-4.65 / St and j0 = g (St/18)(1-phi0)^4.65, the momentum
// source at v = 0 is m(phi) = g phi ((1-phi0)/(1-phi))^4.65 - g phi, so
//   F_phi := m_phi = g [1 + 4.65 phi0/(1-phi0)] - g = g 4.65 phi0/(1 - phi0)
// (drag gain minus the extra weight; the SPEC's F_phi with g = 1), F_v := m_v = -q0, P' = p_phi.
// Continuity gives v' = -s phi'/(i k phi0); the momentum row then reads
//   (phi0 s + k^2 lambda_v - F_v) v' = (F_phi - i k P') phi'
//   =>  phi0 s^2 - (F_v - k^2 lambda_v) s + k^2 phi0 P' + i k phi0 F_phi = 0   (SPEC's form).
// At s = i omega: the real part gives omega^2 = k^2 P', the imaginary part
// (k^2 lambda_v - F_v) omega = -k phi0 F_phi, so omega = -k sqrt(P') (phase speed +sqrt(P'),
// rising) and k_c^2 = (phi0 F_phi / sqrt(P') + F_v) / lambda_v, unstable for k < k_c.
#pragma once

#include <complex>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "continuum/model.hpp"
#include "continuum/uniform.hpp"

namespace bedwave {
struct StabilityConfig;
}

namespace bedwave::continuum {

using Complex = std::complex<double>;

// Derivatives of the model's terms at the uniform state (what the pencil is built from).
struct UniformDerivatives {
    double p0 = 0, p_phi = 0, p_T = 0;   // solid pressure and its partials
    double p_kin0 = 0;                   // kinetic-collisional part (energy work term)
    double lambda_v = 0, kappa = 0;      // transport coefficients (values only)
    double m_phi = 0, m_v = 0;           // momentum source q (j - v) - g phi
    double Q_phi = 0, Q_v = 0, Q_T = 0;  // energy source -Gamma - J_vis + J_prod
};

// One eigenpair of the pencil at wavenumber k.
struct Mode {
    Complex s;           // exp(i k z + s t): growth Re s, phase speed -Im s / k
    Eigen::VectorXcd w;  // primitive (phi, v[, T]), normalised so the phi entry is 1
    double growth() const { return s.real(); }
    double phase_speed(double k) const { return -s.imag() / k; }
};

class LinearStability {
  public:
    // Builds the uniform state and the AD derivatives. Throws closures::DomainError if the
    // uniform state is outside the closures' domain.
    explicit LinearStability(const TfmParams& params);

    const TfmParams& params() const { return p_; }
    const UniformState& base() const { return base_; }
    const UniformDerivatives& derivatives() const { return d_; }
    int nvar() const { return p_.nvar(); }
    // Cold ktgm state (no gas production): no pressure or viscosity, the linear problem is
    // ill-posed (Re s grows without bound with k). Queries below still work but mean little.
    bool ill_posed() const { return base_.cold; }

    Eigen::MatrixXcd mass_matrix() const;              // M
    Eigen::MatrixXcd operator_matrix(double k) const;  // L(k)
    Eigen::MatrixXcd symbol(double k) const;           // M^-1 L(k)

    // All eigenvalues s(k), sorted by decreasing real part.
    std::vector<Complex> eigenvalues(double k) const;
    // max Re s(k).
    double growth_rate(double k) const;
    // The mode of largest Re s with its eigenvector.
    Mode leading_mode(double k) const;

    // Primitive (phi, v, T) perturbation -> conserved (phi, phi v, phi T) perturbation at the
    // uniform state (v0 = 0): (phi', phi0 v', T0 phi' + phi0 T').
    Eigen::VectorXcd to_conserved(const Eigen::VectorXcd& w) const;

  private:
    TfmParams p_;
    UniformState base_;
    UniformDerivatives d_;
};

struct DispersionSample {
    double k = 0.0;
    std::vector<Complex> s;    // all eigenvalues, decreasing Re
    double growth = 0.0;       // max Re s
    double phase_speed = 0.0;  // -Im s / k of that mode
};

struct StabilityResult {
    UniformState base;
    std::vector<DispersionSample> samples;  // on [k_min, k_max], `points` equally spaced
    double k_min = 0.0, k_max = 0.0;
    // Roots of max Re s(k) = 0 inside [k_min, k_max], refined by Brent, increasing.
    std::vector<double> crossings;
    // Hopf point: the largest k where max Re s changes from > 0 to < 0 as k increases (the
    // short-wave edge of the unstable band; the uniform state is unstable for lambda >
    // lambda_c just below it). Empty when there is none in the range.
    std::optional<double> k_critical, lambda_critical;
    double omega_critical = 0.0;            // Im s at k_c
    double phase_speed_critical = 0.0;      // -Im s / k_c
    Eigen::VectorXcd eigenvector_critical;  // primitive, phi entry = 1
    // max Re s < 0 at every sample and no crossing: "linearly stable for all k in
    // [k_min, k_max]" (a result, not an error).
    bool stable_all_k = false;
    bool unstable_all_k = false;  // max Re s > 0 at every sample and no crossing
    bool ill_posed = false;       // cold ktgm state (see uniform.hpp); no samples computed
    std::string message;          // one line for logs and summary.json
};

// Sample s(k) and find the Hopf point. points >= 2, 0 < k_min < k_max.
StabilityResult analyse_stability(const TfmParams& params, double k_min, double k_max, int points);
StabilityResult analyse_stability(const TfmParams& params, const StabilityConfig& config);

// ---- isothermal closed form (tests, docs) ---------------------------------------------------
// Roots of phi0 s^2 - (F_v - k^2 lambda_v) s + k^2 phi0 P' + i k phi0 F_phi = 0 with
// P' = dp/dphi, F_v = -q0, F_phi = g 4.65 phi0 / (1 - phi0) (derivation above).
// Values from the closures directly (double), not from the AD pencil.
std::vector<Complex> isothermal_dispersion_closed_form(const TfmParams& params, double k);
// k_c^2 = (phi0 F_phi / sqrt(P') + F_v) / lambda_v; empty when the right side is <= 0.
std::optional<double> isothermal_critical_wavenumber_closed_form(const TfmParams& params);

// ---- maps of the Hopf point (docs/numerics.md) ----------------------------------------------
struct HopfMapPoint {
    double x = 0.0;  // the varied parameter (phi_avg or T)
    std::string g0;  // g0 model name
    std::optional<double> k_critical, lambda_critical;
    double phase_speed = 0.0;  // at k_c
    bool stable_all_k = false;
    std::string message;  // includes domain errors (e.g. phi_avg >= phi_max)
};
// k_c over phi_avg for the given model (params.model), one row per (g0 model, phi_avg). The
// phi_max of each row is the g0 model's registry default.
std::vector<HopfMapPoint> hopf_map_phi_avg(const TfmParams& base, const std::vector<double>& phi,
                                           const std::vector<std::string>& g0_models, double k_min,
                                           double k_max, int points);
// k_c over the isothermal temperature (base.model is forced to isothermal).
std::vector<HopfMapPoint> hopf_map_temperature(const TfmParams& base, const std::vector<double>& T,
                                               double k_min, double k_max, int points);

}  // namespace bedwave::continuum
