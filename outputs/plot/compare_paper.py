"""Prints the paper's quoted ROA' values beside the matching points of results files
(every point whose /results/paper_x_L or paper_x_H is not NaN), in the display unit of
/results/x_L (attributes display_unit, display_per_si).
Usage: /usr/bin/python3 compare_paper.py results/fig5.h5 [more.h5 ...]"""
import os
import sys

import numpy as np

import roaplot


def point_text(r, idx):
    desc = []
    for k, name in enumerate(r.order):
        i = idx[0] if r.mode == "zip" else idx[k]
        v, unit = r.axis_display(name)
        v = v[i]
        desc.append(f"{name}={v}" if isinstance(v, str) else f"{name}={v:.6g}{' ' + unit if unit else ''}")
    return ", ".join(desc)


def main(paths):
    rows = []
    unit = None
    for path in paths:
        r = roaplot.Results(path)
        if not (r.has("paper_x_L") or r.has("paper_x_H")):
            continue
        f, unit = r.display("x_L")
        nan = np.full(r.shape, np.nan)
        pxL = np.asarray(r.get("paper_x_L") if r.has("paper_x_L") else nan, float)
        pxH = np.asarray(r.get("paper_x_H") if r.has("paper_x_H") else nan, float)
        xL, xH = np.asarray(r.get("x_L"), float), np.asarray(r.get("x_H"), float)
        status = r.get("status")
        names = r.legend("status")
        for idx in zip(*np.nonzero(np.isfinite(pxL) | np.isfinite(pxH))):
            ours = f"[-{f * xL[idx]:.2f}, {f * xH[idx]:.2f}]"
            paper = f"[-{f * pxL[idx]:.1f}, {f * pxH[idx]:.1f}]"
            flags = ""
            if status is not None and int(status[idx]):
                s = int(status[idx])
                flags = " " + ",".join(names.get(b, str(b)) for b in sorted(names) if s & b)
            rows.append((os.path.basename(path), point_text(r, idx), ours, paper + flags))
    if not rows:
        print("(no point of these files has a quoted paper value)")
        return
    head = ("file", "point", f"ours ROA' [{unit}]", f"paper ROA' [{unit}]")
    w = [max(len(str(x[i])) for x in rows + [head]) for i in range(3)]
    for row in [head] + rows:
        print(f"{row[0]:<{w[0]}}  {row[1]:<{w[1]}}  {row[2]:<{w[2]}}  {row[3]}")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
