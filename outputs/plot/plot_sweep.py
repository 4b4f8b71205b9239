"""ROA' = [-x_L, x_H] against the axis of any one-axis roasweep sweep (any model), or
against the second axis of a two-axis grid with one line per value of the first.

Usage: /usr/bin/python3 outputs/plot/plot_sweep.py RESULTS.h5 OUT.png
Numeric axes are drawn in the unit of their config key (attribute config_unit), on a log
scale when the axis is log-spaced (attribute spacing).
"""
import sys

import matplotlib.pyplot as plt
from matplotlib.ticker import FuncFormatter

import roaplot


def axis_label(r, name):
    _, unit = r.axis_display(name)
    return f"{roaplot.pretty(name)} [{unit}]" if unit else roaplot.pretty(name)


def main(path, out):
    r = roaplot.Results(path)
    if len(r.order) == 1 or r.mode == "zip":
        xname, groups = r.order[-1], None
    elif len(r.order) == 2:
        gname, xname = r.order
        groups = r.axes[gname]
    else:
        sys.exit(f"{path}: plot_sweep.py draws one-axis sweeps or two-axis grids; this one has axes {r.order}")
    x, _ = r.axis_display(xname)
    if isinstance(x, list):
        sys.exit(f"{path}: the axis {xname} is text; plot_sweep.py needs a numeric x axis")
    book = roaplot.LegendBook()
    fig, ax = plt.subplots(figsize=(8, 6))
    media = []
    if groups is None:
        medium = r.text_param("medium")
        medium = medium if isinstance(medium, str) else None
        media = [medium] if medium else []
        colour = roaplot.medium_colours(media)[medium] if medium else roaplot.DEFAULT_COLOUR
        roaplot.draw_roa(ax, x, r.series(), colour, roaplot.pretty(medium or r.model), book)
    else:
        labels = [g if isinstance(g, str) else f"{g:g}" for g in r.axis_display(gname)[0]]
        if gname == "medium":
            media = list(groups)
            colours = roaplot.medium_colours(media)
        else:
            palette = list(roaplot.MEDIUM_COLOURS.values()) + roaplot.SPARE_COLOURS
            colours = {lab: palette[i % len(palette)] for i, lab in enumerate(labels)}
        unit = r.axis_display(gname)[1]
        for i, lab in enumerate(labels):
            name = roaplot.pretty(lab) + (f" {unit}" if unit else "")
            roaplot.draw_roa(ax, x, r.series((i, slice(None))), colours[lab], name, book)
    if roaplot.text(r.axis_attrs[xname].get("spacing", "")) == "log":
        ax.set_xscale("log")
        plain = FuncFormatter(lambda v, _: f"{v:g}")
        ax.xaxis.set_major_formatter(plain)
        ax.xaxis.set_minor_formatter(plain)
        ax.tick_params(axis="x", which="both", labelsize=8)
    ax.set_xlabel(axis_label(r, xname))
    roaplot.set_labels(ax, r)
    title = roaplot.title_of(r, roaplot.pretty(xname), [r.model])
    return roaplot.finish(fig, ax, out, title, book, r.notes(media), path)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
