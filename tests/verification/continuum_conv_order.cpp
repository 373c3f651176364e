// Observed order of accuracy of the finite-volume two-fluid model under grid refinement, on a
// smooth solution, through the work-precision machinery of continuum/convergence.hpp.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "continuum/convergence.hpp"
#include "continuum/tfm_run.hpp"
#include "tests/unit/continuum_test_util.hpp"

using namespace bedwave;
using namespace bedwave::continuum;

namespace {

// Isothermal phi 0.44, T 1e-2: linearly stable at every k (k_c^2 < 0), so a 5 % cosine
// disturbance stays smooth while it decays and travels (a genuine nonlinear, smooth test).
TfmParams smooth_case() {
    return test::isothermal(0.44, 1e-2, closures::G0Kind::LunSavage, 5.0);
}

// Exact cell averages of phi_avg (1 + a cos(k z)), v = 0: the initial discretisation error
// is zero, so the measured error is that of the scheme.
InitialState cosine(double amp) {
    return [amp](const FiniteVolume1D& fv) {
        const TfmParams& p = fv.params();
        const double k = 2.0 * closures::kPi / p.length, dz = fv.dz();
        std::vector<double> phi(fv.cells()), v(fv.cells(), 0.0);
        for (int i = 0; i < fv.cells(); ++i) {
            phi[i] = p.phi_avg *
                     (1.0 + amp * (std::sin(k * (i + 1) * dz) - std::sin(k * i * dz)) / (k * dz));
        }
        return fv.pack(phi, v, {});
    };
}

}  // namespace

TEST(ContinuumConvergence, AlignedL1ErrorIgnoresAShift) {
    // A profile translated by a fraction of a cell has (nearly) zero aligned error, and a
    // different amplitude does not.
    const double L = 5.0;
    const int n = 40, nf = 320;
    std::vector<double> fine(nf), coarse(n), coarse_big(n);
    for (int i = 0; i < nf; ++i)
        fine[i] = 0.4 + 0.05 * std::cos(2 * closures::kPi * (i + 0.5) / nf);
    for (int i = 0; i < n; ++i) {
        const double z = (i + 0.5) * L / n - 0.37;  // shifted
        coarse[i] = 0.4 + 0.05 * std::cos(2 * closures::kPi * z / L);
        coarse_big[i] = 0.4 + 0.06 * std::cos(2 * closures::kPi * z / L);
    }
    EXPECT_LT(aligned_l1_error(coarse, fine, L), 2e-4);      // interpolation/averaging ~ (dz)^2
    EXPECT_GT(aligned_l1_error(coarse_big, fine, L), 5e-3);  // (2/pi) 0.01 = 6.4e-3
}

TEST(ContinuumConvergence, SecondOrderUnderGridRefinementOnASmoothSolution) {
    ConvergenceOptions o;
    o.cells = {20, 40, 80};
    o.rtols = {1e-9};  // time error far below the spatial error on these grids
    o.integrators = {"ida"};
    o.reference_cells = 320;
    o.reference_rtol = 1e-10;
    o.t_end = 2.0;
    o.output_interval = 0.2;
    const ConvergenceTable t = convergence_study(smooth_case(), cosine(0.05), o);
    ASSERT_EQ(t.rows.size(), 3u);
    for (const auto& r : t.rows) ASSERT_TRUE(r.completed) << r.failure;
    // MUSCL + van Albada is second order where the solution is smooth; the limiter clips the
    // slope at the two extrema only, which costs O(dz^3) in L1. Measured 2.4-2.8 (the
    // reference's own error makes the finest ratio look better than 2). A first-order
    // scheme gives ~1: the bound 1.7 separates the two.
    EXPECT_GT(t.rows[1].observed_order, 1.7) << t.format();
    EXPECT_GT(t.rows[2].observed_order, 1.7) << t.format();
    EXPECT_LT(t.rows[2].l1_error, t.rows[1].l1_error);
    // The wave speed converges too.
    EXPECT_LT(t.rows[2].speed_error, t.rows[0].speed_error / 4.0) << t.format();
}
