"""Shared helpers of the figure scripts: read a roasweep results file (HDF5, layout in
docs/sweeps.md) and draw ROA' = [-x_L, x_H] in the form of seed 000's Figs. 5-7.

Needs Debian's h5py and matplotlib: run with /usr/bin/python3.
"""
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

MEDIUM_COLOURS = {
    "vacuum": "tab:blue",
    "blood": "tab:red",
    "soybean_oil": "tab:olive",
    "olive_oil": "tab:green",
    "corn_syrup": "tab:orange",
}


def text(v):
    return v.decode() if isinstance(v, bytes) else str(v)


def load(path):
    """Returns a dict: axes {name: values (SI or str)}, axis_order, results and derived
    arrays shaped like the sweep, root attributes."""
    with h5py.File(path, "r") as f:
        if text(f.attrs.get("format", "")) != "roasweep-results":
            sys.exit(f"{path}: not a roasweep results file")
        order = [a for a in text(f.attrs["axes"]).split(",") if a]
        axes, axis_attrs = {}, {}
        for name in order:
            d = f["axes"][name]
            axes[name] = [text(v) for v in d[()]] if d.dtype.kind in "OS" else d[()]
            axis_attrs[name] = {k: d.attrs[k] for k in d.attrs}
        # Format version 2 also links the axes into /results and /derived (the same objects,
        # docs/sweeps.md): those are not per-point quantities.
        axis_ids = [f["axes"][n].id for n in f["axes"]]

        def per_point(group):
            g = f[group]
            return {k: g[k][()] for k in g if not any(g[k].id == i for i in axis_ids)}

        res, der = per_point("results"), per_point("derived")
        attrs = {k: f.attrs[k] for k in f.attrs}
    return {"axes": axes, "axis_attrs": axis_attrs, "order": order, "results": res,
            "derived": der, "attrs": attrs}


def draw_roa(ax, x, xL, xH, status, colour, label):
    """-x_L below and x_H above the axis, the same colour; points with status bits are
    marked with open circles (see /results/status)."""
    xL_mm, xH_mm = 1e3 * np.asarray(xL), 1e3 * np.asarray(xH)
    ax.plot(x, xH_mm, "-", color=colour, label=label, lw=1.6)
    ax.plot(x, -xL_mm, "-", color=colour, lw=1.6)
    bad = np.asarray(status) != 0
    if bad.any():
        ax.plot(np.asarray(x)[bad], xH_mm[bad], "o", mfc="none", color=colour, ms=5)
        ax.plot(np.asarray(x)[bad], -xL_mm[bad], "o", mfc="none", color=colour, ms=5)


def finish(fig, ax, out, title):
    ax.axhline(0.0, color="0.6", lw=0.8)
    ax.set_ylabel("ROA' boundaries  -x_L, x_H  [mm]")
    ax.set_title(title, fontsize=10)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    print(f"wrote {out}")
