#!/usr/bin/env bash
# Installs the Debian packages roasweep needs, only those missing. Sourced or run by
# test.sh, reproduce.sh, nightly.sh. Needs root (or sudo) when something is missing.
set -euo pipefail
ROASWEEP_PACKAGES=(
  g++ cmake ninja-build make pkg-config git lld
  libeigen3-dev libsundials-dev libhdf5-dev hdf5-tools zlib1g-dev libboost-math-dev
  googletest libgtest-dev libbenchmark-dev libcli11-dev libtomlplusplus-dev nlohmann-json3-dev
  python3 python3-h5py python3-matplotlib python3-numpy
  python3-dev pybind11-dev python3-xarray python3-h5netcdf python3-pytest
  libnlopt-cxx-dev  # bench/design_nlopt.cpp only: the design against NLopt (docs/design.md)
)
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
  $SUDO apt-get update -q >&2
  $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}" >&2
fi
