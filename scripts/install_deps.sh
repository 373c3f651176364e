#!/usr/bin/env bash
# Installs the Debian 12 packages bedwave needs, only those missing (run as root); extra
# package names given as arguments are installed too.
# Everything comes from Debian's archive: nothing is downloaded or vendored at build time.
set -euo pipefail
PKGS=(build-essential cmake pkg-config git
      libeigen3-dev libsundials-dev petsc-dev libhdf5-dev libgsl-dev
      libgtest-dev libtomlplusplus-dev libcli11-dev nlohmann-json3-dev libfmt-dev
      gnuplot-nox openmpi-bin
      liblammps-dev lammps)
PKGS+=("$@")  # extra packages a caller needs (scripts/test.sh: clang-format for the format check)
# liblammps-dev + lammps: the optional DEM backend (dem.backend = "lammps"). Both are needed:
# Debian's liblammps-dev ships a CMake package whose LAMMPS::lmp target points at /usr/bin/lmp,
# which only the lammps package installs (without it, bedwave builds with the backend off).
# Every package a find_package() of CMakeLists.txt needs is in this list; the fresh-root check
# (scripts/fresh_machine_check.sh) proves it on an empty Debian 12.
# chromium (optional, for the render check only) is installed on demand by
# scripts/render_report.sh, not here: it is large and nothing else needs it.
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing: ${missing[*]}" >&2
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
