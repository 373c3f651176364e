// Van der Waals cohesion (SPEC 2.2): the force-gap curve of the evaluator, the cut-off at
// s_cut = 100 delta in the engine, and sticking below the rebound threshold.
#include <gtest/gtest.h>

#include <cmath>

#include "dem/contact/models.hpp"
#include "dem_test_util.hpp"

namespace bedwave::dem {
namespace {

ParticlesConfig cohesive(double bo) {
    ParticlesConfig p;
    p.bond_number = bo;
    p.friction = 0.0;
    return p;
}

// Normal force on i (positive = repulsive) at centre distance r along x, at rest.
double normal_force(const ContactParams& cp, double r) {
    const ContactEvaluator<HookeNormal, LinearDamping, NoTangential, HamakerCohesion> ev{cp, 1e-6};
    return ev(r, 0, 0, r * r, 0, 0, 0, 0, 0, 0, nullptr).fx;
}

TEST(DemCohesion, ForceGapCurve) {
    const ContactParams cp = ContactParams::derive(cohesive(2.0));
    const double fmax = 2.0 * kPi / 6.0, delta = cp.delta;
    EXPECT_DOUBLE_EQ(cp.s_cut, 100.0 * delta);
    EXPECT_DOUBLE_EQ(cp.cutoff(), 1.0 + 100.0 * delta);
    // Inside the minimum separation (and while overlapping, on top of the spring): Bo pi/6.
    EXPECT_NEAR(normal_force(cp, 1.0 + 0.5 * delta), -fmax, 1e-12);
    const double ov = 1e-4;
    EXPECT_NEAR(normal_force(cp, 1.0 - ov), cp.k_n * ov - fmax, 1e-9);
    // Beyond: Bo pi/6 (delta/s)^2.
    for (double s_over_delta : {1.0, 2.0, 10.0, 99.0}) {
        const double s = s_over_delta * delta;
        EXPECT_NEAR(normal_force(cp, 1.0 + s) / (-fmax / (s_over_delta * s_over_delta)), 1.0, 1e-9);
    }
    // At the cut-off the force has fallen to 1e-4 of the contact value.
    EXPECT_NEAR(normal_force(cp, 1.0 + cp.s_cut) / -fmax, 1e-4, 1e-12);
    // Bo = 0: no extra range at all.
    EXPECT_EQ(ContactParams::derive(cohesive(0.0)).cutoff(), 1.0);
}

TEST(DemCohesion, EngineAppliesTheForceUpToTheCutOffOnly) {
    for (double gap_over_cut : {0.5, 1.5}) {
        Scene scene = test::dry_scene(8.0, 0.9, 0.0);
        scene.particles.bond_number = 5.0;
        const ContactParams cp = ContactParams::derive(scene.particles);
        const double gap = gap_over_cut * cp.s_cut;
        Engine eng(scene, test::pair_state(8.0, gap, 0.0, 0.0));
        eng.step(1);
        // Velocity Verlet from rest: v(dt) = (F(0) + F(dt)) dt / (2m) ~ F dt / m.
        const double dv = eng.state().vx[0];
        if (gap_over_cut < 1.0) {
            const double f = 5.0 * kMass * std::pow(cp.delta / gap, 2);
            EXPECT_NEAR(dv / (f * eng.dt() / kMass), 1.0, 1e-6);
        } else {
            EXPECT_EQ(dv, 0.0);
        }
    }
}

// Final centre gap of a head-on collision with cohesion.
double final_gap(double bo, double v_n) {
    Scene scene = test::dry_scene(8.0, 0.9, 0.0);
    scene.particles.bond_number = bo;
    scene.dem.dt_factor = 0.01;
    Engine eng(scene, test::pair_state(8.0, 1e-4, v_n, 0.0));
    eng.step(static_cast<long long>(0.3 / eng.dt()));  // ~80 contact times
    return eng.state().x[1] - eng.state().x[0] - 1.0;
}

TEST(DemCohesion, SlowPairSticksFastPairRebounds) {
    // Rebound needs (1/2) m* (e v)^2 > W = Int F_c ds ~ 2 Bo (pi/6) delta, i.e. v > ~0.09 for
    // Bo = 100 and e = 0.9 (SPEC 2.2 defaults: delta = 8e-6).
    const double bo = 100.0;
    const ContactParams cp = ContactParams::derive(cohesive(bo));
    EXPECT_LT(final_gap(bo, 0.02), cp.delta);   // stuck in contact
    EXPECT_GT(final_gap(bo, 0.5), cp.s_cut);    // rebounded and left
    EXPECT_GT(final_gap(0.0, 0.02), cp.s_cut);  // without cohesion the slow pair rebounds too
}

}  // namespace
}  // namespace bedwave::dem
