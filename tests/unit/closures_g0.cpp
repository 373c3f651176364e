// g0 models (closures/g0.hpp): hand values, limits, domain refusals, Torquato continuity,
// the registry, and AD derivatives against central differences.
#include <gtest/gtest.h>

#include <Eigen/Core>  // AutoDiff needs Core first (Eigen 3.4)
#include <unsupported/Eigen/AutoDiff>

#include <cmath>
#include <string>

#include "closures/g0.hpp"
#include "closures_reference.hpp"

namespace c = bedwave::closures;

namespace {

const char* const kModels[] = {"carnahan-starling", "bagnold", "lun-savage", "ma-ahmadi",
                               "torquato"};

double g0_of(const std::string& name, double phi) {
    const auto& m = c::g0_model(name);
    return c::g0(m.kind, phi, m.phi_max_default);
}

}  // namespace

TEST(G0, LiteralValuesAtDiluteAndDensePoints) {
    // Values from an independent Python evaluation of the SPEC formulas (phi_max 0.63,
    // ma-ahmadi 0.64356); 1e-13 relative is a few ulps of accumulated round-off.
    struct Row {
        double phi, cs, bagnold, lun_savage, ma_ahmadi, torquato;
    };
    const Row rows[] = {
        {0.05, 1.1371920104971571, 1.7535983730073805, 1.1391011112294127, 1.1374021168386643,
         1.1371920104971571},
        {0.3, 2.4781341107871726, 4.564056511625056, 2.7688658190843514, 2.4566622362141213,
         2.4781341107871726},
        {0.5, 6.0, 13.487154112537395, 12.008826920168108, 6.085433121125203, 6.12944435456139},
        {0.6, 10.937499999999996, 61.98915821922699, 120.91923451874166, 15.832205118084248,
         26.56092553643267},
    };
    for (const auto& r : rows) {
        EXPECT_NEAR(g0_of("carnahan-starling", r.phi), r.cs, 1e-13 * r.cs) << r.phi;
        EXPECT_NEAR(g0_of("bagnold", r.phi), r.bagnold, 1e-13 * r.bagnold) << r.phi;
        EXPECT_NEAR(g0_of("lun-savage", r.phi), r.lun_savage, 1e-13 * r.lun_savage) << r.phi;
        EXPECT_NEAR(g0_of("ma-ahmadi", r.phi), r.ma_ahmadi, 1e-13 * r.ma_ahmadi) << r.phi;
        EXPECT_NEAR(g0_of("torquato", r.phi), r.torquato, 1e-13 * r.torquato) << r.phi;
    }
}

TEST(G0, AgreesWithReferenceOverTheRange) {
    for (const char* name : kModels) {
        const auto& m = c::g0_model(name);
        for (double pm : {m.phi_max_default, 0.58, 0.64}) {
            for (double phi = 0.0; phi < pm - 1e-3; phi += 0.01) {
                const double want = ref::g0_by_name(name, phi, pm);
                EXPECT_NEAR(c::g0(m.kind, phi, pm), want, 1e-12 * want) << name << " " << phi;
            }
        }
    }
}

TEST(G0, DiluteLimitIsOne) {
    // Every model tends to the ideal-gas value g0 = 1 as phi -> 0.
    for (const char* name : kModels) {
        EXPECT_DOUBLE_EQ(g0_of(name, 0.0), 1.0) << name;
        EXPECT_NEAR(g0_of(name, 1e-9), 1.0, 2e-3) << name;  // bagnold: 1 + (phi/pm)^(1/3)
    }
}

TEST(G0, DivergingFormsRefuseAtAndBeyondPhiMax) {
    for (const char* name : {"bagnold", "lun-savage", "ma-ahmadi", "torquato"}) {
        const auto& m = c::g0_model(name);
        EXPECT_TRUE(m.diverges) << name;
        for (double phi : {m.phi_max_default, m.phi_max_default + 1e-12, 0.7, 0.99}) {
            EXPECT_THROW(c::g0(m.kind, phi, m.phi_max_default), c::DomainError) << name << phi;
        }
        // Just below phi_max the value is large but finite (never inf or NaN).
        const double g = c::g0(m.kind, m.phi_max_default - 1e-9, m.phi_max_default);
        EXPECT_TRUE(std::isfinite(g)) << name;
        EXPECT_GT(g, 10.0) << name;
    }
    // Carnahan-Starling is finite to phi -> 1 and does not diverge at phi_max.
    EXPECT_FALSE(c::g0_model("carnahan-starling").diverges);
    EXPECT_NO_THROW(g0_of("carnahan-starling", 0.7));
    // Outside [0, 1) every model refuses, and NaN is refused rather than propagated.
    for (const char* name : kModels) {
        const auto& m = c::g0_model(name);
        EXPECT_THROW(c::g0(m.kind, -1e-3, m.phi_max_default), c::DomainError) << name;
        EXPECT_THROW(c::g0(m.kind, 1.0, m.phi_max_default), c::DomainError) << name;
        EXPECT_THROW(c::g0(m.kind, std::nan(""), m.phi_max_default), c::DomainError) << name;
    }
}

TEST(G0, TorquatoContinuousAtFreezing) {
    const auto& m = c::g0_model("torquato");
    const double pf = c::kTorquatoPhiFreeze;
    EXPECT_EQ(pf, 0.49);
    const double below = c::g0(m.kind, std::nextafter(pf, 0.0), 0.63);
    const double at = c::g0(m.kind, pf, 0.63);
    EXPECT_NEAR(below, at, 1e-12 * at);
    EXPECT_NEAR(at, ref::g0_cs(pf), 1e-14 * at);
    // Only C0: the slope jumps (Torquato's form matches values, not derivatives).
    const double h = 1e-7;
    const double left = (c::g0(m.kind, pf - h, 0.63) - c::g0(m.kind, pf - 2 * h, 0.63)) / h;
    const double right = (c::g0(m.kind, pf + 2 * h, 0.63) - c::g0(m.kind, pf + h, 0.63)) / h;
    EXPECT_GT(std::fabs(right - left), 1.0);
}

TEST(G0, RegistryByName) {
    for (const char* name : kModels) EXPECT_EQ(c::g0_model(name).name, name);
    EXPECT_EQ(c::g0_models().size(), 5u);
    EXPECT_EQ(c::g0_model("ma-ahmadi").phi_max_default, 0.64356);
    EXPECT_EQ(c::g0_model("bagnold").phi_max_default, 0.63);
    try {
        c::g0_model("percus-yevick");
        FAIL() << "unknown name accepted";
    } catch (const c::DomainError& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("percus-yevick"), std::string::npos) << msg;
        for (const char* name : kModels) EXPECT_NE(msg.find(name), std::string::npos) << msg;
    }
    EXPECT_THROW(c::g0_model(""), c::DomainError);
    EXPECT_THROW(c::g0_model("Bagnold"), c::DomainError);  // names are exact
}

// AD with a one-component derivative (Matrix<double,1,1>) against central differences.
TEST(G0, AutoDiffDerivativeMatchesFiniteDifference) {
    using Ad = Eigen::AutoDiffScalar<Eigen::Matrix<double, 1, 1>>;
    for (const char* name : kModels) {
        const auto& m = c::g0_model(name);
        const double pm = m.phi_max_default;
        // Dilute to dense; points kept >= 0.02 from phi_max and off Torquato's kink, where
        // the O(h^2) error of the central difference is < 1e-8 relative for h = 1e-6.
        for (double phi : {0.02, 0.1, 0.3, 0.45, 0.52, 0.6}) {
            if (phi > pm - 0.02) continue;
            Ad x(phi, Eigen::Matrix<double, 1, 1>::Constant(1.0));
            const Ad g = c::g0(m.kind, x, pm);
            EXPECT_NEAR(g.value(), c::g0(m.kind, phi, pm), 1e-15 * g.value());
            const double fd =
                ref::central_difference([&](double p) { return c::g0(m.kind, p, pm); }, phi, 1e-6);
            EXPECT_TRUE(ref::close(g.derivatives()(0), fd, 1e-6))
                << name << " phi=" << phi << " ad=" << g.derivatives()(0) << " fd=" << fd;
        }
    }
}
