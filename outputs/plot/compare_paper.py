"""Prints the paper's quoted ROA' values beside the matching points of results files
(every point whose /results/paper_x_L is not NaN).
Usage: /usr/bin/python3 compare_paper.py results/fig5.h5 [more.h5 ...]"""
import sys

import numpy as np

import roaplot


def main(paths):
    print("%-10s %-44s %-20s %-18s" % ("file", "point", "ours ROA' [mm]", "paper ROA' [mm]"))
    rows = 0
    for path in paths:
        r = roaplot.load(path)
        res = r["results"]
        pxL = np.asarray(res["paper_x_L"])
        for idx in zip(*np.nonzero(np.isfinite(pxL))):
            desc = []
            for k, name in enumerate(r["order"]):
                v = r["axes"][name][idx[k] if roaplot.text(r["attrs"]["mode"]) != "zip" else idx[0]]
                a = r["axis_attrs"][name]
                key = roaplot.text(a.get("config_key", name))
                if isinstance(v, str):
                    desc.append(f"{key}={v}")
                else:
                    desc.append(f"{key}={v * float(a.get('config_per_si', 1.0)):.6g}")
            ours = f"[-{1e3 * res['x_L'][idx]:.2f}, {1e3 * res['x_H'][idx]:.2f}]"
            paper = f"[-{1e3 * res['paper_x_L'][idx]:.1f}, {1e3 * res['paper_x_H'][idx]:.1f}]"
            name = path.rsplit("/", 1)[-1]
            print(f"{name:<10} {', '.join(desc):<44} {ours:<20} {paper:<18}")
            rows += 1
    if rows == 0:
        print("(no point of these files has a quoted paper value)")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
