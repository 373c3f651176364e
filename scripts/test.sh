#!/usr/bin/env bash
# The README's second command (and what .ci/run calls): install what is missing (and
# clang-format), check that every C++ file follows .clang-format (scripts/check_format.sh),
# build with warnings as errors, run the whole test suite with ctest; then configure and build
# the variant without LAMMPS and check that dem.backend = "lammps" is refused there by name.
# Fails when any step fails.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh clang-format
bash scripts/check_format.sh
BUILD=${BUILD_DIR:-build-ci}
BUILD_DIR=$BUILD bash scripts/build.sh -DBEDWAVE_WERROR=ON
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
ctest --test-dir "$BUILD" --output-on-failure -j2 --timeout 900
bash scripts/check_without_lammps.sh "$BUILD-nolammps"
