#!/usr/bin/env bash
# The build without the LAMMPS backend (BEDWAVE_LAMMPS=OFF, as on a machine without
# liblammps-dev): it configures and builds with -Werror, its backend test passes (availability
# false, the backend refused naming the package), and `bedwave run` of a LAMMPS scene exits 2
# with a message naming dem.backend and liblammps-dev. Called by scripts/test.sh.
#
# It is also the portable build (BEDWAVE_NATIVE=OFF: the x86-64 baseline, no -march=native), and
# it runs the golden test: the DEM trajectories of the portable build and of the default build
# (dem/ for this CPU) must give the same golden numbers (1e-12 relative, which a chaotic DEM run
# meets only if the two trajectories are bit for bit the same).
set -euo pipefail
cd "$(dirname "$0")/.."
B=${1:-build-nolammps}
cmake -S . -B "$B" -DCMAKE_BUILD_TYPE=Release -DBEDWAVE_WERROR=ON -DBEDWAVE_LAMMPS=OFF \
  -DBEDWAVE_NATIVE=OFF | grep "bedwave: LAMMPS"
cmake --build "$B" -j"$(nproc)" --target bedwave test_app_lammps_backend_test \
  test_app_golden_summary
"$B/tests/test_app_lammps_backend_test" --gtest_brief=1
"$B/tests/test_app_golden_summary" --gtest_brief=1
echo "portable build (BEDWAVE_NATIVE=OFF): the golden DEM, continuum and compare numbers pass"
out=$(mktemp -d)
set +e
msg=$("$B/app/bedwave" run tests/data/lammps_small_tw.toml --out "$out/run" -q 2>&1)
rc=$?
set -e
rm -rf "$out"
if [ $rc -ne 2 ] || ! grep -q 'dem.backend' <<<"$msg" || ! grep -q 'liblammps-dev' <<<"$msg"; then
  echo "FAIL: without LAMMPS, dem.backend = \"lammps\" gave exit $rc: $msg" >&2
  exit 1
fi
echo "without LAMMPS: configure, build and the named refusal (exit 2) pass"
