#!/usr/bin/env bash
# Memory soak: one long sweep of >= 100,000 simulations, resident memory
# (VmRSS of /proc/PID/status) sampled while it runs, and the figure that matters reported:
# the growth of RSS between the first and the last tenth of the run (by points journaled).
#
#   Usage: bench/memory_soak.sh [BUILD_DIR] [POINTS] [THREADS]
#          (defaults: build/release, 400 points, 2 threads; ~130,000 simulations,
#           ~1 minute on the 2-core development machine)
#   Exit status: 0 if the last tenth's median RSS is within LIMIT_KB (default 4096 KiB) of the
#   first tenth's, 1 otherwise, 2 if the run itself failed or had too few simulations.
#
# The sweep optimises beta at every point (the real workload: thousands of CVODE runs per
# thread on one reused Integrator, the beta search, CARE solves, journal appends). The results
# of the finished points are held in memory until the HDF5 file is written (a few KiB per
# point by design, ~1-2 MiB for 400 points), so a small growth is expected and bounded; a leak
# per simulation (100,000 of them) would show as far more.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/release}
points=${2:-400}
threads=${3:-2}
limit_kb=${LIMIT_KB:-4096}
bin=$build/sweeps/roasweep
[ -x "$bin" ] || { echo "memory_soak: $bin not built (cmake --build --preset release)" >&2; exit 2; }

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cat >"$work/soak.toml" <<EOF
# memory soak: beta optimised at every point, vacuum, slew rate 30..200 mm/s
[model]
medium = "vacuum"
[sweep]
[[sweep.axis]]
key = "slew_rate_mm_per_s"
start = 30
stop = 200
count = $points
EOF
out=$work/soak.h5
journal=$out.journal
samples=$work/samples.txt   # "points_done rss_kb" per line

start=$(date +%s.%N)
"$bin" run "$work/soak.toml" --quiet --threads "$threads" -o "$out" &
pid=$!
while kill -0 "$pid" 2>/dev/null; do
  rss=$(awk '/^VmRSS:/ {print $2}' "/proc/$pid/status" 2>/dev/null || true)
  if [ -n "$rss" ] && [ -f "$journal" ]; then
    done_points=$(( $(wc -l <"$journal" 2>/dev/null || echo 1) - 1 ))
    echo "$done_points $rss" >>"$samples"
  fi
  sleep 0.2
done
status=0
wait "$pid" || status=$?
end=$(date +%s.%N)
if [ "$status" -ne 0 ]; then echo "memory_soak: the run failed (exit $status)" >&2; exit 2; fi

sims=$(h5dump -d /results/simulations "$out" | awk -F'[:,]' '/\([0-9]+\):/ {for (i = 2; i <= NF; ++i) s += $i} END {print s}')
python3 - "$samples" "$points" "$sims" "$start" "$end" "$limit_kb" <<'EOF'
import sys, statistics
path, n, sims, t0, t1, limit = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), float(sys.argv[4]), float(sys.argv[5]), int(sys.argv[6])
rows = [tuple(map(int, l.split())) for l in open(path) if l.strip()]
first = [r for p, r in rows if p < n / 10]
last = [r for p, r in rows if p >= 0.9 * n]
if len(first) < 3 or len(last) < 3:
    print(f"memory_soak: too few samples (first tenth {len(first)}, last tenth {len(last)})")
    sys.exit(2)
m1, m2 = statistics.median(first), statistics.median(last)
peak = max(r for _, r in rows)
print(f"memory_soak: {n} points, {sims} simulations in {t1 - t0:.1f} s, {len(rows)} RSS samples")
print(f"memory_soak: RSS first tenth median {m1:.0f} KiB (max {max(first)}), last tenth median {m2:.0f} KiB "
      f"(max {max(last)}), peak {peak} KiB")
growth = int(m2 - m1)
print(f"memory_soak: growth first -> last tenth {growth:+d} KiB ({growth / max(1, 0.8 * n):+.2f} KiB per point, "
      f"{1024 * growth / max(1, 0.8 * sims):+.2f} bytes per simulation); limit {limit} KiB")
if sims < 100000:
    print("memory_soak: fewer than 100,000 simulations; raise POINTS")
    sys.exit(2)
sys.exit(0 if growth <= limit else 1)
EOF
