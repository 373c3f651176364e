// Units: dimensional <-> dimensionless groups (SPEC section 1, paper Sec. Nondimensionalization)
// and the collision time in seconds against the paper's own numbers.
#include <gtest/gtest.h>

#include <cmath>

#include "core/errors.hpp"
#include "core/units.hpp"

namespace u = bedwave::units;

namespace {

constexpr double kPi = 3.14159265358979323846;

// A glass-bead-like particle: d_p found below from the paper's t_c, rho_s = 2500 kg/m^3 (its
// value does not enter t_c at fixed dimensionless k_n, only the dimensional k_n), air.
constexpr double kRhoS = 2500.0;
constexpr double kMuG = 1.8e-5;
constexpr double kG = 9.81;

// Independent re-implementation of t_c* (SPEC 2.1) from the damping coefficient, i.e. the
// first form omega_d = sqrt(k/m* - (gamma_n/(2 m*))^2), not the alpha form the code uses.
double tc_star_from_gamma(double k, double e) {
    const double m_eff = kPi / 12.0;
    const double le = std::log(e);
    const double gamma_n = 2.0 * std::sqrt(m_eff * k) * (-le) / std::sqrt(kPi * kPi + le * le);
    const double w = std::sqrt(k / m_eff - std::pow(gamma_n / (2.0 * m_eff), 2));
    return kPi / w;
}

// The d_p for which the contact time at k_n* = 2e5, e = 0.9 is the paper's 8.2e-6 s:
// t_c = t_c* sqrt(d_p/g)  =>  d_p = g (8.2e-6 / t_c*)^2.
double paper_d_p() {
    const double tc_star = u::collision_time(2e5, 0.9);
    return kG * std::pow(8.2e-6 / tc_star, 2);
}

}  // namespace

TEST(Units, CollisionTimeMatchesDampingForm) {
    for (double k : {1e3, 2e5, 2e8}) {
        for (double e : {0.3, 0.7, 0.9, 0.99}) {
            EXPECT_NEAR(u::collision_time(k, e), tc_star_from_gamma(k, e),
                        1e-12 * tc_star_from_gamma(k, e));
        }
    }
    // e = 1: undamped half period pi sqrt(m*/k).
    EXPECT_NEAR(u::collision_time(2e5, 1.0), kPi * std::sqrt(kPi / 12.0 / 2e5), 1e-15);
}

TEST(Units, PaperCollisionTimesInSeconds) {
    const double d_p = paper_d_p();
    // The paper's particles are "~50 um" (SPEC 2.2): the t_c quoted pins d_p = 51.0 um
    // (t_c* = 3.5964e-3, d_p = g (8.2e-6/t_c*)^2 = 5.09999e-5 m).
    EXPECT_NEAR(d_p, 51.0e-6, 0.05e-6);

    u::Dimensional soft{d_p, kRhoS, kMuG, 0.0, 0.0, 0.4e-9, kG};
    soft.k_n = 2e5 * kRhoS * kG * d_p * d_p;  // k_n* = 2e5
    EXPECT_NEAR(u::collision_time_seconds(soft, 0.9), 8.2e-6, 1e-12);

    // Same particle with k_n* = 2e8: the paper quotes 2.6e-7 s (two significant figures, so
    // the check is to half a unit in the last printed digit: |t - 2.6e-7| < 0.05e-7).
    u::Dimensional stiff = soft;
    stiff.k_n = 2e8 * kRhoS * kG * d_p * d_p;
    const double t_stiff = u::collision_time_seconds(stiff, 0.9);
    EXPECT_NEAR(t_stiff, 2.6e-7, 0.05e-7);
    // Exactly sqrt(1000) shorter: t_c scales with k_n^(-1/2).
    EXPECT_NEAR(8.2e-6 / t_stiff, std::sqrt(1000.0), 1e-9);
}

TEST(Units, ForwardGroupsByHand) {
    const double d_p = 50e-6, rho = 2500.0, mu = 1.8e-5, g = 9.81;
    const double A = 1e-19, ds = 0.4e-9;
    const double kn = 1.2;  // N/m
    const u::Dimensionless q = u::to_dimensionless({d_p, rho, mu, kn, A, ds, g});
    EXPECT_NEAR(q.stiffness, kn / (rho * g * d_p * d_p), 1e-12 * q.stiffness);
    EXPECT_NEAR(q.stokes, rho * std::sqrt(g) * std::pow(d_p, 1.5) / mu, 1e-12 * q.stokes);
    EXPECT_NEAR(q.min_separation, 8e-6, 1e-18);  // SPEC default: 0.4 nm / 50 um
    // Bo: van der Waals force at contact A r/(12 delta*^2), r = d_p/2, over the weight.
    const double f_vdw = A * (d_p / 2.0) / (12.0 * ds * ds);
    const double weight = rho * g * kPi * d_p * d_p * d_p / 6.0;
    EXPECT_NEAR(q.bond_number, f_vdw / weight, 1e-12 * q.bond_number);
}

TEST(Units, Scales) {
    const u::Scales s = u::scales(50e-6, 2500.0, 9.81);
    EXPECT_DOUBLE_EQ(s.time * s.velocity, s.length);
    EXPECT_DOUBLE_EQ(s.velocity * s.velocity, s.temperature);
    EXPECT_NEAR(s.stress, s.density * s.temperature, 1e-12 * s.stress);
    EXPECT_NEAR(s.force, s.stress * s.length * s.length, 1e-12 * s.force);
    EXPECT_NEAR(s.stiffness, s.force / s.length, 1e-12 * s.stiffness);
    EXPECT_NEAR(s.viscosity, s.stress * s.time, 1e-12 * s.viscosity);
    EXPECT_NEAR(s.drag, s.density / s.time, 1e-12 * s.drag);
    EXPECT_NEAR(s.mass, s.force / 9.81, 1e-12 * s.mass);
}

TEST(Units, RoundTripDimensionalFirst) {
    for (double d_p : {20e-6, 51.0e-6, 1e-3}) {
        for (double A : {0.0, 4.2e-20, 1e-18}) {
            const u::Dimensional d{d_p, 1800.0, 1.8e-5, 0.73, A, 0.4e-9, 9.81};
            const u::Dimensional back =
                u::to_dimensional(u::to_dimensionless(d), d_p, 1800.0, 9.81);
            EXPECT_NEAR(back.k_n, d.k_n, 1e-12 * d.k_n);
            EXPECT_NEAR(back.mu_g, d.mu_g, 1e-12 * d.mu_g);
            EXPECT_NEAR(back.delta_star, d.delta_star, 1e-12 * d.delta_star);
            EXPECT_NEAR(back.hamaker, d.hamaker, 1e-12 * d.hamaker + 1e-300);
            EXPECT_EQ(back.d_p, d.d_p);
            EXPECT_EQ(back.rho_s, d.rho_s);
            EXPECT_EQ(back.g, d.g);
        }
    }
}

TEST(Units, RoundTripDimensionlessFirst) {
    // The paper's scene groups (k_n 2e5 and 2e8, St 55/28/14, Bo 0/1/2/8).
    for (double k : {2e5, 2e8}) {
        for (double st : {14.0, 28.0, 55.0}) {
            for (double bo : {0.0, 1.0, 2.0, 8.0}) {
                const u::Dimensionless q{k, st, bo, 8e-6};
                const u::Dimensionless back =
                    u::to_dimensionless(u::to_dimensional(q, 51.0e-6, 2500.0));
                EXPECT_NEAR(back.stiffness, k, 1e-12 * k);
                EXPECT_NEAR(back.stokes, st, 1e-12 * st);
                EXPECT_NEAR(back.bond_number, bo, 1e-12 * bo);
                EXPECT_NEAR(back.min_separation, 8e-6, 1e-12 * 8e-6);
            }
        }
    }
}

TEST(Units, BadInputNamesTheField) {
    u::Dimensional d{50e-6, 2500.0, 1.8e-5, 1.0, 0.0, 0.4e-9, 9.81};
    d.mu_g = 0.0;
    try {
        u::to_dimensionless(d);
        FAIL() << "mu_g = 0 accepted";
    } catch (const bedwave::InputError& e) {
        EXPECT_EQ(e.key(), "mu_g");
    }
    d.mu_g = 1.8e-5;
    d.hamaker = -1e-20;
    EXPECT_THROW(u::to_dimensionless(d), bedwave::InputError);
    d.hamaker = 0.0;
    d.d_p = std::nan("");
    EXPECT_THROW(u::to_dimensionless(d), bedwave::InputError);
    EXPECT_THROW(u::collision_time(2e5, 0.0), bedwave::InputError);
    EXPECT_THROW(u::collision_time(2e5, 1.1), bedwave::InputError);
    EXPECT_THROW(u::collision_time(-1.0, 0.9), bedwave::InputError);
    EXPECT_THROW(u::to_dimensional({2e5, 0.0, 0.0, 8e-6}, 50e-6, 2500.0), bedwave::InputError);
}

// Cohesion inputs are needed only for a Bond number (issue 12: `bedwave units` without
// --hamaker/--delta-star used to fail on delta_star = 0).
TEST(Units, CohesionInputsAreOptional) {
    u::Dimensional d{50e-6, 2500.0, 1.8e-5, 1.0, 0.0, 0.0, 9.81};
    const u::Dimensionless q = u::to_dimensionless(d);
    EXPECT_EQ(q.bond_number, 0.0);
    EXPECT_TRUE(std::isnan(q.min_separation));
    EXPECT_GT(q.stokes, 0.0);
    d.hamaker = 1e-20;  // A without delta*: refused, naming delta_star
    try {
        u::to_dimensionless(d);
        FAIL() << "hamaker without delta_star accepted";
    } catch (const bedwave::InputError& e) {
        EXPECT_EQ(e.key(), "delta_star");
    }
    d.hamaker = 0.0;
    d.delta_star = 0.4e-9;  // delta* alone: delta, Bo = 0
    EXPECT_NEAR(u::to_dimensionless(d).min_separation, 8e-6, 1e-18);
    EXPECT_EQ(u::to_dimensionless(d).bond_number, 0.0);
}
