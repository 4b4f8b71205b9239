"""Deviation plot of a nightly regression run: for every config, |candidate - baseline|
divided by the allowed deviation of each quantity, per point, from the JSON reports of
`roasweep regress --json` (scripts/nightly.sh). Values above 1 (the dashed line) are out of
tolerance; a deviation where the tolerance is exact (allowed 0) is drawn at the top edge.

Usage: /usr/bin/python3 outputs/plot/plot_regress.py OUT.png REPORT.json...
Needs matplotlib (Debian's /usr/bin/python3); reads only the JSON files.
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

TOP = 1e3  # where "out of an exact tolerance" is drawn
FLOOR = 1e-6  # where exact agreement is drawn (log axis)
# Drawn: every numeric, compared quantity of /results except the per-outcome counts (their
# total is `simulations`) and the paper's quotes, whatever the file holds (the tuning, beta
# or rho; newer quantities such as x_L_certified, x_H_spread, x_H_decided_by), and any
# quantity of any group that is out of tolerance.
NOT_SHOWN_PREFIXES = ("count_", "paper_")
MARKERS = ["o", "s", "^", "v", "D", "P"]


def shown(q):
    if q["ignored"] or q["text"]:
        return False
    if q.get("out_of_tolerance"):
        return True
    group, _, name = q["quantity"].partition("/")
    return group == "results" and not name.startswith(NOT_SHOWN_PREFIXES)


def ratios(q):
    out = []
    for d, a in zip(q["diff"], q["allowed"]):
        if d is None:  # NaN against a number, or texts differ
            out.append(TOP)
        elif d == 0:
            out.append(FLOOR)
        elif a is None or a == 0:
            out.append(TOP)
        else:
            out.append(max(FLOOR, min(TOP, abs(d) / a)))
    return out


def main(argv):
    if len(argv) < 3:
        sys.exit(__doc__)
    out, reports = argv[1], argv[2:]
    fig, axes = plt.subplots(len(reports), 1, figsize=(10, 1.9 * len(reports) + 1.2), squeeze=False)
    styles = {}  # quantity -> style index, the same in every panel
    for ax, path in zip(axes[:, 0], reports):
        with open(path) as f:
            r = json.load(f)
        name = os.path.basename(path).replace(".regress.json", "")
        if not r["comparable"]:
            ax.text(0.5, 0.5, "not comparable: " + "; ".join(r["incomparable"]), ha="center",
                    va="center", transform=ax.transAxes, color="tab:red")
            ax.set_title(name, loc="left", fontsize=9)
            ax.set_yticks([])
            continue
        for q in r["quantities"]:
            if not shown(q):
                continue
            y = ratios(q)
            k = styles.setdefault(q["quantity"], len(styles))
            colour = plt.get_cmap("tab10")(k % 10)
            ax.plot(range(len(y)), y, marker=MARKERS[(k // 10 + k) % len(MARKERS)], ms=3, lw=0.8, color=colour,
                    label=q["quantity"].split("/", 1)[1])
        ax.axhline(1.0, ls="--", color="k", lw=0.8)
        ax.set_yscale("log")
        ax.set_ylim(FLOOR / 2, TOP * 2)
        status = "DRIFT" if r["drift"] else "ok"
        n = len(r["deviations"])
        ax.set_title(f"{name}: {status}, {n} value{'' if n == 1 else 's'} out of tolerance", loc="left",
                     fontsize=9, color="tab:red" if r["drift"] else "k")
        ax.set_ylabel("|diff| / allowed", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.xaxis.get_major_locator().set_params(integer=True)
    axes[-1, 0].set_xlabel("point (flat index)")
    handles, labels = [], []
    for ax in axes[:, 0]:
        for h, l in zip(*ax.get_legend_handles_labels()):
            if l not in labels:
                handles.append(h)
                labels.append(l)
    if handles:
        ncol = min(len(labels), 7)
        fig.legend(handles, labels, loc="lower center", fontsize=7, ncol=ncol, frameon=False)
    rows = -(-len(labels) // 7) if labels else 0
    fig.suptitle("roasweep nightly regression: deviation from the baseline / tolerance "
                 f"(exact agreement at {FLOOR:g})", fontsize=9, x=0.01, ha="left")
    fig.tight_layout(rect=(0, (0.08 + 0.17 * rows) / fig.get_figheight(), 1, 0.95))
    fig.savefig(out, dpi=110)


if __name__ == "__main__":
    main(sys.argv)
