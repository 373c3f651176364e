// libFuzzer target for command-line overrides (`bedwave run --set key=value`): each input line
// is one --set argument, applied by parse_override and parse_scene_string to the quickstart
// scene, and also through expand_sweep_string (the path `bedwave run` takes for any scene).
// bedwave::InputError is the only legitimate refusal; anything else is a finding.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/errors.hpp"
#include "core/scene.hpp"

namespace {
// cases/quickstart.toml, inlined so the target does not depend on the working directory.
const char* const kBase = R"([scene]
name = "quickstart"
stages = ["dem"]
[particles]
restitution = 0.9
friction = 0.1
stiffness = 2e5
[gas]
stokes = 55.0
[box]
size = [10.0, 10.0, 6.0]
phi_avg = 0.44
[dem]
dt_factor = 0.02
t_spinup = 60.0
t_average = 150.0
coupling_dz = 1.5
)";
constexpr std::size_t kMaxOverrides = 16;
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    std::vector<bedwave::Override> overrides;
    std::size_t start = 0;
    while (start <= text.size() && overrides.size() < kMaxOverrides) {
        const std::size_t end = std::min(text.find('\n', start), text.size());
        try {
            overrides.push_back(bedwave::parse_override(text.substr(start, end - start)));
        } catch (const bedwave::InputError&) {
            // a malformed --set is refused; the remaining lines still apply
        }
        start = end + 1;
    }
    try {
        (void)bedwave::parse_scene_string(kBase, overrides);
    } catch (const bedwave::InputError&) {
    }
    try {
        (void)bedwave::expand_sweep_string(kBase, overrides);
    } catch (const bedwave::InputError&) {
    }
    return 0;
}
