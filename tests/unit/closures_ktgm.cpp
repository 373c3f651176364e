// KTGM closures (closures/ktgm.hpp) against hand values and an independent re-implementation,
// their limits (phi -> 0, e = 1), domain refusals, and AD derivatives in (phi, T) against
// central differences for every closure and every g0 model.
#include <gtest/gtest.h>

#include <Eigen/Core>  // AutoDiff needs Core first (Eigen 3.4)
#include <unsupported/Eigen/AutoDiff>

#include <cmath>
#include <functional>
#include <string>

#include "closures/drag.hpp"
#include "closures/ktgm.hpp"
#include "closures_reference.hpp"

namespace c = bedwave::closures;

namespace {

const char* const kModels[] = {"carnahan-starling", "bagnold", "lun-savage", "ma-ahmadi",
                               "torquato"};

c::KtgmParams params(const std::string& g0, double e = 0.9) {
    c::KtgmParams p;
    p.restitution = e;
    p.g0 = c::g0_model(g0).kind;
    p.phi_max = c::g0_model(g0).phi_max_default;
    return p;
}

}  // namespace

TEST(Ktgm, LiteralValuesCarnahanStarling) {
    // Independent Python evaluation of the SPEC section 3 formulas with g0 = Carnahan-Starling,
    // e = 0.9, at a dilute, a moderate and a dense state.
    struct Row {
        double phi, T, p_s, mu_s, mu_b, kappa, gamma;
    };
    const Row rows[] = {
        {0.05, 0.5, 0.030401662049861496, 0.07304244126408466, 0.002873268501506164,
         0.29345285532602133, 0.0012929708256777734},
        {0.3, 0.1, 0.11475218658892129, 0.11674293590813299, 0.10080561332664928,
         0.48895285190821447, 0.009072505199398437},
        {0.55, 0.01, 0.09695541838134435, 0.2778951508222038, 0.34398796273170984,
         1.0678619386222152, 0.0030958916645853884},
    };
    const auto p = params("carnahan-starling");
    for (const auto& r : rows) {
        EXPECT_NEAR(c::pressure(r.phi, r.T, p), r.p_s, 1e-13 * r.p_s);
        EXPECT_NEAR(c::shear_viscosity(r.phi, r.T, p), r.mu_s, 1e-13 * r.mu_s);
        EXPECT_NEAR(c::bulk_viscosity(r.phi, r.T, p), r.mu_b, 1e-13 * r.mu_b);
        EXPECT_NEAR(c::conductivity(r.phi, r.T, p), r.kappa, 1e-13 * r.kappa);
        EXPECT_NEAR(c::dissipation(r.phi, r.T, p), r.gamma, 1e-13 * r.gamma);
    }
}

TEST(Ktgm, AgreesWithReferenceForEveryG0) {
    for (const char* name : kModels) {
        for (double e : {0.0, 0.5, 0.9, 1.0}) {
            const auto p = params(name, e);
            for (double phi : {0.01, 0.1, 0.25, 0.4, 0.5, 0.58}) {
                for (double T : {1e-4, 0.01, 1.0}) {
                    const double g = ref::g0_by_name(name, phi, p.phi_max);
                    const auto chk = [&](double got, double want, const char* what) {
                        EXPECT_TRUE(ref::close(got, want, 1e-12, 1e-300))
                            << what << " " << name << " e=" << e << " phi=" << phi << " T=" << T
                            << ": " << got << " vs " << want;
                    };
                    chk(c::pressure(phi, T, p), ref::pressure(phi, T, e, g), "p_s");
                    chk(c::shear_viscosity(phi, T, p), ref::shear_viscosity(phi, T, e, g), "mu_s");
                    chk(c::bulk_viscosity(phi, T, p), ref::bulk_viscosity(phi, T, e, g), "mu_b");
                    chk(c::conductivity(phi, T, p), ref::conductivity(phi, T, e, g), "kappa");
                    chk(c::dissipation(phi, T, p), ref::dissipation(phi, T, e, g), "Gamma");
                }
            }
        }
    }
}

TEST(Ktgm, DiluteLimits) {
    // phi -> 0: p_s -> phi T (ideal gas), mu_b and Gamma vanish like phi^2, mu_s and kappa
    // tend to the dilute (Chapman-Enskog) values 5 sqrt(pi T)/(48 (1+e)) and
    // 150 sqrt(pi T)/(384 (1+e)).
    const double T = 0.3, e = 0.9;
    for (const char* name : {"carnahan-starling", "lun-savage", "ma-ahmadi", "torquato"}) {
        const auto p = params(name, e);
        for (double phi : {1e-4, 1e-6}) {
            EXPECT_NEAR(c::pressure(phi, T, p) / (phi * T), 1.0, 10.0 * phi) << name;
            EXPECT_LT(c::bulk_viscosity(phi, T, p), 2.0 * phi * phi) << name;
            EXPECT_LT(c::dissipation(phi, T, p), 2.0 * phi * phi) << name;
        }
        EXPECT_NEAR(c::shear_viscosity(0.0, T, p), 5.0 * std::sqrt(ref::pi * T) / (48.0 * 1.9),
                    1e-15);
        EXPECT_NEAR(c::conductivity(0.0, T, p), 150.0 * std::sqrt(ref::pi * T) / (384.0 * 1.9),
                    1e-15);
        EXPECT_EQ(c::pressure(0.0, T, p), 0.0);
    }
    // Bagnold's g0 approaches 1 only like 1 + (phi/phi_max)^(1/3): p_s/(phi T) - 1 ~ phi.
    const auto pb = params("bagnold", e);
    EXPECT_NEAR(c::pressure(1e-6, T, pb) / (1e-6 * T), 1.0, 1e-5);
}

TEST(Ktgm, ElasticParticlesDoNotDissipate) {
    for (const char* name : kModels) {
        const auto p = params(name, 1.0);
        for (double phi : {0.05, 0.3, 0.55}) {
            EXPECT_EQ(c::dissipation(phi, 1.0, p), 0.0) << name;
            EXPECT_GT(c::dissipation(phi, 1.0, params(name, 0.9)), 0.0) << name;
        }
    }
    // e = 1, Carnahan-Starling: p_s = phi T (1 + 4 phi g0_CS), the hard-sphere equation of
    // state the DEM verification test uses (SPEC 7).
    const auto p = params("carnahan-starling", 1.0);
    EXPECT_NEAR(c::pressure(0.3, 2.0, p), 0.3 * 2.0 * (1.0 + 4.0 * 0.3 * ref::g0_cs(0.3)), 1e-14);
}

TEST(Ktgm, GasTerms) {
    const double beta = ref::beta_stokes(0.3, 55.0);
    EXPECT_DOUBLE_EQ(c::viscous_damping(beta, 0.1), 3.0 * beta * 0.1);
    // J_prod = beta^2 |u_g - v|^2 / (4 phi sqrt(pi T)); Python: 0.37961759854831006.
    EXPECT_NEAR(c::gas_production(beta, 2.0, 0.3, 0.1), 0.37961759854831006, 1e-14);
    // Even in the slip (sign of the slip does not matter).
    EXPECT_DOUBLE_EQ(c::gas_production(beta, -2.0, 0.3, 0.1),
                     c::gas_production(beta, 2.0, 0.3, 0.1));
}

TEST(Ktgm, FrictionalPressure) {
    const c::FrictionalParams f;  // Fr 0.05, phi_min 0.5, phi_max 0.63
    EXPECT_EQ(c::frictional_pressure(0.3, f), 0.0);
    EXPECT_EQ(c::frictional_pressure(0.5, f), 0.0);
    EXPECT_NEAR(c::frictional_pressure(0.55, f), 38.14697265625016, 1e-11);
    EXPECT_NEAR(c::frictional_pressure(0.6, f), 20576.131687242698, 1e-8);
    EXPECT_THROW(c::frictional_pressure(0.63, f), c::DomainError);
    EXPECT_THROW(c::frictional_pressure(0.7, f), c::DomainError);
    EXPECT_TRUE(std::isfinite(c::frictional_pressure(0.63 - 1e-6, f)));
}

TEST(Ktgm, ClosuresRefuseBeyondPhiMax) {
    for (const char* name : {"bagnold", "lun-savage", "ma-ahmadi", "torquato"}) {
        const auto p = params(name);
        for (double phi : {p.phi_max, 0.8}) {
            EXPECT_THROW(c::pressure(phi, 0.1, p), c::DomainError) << name;
            EXPECT_THROW(c::shear_viscosity(phi, 0.1, p), c::DomainError) << name;
            EXPECT_THROW(c::bulk_viscosity(phi, 0.1, p), c::DomainError) << name;
            EXPECT_THROW(c::conductivity(phi, 0.1, p), c::DomainError) << name;
            EXPECT_THROW(c::dissipation(phi, 0.1, p), c::DomainError) << name;
        }
    }
}

TEST(Ktgm, ParamsValidate) {
    c::KtgmParams p;
    EXPECT_NO_THROW(p.validate());
    p.restitution = 1.2;
    EXPECT_THROW(p.validate(), c::DomainError);
    p.restitution = 0.9;
    p.phi_max = 1.0;
    EXPECT_THROW(p.validate(), c::DomainError);
}

// AD gradients in (phi, T) with a dynamic derivative vector, the type the continuum Jacobians
// use, against central differences in each variable.
TEST(Ktgm, AutoDiffGradientsMatchFiniteDifferences) {
    using Ad = Eigen::AutoDiffScalar<Eigen::VectorXd>;
    using Closure = std::function<Ad(const Ad&, const Ad&, const c::KtgmParams&)>;
    using Plain = std::function<double(double, double, const c::KtgmParams&)>;
    struct Entry {
        const char* what;
        Closure ad;
        Plain plain;
    };
    const Entry closures[] = {
        {"pressure",
         [](const Ad& f, const Ad& t, const c::KtgmParams& p) { return Ad(c::pressure(f, t, p)); },
         [](double f, double t, const c::KtgmParams& p) { return c::pressure(f, t, p); }},
        {"shear_viscosity",
         [](const Ad& f, const Ad& t, const c::KtgmParams& p) {
             return Ad(c::shear_viscosity(f, t, p));
         },
         [](double f, double t, const c::KtgmParams& p) { return c::shear_viscosity(f, t, p); }},
        {"bulk_viscosity",
         [](const Ad& f, const Ad& t, const c::KtgmParams& p) {
             return Ad(c::bulk_viscosity(f, t, p));
         },
         [](double f, double t, const c::KtgmParams& p) { return c::bulk_viscosity(f, t, p); }},
        {"conductivity",
         [](const Ad& f, const Ad& t, const c::KtgmParams& p) {
             return Ad(c::conductivity(f, t, p));
         },
         [](double f, double t, const c::KtgmParams& p) { return c::conductivity(f, t, p); }},
        {"dissipation",
         [](const Ad& f, const Ad& t, const c::KtgmParams& p) {
             return Ad(c::dissipation(f, t, p));
         },
         [](double f, double t, const c::KtgmParams& p) { return c::dissipation(f, t, p); }},
        {"frictional_pressure",
         [](const Ad& f, const Ad&, const c::KtgmParams&) {
             return Ad(c::frictional_pressure(f, c::FrictionalParams{}));
         },
         [](double f, double, const c::KtgmParams&) {
             return c::frictional_pressure(f, c::FrictionalParams{});
         }},
        {"gas_production",
         [](const Ad& f, const Ad& t, const c::KtgmParams&) {
             const Ad beta = c::beta_wen_yu_stokes(f, 55.0);
             const Ad slip = 0.7 + 0.0 * f;
             return Ad(c::gas_production(beta, slip, f, t) + c::viscous_damping(beta, t));
         },
         [](double f, double t, const c::KtgmParams&) {
             const double beta = c::beta_wen_yu_stokes(f, 55.0);
             return c::gas_production(beta, 0.7, f, t) + c::viscous_damping(beta, t);
         }},
    };
    int checked = 0;
    for (const char* name : kModels) {
        const auto p = params(name);
        // Dilute to dense, >= 0.03 from phi_max and off Torquato's kink at 0.49.
        for (double phi : {0.02, 0.15, 0.35, 0.52, 0.6}) {
            for (double T : {1e-3, 0.05, 2.0}) {
                const Ad f(phi, 2, 0);  // value, 2 derivatives, direction 0
                const Ad t(T, 2, 1);
                for (const auto& cl : closures) {
                    const Ad y = cl.ad(f, t, p);
                    EXPECT_NEAR(y.value(), cl.plain(phi, T, p), 1e-14 * std::fabs(y.value()));
                    // Steps 1e-6 relative: central-difference truncation O(h^2 f''') is then
                    // < 1e-8 relative here and round-off ~1e-10; 1e-6 tolerance is safe.
                    const double hp = 1e-6 * phi, ht = 1e-6 * T;
                    const double d_phi = ref::central_difference(
                        [&](double x) { return cl.plain(x, T, p); }, phi, hp);
                    const double d_t = ref::central_difference(
                        [&](double x) { return cl.plain(phi, x, p); }, T, ht);
                    const double scale_phi = std::fabs(y.value()) / phi;  // for zero derivatives
                    const double scale_t = std::fabs(y.value()) / T;
                    ASSERT_EQ(y.derivatives().size(), 2) << cl.what;
                    EXPECT_TRUE(ref::close(y.derivatives()(0), d_phi, 1e-6, 1e-9 * scale_phi))
                        << cl.what << " d/dphi " << name << " phi=" << phi << " T=" << T << ": ad "
                        << y.derivatives()(0) << " fd " << d_phi;
                    EXPECT_TRUE(ref::close(y.derivatives()(1), d_t, 1e-6, 1e-9 * scale_t))
                        << cl.what << " d/dT " << name << " phi=" << phi << " T=" << T << ": ad "
                        << y.derivatives()(1) << " fd " << d_t;
                    ++checked;
                }
            }
        }
    }
    EXPECT_EQ(checked, 5 * 5 * 3 * 7);
}
