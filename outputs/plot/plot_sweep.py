"""ROA' = [-x_L, x_H] against the single axis of any one-axis roasweep sweep (any model).

Usage: /usr/bin/python3 outputs/plot/plot_sweep.py RESULTS.h5 OUT.png
The axis is drawn in the unit of its config key (e.g. set_point_mm -> mm).
"""
import sys

import matplotlib.pyplot as plt
import numpy as np

import roaplot


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    path, out = sys.argv[1], sys.argv[2]
    d = roaplot.load(path)
    if len(d["order"]) != 1:
        sys.exit(f"{path}: plot_sweep.py draws one-axis sweeps; this one has axes {d['order']}")
    name = d["order"][0]
    x = np.asarray(d["axes"][name], dtype=float)
    attrs = d["axis_attrs"][name]
    if "config_per_si" in attrs:  # the unit users write in configs
        x = x * float(attrs["config_per_si"])
        unit = roaplot.text(attrs.get("config_unit", ""))
    else:
        unit = roaplot.text(attrs.get("units", ""))
    r = d["results"]
    model = roaplot.text(d["attrs"].get("model", "?"))
    fig, ax = plt.subplots(figsize=(7, 4.5))
    roaplot.draw_roa(ax, x, r["x_L"], r["x_H"], r["status"], "tab:blue", model)
    ax.set_xlabel(f"{name} [{unit}]" if unit else name)
    ax.legend(fontsize=8)
    roaplot.finish(fig, ax, out, f"ROA' vs {name} ({model})")


if __name__ == "__main__":
    main()
