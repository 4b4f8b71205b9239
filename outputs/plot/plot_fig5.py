"""Seed 000 Fig. 5: ROA' against the slew rate S, one colour per medium, dashed line at
S = 81.62 mm/s.   Usage: /usr/bin/python3 plot_fig5.py results/fig5.h5 results/fig5.png"""
import sys

import matplotlib.pyplot as plt
import numpy as np

import roaplot


def main(src, out):
    r = roaplot.load(src)
    if r["order"] != ["medium", "slew_rate"]:
        sys.exit(f"{src}: expected axes medium, slew_rate; found {r['order']}")
    media, S = r["axes"]["medium"], 1e3 * np.asarray(r["axes"]["slew_rate"])
    res = r["results"]
    fig, ax = plt.subplots(figsize=(7, 4.8))
    for i, m in enumerate(media):
        roaplot.draw_roa(ax, S, res["x_L"][i], res["x_H"][i], res["status"][i],
                         roaplot.MEDIUM_COLOURS.get(m, None), m.replace("_", " "))
    ax.axvline(81.62, color="k", ls="--", lw=1, label="S = 81.62 mm/s")
    ax.set_xlabel("slew rate S [mm/s]")
    ax.legend(fontsize=8, loc="upper left")
    roaplot.finish(fig, ax, out, "ROA' vs slew rate (r = 0.5 mm, k = 1, beta optimised)")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
