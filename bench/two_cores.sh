#!/usr/bin/env bash
# Results per wall hour from 1 to 2 cores with default settings (issue 17 item 2): the vfs 0.44
# point (cases/paper/lambda_18.toml, 1513 particles) with 2 realizations, as whole processes,
# once with --jobs 1 (one core: the realizations one after the other) and once with the
# defaults (--jobs not given: chosen, docs/scaleout.md), interleaved over R rounds so that the
# drift of a shared machine falls on both alike. Prints each wall time and the ratio
# serial / default (= results per hour on 2 cores over 1), and checks that both give the same
# numbers (they must: who runs a realization does not change it).
#
#   bench/two_cores.sh [--rounds R] [--t T] [--build-dir DIR]    (T: spin-up and averaging each)
set -euo pipefail
cd "$(dirname "$0")/.."
rounds=2 t=20 build=build
while [[ $# -gt 0 ]]; do
    case "$1" in
        --rounds) rounds="$2"; shift 2 ;;
        --t) t="$2"; shift 2 ;;
        --build-dir) build="$2"; shift 2 ;;
        *) echo "two_cores.sh: unknown option $1" >&2; exit 2 ;;
    esac
done
B="$build/app/bedwave"
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
sets=(--set box.phi_avg=0.44 --set dem.realizations=2 --set dem.t_spinup="$t"
      --set dem.t_average="$t" --set dem.checkpoint_interval=0 --set 'scene.stages=["dem"]')
run() {  # name, extra args; prints the wall seconds
    local t0 t1
    t0=$(date +%s.%N)
    "$B" -q run cases/paper/lambda_18.toml -o "$out/$1" "${sets[@]}" "${@:2}" >/dev/null 2>&1
    t1=$(date +%s.%N)
    awk -v a="$t0" -v b="$t1" 'BEGIN {print b - a}'
}
ratios=()
for r in $(seq 1 "$rounds"); do
    if (( r % 2 )); then
        s=$(run serial --jobs 1); d=$(run default)
    else
        d=$(run default); s=$(run serial --jobs 1)
    fi
    ratio=$(awk -v s="$s" -v d="$d" 'BEGIN {print s / d}')
    ratios+=("$ratio")
    printf 'round %d: --jobs 1 %.1f s, default %.1f s, results per hour 2 cores / 1 core %.3f\n' \
        "$r" "$s" "$d" "$ratio"
    grep -o '"reason": "[^"]*"' "$out/default/summary.json" | head -1
    # The headline estimates (value and standard error) must be the same bytes.
    est() { sed -n '/"estimates"/,/"errors"/p' "$out/$1/summary.json"; }
    [[ "$(est serial)" == "$(est default)" ]] ||
        { echo "two_cores.sh: dem.estimates differ between --jobs 1 and the default" >&2; exit 1; }
    rm -rf "$out/serial" "$out/default"
done
printf 'median ratio: %s (%d rounds; load average now %s)\n' \
    "$(printf '%s\n' "${ratios[@]}" | sort -g | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR+1)/2] : (a[NR/2] + a[NR/2+1]) / 2}')" \
    "$rounds" "$(cut -d' ' -f1 /proc/loadavg)"
