// Verification of the IDA time integrator of the two-fluid model against linear theory
// (SPEC 4, isothermal closed form), conservation over a nonlinear run, and a named failure.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <vector>

#include "continuum/ida_integrator.hpp"
#include "continuum/tfm_run.hpp"
#include "tests/unit/continuum_test_util.hpp"

using namespace bedwave;
using namespace bedwave::continuum;

namespace {

// Isothermal bed at phi 0.44, St 55, e 0.9, Lun-Savage g0, T = 1e-3: the SPEC 4 dispersion
// relation has a Hopf point at k_c = 5.9 (k_c^2 = 34.8), so the box mode of L = 5
// (k = 1.257) grows at s = 0.110 and travels up at 0.663.
TfmParams hopf_case() {
    TfmParams p;
    p.model = TfmModel::Isothermal;
    p.T_iso = 1e-3;
    p.ktgm.g0 = closures::G0Kind::LunSavage;
    p.ktgm.restitution = 0.9;
    p.phi_avg = 0.44;
    p.length = 5.0;
    p.stokes = 55.0;
    return p;
}

// Most unstable root of phi0 s^2 - (F_v - k^2 lambda_v) s + k^2 phi0 P' + i k phi0 F_phi = 0
// (SPEC 4), with P' = dp_s/dphi by central differences of the closure (exact to ~1e-9).
std::complex<double> linear_theory_s(const TfmParams& p, double k) {
    const double phi0 = p.phi_avg, T = p.T_iso, h = 1e-6;
    const double Pp = (solid_pressure(p, phi0 + h, T) - solid_pressure(p, phi0 - h, T)) / (2 * h);
    const double lam = longitudinal_viscosity(p, phi0, T);
    const double Fphi = 4.65 * phi0 / (1.0 - phi0);
    const double Fv = -drag_beta(p, phi0) / ((1.0 - phi0) * (1.0 - phi0));
    const std::complex<double> a = phi0, b = -(Fv - k * k * lam),
                               c = {k * k * phi0 * Pp, k * phi0 * Fphi};
    const std::complex<double> d = std::sqrt(b * b - 4.0 * a * c);
    const std::complex<double> s1 = (-b + d) / (2.0 * a), s2 = (-b - d) / (2.0 * a);
    return s1.real() > s2.real() ? s1 : s2;
}

std::vector<double> phi_of(const FiniteVolume1D& fv, const std::vector<double>& u) {
    std::vector<double> phi(fv.cells());
    for (int i = 0; i < fv.cells(); ++i) phi[i] = u[i * fv.nvar()];
    return phi;
}

}  // namespace

TEST(ContinuumIda, GrowthRateAndPhaseSpeedMatchLinearTheory) {
    const TfmParams p = hopf_case();
    const double k = 2.0 * closures::kPi / p.length;
    const std::complex<double> s = linear_theory_s(p, k);
    ASSERT_GT(s.real(), 0.05);  // a clearly growing mode (the test would be void otherwise)

    // Fine grid (200 cells, dz = 0.025) and tight tolerances (rtol 1e-8, atol 1e-12).
    FiniteVolume1D fv(p, 200);
    std::vector<double> phi(fv.cells()), v(fv.cells(), 0.0);
    for (int i = 0; i < fv.cells(); ++i) {
        phi[i] = p.phi_avg * (1.0 + 1e-4 * std::cos(k * fv.z(i)));  // linear: 1e-4 << 1
    }
    IntegratorOptions o;
    o.rtol = 1e-8;
    o.atol = 1e-12;
    o.t_end = 20.0;
    o.output_interval = 1.0;
    IdaIntegrator ida;
    const IntegrationResult r = ida.integrate(fv, fv.pack(phi, v, {}), o);
    ASSERT_TRUE(r.completed) << r.failure;
    // Fit ln|c1| and the unwrapped arg c1 over t in [8, 20]: the second root (s ~ -5.4) has
    // decayed by e^-40 by t = 8.
    std::vector<double> t, lna, th;
    double prev = 0.0, off = 0.0;
    for (const Snapshot& sn : r.snapshots) {
        if (sn.t < 8.0 - 1e-9) continue;
        const std::complex<double> c1 = fourier_coefficient(phi_of(fv, sn.u), p.length, 1);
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
    const double growth = slope(lna);
    const double speed = -slope(th) / k;  // mode exp(i k z + s t): speed -Im(s)/k
    // SPEC asks for 1 %; measured 0.05 % (growth) and 0.03 % (speed), so 0.3 % is asserted.
    EXPECT_NEAR(growth, s.real(), 3e-3 * s.real()) << "linear theory s = " << s;
    EXPECT_NEAR(speed, -s.imag() / k, 3e-3 * std::abs(s.imag() / k)) << "linear theory s = " << s;
    EXPECT_GT(r.stats.steps, 0);
    EXPECT_GT(r.stats.jacobian_evaluations, 0);
    EXPECT_GE(r.stats.nonlinear_iterations, r.stats.steps);
}

TEST(ContinuumIda, MassAndMomentumConservedToRoundOffInANonlinearRun) {
    // ktgm, finite-amplitude disturbance, moving frame: every snapshot keeps Int phi and
    // Int phi v (= 0 initially) to round-off. IDA's Newton iteration preserves both: the
    // mass rows sum to zero identically, and the momentum rows plus the scaled constraint
    // are linear in the unknowns (the constraint makes the total drag g phi_avg L).
    TfmParams p = hopf_case();
    p.model = TfmModel::Ktgm;
    FiniteVolume1D fv(p, 60);
    const double T0 = 0.05;
    std::vector<double> phi(fv.cells()), v(fv.cells(), 0.0), T(fv.cells(), T0);
    for (int i = 0; i < fv.cells(); ++i) {
        phi[i] = p.phi_avg * (1.0 + 0.1 * std::cos(2 * closures::kPi * fv.z(i) / p.length));
    }
    const auto u0 = fv.pack(phi, v, T);
    IntegratorOptions o;
    o.rtol = 1e-6;
    o.atol = 1e-9;
    o.t_end = 10.0;
    o.output_interval = 1.0;
    o.frame_speed = 0.3;
    IdaIntegrator ida;
    const IntegrationResult r = ida.integrate(fv, u0, o);
    ASSERT_TRUE(r.completed) << r.failure;
    const double m0 = fv.total_mass(u0.data());
    // The profile really changes (else conservation would be trivial).
    double change = 0.0;
    for (int i = 0; i < fv.cells(); ++i) {
        change = std::max(change, std::abs(r.snapshots.back().u[i * 3] - u0[i * 3]));
    }
    EXPECT_GT(change, 1e-2);
    for (const Snapshot& s : r.snapshots) {
        EXPECT_NEAR(fv.total_mass(s.u.data()), m0, 1e-13) << "t = " << s.t;
        EXPECT_NEAR(fv.total_momentum(s.u.data()), 0.0, 1e-12) << "t = " << s.t;
        EXPECT_NEAR(fv.constraint(s.u.data(), s.j) / fv.constraint_dj(s.u.data()), 0.0, 1e-8);
    }
}

TEST(ContinuumIda, PhiDrivenToPhiMaxStopsWithTheCause) {
    // A strongly converging initial velocity with a weak, non-diverging pressure
    // (Carnahan-Starling, T = 1e-4) piles phi up beyond phi_max within t ~ 1: the run must
    // stop early, say so, and keep the snapshots so far.
    TfmParams p = hopf_case();
    p.ktgm.g0 = closures::G0Kind::CarnahanStarling;
    p.T_iso = 1e-4;
    FiniteVolume1D fv(p, 50);
    std::vector<double> phi(fv.cells(), p.phi_avg), v(fv.cells());
    for (int i = 0; i < fv.cells(); ++i) {
        v[i] = -4.0 * std::sin(2 * closures::kPi * (fv.z(i) - 2.5) / p.length);
    }
    IntegratorOptions o;
    o.t_end = 5.0;
    o.output_interval = 0.05;
    try {
        run_tfm(fv, fv.pack(phi, v, {}), "ida", o, TfmRunOptions{true, true});
        FAIL() << "the run did not stop";
    } catch (const TfmRunError& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("phi_max"), std::string::npos) << msg;
        EXPECT_NE(msg.find("stopped at t ="), std::string::npos) << msg;
        const TfmRunResult& part = e.partial();
        EXPECT_FALSE(part.completed);
        EXPECT_GT(part.t_reached, 0.0);
        EXPECT_LT(part.t_reached, o.t_end);
        ASSERT_GE(part.snapshots.size(), 2u);
        EXPECT_LE(part.snapshots.back().t, part.t_reached + 1e-12);
    }
}
