#!/usr/bin/env bash
# Installs missing Debian packages, configures, builds and runs the whole test suite twice:
# a Release build, then the same suite under AddressSanitizer + UndefinedBehaviorSanitizer
# (preset "sanitize"; the test files there with AddressSanitizer only). Both presets use the
# Ninja generator, compile unity (batches of 8 files) and link with lld (docs/architecture.md).
# The Release pass first builds what ctest runs (target roasweep_suite), the benchmarks beside
# its ctest. Exit status: ctest's (non-zero if either run or the benchmarks' build fails).
# At the end it prints each phase's wall time and CPU time (user + system, all processes;
# the CPU time stays comparable when the machine is shared) and the load.
#   Usage: ./scripts/test.sh [extra ctest args]
#   ROASWEEP_SKIP_SANITIZE=1 skips the sanitizer run (for quick local iterations).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/deps.sh
jobs=$(nproc)
status=0
names=() walls=() cpus=()
tick=$(getconf CLK_TCK)
child_cpu() {  # CPU ticks (user + system) of the finished children of shell $1 (/proc/$1/stat)
  local stat
  read -r stat < "/proc/$1/stat"
  set -- ${stat##*) }  # the fields after "pid (comm) ": cutime and cstime are the 14th, 15th
  echo $(( ${14} + ${15} ))
}
phase() {  # phase NAME COMMAND...: runs the command, records its wall time and CPU ticks
  local name=$1 t0 c0 rc=0
  shift
  t0=$(date +%s%N)
  c0=$(child_cpu $$)
  "$@" || rc=$?
  names+=("$name")
  walls+=("$(( ($(date +%s%N) - t0) / 100000000 ))")  # tenths of a second
  cpus+=("$(( $(child_cpu $$) - c0 ))")
  return $rc
}
start=$(date +%s%N)
./scripts/configure.sh release
phase "build release" cmake --build --preset release -j "$jobs" --target roasweep_suite
# The benchmarks (bench/), which no test runs, are built beside the Release ctest at nice 10:
# they take the CPU its tests leave idle (waiting on child processes, signals, files), yield
# it to the tests otherwise, and use both cores once the tests are done; a compile error in
# them fails test.sh all the same.
bench_log=build/release/bench_build.log
bench_cpu=build/release/bench_build.cpu  # its CPU ticks: the shell reaps it whenever it ends
rm -f "$bench_cpu"
(
  rc=0
  nice -n 10 ninja -C build/release -j "$jobs" all >"$bench_log" 2>&1 || rc=$?
  child_cpu "$BASHPID" >"$bench_cpu"
  exit $rc
) &
bench_pid=$!
trap 'kill "$bench_pid" 2>/dev/null || true' EXIT  # ninja stops its compilers on SIGTERM
phase "ctest release" ctest --preset release -j "$jobs" "$@" || status=$?
if ! phase "build bench" wait "$bench_pid"; then
  cat "$bench_log" >&2
  echo "test.sh: building the benchmarks failed ($bench_log)" >&2
  status=1
fi
# The benchmarks' CPU time is in the ctest phase's or in the wait's, whichever reaped them.
n=${#cpus[@]}
if [ -s "$bench_cpu" ]; then
  b=$(<"$bench_cpu")
  cpus[n-2]=$(( cpus[n-2] + cpus[n-1] - b ))
  cpus[n-1]=$b
fi
if [ "${ROASWEEP_SKIP_SANITIZE:-0}" != 1 ]; then
  echo "== the same suite under AddressSanitizer + UndefinedBehaviorSanitizer =="
  ./scripts/configure.sh sanitize
  phase "build sanitize" cmake --build --preset sanitize -j "$jobs"
  phase "ctest sanitize" ctest --preset sanitize -j "$jobs" "$@" || status=$?
fi
echo "== test.sh phases: wall and CPU seconds (load: $(cut -d' ' -f1-3 /proc/loadavg)) =="
for i in "${!names[@]}"; do
  printf '%-16s %7.1f s   CPU %7.1f s\n' "${names[i]}" "${walls[i]}e-1" "$(( cpus[i] * 100 / tick ))e-2"
done
printf '%-16s %7.1f s   CPU %7.1f s\n' total "$(( $(date +%s%N) - start ))e-9" \
  "$(( $(child_cpu $$) * 100 / tick ))e-2"
exit $status
