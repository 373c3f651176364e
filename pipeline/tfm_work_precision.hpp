// The tfm stage's work-precision studies (issue 13 item 6), run after a run that ends in a wave
// when tfm.work_precision is true (docs/outputs.md, docs/numerics.md):
//  - grids: the scene again on cells/2 and cells/4 with its own integrator and tolerances, the
//    error of each grid against run time and a Richardson estimate of the reported wave's
//    discretisation error (/tfm/work_precision/<integrator>, summary tfm.work_precision);
//  - tolerances: on the scene's own grid, each integrator of tfm.work_precision_integrators at
//    rtol and atol times 10, 1 and 1/10 of the scene's against a reference run of the scene's
//    integrator at 1/100 (/tfm/work_precision_tolerance/<label>, summary
//    tfm.work_precision.tolerance).
// A re-run that fails is recorded with its reason, never thrown.
#pragma once

#include "continuum/tfm_run.hpp"
#include "pipeline/stage_impl.hpp"

namespace bedwave::pipeline {

// Whether the tfm stage runs PETSc in this process: tfm.integrator = "petsc", or a PETSc label in
// the tolerance study (tfm.work_precision) that is not skipped (under mpirun with a serial
// integrator only rank 0 runs the stage, and PETSc runs are collective over every rank).
bool tfm_stage_runs_petsc(const Scene& s);

// `run` is the stage's own run (completed, with a wave).
void tfm_grid_work_precision(StageContext& ctx, const continuum::TfmRunResult& run);
void tfm_tolerance_work_precision(StageContext& ctx, const continuum::TfmRunResult& run);

}  // namespace bedwave::pipeline
