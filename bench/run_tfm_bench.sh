#!/usr/bin/env bash
# Two-fluid work-precision benchmark (SPEC 9; tables in docs/numerics.md).
#   bench/run_tfm_bench.sh [--quick] [--map] [--build-dir DIR]
# --quick: smoke run (< 30 s, what CI runs); --map: also print the Hopf-point maps.
# Builds bedwave_tfm_bench in DIR (default build-tfmbench) if needed.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$here/build-tfmbench"
quick=""
map=0
while [ $# -gt 0 ]; do
  case "$1" in
    --quick) quick="--quick" ;;
    --map) map=1 ;;
    --build-dir) build="$2"; shift ;;
    *) echo "usage: $0 [--quick] [--map] [--build-dir DIR]" >&2; exit 2 ;;
  esac
  shift
done
if [ ! -x "$build/bedwave_tfm_bench" ]; then
  cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=Release > /dev/null
fi
cmake --build "$build" -j2 --target bedwave_tfm_bench > /dev/null
echo "# $(date -u +%FT%TZ) $(uname -m), $(nproc) cores; bedwave_tfm_bench $quick"
"$build/bedwave_tfm_bench" $quick
if [ "$map" = 1 ]; then
  echo
  "$build/bedwave_tfm_bench" --map
fi
