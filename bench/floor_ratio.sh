#!/usr/bin/env bash
# Per-trajectory cost of the engine on the equal-work case against the floor program
# (bench/floor/README.md), measured side by side: R rounds, each running the floor
# (2000 trajectories, timed as one window) and then the engine's equal-work benchmark
# (12 trajectories x 167 repetitions, also one window: the mean per trajectory, so that
# both see the same share of a loaded machine); prints each round and the ratio of the
# medians. Also runs floor_lanes.
#
# Usage: bench/floor_ratio.sh [BUILD_DIR] [ROUNDS] [-- extra roasweep_equal_work args]
#   BUILD_DIR defaults to build/release (roasweep_equal_work must be built there).
set -euo pipefail
cd "$(dirname "$0")/.."
B=${1:-build/release}
rounds=${2:-7}
shift $(( $# > 2 ? 2 : $# ))
[ "${1:-}" = "--" ] && shift
extra=("$@")
mkdir -p "$B/bench"
g++ -O2 -march=native -std=c++17 bench/floor/floor.cc -o "$B/bench/floor"
g++ -O3 -march=native -std=c++17 bench/floor/floor_lanes.cc -o "$B/bench/floor_lanes"
work=0.1,0.2,0.3,0.4,0.5,0.6,0.7,0.8,0.9,1.0,1.1,1.2
f_all=() e_all=()
for r in $(seq 1 "$rounds"); do
  f=$("$B/bench/floor" | sed -n 's/.*per_trajectory_s=\([^ ]*\).*/\1/p')
  ej=$("$B/bench/roasweep_equal_work" engine --work=$work --reps=167 --no-roa "${extra[@]}")
  e=$(echo "$ej" | sed -n 's/.*"work_mean_per_trajectory_s": \([^,]*\),.*/\1/p')
  rhs=$(echo "$ej" | sed -n 's/.*"work_rhs_evals_per_trajectory": \([^,]*\),.*/\1/p')
  tool=$(echo "$ej" | sed -n 's/.*"tool": "\([^"]*\)".*/\1/p')
  awk -v r="$r" -v f="$f" -v e="$e" -v t="$tool" -v n="$rhs" -v l="$(cut -d' ' -f1 /proc/loadavg)" \
    'BEGIN {printf "round %d: floor %.1f us, engine %.1f us (%s, %s rhs evals), ratio %.2f, load %s\n", r, f*1e6, e*1e6, t, n, e/f, l}'
  f_all+=("$f") e_all+=("$e")
done
med() { printf '%s\n' "$@" | sort -g | awk '{a[NR]=$1} END {print (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2)}'; }
fm=$(med "${f_all[@]}") em=$(med "${e_all[@]}")
awk -v k="$rounds" -v f="$fm" -v e="$em" 'BEGIN {printf "median of %d rounds: floor %.1f us, engine %.1f us per trajectory: engine / floor = %.2f (target <= 1.5)\n", k, f*1e6, e*1e6, e/f}'
echo "floor_lanes (same loop, N trajectories in lockstep):"
"$B/bench/floor_lanes"
