"""The [analysis] summary of a roasweep sweep (docs/regions.md) against its axis, above ROA' =
[-x_L, x_H] of the same points: the basin-stability fraction with its Wilson 95 % interval
(analysis = basin_fraction), the ray slice's area (slice) or the grid's estimated, inner
and outer areas (grid), or the smallest lost displacement beside the shorter side of ROA'
in the same reference magnitude (min_displacement). Each flagged point carries the marker
of each of its flags (the markers of roaplot.STATUS_STYLE, named by flag).

Sweeps: one axis; a zip sweep (the first axis on the x axis, every other zipped axis on a
top axis at the same points, named); a two-axis grid (one line per value of the first
axis). Other layouts are refused with a message.

Usage: /usr/bin/python3 outputs/plot/plot_analysis.py RESULTS.h5 OUT.png
Needs Debian's h5py and matplotlib: run with /usr/bin/python3.
"""
import sys

import matplotlib.pyplot as plt
import numpy as np

import roaplot


def flagged(ax, x, y, status, legend, colour, book):
    """The flags of each point in the upper panel, one marker per flag (as in every figure)."""
    status = np.asarray(status).astype(np.int64)
    spare = iter(roaplot.SPARE_MARKERS)
    for bit, name in sorted(legend.items()):
        mask = (status & bit) != 0 if bit else np.zeros(status.shape, bool)
        marker, fill = roaplot.status_style(name, spare)
        if not mask.any():
            continue
        ax.plot(np.asarray(x)[mask], np.asarray(y)[mask], marker, ls="none", ms=9, mew=1.4, mec=colour,
                mfc=colour if fill == "filled" else "none", color=colour, zorder=5)
        hint = roaplot.STATUS_HINTS.get(name)
        book.add_mark(("status", bit), roaplot._proxy(marker, mew=1.4, mfc="0.25" if fill == "filled" else "none",
                                                      color="0.25"), name + (f": {hint}" if hint else ""))


def first(r, *names):
    """The first of `names` the file has (the Wilson interval's columns have two namings among results files)."""
    for n in names:
        if r.has(n):
            return r.get(n)
    return None


def draw_summary(top, kind, s, x, colour, label, book, r):
    """One series of the analysis's summary; returns its y values (for the flag markers)."""
    if kind == "basin_fraction":
        y = np.asarray(s.get("basin_fraction"), float)
        lo = first_series(s, "basin_ci_low", "basin_low")
        hi = first_series(s, "basin_ci_high", "basin_high")
        h, = top.plot(x, y, "o-", color=colour)
        n = int(np.nanmax(np.asarray(s.get("basin_samples"), float)))
        book.add_series(h, f"{label}basin-stability fraction ({n} samples per point)")
        if lo is not None and hi is not None:
            top.fill_between(x, lo, hi, color=colour, alpha=0.25, lw=0)
            book.add_mark(("band", "wilson"), plt.Rectangle((0, 0), 1, 1, color="0.5", alpha=0.35, lw=0),
                          "Wilson 95 % interval")
        top.set_ylabel("converging fraction of the box")
        top.set_ylim(-0.02, 1.02)
        return y
    if kind == "slice":
        f, unit = r.display("slice_area")
        y = np.asarray(s.get("slice_area"), float) * f
        h, = top.plot(x, y, "o-", color=colour)
        plane = roaplot.text(np.asarray(s.get("plane")).flat[0])
        book.add_series(h, f"{label}area of the ({plane}) ray slice")
        top.set_ylabel(f"slice area [{unit}]")
        return y
    if kind == "grid":
        f, unit = r.display("grid_area")
        y = np.asarray(s.get("grid_area"), float) * f
        h, = top.plot(x, y, "o-", color=colour)
        book.add_series(h, f"{label}grid area (estimate)")
        top.fill_between(x, np.asarray(s.get("grid_area_inner"), float) * f,
                         np.asarray(s.get("grid_area_outer"), float) * f, color=colour, alpha=0.25, lw=0)
        book.add_mark(("band", "grid"), plt.Rectangle((0, 0), 1, 1, color="0.5", alpha=0.35, lw=0),
                      "inner .. outer (boundary cells)")
        top.set_ylabel(f"grid area [{unit}]")
        return y
    if kind == "min_displacement":
        y = np.asarray(s.get("min_displacement"), float)
        h, = top.plot(x, y, "o-", color=colour)
        book.add_series(h, f"{label}smallest lost displacement (any direction of the state)")
        fp, unit = r.display("P")
        hp, = top.plot(x, np.asarray(s.get("P"), float) * fp, "s--", color=colour, mfc="none", alpha=0.7)
        book.add_series(hp, f"{label}P = min(x_L, x_H) along the line [{unit}]")
        top.set_ylabel("radius [reference magnitudes]")
        return y
    sys.exit(f"{r.path}: unknown analysis '{kind}'")


def first_series(s, *names):
    for n in names:
        v = s.get(n)
        if v is not None:
            return np.asarray(v, float)
    return None


def main(path, out):
    r = roaplot.Results(path)
    if not r.has("analysis"):
        sys.exit(f"{path}: no [analysis] columns (analysis = roa): draw it with plot_sweep.py")
    kind = roaplot.text(np.asarray(r.get("analysis")).flat[0])
    if len(r.order) == 1 or r.mode == "zip":
        xname, gname = r.order[0], None
        others = r.order[1:]  # zip: the other axes, shown on a top axis at the same points
    elif len(r.order) == 2:
        gname, xname = r.order
        others = []
    else:
        sys.exit(f"{path}: plot_analysis.py draws one-axis sweeps, zip sweeps and two-axis grids; this one is "
                 f"a {r.mode} over {len(r.order)} axes ({', '.join(r.order)}): draw a selection of it")
    x, xunit = r.axis_display(xname)
    if isinstance(x, list):
        sys.exit(f"{path}: the axis {xname} is text; plot_analysis.py needs a numeric x axis"
                 + (f" (the grid's first axis {gname} gives the lines)" if gname else ""))
    x = np.asarray(x, float)
    status = r.get("status")
    legend = r.legend("status")
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 8.6), sharex=True, gridspec_kw={"height_ratios": [1, 1]})
    book, line_book = roaplot.LegendBook(), roaplot.LegendBook()
    media = []
    if gname is None:
        medium = r.text_param("medium")
        medium = medium if isinstance(medium, str) else None
        media = [medium] if medium else []
        colour = roaplot.medium_colours(media)[medium] if medium else roaplot.DEFAULT_COLOUR
        s = r.series()
        y = draw_summary(top, kind, s, x, colour, "", book, r)
        flagged(top, x, y, status, legend, colour, book)
        roaplot.draw_roa(bottom, x, s, colour, roaplot.pretty(medium or r.model), line_book)
    else:
        values, gunit = r.axis_display(gname)
        labels = [g if isinstance(g, str) else f"{g:g}" for g in values]
        if gname == "medium":
            media = list(r.axes[gname])
            colours = roaplot.medium_colours(media)
        else:
            palette = list(roaplot.MEDIUM_COLOURS.values()) + roaplot.SPARE_COLOURS
            colours = {lab: palette[i % len(palette)] for i, lab in enumerate(labels)}
        for i, lab in enumerate(labels):
            s = r.series((i, slice(None)))
            name = roaplot.pretty(gname) + " = " + roaplot.pretty(lab) + (f" {gunit}" if gunit else "")
            y = draw_summary(top, kind, s, x, colours[lab], name + ": ", book, r)
            flagged(top, x, y, np.asarray(status)[i], legend, colours[lab], book)
            roaplot.draw_roa(bottom, x, s, colours[lab], name, line_book)
    top.grid(True, alpha=0.3)
    top.legend(*zip(*book.entries()), fontsize=7.5, loc="best")
    bottom.set_xlabel(f"{roaplot.pretty(xname)} [{xunit}]" if xunit else roaplot.pretty(xname))
    for k, other in enumerate(others):  # a zipped axis: its values at the same points, named
        ov, ou = r.axis_display(other)
        sec = top.twiny() if k == 0 else None
        if sec is None:
            break  # more than two zipped axes: the title names them
        sec.set_xlim(top.get_xlim())
        sec.set_xticks(list(x))
        sec.set_xticklabels([v if isinstance(v, str) else f"{v:g}" for v in ov], fontsize=7, rotation=45)
        sec.set_xlabel(f"{roaplot.pretty(other)} [{ou}] (zipped with {roaplot.pretty(xname)})" if ou else
                       f"{roaplot.pretty(other)} (zipped with {roaplot.pretty(xname)})", fontsize=8)
    roaplot.set_labels(bottom, r)
    extra = [f"zipped with {', '.join(roaplot.pretty(o) for o in others)}"] if others else []
    title = roaplot.title_of(r, roaplot.pretty(xname), extra).replace("ROA' vs", f"{kind.replace('_', ' ')} and ROA' vs", 1)
    return roaplot.finish(fig, bottom, out, title, line_book, r.notes(media), path, other_labels=book.labels(),
                          title_ax=top)


if __name__ == "__main__":
    if any(a in ("-h", "--help") for a in sys.argv[1:]):
        print(__doc__)
        sys.exit(0)
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
