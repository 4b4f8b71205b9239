#!/usr/bin/env bash
# Configures a preset of CMakePresets.json quietly: `scripts/configure.sh PRESET`. A build
# folder configured earlier with another generator (the presets name Ninja) keeps its
# objects but gets a fresh cache, instead of cmake's "does not match the generator" error.
set -euo pipefail
cd "$(dirname "$0")/.."
preset=${1:?usage: scripts/configure.sh PRESET}
cache="build/$preset/CMakeCache.txt"
if [ -f "$cache" ] && ! grep -qx 'CMAKE_GENERATOR:INTERNAL=Ninja' "$cache"; then
  echo "configure: build/$preset was configured with another generator; configuring it afresh with Ninja" >&2
  rm -rf "$cache" "build/$preset/CMakeFiles"
fi
cmake --preset "$preset" >/dev/null
