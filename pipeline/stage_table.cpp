#include <string_view>

#include "core/errors.hpp"
#include "core/version.hpp"
#include "pipeline/stage_impl.hpp"

namespace bedwave::pipeline {

namespace {
struct StageRow {
    std::string_view name;
    void (*run)(StageContext&);
};
// The stage registry (names as in core/scene.cpp kStages).
constexpr StageRow kStageTable[] = {
    {"dem", stage_dem},
    {"tfm", stage_tfm},
    {"stability", stage_stability},
    {"continuation", stage_continuation},
    {"compare", stage_compare},
    {"report", stage_report},
};
}  // namespace

void run_stage(const std::string& name, StageContext& ctx) {
    for (const auto& row : kStageTable) {
        if (row.name == name) {
            row.run(ctx);
            return;
        }
    }
    throw InputError("scene.stages", '"' + name + '"', "a known stage");
}

void StageContext::open_results() {
    const auto path = (out / "results.h5").string();
    // Never truncate the file a compare stage is about to read (compare.input in the same dir).
    const bool keep =
        opt.resume ||
        (!scene.compare.input.empty() && std::filesystem::exists(scene.compare.input) &&
         std::filesystem::exists(path) && std::filesystem::equivalent(scene.compare.input, path));
    results.open(path, keep ? H5Mode::ReadWrite : H5Mode::Truncate);
    results.set_attribute("/", "scene", write_scene_toml(scene));
    results.set_attribute("/", "version", version());
    results.set_attribute("/", "units",
                          "dimensionless: length d_p, time sqrt(d_p/g), velocity sqrt(g d_p), "
                          "density rho_s, stress rho_s g d_p");
    results.flush();
}

}  // namespace bedwave::pipeline
