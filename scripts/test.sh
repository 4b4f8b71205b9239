#!/usr/bin/env bash
# Installs missing Debian packages, configures, builds and runs the whole test suite twice:
# a Release build, then the same suite under AddressSanitizer + UndefinedBehaviorSanitizer
# (preset "sanitize"; the test files there with AddressSanitizer only). Both presets use the
# Ninja generator, compile unity (batches of 8 files) and link with lld (docs/architecture.md).
# The Release pass first builds what ctest runs (target roasweep_suite); the sanitizer build
# is compiled beside that build and its ctest, the benchmarks beside the ctest. Exit status:
# ctest's (non-zero if either run or the benchmarks' or the sanitizer build fails).
# At the end it prints each phase's wall time and CPU time (user + system, all processes;
# the CPU time stays comparable when the machine is shared) and the load.
#   Usage: ./scripts/test.sh [extra ctest args]
#   ROASWEEP_SKIP_SANITIZE=1 skips the sanitizer run (for quick local iterations).
set -euo pipefail
cd "$(dirname "$0")/.."
# What the build needs first; what only the tests run (Python's h5py, matplotlib, xarray,
# pytest; hdf5-tools) is installed in the background while the Release build compiles, and
# the Release ctest waits for it.
./scripts/deps.sh build
mkdir -p build
nice -n 10 ./scripts/deps.sh runtime >build/deps_runtime.log 2>&1 &
deps_pid=$!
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
pgrp() {  # the process group of process $1 (the 5th field of /proc/$1/stat)
  local stat
  read -r stat < "/proc/$1/stat"
  set -- ${stat##*) }
  echo "$3"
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
nice0=$(nice)
sanitize=1
[ "${ROASWEEP_SKIP_SANITIZE:-0}" = 1 ] && sanitize=0
./scripts/configure.sh release
# Beside the Release build and ctest, at nice 10: the sanitizer preset's configuration and
# build (from the start: it takes the cores the Release build leaves idle, waiting on its
# last batches and links), and once the Release build is done the benchmarks (bench/), which
# no test runs, in the same build folder. They yield the CPU to the Release build and tests
# and use both cores once the tests are done; a compile error in them fails test.sh all the
# same. Each appends "name log wall-tenths CPU-ticks exit-status" to $side_steps.
side_steps=build/release/side_steps.txt
mkdir -p build/release
rm -f "$side_steps" "$side_steps".pid.*
side_step() {  # side_step NAME LOG COMMAND...: in a background job, output into LOG
  local name=$1 log=$2 me=$BASHPID t0 c0 rc=0  # (in $(...), $BASHPID would be that subshell's)
  shift 2
  renice -n $(( nice0 + 10 )) -p "$me" >/dev/null || true  # the job and all it starts
  t0=$(date +%s%N)
  c0=$(child_cpu "$me")
  "$@" >"$log" 2>&1 &
  echo $! >"$side_steps.pid.$name"  # for the trap below
  wait $! || rc=$?
  echo "$name $log $(( ($(date +%s%N) - t0) / 100000000 )) $(( $(child_cpu "$me") - c0 )) $rc" >>"$side_steps"
}
side_pids=()
# On an early exit: SIGTERM to the jobs' ninja (which stops its compilers) and to the jobs.
trap 'kill $(cat "$side_steps".pid.* 2>/dev/null) "${side_pids[@]}" 2>/dev/null || true' EXIT
if [ $sanitize = 1 ]; then
  side_step sanitize build/sanitize_build.log \
    bash -c './scripts/configure.sh sanitize && exec ninja -C build/sanitize -j "$1"' - "$jobs" &
  side_pids+=($!)
fi
phase "build release" cmake --build --preset release -j "$jobs" --target roasweep_suite
if ! wait "$deps_pid"; then
  cat build/deps_runtime.log >&2
  echo "test.sh: installing the packages the tests run failed (build/deps_runtime.log)" >&2
  exit 1
fi
side_step bench build/release/bench_build.log ninja -C build/release -j "$jobs" all &
side_pids+=($!)
phase "ctest release" ctest --preset release -j "$jobs" "$@" || status=$?
# The builds left go on at test.sh's own nice value where lowering it is allowed (root), else
# at 10 more.
renice -n "$nice0" -g "$(pgrp $$)" >/dev/null 2>&1 || true
phase "wait builds" wait "${side_pids[@]}"
trap - EXIT
# The background jobs' CPU time is in the ctest phase's or in the wait's, whichever reaped it
# (the sanitizer build outlasts the Release build by far; the benchmarks start after it):
# the ctest phase gets its own back, the wait none, each side step its own (its wall: all of it).
n=${#cpus[@]} side_cpu=0 sanitize_built=0 built=0
while read -r name log wall cpu rc; do
  names+=("build $name") walls+=("$wall") cpus+=("$cpu")
  side_cpu=$(( side_cpu + cpu )) built=$(( built + 1 ))
  if [ "$rc" != 0 ]; then
    cat "$log" >&2
    echo "test.sh: building the $name programs failed ($log)" >&2
    status=1
  elif [ "$name" = sanitize ]; then
    sanitize_built=1
  fi
done < <(cat "$side_steps" 2>/dev/null)
if [ $built != $(( 1 + sanitize )) ]; then
  echo "test.sh: the background builds stopped early ($side_steps)" >&2
  status=1
fi
cpus[n-2]=$(( cpus[n-2] + cpus[n-1] - side_cpu )) cpus[n-1]=0
if [ $sanitize_built = 1 ]; then
  echo "== the same suite under AddressSanitizer + UndefinedBehaviorSanitizer =="
  phase "ctest sanitize" ctest --preset sanitize -j "$jobs" "$@" || status=$?
fi
echo "== test.sh phases: wall and CPU seconds (load: $(cut -d' ' -f1-3 /proc/loadavg)) =="
for i in "${!names[@]}"; do
  printf '%-16s %7.1f s   CPU %7.1f s\n' "${names[i]}" "${walls[i]}e-1" "$(( cpus[i] * 100 / tick ))e-2"
done
printf '%-16s %7.1f s   CPU %7.1f s\n' total "$(( $(date +%s%N) - start ))e-9" \
  "$(( $(child_cpu $$) * 100 / tick ))e-2"
exit $status
