// The scene schema (core/scene_schema.cpp) is the one source of every key: docs/scenes.md is
// generated from it, every key it lists is written to the effective scene and read back, and
// the names of models come from their registries.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>

#include "closures/drag.hpp"
#include "closures/g0.hpp"
#include "core/scene.hpp"
#include "core/scene_schema.hpp"
#include "tests/unit/test_files.hpp"

using namespace bedwave;

namespace {

const schema::Key& key(const std::string& section, const std::string& name) {
    for (const auto& s : schema::scene_schema())
        if (s.name == section)
            for (const auto& k : s.keys)
                if (k.key == name) return k;
    throw std::runtime_error("no key " + section + "." + name);
}

}  // namespace

// CI check: the checked-in docs/scenes.md is what the schema generates.
TEST(Scene, DocsAreGeneratedFromTheSchema) {
    const std::string path = std::string(BEDWAVE_SOURCE_DIR) + "/docs/scenes.md";
    EXPECT_EQ(test::read_text(path), schema::scene_docs_markdown())
        << "docs/scenes.md is not what the scene schema generates: after editing "
           "core/scene_schema.cpp run `build/bedwave scene-docs > docs/scenes.md`";
}

// Every key of every section appears once in its section of the effective scene, and a scene
// with only the defaults reads back to the same text.
TEST(Scene, SchemaKeysAreTheWrittenKeys) {
    const Scene s = parse_scene_string("");
    const std::string text = write_scene_toml(s);
    for (const auto& sec : schema::scene_schema()) {
        const auto at = text.find("[" + sec.name + "]\n");
        ASSERT_NE(at, std::string::npos) << sec.name;
        const auto end = text.find("\n\n", at);
        const std::string body = text.substr(at, end - at);
        std::set<std::string> seen;
        for (const auto& k : sec.keys) {
            EXPECT_TRUE(seen.insert(k.key).second) << sec.name << "." << k.key << " twice";
            EXPECT_NE(body.find("\n" + k.key + " = "), std::string::npos)
                << sec.name << "." << k.key;
        }
        // No written key that the schema does not list (one line per key, after the header).
        const auto lines = static_cast<std::size_t>(std::count(body.begin(), body.end(), '\n'));
        EXPECT_EQ(lines, sec.keys.size()) << sec.name;
    }
    EXPECT_EQ(write_scene_toml(parse_scene_string(text)), text);
}

// The allowed names of g0 and drag are the registries', not a copy.
TEST(Scene, SchemaNamesComeFromTheRegistries) {
    std::vector<std::string> g0;
    for (const auto& m : closures::g0_models()) g0.emplace_back(m.name);
    EXPECT_EQ(key("tfm", "g0").names(), g0);
    EXPECT_EQ(key("compare", "g0_models").names(), g0);
    EXPECT_EQ(key("gas", "drag").names(), closures::drag_names());
    for (const auto& n : closures::drag_names()) closures::drag_kind(n);  // each one is known
    EXPECT_EQ(key("tfm", "work_precision_integrators").names(), tfm_integrator_labels());
}
