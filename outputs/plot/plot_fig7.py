"""Seed 000 Fig. 7: ROA' against a'(0) (magnet scale k swept; soybean oil in the shipped
config), with k on the top axis.   Usage: /usr/bin/python3 plot_fig7.py results/fig7.h5 results/fig7.png"""
import sys

import matplotlib.pyplot as plt
import numpy as np

import roaplot


def main(src, out):
    r = roaplot.Results(src)
    if r.order != ["magnet_scale"]:
        sys.exit(f"{src}: expected the single axis magnet_scale; found {r.order}")
    k, _ = r.axis_display("magnet_scale")
    fa, ua = r.display("a1")
    a1 = fa * np.asarray(r.get("a1"), float)
    order = np.argsort(a1)
    medium = r.text_param("medium") or "vacuum"
    book = roaplot.LegendBook()
    fig, ax = plt.subplots(figsize=(8, 6))
    roaplot.draw_roa(ax, a1[order], r.series(order), roaplot.medium_colours([medium])[medium],
                     roaplot.pretty(medium), book)
    ax.set_xlabel(f"a'(0) [{ua}]")
    roaplot.set_labels(ax, r)
    top = ax.twiny()
    top.set_xlim(ax.get_xlim())
    ticks = [kk for kk in (0.2, 0.5, 1.0, 2.0, 4.0) if k.min() - 1e-9 <= kk <= k.max() + 1e-9]
    by_k = np.argsort(k)  # a'(0) falls with k: interpolate over increasing k
    top.set_xticks([float(np.interp(t, k[by_k], a1[by_k])) for t in ticks])
    top.set_xticklabels([f"k={t:g}" for t in ticks], fontsize=8)
    title = roaplot.title_of(r, "a'(0)", [roaplot.pretty(medium), r.fixed("slew_rate")])
    return roaplot.finish(fig, ax, out, title, book, r.notes([medium]), src)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
