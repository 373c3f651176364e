#!/usr/bin/env bash
# Runs every scene of cases/paper/ (the paper's DEM figures) with the comparison and the report:
# HOURS (about 30 - 60 min per 10 x 10 x 18 point on two cores). Not part of CI.
#
#   scripts/run_paper_cases.sh [--jobs K] [--points I,J,...] [NAME ...]     (default: every scene)
#
# --points runs only those points of the (sweep) sets named, in that order: the decisive points
# of a long set first (bedwave run --points; the rest stay "not-selected" until a run without it).
#
# Every point runs 2 realizations (dem.realizations = "auto" on 2 cores: in a sweep two points
# side by side, each its realizations one after the other). Each is sized by its error: t_average =
# "auto" to target_error 0.003 on speed, amplitude and plateau, at least 200 and at most 1000
# time units per realization, dt_factor 0.02 (docs/numerics.md), snapshots every 0.2 with 10
# samples each.
#
# Outputs in runs/paper/<name>/ (a sweep directory for scenes with [sweep], with its own
# report). Interrupted? Run the same command again: finished points are skipped (sweep.json),
# DEM runs continue from their checkpoints (--resume). A point whose scene (its name aside) was
# already run to the end in another set is copied, not run again (--reuse runs/paper): the
# baseline e 0.9, mu 0.1, k_n 2e5, Bo 0, no shear at phi_avg 0.44 is point 0 of ideal, bos,
# stiffness and appendix_sheared. The amps sweep report draws the two-fluid branches of
# cases/tfm/isothermal-05X beside the DEM (`bedwave report DIR --branches RUN ...`).
# (Edit this file by writing a new one and renaming it over: a running bash reads it as it
# goes.) BEDWAVE_BIN=path runs another binary (a copy keeps a long
# run safe from rebuilds). `bedwave status runs/paper/<set>` shows how far a set is.
# docs/reproduction.md says what each set showed. Finished points are archived to docs/data/paper/
# (scripts/paper_archive.sh: their summary.json and scene.toml) and restored from there first,
# so a new machine does not run them again.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=()
points=()
names=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --jobs) jobs=(--jobs "$2"); shift 2 ;;
    --points) points=(--points "$2"); shift 2 ;;
    *) names+=("$1"); shift ;;
  esac
done
if [[ ${#names[@]} -eq 0 ]]; then
  for f in cases/paper/*.toml; do names+=("$(basename "$f" .toml)"); done
fi
B=${BEDWAVE_BIN:-./build/app/bedwave}
[[ -x $B ]] || bash scripts/build.sh
for n in "${names[@]}"; do
  out="runs/paper/$n"
  # Finished points archived by an earlier machine (docs/data/paper/$n) count as done.
  bash scripts/paper_archive.sh restore "$n"
  resume=()
  [[ -d $out ]] && resume=(--resume)
  echo "== $n -> $out ($(date -u +%FT%TZ))"
  mkdir -p runs/paper
  t0=$(date +%s)
  "$B" run "cases/paper/$n.toml" --out "$out" "${jobs[@]}" "${points[@]}" "${resume[@]}" --reuse runs/paper \
      --set 'scene.stages=["dem","compare","report"]' || echo "== $n: some points failed (see $out/sweep.json)"
  branches=()
  if [[ $n == amps ]]; then
    # The paper's amps figure: the DEM amplitudes against the two-fluid amplitude branches of
    # the same phi_avg (cases/tfm/isothermal-05X, about 2 min in all).
    for p in 054 056 058; do
      d=runs/tfm/isothermal-$p
      [[ -f $d/summary.json ]] || "$B" -q run "cases/tfm/isothermal-$p.toml" -o "$d" || true
      [[ -f $d/results.h5 ]] && branches+=(--branches "$d")
    done
  fi
  [[ -d $out && ! -f $out/summary.json ]] && "$B" report "$out" "${branches[@]}" || true
  # Every finished point's summary.json and scene.toml into docs/data/paper/$n (commit them):
  # runs/ does not outlive its machine.
  bash scripts/paper_archive.sh save "$n" || true
  # The wall time of this invocation (a resumed set adds up its lines): docs/performance.md.
  echo "$n $(( $(date +%s) - t0 )) s wall, $(nproc) cores, ended $(date -u +%FT%TZ)" |
    tee -a runs/paper/wall_times.txt
done
