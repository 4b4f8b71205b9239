#!/usr/bin/env bash
# Runs every benchmark of roasweep in one go (bench/README.md):
#   1. installs the Debian packages it needs when missing (the project's own, plus
#      python3-scipy and octave for the peers, valgrind for the profiles), idempotently;
#   2. configures and builds the release preset (benchmarks included);
#   3. Google Benchmark microbenchmarks      (build/release/bench/roasweep_micro)
#   4. DP-floor: CVODE vs fixed-step DP5 at equal accuracy (roasweep_equal_work dp-floor),
#      and the floor program (bench/floor/floor.cc, built with g++ as its header
#      says) beside the engine's equal-work benchmark in the same run, with their ratio
#      (bench/floor_ratio.sh; also bench/floor/floor_lanes.cc)
#   5. peers: agreement check and ratio table vs SciPy and Octave (bench/peers/compare.py)
#   6. sweep benchmark, 1 vs 2 threads         (roasweep_sweep_scaling)
#   8. certified inner intervals vs ROA'       (roasweep_certified_table)
#   7. fig5 through the engine API, the engine with and without its levers, 1 and 2
#      threads in the same run (roasweep_figure; skipped with --quick)
# Output goes to the terminal and to bench/results/ (one file per part).
#
# Usage: bench/run_all.sh [--quick]     (--quick: shorter microbenchmarks, 1 sweep round)
# Run it on an otherwise idle machine for absolute numbers; the ratios are measured side
# by side within each part.
set -euo pipefail
cd "$(dirname "$0")/.."
quick=0
[ "${1:-}" = "--quick" ] && quick=1
ROASWEEP_EXTRA_PACKAGES="python3-scipy octave valgrind" ./scripts/deps.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)"
B=build/release/bench
out=bench/results
mkdir -p "$out"
{
  echo "date: $(date -u +%Y-%m-%dT%H:%M:%SZ)"
  echo "commit: $(git rev-parse --short=12 HEAD 2>/dev/null || echo unknown)"
  echo "cpu: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ //')"
  echo "cores: $(nproc)"
  echo "load average at start: $(cut -d' ' -f1-3 /proc/loadavg)"
} | tee "$out/machine.txt"

echo; echo "== microbenchmarks =="
min_time=0.5; [ $quick = 1 ] && min_time=0.1
"$B/roasweep_micro" --benchmark_min_time="$min_time" | tee "$out/micro.txt"

echo; echo "== DP-floor =="
"$B/roasweep_equal_work" dp-floor | tee "$out/dp_floor.txt"

echo; echo "== floor program beside the engine (equal work, same run) =="
rounds_f=7; [ $quick = 1 ] && rounds_f=3
bench/floor_ratio.sh build/release "$rounds_f" | tee "$out/floor_ratio.txt"

echo; echo "== peers =="
/usr/bin/python3 bench/peers/compare.py --engine "$B/roasweep_equal_work" \
  --json "$out/peers.json" | tee "$out/peers.txt"

echo; echo "== sweep, 1 vs 2 threads =="
rounds=3; [ $quick = 1 ] && rounds=1
"$B/roasweep_sweep_scaling" --rounds "$rounds" | tee "$out/sweep.txt"

echo; echo "== certified inner intervals vs ROA' =="
"$B/roasweep_certified_table" | tee "$out/certified.txt"
if [ $quick = 0 ]; then
  echo; echo "== fig5, before / after the performance levers, 1 and 2 threads =="
  "$B/roasweep_figure" sweeps/configs/fig5.toml --variants adams+classic+fileorder+blockingdone,base \
    --threads 1,2 --journal "$out/fig5_journal_probe" --costs "$out/fig5_costs" | tee "$out/fig5_levers.txt"
  rm -f "$out/fig5_journal_probe"
  /usr/bin/python3 bench/schedule_model.py "$out/fig5_costs.base" | tee -a "$out/fig5_levers.txt"
fi
