#!/usr/bin/env bash
# Installs missing Debian packages, configures, builds and runs the whole test suite twice:
# a Release build, then the same suite under AddressSanitizer + UndefinedBehaviorSanitizer
# (preset "sanitize"). Exit status: ctest's (non-zero if either run fails).
#   Usage: ./scripts/test.sh [extra ctest args]
#   ROASWEEP_SKIP_SANITIZE=1 skips the sanitizer run (for quick local iterations).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/deps.sh
jobs=$(nproc)
status=0
cmake --preset release >/dev/null
cmake --build --preset release -j "$jobs"
ctest --preset release -j "$jobs" "$@" || status=$?
if [ "${ROASWEEP_SKIP_SANITIZE:-0}" != 1 ]; then
  echo "== the same suite under AddressSanitizer + UndefinedBehaviorSanitizer =="
  cmake --preset sanitize >/dev/null
  cmake --build --preset sanitize -j "$jobs"
  ctest --preset sanitize -j "$jobs" "$@" || status=$?
fi
exit $status
