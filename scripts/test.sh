#!/usr/bin/env bash
# Installs missing Debian packages, configures, builds and runs the whole test suite.
# Exit status: ctest's.   Usage: ./scripts/test.sh [extra ctest args]
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/deps.sh
jobs=$(nproc)
cmake --preset release >/dev/null
cmake --build --preset release -j "$jobs"
set +e
ctest --preset release -j "$jobs" "$@"
status=$?
set -e
exit $status
