#!/usr/bin/env bash
# Installs missing Debian packages, configures, builds and runs the whole test suite twice:
# a Release build, then the same suite under AddressSanitizer + UndefinedBehaviorSanitizer
# (preset "sanitize"; the test files there with AddressSanitizer only). Both presets compile
# unity (batches of 8 files) and link with lld (docs/architecture.md). Exit status: ctest's
# (non-zero if either run fails). At the end it prints the wall time of each phase (and
# `uptime`'s load, since the machine may be shared).
#   Usage: ./scripts/test.sh [extra ctest args]
#   ROASWEEP_SKIP_SANITIZE=1 skips the sanitizer run (for quick local iterations).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/deps.sh
jobs=$(nproc)
status=0
timings=()
phase() {  # phase NAME COMMAND...: runs the command, records its wall time
  local name=$1 t0 rc=0
  shift
  t0=$(date +%s%N)
  "$@" || rc=$?
  timings+=("$(printf '%-16s %7.1f s' "$name" "$(( $(date +%s%N) - t0 ))e-9")")
  return $rc
}
start=$(date +%s%N)
cmake --preset release >/dev/null
phase "build release" cmake --build --preset release -j "$jobs"
phase "ctest release" ctest --preset release -j "$jobs" "$@" || status=$?
if [ "${ROASWEEP_SKIP_SANITIZE:-0}" != 1 ]; then
  echo "== the same suite under AddressSanitizer + UndefinedBehaviorSanitizer =="
  cmake --preset sanitize >/dev/null
  phase "build sanitize" cmake --build --preset sanitize -j "$jobs"
  phase "ctest sanitize" ctest --preset sanitize -j "$jobs" "$@" || status=$?
fi
echo "== test.sh phases (load: $(cut -d' ' -f1-3 /proc/loadavg)) =="
printf '%s\n' "${timings[@]}"
printf '%-16s %7.1f s\n' total "$(( $(date +%s%N) - start ))e-9"
exit $status
