#include "continuum/stability.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>
#include <unsupported/Eigen/AutoDiff>

#include "closures/g0.hpp"
#include "core/errors.hpp"
#include "core/scene.hpp"

namespace bedwave::continuum {
namespace {

using Ad = Eigen::AutoDiffScalar<Eigen::Vector3d>;  // derivatives w.r.t. (phi, v, T)

Ad seed(double value, int index) {
    return Ad(value, 3, index);
}

UniformDerivatives compute_derivatives(const TfmParams& p, const UniformState& u) {
    UniformDerivatives d;
    const Ad phi = seed(u.phi, 0);
    const Ad v = seed(0.0, 1);
    const Ad T = seed(u.T, 2);
    const Ad j(u.j, Eigen::Vector3d::Zero());

    const Ad ps = solid_pressure(p, phi, T);
    d.p0 = ps.value();
    d.p_phi = ps.derivatives()(0);
    d.p_T = p.isothermal() ? 0.0 : ps.derivatives()(2);
    d.p_kin0 = closures::pressure(u.phi, u.T, p.ktgm);

    const Ad m = momentum_source(p, phi, v, j);
    d.m_phi = m.derivatives()(0);
    d.m_v = m.derivatives()(1);

    d.lambda_v = longitudinal_viscosity(p, u.phi, u.T);
    if (!p.isothermal()) {
        d.kappa = conductivity(p, u.phi, u.T);
        const Ad Q = energy_source(p, phi, v, T, j);
        d.Q_phi = Q.derivatives()(0);
        d.Q_v = Q.derivatives()(1);
        d.Q_T = Q.derivatives()(2);
    }
    return d;
}

// Brent on growth(k) = 0 in [a, b] (a sign change is guaranteed by the caller).
struct GrowthFn {
    const LinearStability* ls;
};
double growth_cb(double k, void* data) {
    return static_cast<GrowthFn*>(data)->ls->growth_rate(k);
}

struct SolverDeleter {
    void operator()(gsl_root_fsolver* s) const { gsl_root_fsolver_free(s); }
};

double refine_root(const LinearStability& ls, double a, double b) {
    GrowthFn data{&ls};
    gsl_function f{&growth_cb, &data};
    std::unique_ptr<gsl_root_fsolver, SolverDeleter> solver(
        gsl_root_fsolver_alloc(gsl_root_fsolver_brent));
    gsl_error_handler_t* old = gsl_set_error_handler_off();
    gsl_root_fsolver_set(solver.get(), &f, a, b);
    int status = GSL_CONTINUE;
    double root = 0.5 * (a + b);
    for (int it = 0; it < 200 && status == GSL_CONTINUE; ++it) {
        gsl_root_fsolver_iterate(solver.get());
        root = gsl_root_fsolver_root(solver.get());
        status = gsl_root_test_interval(gsl_root_fsolver_x_lower(solver.get()),
                                        gsl_root_fsolver_x_upper(solver.get()), 0.0, 1e-14);
        if (ls.growth_rate(root) == 0.0) status = GSL_SUCCESS;
    }
    gsl_set_error_handler(old);
    if (status != GSL_SUCCESS) throw RunError("linear stability: Brent did not converge for k_c");
    return root;
}

}  // namespace

LinearStability::LinearStability(const TfmParams& params)
    : p_(params), base_(uniform_state(params)) {
    if (!base_.cold) d_ = compute_derivatives(p_, base_);
}

Eigen::MatrixXcd LinearStability::mass_matrix() const {
    const int n = nvar();
    Eigen::MatrixXcd M = Eigen::MatrixXcd::Zero(n, n);
    M(0, 0) = 1.0;
    M(1, 1) = base_.phi;
    if (n == 3) {
        M(2, 0) = 1.5 * base_.T;
        M(2, 2) = 1.5 * base_.phi;
    }
    return M;
}

Eigen::MatrixXcd LinearStability::operator_matrix(double k) const {
    const int n = nvar();
    const Complex ik(0.0, k);
    const double k2 = k * k;
    const double phi0 = base_.phi;
    Eigen::MatrixXcd L = Eigen::MatrixXcd::Zero(n, n);
    L(0, 1) = -ik * phi0;
    L(1, 0) = -ik * d_.p_phi + d_.m_phi;
    L(1, 1) = -k2 * d_.lambda_v + d_.m_v;
    if (n == 3) {
        L(1, 2) = -ik * d_.p_T;
        L(2, 0) = d_.Q_phi;
        L(2, 1) = -ik * (1.5 * phi0 * base_.T + d_.p_kin0) + d_.Q_v;
        L(2, 2) = -k2 * d_.kappa + d_.Q_T;
    }
    return L;
}

Eigen::MatrixXcd LinearStability::symbol(double k) const {
    // M is lower triangular with a positive diagonal: the solve is exact and cheap.
    return mass_matrix().triangularView<Eigen::Lower>().solve(operator_matrix(k));
}

std::vector<Complex> LinearStability::eigenvalues(double k) const {
    Eigen::ComplexEigenSolver<Eigen::MatrixXcd> es(symbol(k), false);
    if (es.info() != Eigen::Success) throw RunError("linear stability: eigen-solver failed");
    std::vector<Complex> s(es.eigenvalues().data(), es.eigenvalues().data() + nvar());
    std::sort(s.begin(), s.end(), [](Complex a, Complex b) { return a.real() > b.real(); });
    return s;
}

double LinearStability::growth_rate(double k) const {
    return eigenvalues(k).front().real();
}

Mode LinearStability::leading_mode(double k) const {
    Eigen::ComplexEigenSolver<Eigen::MatrixXcd> es(symbol(k), true);
    if (es.info() != Eigen::Success) throw RunError("linear stability: eigen-solver failed");
    int best = 0;
    for (int i = 1; i < nvar(); ++i) {
        if (es.eigenvalues()(i).real() > es.eigenvalues()(best).real()) best = i;
    }
    Mode m;
    m.s = es.eigenvalues()(best);
    m.w = es.eigenvectors().col(best);
    // Fix the arbitrary complex scale: phi entry = 1 (it is never zero for a mode that moves
    // mass; continuity gives phi' = -i k phi0 v'/s).
    m.w /= m.w(0);
    return m;
}

Eigen::VectorXcd LinearStability::to_conserved(const Eigen::VectorXcd& w) const {
    Eigen::VectorXcd u(w.size());
    u(0) = w(0);
    u(1) = base_.phi * w(1);
    if (w.size() == 3) u(2) = base_.T * w(0) + base_.phi * w(2);
    return u;
}

StabilityResult analyse_stability(const TfmParams& params, double k_min, double k_max, int points) {
    if (!(k_min > 0.0) || !(k_max > k_min)) {
        throw InputError("stability.k_min/k_max",
                         std::to_string(k_min) + ", " + std::to_string(k_max), "0 < k_min < k_max");
    }
    if (points < 2) throw InputError("stability.points", std::to_string(points), ">= 2");
    const LinearStability ls(params);
    StabilityResult r;
    r.base = ls.base();
    r.k_min = k_min;
    r.k_max = k_max;
    if (ls.ill_posed()) {
        r.ill_posed = true;
        r.message =
            "cold uniform state (ktgm without gas production: T0 = 0, no pressure or "
            "viscosity): the linearised model is ill-posed, no dispersion relation";
        return r;
    }
    r.samples.reserve(static_cast<size_t>(points));
    for (int i = 0; i < points; ++i) {
        DispersionSample smp;
        smp.k = k_min + (k_max - k_min) * i / (points - 1);
        smp.s = ls.eigenvalues(smp.k);
        smp.growth = smp.s.front().real();
        smp.phase_speed = -smp.s.front().imag() / smp.k;
        r.samples.push_back(std::move(smp));
    }
    // Sign changes of the sampled growth rate, refined by Brent (not read off the samples).
    std::optional<double> hopf;
    for (size_t i = 0; i + 1 < r.samples.size(); ++i) {
        const double ga = r.samples[i].growth, gb = r.samples[i + 1].growth;
        if ((ga > 0.0) == (gb > 0.0)) continue;
        const double root =
            ga == 0.0 ? r.samples[i].k : refine_root(ls, r.samples[i].k, r.samples[i + 1].k);
        r.crossings.push_back(root);
        if (ga > 0.0) hopf = root;  // unstable -> stable with increasing k; keep the largest
    }
    const bool all_neg = std::all_of(r.samples.begin(), r.samples.end(),
                                     [](const DispersionSample& s) { return s.growth < 0.0; });
    const bool all_pos = std::all_of(r.samples.begin(), r.samples.end(),
                                     [](const DispersionSample& s) { return s.growth > 0.0; });
    r.stable_all_k = all_neg;
    r.unstable_all_k = all_pos;
    std::ostringstream msg;
    if (hopf) {
        const Mode m = ls.leading_mode(*hopf);
        r.k_critical = *hopf;
        r.lambda_critical = 2.0 * closures::kPi / *hopf;
        r.omega_critical = m.s.imag();
        r.phase_speed_critical = m.phase_speed(*hopf);
        r.eigenvector_critical = m.w;
        msg.precision(10);
        msg << "Hopf point k_c = " << *hopf << " (lambda_c = " << *r.lambda_critical
            << ", phase speed " << r.phase_speed_critical << "); unstable for k < k_c";
    } else if (all_neg) {
        msg << "linearly stable for all k in [" << k_min << ", " << k_max << "]";
    } else if (all_pos) {
        msg << "linearly unstable for all k in [" << k_min << ", " << k_max
            << "]: no Hopf point in range";
    } else {
        msg << "growth changes sign (stable -> unstable with k) but no unstable -> stable "
               "crossing in range: no Hopf point";
    }
    r.message = msg.str();
    return r;
}

StabilityResult analyse_stability(const TfmParams& params, const StabilityConfig& config) {
    return analyse_stability(params, config.k_min, config.k_max, config.points);
}

// ---- isothermal closed form ----------------------------------------------------------------

namespace {
struct IsoCoefficients {
    double phi0, P, lambda_v, F_phi, F_v;
};
IsoCoefficients iso_coefficients(const TfmParams& p) {
    if (!p.isothermal()) throw InputError("tfm.model", "ktgm", "isothermal (closed form)");
    IsoCoefficients c{};
    c.phi0 = p.phi_avg;
    const double T = p.T_iso;
    // P' by a fourth-order central difference of the model's pressure (independent of the AD
    // used by LinearStability): error ~ h^4 p^(5) ~ 1e-13, round-off ~ 1e-16 p / h ~ 1e-13.
    const double h = 1e-3 * std::min(c.phi0, p.ktgm.phi_max - c.phi0);
    auto pr = [&](double x) { return solid_pressure(p, x, T); };
    c.P = (8.0 * (pr(c.phi0 + h) - pr(c.phi0 - h)) - (pr(c.phi0 + 2 * h) - pr(c.phi0 - 2 * h))) /
          (12.0 * h);
    c.lambda_v = longitudinal_viscosity(p, c.phi0, T);
    c.F_phi = p.gravity * 4.65 * c.phi0 / (1.0 - c.phi0);
    c.F_v = -interphase_q(p, c.phi0);
    return c;
}
}  // namespace

std::vector<Complex> isothermal_dispersion_closed_form(const TfmParams& params, double k) {
    const IsoCoefficients c = iso_coefficients(params);
    // a s^2 + b s + d = 0
    const Complex a = c.phi0;
    const Complex b = -(c.F_v - k * k * c.lambda_v);
    const Complex d = k * k * c.phi0 * c.P + Complex(0.0, k * c.phi0 * c.F_phi);
    const Complex disc = std::sqrt(b * b - 4.0 * a * d);
    std::vector<Complex> s = {(-b + disc) / (2.0 * a), (-b - disc) / (2.0 * a)};
    std::sort(s.begin(), s.end(), [](Complex x, Complex y) { return x.real() > y.real(); });
    return s;
}

std::optional<double> isothermal_critical_wavenumber_closed_form(const TfmParams& params) {
    const IsoCoefficients c = iso_coefficients(params);
    if (!(c.P > 0.0)) return std::nullopt;
    const double k2 = (c.phi0 * c.F_phi / std::sqrt(c.P) + c.F_v) / c.lambda_v;
    if (!(k2 > 0.0)) return std::nullopt;
    return std::sqrt(k2);
}

// ---- maps ------------------------------------------------------------------------------------

namespace {
HopfMapPoint map_point(const TfmParams& p, double x, const std::string& g0, double k_min,
                       double k_max, int points) {
    HopfMapPoint pt;
    pt.x = x;
    pt.g0 = g0;
    try {
        const StabilityResult r = analyse_stability(p, k_min, k_max, points);
        pt.k_critical = r.k_critical;
        pt.lambda_critical = r.lambda_critical;
        pt.phase_speed = r.phase_speed_critical;
        pt.stable_all_k = r.stable_all_k;
        pt.message = r.message;
    } catch (const closures::DomainError& e) {
        pt.message = std::string("outside the closures' domain: ") + e.what();
    }
    return pt;
}
}  // namespace

std::vector<HopfMapPoint> hopf_map_phi_avg(const TfmParams& base, const std::vector<double>& phi,
                                           const std::vector<std::string>& g0_models, double k_min,
                                           double k_max, int points) {
    std::vector<HopfMapPoint> out;
    for (const auto& name : g0_models) {
        const closures::G0Model& model = closures::g0_model(name);
        for (double x : phi) {
            TfmParams p = base;
            p.ktgm.g0 = model.kind;
            p.ktgm.phi_max = model.phi_max_default;
            p.fric.phi_max = model.phi_max_default;
            p.phi_avg = x;
            out.push_back(map_point(p, x, name, k_min, k_max, points));
        }
    }
    return out;
}

std::vector<HopfMapPoint> hopf_map_temperature(const TfmParams& base, const std::vector<double>& T,
                                               double k_min, double k_max, int points) {
    std::vector<HopfMapPoint> out;
    std::string name;
    for (const auto& m : closures::g0_models()) {
        if (m.kind == base.ktgm.g0) name = m.name;
    }
    for (double x : T) {
        TfmParams p = base;
        p.model = TfmModel::Isothermal;
        p.T_iso = x;
        out.push_back(map_point(p, x, name, k_min, k_max, points));
    }
    return out;
}

}  // namespace bedwave::continuum
