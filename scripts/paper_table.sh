#!/usr/bin/env bash
# Prints ROA' at S = 81.62 mm/s, r = 0.5 mm, k = 1, beta optimised, for every medium, next
# to the values quoted in seed 000 section IV.   Usage: scripts/paper_table.sh [ROASWEEP]
set -euo pipefail
bin=${1:-build/release/sweeps/roasweep}
py=/usr/bin/python3
printf '%-12s %-10s %-10s %-9s %-9s %-16s %-10s %-8s %-6s\n' medium "eta(Pa*s)" "beta*" "x_L(mm)" "x_H(mm)" "paper(mm)" "dev L/H" "T_set(s)" sims
for m in vacuum blood soybean_oil olive_oil corn_syrup; do
  "$bin" roa --medium "$m" --json | "$py" -c '
import json, sys
r = json.load(sys.stdin)
m = sys.argv[1]
pl, ph = r.get("paper_x_L_mm"), r.get("paper_x_H_mm")
paper = "[-%.1f, %.1f]" % (pl, ph) if pl else "-"
dev = "%+.0f%%/%+.0f%%" % (100*(r["x_L_mm"]/pl-1), 100*(r["x_H_mm"]/ph-1)) if pl else "-"
print("%-12s %-10.4g %-10.3g %-9.3f %-9.3f %-16s %-10s %-8.3f %-6d" % (m, r["viscosity_pa_s"], r["beta"],
      r["x_L_mm"], r["x_H_mm"], paper, dev, r["settling_time_s"], r["simulations"]))
' "$m"
done
echo "Magnet field data RECONSTRUCTED (data/README.md); corn-syrup viscosity ASSUMED (1.3806 Pa*s)."
