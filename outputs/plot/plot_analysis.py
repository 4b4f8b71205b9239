"""The [analysis] summary of a one-axis roasweep sweep (issue 10; docs/regions.md) against
its axis, above ROA' = [-x_L, x_H] of the same points: the basin-stability fraction with its
Wilson 95 % interval (analysis = basin_fraction), the ray slice's area (slice) or the grid's
estimated, inner and outer areas (grid), or the smallest lost displacement beside the
shorter side of ROA' in the same reference magnitude (min_displacement). Points that carry
a status flag are ringed, with the flags in the legend.

Usage: /usr/bin/python3 outputs/plot/plot_analysis.py RESULTS.h5 OUT.png
Needs Debian's h5py and matplotlib: run with /usr/bin/python3.
"""
import sys

import matplotlib.pyplot as plt
import numpy as np

import roaplot


def flagged(ax, x, y, status, legend, book):
    bad = np.asarray(status) != 0
    if not bad.any():
        return
    names = sorted({n for s in np.asarray(status)[bad] for b, n in legend.items() if int(s) & b})
    h = ax.scatter(np.asarray(x)[bad], np.asarray(y)[bad], s=80, facecolors="none", edgecolors="k", zorder=5)
    book.add_mark("flag", h, "flagged point: " + ", ".join(names))


def main(path, out):
    r = roaplot.Results(path)
    if len(r.order) != 1 and r.mode != "zip":
        sys.exit(f"{path}: plot_analysis.py draws one-axis sweeps; this one has axes {r.order}")
    if not r.has("analysis"):
        sys.exit(f"{path}: no [analysis] columns (analysis = roa): draw it with plot_sweep.py")
    kind = roaplot.text(r.get("analysis").flat[0])
    xname = r.order[-1]
    x, xunit = r.axis_display(xname)
    if isinstance(x, list):
        sys.exit(f"{path}: the axis {xname} is text; plot_analysis.py needs a numeric x axis")
    status = r.get("status")
    legend = r.legend("status")
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 8), sharex=True, gridspec_kw={"height_ratios": [1, 1]})
    book = roaplot.LegendBook()
    colour = roaplot.DEFAULT_COLOUR
    medium = r.text_param("medium")
    if isinstance(medium, str):
        colour = roaplot.medium_colours([medium])[medium]
    if kind == "basin_fraction":
        y, lo, hi = r.get("basin_fraction"), r.get("basin_ci_low"), r.get("basin_ci_high")
        n = int(np.nanmax(r.get("basin_samples")))
        h, = top.plot(x, y, "o-", color=colour)
        book.add_series(h, f"basin-stability fraction ({n} samples per point)")
        band = top.fill_between(x, lo, hi, color=colour, alpha=0.25, lw=0)
        book.add_series(band, "Wilson 95 % interval")
        top.set_ylabel("converging fraction of the box")
        top.set_ylim(-0.02, 1.02)
    elif kind == "slice":
        f, unit = r.display("slice_area")
        y = r.get("slice_area") * f
        h, = top.plot(x, y, "o-", color=colour)
        plane = roaplot.text(r.get("plane").flat[0])
        book.add_series(h, f"area of the ({plane}) ray slice")
        top.set_ylabel(f"slice area [{unit}]")
    elif kind == "grid":
        f, unit = r.display("grid_area")
        h, = top.plot(x, r.get("grid_area") * f, "o-", color=colour)
        book.add_series(h, "grid area (estimate)")
        band = top.fill_between(x, r.get("grid_area_inner") * f, r.get("grid_area_outer") * f, color=colour,
                                alpha=0.25, lw=0)
        book.add_series(band, "inner .. outer (boundary cells)")
        y = r.get("grid_area") * f
        top.set_ylabel(f"grid area [{unit}]")
    elif kind == "min_displacement":
        y = r.get("min_displacement")
        h, = top.plot(x, y, "o-", color=colour)
        book.add_series(h, "smallest lost displacement (any direction of the state)")
        fp, _ = r.display("P")
        # The line's shorter side in the same reference magnitude (1 mm for x by default).
        hp, = top.plot(x, r.get("P") * fp, "s--", color="0.4", mfc="none")
        book.add_series(hp, "P = min(x_L, x_H) along the line [mm]")
        top.set_ylabel("radius [reference magnitudes]")
    else:
        sys.exit(f"{path}: unknown analysis '{kind}'")
    flagged(top, x, y, status, legend, book)
    top.grid(True, alpha=0.3)
    top.legend(*zip(*book.entries()), fontsize=8, loc="best")
    line_book = roaplot.LegendBook()
    roaplot.draw_roa(bottom, x, r.series(), colour, roaplot.pretty(medium if isinstance(medium, str) else r.model),
                     line_book)
    bottom.set_xlabel(f"{roaplot.pretty(xname)} [{xunit}]" if xunit else roaplot.pretty(xname))
    roaplot.set_labels(bottom, r)
    title = f"{kind.replace('_', ' ')} and ROA' vs {roaplot.pretty(xname)} ({r.model}"
    title += f", {roaplot.pretty(medium)}" if isinstance(medium, str) else ""
    t = r.tuning_text()
    title += f", {t})" if t else ")"
    return roaplot.finish(fig, bottom, out, title, line_book, r.notes([medium] if isinstance(medium, str) else []),
                          path, other_labels=book.labels())


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
