// Unit tests of the two-fluid model's pointwise physics (model.hpp) and its finite-volume
// semi-discretisation (discretisation.hpp): steady uniform state, discrete conservation,
// exact derivatives against finite differences, and the Jacobian pattern / colouring that
// the implicit integrators rely on.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>
#include <vector>

#include "continuum/discretisation.hpp"
#include "continuum/model.hpp"
#include "core/errors.hpp"
#include "core/scene.hpp"
#include "tests/unit/continuum_test_util.hpp"

using namespace bedwave;
using namespace bedwave::continuum;

namespace {

TfmParams isothermal_params() {
    return test::isothermal(0.44, 1e-3, closures::G0Kind::LunSavage, 5.0);
}

TfmParams ktgm_params() {
    TfmParams p = isothermal_params();
    p.model = TfmModel::Ktgm;
    return p;
}

// A smooth, non-uniform state with mean phi exactly phi_avg.
std::vector<double> wavy_state(const FiniteVolume1D& fv, double amp) {
    const int n = fv.cells();
    const double L = fv.params().length;
    std::vector<double> phi(n), v(n), T(n);
    double mean = 0.0;
    for (int i = 0; i < n; ++i) {
        const double x = 2.0 * closures::kPi * fv.z(i) / L;
        phi[i] = fv.params().phi_avg * (1.0 + amp * std::cos(x) + 0.3 * amp * std::sin(3 * x));
        v[i] = 0.2 * std::sin(x + 0.4);
        T[i] = 0.02 * (1.0 + 0.5 * std::cos(2 * x));
        mean += phi[i] / n;
    }
    for (double& x : phi) x += fv.params().phi_avg - mean;
    return fv.pack(phi, v, fv.params().isothermal() ? std::vector<double>{} : T);
}

}  // namespace

TEST(ContinuumModel, UniformStateIsSteadyInBothFrames) {
    for (const TfmParams& p : {isothermal_params(), ktgm_params()}) {
        FiniteVolume1D fv(p, 40);
        const int n = fv.cells();
        std::vector<double> phi(n, p.phi_avg), v(n, 0.0), T(n, 0.05);
        const auto u = fv.pack(phi, v, p.isothermal() ? std::vector<double>{} : T);
        const double j = fv.solve_j(u.data());
        // The uniform flux carries the weight: q j0 = g phi (closed form of SPEC 4).
        EXPECT_NEAR(j, uniform_flux(p, p.phi_avg), 1e-14);
        std::vector<double> r(fv.size());
        for (double c : {0.0, 0.7}) {
            fv.rhs(u.data(), j, c, r.data());
            for (int k = 0; k < fv.size(); ++k) {
                if (k % fv.nvar() == 2) continue;  // energy: T = 0.05 is not the balance root
                EXPECT_NEAR(r[k], 0.0, 1e-13) << "row " << k << " c = " << c;
            }
        }
    }
}

TEST(ContinuumModel, DiscreteMassAndMomentumBalanceToRoundOff) {
    for (const TfmParams& p : {isothermal_params(), ktgm_params()}) {
        FiniteVolume1D fv(p, 64);
        const auto u = wavy_state(fv, 0.1);
        const double j = fv.solve_j(u.data());
        EXPECT_NEAR(fv.constraint(u.data(), j), 0.0, 1e-13);
        std::vector<double> r(fv.size());
        fv.rhs(u.data(), j, 0.3, r.data());
        double dmass = 0.0, dmom = 0.0;
        for (int i = 0; i < fv.cells(); ++i) {
            dmass += r[i * fv.nvar()] * fv.dz();
            dmom += r[i * fv.nvar() + 1] * fv.dz();
        }
        // Fluxes telescope: d/dt Int phi = 0 exactly. Sources: Int [q (j - v) - g phi] dz =
        // g phi_avg L - g Int phi = 0, and the moving-frame term c d_z(phi v) telescopes too.
        EXPECT_NEAR(dmass, 0.0, 1e-14);
        EXPECT_NEAR(dmom, 0.0, 1e-13);
        // A non-conservative change of the weight breaks it: the test can fail.
        std::vector<double> u2 = u;
        u2[0] += 1e-3;
        fv.rhs(u2.data(), fv.solve_j(u2.data()), 0.0, r.data());
        double dmom2 = 0.0;
        for (int i = 0; i < fv.cells(); ++i) dmom2 += r[i * fv.nvar() + 1] * fv.dz();
        EXPECT_NEAR(dmom2, -p.gravity * 1e-3 * fv.dz(), 1e-12);
    }
}

TEST(ContinuumModel, ConstraintAndJDerivativesMatchFiniteDifferences) {
    const TfmParams p = ktgm_params();
    FiniteVolume1D fv(p, 20);
    auto u = wavy_state(fv, 0.1);
    const double j = fv.solve_j(u.data()) * 1.05;  // off the constraint: slip nonzero
    std::vector<double> dg(fv.size());
    fv.constraint_gradient(u.data(), j, dg.data());
    for (int k = 0; k < fv.size(); ++k) {
        const double h = 1e-6 * std::max(1e-3, std::abs(u[k]));
        auto up = u, um = u;
        up[k] += h;
        um[k] -= h;
        const double fd = (fv.constraint(up.data(), j) - fv.constraint(um.data(), j)) / (2 * h);
        EXPECT_NEAR(dg[k], fd, 1e-6 * (1.0 + std::abs(fd))) << k;
    }
    EXPECT_NEAR(fv.constraint_dj(u.data()),
                (fv.constraint(u.data(), j + 1e-4) - fv.constraint(u.data(), j - 1e-4)) / 2e-4,
                1e-8);
    std::vector<double> col(fv.size()), rp(fv.size()), rm(fv.size());
    fv.rhs_dj(u.data(), j, col.data());
    const double h = 1e-6;
    fv.rhs(u.data(), j + h, 0.0, rp.data());
    fv.rhs(u.data(), j - h, 0.0, rm.data());
    for (int k = 0; k < fv.size(); ++k) {
        const double fd = (rp[k] - rm[k]) / (2 * h);
        EXPECT_NEAR(col[k], fd, 1e-6 * (1.0 + std::abs(fd))) << k;
    }
}

TEST(ContinuumModel, JacobianPatternCoversEveryDependenceAndColouringIsValid) {
    for (int cells : {20, 23}) {  // 23: the ring does not split into 5-cell colours evenly
        const TfmParams p = ktgm_params();
        FiniteVolume1D fv(p, cells);
        auto u = wavy_state(fv, 0.2);
        const double j = fv.solve_j(u.data());
        const auto pattern = fv.jacobian_pattern();
        std::set<std::pair<int, int>> nz(pattern.begin(), pattern.end());
        std::vector<double> r0(fv.size()), r1(fv.size());
        fv.rhs(u.data(), j, 0.1, r0.data());
        for (int col = 0; col < fv.size(); ++col) {
            auto up = u;
            up[col] *= 1.0 + 1e-4;
            fv.rhs(up.data(), j, 0.1, r1.data());
            for (int row = 0; row < fv.size(); ++row) {
                if (r1[row] != r0[row]) {
                    EXPECT_TRUE(nz.count({row, col})) << row << "," << col;
                }
            }
        }
        int nc = 0;
        const auto colour = fv.jacobian_colouring(&nc);
        EXPECT_GE(nc, 5 * fv.nvar());
        EXPECT_LE(nc, 8 * fv.nvar());
        if (cells % 5 == 0) {
            EXPECT_EQ(nc, 5 * fv.nvar());
        }
        // Structurally orthogonal: no row has two columns of the same colour.
        std::set<std::pair<int, int>> row_colour;
        for (const auto& [row, col] : pattern) {
            EXPECT_TRUE(row_colour.insert({row, colour[col]}).second)
                << "row " << row << " colour " << colour[col];
        }
    }
}

TEST(ContinuumModel, DomainIsCheckedWithACause) {
    const TfmParams p = ktgm_params();
    EXPECT_THROW(check_state(p, 0.0, 0.1, 3), closures::DomainError);
    try {
        check_state(p, 0.64, 0.1, 7);
        FAIL() << "phi above phi_max accepted";
    } catch (const closures::DomainError& e) {
        EXPECT_NE(std::string(e.what()).find("phi_max"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("cell 7"), std::string::npos) << e.what();
    }
    EXPECT_THROW(check_state(p, 0.4, -1e-9, 0), closures::DomainError);
    EXPECT_NO_THROW(check_state(isothermal_params(), 0.4, -1.0, 0));  // T unused there
}

TEST(ContinuumModel, FromSceneMapsKeysAndNamesBadOnes) {
    Scene s;
    s.box.phi_avg = 0.5;
    s.box.size = {10, 10, 24};
    s.box.gravity = 0.5;
    s.gas.stokes = 28;
    s.particles.restitution = 0.8;
    s.tfm.model = "isothermal";
    s.tfm.temperature = 0.02;
    s.tfm.g0 = "bagnold";
    const TfmParams p = TfmParams::from_scene(s);
    EXPECT_EQ(p.model, TfmModel::Isothermal);
    EXPECT_EQ(p.nvar(), 2);
    EXPECT_DOUBLE_EQ(p.length, 24);
    EXPECT_DOUBLE_EQ(p.gravity, 0.5);
    EXPECT_DOUBLE_EQ(p.stokes, 28);
    EXPECT_DOUBLE_EQ(p.ktgm.restitution, 0.8);
    EXPECT_EQ(p.ktgm.g0, closures::G0Kind::Bagnold);
    EXPECT_DOUBLE_EQ(p.T_iso, 0.02);

    auto key_of = [](Scene sc) {
        try {
            TfmParams::from_scene(sc);
        } catch (const InputError& e) {
            return e.key();
        }
        return std::string("none");
    };
    Scene bad = s;
    bad.box.phi_avg = 0.63;
    EXPECT_EQ(key_of(bad), "box.phi_avg");
    bad = s;
    bad.tfm.g0 = "nope";
    EXPECT_EQ(key_of(bad), "tfm.g0");
    bad = s;
    bad.tfm.model = "euler";
    EXPECT_EQ(key_of(bad), "tfm.model");
    bad = s;
    bad.tfm.temperature = 0.0;
    EXPECT_EQ(key_of(bad), "tfm.temperature");
    EXPECT_THROW(FiniteVolume1D(p, 4), InputError);
}

TEST(ContinuumModel, SoundSpeedMatchesClosedFormIsothermal) {
    // Isothermal: c_s^2 = dp/dphi, checked by central differences of p_s.
    const TfmParams p = isothermal_params();
    const double phi = 0.44, T = p.T_iso, h = 1e-6;
    const double fd = (solid_pressure(p, phi + h, T) - solid_pressure(p, phi - h, T)) / (2 * h);
    EXPECT_NEAR(sound_speed_squared(p, phi, T), fd, 1e-8);
    // ktgm adds (2/3) p dp/dT / phi^2 = (2/3) p^2 / (T phi^2) (p is linear in T).
    const TfmParams k = ktgm_params();
    const double ps = solid_pressure(k, phi, T);
    EXPECT_NEAR(sound_speed_squared(k, phi, T), fd + (2.0 / 3.0) * ps * ps / (T * phi * phi), 1e-8);
}
