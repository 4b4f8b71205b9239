#!/usr/bin/env bash
# Prints ROA' at S = 81.62 mm/s, r = 0.5 mm, k = 1, beta optimised, for every medium, next
# to the values quoted in seed 000 section IV, with what decided each side (the Outcome of
# the first failing run) and the point's status flags.
# Usage: scripts/paper_table.sh [ROASWEEP]
set -euo pipefail
bin=${1:-build/release/sweeps/roasweep}
py=/usr/bin/python3
printf '%-12s %-9s %-9s %-8s %-8s %-13s %-10s %-6s %-5s %-19s %s\n' medium "eta(Pa*s)" "beta*" "x_L(mm)" "x_H(mm)" \
  "paper(mm)" "dev L/H" "T_s(s)" sims "decided by L / H" status
for m in vacuum blood soybean_oil olive_oil corn_syrup; do
  # Exit 1 is a result that carries a status flag (printed in the last column), not a failure.
  set +e
  json=$("$bin" roa --medium "$m" --json)
  rc=$?
  set -e
  if [ "$rc" -gt 1 ]; then echo "paper_table: roa --medium $m failed (exit $rc)" >&2; exit "$rc"; fi
  "$py" -c '
import json, sys
r = json.loads(sys.argv[2])
m = sys.argv[1]
pl, ph = r.get("paper_x_L_mm"), r.get("paper_x_H_mm")
paper = "[-%.1f, %.1f]" % (pl, ph) if pl else "-"
dev = "%+.0f%%/%+.0f%%" % (100*(r["x_L_mm"]/pl-1), 100*(r["x_H_mm"]/ph-1)) if pl else "-"
dec = "%s / %s" % (r.get("x_L_decided_by", "?"), r.get("x_H_decided_by", "?"))
print("%-12s %-9.4g %-9.3g %-8.3f %-8.3f %-13s %-10s %-6.3f %-5d %-19s %s" % (m, r["viscosity_pa_s"], r["beta"],
      r["x_L_mm"], r["x_H_mm"], paper, dev, r["settling_time_s"], r["simulations"], dec, r["status"]))
' "$m" "$json"
done
echo "Magnet field data RECONSTRUCTED (data/README.md); corn-syrup viscosity ASSUMED (1.3806 Pa*s)."
