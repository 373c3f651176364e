// Pseudo-arclength continuation of travelling waves (continuation.hpp): a branch from the
// Hopf point, each point converged, ordered along the arclength without reversals, and the
// continuation from a given wave lands on the same branch.
#include <gtest/gtest.h>

#include <cmath>

#include "continuum/continuation.hpp"
#include "tests/unit/continuum_test_util.hpp"

using namespace bedwave;
using namespace bedwave::continuum;

namespace {
TfmParams iso() {
    return test::isothermal_hopf_044();
}

Eigen::VectorXd as_vector(const TravellingWave& w) {
    const int n = static_cast<int>(w.u.size());
    Eigen::VectorXd y(n + 3);
    for (int i = 0; i < n; ++i) y[i] = w.u[static_cast<size_t>(i)];
    y[n] = w.j;
    y[n + 1] = w.c;
    y[n + 2] = w.params.length;
    return y;
}

ContinuationOptions options(int max_points) {
    ContinuationOptions o;
    o.lambda_min = 1.0;
    o.lambda_max = 9.0;
    o.max_points = max_points;
    o.step = 0.5;
    return o;
}
}  // namespace

TEST(Continuation, BranchFromHopfIsConvergedAndMonotoneInArclength) {
    const int cells = 64;
    const Branch b = continue_from_hopf(iso(), cells, options(10));
    ASSERT_EQ(b.points.size(), 10u) << b.stop_reason;
    ASSERT_EQ(b.waves.size(), 10u);
    EXPECT_EQ(b.stop_reason, "max_points reached");
    for (size_t i = 0; i < b.points.size(); ++i) {
        const BranchPoint& q = b.points[i];
        EXPECT_LT(q.residual, 1e-10) << i;
        EXPECT_LT(b.waves[i].residual, 1e-10) << i;
        EXPECT_TRUE(b.waves[i].converged) << i;
        // Exchange of stability at a supercritical Hopf point: the uniform state is unstable
        // at these wavelengths (linear theory), the waves are stable in their box (measured
        // growth -7.6e-4 at the first point, -2e-2 .. -4e-2 further on; linearisation error,
        // the size of the translation eigenvalue, ~1e-4 .. 1e-3).
        if (i > 0) {
            ASSERT_TRUE(q.stable.has_value()) << i << " growth " << q.growth;
            EXPECT_TRUE(*q.stable) << i << " growth " << q.growth;
        }
        EXPECT_LT(q.growth, 0.0) << i;
        EXPECT_GE(q.lambda, 1.0);
        EXPECT_LE(q.lambda, 9.0);
        if (i > 0) {
            EXPECT_GT(q.arclength, b.points[i - 1].arclength) << i;
            // This supercritical branch: amplitude grows with lambda from the Hopf point.
            EXPECT_GT(q.amplitude, b.points[i - 1].amplitude) << i;
            EXPECT_GT(q.lambda, b.points[i - 1].lambda) << i;
        }
        if (i > 1) {
            // No reversal: successive secants point the same way (positive inner product in
            // any positive metric; the Euclidean one on (u, j, c, L) here).
            const Eigen::VectorXd s1 = as_vector(b.waves[i - 1]) - as_vector(b.waves[i - 2]);
            const Eigen::VectorXd s2 = as_vector(b.waves[i]) - as_vector(b.waves[i - 1]);
            EXPECT_GT(s1.dot(s2), 0.0) << i;
        }
    }
    TfmParams pu = iso();
    pu.length = b.points.back().lambda;
    EXPECT_GT(LinearStability(pu).growth_rate(2.0 * closures::kPi / pu.length), 0.0);
    // Starts at the Hopf point: the first wave is small and near lambda_c.
    ASSERT_TRUE(b.lambda_critical.has_value());
    EXPECT_LT(b.points.front().amplitude, 0.03);
    EXPECT_NEAR(b.points.front().lambda / *b.lambda_critical, 1.0, 0.02);
}

TEST(Continuation, StopsAtLambdaMax) {
    ContinuationOptions o = options(200);
    o.lambda_max = 5.0;
    const Branch b = continue_from_hopf(iso(), 64, o);
    ASSERT_FALSE(b.points.empty());
    EXPECT_NE(b.stop_reason.find("left [lambda_min, lambda_max]"), std::string::npos)
        << b.stop_reason;
    EXPECT_LE(b.points.back().lambda, 5.0);
    EXPECT_LT(static_cast<int>(b.points.size()), 200);
}

// A Hopf point outside [lambda_min, lambda_max] gives no point and a reason that names it
// (not "left the range", which would blame the march).
TEST(Continuation, HopfPointOutsideTheRangeIsNamed) {
    ContinuationOptions o = options(20);
    const Branch full = continue_from_hopf(iso(), 64, o);
    ASSERT_TRUE(full.lambda_critical.has_value());
    o.lambda_max = 0.5 * *full.lambda_critical;
    o.lambda_min = 0.1;
    const Branch b = continue_from_hopf(iso(), 64, o);
    EXPECT_TRUE(b.points.empty());
    EXPECT_NE(b.stop_reason.find("is outside [lambda_min, lambda_max]"), std::string::npos)
        << b.stop_reason;
}

TEST(Continuation, FromAGivenWaveStaysOnTheBranch) {
    const int cells = 64;
    const Branch b = continue_from_hopf(iso(), cells, options(8));
    ASSERT_EQ(b.waves.size(), 8u) << b.stop_reason;
    const TravellingWave& start = b.waves[4];
    for (int dir : {+1, -1}) {
        ContinuationOptions o = options(2);
        o.step = 0.2;
        const Branch c = continue_from_wave(start, dir, o);
        ASSERT_EQ(c.points.size(), 2u) << c.stop_reason;
        const double L = c.points.front().lambda;
        EXPECT_EQ(L > start.wavelength(), dir > 0);
        // Same discrete problem at that lambda, solved at fixed L from the start wave: the same
        // wave up to its phase. The co-moving discretisation is translation invariant only for
        // whole-cell shifts, so amplitude and speed depend on the sub-cell phase at the level
        // of the discretisation error (measured 3e-8 here): compare to 1e-6.
        TfmParams p = start.params;
        p.length = L;
        const TravellingWave w = solve_travelling_wave(p, cells, start.u, start.j, start.c);
        ASSERT_TRUE(w.converged) << w.message;
        EXPECT_NEAR(w.amplitude, c.points.front().amplitude, 1e-6);
        EXPECT_NEAR(w.c, c.points.front().speed, 1e-6);
        EXPECT_NEAR(w.j, c.points.front().j, 1e-6);
        // And the continued point itself solves the fixed-L problem (with its own phase).
        const TravellingWave& cw = c.waves.front();
        const TravellingWave w2 = solve_travelling_wave(p, cells, cw.u, cw.j, cw.c);
        ASSERT_TRUE(w2.converged) << w2.message;
        EXPECT_LE(w2.newton_iterations, 1);
        EXPECT_NEAR(w2.amplitude, cw.amplitude, 1e-10);
        EXPECT_NEAR(w2.c, cw.c, 1e-10);
    }
}

TEST(Continuation, NoHopfPointGivesAnEmptyBranchWithTheReason) {
    TfmParams p = iso();
    p.T_iso = 1.0;  // stable for all k
    const Branch b = continue_from_hopf(p, 64, options(5));
    EXPECT_TRUE(b.points.empty());
    EXPECT_NE(b.stop_reason.find("linearly stable for all k"), std::string::npos) << b.stop_reason;
}

TEST(Continuation, PassesTheFoldAtTheHopfPoint) {
    // In (lambda, signed amplitude) the supercritical branch is the parabola lambda = lambda_c
    // + a A^2: continuing a wave towards smaller lambda must turn at lambda_c,N and come back
    // as the wave shifted by half a wavelength (A < 0). A natural-parameter continuation in
    // lambda cannot pass this fold; the arclength one must.
    const int cells = 64;
    ContinuationOptions o = options(4);
    o.lambda_max = 6.0;
    o.compute_stability = false;
    const Branch out = continue_from_hopf(iso(), cells, o);
    ASSERT_EQ(out.waves.size(), 4u) << out.stop_reason;
    const TravellingWave& start = out.waves.back();  // lambda ~ 4.56, amplitude ~ 0.175
    ContinuationOptions o2 = o;
    o2.max_points = 14;
    o2.step = 0.3;
    const Branch back = continue_from_wave(start, -1, o2);
    ASSERT_EQ(back.points.size(), 14u) << back.stop_reason;
    size_t turn = 0;
    for (size_t i = 1; i < back.points.size(); ++i) {
        EXPECT_GT(back.points[i].arclength, back.points[i - 1].arclength);
        EXPECT_LT(back.points[i].residual, 1e-10);
        if (back.points[i].lambda < back.points[turn].lambda) turn = i;
    }
    // A genuine turning point inside the run, close to the Hopf point.
    ASSERT_GT(turn, 0u);
    ASSERT_LT(turn, back.points.size() - 1);
    EXPECT_NEAR(back.points[turn].lambda / *out.lambda_critical, 1.0, 0.01);
    EXPECT_GT(back.points.back().lambda, back.points[turn].lambda + 0.5);
    // The phase flipped: cell 0 sat near the crest at the start, near the trough at the end.
    EXPECT_GT(start.phi().front(), start.params.phi_avg);
    EXPECT_LT(back.waves.back().phi().front(), start.params.phi_avg);
    // And the returning branch is the same curve (amplitude vs lambda) as the outgoing one:
    // compare with linear interpolation of the outgoing points (curvature + cell sampling of
    // the extrema: measured 6e-4).
    for (size_t i = turn + 1; i < back.points.size(); ++i) {
        const double L = back.points[i].lambda;
        if (L < 3.95 || L > 4.5) continue;
        // Outgoing points before the turn bracket L.
        double a = 0.0;
        bool found = false;
        for (size_t m = 0; m + 1 <= turn && !found; ++m) {
            const auto& p0 = back.points[m];
            const auto& p1 = back.points[m + 1];
            if ((p0.lambda - L) * (p1.lambda - L) <= 0.0) {
                a = p0.amplitude +
                    (L - p0.lambda) / (p1.lambda - p0.lambda) * (p1.amplitude - p0.amplitude);
                found = true;
            }
        }
        ASSERT_TRUE(found) << L;
        EXPECT_NEAR(back.points[i].amplitude, a, 2e-3) << L;
    }
}
