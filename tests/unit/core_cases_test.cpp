// Every scene shipped in cases/ parses and validates (all sweep points), so a scene that a
// reproduction script runs for hours cannot die at start-up on a typo.
#include <gtest/gtest.h>

#include <filesystem>

#include "core/errors.hpp"
#include "core/scene.hpp"

namespace fs = std::filesystem;

TEST(Cases, EverySceneParses) {
    int n = 0;
    for (const auto& e : fs::recursive_directory_iterator(fs::path(BEDWAVE_SOURCE_DIR) / "cases")) {
        if (e.path().extension() != ".toml") continue;
        ++n;
        try {
            const auto pts = bedwave::expand_sweep_file(e.path().string());
            EXPECT_FALSE(pts.empty()) << e.path();
        } catch (const bedwave::InputError& ex) {
            ADD_FAILURE() << e.path() << ": " << ex.what();
        }
    }
    EXPECT_GE(n, 10);  // quickstart, paper figures, stiff and extreme cases
}

TEST(Cases, QuickstartIsTheShortOneWaveBox) {
    const auto s =
        bedwave::parse_scene_file(std::string(BEDWAVE_SOURCE_DIR) + "/cases/quickstart.toml");
    EXPECT_DOUBLE_EQ(s.box.size[2], 6.0);  // SPEC 2.4: one clean wave forms in a 6-high box
    EXPECT_DOUBLE_EQ(s.box.phi_avg, 0.44);
    EXPECT_TRUE(s.scene.has_stage("dem"));
}
