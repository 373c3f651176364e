// Nonlinear least squares (GSL gsl_multifit_nlinear, trust region with Levenberg-Marquardt
// steps, finite-difference Jacobian) for the rate-dependent corrections of SPEC 5.
//
// Minimises chi2 = Sum ((y_i - f(x_i; p)) / sigma_i)^2. Standard errors are
// sqrt(diag(C) chi2/dof), C = (J^T J)^-1 at the optimum (J of the weighted residuals): scaling
// by chi2/dof makes them honest when the sigmas are only relative (the DEM's snapshot stds are
// spreads, not errors of the mean). Goodness of fit: chi2/dof and the weighted R^2 =
// 1 - chi2 / Sum w (y - ybar_w)^2. When any sigma is missing (<= 0 or not finite) all points
// get unit weight (weighted = false).
#pragma once

#include <cstddef>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "closures/g0.hpp"

namespace bedwave::compare {

struct FitX {
    double phi = 0.0;
    double rate = 0.0;  // (du_z/dz)/sqrt(T)
};

using FitModel = std::function<double(const FitX& x, std::span<const double> p)>;

struct FitResult {
    std::vector<std::string> names;
    std::vector<double> params, errors;
    std::vector<double> covariance;  // p x p row-major, scaled by chi2/dof
    double chi2 = 0.0, chi2_dof = 0.0, r2 = 0.0;
    std::size_t n = 0, dof = 0, iterations = 0;
    bool converged = false;
    bool weighted = true;
    std::string status;  // GSL's reason, or why the fit was not attempted
};

// Generic fit. Points with a non-finite x, y or (when weighted) sigma are dropped. Needs more
// points than parameters; otherwise converged = false and status says why (no throw).
FitResult fit(const FitModel& model, const std::vector<FitX>& x, const std::vector<double>& y,
              const std::vector<double>& sigma, const std::vector<double>& p0,
              std::vector<std::string> names = {});

// (a) Rate-dependent correction of a KTGM quantity:
//     Q_DEM = Q_KTGM(phi, T) (1 + a |r| + b r^2),   r = (du_z/dz)/sqrt(T).
// Fitted as Q_DEM/Q_KTGM = 1 + a|r| + b r^2 with sigma/Q_KTGM (the same chi2). Points with
// Q_KTGM masked (NaN) or <= 0 are dropped. Parameters {a, b}.
FitResult fit_rate_correction(const std::vector<double>& phi, const std::vector<double>& rate,
                              const std::vector<double>& q_dem,
                              const std::vector<double>& q_dem_std,
                              const std::vector<double>& q_ktgm);

// (b) Effective packing limit of a diverging g0: fit phi_max so that
//     1 + 2 (1+e) phi g0(phi; phi_max) = 1 + 2 (1+e) phi g_contact (measured).
// phi_max is kept above the largest phi of the data by fitting q = ln(phi_max - phi_data_max).
struct PhiMaxFit {
    std::string g0_model;
    double phi_max = 0.0, phi_max_std = 0.0;
    FitResult fit;  // in the parameter q (names {"ln(phi_max - phi_data_max)"})
};
PhiMaxFit fit_phi_max(const std::vector<double>& phi, const std::vector<double>& g_contact,
                      const std::vector<double>& g_contact_std, double restitution,
                      const std::string& g0_model, double phi_max0 = 0.63);

}  // namespace bedwave::compare
