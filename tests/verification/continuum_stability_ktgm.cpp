// ktgm linear stability: the AD pencil of continuum/stability.hpp against a finite-difference
// linearisation of the finite-volume right-hand side (FiniteVolume1D::rhs) about the uniform
// state. This ties the hand-assembled pencil to the PDE the integrators solve.
//
// The discrete symbol: for a resolved Fourier mode k = 2 pi n / L, perturb the conserved
// variable b by eps cos(k z_i) (j held at j0: j' = 0 for k != 0), take the central difference
// of rhs, and project the response on exp(i k z): the projection is column b of the nvar x nvar
// symbol S(k) of the semi-discrete operator (translation invariance). Its eigenvalues equal the
// continuum s(k) up to the discretisation error, which is O((k dz)^2) (second-order MUSCL with
// a smooth limiter, central diffusion). The van Albada slope is odd and 1-homogeneous, so the
// central difference in eps is exact to O(eps^2) even though the limiter is not differentiable
// at the uniform state.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

#include "continuum/discretisation.hpp"
#include "continuum/stability.hpp"

using namespace bedwave;
using namespace bedwave::continuum;

namespace {

TfmParams ktgm(double phi, double length) {
    TfmParams p;
    p.model = TfmModel::Ktgm;
    p.phi_avg = phi;
    p.stokes = 55.0;
    p.length = length;
    p.ktgm.restitution = 0.9;
    p.ktgm.g0 = closures::G0Kind::LunSavage;
    p.ktgm.phi_max = 0.63;
    return p;
}

Eigen::MatrixXcd discrete_symbol(const TfmParams& p, int cells, int n_mode) {
    const FiniteVolume1D fv(p, cells);
    const UniformState u0 = uniform_state(p);
    const int nv = fv.nvar();
    std::vector<double> base(static_cast<size_t>(fv.size()));
    for (int i = 0; i < cells; ++i) fv.set_cell(base.data(), i, {u0.phi, 0.0, u0.T});
    const double k = 2.0 * closures::kPi * n_mode / p.length;
    Eigen::MatrixXcd S(nv, nv);
    std::vector<double> up(base.size()), um(base.size()), rp(base.size()), rm(base.size());
    for (int b = 0; b < nv; ++b) {
        const double eps = 1e-7;  // conserved values are O(1e-2 .. 1); v0 = 0 so not relative
        up = base;
        um = base;
        for (int i = 0; i < cells; ++i) {
            const double d = eps * std::cos(k * fv.z(i));
            up[static_cast<size_t>(i * nv + b)] += d;
            um[static_cast<size_t>(i * nv + b)] -= d;
        }
        fv.rhs(up.data(), u0.j, 0.0, rp.data());
        fv.rhs(um.data(), u0.j, 0.0, rm.data());
        for (int a = 0; a < nv; ++a) {
            Complex acc = 0.0;
            for (int i = 0; i < cells; ++i) {
                const size_t idx = static_cast<size_t>(i * nv + a);
                acc += (rp[idx] - rm[idx]) / (2.0 * eps) * std::exp(Complex(0.0, -k * fv.z(i)));
            }
            S(a, b) = 2.0 * acc / static_cast<double>(cells);
        }
    }
    return S;
}

std::vector<Complex> sorted_eigenvalues(const Eigen::MatrixXcd& A) {
    Eigen::ComplexEigenSolver<Eigen::MatrixXcd> es(A, false);
    std::vector<Complex> s(es.eigenvalues().data(), es.eigenvalues().data() + A.rows());
    std::sort(s.begin(), s.end(), [](Complex x, Complex y) { return x.real() > y.real(); });
    return s;
}

double max_error(const std::vector<Complex>& a, const std::vector<Complex>& b) {
    double e = 0.0;
    for (size_t i = 0; i < a.size(); ++i) e = std::max(e, std::abs(a[i] - b[i]));
    return e;
}

}  // namespace

TEST(KtgmStability, PencilMatchesFiniteVolumeLinearisation) {
    // phi 0.30, St 55, e 0.9, Lun-Savage: a case with a Hopf point (k_c ~ 0.66). One wave of
    // k = 0.5 (unstable side) in a box of L = 2 pi / 0.5, resolved by 128 and 256 cells.
    const double k = 0.5;
    const TfmParams p = ktgm(0.30, 2.0 * closures::kPi / k);
    const LinearStability ls(p);
    const auto s_ref = ls.eigenvalues(k);
    double scale = 0.0;
    for (auto s : s_ref) scale = std::max(scale, std::abs(s));

    const auto s128 = sorted_eigenvalues(discrete_symbol(p, 128, 1));
    const auto s256 = sorted_eigenvalues(discrete_symbol(p, 256, 1));
    const double e128 = max_error(s128, s_ref), e256 = max_error(s256, s_ref);
    // Discretisation error: k dz = 0.025 at N = 256, (k dz)^2 ~ 6e-4. Measured max eigenvalue
    // errors 5.9e-4, 1.6e-4, 4.3e-5 for N = 64, 128, 256 (|s|max = 3.5): allow 2e-4 |s|max.
    // A grid-independent error of ~0.1, all in the T row and proportional to k^2 kappa, would
    // mean the FV energy equation and (3/2)[...] = ... + d_z(kappa d_z T) disagree (it caught
    // conduction without the 2/3 once).
    EXPECT_LT(e256, 2e-4 * scale) << "e128 " << e128 << " e256 " << e256 << " scale " << scale;
    // ... and it is discretisation error: it falls at least 3x per refinement (2nd order: 4x).
    EXPECT_GT(e128 / e256, 3.0) << "e128 " << e128 << " e256 " << e256;
    // The growth rate itself (small next to |s|) has the right sign and size.
    EXPECT_GT(s_ref.front().real(), 0.0);
    // (measured 2.20905e-2 vs 2.20913e-2)
    EXPECT_NEAR(s256.front().real(), s_ref.front().real(), 0.01 * std::abs(s_ref.front().real()));
}

TEST(KtgmStability, StableForAllKReportedCleanly) {
    // phi 0.44 with Lun-Savage: the ktgm uniform state is linearly stable on the whole range
    // (SPEC 4 expects such regimes); that is a result with a message, not an error.
    const TfmParams p = ktgm(0.44, 18.0);
    const StabilityResult r = analyse_stability(p, 0.01, 3.0, 100);
    EXPECT_TRUE(r.stable_all_k) << r.message;
    EXPECT_FALSE(r.k_critical.has_value());
    EXPECT_FALSE(r.lambda_critical.has_value());
    EXPECT_EQ(r.samples.size(), 100u);
    EXPECT_NE(r.message.find("linearly stable for all k in [0.01, 3]"), std::string::npos);
    for (const auto& s : r.samples) EXPECT_LT(s.growth, 0.0);
}

TEST(KtgmStability, HopfPointIsARootAndEigenvectorSolvesThePencil) {
    const TfmParams p = ktgm(0.30, 18.0);
    const StabilityResult r = analyse_stability(p, 0.01, 3.0, 30);
    ASSERT_TRUE(r.k_critical.has_value()) << r.message;
    const LinearStability ls(p);
    EXPECT_LT(std::abs(ls.growth_rate(*r.k_critical)), 1e-12);
    EXPECT_GT(ls.growth_rate(*r.k_critical * 0.98), 0.0);
    EXPECT_LT(ls.growth_rate(*r.k_critical * 1.02), 0.0);
    EXPECT_GT(r.phase_speed_critical, 0.0);  // waves rise
    const Eigen::VectorXcd w = r.eigenvector_critical;
    ASSERT_EQ(w.size(), 3);
    const Eigen::VectorXcd res = Complex(0.0, r.omega_critical) * ls.mass_matrix() * w -
                                 ls.operator_matrix(*r.k_critical) * w;
    EXPECT_LT(res.norm(), 1e-10 * w.norm());
}

TEST(KtgmStability, ColdStateIsIllPosedNotAnError) {
    TfmParams p = ktgm(0.44, 18.0);
    p.gas_production = false;
    const StabilityResult r = analyse_stability(p, 0.01, 3.0, 10);
    EXPECT_TRUE(r.ill_posed);
    EXPECT_FALSE(r.stable_all_k);
    EXPECT_FALSE(r.k_critical.has_value());
    EXPECT_TRUE(r.samples.empty());
    EXPECT_NE(r.message.find("cold"), std::string::npos);
}

TEST(KtgmStability, MapOverPhiAndG0) {
    const TfmParams p = ktgm(0.3, 18.0);
    const auto map =
        hopf_map_phi_avg(p, {0.30, 0.44, 0.64}, {"lun-savage", "carnahan-starling"}, 0.01, 3.0, 40);
    ASSERT_EQ(map.size(), 6u);
    // Row (lun-savage, 0.30) equals the direct analysis.
    const StabilityResult r = analyse_stability(p, 0.01, 3.0, 40);
    ASSERT_TRUE(map[0].k_critical.has_value());
    EXPECT_DOUBLE_EQ(*map[0].k_critical, *r.k_critical);
    EXPECT_EQ(map[0].g0, "lun-savage");
    // phi 0.64 >= phi_max 0.63 for Lun-Savage: a row with a message, not an exception.
    EXPECT_FALSE(map[2].k_critical.has_value());
    EXPECT_NE(map[2].message.find("domain"), std::string::npos) << map[2].message;
}

TEST(KtgmStability, PencilMatchesFiniteVolumeWithFrictionalPressure) {
    // phi 0.55 > phi_min = 0.5: the Johnson-Jackson pressure acts in the momentum flux but does
    // no work on the fluctuations (model choice in discretisation.cpp); the pencil must make the
    // same choice (pk0 in the energy row).
    const double k = 0.5;
    TfmParams p = ktgm(0.55, 2.0 * closures::kPi / k);
    p.frictional = true;
    const LinearStability ls(p);
    ASSERT_GT(ls.derivatives().p0, ls.derivatives().p_kin0);  // friction really contributes
    const auto s_ref = ls.eigenvalues(k);
    double scale = 0.0;
    for (auto s : s_ref) scale = std::max(scale, std::abs(s));
    const auto s128 = sorted_eigenvalues(discrete_symbol(p, 128, 1));
    const auto s256 = sorted_eigenvalues(discrete_symbol(p, 256, 1));
    const double e128 = max_error(s128, s_ref), e256 = max_error(s256, s_ref);
    EXPECT_LT(e256, 2e-4 * scale) << "e128 " << e128 << " e256 " << e256 << " scale " << scale;
    EXPECT_GT(e128 / e256, 3.0) << "e128 " << e128 << " e256 " << e256;
}

TEST(KtgmStability, FourierModeDoesNotPerturbTheMixtureFlux) {
    // The linearised constraint dg/du . du + dg/dj dj = 0 with du = Re(w e^{ikz}), k = 2 pi/L:
    // dg/du is the same in every cell at the uniform state, so dg/du . du is a sum of cosines
    // over a period = 0, hence dj = 0 (why the pencil has no j row).
    const double k = 0.5;
    const TfmParams p = ktgm(0.30, 2.0 * closures::kPi / k);
    const int cells = 64;
    const FiniteVolume1D fv(p, cells);
    const LinearStability ls(p);
    const Mode m = ls.leading_mode(k);
    const Eigen::VectorXcd wc = ls.to_conserved(m.w);
    const UniformState u0 = ls.base();
    std::vector<double> base(static_cast<size_t>(fv.size())), du(base.size());
    for (int i = 0; i < cells; ++i) {
        fv.set_cell(base.data(), i, {u0.phi, 0.0, u0.T});
        const Complex e = std::exp(Complex(0.0, k * fv.z(i)));
        for (int a = 0; a < 3; ++a) du[static_cast<size_t>(i * 3 + a)] = (wc[a] * e).real();
    }
    std::vector<double> dg(base.size());
    fv.constraint_gradient(base.data(), u0.j, dg.data());
    double dot = 0.0, mag = 0.0;
    for (size_t i = 0; i < dg.size(); ++i) {
        dot += dg[i] * du[i];
        mag += std::abs(dg[i] * du[i]);
    }
    EXPECT_LT(std::abs(dot), 1e-13 * mag);
    // While a k = 0 change of phi does move j (dg/dphi != 0): the statement is about k != 0.
    EXPECT_GT(mag, 0.0);
}
