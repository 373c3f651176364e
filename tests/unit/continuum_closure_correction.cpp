// The closure-correction hook of continuum/model.hpp (ClosureCorrection): no correction and a
// zero correction give bit-identical residuals; a constant factor on p_s scales the pressure
// term of the momentum equation by that factor; the smoothed factor has F(0) = 1, F'(0) = 0
// and reproduces 1 + a|r| + b r^2 away from r = 0 on each branch; forward-mode AD of the
// corrected closures equals central finite differences.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include <Eigen/Core>
#include <unsupported/Eigen/AutoDiff>

#include "continuum/discretisation.hpp"
#include "continuum/model.hpp"
#include "continuum/uniform.hpp"

using namespace bedwave;
using namespace bedwave::continuum;

namespace {

TfmParams ktgm_params() {
    TfmParams p;
    p.model = TfmModel::Ktgm;
    p.phi_avg = 0.40;
    p.stokes = 55.0;
    p.length = 12.0;
    p.ktgm.restitution = 0.9;
    p.ktgm.g0 = closures::G0Kind::LunSavage;
    return p;
}

// A wave-like state with nonzero velocity gradients of both signs.
std::vector<double> wavy_state(const FiniteVolume1D& fv) {
    const TfmParams& p = fv.params();
    const double T0 = uniform_state(p).T;
    std::vector<double> phi, v, T;
    for (int i = 0; i < fv.cells(); ++i) {
        const double x = 2.0 * M_PI * fv.z(i) / p.length;
        phi.push_back(p.phi_avg * (1.0 + 0.2 * std::cos(x) + 0.05 * std::sin(2.0 * x)));
        v.push_back(0.1 * std::sin(x) + 0.02 * std::cos(3.0 * x));
        T.push_back(T0 * (1.0 + 0.3 * std::sin(x + 0.4)));
    }
    return fv.pack(phi, v, p.isothermal() ? std::vector<double>{} : T);
}

ClosureCorrection fitted_like() {
    ClosureCorrection c;
    c.pressure.compaction = {0.8, -0.1};
    c.pressure.dilation = {-0.3, 0.05};
    c.shear.compaction = {1.5, 0.2};
    c.shear.dilation = {0.4, -0.02};
    c.bulk.compaction = {2.0, 0.3};
    return c;
}

}  // namespace

TEST(ClosureCorrection, ZeroCorrectionIsBitIdentical) {
    TfmParams p = ktgm_params();
    const FiniteVolume1D plain(p, 40);
    p.correction = ClosureCorrection{};  // every coefficient 0, every scale 1
    const FiniteVolume1D zero(p, 40);
    const auto u = wavy_state(plain);
    const double j = plain.solve_j(u.data());
    std::vector<double> r0(u.size()), r1(u.size());
    plain.rhs(u.data(), j, 0.3, r0.data());
    zero.rhs(u.data(), j, 0.3, r1.data());
    for (std::size_t i = 0; i < u.size(); ++i) EXPECT_EQ(r0[i], r1[i]) << "entry " << i;
}

TEST(ClosureCorrection, ConstantFactorScalesThePressureTerm) {
    // Isothermal, v = 0: the momentum rhs is -d_z p_s (flux difference) + source, with no
    // viscous or Rusanov momentum flux (both vanish with v), so (R - source) scales with s.
    TfmParams p = ktgm_params();
    p.model = TfmModel::Isothermal;
    p.T_iso = 0.02;
    const FiniteVolume1D plain(p, 30);
    const double s = 2.5;
    p.correction = ClosureCorrection{};
    p.correction->pressure.scale = s;
    const FiniteVolume1D scaled(p, 30);
    std::vector<double> phi, v(30, 0.0);
    for (int i = 0; i < 30; ++i)
        phi.push_back(0.4 + 0.1 * std::cos(2.0 * M_PI * plain.z(i) / 12.0));
    const auto u = plain.pack(phi, v, {});
    const double j = plain.solve_j(u.data());
    std::vector<double> r0(u.size()), r1(u.size());
    plain.rhs(u.data(), j, 0.0, r0.data());
    scaled.rhs(u.data(), j, 0.0, r1.data());
    double max_term = 0.0;
    for (int i = 0; i < 30; ++i) {
        const double src = momentum_source(p, phi[i], 0.0, j);
        const double t0 = r0[2 * i + 1] - src, t1 = r1[2 * i + 1] - src;
        max_term = std::max(max_term, std::abs(t0));
        EXPECT_NEAR(t1, s * t0, 1e-12 * std::abs(t0) + 1e-15) << "cell " << i;
    }
    EXPECT_GT(max_term, 1e-4);  // the test state has a real pressure gradient
}

TEST(ClosureCorrection, FactorShapeAtZeroAndOnEachBranch) {
    const ClosureCorrection c = fitted_like();
    using AD = Eigen::AutoDiffScalar<Eigen::Matrix<double, 1, 1>>;
    const double T = 0.04, sT = 0.2;
    // r = 0: F = 1 exactly up to round-off and dF/dr = 0 (uniform-state stability unchanged).
    const AD F0 = correction_factor(c, c.pressure, AD(0.0, 1, 0), AD(T));
    EXPECT_NEAR(F0.value(), 1.0, 1e-14);
    EXPECT_NEAR(F0.derivatives()[0], 0.0, 1e-14);
    // Each branch: the fitted polynomial, |r| replaced by sqrt(r^2+eps^2)-eps, and nothing of
    // the other branch's coefficients (also close to r = 0, inside the smoothing).
    for (double r : {-2.0, -0.03, 0.01, 2.0}) {
        const auto& k = r < 0 ? c.pressure.compaction : c.pressure.dilation;
        const double absr = std::sqrt(r * r + c.eps * c.eps) - c.eps;
        const double expect = 1.0 + k.a * absr + k.b * r * r;
        // The smooth floor shifts x by d^2/4 (1/(x - f_min) - 1/(1 - f_min)) + O(d^4), d = 0.02.
        const double tol =
            1.1e-4 * std::abs(1.0 / (expect - c.floor) - 1.0 / (1.0 - c.floor)) + 1e-12;
        EXPECT_NEAR(correction_factor(c, c.pressure, r * sT, T), expect, tol) << "r = " << r;
    }
    // C^1 at r = 0: one-sided difference quotients of F both tend to 0.
    const double h = 1e-7;
    EXPECT_NEAR((correction_factor(c, c.pressure, h * sT, T) - 1.0) / h, 0.0, 1e-4);
    EXPECT_NEAR((correction_factor(c, c.pressure, -h * sT, T) - 1.0) / h, 0.0, 1e-4);
    // A fitted quadratic that turns negative is floored smoothly at f_min.
    ClosureCorrection neg;
    neg.shear.compaction = {0.0, -1.0};  // 1 - r^2
    EXPECT_NEAR(correction_factor(neg, neg.shear, -3.0 * sT, T), neg.floor, 1e-3);
    EXPECT_GT(correction_factor(neg, neg.shear, -3.0 * sT, T), 0.0);
}

TEST(ClosureCorrection, AutoDiffEqualsFiniteDifferences) {
    TfmParams p = ktgm_params();
    p.correction = fitted_like();
    using AD = Eigen::AutoDiffScalar<Eigen::Vector3d>;
    const double T = 0.03;
    // Points on both branches, inside the smoothing zone and outside it; not r = 0 itself,
    // where F is only C^1 (a central difference across it has an O(h) error from the jump of
    // F''; the derivative there is checked in FactorShapeAtZeroAndOnEachBranch).
    for (double dvdz : {-0.4, -0.01, -1e-3, 0.003, 0.25}) {
        for (double phi : {0.2, 0.45}) {
            const AD a_phi(phi, 3, 0), a_T(T, 3, 1), a_dv(dvdz, 3, 2);
            const AD ps = solid_pressure(p, a_phi, a_T, a_dv);
            const AD lam = longitudinal_viscosity(p, a_phi, a_T, a_dv);
            const double x[3] = {phi, T, dvdz};
            for (int k = 0; k < 3; ++k) {
                const double h = 1e-6 * std::max(std::abs(x[k]), 1e-2);
                double xp[3] = {x[0], x[1], x[2]}, xm[3] = {x[0], x[1], x[2]};
                xp[k] += h;
                xm[k] -= h;
                const double dps = (solid_pressure(p, xp[0], xp[1], xp[2]) -
                                    solid_pressure(p, xm[0], xm[1], xm[2])) /
                                   (2 * h);
                const double dlam = (longitudinal_viscosity(p, xp[0], xp[1], xp[2]) -
                                     longitudinal_viscosity(p, xm[0], xm[1], xm[2])) /
                                    (2 * h);
                // Central differences: O(h^2) truncation + O(eps_mach/h) round-off, ~1e-7
                // relative here.
                EXPECT_NEAR(ps.derivatives()[k], dps, 1e-6 * (std::abs(dps) + ps.value()))
                    << "dp/dx" << k << " at dvdz " << dvdz << " phi " << phi;
                EXPECT_NEAR(lam.derivatives()[k], dlam, 1e-6 * (std::abs(dlam) + lam.value()))
                    << "dlambda/dx" << k << " at dvdz " << dvdz << " phi " << phi;
            }
            EXPECT_DOUBLE_EQ(ps.value(), solid_pressure(p, phi, T, dvdz));
        }
    }
}

TEST(ClosureCorrection, CorrectedResidualDiffersOnlyWhereTheRateIsNonzero) {
    // The hook is live in the discretisation: a rate correction changes the residual of a
    // moving state, and leaves a state at rest (d_z v = 0 everywhere) exactly as it was up to
    // round-off of F(0) = 1.
    TfmParams p = ktgm_params();
    const FiniteVolume1D plain(p, 40);
    p.correction = fitted_like();
    const FiniteVolume1D corr(p, 40);
    const auto u = wavy_state(plain);
    const double j = plain.solve_j(u.data());
    std::vector<double> r0(u.size()), r1(u.size());
    plain.rhs(u.data(), j, 0.0, r0.data());
    corr.rhs(u.data(), j, 0.0, r1.data());
    double diff = 0.0;
    for (std::size_t i = 0; i < u.size(); ++i) diff = std::max(diff, std::abs(r1[i] - r0[i]));
    EXPECT_GT(diff, 1e-6);
    std::vector<double> phi, v(40, 0.0), T(40, uniform_state(plain.params()).T);
    for (int i = 0; i < 40; ++i) phi.push_back(0.4 + 0.05 * std::cos(2 * M_PI * plain.z(i) / 12.0));
    const auto rest = plain.pack(phi, v, T);
    plain.rhs(rest.data(), j, 0.0, r0.data());
    corr.rhs(rest.data(), j, 0.0, r1.data());
    for (std::size_t i = 0; i < rest.size(); ++i)
        EXPECT_NEAR(r1[i], r0[i], 1e-13 * (1.0 + std::abs(r0[i]))) << "entry " << i;
}

TEST(ClosureCorrection, LinearisationAboutTheUniformStateIsUnchanged) {
    // F(0) = 1 and F'(0) = 0 make the corrected residual differ from the plain one only at
    // second order in a perturbation of the uniform state: the linear stability of the
    // uniform state (continuum/stability.hpp, which uses the plain closures) is exactly that
    // of the corrected model. Doubling the perturbation must multiply the difference by ~4.
    TfmParams p = ktgm_params();
    const FiniteVolume1D plain(p, 40);
    p.correction = fitted_like();
    const FiniteVolume1D corr(p, 40);
    const UniformState us = uniform_state(plain.params());
    auto diff_at = [&](double delta) {
        std::vector<double> phi, v, T;
        for (int i = 0; i < 40; ++i) {
            const double x = 2.0 * M_PI * plain.z(i) / 12.0;
            phi.push_back(p.phi_avg * (1.0 + delta * std::cos(x)));
            v.push_back(delta * std::sin(x));
            T.push_back(us.T * (1.0 + delta * std::cos(x + 1.0)));
        }
        const auto u = plain.pack(phi, v, T);
        const double j = plain.solve_j(u.data());
        std::vector<double> r0(u.size()), r1(u.size());
        plain.rhs(u.data(), j, 0.0, r0.data());
        corr.rhs(u.data(), j, 0.0, r1.data());
        double d = 0.0;
        for (std::size_t i = 0; i < u.size(); ++i) d = std::max(d, std::abs(r1[i] - r0[i]));
        return d;
    };
    const double d1 = diff_at(1e-4), d2 = diff_at(2e-4);
    EXPECT_GT(d1, 1e-14);  // the correction is live
    EXPECT_NEAR(d2 / d1, 4.0, 0.6) << d1 << " " << d2;
}
