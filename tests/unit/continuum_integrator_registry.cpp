// The integrator registry (continuum/tfm_run.cpp kIntegratorTable) and the names the scene
// allows (core/scene_schema.cpp kIntegrators) agree: every label a scene may name builds, and
// every integrator the registry builds can be named.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "continuum/integrator.hpp"
#include "core/errors.hpp"
#include "core/scene.hpp"

using namespace bedwave;

TEST(Registry, EveryIntegratorOfTheSceneIsBuilt) {
    std::set<std::string> named;
    for (const auto& label : tfm_integrator_labels()) {
        TfmConfig t;
        set_tfm_integrator(t, label, "tfm.work_precision_integrators");
        EXPECT_NE(continuum::make_integrator(t.integrator), nullptr) << label;
        named.insert(t.integrator);
    }
    const auto built = continuum::integrator_names();
    EXPECT_EQ(named, std::set<std::string>(built.begin(), built.end()));
}

TEST(Registry, UnknownIntegratorNamesTheKeyAndTheRegistry) {
    try {
        continuum::make_integrator("rk4");
        FAIL() << "no error";
    } catch (const InputError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("tfm.integrator"), std::string::npos) << m;
        EXPECT_NE(m.find("rk4"), std::string::npos) << m;
        EXPECT_NE(m.find("\"ida\" | \"petsc\""), std::string::npos) << m;
    }
}
