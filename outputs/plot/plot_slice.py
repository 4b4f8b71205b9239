"""The region of attraction in a plane through the equilibrium, from a roasweep region
file (format "roasweep-region", layout in outputs/slice_file.h): the ray slice as a filled
polygon with each ray's deciding Outcome at its boundary point (flagged rays marked), the
grid slice's leaf cells, the 1-D ROA' [-x_L, x_H] of the line search on the horizontal axis,
and a certified inner interval along it where the file has one (/slice/certified_low,
/slice/certified_high).

Usage: /usr/bin/python3 outputs/plot/plot_slice.py REGION.h5 OUT.png [--title TEXT]
Lengths are drawn in mm (m, m/s, m*s -> mm, mm/s, mm*s); other units as stored.
Needs Debian's h5py and matplotlib: run with /usr/bin/python3.
"""
import sys

import h5py
import h5check
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import PatchCollection  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch, Rectangle  # noqa: E402

OUTCOME_COLOURS = ["tab:green", "tab:red", "tab:blue", "tab:purple", "tab:gray", "black"]
OUTCOME_NAMES = ["converged", "captured", "escaped", "diverged", "undecided", "solver_failure"]
LIMITED, NOT_INTERVAL, SOLVER_FAILURE = 1, 2, 4


def text(v):
    return v.decode() if isinstance(v, bytes) else str(v)


def display(unit):
    """(factor, label) that draws a unit in mm where it is a length-based SI unit."""
    if unit in ("m", "m/s", "m*s", "m/s^2"):
        return 1e3, "m" + unit
    return 1.0, unit


def read_group(f, name):
    if name not in f:
        return None
    g = f[name]
    d = {k: g[k][()] for k in g}
    d["attrs"] = {k: (text(v) if isinstance(v, (bytes, str)) else v) for k, v in g.attrs.items()}
    return d


def draw_grid(ax, g, fa, fb):
    conv, bound, other = [], [], []
    for alo, ahi, blo, bhi, oc, b in zip(g["leaf_a_lo"], g["leaf_a_hi"], g["leaf_b_lo"], g["leaf_b_hi"],
                                         g["leaf_outcome"], g["leaf_boundary"]):
        r = Rectangle((alo * fa, blo * fb), (ahi - alo) * fa, (bhi - blo) * fb)
        (bound if b else conv if oc == 0 else other).append((r, oc))
    if conv:
        ax.add_collection(PatchCollection([r for r, _ in conv], facecolor="tab:green", alpha=0.25,
                                          edgecolor="none"))
    if other:
        ax.add_collection(PatchCollection([r for r, _ in other], alpha=0.08, edgecolor="none",
                                          facecolor=[OUTCOME_COLOURS[o] if o >= 0 else "0.5" for _, o in other]))
    if bound:
        ax.add_collection(PatchCollection([r for r, _ in bound], facecolor="0.35", alpha=0.6,
                                          edgecolor="none"))
    ax.set_xlim(g["attrs"]["a_lo"] * fa, g["attrs"]["a_hi"] * fa)
    ax.set_ylim(g["attrs"]["b_lo"] * fb, g["attrs"]["b_hi"] * fb)


def draw_slice(ax, s, fa, fb, handles):
    a, b = s["boundary_a"] * fa, s["boundary_b"] * fb
    ax.fill(a, b, color="tab:green", alpha=0.3, lw=0)
    ax.plot(np.append(a, a[:1]), np.append(b, b[:1]), "-", color="tab:green", lw=1.2)
    oc, fl = s["outcome"], s["flags"]
    for o in sorted(set(int(v) for v in oc)):
        sel = oc == o
        ax.plot(a[sel], b[sel], "o", ms=3.5, color=OUTCOME_COLOURS[o])
        handles.append(Line2D([], [], marker="o", ls="none", ms=4, color=OUTCOME_COLOURS[o],
                              label=f"ray ends: {OUTCOME_NAMES[o]}"))
    for bit, marker, label in ((NOT_INTERVAL, "x", "not an interval (second crossing)"),
                               (LIMITED, "^", "limited (scan_max)")):
        sel = (fl & bit) != 0
        if sel.any():
            ax.plot(a[sel], b[sel], marker, ms=8, mfc="none", color="k")
            handles.append(Line2D([], [], marker=marker, ls="none", mfc="none", color="k", label=label))


def draw_line(ax, s, fa, handles):
    """ROA' and the certified interval on the horizontal axis (b = 0)."""
    if "roa_x_L" in s and "roa_x_H" in s:
        lo, hi = -float(s["roa_x_L"]) * fa, float(s["roa_x_H"]) * fa
        ax.plot([lo, hi], [0, 0], "-", color="tab:orange", lw=4, solid_capstyle="butt", zorder=5)
        ax.plot([lo, hi], [0, 0], "|", color="tab:orange", ms=14, mew=2, zorder=5)
        handles.append(Line2D([], [], color="tab:orange", lw=4, label=f"ROA' [{lo:.3g}, {hi:.3g}]"))
    if "certified_low" in s and "certified_high" in s:
        lo, hi = -float(s["certified_low"]) * fa, float(s["certified_high"]) * fa
        ax.plot([lo, hi], [0, 0], "-", color="tab:cyan", lw=8, alpha=0.8, solid_capstyle="butt", zorder=4)
        handles.append(Line2D([], [], color="tab:cyan", lw=8, alpha=0.8,
                              label=f"certified [{lo:.3g}, {hi:.3g}]"))


def main():
    args = sys.argv[1:]
    title = None
    if "--title" in args:
        i = args.index("--title")
        if i + 1 >= len(args):
            sys.exit(__doc__)
        title = args[i + 1]
        del args[i:i + 2]
    if len(args) != 2:
        sys.exit(__doc__)
    path, out = args

    def read():
        with h5py.File(path, "r") as f:
            if text(f.attrs.get("format", "")) != "roasweep-region":
                sys.exit(f"{path}: not a roasweep region file (format attribute)")
            return text(f.attrs.get("model", "")), read_group(f, "slice"), read_group(f, "grid")

    # Read in a checking child process first (h5check.py): a damaged file is an error
    # naming it, never a crash of the script.
    model, s, g = h5check.run_checked(path, read)
    if s is None and g is None:
        sys.exit(f"{path}: no /slice or /grid group to draw")
    meta = (s or g)["attrs"]
    fa, ua = display(meta["unit_a"])
    fb, ub = display(meta["unit_b"])
    fig, ax = plt.subplots(figsize=(7, 5.2))
    handles = []
    if g is not None:
        draw_grid(ax, g, fa, fb)
        handles += [Patch(facecolor="tab:green", alpha=0.25, label="grid: converged"),
                    Patch(facecolor="0.35", alpha=0.6, label="grid: boundary cells")]
    if s is not None:
        draw_slice(ax, s, fa, fb, handles)
        draw_line(ax, s, fa, handles)
    ax.axhline(0, color="0.6", lw=0.6, zorder=0)
    ax.axvline(0, color="0.6", lw=0.6, zorder=0)
    ax.set_xlabel(f"{meta['name_a']} - equilibrium [{ua}]")
    ax.set_ylabel(f"{meta['name_b']} - equilibrium [{ub}]")
    if s is not None and g is None:
        ax.autoscale_view()
    parts = []
    if s is not None:
        parts.append(f"{int(s['attrs']['rays'])} rays, area {s['attrs']['area'] * fa * fb:.4g} {ua}*{ub}")
    if g is not None:
        parts.append(f"grid area {g['attrs']['area_estimate'] * fa * fb:.4g} {ua}*{ub}")
    ax.set_title(title or f"ROA slice ({model}): " + "; ".join(parts), fontsize=9)
    ax.legend(handles=handles, fontsize=7, loc="best")
    ax.grid(True, alpha=0.25)
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
