#include "continuum/discretisation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Core>
#include <unsupported/Eigen/AutoDiff>

#include "core/errors.hpp"

namespace bedwave::continuum {

namespace {

// van Albada slope of a cell from its backward and forward differences: ab(a+b)/(a^2+b^2)
// where the differences agree in sign, 0 at an extremum (TVD; see discretisation.hpp).
inline double van_albada(double a, double b) {
    const double ab = a * b;
    if (ab <= 0.0) return 0.0;
    return ab * (a + b) / (a * a + b * b);
}

constexpr int kStencilCells = 2 * FiniteVolume1D::kGhost + 1;  // 5

}  // namespace

FiniteVolume1D::FiniteVolume1D(const TfmParams& params, int cells)
    : p_(params), n_(cells), nvar_(params.nvar()), dz_(params.length / cells) {
    if (cells < 2 * kStencilCells) {
        throw InputError("tfm.cells", std::to_string(cells),
                         ">= " + std::to_string(2 * kStencilCells));
    }
}

CellState FiniteVolume1D::cell(const double* u, int i) const {
    const double* c = u + static_cast<std::ptrdiff_t>(i) * nvar_;
    CellState s;
    s.phi = c[0];
    s.v = c[1] / c[0];
    s.T = nvar_ == 3 ? c[2] / c[0] : p_.T_iso;
    return s;
}

void FiniteVolume1D::set_cell(double* u, int i, const CellState& s) const {
    double* c = u + static_cast<std::ptrdiff_t>(i) * nvar_;
    c[0] = s.phi;
    c[1] = s.phi * s.v;
    if (nvar_ == 3) c[2] = s.phi * s.T;
}

std::vector<double> FiniteVolume1D::pack(const std::vector<double>& phi,
                                         const std::vector<double>& v,
                                         const std::vector<double>& T) const {
    if (static_cast<int>(phi.size()) != n_ || static_cast<int>(v.size()) != n_ ||
        (nvar_ == 3 && static_cast<int>(T.size()) != n_)) {
        throw std::invalid_argument("FiniteVolume1D::pack: profile sizes do not match cells");
    }
    std::vector<double> u(static_cast<std::size_t>(size()));
    for (int i = 0; i < n_; ++i) {
        const std::size_t k = static_cast<std::size_t>(i);
        set_cell(u.data(), i, {phi[k], v[k], nvar_ == 3 ? T[k] : p_.T_iso});
    }
    return u;
}

void FiniteVolume1D::rhs(const double* u, double j, double c, double* dudt) const {
    const int m = n_ + 2 * kGhost;
    std::vector<double> g(static_cast<std::size_t>(m * nvar_));
    for (int k = 0; k < m; ++k) {
        const int i = ((k - kGhost) % n_ + n_) % n_;
        std::copy_n(u + i * nvar_, nvar_, g.data() + k * nvar_);
    }
    rhs_window(g.data(), n_, j, c, dudt, 0);
}

void FiniteVolume1D::rhs_window(const double* ug, int n_local, double j, double c, double* dudt,
                                int first_cell) const {
    const int m = n_local + 2 * kGhost;
    const bool ktgm = nvar_ == 3;
    const auto sz = static_cast<std::size_t>(m);
    // Primitive values and cell closures on the ghosted window.
    std::vector<double> phi(sz), v(sz), T(sz), cs(sz), lam(sz), kap(sz);
    for (int k = 0; k < m; ++k) {
        const double* uc = ug + k * nvar_;
        phi[k] = uc[0];
        check_state(p_, phi[k], ktgm ? uc[2] / uc[0] : p_.T_iso, first_cell + k - kGhost);
        v[k] = uc[1] / uc[0];
        T[k] = ktgm ? uc[2] / uc[0] : p_.T_iso;
        cs[k] = std::sqrt(sound_speed_squared(p_, phi[k], T[k]));
        lam[k] = longitudinal_viscosity(p_, phi[k], T[k]);
        if (ktgm) kap[k] = conductivity(p_, phi[k], T[k]);
    }
    // Limited slopes of the primitives for cells 1 .. m-2.
    std::vector<double> s_phi(sz, 0.0), s_v(sz, 0.0), s_T(sz, 0.0);
    for (int k = 1; k < m - 1; ++k) {
        s_phi[k] = van_albada(phi[k] - phi[k - 1], phi[k + 1] - phi[k]);
        s_v[k] = van_albada(v[k] - v[k - 1], v[k + 1] - v[k]);
        if (ktgm) s_T[k] = van_albada(T[k] - T[k - 1], T[k + 1] - T[k]);
    }
    // Face f = between ghosted cells f and f+1, for f = kGhost-1 .. kGhost+n_local-1.
    // Fluxes stored at index f. F = (v - c) U + (0, p, 0) - (0, tau, q) with the diffusive
    // fluxes tau = lambda d_z v and q = kappa d_z T.
    std::vector<double> F0(sz), F1(sz), F2(sz), tau_g(sz);  // tau_g: lambda (d_z v)^2 at face
    const double inv_dz = 1.0 / dz_;
    for (int f = kGhost - 1; f < kGhost + n_local; ++f) {
        const double phL = phi[f] + 0.5 * s_phi[f], phR = phi[f + 1] - 0.5 * s_phi[f + 1];
        const double vL = v[f] + 0.5 * s_v[f], vR = v[f + 1] - 0.5 * s_v[f + 1];
        const double TL = ktgm ? T[f] + 0.5 * s_T[f] : p_.T_iso;
        const double TR = ktgm ? T[f + 1] - 0.5 * s_T[f + 1] : p_.T_iso;
        const double dv = (v[f + 1] - v[f]) * inv_dz;
        // With a closure correction (model.hpp) p_s depends on the face rate dv; without it
        // solid_pressure(p, phi, T, dv) is solid_pressure(p, phi, T).
        const double pL = solid_pressure(p_, phL, TL, dv), pR = solid_pressure(p_, phR, TR, dv);
        const double wL = vL - c, wR = vR - c;
        double a = std::max(std::abs(wL), std::abs(wR)) + std::max(cs[f], cs[f + 1]);
        if (p_.correction) {
            // c_s^2 ~ p_s: a corrected pressure changes the sound speed by sqrt(F_p).
            const auto& cc = *p_.correction;
            const double Fp = std::max(correction_factor(cc, cc.pressure, dv, TL),
                                       correction_factor(cc, cc.pressure, dv, TR));
            a = std::max(std::abs(wL), std::abs(wR)) +
                std::max(cs[f], cs[f + 1]) * std::sqrt(std::max(Fp, 1.0));
        }
        const double mL = phL * vL, mR = phR * vR;
        F0[f] = 0.5 * (phL * wL + phR * wR) - 0.5 * a * (phR - phL);
        F1[f] = 0.5 * (mL * wL + pL + mR * wR + pR) - 0.5 * a * (mR - mL);
        const double lam_f = p_.correction
                                 ? 0.5 * (longitudinal_viscosity(p_, phi[f], T[f], dv) +
                                          longitudinal_viscosity(p_, phi[f + 1], T[f + 1], dv))
                                 : 0.5 * (lam[f] + lam[f + 1]);
        F1[f] -= lam_f * dv;
        tau_g[f] = lam_f * dv * dv;
        if (ktgm) {
            const double EL = phL * TL, ER = phR * TR;
            F2[f] = 0.5 * (EL * wL + ER * wR) - 0.5 * a * (ER - EL);
            // The energy equation is divided by 3/2 (E = phi T is the unknown), so the
            // conductive flux enters as (2/3) kappa d_z T.
            F2[f] -= (2.0 / 3.0) * 0.5 * (kap[f] + kap[f + 1]) * (T[f + 1] - T[f]) * inv_dz;
        }
    }
    for (int i = 0; i < n_local; ++i) {
        const int k = i + kGhost;
        double* r = dudt + i * nvar_;
        r[0] = -(F0[k] - F0[k - 1]) * inv_dz;
        r[1] = -(F1[k] - F1[k - 1]) * inv_dz + momentum_source(p_, phi[k], v[k], j);
        if (ktgm) {
            // Work of the kinetic-collisional pressure only: frictional stresses dissipate
            // into heat, not into fluctuation energy (as in MFIX and OpenFOAM).
            const double dvdz = 0.5 * (v[k + 1] - v[k - 1]) * inv_dz;
            const double p_kin = kinetic_pressure(p_, phi[k], T[k], dvdz);
            const double heating = 0.5 * (tau_g[k] + tau_g[k - 1]);
            const double conv_cond = -(F2[k] - F2[k - 1]) * inv_dz;  // advection + conduction
            r[2] = conv_cond + (2.0 / 3.0) * (-p_kin * dvdz + heating +
                                              energy_source(p_, phi[k], v[k], T[k], j));
        }
    }
}

void FiniteVolume1D::constraint_sums(const double* u, int n_local, double* sum_q,
                                     double* sum_qv) const {
    double sq = 0.0, sqv = 0.0;
    for (int i = 0; i < n_local; ++i) {
        const double ph = u[i * nvar_];
        const double vi = u[i * nvar_ + 1] / ph;
        const double q = interphase_q(p_, ph);
        sq += q;
        sqv += q * vi;
    }
    *sum_q = sq * dz_;
    *sum_qv = sqv * dz_;
}

double FiniteVolume1D::constraint(const double* u, double j) const {
    double sq = 0.0, sqv = 0.0;
    constraint_sums(u, n_, &sq, &sqv);
    return j * sq - sqv - p_.gravity * p_.phi_avg * p_.length;
}

double FiniteVolume1D::solve_j(const double* u) const {
    double sq = 0.0, sqv = 0.0;
    constraint_sums(u, n_, &sq, &sqv);
    return (p_.gravity * p_.phi_avg * p_.length + sqv) / sq;
}

double FiniteVolume1D::constraint_dj(const double* u) const {
    double sq = 0.0, sqv = 0.0;
    constraint_sums(u, n_, &sq, &sqv);
    return sq;
}

void FiniteVolume1D::constraint_gradient(const double* u, double j, double* dg) const {
    using AD = Eigen::AutoDiffScalar<Eigen::Vector2d>;
    for (int i = 0; i < n_; ++i) {
        const AD ph(u[i * nvar_], 2, 0);
        const AD mo(u[i * nvar_ + 1], 2, 1);
        const AD gi = interphase_q(p_, ph) * (j - mo / ph) * dz_;
        dg[i * nvar_] = gi.derivatives()[0];
        dg[i * nvar_ + 1] = gi.derivatives()[1];
        if (nvar_ == 3) dg[i * nvar_ + 2] = 0.0;
    }
}

void FiniteVolume1D::rhs_dj(const double* u, double j, double* col) const {
    using AD = Eigen::AutoDiffScalar<Eigen::Matrix<double, 1, 1>>;
    for (int i = 0; i < n_; ++i) {
        const CellState s = cell(u, i);
        col[i * nvar_] = 0.0;
        col[i * nvar_ + 1] = interphase_q(p_, s.phi);  // d/dj of q (j - v)
        if (nvar_ == 3) {
            const AD aj(j, 1, 0);
            const AD src = energy_source(p_, AD(s.phi), AD(s.v), AD(s.T), aj);
            col[i * nvar_ + 2] = (2.0 / 3.0) * src.derivatives()[0];
        }
    }
}

std::vector<std::pair<int, int>> FiniteVolume1D::jacobian_pattern() const {
    std::vector<std::pair<int, int>> nz;
    nz.reserve(static_cast<std::size_t>(size() * kStencilCells * nvar_));
    std::vector<int> rows;
    for (int kc = 0; kc < n_; ++kc) {
        rows.clear();
        for (int d = -kGhost; d <= kGhost; ++d) rows.push_back(((kc + d) % n_ + n_) % n_);
        std::sort(rows.begin(), rows.end());
        for (int a = 0; a < nvar_; ++a) {
            for (int rc : rows) {
                for (int b = 0; b < nvar_; ++b) nz.emplace_back(rc * nvar_ + b, kc * nvar_ + a);
            }
        }
    }
    return nz;
}

std::vector<int> FiniteVolume1D::jacobian_colouring(int* ncolours) const {
    // Two columns may share a colour when their row sets are disjoint: cells at periodic
    // distance > 2 kGhost. Greedy over the ring; N % 5 == 0 gives exactly 5 cell colours.
    std::vector<int> cell_colour(static_cast<std::size_t>(n_), -1);
    int nc = 0;
    for (int i = 0; i < n_; ++i) {
        std::vector<bool> used(static_cast<std::size_t>(2 * kStencilCells + 1), false);
        for (int d = -2 * kGhost; d <= 2 * kGhost; ++d) {
            if (d == 0) continue;
            const int nb = ((i + d) % n_ + n_) % n_;
            const int col = cell_colour[static_cast<std::size_t>(nb)];
            if (col >= 0) used[static_cast<std::size_t>(col)] = true;
        }
        int col = 0;
        while (used[static_cast<std::size_t>(col)]) ++col;
        cell_colour[static_cast<std::size_t>(i)] = col;
        nc = std::max(nc, col + 1);
    }
    std::vector<int> colour(static_cast<std::size_t>(size()));
    for (int i = 0; i < n_; ++i) {
        for (int a = 0; a < nvar_; ++a) {
            colour[static_cast<std::size_t>(i * nvar_ + a)] =
                cell_colour[static_cast<std::size_t>(i)] * nvar_ + a;
        }
    }
    *ncolours = nc * nvar_;
    return colour;
}

std::vector<double> FiniteVolume1D::typical_magnitudes(const double* u) const {
    double phi = 0.0, v = 0.0, T = 0.0;
    for (int i = 0; i < n_; ++i) {
        const CellState c = cell(u, i);
        phi += c.phi / n_;
        v += std::abs(c.v) / n_;
        T += c.T / n_;
    }
    std::vector<double> typ = {phi, phi * std::max({v, uniform_flux(p_, p_.phi_avg), 1e-3})};
    if (nvar_ == 3) typ.push_back(phi * std::max(T, 1e-6));
    return typ;
}

double FiniteVolume1D::total_mass(const double* u) const {
    double s = 0.0;
    for (int i = 0; i < n_; ++i) s += u[i * nvar_];
    return s * dz_;
}

double FiniteVolume1D::total_momentum(const double* u) const {
    double s = 0.0;
    for (int i = 0; i < n_; ++i) s += u[i * nvar_ + 1];
    return s * dz_;
}

}  // namespace bedwave::continuum
