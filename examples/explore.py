#!/usr/bin/python3
"""Exploring roasweep results from Python: a sweep file as an xarray.Dataset,
selection by label, a plot, and single ROA' evaluations beside a sweep.

    ./scripts/reproduce.sh            # or: roasweep run sweeps/configs/fig5.toml -o results/fig5.h5
    PYTHONPATH=build/release/python /usr/bin/python3 examples/explore.py \\
        [--fig5 results/fig5.h5] [--fig6 results/fig6.h5] [--out results/explore.png]

Debian's /usr/bin/python3 with python3-xarray, python3-h5netcdf, python3-matplotlib.
Part 1 needs only the results file. Part 2 calls roasweep.roa, which needs the compiled
module roasweep._core; without it, part 2 says so and is skipped.
"""
import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
try:
    import roasweep
except ImportError:  # not on PYTHONPATH: the default build tree
    sys.path.insert(0, str(ROOT / "build" / "release" / "python"))
    import roasweep

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def part1_fig5(path, out):
    """Open fig5.h5 as a Dataset, select by medium and slew rate, plot ROA' against S."""
    ds = roasweep.open_results(path)
    print(f"{path}: {ds.attrs['model']}, {dict(ds.sizes)}, written by roasweep "
          f"{ds.attrs['program_version']} ({ds.attrs['git_commit']})")
    media = [str(m) for m in ds.medium.values]
    medium = "soybean_oil" if "soybean_oil" in media else media[0]
    # Text axes select exactly; numeric axes are SI doubles: pick the nearest slew rate.
    at = ds.sel(medium=medium).sel(slew_rate=0.08162, method="nearest")
    S = float(at.slew_rate) * 1e3
    print(f"  {medium}, S = {S:.2f} mm/s: ROA' = [-{float(at.x_L) * 1e3:.3f}, "
          f"{float(at.x_H) * 1e3:.3f}] mm, beta = {float(at.beta):.3g}, status {int(at.status)}")

    fig, ax = plt.subplots(figsize=(7, 4.5))
    for m in media:
        one = ds.sel(medium=m)
        S_mm = one.slew_rate * 1e3
        line, = ax.plot(S_mm, one.x_H * 1e3, label=m)
        ax.plot(S_mm, -one.x_L * 1e3, color=line.get_color())
    ax.axhline(0, color="0.6", lw=0.8)
    ax.set_xlabel(f"slew rate S (mm/s) — {ds.slew_rate.attrs.get('long_name', '')}")
    ax.set_ylabel("ROA' = [-x_L, x_H] (mm)")
    ax.legend(fontsize=8)
    ax.set_title(f"{ds.attrs['model']}: ROA' against the slew rate")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(f"  plot: {out}")
    return float(at.x_L), float(at.x_H)


def part2_fig6(path, radii_mm):
    """ROA' at a few radii by roasweep.roa, one call each with the sweep's own beta at that
    point (SI in, SI out: the package's unit rule), beside the fig6 sweep's values."""
    ds = roasweep.open_results(path)
    tol_mm = ds.attrs["roa_tol_m"] * 1e3
    medium = ds.attrs.get("model.medium", "olive_oil")
    print(f"{path}: {dict(ds.sizes)}; roasweep.roa at the sweep's beta per radius "
          f"(bisection tolerance {tol_mm:g} mm)")
    print(f"  {'r (mm)':>7} {'beta':>9} {'x_L sweep':>10} {'x_L roa':>9} {'x_H sweep':>10} {'x_H roa':>9}")
    rows = []
    for r in radii_mm:
        at = ds.sel(radius=r * 1e-3, method="nearest")
        r_mm = float(at.radius) * 1e3
        try:
            one = roasweep.roa(model="pm_levitation", medium=medium, radius=at.radius.values,
                               beta=at.beta.values, tol=ds.attrs["roa_tol_m"])
        except ImportError as e:  # no roasweep._core in this build
            print(f"  part 2 skipped: {e}")
            return None
        rows.append((r_mm, float(at.x_L) * 1e3, one.x_L * 1e3, float(at.x_H) * 1e3, one.x_H * 1e3))
        print(f"  {r_mm:7.3f} {float(at.beta):9.3g} {rows[-1][1]:10.3f} {rows[-1][2]:9.3f} "
              f"{rows[-1][3]:10.3f} {rows[-1][4]:9.3f}")
    worst = max(max(abs(a - b), abs(c - d)) for _, a, b, c, d in rows)
    print(f"  largest difference {worst:.3g} mm (the same evaluation: expected 0)")
    return rows


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--fig5", default=str(ROOT / "results" / "fig5.h5"))
    p.add_argument("--fig6", default=str(ROOT / "results" / "fig6.h5"))
    p.add_argument("--out", default=str(ROOT / "results" / "explore.png"))
    p.add_argument("--radii-mm", type=float, nargs="+", default=[0.3, 0.6, 0.9, 1.2])
    a = p.parse_args()
    part1_fig5(a.fig5, a.out)
    if Path(a.fig6).exists():
        part2_fig6(a.fig6, a.radii_mm)
    else:
        print(f"{a.fig6}: not found (roasweep run sweeps/configs/fig6.toml -o {a.fig6}); part 2 skipped")


if __name__ == "__main__":
    main()
