#!/usr/bin/env bash
# Interleaved A/B throughput of two dem_bench builds (say the commit before a change and the
# change), one thread, the scenes of bench/run_bench.sh, interleaved (A B, B A, A B, ...) so
# that the drift of a shared machine falls on both alike. Prints each run and the B/A ratios of the rates per wall
# and per CPU second, run by run (the pairs), then their medians.
#
#   bench/ab_bench.sh OLD_DEM_BENCH NEW_DEM_BENCH [--rounds R] [--steps N] [--scenes "bench tw"]
#
# Scene "wave" is tw-plug started from a developed wave: dem_bench --checkpoint
# $BENCH_WAVE_CHECKPOINT (default runs/vfs_errors/vfs044/realization_0/checkpoint.bin, a
# realization of scripts/run_vfs_errors.sh; any native checkpoint of the 10 x 10 x 18, phi 0.44,
# dt 0.01 t_c scene will do). Each pair's state digests must agree (a bit-identical change).
set -euo pipefail

if [[ $# -lt 2 ]]; then sed -n '2,8p' "$0"; exit 2; fi
a="$1" b="$2"
shift 2
rounds=5
steps=100000
scenes="bench tw"
while [[ $# -gt 0 ]]; do
    case "$1" in
        --rounds) rounds="$2"; shift 2 ;;
        --steps) steps="$2"; shift 2 ;;
        --scenes) scenes="$2"; shift 2 ;;
        *) echo "ab_bench.sh: unknown option $1" >&2; exit 2 ;;
    esac
done

field() { awk -v k="$1" '{for (i = 1; i < NF; ++i) if ($i == k) print $(i + 1)}' <<< "$2"; }
wave_ckpt="${BENCH_WAVE_CHECKPOINT:-$(cd "$(dirname "$0")/.." && pwd)/runs/vfs_errors/vfs044/realization_0/checkpoint.bin}"
run() {
    if [[ $2 == wave ]]; then
        OMP_NUM_THREADS=1 "$1" --scene tw-plug --checkpoint "$wave_ckpt" --steps "$steps" --threads 1
    else
        OMP_NUM_THREADS=1 "$1" --scene "$2" --steps "$steps" --threads 1
    fi
}

for scene in $scenes; do
    echo "== $scene, $steps steps, $rounds rounds, A = $a, B = $b =="
    ratios_wall=() ratios_cpu=()
    for ((k = 1; k <= rounds; ++k)); do
        # A B, then B A in the next round (so neither build always runs second).
        if ((k % 2)); then
            la=$(run "$a" "$scene")
            lb=$(run "$b" "$scene")
        else
            lb=$(run "$b" "$scene")
            la=$(run "$a" "$scene")
        fi
        echo "A: $la"
        echo "B: $lb"
        [[ "$(field T_end "$la")" == "$(field T_end "$lb")" ]] || echo "T_end differs between A and B"
        [[ "$(field state_digest "$la")" == "$(field state_digest "$lb")" ]] ||
            echo "state_digest differs between A and B: the trajectories are not bit-identical"
        ratios_wall+=("$(awk -v x="$(field particle_steps_per_s "$lb")" -v y="$(field particle_steps_per_s "$la")" 'BEGIN {printf "%.3f", x / y}')")
        ratios_cpu+=("$(awk -v x="$(field per_cpu_s "$lb")" -v y="$(field per_cpu_s "$la")" 'BEGIN {printf "%.3f", x / y}')")
    done
    median() { printf "%s\n" "$@" | sort -g | awk '{v[NR] = $1} END {print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}'; }
    echo "$scene B/A wall: ${ratios_wall[*]}  median $(median "${ratios_wall[@]}")"
    echo "$scene B/A cpu:  ${ratios_cpu[*]}  median $(median "${ratios_cpu[@]}")"
done
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg) on $(nproc) cores"
