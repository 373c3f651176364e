#include "compare/fits.hpp"

#include <gsl/gsl_blas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_matrix.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <gsl/gsl_vector.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

namespace bedwave::compare {

namespace {

struct FitData {
    const FitModel* model;
    std::vector<FitX> x;
    std::vector<double> y, w;  // w = 1/sigma
    std::size_t p;
    bool failed = false;
};

// Weighted residuals r_i = (y_i - f(x_i; p)) / sigma_i. A model that throws or returns a
// non-finite value marks the evaluation as bad so the trust-region step is rejected.
int residuals(const gsl_vector* params, void* data, gsl_vector* f) {
    auto* d = static_cast<FitData*>(data);
    std::vector<double> p(d->p);
    for (std::size_t k = 0; k < d->p; ++k) p[k] = gsl_vector_get(params, k);
    try {
        for (std::size_t i = 0; i < d->x.size(); ++i) {
            const double m = (*d->model)(d->x[i], p);
            if (!std::isfinite(m)) return GSL_EBADFUNC;
            gsl_vector_set(f, i, (d->y[i] - m) * d->w[i]);
        }
    } catch (...) {
        d->failed = true;
        return GSL_EBADFUNC;
    }
    return GSL_SUCCESS;
}

struct GslFree {
    void operator()(gsl_multifit_nlinear_workspace* w) const { gsl_multifit_nlinear_free(w); }
    void operator()(gsl_matrix* m) const { gsl_matrix_free(m); }
    void operator()(gsl_vector* v) const { gsl_vector_free(v); }
};

// GSL's default handler aborts the process; turn it off for the duration of a fit.
struct GslHandlerOff {
    gsl_error_handler_t* old = gsl_set_error_handler_off();
    ~GslHandlerOff() { gsl_set_error_handler(old); }
};

}  // namespace

FitResult fit(const FitModel& model, const std::vector<FitX>& x, const std::vector<double>& y,
              const std::vector<double>& sigma, const std::vector<double>& p0,
              std::vector<std::string> names) {
    FitResult r;
    const std::size_t np = p0.size();
    r.names = std::move(names);
    r.names.resize(np);
    r.params = p0;
    r.errors.assign(np, std::numeric_limits<double>::quiet_NaN());

    const std::size_t m = std::min(x.size(), y.size());
    r.weighted = sigma.size() >= m;
    for (std::size_t i = 0; i < m && r.weighted; ++i) {
        if (std::isfinite(y[i]) && !(sigma[i] > 0.0 && std::isfinite(sigma[i]))) r.weighted = false;
    }
    FitData d{&model, {}, {}, {}, np};
    for (std::size_t i = 0; i < m; ++i) {
        if (!std::isfinite(x[i].phi) || !std::isfinite(x[i].rate) || !std::isfinite(y[i])) continue;
        d.x.push_back(x[i]);
        d.y.push_back(y[i]);
        d.w.push_back(r.weighted ? 1.0 / sigma[i] : 1.0);
    }
    r.n = d.x.size();
    if (np == 0 || r.n <= np) {
        r.status = "not fitted: " + std::to_string(r.n) + " valid points for " +
                   std::to_string(np) + " parameters";
        return r;
    }
    r.dof = r.n - np;

    GslHandlerOff handler_off;
    gsl_multifit_nlinear_fdf fdf{};
    fdf.f = residuals;
    fdf.df = nullptr;  // forward-difference Jacobian
    fdf.fvv = nullptr;
    fdf.n = r.n;
    fdf.p = np;
    fdf.params = &d;
    gsl_multifit_nlinear_parameters fp = gsl_multifit_nlinear_default_parameters();
    std::unique_ptr<gsl_multifit_nlinear_workspace, GslFree> w(
        gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &fp, r.n, np));
    std::unique_ptr<gsl_vector, GslFree> xv(gsl_vector_alloc(np));
    for (std::size_t k = 0; k < np; ++k) gsl_vector_set(xv.get(), k, p0[k]);
    int status = gsl_multifit_nlinear_init(xv.get(), &fdf, w.get());
    if (status != GSL_SUCCESS) {
        r.status = std::string("not fitted: model fails at the initial guess (") +
                   gsl_strerror(status) + ")";
        return r;
    }
    int info = 0;
    constexpr std::size_t kMaxIter = 200;
    status =
        gsl_multifit_nlinear_driver(kMaxIter, 1e-10, 1e-10, 0.0, nullptr, nullptr, &info, w.get());
    r.iterations = gsl_multifit_nlinear_niter(w.get());
    r.converged = status == GSL_SUCCESS;
    r.status = status == GSL_SUCCESS
                   ? std::string(info == 1 ? "converged (step size)" : "converged (gradient)")
                   : std::string("not converged: ") + gsl_strerror(status);

    const gsl_vector* best = gsl_multifit_nlinear_position(w.get());
    for (std::size_t k = 0; k < np; ++k) r.params[k] = gsl_vector_get(best, k);
    const gsl_vector* f = gsl_multifit_nlinear_residual(w.get());
    gsl_blas_ddot(f, f, &r.chi2);
    r.chi2_dof = r.chi2 / static_cast<double>(r.dof);

    std::unique_ptr<gsl_matrix, GslFree> cov(gsl_matrix_alloc(np, np));
    gsl_multifit_nlinear_covar(gsl_multifit_nlinear_jac(w.get()), 0.0, cov.get());
    r.covariance.resize(np * np);
    for (std::size_t a = 0; a < np; ++a) {
        for (std::size_t b = 0; b < np; ++b) {
            r.covariance[a * np + b] = gsl_matrix_get(cov.get(), a, b) * r.chi2_dof;
        }
        r.errors[a] = std::sqrt(r.covariance[a * np + a]);
    }

    double sw = 0.0, swy = 0.0;
    for (std::size_t i = 0; i < r.n; ++i) {
        sw += d.w[i] * d.w[i];
        swy += d.w[i] * d.w[i] * d.y[i];
    }
    const double ybar = swy / sw;
    double ss_tot = 0.0;
    for (std::size_t i = 0; i < r.n; ++i) {
        ss_tot += d.w[i] * d.w[i] * (d.y[i] - ybar) * (d.y[i] - ybar);
    }
    r.r2 = ss_tot > 0.0 ? 1.0 - r.chi2 / ss_tot : std::numeric_limits<double>::quiet_NaN();
    return r;
}

FitResult fit_rate_correction(const std::vector<double>& phi, const std::vector<double>& rate,
                              const std::vector<double>& q_dem,
                              const std::vector<double>& q_dem_std,
                              const std::vector<double>& q_ktgm) {
    std::vector<FitX> x;
    std::vector<double> y, s;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    for (std::size_t i = 0; i < phi.size(); ++i) {
        const double q = q_ktgm[i];
        if (!(q > 0.0) || !std::isfinite(q_dem[i])) continue;
        x.push_back({phi[i], rate[i]});
        y.push_back(q_dem[i] / q);
        s.push_back(i < q_dem_std.size() ? q_dem_std[i] / q : nan);
    }
    const FitModel model = [](const FitX& p, std::span<const double> c) {
        const double r = std::fabs(p.rate);
        return 1.0 + c[0] * r + c[1] * r * r;
    };
    return fit(model, x, y, s, {0.0, 0.0}, {"a", "b"});
}

PhiMaxFit fit_phi_max(const std::vector<double>& phi, const std::vector<double>& g_contact,
                      const std::vector<double>& g_contact_std, double restitution,
                      const std::string& g0_model, double phi_max0) {
    PhiMaxFit out;
    out.g0_model = g0_model;
    const auto kind = closures::g0_model(g0_model).kind;
    const double e1 = 1.0 + restitution;
    std::vector<FitX> x;
    std::vector<double> y, s;
    double phi_hi = 0.0;
    for (std::size_t i = 0; i < phi.size(); ++i) {
        if (!std::isfinite(phi[i]) || !std::isfinite(g_contact[i]) || phi[i] <= 0.0) continue;
        x.push_back({phi[i], 0.0});
        y.push_back(1.0 + 2.0 * e1 * phi[i] * g_contact[i]);
        s.push_back(2.0 * e1 * phi[i] * (i < g_contact_std.size() ? g_contact_std[i] : 0.0));
        phi_hi = std::max(phi_hi, phi[i]);
    }
    // phi_max = phi_hi + exp(q) > phi_hi: the diverging forms stay finite at every data point.
    const FitModel model = [=](const FitX& p, std::span<const double> c) {
        const double pm = phi_hi + std::exp(c[0]);
        return 1.0 + 2.0 * e1 * p.phi * closures::g0(kind, p.phi, pm);
    };
    const double q0 = std::log(std::max(phi_max0 - phi_hi, 1e-3));
    out.fit = fit(model, x, y, s, {q0}, {"ln(phi_max - phi_data_max)"});
    if (out.fit.dof == 0) {  // not attempted: too few points
        out.phi_max = out.phi_max_std = std::numeric_limits<double>::quiet_NaN();
        return out;
    }
    const double gap = std::exp(out.fit.params[0]);
    out.phi_max = phi_hi + gap;
    out.phi_max_std = gap * out.fit.errors[0];  // first order in q
    return out;
}

}  // namespace bedwave::compare
