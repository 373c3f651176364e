// The coloured finite-difference Jacobian of the travelling-wave system (WaveSystem) equals a
// column-by-column finite difference of its residual, for both models, including the dense j,
// c and L columns and the replaced mass/momentum rows and the phase row. This checks the
// colouring (structurally orthogonal groups) and the assembly, not the physics.
#include <gtest/gtest.h>

#include <cmath>

#include "continuum/stability.hpp"
#include "continuum/travelling_wave.hpp"

using namespace bedwave;
using namespace bedwave::continuum;

namespace {
void check_jacobian(const TfmParams& base) {
    const StabilityResult st = analyse_stability(base, 0.01, 3.0, 40);
    ASSERT_TRUE(st.k_critical.has_value()) << st.message;
    TfmParams p = base;
    p.length = *st.lambda_critical * 1.1;
    const int cells = 40;  // not a multiple of 5: exercises the extra colours
    const LinearStability ls(p);
    // A non-symmetric state: the linear mode plus its second harmonic (no mirror symmetry, so
    // no cell pair sits exactly at a kink of the Rusanov speed).
    TravellingWave g = linear_wave_guess(p, cells, ls.to_conserved(st.eigenvector_critical), 0.04,
                                         st.phase_speed_critical);
    const int nv = p.nvar();
    for (int i = 0; i < cells; ++i) {
        g.u[static_cast<size_t>(i * nv)] +=
            0.01 * std::sin(4.0 * closures::kPi * (i + 0.3) / cells);
    }
    WaveSystem sys(p, cells);
    sys.set_phase_reference(g.phi());
    const int n = sys.state_size();
    Eigen::VectorXd y(n + 2);
    for (int i = 0; i < n; ++i) y[i] = g.u[static_cast<size_t>(i)];
    y[n] = g.j;
    y[n + 1] = g.c;
    Eigen::VectorXd F, dFdL;
    sys.residual(y.data(), p.length, F);
    const Eigen::SparseMatrix<double> J = sys.jacobian(y.data(), p.length, F, &dFdL, 1.5e-8);
    const Eigen::MatrixXd Jd(J);
    // Reference: one column at a time, forward differences with the solver's own step. The
    // van Albada limiter and the Rusanov max() make R piecewise smooth, so central and forward
    // differences can differ by O(1 %) where a step straddles a kink (seen at a T extremum);
    // with the same one-sided step, a correct colouring gives the same numbers (rows touched
    // by one column of a group only), and the analytic j column and constraint row agree to
    // the O(h) truncation error.
    const double fd = 1.5e-8;
    double worst = 0.0, scale = 0.0;
    for (int col = 0; col < n + 3; ++col) {
        const bool is_L = col == n + 2;
        const double h =
            is_L ? fd * p.length
                 : (col == n + 1 ? fd * (std::abs(y[col]) + 1.0) : fd * (std::abs(y[col]) + 1e-2));
        Eigen::VectorXd Fp;
        if (is_L) {
            sys.residual(y.data(), p.length + h, Fp);
        } else {
            Eigen::VectorXd yp = y;
            yp[col] += h;
            sys.residual(yp.data(), p.length, Fp);
        }
        const Eigen::VectorXd ref = (Fp - F) / h;
        const Eigen::VectorXd got = is_L ? dFdL : Eigen::VectorXd(Jd.col(col));
        Eigen::Index r = 0;
        const double e = (ref - got).cwiseAbs().maxCoeff(&r);
        worst = std::max(worst, e);
        scale = std::max(scale, ref.cwiseAbs().maxCoeff());
        EXPECT_LT(e, 1e-6 * (1.0 + std::abs(ref[r]))) << "column " << col << " row " << r;
    }
    // Largest entries ~ lambda_v / dz^2; forward-difference round-off ~ 1e-16 |R| / h.
    EXPECT_LT(worst, 1e-5 * scale) << "worst " << worst << " scale " << scale;
}
}  // namespace

TEST(WaveJacobian, ColouredEqualsColumnwiseIsothermal) {
    TfmParams p;
    p.model = TfmModel::Isothermal;
    p.T_iso = 0.01;
    p.phi_avg = 0.44;
    p.ktgm.g0 = closures::G0Kind::CarnahanStarling;
    check_jacobian(p);
}

TEST(WaveJacobian, ColouredEqualsColumnwiseKtgm) {
    TfmParams p;
    p.model = TfmModel::Ktgm;
    p.phi_avg = 0.30;
    p.ktgm.g0 = closures::G0Kind::LunSavage;
    check_jacobian(p);
}
