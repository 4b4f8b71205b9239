#!/usr/bin/env python3
"""Certified share of ROA' per side: min / median / max per system (docs/certificates.md).

Runs build/release/bench/roasweep_certified_share on the point sets of Figs. 5-7 and the
shipped em/ce152 sweeps (or reads its saved tables) and prints, per system, the share of
ROA' covered by the invariant ellipsoid alone and by the ellipsoid extended by validated
integration, for each side (L = x_L, H = x_H); then the ellipsoid without and with the
saturated loop's candidates ([roa] certify_saturated) and that option's cost; with --satext
also the saturated loop's certificate extended by validated integration (certify_saturated
with certify_extend), beside the better of the two alone per side, and its cost; with
--corner also that certificate extended with the affine set model ([roa] certify_corner)
beside it, as first built and branch by branch with halving (the option's method), and their
costs; with --emseg (the em and ce152 sets) the cover's certificate alone, extended by balls and by
segments of starts, and the default one extended by segments, with their costs (the cover's
included in the cover's extension); with --emsplit (the em sets) the cover alone and extended by
segments, each timed.

  scripts/certified_shares.py [--bench PATH] [--steps N] [--sets fig5,fig6,...] [--satext|--corner|--emseg|--emsplit] [TABLE ...]

With TABLE files (saved outputs of the benchmark) nothing is run.
"""
import argparse
import os
import re
import statistics
import subprocess
import sys

SETS = ["fig5", "fig6", "fig7", "em", "ce152"]


def system_of(label):
    if label.startswith("fig5 corn_syrup"):
        return "pm corn_syrup (Fig. 5)"
    if label.startswith("fig5"):
        return "pm Fig. 5 (other media)"
    if label.startswith("fig6"):
        return "pm Fig. 6"
    if label.startswith("fig7"):
        return "pm Fig. 7"
    if label.startswith("ce152"):
        return "ce152 " + label.split()[1]
    return label.split()[0]


INTERVAL = re.compile(r"\[[−-]?([\d.]+), ([\d.]+)\]")
SHARES = re.compile(r"\] ([\d.]+) / ([\d.]+)")


def parse(lines, emseg=False):
    """Rows (label, (ellipsoid L, H), (extended L, H), [point, ellipsoid, extension, saturated
    seconds], (saturated L, H), (saturated and extended L, H, seconds) or None): shares computed
    from the printed mm values (three decimals)."""
    rows = []
    for line in lines:
        if not line.startswith("| ") or line.startswith("| point") or line.startswith("| ---"):
            continue
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        label = cells[0]
        roa = INTERVAL.search(cells[2]) if len(cells) > 4 else None
        if roa is None:
            rows.append((label, None, None, None, None, None, None, None))
            continue
        xl, xh = float(roa.group(1)), float(roa.group(2))

        def shares(cell):
            m = INTERVAL.search(cell)
            if not m or not (xl > 0 and xh > 0):
                return (0.0, 0.0)
            return (float(m.group(1)) / xl, float(m.group(2)) / xh)

        def seconds(cell):
            try:
                return float(cell.split()[0])
            except (ValueError, IndexError):
                return 0.0

        times = [seconds(c) for c in cells[5:8]] if len(cells) >= 8 else [0.0, 0.0, 0.0]
        # with the saturated loop's candidates (certify_saturated): its interval and time
        sat = shares(cells[8]) if len(cells) >= 10 else None
        times.append(seconds(cells[9]) if len(cells) >= 10 else 0.0)
        satext = corner = sharp = segs = None
        if emseg:  # bench mode emseg: cover, cover + balls, cover + segments, default + segments
            if len(cells) >= 18:
                segs = [shares(cells[k]) + (seconds(cells[k + 1]),) for k in (10, 12, 14, 16)]
        else:
            # the saturated certificate extended (bench mode satext)
            satext = shares(cells[10]) + (seconds(cells[11]),) if len(cells) >= 12 else None
            # the same with the affine set model (bench mode corner)
            corner = shares(cells[12]) + (seconds(cells[13]),) if len(cells) >= 14 else None
            # the corner model branch by branch, with halving (the bench's last two columns)
            sharp = shares(cells[14]) + (seconds(cells[15]),) if len(cells) >= 16 else None
        rows.append((label, shares(cells[3]), shares(cells[4]), times, sat, satext, corner, sharp, segs))
    return rows


def summary(values):
    if not values:
        return "n/a"
    return "%.3f / %.3f / %.3f" % (min(values), statistics.median(values), max(values))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bench", default="build/release/bench/roasweep_certified_share")
    ap.add_argument("--steps", default="400000")
    ap.add_argument("--sets", default=",".join(SETS))
    ap.add_argument("--satext", action="store_true",
                    help="also run the saturated certificate extended by validated integration")
    ap.add_argument("--corner", action="store_true",
                    help="also run that certificate extended with the affine set model (implies --satext)")
    ap.add_argument("--emseg", action="store_true",
                    help="the em and ce152 loops' cover and its extensions by balls and by segments (bench mode emseg)")
    ap.add_argument("--emsplit", action="store_true",
                    help="the em cover alone and extended by segments, timed (bench mode emsplit; em sets only)")
    ap.add_argument("tables", nargs="*")
    a = ap.parse_args()
    lines = []
    if a.tables:
        for t in a.tables:
            with open(t, encoding="utf-8") as f:
                lines += f.read().splitlines()
    else:
        if not os.access(a.bench, os.X_OK):
            sys.exit("certified_shares.py: %s: not an executable (build the target roasweep_certified_share)" % a.bench)
        for s in a.sets.split(","):
            mode = ["emsplit"] if a.emsplit else ["emseg"] if a.emseg else (["corner"] if a.corner else (["satext"] if a.satext else []))
            out = subprocess.run([a.bench, s, a.steps] + mode, check=True, capture_output=True, text=True).stdout
            sys.stdout.write(out)
            lines += out.splitlines()
    groups = {}
    for row in parse_emsplit(lines) if a.emsplit else parse(lines, a.emseg):
        groups.setdefault(system_of(row[0]), []).append(row)
    side_table(groups, lambda r: r[1] is not None,
               ["ellipsoid L (min / median / max)", "ellipsoid H", "extended L", "extended H",
                "ellipsoid time / point time (median / max)", "extension time / point time (median / max)"],
               lambda r: (r[1][0], r[1][1], r[2][0], r[2][1]),
               [lambda ok: ratio_cost(ok, lambda r: r[3][1]), lambda ok: ratio_cost(ok, lambda r: r[3][2])])
    # The ellipsoid without and with the saturated loop's candidates ([roa] certify_saturated),
    # and the option's cost: its certificate's time, and the time it adds, per point time.
    side_table(groups, lambda r: r[1] is not None and r[4] is not None,
               ["ellipsoid L (min / median / max)", "ellipsoid H", "with saturated L", "with saturated H",
                "its time / point time (median / max)", "added time / point time (median / max)"],
               lambda r: (r[1][0], r[1][1], r[4][0], r[4][1]),
               [lambda ok: ratio_cost(ok, lambda r: r[3][3]), lambda ok: ratio_cost(ok, lambda r: r[3][3] - r[3][1])])
    satext_table(groups)
    corner_table(groups)
    emseg_table(groups)
    emsplit_table(groups)


def ratio_cost(rows, seconds, fmt="%.2f / %.2f"):
    """median / max of seconds(row) per the row's point time."""
    t = [seconds(r) / r[3][0] for r in rows if r[3][0] > 0]
    return fmt % (statistics.median(t), max(t)) if t else "n/a"


def side_table(groups, present, header, columns, costs, doc=None):
    """One table over the systems: the rows where present(row), per system min / median / max
    of each columns(row) share, then each cost(rows) text."""
    if not any(present(r) for rows in groups.values() for r in rows):
        return
    print()
    print("| system | points | " + " | ".join(header) + " |")
    print("|" + " --- |" * (len(header) + 2))
    for name, rows in groups.items():
        ok = [r for r in rows if present(r)]
        if not ok:
            continue
        cols = list(zip(*(columns(r) for r in ok)))
        print("| %s | %d | %s |" % (name, len(rows), " | ".join([summary(list(c)) for c in cols] +
                                                                 [cost(ok) for cost in costs])))


def satext_table(groups):
    """The saturated certificate extended (certify_saturated with certify_extend) beside the
    larger of the extended unsaturated one and the saturated one alone, per side; its time
    per point time."""
    side_table(groups, lambda r: r[1] is not None and r[4] is not None and r[5] is not None,
               ["larger of extended and saturated L (min / median / max)", "H", "saturated and extended L",
                "saturated and extended H", "its time / point time (median / max)"],
               lambda r: (max(r[2][0], r[4][0]), max(r[2][1], r[4][1]), r[5][0], r[5][1]),
               [lambda ok: ratio_cost(ok, lambda r: r[5][2])])


def corner_table(groups):
    """The saturated certificate extended with ball pieces beside the same with the affine set
    model (certify_corner), per side; the latter's time per point time. Then the corner model
    as first built beside the same branch by branch with halving (the default of
    certify_corner), with the times of both."""
    side_table(groups, lambda r: r[5] is not None and r[6] is not None,
               ["saturated and extended L (min / median / max)", "H", "with the corner model L",
                "with the corner model H", "its time / point time (median / max)"],
               lambda r: (r[5][0], r[5][1], r[6][0], r[6][1]), [lambda ok: ratio_cost(ok, lambda r: r[6][2])])
    side_table(groups, lambda r: r[6] is not None and r[7] is not None,
               ["corner model as first built L (min / median / max)", "H", "branch by branch, halved L", "H",
                "first built time / point time (median / max)", "branch by branch time / point time (median / max)"],
               lambda r: (r[6][0], r[6][1], r[7][0], r[7][1]),
               [lambda ok, k=k: ratio_cost(ok, lambda r: r[k][2], "%.1f / %.1f") for k in (6, 7)])


def emseg_table(groups):
    """The em and ce152 loops' cover alone (ce152 fl: no cover, the default certificate),
    extended by balls and by segments, and the default certificate extended by segments, per
    side; the cover with its segment extension and the default one's segment extension in time
    per point time."""
    side_table(groups, lambda r: r[8] is not None and len(r[8]) == 4,
               ["cover L (min / median / max)", "cover H", "cover + balls L", "cover + balls H",
                "cover + segments L", "cover + segments H", "default + segments L", "default + segments H",
                "cover + segments time / point time (median / max)", "default + segments time / point time"],
               lambda r: tuple(r[8][k][side] for k in range(4) for side in (0, 1)),
               [lambda ok: ratio_cost(ok, lambda r: r[8][0][2] + r[8][2][2], "%.0f / %.0f"),
                lambda ok: ratio_cost(ok, lambda r: r[8][3][2], "%.0f / %.0f")])


def parse_emsplit(lines):
    """Rows of bench mode emsplit (| point | ROA' | point time | cover | its time | cover
    extended by segments | its time |) as the other modes' rows: (label, None, None, [point
    seconds], None, None, None, None, [cover, cover + segments] each (share L, H, seconds)),
    the shares as the bench printed them."""
    rows = []
    for line in lines:
        if not line.startswith("| ") or line.startswith("| point") or line.startswith("| ---"):
            continue
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        roa = INTERVAL.search(cells[1]) if len(cells) >= 7 else None
        if roa is None:
            continue
        sec = lambda c: float(c.split()[0])
        segs = []
        for k in (3, 5):  # the shares as printed beside the interval (from unrounded bounds)
            m = SHARES.search(cells[k])
            segs.append((float(m.group(1)), float(m.group(2)), sec(cells[k + 1])) if m else (0.0, 0.0, sec(cells[k + 1])))
        rows.append((cells[0], None, None, [sec(cells[2])], None, None, None, None, segs))
    return rows


def emsplit_table(groups):
    """Bench mode emsplit: the em cover alone and extended by segments (certify_cover with
    certify_corner), per side, and the extension's time per point time."""
    side_table(groups, lambda r: r[1] is None and r[8] is not None and len(r[8]) == 2,
               ["cover L (min / median / max)", "cover H", "cover + segments L", "cover + segments H",
                "cover time / point time (median / max)", "segments time / point time (median / max)"],
               lambda r: (r[8][0][0], r[8][0][1], r[8][1][0], r[8][1][1]),
               [lambda ok: ratio_cost(ok, lambda r: r[8][0][2], "%.0f / %.0f"),
                lambda ok: ratio_cost(ok, lambda r: r[8][1][2], "%.0f / %.0f")])


if __name__ == "__main__":
    main()
