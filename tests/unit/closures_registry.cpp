// evaluate_all / evaluate_all_masked (closures/registry.hpp): the whole closure set at one
// state agrees with the individual functions, refuses bad input, and masks phi >= phi_max.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "closures/registry.hpp"
#include "closures_reference.hpp"

namespace c = bedwave::closures;

namespace {
c::KtgmParams params(const std::string& g0, double e = 0.9) {
    c::KtgmParams p;
    p.restitution = e;
    p.g0 = c::g0_model(g0).kind;
    p.phi_max = c::g0_model(g0).phi_max_default;
    return p;
}
}  // namespace

TEST(Registry, EvaluateAllMatchesReference) {
    for (const auto& m : c::g0_models()) {
        const auto p = params(std::string(m.name));
        for (double phi : {0.05, 0.3, 0.55}) {
            const double T = 0.02;
            const auto v = c::evaluate_all(phi, T, p, 55.0);
            const double g = ref::g0_by_name(std::string(m.name), phi, p.phi_max);
            EXPECT_TRUE(ref::close(v.g0, g, 1e-12));
            EXPECT_TRUE(ref::close(v.pressure, ref::pressure(phi, T, 0.9, g), 1e-12));
            EXPECT_TRUE(ref::close(v.shear_viscosity, ref::shear_viscosity(phi, T, 0.9, g), 1e-12));
            EXPECT_TRUE(ref::close(v.bulk_viscosity, ref::bulk_viscosity(phi, T, 0.9, g), 1e-12));
            EXPECT_TRUE(ref::close(v.conductivity, ref::conductivity(phi, T, 0.9, g), 1e-12));
            EXPECT_TRUE(ref::close(v.dissipation, ref::dissipation(phi, T, 0.9, g), 1e-12));
            ASSERT_TRUE(v.drag_beta.has_value());
            EXPECT_TRUE(ref::close(*v.drag_beta, ref::beta_stokes(phi, 55.0), 1e-12));
        }
    }
    EXPECT_FALSE(c::evaluate_all(0.3, 0.02, params("bagnold")).drag_beta.has_value());
}

TEST(Registry, EvaluateAllRefusesBadInput) {
    const auto p = params("lun-savage");
    EXPECT_THROW(c::evaluate_all(0.63, 0.1, p), c::DomainError);
    EXPECT_THROW(c::evaluate_all(-0.1, 0.1, p), c::DomainError);
    EXPECT_THROW(c::evaluate_all(0.3, -1.0, p), c::DomainError);
    EXPECT_THROW(c::evaluate_all(0.3, std::nan(""), p), c::DomainError);
    EXPECT_THROW(c::evaluate_all(0.3, INFINITY, p), c::DomainError);
    EXPECT_THROW(c::evaluate_all(0.3, 0.1, p, 0.0), c::DomainError);  // St must be > 0
    auto bad = p;
    bad.restitution = -0.1;
    EXPECT_THROW(c::evaluate_all(0.3, 0.1, bad), c::DomainError);
    // T = 0 is a valid (frozen) state: every closure is zero there.
    const auto z = c::evaluate_all(0.3, 0.0, p);
    EXPECT_EQ(z.pressure, 0.0);
    EXPECT_EQ(z.shear_viscosity, 0.0);
    EXPECT_EQ(z.dissipation, 0.0);
}

TEST(Registry, MaskedGivesNanAndInvalidAtPhiMax) {
    for (const char* name : {"bagnold", "lun-savage", "ma-ahmadi", "torquato"}) {
        const auto p = params(name);
        for (double phi : {p.phi_max, p.phi_max + 0.01, 0.9}) {
            const auto m = c::evaluate_all_masked(phi, 0.05, p, 55.0);
            EXPECT_FALSE(m.valid) << name << " " << phi;
            EXPECT_TRUE(std::isnan(m.values.g0)) << name;
            EXPECT_TRUE(std::isnan(m.values.pressure)) << name;
            EXPECT_TRUE(std::isnan(m.values.shear_viscosity)) << name;
            EXPECT_TRUE(std::isnan(m.values.bulk_viscosity)) << name;
            EXPECT_TRUE(std::isnan(m.values.conductivity)) << name;
            EXPECT_TRUE(std::isnan(m.values.dissipation)) << name;
            ASSERT_TRUE(m.values.drag_beta.has_value());
            EXPECT_TRUE(std::isnan(*m.values.drag_beta)) << name;
        }
        // Just below phi_max: valid and finite, equal to the unmasked evaluation.
        const double phi = p.phi_max - 0.01;
        const auto m = c::evaluate_all_masked(phi, 0.05, p);
        EXPECT_TRUE(m.valid) << name;
        EXPECT_EQ(m.values.pressure, c::evaluate_all(phi, 0.05, p).pressure) << name;
        EXPECT_FALSE(m.values.drag_beta.has_value());
    }
}
