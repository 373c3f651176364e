// Internal to app/: the state shared by the stages of one scene run, and the stage table.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/h5.hpp"
#include "core/json.hpp"
#include "core/scene.hpp"
#include "pipeline/stages.hpp"

namespace bedwave::pipeline {

// The last state of the "tfm" stage, for the continuation stage to start from when there is
// no Hopf point (a finite-amplitude wave found by time integration).
struct TfmFinal {
    std::vector<double> phi, v, T;
    double j = 0.0, speed = 0.0;
    bool present = false;
};

struct StageContext {
    const Scene& scene;
    RunOptions opt;
    std::filesystem::path out;
    json::Value summary;  // summary.json, flushed after every stage
    H5Out results;        // OUT/results.h5
    std::optional<TfmFinal> tfm_final;
    // --resume: dem.realizations_choice of the summary this run replaces, kept when this run
    // makes no choice of its own (a point rebuilt from its effective scene, where "auto" was
    // already resolved to a number).
    json::Value earlier_realizations_choice = nullptr;

    // Opens OUT/results.h5 (truncating unless resuming) and stores the scene and version.
    void open_results();
};

// How to add a stage: write `void stage_<name>(StageContext&)` in pipeline/stage_<name>.cpp,
// declare it here and add a row to kStageTable in pipeline/stage_table.cpp; list the name in
// core/scene.cpp kStages (the order there is the run order).
void stage_dem(StageContext& ctx);
void stage_tfm(StageContext& ctx);
void stage_stability(StageContext& ctx);
void stage_continuation(StageContext& ctx);
void stage_compare(StageContext& ctx);
void stage_report(StageContext& ctx);

void run_stage(const std::string& name, StageContext& ctx);

}  // namespace bedwave::pipeline
