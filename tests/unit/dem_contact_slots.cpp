// The contact law composed of slot models (dem/contact/) equals the fused evaluator it replaced,
// bit for bit, for every combination of today's models, and an engine runs the models its scene
// asked for.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <string>

#include "dem/contact/models.hpp"
#include "dem_test_util.hpp"

namespace bedwave::dem {
namespace {

// The fused evaluator before the slots (ContactEvaluator<bool Friction, bool Cohesion> of
// dem/contact_law.hpp), written out: the brute-force reference.
struct Branches {
    int contact = 0, open = 0, clamped = 0, sliding = 0, sticking = 0, cohesion_inside = 0,
        cohesion_beyond = 0;
};

template <bool Friction, bool Cohesion>
PairResult fused(const ContactParams& p, double dt, double rx, double ry, double rz, double r2,
                 double dvx, double dvy, double dvz, double wsx, double wsy, double wsz, double* xi,
                 Branches& b) {
    PairResult out{0, 0, 0, 0, 0, 0, 0, 0};
    const double r = std::sqrt(r2);
    const double inv_r = 1.0 / r;
    const double nx = rx * inv_r, ny = ry * inv_r, nz = rz * inv_r;
    const double overlap = 1.0 - r;
    out.overlap = overlap;
    double fn = 0.0;
    if (overlap > 0.0) {
        ++b.contact;
        const double vn = dvx * nx + dvy * ny + dvz * nz;
        double fc = p.k_n * overlap - p.gamma_n * vn;
        if (p.clamp_normal && fc < 0.0) {
            fc = 0.0;
            ++b.clamped;
        }
        out.f_contact_normal = fc;
        fn = fc;
        if constexpr (Friction) {
            const double h = 0.5 * r;
            const double cx = dvx - h * (wsy * nz - wsz * ny);
            const double cy = dvy - h * (wsz * nx - wsx * nz);
            const double cz = dvz - h * (wsx * ny - wsy * nx);
            const double cn = cx * nx + cy * ny + cz * nz;
            const double vtx = cx - cn * nx, vty = cy - cn * ny, vtz = cz - cn * nz;
            double x0 = xi[0] + vtx * dt, x1 = xi[1] + vty * dt, x2 = xi[2] + vtz * dt;
            const double xn = x0 * nx + x1 * ny + x2 * nz;
            x0 -= xn * nx;
            x1 -= xn * ny;
            x2 -= xn * nz;
            double ftx = -p.k_t * x0, fty = -p.k_t * x1, ftz = -p.k_t * x2;
            const double ft2 = ftx * ftx + fty * fty + ftz * ftz;
            const double cap = p.mu * std::fabs(fc);
            if (ft2 > cap * cap) {
                ++b.sliding;
                const double s = cap / std::sqrt(ft2);
                x0 *= s;
                x1 *= s;
                x2 *= s;
                ftx *= s;
                fty *= s;
                ftz *= s;
            } else {
                ++b.sticking;
            }
            xi[0] = x0;
            xi[1] = x1;
            xi[2] = x2;
            out.fx = ftx;
            out.fy = fty;
            out.fz = ftz;
            out.tx = -h * (ny * ftz - nz * fty);
            out.ty = -h * (nz * ftx - nx * ftz);
            out.tz = -h * (nx * fty - ny * ftx);
        }
    } else {
        ++b.open;
        if constexpr (Friction) xi[0] = xi[1] = xi[2] = 0.0;
    }
    if constexpr (Cohesion) {
        const double s = r - 1.0;
        double fcoh = p.cohesion_force;
        if (s > p.delta) {
            const double q = p.delta / s;
            fcoh *= q * q;
            ++b.cohesion_beyond;
        } else {
            ++b.cohesion_inside;
        }
        fn -= fcoh;
    }
    out.fx += fn * nx;
    out.fy += fn * ny;
    out.fz += fn * nz;
    return out;
}

ContactParams params(bool friction, bool cohesion, bool clamp) {
    ParticlesConfig c;
    c.restitution = 0.6;  // strong damping: the dashpot wins over the spring on separation
    c.friction = friction ? 0.3 : 0.0;
    c.bond_number = cohesion ? 20.0 : 0.0;
    c.min_separation = 2e-4;  // a cut-off range of 0.02 to sample
    c.clamp_normal = clamp;
    return ContactParams::derive(c);
}

// Random pairs across the interaction range (overlapping, cohesive gaps inside and beyond the
// minimum separation), random velocities and spins, and the scale of a history (1e-7 to 1e-2:
// from nothing to far beyond the Coulomb cap), for the tests below. The draws come in a fixed
// order from one stream, so a seed gives the same pairs in every test.
struct RandomPairs {
    struct Pair {
        double rx, ry, rz, r2, dvx, dvy, dvz, wsx, wsy, wsz, scale;
    };
    double r_max;
    std::mt19937_64 rng;
    std::uniform_real_distribution<double> u{-1.0, 1.0};
    std::normal_distribution<double> g{0.0, 1.0};
    // Without cohesion the pair loop skips r >= 1, but the evaluator must open xi there.
    RandomPairs(const ContactParams& p, unsigned seed)
        : r_max(std::max(p.cutoff(), 1.005)), rng(seed) {}
    Pair next() {
        Pair q;
        const double nx = g(rng), ny = g(rng), nz = g(rng);
        const double len = std::sqrt(nx * nx + ny * ny + nz * nz);
        const double r = 0.995 + (r_max - 0.995) * 0.5 * (1.0 + u(rng));
        q.rx = r * nx / len;
        q.ry = r * ny / len;
        q.rz = r * nz / len;
        q.r2 = q.rx * q.rx + q.ry * q.ry + q.rz * q.rz;
        const double v = 3.0 * std::fabs(g(rng));
        q.dvx = v * g(rng);
        q.dvy = v * g(rng);
        q.dvz = v * g(rng);
        q.wsx = 5.0 * g(rng);
        q.wsy = 5.0 * g(rng);
        q.wsz = 5.0 * g(rng);
        q.scale = std::pow(10.0, -7.0 + 5.0 * 0.5 * (1.0 + u(rng)));
        return q;
    }
};

// The composed evaluator E against the fused formulas on each of RandomPairs' pairs, with
// histories of its scale (zero for every fifth pair).
template <class E, bool Friction, bool Cohesion>
Branches expect_equal_to_fused(bool clamp, unsigned seed) {
    const ContactParams p = params(Friction, Cohesion, clamp);
    const double dt = 0.02 * p.t_collision;
    const E eval{p, dt};
    RandomPairs pairs(p, seed);
    auto& g = pairs.g;
    auto& rng = pairs.rng;
    Branches b;
    for (int k = 0; k < 20000; ++k) {
        const auto [rx, ry, rz, r2, dvx, dvy, dvz, wsx, wsy, wsz, scale] = pairs.next();
        double xi_a[3] = {0, 0, 0};
        if (k % 5 != 0)
            xi_a[0] = scale * g(rng), xi_a[1] = scale * g(rng), xi_a[2] = scale * g(rng);
        double xi_b[3] = {xi_a[0], xi_a[1], xi_a[2]};
        const PairResult want =
            fused<Friction, Cohesion>(p, dt, rx, ry, rz, r2, dvx, dvy, dvz, wsx, wsy, wsz, xi_a, b);
        const PairResult got =
            eval(rx, ry, rz, r2, dvx, dvy, dvz, wsx, wsy, wsz, E::kHistory ? xi_b : nullptr);
        const bool same = got.fx == want.fx && got.fy == want.fy && got.fz == want.fz &&
                          got.tx == want.tx && got.ty == want.ty && got.tz == want.tz &&
                          got.overlap == want.overlap &&
                          got.f_contact_normal == want.f_contact_normal && xi_b[0] == xi_a[0] &&
                          xi_b[1] == xi_a[1] && xi_b[2] == xi_a[2];
        if (!same) {  // the first pair that differs, field by field
            EXPECT_EQ(got.fx, want.fx) << k;
            EXPECT_EQ(got.fy, want.fy) << k;
            EXPECT_EQ(got.fz, want.fz) << k;
            EXPECT_EQ(got.tx, want.tx) << k;
            EXPECT_EQ(got.ty, want.ty) << k;
            EXPECT_EQ(got.tz, want.tz) << k;
            EXPECT_EQ(got.overlap, want.overlap) << k;
            EXPECT_EQ(got.f_contact_normal, want.f_contact_normal) << k;
            for (int a = 0; a < 3; ++a) EXPECT_EQ(xi_b[a], xi_a[a]) << k;
            break;
        }
    }
    return b;
}

// Every combination of the slot lists that the fused evaluator had an equivalent for.
TEST(DemContactSlots, ComposedEvaluatorEqualsTheFusedOneBitForBit) {
    int combinations = 0;
    for_each_model(NormalModels{}, [&]<class N>() {
        for_each_model(DampingModels{}, [&]<class D>() {
            for_each_model(TangentialModels{}, [&]<class T>() {
                for_each_model(CohesionModels{}, [&]<class C>() {
                    using E = ContactEvaluator<N, D, T, C>;
                    constexpr bool friction = T::kName == CundallStrackTangential::kName;
                    constexpr bool cohesion = C::kName == HamakerCohesion::kName;
                    if constexpr (N::kName != HookeNormal::kName ||
                                  D::kName != LinearDamping::kName) {
                        return;  // no fused equivalent: tested in its own file
                    }
                    for (bool clamp : {false, true}) {
                        SCOPED_TRACE(std::string(T::kName) + " / " + std::string(C::kName) +
                                     (clamp ? " / clamped" : ""));
                        const unsigned seed = 11u + 2u * combinations + (clamp ? 1u : 0u);
                        const Branches b =
                            expect_equal_to_fused<E, friction, cohesion>(clamp, seed);
                        // Every branch of the law was taken (the comparison means something).
                        EXPECT_GT(b.contact, 1000);
                        EXPECT_GT(b.open, 1000);
                        if (clamp) {
                            EXPECT_GT(b.clamped, 100);
                        } else {
                            EXPECT_EQ(b.clamped, 0);
                        }
                        if (friction) {
                            EXPECT_GT(b.sliding, 100);
                            EXPECT_GT(b.sticking, 100);
                        }
                        if (cohesion) {
                            EXPECT_GT(b.cohesion_inside, 100);
                            EXPECT_GT(b.cohesion_beyond, 1000);
                        }
                    }
                    ++combinations;
                });
            });
        });
    });
    EXPECT_EQ(combinations, 4);  // none of today's models was dropped from its list
}

TEST(DemContactSlots, SceneGetsTheModelsItAskedFor) {
    for (double mu : {0.0, 0.2}) {
        for (double bo : {0.0, 5.0}) {
            Scene scene = test::dry_scene(8.0, 0.9, mu);
            scene.particles.bond_number = bo;
            scene.box.phi_avg = 0.45;
            scene.dem.initial_temperature = 1.0;
            const ContactModels want{"hooke", "linear", mu > 0.0 ? "cundall-strack" : "none",
                                     bo > 0.0 ? "hamaker" : "none"};
            EXPECT_EQ(choose_contact_models(ContactParams::derive(scene.particles)), want);
            Engine eng(scene);
            // The names of the evaluator type the step loop was instantiated with.
            const ContactModels& got = eng.contact_models();
            EXPECT_EQ(got.normal, want.normal);
            EXPECT_EQ(got.damping, want.damping);
            EXPECT_EQ(got.tangential, want.tangential);
            EXPECT_EQ(got.cohesion, want.cohesion);
            // And it behaves as that law: history and spin only with the tangential spring.
            eng.step(200);
            const auto& s = eng.state();
            double w2 = 0.0;
            for (std::size_t p = 0; p < s.size(); ++p)
                w2 += s.wx[p] * s.wx[p] + s.wy[p] * s.wy[p] + s.wz[p] * s.wz[p];
            EXPECT_EQ(!eng.contacts().history_entries().empty(), mu > 0.0) << mu << " " << bo;
            EXPECT_EQ(w2 > 0.0, mu > 0.0) << mu << " " << bo;
        }
    }
}

TEST(DemContactSlots, UnknownModelNameIsRefused) {
    EXPECT_THROW(with_model(NormalModels{}, "hertz", []<class M>() {}), std::logic_error);
    std::map<std::string, int> seen;
    with_model(TangentialModels{}, "cundall-strack",
               [&]<class M>() { ++seen[std::string(M::kName)]; });
    EXPECT_EQ(seen, (std::map<std::string, int>{{"cundall-strack", 1}}));
}

}  // namespace
}  // namespace bedwave::dem

namespace bedwave::dem {
namespace {

// What the pair loop's single evaluation per pair rests on (dem/engine.cpp, ContactList::mirror):
// evaluating (j, i) (r, dv and xi negated, w_i + w_j the same) gives exactly the negated force,
// the same torque and the negated history, bit for bit, on random pairs across every branch.
template <class E>
void expect_antisymmetric(const ContactParams& p, unsigned seed) {
    const double dt = 0.02 * p.t_collision;
    const E eval{p, dt};
    RandomPairs pairs(p, seed);
    auto& g = pairs.g;
    auto& rng = pairs.rng;
    int differ = 0;
    for (int k = 0; k < 20000; ++k) {
        const auto [rx, ry, rz, r2, dvx, dvy, dvz, wsx, wsy, wsz, scale] = pairs.next();
        double xi_ij[3] = {scale * g(rng), scale * g(rng), scale * g(rng)};
        double xi_ji[3] = {-xi_ij[0], -xi_ij[1], -xi_ij[2]};
        const PairResult a =
            eval(rx, ry, rz, r2, dvx, dvy, dvz, wsx, wsy, wsz, E::kHistory ? xi_ij : nullptr);
        // The reversed pair: r_j - r_i = -(r_i - r_j) exactly, likewise the velocities.
        const PairResult b =
            eval(-rx, -ry, -rz, r2, -dvx, -dvy, -dvz, wsx, wsy, wsz, E::kHistory ? xi_ji : nullptr);
        const bool same = b.fx == -a.fx && b.fy == -a.fy && b.fz == -a.fz && b.tx == a.tx &&
                          b.ty == a.ty && b.tz == a.tz && b.overlap == a.overlap &&
                          (!E::kHistory || (xi_ji[0] == -xi_ij[0] && xi_ji[1] == -xi_ij[1] &&
                                            xi_ji[2] == -xi_ij[2]));
        if (!same && ++differ <= 3) {
            EXPECT_EQ(b.fx, -a.fx) << k;
            EXPECT_EQ(b.tx, a.tx) << k;
            EXPECT_EQ(xi_ji[0], -xi_ij[0]) << k;
        }
    }
    EXPECT_EQ(differ, 0);
}

}  // namespace

TEST(DemContactSlots, EveryEvaluatorIsExactlyAntisymmetric) {
    int combinations = 0;
    for_each_model(NormalModels{}, [&]<class N>() {
        for_each_model(DampingModels{}, [&]<class D>() {
            for_each_model(TangentialModels{}, [&]<class T>() {
                for_each_model(CohesionModels{}, [&]<class C>() {
                    using E = ContactEvaluator<N, D, T, C>;
                    constexpr bool friction = T::kName == CundallStrackTangential::kName;
                    constexpr bool cohesion = C::kName == HamakerCohesion::kName;
                    for (bool clamp : {false, true}) {
                        SCOPED_TRACE(std::string(N::kName) + " / " + std::string(D::kName) + " / " +
                                     std::string(T::kName) + " / " + std::string(C::kName) +
                                     (clamp ? " / clamped" : ""));
                        expect_antisymmetric<E>(params(friction, cohesion, clamp),
                                                101u + 2u * combinations + (clamp ? 1u : 0u));
                    }
                    ++combinations;
                });
            });
        });
    });
    EXPECT_GE(combinations, 4);
}

}  // namespace bedwave::dem
