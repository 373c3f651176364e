// Travelling waves near the Hopf point (SPEC 4): the periodic BVP of travelling_wave.hpp and
// the branch switching of continuation.hpp against linear theory and the normal form of a
// Hopf bifurcation, lambda - lambda_c,N = a A^2 + O(A^4) (A the phi amplitude).
#include <gtest/gtest.h>

#include <cmath>

#include "continuum/continuation.hpp"
#include "continuum/stability.hpp"
#include "continuum/travelling_wave.hpp"
#include "tests/unit/continuum_test_util.hpp"

using namespace bedwave;
using namespace bedwave::continuum;

namespace {

// Isothermal, phi 0.44, T 0.01, Carnahan-Starling, St 55: Hopf point at k_c = 1.665
// (lambda_c = 3.774), supercritical.
TfmParams iso() {
    return test::isothermal_hopf_044();
}

// ktgm, phi 0.30, Lun-Savage: Hopf point at k_c = 0.658 (lambda_c = 9.54).
TfmParams ktgm() {
    TfmParams p;
    p.model = TfmModel::Ktgm;
    p.phi_avg = 0.30;
    p.stokes = 55.0;
    p.ktgm.restitution = 0.9;
    p.ktgm.g0 = closures::G0Kind::LunSavage;
    return p;
}

// One wave with phi cosine amplitude a, from the Hopf point.
BranchPoint first_point(const TfmParams& p, int cells, double a, Branch* out = nullptr) {
    ContinuationOptions o;
    o.lambda_min = 1.0;
    o.lambda_max = 100.0;
    o.max_points = 1;
    o.initial_amplitude = a;
    o.compute_stability = false;  // not under test here
    Branch b = continue_from_hopf(p, cells, o);
    EXPECT_EQ(b.points.size(), 1u) << b.stop_reason;
    if (out) *out = b;
    return b.points.empty() ? BranchPoint{} : b.points.front();
}

}  // namespace

TEST(TravellingWaveHopf, SupercriticalScalingAndLinearSpeed) {
    const TfmParams p = iso();
    Branch b;
    const BranchPoint p1 = first_point(p, 128, 0.005, &b);
    const BranchPoint p2 = first_point(p, 128, 0.01);
    const BranchPoint p4 = first_point(p, 128, 0.02);
    ASSERT_TRUE(b.lambda_critical.has_value());
    const double lc = *b.lambda_critical;
    // Amplitude (max - min) is twice the cosine amplitude to leading order.
    EXPECT_NEAR(p1.amplitude, 0.01, 1e-4);
    EXPECT_NEAR(p2.amplitude, 0.02, 2e-4);
    // Supercritical: the waves live where the uniform state is unstable, lambda > lambda_c.
    EXPECT_GT(p1.lambda, lc);
    // Normal form: doubling A quadruples lambda - lambda_c,N. The ratio of successive
    // differences removes the unknown discrete Hopf shift lambda_c,N - lambda_c; O(A^2)
    // corrections at A <= 0.02 are ~ 1 % (measured ratio 3.99).
    const double ratio = (p4.lambda - p2.lambda) / (p2.lambda - p1.lambda);
    EXPECT_NEAR(ratio, 4.0, 0.1);
    // The discrete Hopf point (extrapolated to A = 0) is within the O(dz^2) grid error of the
    // continuum lambda_c (k_c dz = 0.049 at N = 128: a few 1e-4 relative; measured 5e-4).
    const double lc_discrete = p1.lambda - (p2.lambda - p1.lambda) / 3.0;
    EXPECT_NEAR(lc_discrete / lc, 1.0, 2e-3);
    // Speed tends to the linear phase speed at k_c (grid error + O(A^2); measured 3.4e-4).
    EXPECT_NEAR(p1.speed / b.linear_phase_speed, 1.0, 1e-3);
    // The wave speed correction is also O(A^2): (c(2A) - c(A)) / (c(A) - c(A/2)) ~ 4.
    EXPECT_NEAR((p4.speed - p2.speed) / (p2.speed - p1.speed), 4.0, 0.3);
    EXPECT_LT(p1.residual, 1e-10);
}

TEST(TravellingWaveHopf, KtgmNormalFormScaling) {
    // The same normal-form check for the three-equation model (phi 0.30, Lun-Savage, N = 64).
    // Only the ratio is tested here: the linear speed comparison needs the FV energy equation
    // to match the PDE exactly (see continuum_stability_ktgm).
    const TfmParams p = ktgm();
    const BranchPoint p1 = first_point(p, 64, 0.005);
    const BranchPoint p2 = first_point(p, 64, 0.01);
    const BranchPoint p4 = first_point(p, 64, 0.02);
    EXPECT_NEAR((p4.lambda - p2.lambda) / (p2.lambda - p1.lambda), 4.0, 0.2);
    EXPECT_GT(p1.lambda, 9.0);  // lambda_c = 9.54: supercritical, on the unstable side
    EXPECT_LT(p1.residual, 1e-10);
}

TEST(TravellingWaveHopf, FixedWavelengthSolveSatisfiesTheResidual) {
    // Solve the BVP at a fixed lambda beyond lambda_c from a guess built from the critical
    // eigenvector with the normal-form amplitude, for both models.
    for (const TfmParams& base : {iso(), ktgm()}) {
        const StabilityResult st = analyse_stability(base, 0.01, 3.0, 60);
        ASSERT_TRUE(st.k_critical.has_value()) << st.message;
        TfmParams p = base;
        p.length = *st.lambda_critical * 1.1;
        const LinearStability ls(p);
        const Eigen::VectorXcd wc = ls.to_conserved(st.eigenvector_critical);
        const TravellingWave guess = linear_wave_guess(p, 64, wc, 0.05, st.phase_speed_critical);
        const TravellingWave w = solve_travelling_wave(p, 64, guess.u, guess.j, guess.c);
        ASSERT_TRUE(w.converged) << w.message;
        EXPECT_LT(w.residual, 1e-10);
        // Independent checks of what the extra rows impose, via FiniteVolume1D itself.
        const FiniteVolume1D fv(p, 64);
        std::vector<double> r(static_cast<size_t>(fv.size()));
        fv.rhs(w.u.data(), w.j, w.c, r.data());
        double rmax = 0.0;
        for (double x : r) rmax = std::max(rmax, std::abs(x));
        EXPECT_LT(rmax, 1e-10);  // every row, also the two that were replaced
        EXPECT_NEAR(fv.total_mass(w.u.data()) / p.length, p.phi_avg, 1e-12);
        EXPECT_NEAR(fv.total_momentum(w.u.data()), 0.0, 1e-12);
        EXPECT_NEAR(fv.constraint(w.u.data(), w.j) / p.length, 0.0, 1e-10);
        // A genuine wave, rising, with speed near the linear one (10 % beyond lambda_c:
        // nonlinear correction of a few per cent).
        EXPECT_GT(w.amplitude, 0.02);
        EXPECT_LT(w.amplitude, 0.5);
        EXPECT_NEAR(w.c / st.phase_speed_critical, 1.0, 0.05);
        EXPECT_GT(w.phi_plateau, p.phi_avg);
        EXPECT_LT(w.phi_min, p.phi_avg);
        EXPECT_LE(w.newton_iterations, 20);
    }
}

TEST(TravellingWaveHopf, TooSmallGuessIsReportedNotHidden) {
    // From a guess far below the wave's amplitude Newton heads for the uniform state, where
    // the speed is undetermined: the solver must say it did not find a wave.
    const TfmParams base = iso();
    const StabilityResult st = analyse_stability(base, 0.01, 3.0, 60);
    TfmParams p = base;
    p.length = *st.lambda_critical * 1.2;
    const LinearStability ls(p);
    const TravellingWave guess = linear_wave_guess(p, 64, ls.to_conserved(st.eigenvector_critical),
                                                   1e-4, st.phase_speed_critical);
    const TravellingWave w = solve_travelling_wave(p, 64, guess.u, guess.j, guess.c);
    EXPECT_TRUE(!w.converged || w.amplitude < 1e-6) << w.message;
    if (w.converged) {
        EXPECT_NE(w.message.find("uniform"), std::string::npos);
    }
}
