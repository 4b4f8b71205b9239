"""Seed 000 Fig. 6: ROA' against the ball radius r (olive oil).
Usage: /usr/bin/python3 plot_fig6.py results/fig6.h5 results/fig6.png"""
import sys

import matplotlib.pyplot as plt
import numpy as np

import roaplot


def main(src, out):
    r = roaplot.load(src)
    if r["order"] != ["radius"]:
        sys.exit(f"{src}: expected the single axis radius; found {r['order']}")
    rad = 1e3 * np.asarray(r["axes"]["radius"])
    res = r["results"]
    medium = roaplot.text(r["attrs"].get("config", ""))
    medium = "olive_oil" if "olive_oil" in medium else "other"
    fig, ax = plt.subplots(figsize=(7, 4.8))
    roaplot.draw_roa(ax, rad, res["x_L"], res["x_H"], res["status"],
                     roaplot.MEDIUM_COLOURS.get(medium, "tab:green"), medium.replace("_", " "))
    ax.set_xlabel("ball radius r [mm]")
    ax.legend(fontsize=8)
    roaplot.finish(fig, ax, out, "ROA' vs ball radius (olive oil, S = 81.62 mm/s, beta optimised)")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
