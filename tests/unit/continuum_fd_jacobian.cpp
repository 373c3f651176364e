// The one coloured finite-difference Jacobian (continuum/fd_jacobian.hpp) equals a
// column-by-column finite difference with the same step rule, bit for bit: on the whole ring
// and on an MPI rank's ghosted window, forward and central, both models, a grid that is and one
// that is not a multiple of the 5-cell stencil. Bit-identity is the claim (not a tolerance):
// a row of R reads only its stencil, so the other columns of a colour cannot change it, and
// every solver's outputs stayed bit-identical when it moved onto this kit. Entries outside
// the pattern must be exact zeros of the column-wise difference.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <utility>
#include <vector>

#include "continuum/fd_jacobian.hpp"
#include "tests/unit/continuum_test_util.hpp"

using namespace bedwave;
using namespace bedwave::continuum;

namespace {

TfmParams ktgm_030() {
    return test::ktgm(0.30, closures::G0Kind::LunSavage);
}

// A smooth state without symmetry: the mean plus a mode and its harmonic in every variable.
std::vector<double> wavy_state(const FiniteVolume1D& fv) {
    const int N = fv.cells();
    std::vector<double> phi(N), v(N), T(N);
    for (int i = 0; i < N; ++i) {
        const double x = 2.0 * closures::kPi * (i + 0.3) / N;
        phi[i] = fv.params().phi_avg * (1.0 + 0.1 * std::sin(x) + 0.03 * std::cos(2.0 * x));
        v[i] = 0.02 * std::cos(x) - 0.01 * std::sin(2.0 * x);
        T[i] = 0.01 * (1.0 + 0.2 * std::cos(x + 0.4));
    }
    if (fv.nvar() == 2) T.clear();
    return fv.pack(phi, v, T);
}

using Matrix = std::map<std::pair<int, int>, double>;  // (row, col) -> value, as written

template <class Eval, class Step>
void check(const ColouredJacobian& J, const std::vector<double>& u, Eval eval, const Step& step,
           const std::vector<int>& global_col) {
    const int ni = J.inputs(), no = J.outputs();
    std::vector<double> r0(no), rp(no), rm(no);
    eval(u.data(), r0.data());
    Matrix fwd, cen;
    int calls = J.forward(u.data(), r0.data(), eval, step, [&](int r, int c, double x) {
        EXPECT_TRUE(fwd.emplace(std::make_pair(r, c), x).second) << "entry written twice";
    });
    EXPECT_EQ(calls, J.colours());
    calls = J.central(u.data(), eval, step, [&](int r, int c, double x) { cen[{r, c}] = x; });
    EXPECT_EQ(calls, 2 * J.colours());
    ASSERT_EQ(fwd.size(), J.nonzeros());
    ASSERT_EQ(cen.size(), J.nonzeros());
    // Column-wise reference per (row, global column). A window that holds one cell twice
    // (one rank owning the whole ring) sums both copies; in each row all but one are exact
    // zeros, so the sum is exact.
    Matrix ref_f, ref_c;
    for (int k = 0; k < ni; ++k) {
        std::vector<double> up = u, um = u;
        double h = step(k, u[k]);
        up[k] += h;
        if constexpr (Step::representable) h = up[k] - u[k];
        um[k] -= h;
        eval(up.data(), rp.data());
        eval(um.data(), rm.data());
        for (int r = 0; r < no; ++r) {
            const std::pair<int, int> rc{r, global_col[k]};
            if (!fwd.count(rc)) {
                // Not in the pattern: R_r must not depend on u_k at all.
                EXPECT_EQ(rp[r], r0[r]) << "row " << r << " input " << k << " outside pattern";
                EXPECT_EQ(rm[r], r0[r]);
                continue;
            }
            ref_f[rc] += (rp[r] - r0[r]) / h;
            ref_c[rc] += (rp[r] - rm[r]) / (2.0 * h);
        }
    }
    ASSERT_EQ(ref_f.size(), fwd.size());
    for (const auto& [rc, x] : fwd) {
        EXPECT_EQ(x, ref_f.at(rc)) << "forward row " << rc.first << " col " << rc.second;
        EXPECT_EQ(cen.at(rc), ref_c.at(rc)) << "central row " << rc.first << " col " << rc.second;
    }
}

void check_ring(const TfmParams& p, int cells) {
    const FiniteVolume1D fv(p, cells);
    const std::vector<double> u = wavy_state(fv);
    const double j = fv.solve_j(u.data()), c = 0.3;
    const auto eval = [&](const double* x, double* r) { fv.rhs(x, j, c, r); };
    std::vector<int> col(fv.size());
    for (int k = 0; k < fv.size(); ++k) col[k] = k;
    const ColouredJacobian J = ColouredJacobian::ring(fv);
    EXPECT_EQ(J.nonzeros(), fv.jacobian_pattern().size());
    check(J, u, eval, TypicalStep{fv.typical_magnitudes(u.data())}, col);
    check(J, u, eval, RelativeStep{1.5e-8, 1e-2}, col);
    check(J, u, eval, RelativeStep{1e-6, 1e-2}, col);
}

// Owned cells first..first+owned-1 of the ring, with kGhost ghosts each side (wrapping).
void check_window(const TfmParams& p, int cells, int first, int owned) {
    const FiniteVolume1D fv(p, cells);
    const int nv = fv.nvar(), g = FiniteVolume1D::kGhost;
    const std::vector<double> ring = wavy_state(fv);
    const double j = fv.solve_j(ring.data()), c = -0.1;
    std::vector<double> u;
    std::vector<int> col;
    for (int k = 0; k < owned + 2 * g; ++k) {
        const int cell = ((first - g + k) % cells + cells) % cells;
        for (int a = 0; a < nv; ++a) {
            u.push_back(ring[cell * nv + a]);
            col.push_back(cell * nv + a);
        }
    }
    const auto eval = [&](const double* x, double* r) { fv.rhs_window(x, owned, j, c, r, first); };
    const ColouredJacobian J = ColouredJacobian::window(fv, first - g, owned);
    EXPECT_EQ(J.inputs(), (owned + 2 * g) * nv);
    EXPECT_EQ(J.outputs(), owned * nv);
    // Every owned row has its whole stencil: 5 cells x nvar columns.
    EXPECT_EQ(J.nonzeros(), static_cast<std::size_t>(owned * nv * (2 * g + 1) * nv));
    check(J, u, eval, TypicalStep{fv.typical_magnitudes(ring.data())}, col);
}

}  // namespace

TEST(FdJacobian, RingEqualsColumnwiseBitForBitIsothermal) {
    check_ring(test::isothermal_hopf_044(), 40);
    check_ring(test::isothermal_hopf_044(), 23);  // not a multiple of 5: extra colours
}

TEST(FdJacobian, RingEqualsColumnwiseBitForBitKtgm) {
    check_ring(ktgm_030(), 40);
    check_ring(ktgm_030(), 23);
}

TEST(FdJacobian, WindowEqualsColumnwiseBitForBit) {
    check_window(test::isothermal_hopf_044(), 40, 7, 10);
    check_window(ktgm_030(), 40, 0, 13);  // ghosts wrap below cell 0
    check_window(ktgm_030(), 23, 15, 8);  // ghosts wrap past the last cell
    check_window(ktgm_030(), 20, 0, 20);  // one rank owns the whole ring
}
