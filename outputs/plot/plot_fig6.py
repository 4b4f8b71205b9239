"""Seed 000 Fig. 6: ROA' against the ball radius r (olive oil in the shipped config).
Usage: /usr/bin/python3 plot_fig6.py results/fig6.h5 results/fig6.png"""
import sys

import matplotlib.pyplot as plt

import roaplot


def main(src, out):
    r = roaplot.Results(src)
    if r.order != ["radius"]:
        sys.exit(f"{src}: expected the single axis radius; found {r.order}")
    rad, unit = r.axis_display("radius")
    medium = r.text_param("medium") or "vacuum"
    book = roaplot.LegendBook()
    fig, ax = plt.subplots(figsize=(8, 6))
    roaplot.draw_roa(ax, rad, r.series(), roaplot.medium_colours([medium])[medium], roaplot.pretty(medium), book)
    ax.set_xlabel(f"ball radius r [{unit}]")
    roaplot.set_labels(ax, r)
    title = roaplot.title_of(r, "ball radius r", [roaplot.pretty(medium), r.fixed("slew_rate"), r.fixed("magnet_scale")])
    return roaplot.finish(fig, ax, out, title, book, r.notes([medium]), src)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
