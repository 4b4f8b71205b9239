"""Seed 000 Fig. 5: ROA' against the slew rate S, one colour per medium, dashed line at
the paper's S = 81.62 mm/s.   Usage: /usr/bin/python3 plot_fig5.py results/fig5.h5 results/fig5.png"""
import sys

import matplotlib.pyplot as plt

import roaplot

S_PAPER = 0.08162  # m/s: the slew rate of seed 000 section IV, where the paper quotes ROA'


def main(src, out):
    r = roaplot.Results(src)
    if sorted(r.order) != ["medium", "slew_rate"] or r.mode != "grid":
        sys.exit(f"{src}: expected a grid over the axes medium, slew_rate; found {r.order} ({r.mode})")
    media = r.axes["medium"]
    S, unit = r.axis_display("slew_rate")
    per_si = float(r.axis_attrs["slew_rate"].get("config_per_si", 1.0))
    colours = roaplot.medium_colours(media)
    book = roaplot.LegendBook()
    fig, ax = plt.subplots(figsize=(8, 6))
    k = r.order.index("medium")
    for i, m in enumerate(media):
        index = (i, slice(None)) if k == 0 else (slice(None), i)
        roaplot.draw_roa(ax, S, r.series(index), colours[m], roaplot.pretty(m), book)
    h = ax.axvline(S_PAPER * per_si, color="k", ls="-.", lw=1)
    book.add_mark(("line", "S"), h, f"S = {S_PAPER * per_si:g} {unit} (paper §IV)")
    ax.set_xlabel(f"slew rate S [{unit}]")
    roaplot.set_labels(ax, r)
    title = roaplot.title_of(r, "slew rate S", [r.fixed("radius"), r.fixed("magnet_scale")])
    return roaplot.finish(fig, ax, out, title, book, r.notes(media), src)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
