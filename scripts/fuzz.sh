#!/usr/bin/env bash
# Fuzz the scene parser (and the --set override parser) with libFuzzer + ASan + UBSan.
#
#   scripts/fuzz.sh [SECONDS] [TARGET]    SECONDS default 60; TARGET one of
#       scene_fuzz     (default) scene TOML text      fuzz/scene_fuzz.cpp     seeds fuzz/corpus
#       override_fuzz  --set key=value lines           fuzz/override_fuzz.cpp  fuzz/corpus_override
#       all            each of the two for SECONDS
#
# Configures a separate clang build in build-fuzz/ (BUILD_DIR to change), builds only the
# fuzz target, and runs it for SECONDS, reading the committed seeds and writing new inputs to a
# scratch corpus in the build directory (the seeds are never modified). Exits non-zero on any finding (crash, sanitizer report, uncaught exception
# other than bedwave::InputError, timeout of one input, leak, out-of-memory); the reproducer is
# left in $BUILD_DIR/findings-TARGET/ and can be replayed with
#   $BUILD_DIR/fuzz/TARGET $BUILD_DIR/findings-TARGET/crash-...
set -euo pipefail

seconds="${1:-60}"
if ! [[ "$seconds" =~ ^[0-9]+$ ]] || [ "$seconds" -lt 1 ]; then
  echo "usage: $0 [SECONDS] [scene_fuzz|override_fuzz|all]   (SECONDS a positive integer, default 60)" >&2
  exit 2
fi
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
target="${2:-scene_fuzz}"
if [ "$target" = all ]; then
  status=0
  for t in scene_fuzz override_fuzz; do "$0" "$seconds" "$t" || status=1; done
  exit "$status"
fi
case "$target" in
  scene_fuzz) seeds=corpus; dict_opt=(-dict="$root/fuzz/scene.dict") ;;
  override_fuzz) seeds=corpus_override; dict_opt=(-dict="$root/fuzz/scene.dict") ;;
  *) echo "$0: unknown target '$target' (scene_fuzz, override_fuzz or all)" >&2; exit 2 ;;
esac

build="${BUILD_DIR:-$root/build-fuzz}"
jobs="${JOBS:-2}"

CC="${CC:-clang}" CXX="${CXX:-clang++}" cmake -S "$root" -B "$build" \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DBEDWAVE_FUZZ=ON -DBEDWAVE_TESTS=OFF >/dev/null
cmake --build "$build" -j"$jobs" --target "$target"

work="$build/corpus-work-$target"
findings="$build/findings-$target"
mkdir -p "$work" "$findings"
rm -f "$findings"/crash-* "$findings"/leak-* "$findings"/timeout-* "$findings"/oom-*

# One input taking > 10 s or > 2 GB is a finding (a scene parser has no reason for either).
# New interesting inputs go to the scratch corpus (first directory); the seeds are read only.
set +e
"$build/fuzz/$target" "$work" "$root/fuzz/$seeds" "${dict_opt[@]}" \
  -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=4096 \
  -artifact_prefix="$findings/" -print_final_stats=1
rc=$?
set -e

if [ "$rc" -ne 0 ] || compgen -G "$findings/*-*" >/dev/null; then
  echo "fuzz: FINDING (exit $rc); reproducers in $findings:" >&2
  ls -1 "$findings" >&2 || true
  exit 1
fi
echo "fuzz: no findings in ${seconds} s"
