#!/usr/bin/env bash
# The README's first command: install what is missing, build, run the quickstart scene.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
bash scripts/build.sh
./build/app/bedwave run cases/quickstart.toml --out runs/quickstart "$@"
echo "outputs in runs/quickstart: summary.json, results.h5, scene.toml"
