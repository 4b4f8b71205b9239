#!/usr/bin/env bash
# Installs the Debian packages roasweep needs, only those missing. Run by test.sh,
# reproduce.sh, nightly.sh. Needs root (or sudo) when something is missing.
#   scripts/deps.sh            all of them
#   scripts/deps.sh build      those that configuring and building need
#   scripts/deps.sh runtime    the rest: what only the tests and plots run (test.sh installs
#                              these in the background while the Release build compiles)
set -euo pipefail
BUILD_PACKAGES=(
  g++ cmake ninja-build make pkg-config git lld
  libeigen3-dev libsundials-dev libhdf5-dev zlib1g-dev libboost-math-dev
  googletest libgtest-dev libbenchmark-dev libcli11-dev libtomlplusplus-dev nlohmann-json3-dev
  python3 python3-dev pybind11-dev  # the Python module (cmake looks for them)
  libnlopt-cxx-dev  # bench/design_nlopt.cpp only: the design against NLopt (docs/design.md)
)
RUNTIME_PACKAGES=(
  hdf5-tools python3-h5py python3-matplotlib python3-numpy
  python3-xarray python3-h5netcdf python3-pytest
)
case "${1:-all}" in
  all) ROASWEEP_PACKAGES=("${BUILD_PACKAGES[@]}" "${RUNTIME_PACKAGES[@]}") ;;
  build) ROASWEEP_PACKAGES=("${BUILD_PACKAGES[@]}") ;;
  runtime) ROASWEEP_PACKAGES=("${RUNTIME_PACKAGES[@]}") ;;
  *) echo "usage: scripts/deps.sh [all|build|runtime]" >&2; exit 2 ;;
esac
wanted=("${ROASWEEP_PACKAGES[@]}" ${ROASWEEP_EXTRA_PACKAGES:-})
# One dpkg-query for all of them (a package it does not know is simply not listed).
declare -A installed=()
while read -r name state; do
  [ "$state" = "install ok installed" ] && installed[${name%%:*}]=1
done < <(dpkg-query -W -f='${Package} ${Status}\n' "${wanted[@]}" 2>/dev/null || true)
missing=()
for p in "${wanted[@]}"; do
  [ -n "${installed[$p]:-}" ] || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "deps: installing ${missing[*]}" >&2
  SUDO=""
  if [ "$(id -u)" != 0 ]; then SUDO="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  # (not again when the package lists were fetched in the last half hour: `test.sh` calls
  # this twice, for the build and then for the tests' packages)
  stamp=/tmp/roasweep-apt-update.stamp
  if [ -z "$(find "$stamp" -mmin -30 2>/dev/null)" ]; then
    $SUDO apt-get update -q >&2
    touch "$stamp" 2>/dev/null || true
  fi
  $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}" >&2
fi
