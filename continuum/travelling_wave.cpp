#include "continuum/travelling_wave.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/SparseLU>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>

#include "closures/scalar.hpp"
#include "continuum/uniform.hpp"
#include "core/wave_shape.hpp"

namespace bedwave::continuum {

// ---- TravellingWave ---------------------------------------------------------------------------

std::vector<double> TravellingWave::z() const {
    std::vector<double> out(static_cast<size_t>(cells));
    const double dz = params.length / cells;
    for (int i = 0; i < cells; ++i) out[static_cast<size_t>(i)] = (i + 0.5) * dz;
    return out;
}

std::vector<double> TravellingWave::phi() const {
    const int nv = params.nvar();
    std::vector<double> out(static_cast<size_t>(cells));
    for (int i = 0; i < cells; ++i) out[static_cast<size_t>(i)] = u[static_cast<size_t>(i * nv)];
    return out;
}

std::vector<double> TravellingWave::v() const {
    const int nv = params.nvar();
    std::vector<double> out(static_cast<size_t>(cells));
    for (int i = 0; i < cells; ++i) {
        out[static_cast<size_t>(i)] =
            u[static_cast<size_t>(i * nv + 1)] / u[static_cast<size_t>(i * nv)];
    }
    return out;
}

std::vector<double> TravellingWave::T() const {
    const int nv = params.nvar();
    std::vector<double> out(static_cast<size_t>(cells), params.T_iso);
    if (nv == 3) {
        for (int i = 0; i < cells; ++i) {
            out[static_cast<size_t>(i)] =
                u[static_cast<size_t>(i * nv + 2)] / u[static_cast<size_t>(i * nv)];
        }
    }
    return out;
}

void TravellingWave::update_diagnostics() {
    const std::vector<double> p = phi();
    if (p.empty()) return;
    phi_max = *std::max_element(p.begin(), p.end());
    phi_min = *std::min_element(p.begin(), p.end());
    amplitude = phi_max - phi_min;
    phi_plateau = plateau_phi(p, phi_max);
}

// ---- WaveSystem -------------------------------------------------------------------------------

WaveSystem::WaveSystem(const TfmParams& params, int cells)
    : params_(params), cells_(cells), nvar_(params.nvar()) {
    const FiniteVolume1D& fv = grid(params.length);
    fd_.emplace(ColouredJacobian::ring(fv));
    phase_dir_.assign(static_cast<size_t>(cells), 0.0);
    phi_ref_.assign(static_cast<size_t>(cells), params.phi_avg);
}

const FiniteVolume1D& WaveSystem::grid(double L) const {
    if (!grid_ || grid_L_ != L) {
        TfmParams p = params_;
        p.length = L;
        grid_.emplace(p, cells_);
        grid_L_ = L;
    }
    return *grid_;
}

void WaveSystem::set_phase_reference(const std::vector<double>& phi_ref) {
    phi_ref_ = phi_ref;
    // Periodic central difference of the reference (a grid-independent scale is not needed:
    // the row is normalised to a unit vector, so its entries are O(1/sqrt(N))).
    double norm2 = 0.0;
    for (int i = 0; i < cells_; ++i) {
        const int ip = (i + 1) % cells_, im = (i + cells_ - 1) % cells_;
        const double d =
            0.5 * (phi_ref[static_cast<size_t>(ip)] - phi_ref[static_cast<size_t>(im)]);
        phase_dir_[static_cast<size_t>(i)] = d;
        norm2 += d * d;
    }
    const double norm = std::sqrt(norm2);
    if (norm > 0.0) {
        for (double& d : phase_dir_) d /= norm;
    }
}

void WaveSystem::residual(const double* y, double L, Eigen::VectorXd& F) const {
    const int n = state_size();
    const FiniteVolume1D& fv = grid(L);
    F.resize(n + 2);
    const double j = y[n], c = y[n + 1];
    fv.rhs(y, j, c, F.data());
    double mass = 0.0, mom = 0.0, phase = 0.0;
    for (int i = 0; i < cells_; ++i) {
        mass += y[i * nvar_];
        mom += y[i * nvar_ + 1];
        phase +=
            phase_dir_[static_cast<size_t>(i)] * (y[i * nvar_] - phi_ref_[static_cast<size_t>(i)]);
    }
    F[0] = mass / cells_ - params_.phi_avg;  // replaces the (redundant) phi row of cell 0
    F[1] = mom / cells_;                     // replaces the momentum row of cell 0
    F[n] = fv.constraint(y, j) / L;
    F[n + 1] = phase;
}

double WaveSystem::full_residual(const double* y, double L) const {
    const int n = state_size();
    const FiniteVolume1D& fv = grid(L);
    std::vector<double> r(static_cast<size_t>(n));
    fv.rhs(y, y[n], y[n + 1], r.data());
    double m = 0.0;
    for (double x : r) m = std::max(m, std::abs(x));
    Eigen::VectorXd F;
    residual(y, L, F);
    m = std::max({m, std::abs(F[0]), std::abs(F[1]), std::abs(F[n]), std::abs(F[n + 1])});
    return m;
}

Eigen::SparseMatrix<double> WaveSystem::jacobian(const double* y, double L,
                                                 const Eigen::VectorXd& F, Eigen::VectorXd* dF_dL,
                                                 double fd_step) const {
    const int n = state_size();
    const FiniteVolume1D& fv = grid(L);
    const double j = y[n], c = y[n + 1];
    std::vector<double> r0(static_cast<size_t>(n)), rp(static_cast<size_t>(n));
    fv.rhs(y, j, c, r0.data());

    std::vector<Eigen::Triplet<double>> t;
    t.reserve(fd_->nonzeros() + static_cast<size_t>(6 * n + 8));

    // Coloured forward differences of rhs over u (the mass and momentum rows 0 and 1 are
    // replaced below).
    const auto eval = [&](const double* u, double* r) { fv.rhs(u, j, c, r); };
    fd_->forward(y, r0.data(), eval, RelativeStep{fd_step, 1e-2}, [&](int row, int col, double v) {
        if (row >= 2) t.emplace_back(row, col, v);
    });
    // j column (analytic, from the model) and the constraint row.
    std::vector<double> col(static_cast<size_t>(n));
    fv.rhs_dj(y, j, col.data());
    for (int i = 2; i < n; ++i) t.emplace_back(i, n, col[static_cast<size_t>(i)]);
    fv.constraint_gradient(y, j, col.data());
    for (int i = 0; i < n; ++i) {
        if (col[static_cast<size_t>(i)] != 0.0)
            t.emplace_back(n, i, col[static_cast<size_t>(i)] / L);
    }
    t.emplace_back(n, n, fv.constraint_dj(y) / L);
    // c column: forward difference (the Rusanov speed depends on |v - c|, so not linear in c).
    const double hc = fd_step * (std::abs(c) + 1.0);
    fv.rhs(y, j, c + hc, rp.data());
    for (int i = 2; i < n; ++i) {
        t.emplace_back(i, n + 1, (rp[static_cast<size_t>(i)] - r0[static_cast<size_t>(i)]) / hc);
    }
    // Mass, momentum and phase rows.
    for (int i = 0; i < cells_; ++i) {
        t.emplace_back(0, i * nvar_, 1.0 / cells_);
        t.emplace_back(1, i * nvar_ + 1, 1.0 / cells_);
        if (phase_dir_[static_cast<size_t>(i)] != 0.0) {
            t.emplace_back(n + 1, i * nvar_, phase_dir_[static_cast<size_t>(i)]);
        }
    }
    Eigen::SparseMatrix<double> J(n + 2, n + 2);
    J.setFromTriplets(t.begin(), t.end());  // duplicates (none expected) would be summed

    if (dF_dL) {
        const double hL = fd_step * L;
        Eigen::VectorXd Fp;
        residual(y, L + hL, Fp);
        *dF_dL = (Fp - F) / hL;
        grid(L);  // restore the cache
    }
    return J;
}

// ---- Newton (continuum/newton.cpp) on the wave system ------------------------------------------

namespace {

// F for the (possibly extended) system; false if the state is outside the closures' domain.
bool evaluate(const WaveSystem& sys, const Eigen::VectorXd& y, double L_fixed,
              const ExtraRow* extra, Eigen::VectorXd& F, std::string* why = nullptr) {
    const int n = sys.state_size();
    const double L = extra ? y[n + 2] : L_fixed;
    if (!(L > 0.0)) return false;
    Eigen::VectorXd Fb;
    try {
        sys.residual(y.data(), L, Fb);
    } catch (const closures::DomainError& e) {
        if (why) *why = e.what();
        return false;
    }
    if (!Fb.allFinite()) {
        if (why) *why = "non-finite residual";
        return false;
    }
    if (extra) {
        F.resize(n + 3);
        F.head(n + 2) = Fb;
        F[n + 2] = extra->a.dot(y - extra->y0);
    } else {
        F = Fb;
    }
    return true;
}

}  // namespace

Eigen::SparseMatrix<double> bordered_jacobian(const Eigen::SparseMatrix<double>& J,
                                              const Eigen::VectorXd& dFdL,
                                              const Eigen::VectorXd& row) {
    const int n = static_cast<int>(J.rows()) - 2;
    std::vector<Eigen::Triplet<double>> t;
    t.reserve(static_cast<size_t>(J.nonZeros() + 2 * n + 8));
    for (int k = 0; k < J.outerSize(); ++k) {
        for (Eigen::SparseMatrix<double>::InnerIterator e(J, k); e; ++e) {
            t.emplace_back(static_cast<int>(e.row()), static_cast<int>(e.col()), e.value());
        }
    }
    for (int i = 0; i < n + 2; ++i) {
        if (dFdL[i] != 0.0) t.emplace_back(i, n + 2, dFdL[i]);
    }
    for (int i = 0; i < n + 3; ++i) {
        if (row[i] != 0.0) t.emplace_back(n + 2, i, row[i]);
    }
    Eigen::SparseMatrix<double> B(n + 3, n + 3);
    B.setFromTriplets(t.begin(), t.end());
    return B;
}

NewtonReport newton_solve(const WaveSystem& sys, Eigen::VectorXd& y, double L_fixed,
                          const ExtraRow* extra, const TravellingWaveOptions& opt) {
    const int n = sys.state_size();
    NewtonProblem pb;
    pb.residual = [&](const Eigen::VectorXd& yy, Eigen::VectorXd& F, std::string* why) {
        return evaluate(sys, yy, L_fixed, extra, F, why);
    };
    pb.jacobian = [&](const Eigen::VectorXd& yy, const Eigen::VectorXd& F) {
        const double L = extra ? yy[n + 2] : L_fixed;
        Eigen::VectorXd dFdL;
        Eigen::SparseMatrix<double> J =
            sys.jacobian(yy.data(), L, F.head(n + 2), extra ? &dFdL : nullptr, opt.fd_step);
        // With a free L, border the matrix with the L column and the extra row.
        if (extra) J = bordered_jacobian(J, dFdL, extra->a);
        return J;
    };
    pb.convergence_norm = [&](const Eigen::VectorXd& yy) {
        const double L = extra ? yy[n + 2] : L_fixed;
        double r = sys.full_residual(yy.data(), L);
        if (extra) r = std::max(r, std::abs(extra->a.dot(yy - extra->y0)));
        return r;
    };
    pb.singular_hint = "converging to the uniform state? wave speed undetermined";
    return newton(pb, y, NewtonOptions{opt.max_iterations, opt.tolerance, opt.max_backtracks});
}

TravellingWave solve_travelling_wave(const TfmParams& params, int cells,
                                     const std::vector<double>& u_guess, double j_guess,
                                     double c_guess, const TravellingWaveOptions& opt) {
    const auto t0 = std::chrono::steady_clock::now();
    WaveSystem sys(params, cells);
    const int n = sys.state_size();
    TravellingWave w;
    w.params = params;
    w.cells = cells;
    if (static_cast<int>(u_guess.size()) != n) {
        w.message = "guess has " + std::to_string(u_guess.size()) + " entries, expected " +
                    std::to_string(n);
        return w;
    }
    std::vector<double> phi_ref(static_cast<size_t>(cells));
    for (int i = 0; i < cells; ++i) {
        phi_ref[static_cast<size_t>(i)] = u_guess[static_cast<size_t>(i * sys.nvar())];
    }
    sys.set_phase_reference(phi_ref);
    Eigen::VectorXd y(n + 2);
    for (int i = 0; i < n; ++i) y[i] = u_guess[static_cast<size_t>(i)];
    y[n] = j_guess;
    y[n + 1] = c_guess;
    const NewtonReport rep = newton_solve(sys, y, params.length, nullptr, opt);
    w.u.assign(y.data(), y.data() + n);
    w.j = y[n];
    w.c = y[n + 1];
    w.converged = rep.converged;
    w.newton_iterations = rep.iterations;
    w.residual = rep.residual;
    w.message = rep.message;
    w.update_diagnostics();
    if (w.converged && w.amplitude < 1e-8) {
        w.message = "converged to the uniform state (no wave at this wavelength)";
    }
    w.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return w;
}

TravellingWave wave_from_profiles(const TfmParams& params, const std::vector<double>& phi,
                                  const std::vector<double>& v, const std::vector<double>& T,
                                  double j, double c) {
    const int cells = static_cast<int>(phi.size());
    const FiniteVolume1D fv(params, cells);
    TravellingWave w;
    w.params = params;
    w.cells = cells;
    w.u = fv.pack(phi, v, params.isothermal() ? std::vector<double>{} : T);
    w.j = j;
    w.c = c;
    w.update_diagnostics();
    w.message = "from profiles";
    return w;
}

TravellingWave linear_wave_guess(const TfmParams& params, int cells, const Eigen::VectorXcd& w_cons,
                                 double amplitude, double phase_speed) {
    const UniformState u0 = uniform_state(params);
    const int nv = params.nvar();
    TravellingWave w;
    w.params = params;
    w.cells = cells;
    w.u.resize(static_cast<size_t>(cells * nv));
    const double k = 2.0 * closures::kPi / params.length;
    const double dz = params.length / cells;
    // Phase offset of a fraction of a cell: a cosine centred on a cell face makes mirror cells
    // exactly equal, and the Rusanov speed max(|v_L - c|, |v_R - c|) + max(c_s,i, c_s,i+1) is
    // then evaluated exactly at its kink, where the finite-difference Jacobian is not a
    // derivative in the Newton direction (observed: line search failure at iteration 0).
    const double z0 = 0.3819660112501051 * dz;  // golden-section fraction, no symmetry
    const double base[3] = {u0.phi, 0.0, u0.phi * u0.T};
    for (int i = 0; i < cells; ++i) {
        const std::complex<double> e =
            std::exp(std::complex<double>(0.0, k * ((i + 0.5) * dz - z0)));
        for (int a = 0; a < nv; ++a) {
            w.u[static_cast<size_t>(i * nv + a)] = base[a] + amplitude * (w_cons[a] * e).real();
        }
    }
    w.j = u0.j;
    w.c = phase_speed;
    w.update_diagnostics();
    w.message = "linear guess";
    return w;
}

WaveSpectrum wave_spectrum(const TravellingWave& wave, bool remove_translation, double tolerance) {
    const FiniteVolume1D fv(wave.params, wave.cells);
    const int n = fv.size();
    const int nv = fv.nvar();
    // Central differences: truncation ~ h^2 R''' and round-off ~ eps |R| / h, both ~ 1e-10
    // relative for h = 1e-6 (|u| + 0.01), so eigenvalues carry ~ 1e-10 |A| of error. Coloured:
    // the entries outside the stencil pattern are exact zeros.
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
    ColouredJacobian::ring(fv).central(
        wave.u.data(), [&](const double* u, double* r) { fv.rhs(u, wave.j, wave.c, r); },
        RelativeStep{1e-6, 1e-2}, [&](int row, int col, double v) { A(row, col) = v; });
    // Eliminate dj with the constraint (analytic gradient and dR/dj from FiniteVolume1D).
    std::vector<double> dg(static_cast<size_t>(n)), drdj(static_cast<size_t>(n));
    fv.constraint_gradient(wave.u.data(), wave.j, dg.data());
    fv.rhs_dj(wave.u.data(), wave.j, drdj.data());
    const double gj = fv.constraint_dj(wave.u.data());
    const Eigen::Map<const Eigen::VectorXd> dgv(dg.data(), n), drdjv(drdj.data(), n);
    A -= drdjv * dgv.transpose() / gj;
    // Orthonormal basis of {sum dphi = 0, sum dm = 0}: complement of the two unit vectors.
    Eigen::MatrixXd C = Eigen::MatrixXd::Zero(n, 2);
    for (int i = 0; i < wave.cells; ++i) {
        C(i * nv, 0) = 1.0;
        C(i * nv + 1, 1) = 1.0;
    }
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(C);
    const Eigen::MatrixXd Qfull = qr.householderQ();
    const Eigen::MatrixXd Q = Qfull.rightCols(n - 2);
    const Eigen::MatrixXd B = Q.transpose() * A * Q;
    Eigen::EigenSolver<Eigen::MatrixXd> es(B, false);
    std::vector<std::complex<double>> s(es.eigenvalues().data(),
                                        es.eigenvalues().data() + es.eigenvalues().size());
    WaveSpectrum out;
    if (remove_translation && !s.empty()) {
        auto it = std::min_element(
            s.begin(), s.end(), [](const std::complex<double>& a, const std::complex<double>& b) {
                return std::abs(a) < std::abs(b);
            });
        out.translation_eigenvalue = *it;
        s.erase(it);
    }
    std::sort(s.begin(), s.end(), [](const std::complex<double>& a, const std::complex<double>& b) {
        return a.real() > b.real();
    });
    out.eigenvalues = std::move(s);
    out.max_growth = out.eigenvalues.empty() ? 0.0 : out.eigenvalues.front().real();
    out.uncertainty = std::max(tolerance, std::abs(out.translation_eigenvalue));
    if (out.max_growth < -out.uncertainty) out.stable = true;
    if (out.max_growth > out.uncertainty) out.stable = false;
    return out;
}

}  // namespace bedwave::continuum
