#!/usr/bin/env bash
# The main job on a fresh machine: install missing Debian packages, build Release, and
# reproduce seed 000's results: the section IV ROA' table (and, with the sweep engine, the
# Figs. 5-7 sweeps into results/).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/deps.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)"
mkdir -p results
echo "== Seed 000 section IV: ROA' at S = 81.62 mm/s, r = 0.5 mm, beta optimised =="
./scripts/paper_table.sh build/release/sweeps/roasweep | tee results/paper_table.txt
