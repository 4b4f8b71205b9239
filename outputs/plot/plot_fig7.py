"""Seed 000 Fig. 7: ROA' against a'(0) (magnet scale k swept; soybean oil), with k on
the top axis.   Usage: /usr/bin/python3 plot_fig7.py results/fig7.h5 results/fig7.png"""
import sys

import matplotlib.pyplot as plt
import numpy as np

import roaplot


def main(src, out):
    r = roaplot.load(src)
    if r["order"] != ["magnet_scale"]:
        sys.exit(f"{src}: expected the single axis magnet_scale; found {r['order']}")
    k = np.asarray(r["axes"]["magnet_scale"])
    a1 = np.asarray(r["derived"]["a1"])
    res = r["results"]
    order = np.argsort(a1)
    fig, ax = plt.subplots(figsize=(7, 4.8))
    roaplot.draw_roa(ax, a1[order], res["x_L"][order], res["x_H"][order], res["status"][order],
                     roaplot.MEDIUM_COLOURS["soybean_oil"], "soybean oil")
    ax.set_xlabel("a'(0) [1/s^2]")
    top = ax.twiny()
    top.set_xlim(ax.get_xlim())
    ticks = [kk for kk in (0.2, 0.5, 1.0, 2.0, 4.0) if kk >= k.min() - 1e-9 and kk <= k.max() + 1e-9]
    top.set_xticks([float(np.interp(t, k, a1)) for t in ticks])
    top.set_xticklabels([f"k={t:g}" for t in ticks], fontsize=8)
    ax.legend(fontsize=8)
    roaplot.finish(fig, ax, out, "ROA' vs a'(0) (magnet scale k; soybean oil, S = 81.62 mm/s)")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
