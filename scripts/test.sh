#!/usr/bin/env bash
# Installs missing Debian packages, configures, builds and runs the whole test suite twice:
# a Release build, then the same suite under AddressSanitizer + UndefinedBehaviorSanitizer
# (preset "sanitize"; the test files there with AddressSanitizer only). Both presets use the
# Ninja generator, compile unity (batches of 8 files) and link with lld (docs/architecture.md).
# The Release pass first builds what ctest runs (target roasweep_suite); the benchmarks and
# then the sanitizer build are compiled beside its ctest. Exit status: ctest's (non-zero if
# either run or the benchmarks' or the sanitizer build fails).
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
phase "build release" cmake --build --preset release -j "$jobs" --target roasweep_suite
if ! wait "$deps_pid"; then
  cat build/deps_runtime.log >&2
  echo "test.sh: installing the packages the tests run failed (build/deps_runtime.log)" >&2
  exit 1
fi
# Beside the Release ctest, at nice 10, one after the other: the benchmarks (bench/), which no
# test runs, then the sanitizer preset's configuration and build. They take the CPU the tests
# leave idle (waiting on child processes, signals, files), yield it to the tests otherwise,
# and use both cores once the tests are done; a compile error in them fails test.sh all the
# same. Each step appends "name log wall-tenths CPU-ticks exit-status" to $side_steps.
side_steps=build/release/side_steps.txt
rm -f "$side_steps" "$side_steps.pid"
side_step() {  # side_step NAME LOG COMMAND...: in the background job, output into LOG
  local name=$1 log=$2 me=$BASHPID t0 c0 rc=0  # (in $(...), $BASHPID would be that subshell's)
  shift 2
  t0=$(date +%s%N)
  c0=$(child_cpu "$me")
  "$@" >"$log" 2>&1 &
  echo $! >"$side_steps.pid"  # for the trap below
  wait $! || rc=$?
  echo "$name $log $(( ($(date +%s%N) - t0) / 100000000 )) $(( $(child_cpu "$me") - c0 )) $rc" >>"$side_steps"
}
(
  # the job and all it starts, until the renice below
  renice -n $(( nice0 + 10 )) -p "$BASHPID" >/dev/null || true
  side_step bench build/release/bench_build.log ninja -C build/release -j "$jobs" all
  if [ $sanitize = 1 ]; then
    side_step sanitize build/sanitize_build.log \
      bash -c './scripts/configure.sh sanitize && exec ninja -C build/sanitize -j "$1"' - "$jobs"
  fi
) &
side_pid=$!
# On an early exit: SIGTERM to the job's ninja (which stops its compilers) and to the job.
trap 'kill $(cat "$side_steps.pid" 2>/dev/null) "$side_pid" 2>/dev/null || true' EXIT
phase "ctest release" ctest --preset release -j "$jobs" "$@" || status=$?
# The builds left go on at test.sh's own nice value where lowering it is allowed (root), else
# at 10 more.
renice -n "$nice0" -g "$(pgrp $$)" >/dev/null 2>&1 || true
phase "wait builds" wait "$side_pid"
trap - EXIT
# The background job's CPU time is in the ctest phase's or in the wait's, whichever reaped it:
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
