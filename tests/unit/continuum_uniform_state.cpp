// Uniform state of the two-fluid model (SPEC 4): j0 formula, the ktgm temperature balance and
// the cold state without gas production.
#include <gtest/gtest.h>

#include <cmath>

#include "closures/ktgm.hpp"
#include "continuum/model.hpp"
#include "continuum/uniform.hpp"

using namespace bedwave;
using namespace bedwave::continuum;

namespace {
TfmParams ktgm_params(double phi, closures::G0Kind g0) {
    TfmParams p;
    p.model = TfmModel::Ktgm;
    p.phi_avg = phi;
    p.stokes = 55.0;
    p.ktgm.restitution = 0.9;
    p.ktgm.g0 = g0;
    return p;
}
}  // namespace

TEST(UniformState, FluxCarriesTheWeight) {
    for (double phi : {0.1, 0.36, 0.44, 0.58}) {
        TfmParams p = ktgm_params(phi, closures::G0Kind::LunSavage);
        const UniformState u = uniform_state(p);
        // SPEC 2.3/4: j0 = (St/18)(1 - phi)^4.65, hand formula.
        EXPECT_NEAR(u.j, 55.0 / 18.0 * std::pow(1.0 - phi, 4.65), 1e-14);
        // And the drag it gives carries the weight: q j0 = phi.
        EXPECT_NEAR(interphase_q(p, phi) * u.j, phi, 1e-13);
        EXPECT_EQ(u.phi, phi);
        EXPECT_FALSE(u.cold);
    }
}

TEST(UniformState, KtgmTemperatureSatisfiesTheBalance) {
    for (auto g0 : {closures::G0Kind::CarnahanStarling, closures::G0Kind::LunSavage,
                    closures::G0Kind::MaAhmadi}) {
        for (double phi : {0.05, 0.3, 0.44, 0.58}) {
            for (double e : {0.7, 0.9, 1.0}) {
                TfmParams p = ktgm_params(phi, g0);
                p.ktgm.restitution = e;
                const UniformState u = uniform_state(p);
                ASSERT_GT(u.T, 0.0);
                // J_prod = Gamma + J_vis, relative to the production (each term ~ 1e-2..1).
                const double beta = drag_beta(p, phi);
                const double prod = closures::gas_production(beta, u.j / (1.0 - phi), phi, u.T);
                const double loss = closures::dissipation(phi, u.T, p.ktgm) + 3.0 * beta * u.T;
                EXPECT_NEAR((prod - loss) / prod, 0.0, 1e-10) << phi << " " << e;
                // The model's own energy source (what the PDE integrates) vanishes there too.
                EXPECT_NEAR(uniform_energy_residual(p, phi, u.j, u.T) / prod, 0.0, 1e-10);
            }
        }
    }
}

TEST(UniformState, ElasticDilutedLimitIsTheDampingBalance) {
    // e = 1: Gamma = 0 and J_prod = J_vis gives T^(3/2) = beta slip^2 / (12 phi sqrt(pi)),
    // a closed form independent of g0.
    TfmParams p = ktgm_params(0.2, closures::G0Kind::CarnahanStarling);
    p.ktgm.restitution = 1.0;
    const UniformState u = uniform_state(p);
    const double beta = drag_beta(p, 0.2);
    const double slip = u.j / 0.8;
    const double T =
        std::pow(beta * slip * slip / (12.0 * 0.2 * std::sqrt(closures::kPi)), 2.0 / 3.0);
    EXPECT_NEAR(u.T / T, 1.0, 1e-12);
}

TEST(UniformState, WithoutGasProductionTheStateIsCold) {
    TfmParams p = ktgm_params(0.44, closures::G0Kind::LunSavage);
    p.gas_production = false;
    const UniformState u = uniform_state(p);
    EXPECT_EQ(u.T, 0.0);
    EXPECT_TRUE(u.cold);
}

TEST(UniformState, IsothermalUsesTheGivenTemperature) {
    TfmParams p = ktgm_params(0.44, closures::G0Kind::LunSavage);
    p.model = TfmModel::Isothermal;
    p.T_iso = 0.037;
    const UniformState u = uniform_state(p);
    EXPECT_EQ(u.T, 0.037);
    EXPECT_FALSE(u.cold);
}

TEST(UniformState, RejectsPhiAtPacking) {
    TfmParams p = ktgm_params(0.63, closures::G0Kind::LunSavage);
    EXPECT_THROW(uniform_state(p), closures::DomainError);
}
