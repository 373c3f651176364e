#!/usr/bin/env bash
# The README's first command: install what is missing, build the command line only (not the
# ~300 test programs), run cases/quickstart.toml (stages dem, compare, report) and print its
# result: wave present, speed, amplitude and plateau phi with their standard errors, and the
# path of report.html. Extra arguments go to `bedwave run`.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" --target bedwave
./build/app/bedwave run cases/quickstart.toml --out runs/quickstart "$@"
