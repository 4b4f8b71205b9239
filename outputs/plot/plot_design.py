"""How much the model's own controller family leaves: the design objective (P = min(x_L, x_H)
by default, or the one the sweep's [controller] design_objective names) of the tuned
controller (seed 000: beta optimised; the printed compensator of the em models) and of the
designed controller, against the axis of a sweep run with [controller] tuning = "design"
(docs/design.md), one line per value of the first axis of a two-axis grid (e.g. the medium).

Usage: /usr/bin/python3 outputs/plot/plot_design.py RESULTS.h5 OUT.png [TABLE.md]

Top panel: the objective of the tuned controller (dashed, open circles) and of the design
(solid, filled), labelled with what it is (a sample, or a lower or upper bound); a point whose
design carries a status flag is drawn as a cross and named in the legend; a point whose
tolerance check (check_agrees) failed is ringed in red. Bottom panel: the gain design - tuned.
With TABLE.md, one Markdown row per point (the tuned and the designed objective, the gain, P
of both when the objective is not P, the designed coordinates, the flags and the check) is
written too.
"""
import sys

import matplotlib.pyplot as plt
import numpy as np

import roaplot


def flags_text(legend, s):
    s = int(s)
    return "+".join(n for b, n in sorted(legend.items()) if b and s & b) or "ok"


# How the objectives are named on the axes and in the title (docs/design.md, Objectives).
OBJECTIVE_TEXT = {"P": "P", "certified": "certified interval", "slice_area": "slice area",
                  "min_lost_displacement": "smallest lost displacement", "basin_fraction": "basin fraction"}


def objective_name(r):
    """The objective the sweep's designs maximised (one per file: the config's
    [controller] design_objective); P in files written before that column existed."""
    if not r.has("design_objective"):
        return "P"
    names = {roaplot.text(v) for v in np.asarray(r.get("design_objective")).flat}
    if len(names) != 1:
        sys.exit(f"{r.path}: the points maximised different objectives {sorted(names)}; plot_design.py draws one")
    return names.pop()


def main(path, out, table=None):
    r = roaplot.Results(path)
    for q in ("tuned_P", "P_gain", "design_z"):
        if not r.has(q):
            sys.exit(f"{path}: no /results/{q}: not a sweep with [controller] tuning = \"design\"")
    if len(r.order) == 1 or r.mode == "zip":
        xname, gname, labels = r.order[-1], None, [None]
    elif len(r.order) == 2:
        gname, xname = r.order
        labels = list(r.axes[gname]) if isinstance(r.axes[gname], list) else [f"{v:g}" for v in r.axis_display(gname)[0]]
    else:
        sys.exit(f"{path}: plot_design.py draws one-axis sweeps or two-axis grids; this one has axes {r.order}")
    x, xunit = r.axis_display(xname)
    if isinstance(x, list):
        sys.exit(f"{path}: the axis {xname} is text; plot_design.py needs a numeric x axis")
    f, unit = r.display("x_L")
    P = np.minimum(r.get("x_L"), r.get("x_H")) * f
    Pt = np.asarray(r.get("tuned_P"), float) * f
    objective = objective_name(r)
    if objective == "P":
        Y, Yt, yunit, ylabel = P, Pt, unit, f"P = min(x_L, x_H) [{unit}]"
    else:
        fy, yunit = r.display("design_objective_value")
        Y = np.asarray(r.get("design_objective_value"), float) * fy
        Yt = np.asarray(r.get("tuned_objective_value"), float) * fy
        is_ = roaplot.text(np.asarray(r.get("design_objective_is")).flat[0]).replace("_", " ")
        ylabel = f"{OBJECTIVE_TEXT.get(objective, objective)} ({is_})" + (f" [{yunit}]" if yunit else "")
    gain = Y - Yt
    status = np.asarray(r.get("status"), int)
    check = np.asarray(r.get("check_agrees"), int)
    z = r.get("design_z")
    kept = np.asarray(r.get("design_kept_tuned"), int) | np.asarray(r.get("design_fell_back"), int)
    legend = r.legend("status")
    tuned_name = roaplot.text(r.attrs.get("tuning_name", ""))
    if gname == "medium":
        colours = roaplot.medium_colours(labels)
    else:
        palette = list(roaplot.MEDIUM_COLOURS.values()) + roaplot.SPARE_COLOURS
        colours = {lab: palette[i % len(palette)] for i, lab in enumerate(labels)}
    fig, (ax, bx) = plt.subplots(2, 1, figsize=(10.5, 8), sharex=True, gridspec_kw={"height_ratios": [3, 1.4]})
    rows = []
    flagged_names = set()
    for i, lab in enumerate(labels):
        idx = (i, slice(None)) if gname else slice(None)
        c = colours.get(lab, roaplot.DEFAULT_COLOUR) if lab is not None else roaplot.DEFAULT_COLOUR
        name = roaplot.pretty(lab) if lab is not None else roaplot.pretty(r.model)
        ax.plot(x, Yt[idx], "--o", color=c, mfc="none", ms=4, lw=1.2)
        ax.plot(x, Y[idx], "-", color=c, lw=1.8, label=name)
        st = status[idx]
        ok = st == 0
        ax.plot(np.asarray(x)[ok], Y[idx][ok], "o", color=c, ms=4)
        ax.plot(np.asarray(x)[~ok], Y[idx][~ok], "x", color=c, ms=7, mew=1.5)
        for b, n in legend.items():
            if b and np.any(st & b):
                flagged_names.add(n)
        bad = check[idx] == 0
        ax.plot(np.asarray(x)[bad], Y[idx][bad], "o", ms=11, mfc="none", mec="red", mew=1.2)
        bx.plot(x, gain[idx], "-o", color=c, ms=3)
        for j in range(len(x)):
            zz = z[idx][j] if gname else z[j]
            rows.append((name, x[j], Yt[idx][j], Y[idx][j], gain[idx][j], Pt[idx][j], P[idx][j],
                         "tuned kept" if kept[idx][j] else zz, flags_text(legend, st[j]),
                         "agrees" if check[idx][j] else "DISAGREES"))
    ax.plot([], [], "k--o", mfc="none", ms=4, label=f"tuned ({tuned_name + ' family' if tuned_name else 'own controller'})")
    ax.plot([], [], "k-o", ms=4, label="designed")
    if flagged_names:
        ax.plot([], [], "kx", ms=7, label="design flagged: " + ", ".join(sorted(flagged_names)))
    if (check == 0).any():
        ax.plot([], [], "o", ms=11, mfc="none", mec="red", label="tolerance check disagrees")
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0)
    T = r.attrs.get("settling_max_s", None)
    ax.set_title(f"{r.model}: {OBJECTIVE_TEXT.get(objective, objective)} of the tuned and of the designed controller" + (f" (T_s = {float(T):g} s)" if T is not None else ""))
    bx.set_ylabel(f"{objective} gain" + (f" [{yunit}]" if yunit else ""))
    bx.set_xlabel(f"{roaplot.pretty(xname)} [{xunit}]" if xunit else roaplot.pretty(xname))
    bx.grid(True, alpha=0.3)
    bx.axhline(0, color="k", lw=0.6)
    fig.tight_layout()
    # The PNG's text chunks: the title, the legend labels (one per line) and the source file.
    labels = ax.get_legend_handles_labels()[1]
    fig.savefig(out, dpi=110, metadata={"Title": ax.get_title(), "Software": "roasweep outputs/plot",
                                        "Legend": "\n".join(labels), "Source": str(path)})
    plt.close(fig)
    print(f"wrote {out}")
    if table:
        with open(table, "w") as fh:
            u = f" [{yunit}]" if yunit else ""
            p_cols = objective != "P"
            head = ((gname or "model", f"{xname} [{xunit}]" if xunit else xname, f"{objective} tuned{u}",
                     f"{objective} design{u}", f"gain{u}")
                    + ((f"P tuned [{unit}]", f"P design [{unit}]") if p_cols else ())
                    + ("design coordinates", "status", "check"))
            fh.write("| " + " | ".join(head) + " |\n| " + " | ".join("---" for _ in head) + " |\n")
            for row in rows:
                p = f" {row[5]:.4f} | {row[6]:.4f} |" if p_cols else ""
                fh.write(f"| {row[0]} | {row[1]:g} | {row[2]:.4f} | {row[3]:.4f} | {row[4]:+.4f} |{p} {row[7]} | {row[8]} | {row[9]} |\n")


if __name__ == "__main__":
    if len(sys.argv) not in (3, 4):
        sys.exit(__doc__)
    main(*sys.argv[1:])
