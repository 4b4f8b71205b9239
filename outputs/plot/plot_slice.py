"""Draws a roasweep region file (format "roasweep-region", layout in outputs/slice_file.h),
whatever analysis wrote it:

- slice: the ray slice as a filled polygon with each ray's deciding Outcome at its boundary
  point; edges at a limited ray (converged up to ray_scan_max: a lower bound, not the
  boundary) dashed and named; the 1-D ROA' [-x_L, x_H] of the line search on the
  horizontal axis and a certified inner interval along it where the file has one;
- grid: the quadtree's leaf cells (converged, boundary, other), with the same line marks;
- min_displacement: the boundary radius of every searched direction (sorted), by deciding
  Outcome, limited directions marked, the minimum and its state;
- basin: the converging fraction with its Wilson interval and the samples per Outcome.

The title names the model, the medium, the slew rate and the tuning; state quantities are
in the CLI's units (thousandths of SI: mm, mm/s, mA, mm*s).

Usage: /usr/bin/python3 outputs/plot/plot_slice.py REGION.h5 OUT.png [--title TEXT]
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
LIMITED_TEXT = "converged up to ray_scan_max (a lower bound, not the boundary)"


def text(v):
    if isinstance(v, np.ndarray) and v.shape == ():
        v = v[()]
    return v.decode() if isinstance(v, bytes) else str(v)


def display(unit):
    """(factor, label): a state unit in the CLI's thousandths of SI (m -> mm, m/s -> mm/s,
    A -> mA, m*s -> mm*s)."""
    if unit in ("m", "m/s", "m*s", "m/s^2", "A", "V"):
        return 1e3, "m" + unit
    return 1.0, unit


def read_group(f, name):
    if name not in f:
        return None
    g = f[name]
    d = {k: g[k][()] for k in g if isinstance(g[k], h5py.Dataset)}
    d["attrs"] = {k: (text(v) if isinstance(v, (bytes, str)) else v) for k, v in g.attrs.items()}
    return d


def title_of(f):
    """'ROA slice: pm_levitation, soybean oil, S = 81.62 mm/s, beta = 3.16e-06 (optimised)'."""
    a = {k: text(v) if isinstance(v, (bytes, str)) else v for k, v in f.attrs.items()}
    m = {k: text(v) if isinstance(v, (bytes, str)) else v for k, v in f["model"].attrs.items()} if "model" in f else {}
    parts = [a.get("model", "?")]
    if "medium" in m:
        parts.append(str(m["medium"]).replace("_", " "))
    if "slew_rate" in m:
        parts.append(f"S = {float(m['slew_rate']) * 1e3:.4g} mm/s")
    if "tuning_name" in a:
        mode = a.get("tuning_mode", "")
        parts.append(f"{a['tuning_name']} = {float(a['tuning']):.3g}" + (" (optimised)" if mode == "optimize" else ""))
    return ", ".join(parts)


def draw_grid(ax, g, fa, fb, handles):
    conv, bound, other = [], [], []
    for alo, ahi, blo, bhi, oc, b in zip(g["leaf_a_lo"], g["leaf_a_hi"], g["leaf_b_lo"], g["leaf_b_hi"],
                                         g["leaf_outcome"], g["leaf_boundary"]):
        r = Rectangle((alo * fa, blo * fb), (ahi - alo) * fa, (bhi - blo) * fb)
        (bound if b else conv if oc == 0 else other).append((r, oc))
    if conv:
        ax.add_collection(PatchCollection([r for r, _ in conv], facecolor="tab:green", alpha=0.25,
                                          edgecolor="none"))
        handles.append(Patch(facecolor="tab:green", alpha=0.25, label="grid: converged cells"))
    if other:
        ax.add_collection(PatchCollection([r for r, _ in other], alpha=0.08, edgecolor="none",
                                          facecolor=[OUTCOME_COLOURS[o] if o >= 0 else "0.5" for _, o in other]))
        handles.append(Patch(facecolor="0.5", alpha=0.15, label="grid: not converging (colour: Outcome)"))
    if bound:
        ax.add_collection(PatchCollection([r for r, _ in bound], facecolor="0.35", alpha=0.6,
                                          edgecolor="none"))
        handles.append(Patch(facecolor="0.35", alpha=0.6, label="grid: boundary cells"))
    ax.set_xlim(g["attrs"]["a_lo"] * fa, g["attrs"]["a_hi"] * fa)
    ax.set_ylim(g["attrs"]["b_lo"] * fb, g["attrs"]["b_hi"] * fb)


def limited_of(s):
    """Per-ray limited flag: the file's `limited` dataset where it has one, else the
    `limited` bit of /slice/flags."""
    if "limited" in s:
        return np.asarray(s["limited"]).astype(bool)
    return (np.asarray(s["flags"]).astype(int) & LIMITED) != 0


def draw_slice(ax, s, fa, fb, handles):
    a, b = np.asarray(s["boundary_a"]) * fa, np.asarray(s["boundary_b"]) * fb
    ax.fill(a, b, color="tab:green", alpha=0.3, lw=0)
    limited = limited_of(s)
    n = len(a)
    solid_drawn = dashed_drawn = False
    for k in range(n):  # edge k -> k+1: dashed when either end is a limited ray
        j = (k + 1) % n
        dashed = limited[k] or limited[j]
        ax.plot([a[k], a[j]], [b[k], b[j]], "--" if dashed else "-", color="tab:green", lw=1.2 if not dashed else 1.4)
        solid_drawn |= not dashed
        dashed_drawn |= dashed
    if solid_drawn:
        handles.append(Line2D([], [], color="tab:green", lw=1.2, label="boundary of the ray slice"))
    if dashed_drawn:
        n_lim = int(limited.sum())
        handles.append(Line2D([], [], color="tab:green", lw=1.4, ls="--",
                              label=f"edges at {n_lim} limited ray{'' if n_lim == 1 else 's'}: {LIMITED_TEXT}"))
    oc, fl = np.asarray(s["outcome"]).astype(int), np.asarray(s["flags"]).astype(int)
    for o in sorted(set(oc.tolist())):
        sel = (oc == o) & ~limited
        if not sel.any():
            continue
        ax.plot(a[sel], b[sel], "o", ms=3.5, color=OUTCOME_COLOURS[o])
        handles.append(Line2D([], [], marker="o", ls="none", ms=4, color=OUTCOME_COLOURS[o],
                              label=f"ray ends: {OUTCOME_NAMES[o]}"))
    if limited.any():
        ax.plot(a[limited], b[limited], "^", ms=8, mfc="none", color="k")
        handles.append(Line2D([], [], marker="^", ls="none", mfc="none", color="k",
                              label="limited ray's end (scan limit)"))
    sel = (fl & NOT_INTERVAL) != 0
    if sel.any():
        ax.plot(a[sel], b[sel], "x", ms=8, color="k")
        handles.append(Line2D([], [], marker="x", ls="none", color="k", label="not an interval (second crossing)"))


def draw_line(ax, s, fa, handles):
    """ROA' and the certified interval on the horizontal axis (b = 0), when the file has them."""
    if "roa_x_L" in s and "roa_x_H" in s and np.isfinite(s["roa_x_L"]) and np.isfinite(s["roa_x_H"]):
        lo, hi = -float(s["roa_x_L"]) * fa, float(s["roa_x_H"]) * fa
        ax.plot([lo, hi], [0, 0], "-", color="tab:orange", lw=4, solid_capstyle="butt", zorder=5)
        ax.plot([lo, hi], [0, 0], "|", color="tab:orange", ms=14, mew=2, zorder=5)
        handles.append(Line2D([], [], color="tab:orange", lw=4, label=f"ROA' [{lo:.3g}, {hi:.3g}]"))
    if ("certified_low" in s and "certified_high" in s and np.isfinite(s["certified_low"])
            and np.isfinite(s["certified_high"])):
        lo, hi = -float(s["certified_low"]) * fa, float(s["certified_high"]) * fa
        ax.plot([lo, hi], [0, 0], "-", color="tab:cyan", lw=8, alpha=0.8, solid_capstyle="butt", zorder=4)
        handles.append(Line2D([], [], color="tab:cyan", lw=8, alpha=0.8, label=f"certified [{lo:.3g}, {hi:.3g}]"))


def plane_figure(f, s, g, title):
    meta = (s or g)["attrs"]
    fa, ua = display(meta["unit_a"])
    fb, ub = display(meta["unit_b"])
    fig, ax = plt.subplots(figsize=(7.5, 6.2))
    handles = []
    if g is not None:
        draw_grid(ax, g, fa, fb, handles)
        draw_line(ax, g, fa, handles)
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
        lim = int(limited_of(s).sum())
        kind = f"a lower bound ({lim} limited rays)" if lim else "within the tolerance"
        parts.append(f"{int(s['attrs']['rays'])} rays, area {float(s['attrs']['area']) * fa * fb:.4g} {ua}*{ub}, {kind}")
    if g is not None:
        parts.append(f"grid area {float(g['attrs']['area_estimate']) * fa * fb:.4g} {ua}*{ub}")
    ax.set_title(title or f"ROA slice ({meta['name_a']}, {meta['name_b']}): {title_of(f)}\n" + "; ".join(parts),
                 fontsize=9)
    ax.grid(True, alpha=0.25)
    return fig, ax, handles


def min_figure(f, m, names, units, title):
    radius = np.asarray(m["radius"], float)
    oc = np.asarray(m["outcome"]).astype(int)
    limited = (np.asarray(m["flags"]).astype(int) & LIMITED) != 0
    order = np.argsort(radius)
    fig, ax = plt.subplots(figsize=(7.5, 5.6))
    handles = []
    k = np.arange(len(radius))
    for o in sorted(set(oc.tolist())):
        sel = (oc[order] == o) & ~limited[order]
        if sel.any():
            ax.plot(k[sel], radius[order][sel], "o", ms=3, color=OUTCOME_COLOURS[o])
            handles.append(Line2D([], [], marker="o", ls="none", ms=4, color=OUTCOME_COLOURS[o],
                                  label=f"direction's boundary decided by {OUTCOME_NAMES[o]}"))
    if limited.any():
        ax.plot(k[limited[order]], radius[order][limited[order]], "^", ms=6, mfc="none", color="k")
        handles.append(Line2D([], [], marker="^", ls="none", mfc="none", color="k",
                              label="limited direction: no lost start up to ray_scan_max (a lower bound)"))
    rmin = float(m["attrs"]["min_radius"])
    ax.axhline(rmin, color="tab:red", lw=1.0, ls=":")
    off = np.asarray(m.get("min_offset", []), float)
    state = ", ".join(f"{n} = {v * display(u)[0]:.4g} {display(u)[1]}" for n, u, v in zip(names, units, off))
    handles.append(Line2D([], [], color="tab:red", ls=":", label=f"minimum {rmin:.4g} at ({state})"))
    scales = np.asarray(m["scales"], float)
    sc = ", ".join(f"{n} {v * display(u)[0]:g} {display(u)[1]}" for n, u, v in zip(names, units, scales) if v > 0)
    ax.set_xlabel("direction, sorted by its boundary radius")
    ax.set_ylabel("boundary radius [reference magnitudes]")
    ax.set_title(title or f"Smallest lost displacement: {title_of(f)}\n{len(radius)} directions, minimum {rmin:.4g}; "
                 f"reference magnitudes {sc}", fontsize=9)
    ax.grid(True, alpha=0.25)
    return fig, ax, handles


def basin_figure(f, b, names, units, title):
    counts = np.asarray(b["outcome_counts"]).astype(int)
    a = b["attrs"]
    fig, ax = plt.subplots(figsize=(7.5, 5.2))
    handles = []
    shown = [i for i, c in enumerate(counts) if c > 0]
    ax.bar([OUTCOME_NAMES[i] for i in shown], [counts[i] for i in shown], color=[OUTCOME_COLOURS[i] for i in shown])
    ax.set_ylabel("samples of the box")
    lo, hi = np.asarray(b["low"], float), np.asarray(b["high"], float)
    box = ", ".join(f"{n} [{l * display(u)[0]:.3g}, {h * display(u)[0]:.3g}] {display(u)[1]}"
                    for n, u, l, h in zip(names, units, lo, hi))
    frac, wl, wh = float(a["fraction"]), float(a.get("ci_low", a.get("wilson_low"))), float(a.get("ci_high", a.get("wilson_high")))
    handles.append(Patch(facecolor="none", edgecolor="none",
                         label=f"converging fraction {frac:.4g}, Wilson 95 % [{wl:.4g}, {wh:.4g}]"))
    handles.append(Patch(facecolor="none", edgecolor="none", label=f"box: {box}"))
    ax.set_title(title or f"Basin fraction: {title_of(f)}\n{int(a['samples'])} samples (seed {text(a['seed'])})",
                 fontsize=9)
    ax.grid(True, axis="y", alpha=0.25)
    return fig, ax, handles


def legend_below(fig, ax, handles):
    """The legend under the axes' labels (never over them): placed below the axes' tight
    box, then the axes shrunk until the legend fits in the figure."""
    if not handles:
        fig.tight_layout()
        return None
    fig.tight_layout()
    leg = None
    for _ in range(3):
        if leg is not None:
            leg.remove()
        r = fig.canvas.get_renderer()
        box = ax.get_tightbbox(r).transformed(fig.transFigure.inverted())
        leg = fig.legend(handles=handles, fontsize=7, loc="upper center", bbox_to_anchor=(0.5, box.y0 - 0.01),
                         ncol=1 if max(len(h.get_label()) for h in handles) > 48 else 2, frameon=False)
        lb = leg.get_window_extent(r).transformed(fig.transFigure.inverted())
        if lb.y0 >= 0.005:
            break
        pos = ax.get_position()
        need = 0.01 - lb.y0
        ax.set_position([pos.x0, pos.y0 + need, pos.width, pos.height - need])
    return leg


def main(argv):
    if any(a in ("-h", "--help") for a in argv):
        print(__doc__)
        return 0
    args = list(argv)
    title = None
    if "--title" in args:
        i = args.index("--title")
        if i + 1 >= len(args):
            print(__doc__, file=sys.stderr)
            return 2
        title = args[i + 1]
        del args[i:i + 2]
    if len(args) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    path, out = args

    def read_all():
        with h5py.File(path, "r") as f:
            for name in ("slice", "grid", "min_displacement", "basin"):
                read_group(f, name)
            if "state" in f:
                f["state/names"][()], f["state/units"][()]
            title_of(f)

    # Read in a checking child process first (h5check.py): a damaged file is an error
    # naming it, never a crash of the script.
    try:
        h5check.run_checked(path, read_all)
    except (ValueError, OSError, KeyError) as e:
        print(f"{path}: {e}", file=sys.stderr)
        return 2
    with h5py.File(path, "r") as f:
        if text(f.attrs.get("format", "")) != "roasweep-region":
            print(f"{path}: not a roasweep region file (format attribute)", file=sys.stderr)
            return 2
        s, g = read_group(f, "slice"), read_group(f, "grid")
        m, b = read_group(f, "min_displacement"), read_group(f, "basin")
        names = [text(v) for v in f["state/names"][()]] if "state" in f else []
        units = [text(v) for v in f["state/units"][()]] if "state" in f else []
        if s is not None or g is not None:
            fig, ax, handles = plane_figure(f, s, g, title)
        elif m is not None:
            fig, ax, handles = min_figure(f, m, names, units, title)
        elif b is not None:
            fig, ax, handles = basin_figure(f, b, names, units, title)
        else:
            print(f"{path}: no /slice, /grid, /min_displacement or /basin group to draw", file=sys.stderr)
            return 2
        label = ax.get_title()
    legend_below(fig, ax, handles)
    fig.savefig(out, dpi=130, metadata={"Title": label, "Software": "roasweep outputs/plot",
                                        "Legend": "\n".join(h.get_label() for h in handles), "Source": path})
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
