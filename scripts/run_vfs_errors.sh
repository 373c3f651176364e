#!/usr/bin/env bash
# The vfs set with standard errors and the default samples per snapshot (issue 13 targets), and
# the time-step check on the vfs 0.44 point (issue 13 item 5), at the paper's dt_factor 0.01
# unless a run sets another (cases/paper/ moved to 0.02 in session 6): each run is 2 realizations side
# by side (dem.realizations = "auto"), checkpointed every 25 time units. Interrupted? Run it
# again: finished runs are skipped, the others resume from their checkpoints.
#
#   scripts/run_vfs_errors.sh [OUT]        (default OUT = runs/vfs_errors; ~2 h on 2 cores)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-runs/vfs_errors}
B=./build/app/bedwave
mkdir -p "$out"
run() {  # name, then --set overrides
  local name=$1; shift
  local dir="$out/$name"
  if [[ -f $dir/summary.json ]] && grep -q '"completed": true' "$dir/summary.json"; then
    echo "== $name: done"; return
  fi
  local resume=()
  [[ -d $dir ]] && resume=(--resume)
  echo "== $name -> $dir ($(date +%T))"
  /usr/bin/time -f "== $name: wall %e s" "$B" run cases/paper/lambda_18.toml -o "$dir" "${resume[@]}" \
    --set dem.dt_factor=0.01 --set dem.snapshot_interval=0.2 --set dem.t_average=100 --set dem.t_spinup_max=400 \
    --set dem.checkpoint_interval=25 --set 'dem.realizations="auto"' \
    --set 'scene.stages=["dem","compare","report"]' "$@" || echo "== $name: failed"
}
run vfs044 --set box.phi_avg=0.44
run vfs044_dt002 --set box.phi_avg=0.44 --set dem.dt_factor=0.02
run vfs044_dt004 --set box.phi_avg=0.44 --set dem.dt_factor=0.04
# (the 0.36 and 0.52 points at 2 x 100 were run with snapshots only in session 4, runs/vfs0*_r2.)
# The vfs target (compaction/dilation ratios to 10 %) needs 2 x 200 time units of averaging:
run vfs036_t200 --set box.phi_avg=0.36 --set dem.t_average=200
run vfs044_t200 --set box.phi_avg=0.44 --set dem.t_average=200
run vfs052_t200 --set box.phi_avg=0.52 --set dem.t_average=200
# The last point of the time-step study on the vfs 0.44 point: one realization of 100 time units
# (its standard error is then about 1.4x the others'), so that it takes one core, not both, for
# the ~2.5 h that dt 0.005 costs:
run vfs044_dt0005_r1 --set box.phi_avg=0.44 --set dem.dt_factor=0.005 --set dem.realizations=1
