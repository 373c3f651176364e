// DEM realizations of one scene, run serially, over MPI ranks or by local worker processes
// (issue 7). Realization r always has the seed and output directory it has in a serial run
// (dem::run_dem(io.realization = r), OUT/realization_<r>/), whoever runs it, so the pooled
// ensemble statistics (dem::combine_realizations) are bit-identical to the serial run's: the
// runner of r ships its DemRunResult and its WaveObserver state (the checkpoint bytes, which
// restore the observer exactly) to the root, which restores one observer per realization and
// combines them as the serial path does.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/scene.hpp"
#include "dem/observers.hpp"
#include "dem/run.hpp"
#include "pipeline/stages.hpp"

namespace bedwave::pipeline {

struct RealizationOutcome {
    int index = 0;
    dem::DemRunResult run;                        // meaningful when error is empty
    std::shared_ptr<dem::WaveObserver> observer;  // live (serial) or restored from its bytes
    std::string error;         // message of the exception run_dem (or the worker) ended with
    bool input_error = false;  // that exception was an InputError (exit code 2, not 1)
    int worker = 0;            // MPI rank or --jobs worker slot that ran it
};

// Bytes: the DemRunResult, the observer's save_state() and the error. decode_outcome builds
// a fresh WaveObserver(scene, index) and restores it; throws RunError for a truncated or
// foreign buffer.
std::vector<std::uint8_t> encode_outcome(const RealizationOutcome& o);
RealizationOutcome decode_outcome(const std::vector<std::uint8_t>& bytes, const Scene& scene);

// Output directory of realization r of R: the point directory itself when R == 1.
std::filesystem::path realization_dir(const std::filesystem::path& point_out, int R, int r);

// Runs realization r alone (defined in pipeline/stage_dem.cpp, next to the run sink). Resumes from
// the realization's checkpoint when opt.resume and the checkpoint exists. Never throws for a
// failed run: the message goes into error.
RealizationOutcome run_realization(const Scene& scene, int r,
                                   const std::filesystem::path& point_out, const RunOptions& opt);

// All realizations of the scene as opt.realizations says:
//  - Serial: in index order, stopping after the first failure (as the serial loop always did);
//  - Mpi: collective over MPI_COMM_WORLD, realization r on rank r % size; every rank must call
//    this (rank 0 from stage "dem", the others from run_scene_file); the outcomes are gathered
//    to rank 0, other ranks get an empty vector;
//  - Jobs: opt.jobs local worker processes (`bedwave run ... --worker-realization r`), at most
//    opt.jobs at a time, each writing its encoded outcome to a file the parent reads.
// Returns the outcomes in index order (on the root).
std::vector<RealizationOutcome> run_realizations(const Scene& scene,
                                                 const std::filesystem::path& point_out,
                                                 const RunOptions& opt);

// Rank 0 calls this after run_scene in Distribution::Mpi: when a failure before stage "dem"
// kept it from the gather, it joins with nothing so the other ranks do not wait forever.
void join_mpi_realizations_if_missed();

// Entry point of a --worker-realization process: runs realization r of the (single-point)
// scene and writes its encoded outcome to record_path. Returns the exit code (0 even for a
// failed run: the failure is in the record).
int realization_worker_main(const Scene& scene, int r, const RunOptions& opt,
                            const std::string& record_path);

}  // namespace bedwave::pipeline
