#!/usr/bin/env bash
# Nightly regression sweep (docs/nightly.md): builds the Release configuration, runs every
# config in sweeps/configs/nightly/*.toml, compares each result with its blessed baseline
# tests/baselines/nightly/NAME.h5 (roasweep regress, default tolerances), and writes into
# results/nightly/ (or --out DIR):
#   NAME.h5                the results of this run
#   NAME.regress.txt/json  regress's report for the config
#   report.txt             a short summary: commit, time, every config's verdict and drift
#   deviations.png         |diff| / allowed per point and quantity (outputs/plot/plot_regress.py)
# Exit status: regress's, the worst over the configs: 0 all within tolerance, 1 drift,
# 2 not comparable / a missing baseline / a sweep that could not run.
#
# Usage: ./scripts/nightly.sh [--threads N] [--out DIR] [--update-baseline]
#   --update-baseline  run the sweeps, show what changes against the old baseline, then
#                      copy the new results over tests/baselines/nightly/ (commit them
#                      deliberately); exits 0 unless a sweep failed.
set -euo pipefail
cd "$(dirname "$0")/.."
threads=()
out=results/nightly
update=0
while (($#)); do
  case "$1" in
    --threads) threads=(--threads "$2"); shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --update-baseline) update=1; shift ;;
    -h|--help) sed -n '2,17p' "$0"; exit 0 ;;
    *) echo "nightly: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done

ms() { echo $(( $(date +%s%N) / 1000000 )); }
secs() { local d=$(( $(ms) - $1 )); printf '%d.%01d' $((d / 1000)) $(((d % 1000) / 100)); }
start=$(ms)
./scripts/deps.sh
./scripts/configure.sh release
cmake --build --preset release -j "$(nproc)" --target roasweep >/dev/null
bin=build/release/sweeps/roasweep
py=/usr/bin/python3   # Debian's python3 with matplotlib (not a pyenv on PATH)
base=tests/baselines/nightly
mkdir -p "$out"
report="$out/report.txt"
{
  echo "roasweep nightly regression, $(date -u +%Y-%m-%dT%H:%M:%SZ) on $(hostname)"
  echo "program: $("$bin" --version); tree: $(git rev-parse --short=12 HEAD 2>/dev/null || echo unknown)$(git diff --quiet 2>/dev/null || echo ' (modified)')"
  echo "baselines: $base/"
  echo
  printf '%-18s %7s %8s  %s\n' config points 'run [s]' 'regress verdict'
} >"$report"

worst=0
jsons=()
for cfg in sweeps/configs/nightly/*.toml; do
  name=$(basename "$cfg" .toml)
  t0=$(ms)
  set +e
  "$bin" run "$cfg" -o "$out/$name.h5" --force --quiet "${threads[@]}" 2>"$out/$name.run.log"
  rc=$?
  set -e
  took=$(secs "$t0")
  # run: 1 = written, but some points have solver failures (the baseline records them too).
  if [ "$rc" -gt 1 ]; then
    echo "nightly: $cfg: roasweep run failed (exit $rc), see $out/$name.run.log" >&2
    printf '%-18s %7s %8s  %s\n' "$name" - "$took" "RUN FAILED (exit $rc)" >>"$report"
    worst=2
    continue
  fi
  points=$("$bin" info "$out/$name.h5" | sed -n 's/^  points  *//p')
  if [ "$update" = 1 ]; then
    if [ -f "$base/$name.h5" ]; then
      set +e; "$bin" regress "$base/$name.h5" "$out/$name.h5" >"$out/$name.regress.txt"; rr=$?; set -e
      verdict="baseline updated (was: exit $rr against the old one, see $name.regress.txt)"
    else
      verdict="baseline created"
    fi
    cp "$out/$name.h5" "$base/$name.h5"
    printf '%-18s %7s %8s  %s\n' "$name" "$points" "$took" "$verdict" >>"$report"
    continue
  fi
  if [ ! -f "$base/$name.h5" ]; then
    printf '%-18s %7s %8s  %s\n' "$name" "$points" "$took" "NO BASELINE ($base/$name.h5; run --update-baseline)" >>"$report"
    worst=2
    continue
  fi
  set +e
  "$bin" regress "$base/$name.h5" "$out/$name.h5" >"$out/$name.regress.txt" 2>&1
  rr=$?
  "$bin" regress "$base/$name.h5" "$out/$name.h5" --json >"$out/$name.regress.json" 2>/dev/null
  set -e
  jsons+=("$out/$name.regress.json")
  case $rr in
    0) verdict="within tolerance" ;;
    1) verdict="DRIFT: $(grep -m1 '^DRIFT' "$out/$name.regress.txt" | sed 's/^DRIFT: //; s/:$//')" ;;
    *) verdict="NOT COMPARABLE (exit $rr): $(sed -n '/NOT COMPARABLE/{n;p;q}' "$out/$name.regress.txt" | sed 's/^ *//')" ;;
  esac
  printf '%-18s %7s %8s  %s\n' "$name" "$points" "$took" "$verdict" >>"$report"
  if [ "$rr" -gt "$worst" ]; then worst=$rr; fi
done

if ((${#jsons[@]})); then
  "$py" outputs/plot/plot_regress.py "$out/deviations.png" "${jsons[@]}"
fi
{
  echo
  if [ "$update" = 1 ]; then
    echo "baselines rewritten in $base/: review with git diff --stat, then commit them."
  else
    echo "overall: exit $worst ($([ $worst = 0 ] && echo 'all within tolerance' || { [ $worst = 1 ] && echo drift || echo 'not comparable / failed'; }))"
    echo "details: $out/NAME.regress.txt; plot: $out/deviations.png"
    # Changes regress reported (program version, config text), one line per config.
    first=1
    for f in "$out"/*.regress.txt; do
      if grep -q '^changes' "$f"; then
        if [ $first = 1 ]; then echo "changes reported by regress (not failures):"; first=0; fi
        echo "  $(basename "$f" .regress.txt): $(sed -n '/^changes/,/^$/p' "$f" | grep -v '^changes' | grep -v '^$' | head -5 | sed 's/^  //' | paste -sd ';' -)"
      fi
    done
  fi
  echo "total wall time $(secs "$start") s (threads: ${threads[1]:-all, $(nproc)})"
} >>"$report"
cat "$report"
exit $worst
