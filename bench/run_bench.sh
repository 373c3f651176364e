#!/usr/bin/env bash
# DEM throughput: bedwave vs LAMMPS on the same scene, in the same run (SPEC 9).
#
#   bench/run_bench.sh [--steps N] [--build-dir DIR] [--out DIR]
#
# 1. Benchmark scene (10 x 10 x 18, phi 0.44, k_n 2e5, e 0.9, mu 0.1, dt = 0.01 t_c, no gas, no
#    gravity, T0 = 1, 20000 steps by default): bedwave on one thread, then LAMMPS
#    (pair_style gran/hooke/history, same N, box, k_n, k_t, gamma_n/m*, gamma_t = 0, mu, dt and
#    the same initial configuration via a data file written by dem_bench), one MPI task, one
#    thread. Prints particle-steps/s of both and the ratio.
# 2. Travelling-wave scene (gas St 55 and gravity on): bedwave with 1 and 2 threads, speed-up.
# 3. The paper's travelling-wave scene (cases/paper/lambda_18.toml, plug start, dt 0.01 t_c):
#    `bedwave run` on the native engine and on the LAMMPS backend, in-loop and whole-process
#    rates and their ratio (BEDWAVE_BENCH_TW_T time units of spin-up and of averaging, 10).
#
# Rates are given per wall second and per CPU second: on a shared machine wall time also counts
# time the process was waiting for a core, and the CPU-time rate is the fairer comparison.
# LAMMPS (Debian package `lammps`) is installed with apt-get when missing.
set -euo pipefail

steps=20000
build_dir="$(cd "$(dirname "$0")/.." && pwd)/build"
out="${TMPDIR:-/tmp}/bedwave_bench"
while [[ $# -gt 0 ]]; do
    case "$1" in
        --steps) steps="$2"; shift 2 ;;
        --build-dir) build_dir="$2"; shift 2 ;;
        --out) out="$2"; shift 2 ;;
        -h|--help) sed -n '2,20p' "$0"; exit 0 ;;
        *) echo "run_bench.sh: unknown option $1" >&2; exit 2 ;;
    esac
done
bench="${DEM_BENCH:-$build_dir/bench/dem_bench}"
if [[ ! -x "$bench" ]]; then
    echo "run_bench.sh: $bench not found (build the dem_bench target, or set DEM_BENCH)" >&2
    exit 2
fi
mkdir -p "$out"

if ! command -v lmp > /dev/null 2>&1; then
    echo "LAMMPS not found: apt-get install -y lammps" >&2
    if [[ $(id -u) -eq 0 ]]; then
        DEBIAN_FRONTEND=noninteractive apt-get install -y -q lammps > "$out/apt.log" 2>&1 || true
    else
        sudo DEBIAN_FRONTEND=noninteractive apt-get install -y -q lammps > "$out/apt.log" 2>&1 || true
    fi
fi

field() { # field NAME LINE -> value after NAME
    awk -v k="$1" '{for (i = 1; i < NF; ++i) if ($i == k) print $(i + 1)}' <<< "$2"
}

echo "== benchmark scene, $steps steps =="
line=$(OMP_NUM_THREADS=1 "$bench" --scene bench --steps "$steps" --threads 1 --lammps-prefix "$out/lammps_bench")
echo "bedwave: $line"
bw_wall=$(field particle_steps_per_s "$line")
bw_cpu=$(field per_cpu_s "$line")
n=$(field particles "$line")

if command -v lmp > /dev/null 2>&1; then
    (cd "$out" && OMP_NUM_THREADS=1 lmp -in lammps_bench.in -log lammps_bench.log -screen none)
    loop=$(grep -m1 "^Loop time" "$out/lammps_bench.log")
    cpu_use=$(grep -m1 "% CPU use" "$out/lammps_bench.log" | awk '{print $1}' | tr -d '%')
    lt=$(awk '{print $4}' <<< "$loop")
    lmp_wall=$(awk -v n="$n" -v s="$steps" -v t="$lt" 'BEGIN {printf "%.6g", n * s / t}')
    lmp_cpu=$(awk -v n="$n" -v s="$steps" -v t="$lt" -v c="$cpu_use" 'BEGIN {printf "%.6g", n * s / (t * c / 100)}')
    echo "LAMMPS:  $loop ($cpu_use% CPU)"
    printf "particle-steps/s  bedwave %s (per CPU s %s)  LAMMPS %s (per CPU s %s)\n" \
        "$bw_wall" "$bw_cpu" "$lmp_wall" "$lmp_cpu"
    awk -v a="$bw_wall" -v b="$lmp_wall" -v c="$bw_cpu" -v d="$lmp_cpu" \
        'BEGIN {printf "ratio bedwave/LAMMPS: wall %.2f  cpu %.2f  (target >= 2)\n", a / b, c / d}'
else
    echo "LAMMPS unavailable: peer comparison skipped" >&2
fi

echo "== travelling-wave scene (gas, gravity), $steps steps =="
# OMP_WAIT_POLICY=passive: threads sleep at barriers instead of spinning. On an idle machine
# spinning (the default) is faster; on a loaded one a spinning thread steals the core of the
# thread it waits for, and the default policy can be many times slower. Both are printed.
one=$("$bench" --scene tw --steps "$steps" --threads 1)
echo "1 thread:            $one"
a=$(field particle_steps_per_s "$one")
for policy in default passive; do
    if [[ $policy == passive ]]; then
        two=$(OMP_WAIT_POLICY=passive "$bench" --scene tw --steps "$steps" --threads 2)
    else
        two=$("$bench" --scene tw --steps "$steps" --threads 2)
    fi
    echo "2 threads ($policy): $two"
    awk -v a="$a" -v b="$(field particle_steps_per_s "$two")" -v p="$policy" \
        'BEGIN {printf "speed-up 1 -> 2 threads (wall, %s wait policy): %.2f  (target >= 1.7)\n", p, b / a}'
done
echo "== the paper's travelling-wave scene: native against the LAMMPS backend, one core each =="
# cases/paper/lambda_18.toml at the paper's dt = 0.01 t_c from its plug start (1513 particles),
# each backend as a whole `bedwave run` (dem stage only, one realization, no checkpoints):
# the in-loop rate is the run's own dem.particle_steps_per_s_loop (the stepping), the whole-process
# rate N x steps over the process's wall time (start-up, spin-up checks, observers, output).
# The same simulated time on both; their trajectories differ (docs/lammps_backend.md).
bedwave="$build_dir/app/bedwave"
root="$(cd "$(dirname "$0")/.." && pwd)"
tw_t="${BEDWAVE_BENCH_TW_T:-10}"
declare -A tw_loop tw_whole
for backend in native lammps; do
    d="$out/tw_$backend"
    rm -rf "$d"
    t0=$(date +%s.%N)
    if ! OMP_NUM_THREADS=1 "$bedwave" -q run "$root/cases/paper/lambda_18.toml" -o "$d" \
        --set "dem.backend=\"$backend\"" --set dem.dt_factor=0.01 --set dem.realizations=1 \
        --set dem.threads=1 --set dem.t_spinup="$tw_t" --set dem.t_average="$tw_t" \
        --set dem.checkpoint_interval=0 --set 'scene.stages=["dem"]' > "$d.log" 2>&1; then
        echo "$backend: failed (see $d.log)"; continue
    fi
    t1=$(date +%s.%N)
    loop=$(grep -m1 '"particle_steps_per_s_loop"' "$d/summary.json" | sed 's/.*: //; s/,//')
    steps=$(grep -m1 '"steps"' "$d/summary.json" | tr -dc '0-9')
    np=$(grep -m1 '"particles"' "$d/summary.json" | tr -dc '0-9')
    whole=$(awk -v n="$np" -v s="$steps" -v a="$t0" -v b="$t1" 'BEGIN {printf "%.4g", n * s / (b - a)}')
    tw_loop[$backend]=$loop
    tw_whole[$backend]=$whole
    printf "%-7s %s particles, %s steps: in the loop %.4g particle-steps/s, whole process %s\n" \
        "$backend" "$np" "$steps" "$loop" "$whole"
done
if [[ -n ${tw_loop[native]:-} && -n ${tw_loop[lammps]:-} ]]; then
    awk -v a="${tw_loop[native]}" -v b="${tw_loop[lammps]}" -v c="${tw_whole[native]}" \
        -v d="${tw_whole[lammps]}" 'BEGIN {printf "ratio native/LAMMPS backend: in the loop %.2f, whole process %.2f  (target >= 2; in-loop target >= 5e7: %s)\n", a / b, c / d, (a >= 5e7 ? "met" : "not met")}'
fi
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg) on $(nproc) cores"
