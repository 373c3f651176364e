// Local RDF at contact (SPEC 2.5): neighbour search against brute force (Lees-Edwards),
// ideal gas g = 1, simple cubic lattice peak, extrapolation to contact.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <tuple>

#include "dem/coarse.hpp"
#include "dem/rdf.hpp"

using namespace bedwave::dem;
using F = CoarseField;

namespace {

BoxGeometry make_box(double lx, double ly, double lz, double offset = 0.0) {
    BoxGeometry b;
    b.L = {lx, ly, lz};
    b.shear_offset = offset;
    b.shear_rate = offset != 0.0 ? 0.1 : 0.0;
    return b;
}

ParticleState uniform_points(std::size_t n, const BoxGeometry& b, unsigned seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    ParticleState s;
    s.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        s.x[i] = b.L[0] * u(rng);
        s.y[i] = b.L[1] * u(rng);
        s.z[i] = b.L[2] * u(rng);
    }
    return s;
}

using PairRec = std::tuple<std::uint32_t, std::uint32_t, long, long, long>;

std::vector<PairRec> collect(const ParticleState& s, const BoxGeometry& b, double rc) {
    std::vector<PairRec> out;
    for_each_neighbour(s, b, rc,
                       [&](std::uint32_t i, std::uint32_t j, double dx, double dy, double dz) {
                           out.emplace_back(i, j, std::lround(dx * 1e9), std::lround(dy * 1e9),
                                            std::lround(dz * 1e9));
                       });
    std::sort(out.begin(), out.end());
    return out;
}

// Reference: every pair, every Lees-Edwards image in y (w = -1, 0, 1), minimum image in x, z.
std::vector<PairRec> brute(const ParticleState& s, const BoxGeometry& b, double rc) {
    std::vector<PairRec> out;
    for (std::uint32_t i = 0; i < s.size(); ++i)
        for (std::uint32_t j = 0; j < s.size(); ++j) {
            if (i == j) continue;
            for (int w = -1; w <= 1; ++w) {
                const double dy = s.y[i] - s.y[j] - w * b.L[1];
                double dx = s.x[i] - s.x[j] - w * b.shear_offset;
                dx -= b.L[0] * std::nearbyint(dx / b.L[0]);
                double dz = s.z[i] - s.z[j];
                dz -= b.L[2] * std::nearbyint(dz / b.L[2]);
                if (dx * dx + dy * dy + dz * dz < rc * rc)
                    out.emplace_back(i, j, std::lround(dx * 1e9), std::lround(dy * 1e9),
                                     std::lround(dz * 1e9));
            }
        }
    std::sort(out.begin(), out.end());
    return out;
}

CoarseSettings rdf_only() {
    CoarseSettings c;
    c.velocity = c.temperature = c.stress = false;
    c.rdf = true;
    return c;
}

}  // namespace

TEST(RdfNeighbours, CellListEqualsBruteForceWithLeesEdwards) {
    for (double offset : {0.0, 2.3, 6.9}) {
        const auto box = make_box(7.0, 6.5, 8.0, offset);
        const auto s = uniform_points(900, box, 11);
        for (double rc : {1.05, 2.1}) {
            const auto a = collect(s, box, rc);
            const auto b = brute(s, box, rc);
            EXPECT_EQ(a.size(), b.size()) << offset << " " << rc;
            EXPECT_TRUE(a == b) << offset << " " << rc;
        }
    }
}

TEST(RdfLocal, SimpleCubicLatticePutsAllSixNeighboursInShellOne) {
    // Spacing 1 (number density 1). With dz = 2, a multiple of the layer spacing, n(z0) = 1
    // at every grid point, so g_1 = 6/dV_1 exactly and shells 2..5 are empty. The line through
    // (0.005, G), (0.015, 0), ..., (0.045, 0) has intercept 0.7 G at r = 1.
    const auto box = make_box(6, 6, 6);
    ParticleState s;
    s.resize(216);
    std::size_t i = 0;
    for (int a = 0; a < 6; ++a)
        for (int b = 0; b < 6; ++b)
            for (int c = 0; c < 6; ++c, ++i) {
                s.x[i] = a + 0.5;
                s.y[i] = b + 0.5;
                s.z[i] = c + 0.5;
            }
    const RdfParams rp;
    const auto counts = rdf_shell_counts(s, box, rp);
    for (std::size_t q = 0; q < s.size(); ++q) {
        EXPECT_EQ(counts[q * 5], 6u);
        for (int sh = 1; sh < 5; ++sh) EXPECT_EQ(counts[q * 5 + static_cast<std::size_t>(sh)], 0u);
    }
    CoarseGrainer cg(rdf_only(), 2.0, 4, box);
    const auto p = cg.compute(s, box, nullptr);
    const double G = 6.0 / rp.shell_volume(1);
    for (int k = 0; k < cg.grid().points; ++k) {
        EXPECT_NEAR(p.field(F::n)[k], 1.0, 1e-12);
        EXPECT_NEAR(p.field(F::rdf_s1)[k] / (p.field(F::rdf_norm)[k] * rp.shell_volume(1)), G,
                    1e-9 * G);
        EXPECT_NEAR(p.field(F::g_contact)[k], 0.7 * G, 1e-9 * G);
    }
}

TEST(RdfLocal, IdealGasOfPointsGivesOneAwayFromContact) {
    // Uniform random points: g_n = 1 for the shells beyond contact. Shell 1 also holds every
    // pair closer than r = 1 (the overlap convention), so for points its expected value is
    // V(r < 1.01)/V(1 <= r < 1.01) = 1.01^3/(1.01^3 - 1). Pooled over 20 configurations of
    // 2300 points (number density 0.8) each shell 2..5 holds ~2400 independent pairs: 2 %
    // counting error, so the 8 % tolerance is 4 sigma.
    const auto box = make_box(12, 12, 20);
    CoarseGrainer cg(rdf_only(), 1.5, 10, box);
    const RdfParams rp;
    const int M = cg.grid().points;
    std::vector<double> shell_sum(5 * static_cast<std::size_t>(M), 0.0), norm(M, 0.0);
    for (unsigned seed = 1; seed <= 20; ++seed) {
        const auto s = uniform_points(2304, box, seed);
        const auto p = cg.compute(s, box, nullptr);
        const F sf[5] = {F::rdf_s1, F::rdf_s2, F::rdf_s3, F::rdf_s4, F::rdf_s5};
        for (int k = 0; k < M; ++k) {
            norm[k] += p.field(F::rdf_norm)[k];
            for (int sh = 0; sh < 5; ++sh)
                shell_sum[static_cast<std::size_t>(sh * M + k)] += p.field(sf[sh])[k];
        }
    }
    double total_norm = 0.0;
    for (double v : norm) total_norm += v;
    for (int sh = 0; sh < 5; ++sh) {
        double cnt = 0.0;
        for (int k = 0; k < M; ++k) cnt += shell_sum[static_cast<std::size_t>(sh * M + k)];
        const double g = cnt / (total_norm * rp.shell_volume(sh + 1));
        if (sh == 0) {
            const double expect = std::pow(1.01, 3) / (std::pow(1.01, 3) - 1.0);
            EXPECT_NEAR(g, expect, 0.03 * expect);  // ~60000 pairs: 0.4 %, 3 % is 7 sigma
        } else {
            EXPECT_NEAR(g, 1.0, 0.08) << "shell " << sh + 1;
        }
    }
}

TEST(RdfLocal, ExtrapolationIsTheLeastSquaresLine) {
    const RdfParams rp;
    // An exact line g = 3 - 20 (r - 1) is reproduced at contact.
    std::array<double, 5> g{};
    for (int n = 1; n <= 5; ++n) g[static_cast<std::size_t>(n - 1)] = 3.0 - 20.0 * (n - 0.5) * 0.01;
    EXPECT_NEAR(rdf_extrapolate_to_contact(g, rp), 3.0, 1e-12);
    g[2] = std::nan("");
    EXPECT_NEAR(rdf_extrapolate_to_contact(g, rp), 3.0, 1e-12);  // NaN shells are skipped
}
