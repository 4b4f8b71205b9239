#!/usr/bin/python3
"""Peer comparison on identical work (bench/README.md): roasweep vs SciPy solve_ivp vs
GNU Octave ode45, on seed 000 in vacuum at beta = 1e-6, rtol 1e-6, atol 1e-9.

1. Agreement: the Outcome of every x0 of AGREE (10 s horizon, stop on convergence) and
   ROA' (plain scan 0.25 mm + bisection to 0.01 mm, no interval check) must match the
   engine's: outcomes equal, |x_L - x_L,engine| and |x_H - x_H,engine| <= 0.01 mm.
2. Ratios, measured in this one run: per-trajectory wall time at equal work (x0 = 0.1 ..
   1.2 mm, 5 s horizon, no early stop) and wall time of the ROA' search. The engine is
   timed before and after the peers (median of its repetitions each time; the mean of the
   two is used) so that a load change on a shared machine shows as a spread.

Usage: /usr/bin/python3 bench/peers/compare.py --engine BUILD/bench/roasweep_equal_work
       [--no-octave] [--json FILE]
Exit status 0 when every peer agrees, 1 otherwise.
"""
import argparse
import json
import os
import shutil
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
AGREE = [-3.0, -2.0, -1.6, -1.2, -1.0, -0.5, 0.25, 0.5, 1.0, 1.4, 1.7, 2.0, 3.0]
WORK = [round(0.1 * k, 1) for k in range(1, 13)]
TOL_MM = 0.01


def lst(v):
    return ",".join("%g" % x for x in v)


def run_json(cmd):
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.stderr.write(p.stderr)
        raise SystemExit("failed: %s" % " ".join(cmd))
    return json.loads(p.stdout)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--engine", required=True)
    ap.add_argument("--reps", type=int, default=9)
    ap.add_argument("--no-octave", action="store_true")
    ap.add_argument("--json")
    a = ap.parse_args()

    engine_cmd = [a.engine, "engine", "--agree=" + lst(AGREE), "--work=" + lst(WORK),
                  "--reps=%d" % a.reps]
    eng1 = run_json(engine_cmd)
    peers = [("scipy", ["/usr/bin/python3", os.path.join(HERE, "pm_scipy.py"),
                        "--agree=" + lst(AGREE), "--work=" + lst(WORK)])]
    if not a.no_octave:
        octave = shutil.which("octave-cli") or shutil.which("octave")
        if octave:
            peers.append(("octave", [octave, "--no-gui", "-q", os.path.join(HERE, "pm_octave.m"),
                                     lst(AGREE), lst(WORK)]))
        else:
            print("Octave not found: its column is skipped (bench/run_all.sh installs it)")
    results = {name: run_json(cmd) for name, cmd in peers}
    eng2 = run_json(engine_cmd)

    eng = dict(eng1)
    eng["work_per_trajectory_s"] = 0.5 * (eng1["work_per_trajectory_s"] + eng2["work_per_trajectory_s"])
    eng["roa"] = dict(eng1["roa"])
    eng["roa"]["wall_s"] = 0.5 * (eng1["roa"]["wall_s"] + eng2["roa"]["wall_s"])

    ok = True
    print("== Agreement (seed 000, vacuum, beta = 1e-6, rtol 1e-6, atol 1e-9) ==")
    names = ["engine"] + [n for n, _ in peers]
    tools = {"engine": eng["tool"], **{n: results[n]["tool"] for n, _ in peers}}
    for n in names:
        print("  %-7s %s" % (n, tools[n]))
    print("%8s  " % "x0 (mm)" + "".join("%-12s" % n for n in names))
    for i, x in enumerate(AGREE):
        row = [eng["agree"][i]["outcome"]] + [results[n]["agree"][i]["outcome"] for n, _ in peers]
        same = all(r == row[0] for r in row)
        ok &= same
        print("%8g  " % x + "".join("%-12s" % r for r in row) + ("" if same else "  MISMATCH"))
    print("\nROA' (mm), plain scan 0.25 mm + bisection to %g mm:" % TOL_MM)
    er = eng["roa"]
    print("  %-7s [-%.5f, %.5f]  %d simulations" % ("engine", er["x_L_mm"], er["x_H_mm"],
                                                    er["simulations"]))
    for n, _ in peers:
        r = results[n]["roa"]
        dl, dh = abs(r["x_L_mm"] - er["x_L_mm"]), abs(r["x_H_mm"] - er["x_H_mm"])
        good = dl <= TOL_MM + 1e-12 and dh <= TOL_MM + 1e-12
        ok &= good
        print("  %-7s [-%.5f, %.5f]  %d simulations  |dx_L| = %.5f, |dx_H| = %.5f  %s" % (
            n, r["x_L_mm"], r["x_H_mm"], r["simulations"], dl, dh,
            "within tolerance" if good else "OUTSIDE TOLERANCE"))
    print("agreement: %s" % ("PASS" if ok else "FAIL"))

    print("\n== Ratios (measured side by side in this run) ==")
    print("engine per-trajectory time, before/after the peers: %.1f / %.1f us;"
          " ROA' search %.2f / %.2f ms" % (
              eng1["work_per_trajectory_s"] * 1e6, eng2["work_per_trajectory_s"] * 1e6,
              eng1["roa"]["wall_s"] * 1e3, eng2["roa"]["wall_s"] * 1e3))
    print("%-8s %18s %10s %12s %16s %10s" % ("tool", "per trajectory", "ratio", "rhs evals",
                                             "ROA' search", "ratio"))
    rows = [("engine", eng)] + [(n, results[n]) for n, _ in peers]
    table = []
    for n, r in rows:
        tw = r["work_per_trajectory_s"]
        trr = r["roa"]["wall_s"]
        nf = r.get("work_rhs_evals_per_trajectory")
        table.append({"tool": n, "per_trajectory_s": tw, "ratio_trajectory": tw / eng["work_per_trajectory_s"],
                      "roa_s": trr, "ratio_roa": trr / eng["roa"]["wall_s"], "rhs_evals": nf})
        print("%-8s %15.3f ms %9.1fx %12s %13.3f s %9.1fx" % (
            n, tw * 1e3, tw / eng["work_per_trajectory_s"],
            "%.0f" % nf if nf else "n/a", trr, trr / eng["roa"]["wall_s"]))
    print("(target: peers >= 100x slower per trajectory at equal work)")
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"agree_ok": ok, "table": table, "engine_runs": [eng1, eng2],
                       "peers": results}, f, indent=1)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
