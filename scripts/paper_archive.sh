#!/usr/bin/env bash
# Keeps the numbers of finished paper points beyond the machine that ran them. runs/ is not
# committed, and a new machine (session 13's) starts without it: what a finished point showed
# must then be run again unless it was archived here.
#
#   scripts/paper_archive.sh save SET ...      # runs/paper/SET -> docs/data/paper/SET
#   scripts/paper_archive.sh restore SET ...   # docs/data/paper/SET -> runs/paper/SET
#
# save copies, for every finished run under runs/paper/SET (a summary.json with status
# "complete": the set itself or each sweep point), its summary.json and scene.toml, and the
# set's sweep.json. restore copies them back where runs/paper/SET has no summary.json for that
# point, so that scripts/run_paper_cases.sh (which restores first) skips the finished points:
# a sweep point with a complete summary.json and its scene.toml counts as done. Checkpoints,
# results.h5 and reports stay out (megabytes per point): a restored point's profile figures
# need it run again; its numbers (dem.estimates, compare, the sweep figures drawn from
# summaries) do not. docs/data/README.md says what is archived.
set -euo pipefail
cd "$(dirname "$0")/.."
mode=${1:-}
shift || true
[[ $mode == save || $mode == restore ]] && [[ $# -gt 0 ]] || {
  echo "usage: scripts/paper_archive.sh save|restore SET ..." >&2
  exit 2
}
complete() { grep -q '"status": *"complete"' "$1" 2>/dev/null; }
for set in "$@"; do
  runs=runs/paper/$set
  arch=docs/data/paper/$set
  if [[ $mode == save ]]; then
    [[ -d $runs ]] || { echo "paper_archive: no $runs" >&2; continue; }
    n=0
    while IFS= read -r s; do
      d=$(dirname "$s")
      complete "$s" && [[ -f $d/scene.toml ]] || continue
      rel=${d#"$runs"}
      mkdir -p "$arch$rel"
      cp "$s" "$d/scene.toml" "$arch$rel/"
      n=$((n + 1))
    done < <(find "$runs" -maxdepth 2 -name summary.json | sort)
    [[ -f $runs/sweep.json ]] && mkdir -p "$arch" && cp "$runs/sweep.json" "$arch/"
    echo "paper_archive: $set: $n finished run(s) saved to $arch"
  else
    [[ -d $arch ]] || continue
    n=0
    while IFS= read -r s; do
      d=$(dirname "$s")
      rel=${d#"$arch"}
      [[ -f $runs$rel/summary.json ]] && continue
      mkdir -p "$runs$rel"
      cp "$s" "$d/scene.toml" "$runs$rel/"
      echo "restored from $arch$rel" > "$runs$rel/restored_from_archive.txt"
      n=$((n + 1))
    done < <(find "$arch" -maxdepth 2 -name summary.json | sort)
    [[ -f $arch/sweep.json && ! -f $runs/sweep.json ]] && cp "$arch/sweep.json" "$runs/"
    [[ $n -gt 0 ]] && echo "paper_archive: $set: $n finished run(s) restored from $arch"
  fi
done
exit 0
