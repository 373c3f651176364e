#include <gtest/gtest.h>

#include <cmath>

#include "closures/registry.hpp"
#include "compare/ktgm_eval.hpp"

using namespace bedwave;
using namespace bedwave::compare;

namespace {
Branch branch_with(const std::vector<double>& phi, double T) {
    Branch b;
    for (std::size_t i = 0; i < phi.size(); ++i) {
        b.index.push_back(i);
        b.phi.push_back(phi[i]);
        b.T.push_back(T);
        b.g_contact.push_back(2.0);
        b.g_contact_std.push_back(0.1);
    }
    return b;
}
}  // namespace

// The per-point values are the closures' own (no re-implementation drift), for every model.
TEST(CompareKtgmEval, MatchesClosures) {
    const Branch b = branch_with({0.1, 0.3, 0.45, 0.55}, 0.02);
    for (const char* name :
         {"carnahan-starling", "bagnold", "lun-savage", "ma-ahmadi", "torquato"}) {
        const KtgmPrediction k = evaluate_ktgm(b, name, 0.8);
        closures::KtgmParams p;
        p.restitution = 0.8;
        p.g0 = closures::g0_model(name).kind;
        p.phi_max = closures::g0_model(name).phi_max_default;
        for (std::size_t i = 0; i < b.size(); ++i) {
            const auto v = closures::evaluate_all(b.phi[i], 0.02, p);
            EXPECT_EQ(k.valid[i], 1);
            EXPECT_DOUBLE_EQ(k.pressure[i], v.pressure) << name;
            EXPECT_DOUBLE_EQ(k.shear_viscosity[i], v.shear_viscosity) << name;
            EXPECT_DOUBLE_EQ(k.bulk_viscosity[i], v.bulk_viscosity) << name;
            // p_s = phi T (1 + 2 (1+e) phi g0): the EOS factor is consistent with the pressure.
            EXPECT_NEAR(k.eos_factor[i], v.pressure / (b.phi[i] * 0.02), 1e-12);
            EXPECT_NEAR(k.eos_factor_measured[i], 1.0 + 2.0 * 1.8 * b.phi[i] * 2.0, 1e-14);
            EXPECT_NEAR(k.eos_factor_measured_std[i], 2.0 * 1.8 * b.phi[i] * 0.1, 1e-14);
        }
    }
}

// phi >= phi_max (a plug) gives NaN + valid = 0, for diverging and non-diverging forms alike.
TEST(CompareKtgmEval, MaskedAtPhiMax) {
    const Branch b = branch_with({0.5, 0.62, 0.63, 0.66}, 0.01);
    for (const char* name : {"bagnold", "carnahan-starling", "torquato"}) {
        const KtgmPrediction k = evaluate_ktgm(b, name, 0.9, 0.63);
        EXPECT_EQ(k.valid[0], 1);
        EXPECT_EQ(k.valid[1], 1);
        EXPECT_TRUE(std::isfinite(k.pressure[1]));
        for (std::size_t i : {2u, 3u}) {
            EXPECT_EQ(k.valid[i], 0) << name;
            EXPECT_TRUE(std::isnan(k.pressure[i]));
            EXPECT_TRUE(std::isnan(k.shear_viscosity[i]));
            EXPECT_TRUE(std::isnan(k.bulk_viscosity[i]));
            EXPECT_TRUE(std::isnan(k.eos_factor[i]));
        }
    }
    // ma-ahmadi's own packing limit 0.64356 applies when none is given: 0.63 is valid.
    const KtgmPrediction m = evaluate_ktgm(b, "ma-ahmadi", 0.9);
    EXPECT_EQ(m.valid[2], 1);
    EXPECT_EQ(m.valid[3], 0);
}

TEST(CompareKtgmEval, UnknownModelThrows) {
    EXPECT_THROW(evaluate_ktgm(branch_with({0.3}, 0.01), "no-such-g0", 0.9), closures::DomainError);
}
