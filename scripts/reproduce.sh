#!/usr/bin/env bash
# Regenerates seed 000's Figs. 5, 6 and 7: installs missing Debian packages, builds the
# Release configuration, runs the three shipped sweeps into results/ (fig{5,6,7}.h5) and
# draws results/fig{5,6,7}.png, the other seeds' sweeps, the region analyses (basin
# fraction and slice area against S, two slices: results/basin_vs_slew.png, ...), the
# designed controllers against the tuned ones (results/design_vs_slew.png,
# results/design_certified_vs_slew.png for the certified interval, ...), then prints the paper's quoted ROA' values (section IV,
# S = 81.62 mm/s) beside the matching points, the section IV table for every medium, and
# the total wall time.
#
# Usage: ./scripts/reproduce.sh [--threads N]      (default: all cores)
# Exit status: 0 when every file and figure was written (points may carry status flags:
# they are results, counted at the end), 1 when a point had no valid result (solver_failure,
# error: the exit rule of roasweep, README "Failure behaviour"), 2+ when a step failed.
# Existing results/fig*.h5 are overwritten (--force).
set -euo pipefail
cd "$(dirname "$0")/.."
threads=()
if [ "${1:-}" = "--threads" ]; then threads=(--threads "$2"); fi

ms() { echo $(( $(date +%s%N) / 1000000 )); }
secs() { local d=$(( $(ms) - $1 )); printf '%d.%01d' $((d / 1000)) $(((d % 1000) / 100)); }
start=$(ms)
./scripts/deps.sh
./scripts/configure.sh release
# The CLI, and the Python module roasweep._core when the build has it (ROASWEEP_PYTHON, on
# when pybind11 and python3-dev are installed: scripts/deps.sh installs them).
targets=(roasweep)
if grep -q '^ROASWEEP_PYTHON:BOOL=ON' build/release/CMakeCache.txt; then targets+=(roasweep_python_core); fi
cmake --build --preset release -j "$(nproc)" --target "${targets[@]}"
bin=build/release/sweeps/roasweep
py=/usr/bin/python3   # Debian's python3 with h5py and matplotlib (not a pyenv on PATH)
mkdir -p results

status=0
for fig in 5 6 7; do
  t0=$(ms)
  set +e
  "$bin" run "sweeps/configs/fig$fig.toml" -o "results/fig$fig.h5" --force "${threads[@]}"
  rc=$?
  set -e
  # 1 = written, some point has no valid result (solver_failure, error): counted below,
  # the script's exit status is then 1; the other flags are results (exit 0).
  if [ "$rc" -gt 1 ]; then echo "reproduce: fig$fig sweep failed (exit $rc)" >&2; exit "$rc"; fi
  echo "reproduce: fig$fig sweep: $(secs "$t0") s"
  "$py" "outputs/plot/plot_fig$fig.py" "results/fig$fig.h5" "results/fig$fig.png"
done

# The other seeds' systems: one sweep per model (sweeps/configs/), plotted by the generic
# one-axis plotter.
# One shipped sweep config into results/NAME.h5, drawn by PLOTTER into results/NAME.png.
sweep() {
  local cfg=$1 plotter=$2 t0 rc
  t0=$(ms)
  set +e
  "$bin" run "sweeps/configs/$cfg.toml" -o "results/$cfg.h5" --force --quiet "${threads[@]}"
  rc=$?
  set -e
  if [ "$rc" -gt 1 ]; then echo "reproduce: $cfg sweep failed (exit $rc)" >&2; exit "$rc"; fi
  echo "reproduce: $cfg sweep: $(secs "$t0") s"
  "$py" "outputs/plot/$plotter" "results/$cfg.h5" "results/$cfg.png"
}
for cfg in em1d_set_point em2d_vertical_gain em2d_horizontal_current ce152_set_position; do
  sweep "$cfg" plot_sweep.py
done

# Beyond the line: the basin-stability fraction and the (x, v_x) slice area
# against the slew rate, and two slices of the seed-000 rig at S = 81.62 mm/s (soybean
# oil: (x, v_x) and (x, y)), each with ROA' and the certified interval on its x axis.
for cfg in basin_vs_slew slice_area_vs_slew; do
  sweep "$cfg" plot_analysis.py
done

# How much the models' own controller families leave: the tuned controller (seed 000: beta
# optimised) against the full design per point ([controller] tuning = "design",
# docs/design.md), with a Markdown table of every point (results/NAME.md).
design_sweep() {
  local cfg=$1 t0 rc
  t0=$(ms)
  set +e
  "$bin" run "sweeps/configs/$cfg.toml" -o "results/$cfg.h5" --force --quiet "${threads[@]}"
  rc=$?
  set -e
  if [ "$rc" -gt 1 ]; then echo "reproduce: $cfg sweep failed (exit $rc)" >&2; exit "$rc"; fi
  echo "reproduce: $cfg sweep: $(secs "$t0") s"
  "$py" outputs/plot/plot_design.py "results/$cfg.h5" "results/$cfg.png" "results/$cfg.md"
}
for cfg in design_vs_slew design_certified_vs_slew design_em1d_set_point design_em2d_horizontal_current \
           design_ce152_set_position; do
  design_sweep "$cfg"
done
for plane in x,v_x x,y; do
  name="slice_soybean_${plane/,/_}"
  t0=$(ms)
  set +e
  "$bin" slice --medium soybean_oil --plane "$plane" --rays 64 -o "results/$name.h5" --force "${threads[@]}" \
    > "results/$name.txt"
  rc=$?
  set -e
  if [ "$rc" -gt 1 ]; then echo "reproduce: slice $plane failed (exit $rc)" >&2; exit "$rc"; fi
  echo "reproduce: slice $plane: $(grep -m1 '^  status' "results/$name.txt" | sed 's/^ *//')"
  if [ "$rc" -eq 1 ]; then status=1; fi
  echo "reproduce: slice ($plane), soybean oil: $(secs "$t0") s; $(grep -m1 '^  area' "results/$name.txt" | sed 's/^ *//')"
  "$py" outputs/plot/plot_slice.py "results/$name.h5" "results/$name.png"
done

# Status flags per results file: what they mean is in the legend of /results/status
# (roasweep info FILE). The flags that fail the script are those whose exit is 1 in the
# binary's own status table (roasweep schema --table status: solver_failure, error).
failing=$("$bin" schema --table status | awk -F'|' '$4 ~ /^ *1 *$/ {gsub(/[` ]/, "", $3); print $3}' | paste -sd,)
echo
echo "Status flags (points per flag; roasweep info FILE for each point):"
written=(results/fig5.h5 results/fig6.h5 results/fig7.h5 results/em1d_set_point.h5 results/em2d_vertical_gain.h5
         results/em2d_horizontal_current.h5 results/ce152_set_position.h5 results/basin_vs_slew.h5
         results/slice_area_vs_slew.h5 results/design_vs_slew.h5 results/design_certified_vs_slew.h5
         results/design_em1d_set_point.h5
         results/design_em2d_horizontal_current.h5 results/design_ce152_set_position.h5)
FAILING="$failing" "$py" - "${written[@]}" <<'PY' || status=1
import os
import sys
import h5py
bad = False
for path in sys.argv[1:]:
    with h5py.File(path, "r") as f:
        if f.attrs.get("format", b"") not in (b"roasweep-results", "roasweep-results"):
            continue
        st = f["results/status"][()].ravel()
        legend = f["results/status"].attrs["legend"]
        legend = legend.decode() if isinstance(legend, bytes) else str(legend)
        names = {int(p.split()[0]): p.split()[1] for p in legend.split(", ")}
        counts = {n: int(((st & b) != 0).sum()) for b, n in names.items() if b and ((st & b) != 0).any()}
        text = ", ".join(f"{n} {c}" for n, c in counts.items()) or "none"
        print(f"  {path}: {len(st)} points, {int((st == 0).sum())} ok; {text}")
        bad = bad or any(n in counts for n in os.environ["FAILING"].split(","))
sys.exit(1 if bad else 0)
PY

echo
echo "Paper (seed 000, section IV) beside our points; the magnet field is RECONSTRUCTED (data/README.md):"
"$py" outputs/plot/compare_paper.py results/fig5.h5 results/fig6.h5 results/fig7.h5 | tee results/comparison.txt
echo
echo "Seed 000 section IV: ROA' at S = 81.62 mm/s, r = 0.5 mm, beta optimised, every medium (roasweep roa):"
./scripts/paper_table.sh "$bin" | tee results/paper_table.txt
echo
echo "reproduce: total wall time $(secs "$start") s (threads: ${threads[1]:-all, $(nproc)})"
exit $status
