#!/usr/bin/env bash
# Installs missing Debian packages, configures, builds and runs the whole test suite twice:
# a Release build, then the same suite under AddressSanitizer + UndefinedBehaviorSanitizer
# (preset "sanitize"; the test files there with AddressSanitizer only). Both presets use the
# Ninja generator, compile unity (batches of 8 files) and link with lld (docs/architecture.md).
# The Release pass first builds what ctest runs (target roasweep_suite), the benchmarks beside
# its ctest. Exit status: ctest's (non-zero if either run or the benchmarks' build fails).
# At the end it prints the wall time of each phase (and the load, since the machine may be
# shared).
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
./scripts/configure.sh release
phase "build release" cmake --build --preset release -j "$jobs" --target roasweep_suite
# The benchmarks (bench/), which no test runs, are built beside the Release ctest (one job,
# nice 10): they fill the CPU its tests leave idle (waiting on child processes, signals,
# files) instead of delaying the tests; a compile error in them fails test.sh all the same.
bench_log=build/release/bench_build.log
nice -n 10 ninja -C build/release -j 1 all >"$bench_log" 2>&1 &
bench_pid=$!
trap 'kill "$bench_pid" 2>/dev/null || true' EXIT  # ninja stops its compilers on SIGTERM
phase "ctest release" ctest --preset release -j "$jobs" "$@" || status=$?
if ! phase "build bench" wait "$bench_pid"; then
  cat "$bench_log" >&2
  echo "test.sh: building the benchmarks failed ($bench_log)" >&2
  status=1
fi
if [ "${ROASWEEP_SKIP_SANITIZE:-0}" != 1 ]; then
  echo "== the same suite under AddressSanitizer + UndefinedBehaviorSanitizer =="
  ./scripts/configure.sh sanitize
  phase "build sanitize" cmake --build --preset sanitize -j "$jobs"
  phase "ctest sanitize" ctest --preset sanitize -j "$jobs" "$@" || status=$?
fi
echo "== test.sh phases (load: $(cut -d' ' -f1-3 /proc/loadavg)) =="
printf '%s\n' "${timings[@]}"
printf '%-16s %7.1f s\n' total "$(( $(date +%s%N) - start ))e-9"
exit $status
