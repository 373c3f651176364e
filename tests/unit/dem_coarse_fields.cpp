// Coarse graining (SPEC 2.5): mass conservation, temperature tensor, stress hand values and
// the static momentum balance d_z sigma_zz = b_z of the branch-line weighting.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "core/errors.hpp"
#include "dem/coarse.hpp"

using namespace bedwave::dem;
using F = CoarseField;

namespace {

constexpr double m_p = std::numbers::pi / 6.0;

BoxGeometry make_box(double lx, double ly, double lz, double shear = 0.0) {
    BoxGeometry b;
    b.L = {lx, ly, lz};
    b.shear_rate = shear;
    return b;
}

ParticleState random_state(std::size_t n, const BoxGeometry& b, unsigned seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::normal_distribution<double> g(0.0, 0.3);
    ParticleState s;
    s.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        s.x[i] = b.L[0] * u(rng);
        s.y[i] = b.L[1] * u(rng);
        s.z[i] = b.L[2] * u(rng);
        s.vx[i] = g(rng);
        s.vy[i] = g(rng);
        s.vz[i] = g(rng);
    }
    return s;
}

CoarseSettings only(bool vel, bool temp, bool stress, bool rdf, bool point = false) {
    CoarseSettings c;
    c.velocity = vel;
    c.temperature = temp;
    c.stress = stress;
    c.rdf = rdf;
    c.point_weighting = point;
    return c;
}

// Integral of the periodic hat h(z; zi) over [a, b] (b - a < Lz), summing the images.
double hat_integral(double zi, double a, double b, double dz, double Lz) {
    double acc = 0.0;
    for (int img = -2; img <= 2; ++img) acc += (b - a) * hat_line_weight(zi + img * Lz, a, b, dz);
    return acc;
}

}  // namespace

TEST(CoarseGrid, RoundsDzSoThatTheGridFitsTheBox) {
    const auto g = make_coarse_grid(1.37, 7, make_box(10, 10, 18));
    EXPECT_NEAR(g.points * g.spacing, 18.0, 1e-12);
    EXPECT_NEAR(g.dz, 7 * g.spacing, 1e-12);
    // M = round(Lz subgrid/dz): dz moves by at most half a part in M.
    EXPECT_LE(std::abs(g.dz / 1.37 - 1.0), 0.5 / g.points + 1e-12);
    EXPECT_THROW(make_coarse_grid(9.5, 10, make_box(10, 10, 18)), bedwave::InputError);
    EXPECT_THROW(make_coarse_grid(-1.0, 10, make_box(10, 10, 18)), bedwave::InputError);
}

TEST(CoarseFields, MassIsConservedExactlyForRandomConfigurations) {
    // Int phi dz = phi_avg Lz for any positions: the shifted hat grids are a partition of
    // unity once Lz = M s and dz = subgrid s (make_coarse_grid); only round-off remains.
    for (double dz : {1.5, 1.37, 3.0}) {
        const auto box = make_box(10, 10, 18);
        CoarseGrainer cg(only(false, false, false, false), dz, 10, box);
        for (unsigned seed = 1; seed <= 3; ++seed) {
            const auto s = random_state(1500, box, seed);
            const auto p = cg.compute(s, box, nullptr);
            double integral = 0.0;
            for (double v : p.field(F::phi)) integral += v * cg.grid().spacing;
            const double phi_avg = s.size() * m_p / box.volume();
            EXPECT_NEAR(integral, phi_avg * box.L[2], 1e-12 * phi_avg * box.L[2]) << dz;
        }
    }
}

TEST(CoarseFields, TemperatureTensorOfAKnownAnisotropicField) {
    // Groups of six particles at one height with velocities u +- (ax, 0, c), u +- (0, ay, 0),
    // u +- (0, 0, az): at every grid point u is exact and T_xx = ax^2/3, T_yy = ay^2/3,
    // T_zz = (c^2 + az^2)/3, T_xz = ax c/3, T_xy = T_yz = 0.
    const double ax = 0.4, ay = 0.1, az = 0.25, c = 0.2;
    const std::array<double, 3> u = {0.3, -0.2, 0.5};
    for (double shear : {0.0, 0.7}) {
        const auto box = make_box(8, 8, 12, shear);
        ParticleState s;
        const int groups = 300;
        s.resize(6 * groups);
        std::mt19937_64 rng(5);
        std::uniform_real_distribution<double> uni(0.0, 1.0);
        const double dv[6][3] = {{ax, 0, c},  {-ax, 0, -c}, {0, ay, 0},
                                 {0, -ay, 0}, {0, 0, az},   {0, 0, -az}};
        for (int gi = 0; gi < groups; ++gi) {
            const double z = 12.0 * uni(rng);
            for (int q = 0; q < 6; ++q) {
                const auto i = static_cast<std::size_t>(6 * gi + q);
                s.x[i] = 8 * uni(rng);
                s.y[i] = 8 * uni(rng);
                s.z[i] = z;
                // With shear the lab velocity carries the mean shear profile on top.
                s.vx[i] = u[0] + dv[q][0] + shear * (s.y[i] - 4.0);
                s.vy[i] = u[1] + dv[q][1];
                s.vz[i] = u[2] + dv[q][2];
            }
        }
        CoarseGrainer cg(only(true, true, true, false), 1.5, 10, box);
        const std::vector<PairForce> no_pairs;
        const auto p = cg.compute(s, box, &no_pairs);
        for (int k = 0; k < cg.grid().points; ++k) {
            ASSERT_GT(p.field(F::n)[k], 0.0);
            EXPECT_NEAR(p.field(F::u_z)[k], u[2], 1e-12);
            EXPECT_NEAR(p.field(F::u_y)[k], u[1], 1e-12);
            EXPECT_NEAR(p.field(F::T_xx)[k], ax * ax / 3, 1e-12);
            EXPECT_NEAR(p.field(F::T_yy)[k], ay * ay / 3, 1e-12);
            EXPECT_NEAR(p.field(F::T_zz)[k], (c * c + az * az) / 3, 1e-12);
            EXPECT_NEAR(p.field(F::T_xz)[k], ax * c / 3, 1e-12);
            EXPECT_NEAR(p.field(F::T_xy)[k], 0.0, 1e-12);
            EXPECT_NEAR(p.field(F::T_yz)[k], 0.0, 1e-12);
            EXPECT_NEAR(p.field(F::T)[k], (ax * ax + ay * ay + c * c + az * az) / 9, 1e-12);
            // Kinetic stress (1/(A dz)) Sum h m v~ v~ = m n T_ab, also from the peculiar
            // velocity under shear.
            EXPECT_NEAR(p.field(F::sigma_xx)[k], m_p * p.field(F::n)[k] * ax * ax / 3, 1e-12);
            EXPECT_NEAR(p.field(F::sigma_xz)[k], m_p * p.field(F::n)[k] * ax * c / 3, 1e-12);
            if (shear != 0.0) {
                EXPECT_NEAR(p.field(F::upec_x)[k], u[0], 1e-12);
            }
        }
        EXPECT_EQ(p.has(F::upec_x), shear != 0.0);
    }
}

TEST(CoarseStress, TwoParticlesWithAKnownForce) {
    // Pair along z: z_i = 4.95, z_j = 4.05, l = (0, 0, 0.9), repulsive force F on i. At the
    // midpoint z0 = 4.5 (a grid point) the line weight is the mean of the hat over the branch,
    // 1 - 0.225/1.5 = 0.85, so sigma_zz = 0.85 * 0.9 F/(A dz); the point weight is 1.
    const auto box = make_box(10, 10, 18);
    const double Fz = 2.0, dz = 1.5, A = 100.0;
    for (double zc : {4.5, 0.0}) {  // zc = 0: the pair straddles the periodic boundary
        ParticleState s;
        s.resize(2);
        s.x = {3.0, 3.0};
        s.y = {4.0, 4.0};
        s.z = {std::fmod(zc + 0.45 + 18.0, 18.0), std::fmod(zc - 0.45 + 18.0, 18.0)};
        std::vector<PairForce> pairs = {{0, 1, {0, 0, 0.9}, {0, 0, Fz}, true}};
        for (bool point : {false, true}) {
            CoarseGrainer cg(only(true, true, true, false, point), dz, 10, box);
            const auto p = cg.compute(s, box, &pairs);
            const int k = static_cast<int>(std::lround(zc / cg.grid().spacing));
            const double expect = (point ? 1.0 : 0.85) * 0.9 * Fz / (A * dz);
            EXPECT_NEAR(p.field(F::sigma_zz)[k], expect, 1e-14) << zc << point;
            EXPECT_NEAR(p.field(F::sigma_xx)[k], 0.0, 1e-15);
            EXPECT_NEAR(p.field(F::pressure)[k], expect / 3, 1e-14);
            EXPECT_GT(p.field(F::pressure)[k], 0.0);  // compression is positive
        }
    }
    // Horizontal pair at one height: sigma_xx = l_x F_x h(z0; z) / (A dz), cohesive pull
    // (attractive force) gives tension (negative).
    ParticleState s;
    s.resize(2);
    s.x = {3.45, 2.55};
    s.y = {4.0, 4.0};
    s.z = {6.0, 6.0};
    std::vector<PairForce> pairs = {{0, 1, {0.9, 0, 0}, {-0.5, 0, 0}, false}};
    CoarseGrainer cg(only(false, false, true, false), dz, 10, box);
    const auto p = cg.compute(s, box, &pairs);
    const int k = static_cast<int>(std::lround(6.0 / cg.grid().spacing));
    EXPECT_NEAR(p.field(F::sigma_xx)[k], -0.45 / (A * dz), 1e-15);
    EXPECT_LT(p.field(F::pressure)[k], 0.0);
}

TEST(CoarseStress, RowUnderAKnownLoadCarriesFOverA) {
    // Periodic vertical chains (spacing a, every contact pushing with F): with the branch-line
    // weight Sum_c w_c(z0) = dz/a exactly, so sigma_zz = F/A at every point, whatever dz.
    const double a = 0.98, Fc = 3.0;
    const int P = 18, cols = 4;
    const auto box = make_box(6, 6, a * P);
    ParticleState s;
    s.resize(static_cast<std::size_t>(P * cols));
    std::vector<PairForce> pairs;
    for (int c = 0; c < cols; ++c)
        for (int p = 0; p < P; ++p) {
            const auto i = static_cast<std::uint32_t>(c * P + p);
            s.x[i] = 1.0 + 1.5 * c;
            s.y[i] = 2.0 + 0.7 * c;
            s.z[i] = a * p + 0.1;
            const auto above = static_cast<std::uint32_t>(c * P + (p + 1) % P);
            pairs.push_back({above, i, {0, 0, a}, {0, 0, Fc}, true});  // force on the upper one
        }
    for (double dz : {1.5, 1.1, 2.3}) {
        CoarseGrainer cg(only(false, false, true, false), dz, 10, box);
        const auto p = cg.compute(s, box, &pairs);
        for (double v : p.field(F::sigma_zz)) EXPECT_NEAR(v, cols * Fc / box.area(), 1e-12);
    }
}

TEST(CoarseStress, StaticColumnSatisfiesTheMomentumBalanceExactly) {
    // Periodic columns under gravity: contact p (between particle p and p+1 above) carries
    // F_p = F0 - p m g, so every particle p >= 1 is in equilibrium with its weight; particle 0
    // carries the support (P-1) m g (the body force closing the periodic balance). With the
    // line weight, sigma_zz(z_b) - sigma_zz(z_a) = Int_a^b b_z dz with the hat-smeared body
    // force density b_z = Sum_i h b_i/(A dz): the identity d_z sigma_zz = b_z, exact.
    const double a = 0.985, g = 1.0, F0 = 40.0;
    const int P = 18, cols = 3;
    const auto box = make_box(5, 5, a * P);
    ParticleState s;
    s.resize(static_cast<std::size_t>(P * cols));
    std::vector<PairForce> pairs;
    std::vector<double> body(s.size());
    for (int c = 0; c < cols; ++c)
        for (int p = 0; p < P; ++p) {
            const auto i = static_cast<std::uint32_t>(c * P + p);
            s.x[i] = 1.0 + 1.3 * c;
            s.y[i] = 1.5 + 1.1 * c;
            s.z[i] = a * p + 0.3;
            const auto above = static_cast<std::uint32_t>(c * P + (p + 1) % P);
            pairs.push_back({above, i, {0, 0, a}, {0, 0, F0 - p * m_p * g}, true});
            body[i] = p == 0 ? (P - 1) * m_p * g : -m_p * g;
        }
    for (bool point : {false, true}) {
        CoarseGrainer cg(only(false, false, true, false, point), 1.5, 10, box);
        const auto& gr = cg.grid();
        const auto prof = cg.compute(s, box, &pairs);
        const auto szz = prof.field(F::sigma_zz);
        double worst = 0.0;
        for (int k = 0; k < gr.points; ++k) {
            const int kb = (k + 1) % gr.points;
            const double za = gr.z(k), zb = za + gr.spacing;
            double impulse = 0.0;
            for (std::size_t i = 0; i < s.size(); ++i)
                impulse += body[i] * hat_integral(s.z[i], za, zb, gr.dz, box.L[2]);
            impulse /= box.area() * gr.dz;
            worst = std::max(worst, std::abs(szz[kb] - szz[k] - impulse));
        }
        if (!point) {
            EXPECT_LT(worst, 1e-12);
        } else {
            // The paper's point weighting is not a conservative discretisation: the balance
            // fails at the percent level of the jump per cell (shown, not required).
            EXPECT_GT(worst, 1e-4);
        }
    }
}

TEST(CoarseStress, StressWithoutPairForcesIsAnError) {
    const auto box = make_box(10, 10, 18);
    CoarseGrainer cg(only(false, false, true, false), 1.5, 10, box);
    EXPECT_THROW(cg.compute(random_state(10, box, 1), box, nullptr), bedwave::RunError);
}

TEST(CoarseSettings, ObservablesSelectFieldsAndBadNamesAreRejected) {
    bedwave::CoarseConfig c;
    c.observables = {"phi", "stress"};
    const auto s = CoarseSettings::from_config(c);
    EXPECT_TRUE(s.stress);
    EXPECT_FALSE(s.velocity || s.temperature || s.rdf);
    const auto m = s.mask(false);
    EXPECT_TRUE(m & field_bit(F::sigma_zz));
    EXPECT_FALSE(m & field_bit(F::T));
    c.observables = {"phi", "pressure"};
    EXPECT_THROW(CoarseSettings::from_config(c), bedwave::InputError);
    c.observables = {"phi"};
    c.stress_weighting = "midpoint";
    EXPECT_THROW(CoarseSettings::from_config(c), bedwave::InputError);
}
