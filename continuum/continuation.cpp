#include "continuum/continuation.hpp"

#include <Eigen/SparseLU>

#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

#include "core/scene.hpp"

namespace bedwave::continuum {

ContinuationOptions ContinuationOptions::from_scene(const Scene& scene) {
    ContinuationOptions o;
    o.lambda_min = scene.continuation.lambda_min;
    o.lambda_max = scene.continuation.lambda_max;
    o.max_points = scene.continuation.max_points;
    o.step = scene.continuation.step;
    o.k_min = scene.stability.k_min;
    o.k_max = scene.stability.k_max;
    o.k_points = scene.stability.points;
    return o;
}

namespace {

using Vec = Eigen::VectorXd;

// Diagonal of D^2 for y = [u, j, c, L]: W^2/N on u, 1 on j, c and L (header comment).
Vec metric(int n, int cells, double W) {
    Vec d2 = Vec::Ones(n + 3);
    d2.head(n).setConstant(W * W / cells);
    return d2;
}

double dnorm(const Vec& v, const Vec& d2) {
    return std::sqrt(v.dot(d2.cwiseProduct(v)));
}

// Unit tangent at y: null vector of [dF/du,j,c | dF/dL], oriented along t_prev.
bool tangent(const WaveSystem& sys, const Vec& y, const Vec& t_prev, const Vec& d2, double fd_step,
             Vec& t) {
    const int n = sys.state_size();
    const double L = y[n + 2];
    Eigen::VectorXd F, dFdL;
    try {
        sys.residual(y.data(), L, F);
        const Eigen::SparseMatrix<double> J = sys.jacobian(y.data(), L, F, &dFdL, fd_step);
        Eigen::SparseMatrix<double> B = bordered_jacobian(J, dFdL, d2.cwiseProduct(t_prev));
        B.makeCompressed();
        Eigen::SparseLU<Eigen::SparseMatrix<double>, Eigen::COLAMDOrdering<int>> lu(B);
        if (lu.info() != Eigen::Success) return false;
        Vec rhs = Vec::Zero(n + 3);
        rhs[n + 2] = 1.0;
        t = lu.solve(rhs);
    } catch (const closures::DomainError&) {
        return false;
    }
    if (!t.allFinite()) return false;
    t /= dnorm(t, d2);
    return true;
}

TravellingWave wave_from(const WaveSystem& sys, const Vec& y, const NewtonReport& rep) {
    const int n = sys.state_size();
    TravellingWave w;
    w.params = sys.params();
    w.params.length = y[n + 2];
    w.cells = sys.cells();
    w.u.assign(y.data(), y.data() + n);
    w.j = y[n];
    w.c = y[n + 1];
    w.converged = rep.converged;
    w.newton_iterations = rep.iterations;
    w.residual = rep.residual;
    w.message = rep.message;
    w.update_diagnostics();
    return w;
}

// Predictor-corrector march from y along t with first step ds (shared by both starts).
void march(WaveSystem& sys, Vec y, Vec t, double ds, bool reset_step_after_first,
           const ContinuationOptions& opt, Branch& br) {
    const int n = sys.state_size();
    const Vec d2 = metric(n, sys.cells(), opt.amplitude_weight);
    TravellingWaveOptions nopt = opt.newton;
    nopt.max_iterations = opt.corrector_iterations;
    const double ds_min = opt.step * opt.step_min_factor;
    const double ds_max = opt.step * opt.step_max_factor;
    if (!opt.compute_stability) {
        br.stability_note = "wave stability not computed (compute_stability = false)";
    } else if (n > opt.stability_max_unknowns) {
        br.stability_note =
            "wave stability not computed: " + std::to_string(n) +
            " unknowns > stability_max_unknowns = " + std::to_string(opt.stability_max_unknowns) +
            " (dense O(n^3))";
    } else {
        br.stability_note = "stability in the wave's own periodic box (box-fitting modes only)";
    }
    double s = 0.0;
    std::vector<double> phi_ref(static_cast<size_t>(sys.cells()));
    bool first = true;
    while (static_cast<int>(br.points.size()) < opt.max_points) {
        const Vec y_pred = y + ds * t;
        for (int i = 0; i < sys.cells(); ++i) {
            phi_ref[static_cast<size_t>(i)] = y_pred[i * sys.nvar()];
        }
        sys.set_phase_reference(phi_ref);
        ExtraRow extra{d2.cwiseProduct(t), y_pred};
        Vec y_new = y_pred;
        const NewtonReport rep = newton_solve(sys, y_new, 0.0, &extra, nopt);
        if (!rep.converged) {
            ++br.corrector_failures;
            ds *= 0.5;
            if (ds < ds_min) {
                br.stop_reason = "step below " + std::to_string(ds_min) +
                                 " after corrector failures (last: " + rep.message + ")";
                return;
            }
            continue;
        }
        const double L = y_new[n + 2];
        if (L < opt.lambda_min || L > opt.lambda_max) {
            std::ostringstream m;
            m << "left [lambda_min, lambda_max] = [" << opt.lambda_min << ", " << opt.lambda_max
              << "] at lambda = " << L;
            br.stop_reason = m.str();
            return;
        }
        TravellingWave w = wave_from(sys, y_new, rep);
        if (w.amplitude < 1e-6) {
            br.stop_reason = "branch returned to the uniform state";
            return;
        }
        s += dnorm(y_new - y, d2);
        BranchPoint pt;
        pt.lambda = L;
        pt.amplitude = w.amplitude;
        pt.speed = w.c;
        pt.phi_plateau = w.phi_plateau;
        pt.phi_min = w.phi_min;
        pt.j = w.j;
        pt.arclength = s;
        pt.step = ds;
        pt.newton_iterations = rep.iterations;
        pt.residual = rep.residual;
        if (opt.compute_stability && n <= opt.stability_max_unknowns) {
            try {
                const WaveSpectrum sp = wave_spectrum(w);
                pt.stable = sp.stable;
                pt.growth = sp.max_growth;
                pt.growth_uncertainty = sp.uncertainty;
            } catch (const closures::DomainError&) {
                // A probe crossed phi_max (plateau at packing): leave the point undecided.
                pt.growth = std::numeric_limits<double>::quiet_NaN();
            }
        }
        br.points.push_back(pt);
        if (opt.keep_profiles) br.waves.push_back(std::move(w));

        Vec t_new;
        if (!tangent(sys, y_new, t, d2, nopt.fd_step, t_new)) {
            t_new = (y_new - y) / dnorm(y_new - y, d2);  // secant fallback
        }
        y = y_new;
        t = t_new;
        if (first && reset_step_after_first) {
            ds = opt.step;
        } else if (rep.iterations <= 3) {
            ds = std::min(ds * 1.5, ds_max);
        } else if (rep.iterations >= 8) {
            ds *= 0.7;
        }
        first = false;
    }
    br.stop_reason = "max_points reached";
}

}  // namespace

Branch continue_from_hopf(const TfmParams& params, int cells, const ContinuationOptions& opt) {
    const auto t0 = std::chrono::steady_clock::now();
    Branch br;
    const StabilityResult st = analyse_stability(params, opt.k_min, opt.k_max, opt.k_points);
    br.stability_message = st.message;
    if (!st.k_critical) {
        br.stop_reason = "no Hopf point: " + st.message;
        return br;
    }
    br.k_critical = st.k_critical;
    br.lambda_critical = st.lambda_critical;
    br.linear_phase_speed = st.phase_speed_critical;
    if (*st.lambda_critical < opt.lambda_min || *st.lambda_critical > opt.lambda_max) {
        // The branch starts at the Hopf point: outside the range there is nothing to march.
        std::ostringstream m;
        m << "Hopf point lambda_c = " << *st.lambda_critical << " is outside [lambda_min, "
          << "lambda_max] = [" << opt.lambda_min << ", " << opt.lambda_max
          << "]: widen continuation.lambda_min / lambda_max to follow the branch";
        br.stop_reason = m.str();
        return br;
    }

    TfmParams p = params;
    p.length = *st.lambda_critical;
    WaveSystem sys(p, cells);
    const int n = sys.state_size();
    const LinearStability ls(p);
    const Eigen::VectorXcd wc = ls.to_conserved(st.eigenvector_critical);
    // Hopf point: uniform state, linear speed, critical wavelength.
    const TravellingWave u0 = linear_wave_guess(p, cells, wc, 0.0, st.phase_speed_critical);
    Vec y(n + 3);
    for (int i = 0; i < n; ++i) y[i] = u0.u[static_cast<size_t>(i)];
    y[n] = u0.j;
    y[n + 1] = st.phase_speed_critical;
    y[n + 2] = p.length;
    // Branch direction at the Hopf point: the mode Re(w e^{ikz}) in u, nothing else.
    const TravellingWave unit = linear_wave_guess(p, cells, wc, 1.0, st.phase_speed_critical);
    Vec t = Vec::Zero(n + 3);
    for (int i = 0; i < n; ++i)
        t[i] = unit.u[static_cast<size_t>(i)] - u0.u[static_cast<size_t>(i)];
    const Vec d2 = metric(n, cells, opt.amplitude_weight);
    const double tn = dnorm(t, d2);
    t /= tn;
    // ds of the first step so that the predictor's phi cosine amplitude is initial_amplitude.
    march(sys, y, t, opt.initial_amplitude * tn, true, opt, br);
    br.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return br;
}

Branch continue_from_wave(const TravellingWave& start, int direction,
                          const ContinuationOptions& opt) {
    const auto t0 = std::chrono::steady_clock::now();
    Branch br;
    WaveSystem sys(start.params, start.cells);
    const int n = sys.state_size();
    Vec y(n + 3);
    for (int i = 0; i < n; ++i) y[i] = start.u[static_cast<size_t>(i)];
    y[n] = start.j;
    y[n + 1] = start.c;
    y[n + 2] = start.params.length;
    // Converge the start (phase reference = itself) before taking its tangent.
    std::vector<double> phi_ref = start.phi();
    sys.set_phase_reference(phi_ref);
    {
        Vec yb = y.head(n + 2);
        const NewtonReport rep = newton_solve(sys, yb, start.params.length, nullptr, opt.newton);
        if (!rep.converged) {
            br.stop_reason = "start wave did not converge: " + rep.message;
            return br;
        }
        y.head(n + 2) = yb;
    }
    const Vec d2 = metric(n, start.cells, opt.amplitude_weight);
    Vec t_guess = Vec::Zero(n + 3);
    t_guess[n + 2] = direction >= 0 ? 1.0 : -1.0;
    Vec t;
    if (!tangent(sys, y, t_guess, d2, opt.newton.fd_step, t)) {
        br.stop_reason = "could not compute the branch tangent at the start wave";
        return br;
    }
    march(sys, y, t, opt.step, false, opt, br);
    br.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return br;
}

}  // namespace bedwave::continuum
