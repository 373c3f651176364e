// Binary collisions against the closed forms of the contact law (SPEC 2.1, 7): restitution e
// and contact time t_c = pi/omega_d for the Hookean spring-dashpot, and the tangential law of
// an oblique impact (gross sliding, and the sticking limit).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "../unit/dem_test_util.hpp"

namespace bedwave::dem {
namespace {

struct CollisionOutcome {
    double e;          // -v_n(after)/v_n(before)
    double duration;   // contact duration, crossing times interpolated linearly
    double vt_after;   // relative tangential velocity of the centres (y) after
    double vn_change;  // change of the normal relative velocity
};

CollisionOutcome collide(const Scene& scene, double v_n, double v_t) {
    const double L = scene.box.size[0];
    // Start a few collision times before contact (the approach costs steps, not accuracy).
    // The y offset puts the line of centres on x at mid-contact, so the normal stays the x
    // axis to O(v_t t_c), which the oblique tests make small with a stiff spring.
    const double t_c = ContactParams::derive(scene.particles).t_collision;
    const double gap0 = 3.0 * v_n * t_c;
    const double dy = -v_t * (gap0 / v_n + 0.5 * t_c);
    Engine eng(scene, test::pair_state(L, gap0, v_n, v_t, dy));
    auto gap = [&] { return eng.state().x[1] - eng.state().x[0] - 1.0; };
    double t_in = -1, t_out = -1, g_prev = gap();
    for (long k = 0; k < 10000000 && t_out < 0; ++k) {
        eng.step(1);
        const double g = gap();
        const double t = eng.time();
        if (t_in < 0 && g < 0 && g_prev >= 0) t_in = t - eng.dt() * g / (g - g_prev);
        if (t_in >= 0 && g >= 0 && g_prev < 0) t_out = t - eng.dt() * g / (g - g_prev);
        g_prev = g;
    }
    const auto& s = eng.state();
    CollisionOutcome out;
    const double vn_after = s.vx[1] - s.vx[0];  // > 0 when separating
    out.e = vn_after / v_n;
    out.duration = t_out - t_in;
    out.vt_after = s.vy[1] - s.vy[0];
    out.vn_change = vn_after + v_n;
    return out;
}

TEST(DemBinaryCollision, RestitutionAndContactTimeMatchTheLinearLaw) {
    for (double k_n : {2e5, 2e8}) {
        for (double e : {0.5, 0.7, 0.9, 0.99, 1.0}) {
            Scene scene = test::dry_scene(10.0, e, 0.0, k_n);
            // dt = 1e-4 t_c: the half-step dashpot velocity is first order in dt, so e is
            // resolved to ~1e-4 here (the claimed 1e-3 tolerance has margin).
            scene.dem.dt_factor = 1e-4;
            const ContactParams cp = ContactParams::derive(scene.particles);
            const double v = 2.0;
            const CollisionOutcome c = collide(scene, v, 0.0);
            EXPECT_NEAR(c.e, e, 1e-3) << "k_n " << k_n << " e " << e;
            EXPECT_NEAR(c.duration / cp.t_collision, 1.0, 1e-3) << "k_n " << k_n << " e " << e;
        }
    }
}

TEST(DemBinaryCollision, ContactTimeFormula) {
    // t_c = pi / sqrt((k_n/m*) / (1 + 1/alpha^2)), alpha = pi/ln e (SPEC 2.1).
    const double k_n = 2e5, e = 0.9;
    const double alpha = kPi / std::log(e);
    const double expected = kPi / std::sqrt(k_n / kReducedMass / (1.0 + 1.0 / (alpha * alpha)));
    EXPECT_NEAR(collision_time(k_n, damping_for_restitution(k_n, e)) / expected, 1.0, 1e-12);
    EXPECT_EQ(damping_for_restitution(k_n, 1.0), 0.0);
}

TEST(DemBinaryCollision, SmallFrictionSlidesThroughout) {
    // Gross sliding: |F_t| = mu |F_n| during the whole contact, so the tangential impulse is
    // mu times the normal one. Per unit mass both act on the centres alike: dv_t = mu dv_n.
    const double mu = 0.05, v_n = 1.0, v_t = 2.0;
    // k_n = 2e8: the line of centres turns by v_t t_c ~ 2e-4 rad during the contact.
    Scene scene = test::dry_scene(10.0, 0.9, mu, 2e8);
    scene.dem.dt_factor = 1e-3;
    const CollisionOutcome c = collide(scene, v_n, v_t);
    const double dvt = v_t - c.vt_after;
    // The spring needs a few steps to reach the cap at the start: tolerance 1 %.
    EXPECT_NEAR(dvt / (mu * c.vn_change), 1.0, 1e-2);
}

TEST(DemBinaryCollision, StickingLimitOfTheTangentialSpring) {
    // With a Coulomb cap that never bites, the contact-point slip velocity obeys
    // dv_c/dt = -(7 k_t/m) xi (centres: 2/m, rotation of both spheres: r^2/(2I) = 5/m), so
    // v_c = v_t0 cos(omega_t t), omega_t = sqrt(7 k_t/m), and the centres' relative tangential
    // velocity changes by 2/7 of the change of v_c:
    //   v_t(end)/v_t0 = 1 - (2/7)(1 - cos(omega_t t_c)).
    // It equals 5/7 (the contact point rolls, v_c = 0 at separation) when omega_t t_c = pi/2;
    // for e = 1 and nu_P in [0, 0.5) this law has omega_t t_c between 1.63 pi and 1.73 pi.
    // Time-averaged over the tangential oscillation v_c is 0, so the mean centre velocity is
    // the rolling value 5/7 v_t0 (checked in the same run).
    const double v_n = 1.0, v_t = 0.5;
    Scene scene = test::dry_scene(10.0, 1.0, 1e6, 2e8);
    scene.dem.dt_factor = 1e-3;
    const ContactParams cp = ContactParams::derive(scene.particles);
    const CollisionOutcome c = collide(scene, v_n, v_t);
    const double omega_t = std::sqrt(7.0 * cp.k_t / kMass);
    const double expected = 1.0 - (2.0 / 7.0) * (1.0 - std::cos(omega_t * cp.t_collision));
    EXPECT_NEAR(c.vt_after / v_t, expected, 2e-3);
}

TEST(DemBinaryCollision, StuckContactRollsAtFiveSevenths) {
    // A contact held closed by cohesion (Bo = 10, at its equilibrium overlap, no normal motion)
    // with a Coulomb cap that never bites: the contact-point slip oscillates about zero,
    // v_c = v_t0 cos(omega_t t), so the centres' relative tangential velocity
    // v_t = v_t0 - (2/7)(v_t0 - v_c) averages to the rolling value 5/7 v_t0 (SPEC 7). Over ~25
    // tangential periods the mean of the cosine is below 1e-2, hence the 3e-3 tolerance.
    const double v_t0 = 1e-3;  // the line of centres turns by only ~1e-4 rad in the run
    Scene scene = test::dry_scene(10.0, 0.9, 1e6);
    scene.particles.bond_number = 10.0;
    scene.dem.dt_factor = 0.01;
    const ContactParams cp = ContactParams::derive(scene.particles);
    const double overlap = cp.cohesion_force / cp.k_n;
    Engine eng(scene, test::pair_state(10.0, -overlap, 0.0, v_t0));
    const double omega_t = std::sqrt(7.0 * cp.k_t / kMass);
    const long long steps = std::llround(25.0 * 2.0 * kPi / omega_t / eng.dt());
    double sum = 0.0;
    for (long long k = 0; k < steps; ++k) {
        eng.step(1);
        sum += eng.state().vy[1] - eng.state().vy[0];
    }
    std::printf("mean v_t / v_t0 = %.5f over %lld steps (5/7 = %.5f)\n",
                sum / static_cast<double>(steps) / v_t0, steps, 5.0 / 7.0);
    EXPECT_NEAR(sum / static_cast<double>(steps) / v_t0, 5.0 / 7.0, 3e-3);
    // Still in contact: the history was kept all along.
    EXPECT_LT(eng.state().x[1] - eng.state().x[0], 1.0);
}

}  // namespace
}  // namespace bedwave::dem
