// Cross-check of two independent codes on the full ktgm model (energy equation, conduction,
// gas production): the growth rate and phase speed of a small Fourier mode integrated in
// time by IDA on the finite-volume grid equal the leading eigenvalue of the linearised
// pencil of continuum/stability.hpp. (The isothermal model is checked against the closed
// form in continuum_ida_linear_theory.cpp.)
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <vector>

#include "continuum/ida_integrator.hpp"
#include "continuum/stability.hpp"
#include "continuum/tfm_run.hpp"
#include "tests/unit/continuum_test_util.hpp"

using namespace bedwave;
using namespace bedwave::continuum;

TEST(ContinuumIdaKtgm, SmallModeFollowsTheLinearisedEigenvalue) {
    // ktgm, phi 0.3, St 200, e 0.9, Lun-Savage, gas production: unstable band around
    // k = 0.3 (Re s = 0.176, phase speed 1.92; T0 = 0.156).
    TfmParams p;
    p.model = TfmModel::Ktgm;
    p.ktgm.g0 = closures::G0Kind::LunSavage;
    p.phi_avg = 0.3;
    p.stokes = 200.0;
    p.length = 2.0 * closures::kPi / 0.3;
    const double k = 0.3;
    const LinearStability ls(p);
    const Mode m = ls.leading_mode(k);
    ASSERT_GT(m.growth(), 0.1);  // clearly growing, else the test is void
    const Eigen::VectorXcd w = ls.to_conserved(m.w);

    // 105 cells (dz = 0.2, k dz = 0.06): measured error of s 0.01 % (growth) and 0.02 %
    // (speed).
    FiniteVolume1D fv(p, 105);
    const UniformState& u0s = ls.base();
    std::vector<double> u(fv.size());
    const double eps = 1e-5;  // linear: perturbation / base ~ 1e-5
    for (int i = 0; i < fv.cells(); ++i) {
        const std::complex<double> e = std::polar(eps, k * fv.z(i));
        u[i * 3 + 0] = u0s.phi + (w[0] * e).real();
        u[i * 3 + 1] = (w[1] * e).real();
        u[i * 3 + 2] = u0s.phi * u0s.T + (w[2] * e).real();
    }
    IntegratorOptions o;
    o.rtol = 1e-8;  // tight: the mode is a 1e-5 perturbation of the base state
    o.atol = 1e-14;
    o.t_end = 16.0;
    o.output_interval = 1.0;
    IdaIntegrator ida;
    const IntegrationResult r = ida.integrate(fv, u, o);
    ASSERT_TRUE(r.completed) << r.failure;
    // Fit from t = 4: the start is the exact eigenvector of the continuous problem, so only
    // small discretisation-induced components of the decaying modes need to die out.
    std::vector<double> t, lna, th;
    double prev = 0.0, off = 0.0;
    for (const Snapshot& sn : r.snapshots) {
        if (sn.t < 4.0 - 1e-9) continue;
        std::vector<double> phi(fv.cells());
        for (int i = 0; i < fv.cells(); ++i) phi[i] = sn.u[i * 3];
        const std::complex<double> c1 = fourier_coefficient(phi, p.length, 1);
        double a = std::arg(c1);
        if (!th.empty()) {
            while (a + off - prev > closures::kPi) off -= 2 * closures::kPi;
            while (a + off - prev < -closures::kPi) off += 2 * closures::kPi;
        }
        prev = a + off;
        t.push_back(sn.t);
        lna.push_back(std::log(std::abs(c1)));
        th.push_back(prev);
    }
    auto slope = [&](const std::vector<double>& y) { return test::ls_slope(t, y); };
    // 0.2 %, tighter than the 1 % of the isothermal test: both codes discretise the same PDE,
    // and a 1 % bound let through a missing factor 2/3 on the conductive flux of the
    // finite-volume energy equation (Re s off by 1.0 %), which this test found.
    EXPECT_NEAR(slope(lna), m.growth(), 2e-3 * m.growth()) << "eigenvalue s = " << m.s;
    EXPECT_NEAR(-slope(th) / k, m.phase_speed(k), 2e-3 * std::abs(m.phase_speed(k)))
        << "eigenvalue s = " << m.s;
}
