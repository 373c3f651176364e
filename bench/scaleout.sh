#!/usr/bin/env bash
# Strong and weak scaling of the DEM from 1 to 2 ranks (threads) on the 40 x 40 x 72 box
# (issue 17; results in docs/scaleout.md "One box on 1 and 2 cores").
#
#   bench/scaleout.sh [--steps N] [--rounds R] [--max-wall S] [--quick] [--bedwave BIN]
#                     [--out DIR] [--box LX,LY,LZ]
#
# The scene is the paper's travelling wave (cases/paper/lambda_18.toml: phi_avg 0.44, St 55,
# gravity, e 0.9, mu 0.1, k_n 2e5, plug start) at the paper's dt = 0.01 t_c, in the box
# LX x LY x LZ (default 40 x 40 x 72, 96807 particles) and in LX x LY x LZ/2 (half the particles)
# for the weak scaling. Each run is a whole `bedwave run` (dem stage, one realization) of about N
# steps (default 4000, rounded to whole snapshot intervals: 3892): the spin-up, then 2 snapshots
# of averaging, a snapshot every 0.02 time units (the paper's sample spacing, 0.2 / 10 samples;
# with --quick or a small N every N/4 steps), so that the LAMMPS backend runs in segments of the
# paper's length. Six runs per round:
#
#   L1  dem.backend = "lammps", mpiexec -n 1      full box     L1h  the same, half box
#   L2  dem.backend = "lammps", mpiexec -n 2      full box
#   N1  native engine, dem.threads = 1            full box     N1h  the same, half box
#   N2  native engine, dem.threads = 2            full box
#
# in the order L1 L2 N1 N2 L1h N1h, reversed in every second round, so that the drift of a
# shared machine falls on both rank counts alike. Rates are particle-steps per second: "loop" is
# the run's own summary dem.particle_steps_per_s_loop (the stepping alone: LAMMPS's segment
# set-ups and the gas coupling's reductions included, observers and output not), "whole" is
# N x steps over the process's wall time (mpiexec, start-up, initial state, observers, output).
# Also printed: "dem s", the run's summary dem.wall_s (the DEM driver: stepping, snapshots,
# observers), and "obs s", dem.observer_wall_s (the observers' share of it; on the LAMMPS backend
# with the gathers, which every rank does for the full box).
#
#   strong efficiency = rate(2) / (2 rate(1))               same box
#   weak efficiency   = (rate(2) / 2) / rate(1, half box)   same particles per rank (or thread)
#
# Physics check: the native engine's summary (timings aside) must be the same bytes on 1 and 2
# threads (it is bit-identical across thread counts); the LAMMPS backend's box T, pressure, U_s
# and wave amplitude on 1 and 2 ranks are printed with their relative difference (they differ
# by amplified round-off: docs/lammps_backend.md).
#
# --quick: 10 x 10 x 18 (and 10 x 10 x 9), 400 steps: a smoke test, not a measurement.
# --max-wall S: start no further round when the rounds so far project past S seconds in total.
# Needs python3 (the summaries) and, for the LAMMPS rows, mpiexec and a bedwave built with
# liblammps-dev; MPIEXEC and MPIEXEC_ARGS override the launcher (OpenMPI as root: the script
# sets OMPI_ALLOW_RUN_AS_ROOT). Run it on an otherwise idle machine: two ranks or threads on two
# cores that also run other jobs measure the other jobs.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
steps="" rounds=1 max_wall=0 quick=0 box="" out="${TMPDIR:-/tmp}/bedwave_scaleout"
bedwave="$root/build/app/bedwave"
while [[ $# -gt 0 ]]; do
    case "$1" in
        --steps) steps="$2"; shift 2 ;;
        --rounds) rounds="$2"; shift 2 ;;
        --max-wall) max_wall="$2"; shift 2 ;;
        --quick) quick=1; shift ;;
        --bedwave) bedwave="$2"; shift 2 ;;
        --out) out="$2"; shift 2 ;;
        --box) box="$2"; shift 2 ;;
        -h|--help) sed -n '2,40p' "$0"; exit 0 ;;
        *) echo "scaleout.sh: unknown option $1" >&2; exit 2 ;;
    esac
done
if (( quick )); then : "${box:=10,10,18}" "${steps:=400}"; fi
: "${box:=40,40,72}" "${steps:=4000}"
IFS=, read -r lx ly lz <<< "$box"
half_lz=$(awk -v z="$lz" 'BEGIN {print z / 2}')
[[ -x "$bedwave" ]] || { echo "scaleout.sh: $bedwave not found (--bedwave BIN)" >&2; exit 2; }
mpiexec="${MPIEXEC:-mpiexec}"
read -r -a mpiexec_args <<< "${MPIEXEC_ARGS:-}"
if [[ $(id -u) -eq 0 ]]; then export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1; fi
scene="$root/cases/paper/lambda_18.toml"
mkdir -p "$out"

key() {  # key FILE DOTTED.KEY -> value from a summary.json
    python3 -c 'import json, sys
v = json.load(open(sys.argv[1]))
for k in sys.argv[2].split("."): v = v[k]
print(repr(v) if isinstance(v, float) else v)' "$1" "$2"
}

# dt and the particle counts from the effective scene of a run that does no DEM work.
derived() {  # derived BOXSIZE NAME -> [derived] NAME
    local d="$out/probe"
    rm -rf "$d"
    "$bedwave" -q run "$scene" -o "$d" --set dem.dt_factor=0.01 --set "box.size=[$1]" \
        --set 'scene.stages=["stability"]' > /dev/null
    awk -v k="$2" '/^\[derived\]/ {on = 1; next} /^\[/ {on = 0} on && $1 == k {print $3}' \
        "$d/scene.toml"
}
dt=$(derived "$lx,$ly,$lz" dt)
n_full=$(derived "$lx,$ly,$lz" particles)
n_half=$(derived "$lx,$ly,$half_lz" particles)
# The steps of each phase as multiples of dt (17 digits), so that N is what runs.
# The driver spins up in whole snapshot intervals: N is rounded to a whole number of them.
k_snap=$(awk -v dt="$dt" -v n="$steps" 'BEGIN {k = int(0.02 / dt + 0.5); if (4 * k > n) k = int(n / 4); print (k < 1) ? 1 : k}')
n_spin=$(awk -v k="$k_snap" -v n="$steps" 'BEGIN {s = int((n - 2 * k) / k + 0.5); print (s < 1) ? 1 : s}')
t_of() { awk -v k="$1" -v dt="$dt" 'BEGIN {printf "%.17g", k * dt}'; }
sets=(--set dem.dt_factor=0.01 --set dem.realizations=1 --set "dem.t_spinup=$(t_of $((n_spin * k_snap)))"
      --set "dem.t_average=$(t_of $((2 * k_snap)))" --set "dem.snapshot_interval=$(t_of "$k_snap")"
      --set coarse.samples_per_snapshot=1 --set 'scene.stages=["dem"]')
echo "scene: $scene, dt = $dt (0.01 t_c), $(((n_spin + 2) * k_snap)) steps per run:" \
    "$n_spin snapshots of spin-up and 2 of averaging, one every $k_snap steps"
echo "boxes: $lx x $ly x $lz ($n_full particles), $lx x $ly x $half_lz ($n_half particles)"
echo "bedwave: $("$bedwave" --version), $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg)"

run() {  # run NAME: one `bedwave run`; prints "NAME particles steps wall loop whole dem obs"
    local name="$1" z="$lz" launch=() extra=() t0 t1 d="$out/$1"
    case "$name" in *h) z="$half_lz" ;; esac
    case "$name" in
        L1*) launch=("$mpiexec" -n 1 "${mpiexec_args[@]}"); extra=(--set 'dem.backend="lammps"') ;;
        L2) launch=("$mpiexec" -n 2 "${mpiexec_args[@]}"); extra=(--set 'dem.backend="lammps"') ;;
        N1*) extra=(--set dem.threads=1) ;;
        N2) extra=(--set dem.threads=2) ;;
    esac
    local omp=1
    [[ $name == N2 ]] && omp=2
    rm -rf "$d"
    t0=$(date +%s.%N)
    if ! OMP_NUM_THREADS=$omp "${launch[@]}" "$bedwave" -q run "$scene" -o "$d" \
        --set "box.size=[$lx,$ly,$z]" "${sets[@]}" "${extra[@]}" > "$d.log" 2>&1; then
        echo "scaleout.sh: run $name failed (see $d.log)" >&2
        return 1
    fi
    t1=$(date +%s.%N)
    local np st loop dem obs
    np=$(key "$d/summary.json" dem.particles)
    st=$(key "$d/summary.json" dem.steps)
    loop=$(key "$d/summary.json" dem.particle_steps_per_s_loop)
    dem=$(key "$d/summary.json" dem.wall_s)
    obs=$(key "$d/summary.json" dem.observer_wall_s)
    awk -v m="$name" -v n="$np" -v s="$st" -v a="$t0" -v b="$t1" -v l="$loop" -v w="$dem" \
        -v o="$obs" 'BEGIN {printf "%s %d %d %.2f %.4g %.4g %.2f %.2f\n", m, n, s, b - a, l,
                            n * s / (b - a), w, o}'
}

# Timings aside (the keys tests/regression/app_golden_summary.cpp skips), the native summaries of
# 1 and 2 threads must be equal; the LAMMPS ranks' physics side by side.
physics() {  # physics DIR_N1 DIR_N2 DIR_L1 DIR_L2
    python3 - "$@" <<'EOF'
import json, sys
varying = {"wall_s", "particle_steps_per_s", "particle_steps_per_s_loop", "observer_wall_s",
           "projected_wall_s", "stage_wall_s", "version"}
def strip(v):
    if isinstance(v, dict): return {k: strip(x) for k, x in v.items() if k not in varying}
    if isinstance(v, list): return [strip(x) for x in v]
    return v
dem = [json.load(open(d + "/summary.json"))["dem"] for d in sys.argv[1:]]
same = json.dumps(strip(dem[0]), sort_keys=True) == json.dumps(strip(dem[1]), sort_keys=True)
print("native 1 vs 2 threads: summary dem (timings aside) %s" %
      ("identical" if same else "DIFFERENT"))
for name, get in [("box T", lambda d: d["box_average"]["temperature"]),
                  ("box pressure", lambda d: d["box_average"]["pressure"]),
                  ("U_s", lambda d: d["superficial_velocity"]),
                  ("wave amplitude", lambda d: d["wave"]["amplitude"])]:
    a, b = get(dem[2]), get(dem[3])
    rel = abs(a - b) / abs(a) if a else float("nan")
    print("LAMMPS 1 vs 2 ranks: %-14s %.10g  %.10g  (relative difference %.2g)" % (name, a, b, rel))
sys.exit(0 if same else 1)
EOF
}

order=(L1 L2 N1 N2 L1h N1h)
declare -A rows
started=$(date +%s)
status=0
for r in $(seq 1 "$rounds"); do
    now=$(date +%s)
    if (( r > 1 && max_wall > 0 )) &&
        (( (now - started) * r / (r - 1) > max_wall )); then
        echo "round $r not started: it would end after --max-wall $max_wall s"
        break
    fi
    names=("${order[@]}")
    if (( r % 2 == 0 )); then names=(N1h L1h N2 N1 L2 L1); fi
    echo "== round $r =="
    for name in "${names[@]}"; do
        rows[$r.$name]=$(run "$name") || exit 1
        echo "${rows[$r.$name]}"
    done
    physics "$out/N1" "$out/N2" "$out/L1" "$out/L2" || status=1
    printf '%-4s %-8s %-10s %9s %6s %7s %7s %7s %11s %11s\n' run backend ranks particles steps \
        "wall s" "dem s" "obs s" "loop p-s/s" "whole p-s/s"
    for name in "${order[@]}"; do
        read -r _ np st wall loop whole dem obs <<< "${rows[$r.$name]}"
        case "$name" in
            L*) be=lammps ;;
            *) be=native ;;
        esac
        case "$name" in
            L1*) rt="1 rank" ;; L2) rt="2 ranks" ;; N1*) rt="1 thread" ;; N2) rt="2 threads" ;;
        esac
        printf '%-4s %-8s %-10s %9d %6d %7.1f %7.1f %7.2f %11.4g %11.4g\n' "$name" "$be" "$rt" \
            "$np" "$st" "$wall" "$dem" "$obs" "$loop" "$whole"
    done
    for be in L N; do
        read -r _ n1 _ _ l1 w1 <<< "${rows[$r.${be}1]}"
        read -r _ n2 _ _ l2 w2 <<< "${rows[$r.${be}2]}"
        read -r _ nh _ _ lh wh <<< "${rows[$r.${be}1h]}"
        awk -v b="$([[ $be == L ]] && echo "LAMMPS 1 -> 2 ranks  " || echo "native 1 -> 2 threads")" \
            -v l1="$l1" -v l2="$l2" -v lh="$lh" -v w1="$w1" -v w2="$w2" -v wh="$wh" \
            'BEGIN {printf "%s  strong: loop %.2f, whole %.2f   weak: loop %.2f, whole %.2f\n",
                    b, l2 / (2 * l1), w2 / (2 * w1), l2 / (2 * lh), w2 / (2 * wh)}'
    done
done
echo "load average at the end: $(cut -d' ' -f1-3 /proc/loadavg)"
exit "$status"
