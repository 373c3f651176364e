// libFuzzer target for the scene parser (core/scene.cpp): any byte string is a candidate
// scene. bedwave::InputError is the parser's only legitimate way to refuse input; any other
// exception, a crash, a sanitizer report (ASan/UBSan), a hang or a leak is a finding.
//
// Property checked beyond "does not crash": a scene that parses must write an effective scene
// (write_scene_toml, what `bedwave run` stores in OUT/scene.toml) that parses again. A scene
// the program writes but cannot read back would break re-running from the output directory.
//
// BEDWAVE_FUZZ_NO_ROUNDTRIP=1 in the environment switches the round-trip property off, to
// look for crashes past a known round-trip finding.
//
// Build and run: scripts/fuzz.sh [seconds] (clang, -DBEDWAVE_FUZZ=ON).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "core/errors.hpp"
#include "core/scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    bedwave::Scene scene;
    try {
        scene = bedwave::parse_scene_string(text);
    } catch (const bedwave::InputError&) {
        return 0;  // refused with a message naming the key: the expected outcome for junk
    }
    // Other exception types propagate: libFuzzer reports an uncaught exception as a crash.
    static const bool roundtrip = std::getenv("BEDWAVE_FUZZ_NO_ROUNDTRIP") == nullptr;
    if (!roundtrip) return 0;
    const std::string written = bedwave::write_scene_toml(scene);
    try {
        (void)bedwave::parse_scene_string(written);
    } catch (const bedwave::InputError& e) {
        std::fprintf(stderr,
                     "scene_fuzz: the effective scene does not parse again: %s\n--- written:\n%s\n",
                     e.what(), written.c_str());
        std::abort();
    }
    return 0;
}
