"""Tests of the plot scripts (outputs/plot/) on small real results files; run by ctest
(tests/CMakeLists.txt, tests plots.*) with Debian's /usr/bin/python3 (h5py, matplotlib).

  check_plots.py setup ROASWEEP DIR   runs the small sweeps of this folder into DIR, a
                                      `regress --json` report, and two files with the
                                      optional quantities of newer results files added
  check_plots.py CHECK DIR            runs one plot script on them (CHECK: fig5, fig6, fig7,
                                      em1d, future, baselines, compare, regress,
                                      analysis, design)

Every plot check runs the script as a user would (a subprocess), requires exit status 0
and a PNG, and compares the legend the script wrote into the PNG's text chunk 'Legend'
with what the results file says it must show: every status flag a point carries, named by
flag (names from /results/status's legend attribute), no flag that no point carries, the paper's values where paper_x_L is finite,
em1d's escape-gap bound where x_H = escape_gap - x_e (escape_gap from /model, x_e from the
axis, within 2 tol). The expectations are computed here from the file with h5py, not with
the plotting helpers.
"""
import json
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
PLOT = os.path.join(HERE, "..", "..", "outputs", "plot")
CONFIGS = ["fig5_small", "fig6_small", "fig7_small", "em1d_small", "basin_small", "zip_small", "grid2_small",
           "design_small", "design_objective_small"]
PY = sys.executable
failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL:", what)


def s(v):
    return v.decode() if isinstance(v, bytes) else str(v)


# ---- setup ---------------------------------------------------------------------------------

def setup(roasweep, d):
    os.makedirs(d, exist_ok=True)
    for c in CONFIGS:
        out = os.path.join(d, c + ".h5")
        rc = subprocess.run([roasweep, "run", os.path.join(HERE, c + ".toml"), "-o", out, "--force", "--quiet",
                             "--threads", "1"]).returncode
        # 1: written, some points carry status bits (fig5_small's corn syrup, fig6_small's r = 0.05 mm).
        if rc not in (0, 1) or not os.path.exists(out):
            sys.exit(f"roasweep run {c}.toml: exit {rc}")
    p = subprocess.run([roasweep, "regress", os.path.join(d, "fig5_small.h5"), os.path.join(d, "fig5_small.h5"),
                        "--json"], capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"roasweep regress: exit {p.returncode}: {p.stderr}")
    with open(os.path.join(d, "fig5_small.regress.json"), "w") as f:
        f.write(p.stdout)
    # Region files of `roasweep slice`, one per kind: 32 rays in (x, v_x), a coarse grid, a
    # smallest lost displacement over 16 directions, a basin fraction of 40 samples (soybean oil).
    common = ["--medium", "soybean_oil", "--beta", "3.16e-6", "--force", "--threads", "2"]
    for name, extra in (("slice_small", ["--rays", "32"]),
                        ("grid_small", ["--grid", "--grid-coarse", "6", "--grid-levels", "1"]),
                        ("min_small", ["--analysis", "min_displacement", "--min-displacement-directions", "16"]),
                        ("basin_region_small", ["--analysis", "basin_fraction", "--basin-samples", "40"])):
        rc = subprocess.run([roasweep, "slice", *common, *extra, "-o", os.path.join(d, name + ".h5")],
                            capture_output=True).returncode
        if rc not in (0, 1):
            sys.exit(f"roasweep slice {' '.join(extra)}: exit {rc}")
    add_future(os.path.join(d, "fig6_small.h5"), os.path.join(d, "future6.h5"))
    add_future(os.path.join(d, "fig5_small.h5"), os.path.join(d, "future5.h5"))


def add_future(src, dst):
    """A copy of SRC with the optional quantities of newer files (decided-by enumerations,
    spreads, certified inner interval) and the axes attached as HDF5 dimension scales.
    The added values are made up from x_L, x_H (fractions of them): they exercise the
    drawing, they are not results."""
    shutil.copyfile(src, dst)
    with h5py.File(dst, "r+") as f:
        res = f["results"]
        xL, xH = res["x_L"][()], res["x_H"][()]
        legend = "0 converged, 1 captured, 2 escaped, 3 diverged, 4 undecided, 5 solver_failure"
        for side, v in (("x_L", xL), ("x_H", xH)):
            dec = np.full(v.shape, 2 if side == "x_H" else 1, dtype=np.int8)  # escaped / captured
            if side == "x_H":
                dec.flat[-1] = 4  # the last point's upper side: undecided
            for name in ("_decided_by", "_spread", "_certified"):
                if side + name in res:
                    del res[side + name]  # written by this build already: replace by made-up values
            ds = res.create_dataset(side + "_decided_by", data=dec)
            ds.attrs["units"] = ""
            ds.attrs["legend"] = legend
            ds = res.create_dataset(side + "_spread", data=0.05 * v)
            ds.attrs["units"] = "m"
            ds.attrs["display_unit"] = "mm"
            ds.attrs["display_per_si"] = 1e3
            ds = res.create_dataset(side + "_certified", data=0.4 * v)
            ds.attrs["units"] = "m"
        if int(f.attrs["format_version"]) >= 2:  # the writer attached the axes already
            return
        names = [a for a in s(f.attrs["axes"]).split(",") if a]
        for k, name in enumerate(names):
            f["axes"][name].make_scale(name)
        for group in ("results", "derived"):
            for q in f[group]:
                ds = f[group][q]
                if ds.ndim == len(names):
                    for k, name in enumerate(names):
                        ds.dims[k].attach_scale(f["axes"][name])


# ---- expectations from the file -------------------------------------------------------------

def expected(h5):
    """(labels that must appear, label prefixes that must not)."""
    must, must_not = [], []
    with h5py.File(h5, "r") as f:
        res = f["results"]
        status = res["status"][()].astype(np.int64)
        legend = {}
        a = res["status"].attrs
        for part in s(a["legend"] if "legend" in a else a["bits"]).split(","):  # bits: before the schema change
            code, name = part.split()[:2]
            legend[int(code)] = name
        for bit, name in legend.items():
            (must if np.any(status & bit) else must_not).append(f"{name}:")
        must_not.append("status ")  # flags are named, never numbered
        paper = np.isfinite(res["paper_x_L"][()]).any() or np.isfinite(res["paper_x_H"][()]).any()
        (must if paper else must_not).append("paper (seed 000 §IV)")
        model = s(f.attrs["model"])
        if model == "em1d":
            gap = float(f["model"].attrs["escape_gap"])
            x_e = f["axes/set_point"][()]
            at = np.abs(res["x_H"][()] - (gap - x_e)) <= 2 * float(f.attrs["roa_tol_m"])
            (must if at.any() else must_not).append("bounded by the assumed escape gap")
        else:
            must_not.append("bounded by")
        for side in ("x_L", "x_H"):
            if side + "_decided_by" in res:
                ds = res[side + "_decided_by"]
                names = {}
                for part in s(ds.attrs["legend"]).split(","):
                    code, name = part.split()[:2]
                    names[int(code)] = name
                present = {names.get(int(c), "?") for c in np.unique(ds[()])}
                for name in present - {"captured", "escaped", "diverged", "none"}:
                    must.append(f"side decided by {name.replace('_', ' ')} (not an instability)")
                must_not += ["side decided by escaped", "side decided by captured", "side decided by none"]
            if side + "_certified" in res:  # listed only where one is drawn (finite somewhere)
                drawn = np.isfinite(res[side + "_certified"][()]).any()
                (must if drawn else must_not).append("certified inner interval")
            if side + "_spread" in res and np.isfinite(res[side + "_spread"][()]).any():
                must.append("±spread")  # NaN everywhere when sensitivity is off: nothing to draw
    return must, must_not


def run_plot(script, h5, png, extra_must=()):
    if os.path.exists(png):
        os.remove(png)
    p = subprocess.run([PY, os.path.join(PLOT, script), h5, png], capture_output=True, text=True)
    check(p.returncode == 0, f"{script} {h5}: exit {p.returncode}: {p.stderr.strip()[-600:]}")
    meta = png_check(png)
    labels = meta.get("Legend", "").split("\n")
    must, must_not = expected(h5)
    for m in list(must) + list(extra_must):
        check(any(lab.startswith(m) for lab in labels), f"{script}: no legend entry '{m}' in {labels}")
    for m in must_not:
        check(not any(lab.startswith(m) for lab in labels), f"{script}: unexpected legend entry '{m}' in {labels}")
    return meta


def png_check(png):
    ok = os.path.exists(png) and os.path.getsize(png) > 10000
    check(ok, f"{png}: missing or under 10 kB")
    if not ok:
        return {}
    with open(png, "rb") as f:
        check(f.read(8) == b"\x89PNG\r\n\x1a\n", f"{png}: not a PNG")
    from PIL import Image  # matplotlib's dependency (python3-pil)
    im = Image.open(png)
    check(im.size[0] >= 400 and im.size[1] >= 200, f"{png}: {im.size} pixels")
    return dict(im.text)


# ---- checks ---------------------------------------------------------------------------------

def notes_check(meta, *words):
    for w in words:
        check(w in meta.get("Comment", ""), f"figure notes lack '{w}': {meta.get('Comment')!r}")


def draw_check(d):
    """In-process: the line of a series is broken (NaN) exactly at the flagged points, and
    each flagged point is drawn as a marker at its value."""
    sys.path.insert(0, PLOT)
    import roaplot
    import matplotlib.pyplot as plt
    h5 = os.path.join(d, "fig6_small.h5")
    with h5py.File(h5, "r") as f:
        status = f["results/status"][()]
        xH = 1e3 * f["results/x_H"][()]  # display unit mm (display_per_si = 1000)
        check(float(f["results/x_H"].attrs["display_per_si"]) == 1e3, "x_H display_per_si != 1e3")
        r_mm = 1e3 * f["axes/radius"][()]
    check((status != 0).any() and (status == 0).any(), f"fig6_small: want flagged and clean points, status {status}")
    r = roaplot.Results(h5)
    fig, ax = plt.subplots()
    book = roaplot.LegendBook()
    roaplot.draw_roa(ax, r_mm, r.series(), "#009E73", "olive oil", book)
    upper = ax.lines[0].get_ydata()
    check(np.array_equal(np.isnan(upper), status != 0), f"line not broken exactly at flagged points: {upper}")
    check(np.allclose(upper[status == 0], xH[status == 0]), "line values != x_H in mm")
    pts = [(x, y) for ln in ax.lines[2:] if ln.get_linestyle() == "None"
           for x, y in zip(ln.get_xdata(), ln.get_ydata())]
    for i in np.nonzero(status)[0]:
        check(any(abs(x - r_mm[i]) < 1e-12 and abs(y - xH[i]) < 1e-12 for x, y in pts),
              f"flagged point r = {r_mm[i]} mm not marked at x_H = {xH[i]} mm")
    plt.close(fig)


def region_checks(d):
    """plot_slice.py draws every kind of region file, names what it draws (limited rays only
    when the file has them), titles the model, medium, slew rate and tuning, and its --help
    exits 0."""
    p = subprocess.run([PY, os.path.join(PLOT, "plot_slice.py"), "--help"], capture_output=True, text=True)
    check(p.returncode == 0 and "Usage" in p.stdout, f"plot_slice.py --help: exit {p.returncode}")
    for name, want in (("slice_small", ["boundary of the ray slice", "ROA' ["]),
                       ("grid_small", ["grid: converged cells", "grid: boundary cells"]),
                       ("min_small", ["minimum "]),
                       ("basin_region_small", ["converging fraction ", "box: x ["])):
        h5 = os.path.join(d, name + ".h5")
        png = os.path.join(d, name + ".png")
        p = subprocess.run([PY, os.path.join(PLOT, "plot_slice.py"), h5, png], capture_output=True, text=True)
        check(p.returncode == 0, f"plot_slice.py {name}: exit {p.returncode}: {p.stderr}")
        meta = png_check(png)
        labels = meta.get("Legend", "").split("\n")
        for w in want:
            check(any(lab.startswith(w) for lab in labels), f"plot_slice.py {name}: no legend entry '{w}' in {labels}")
        title = meta.get("Title", "")
        for w in ("pm_levitation", "soybean oil", "S = 81.62 mm/s", "beta = 3.16e-06"):
            check(w in title, f"plot_slice.py {name}: title lacks '{w}': {title!r}")
        if name == "slice_small":
            with h5py.File(h5, "r") as f:
                limited = int(((f["slice/flags"][()] & 1) != 0).sum())
            has = any("limited ray" in lab and "converged up to ray_scan_max" in lab for lab in labels)
            check(has == (limited > 0), f"plot_slice.py: {limited} limited rays, legend {labels}")


def marker_check(d):
    """One marker per flag, distinct in shape and fill, none shared with the decided-by marks;
    the same flag gets the same marker in Fig. 5 and Fig. 6 (drawn in-process); markers of a
    side flag only on its side; the legend does not overlap the axis labels."""
    sys.path.insert(0, PLOT)
    import roaplot
    import matplotlib.pyplot as plt
    styles = list(roaplot.STATUS_STYLE.values())
    check(len(set(styles)) == len(styles), f"two flags share a marker: {styles}")
    check(len({m for m, _ in styles}) == len(styles), f"two flags share a shape: {styles}")
    check(not ({m for m, _ in styles} & set(roaplot.DECIDED_MARKERS)), "a flag marker is a decided-by marker")
    check(roaplot.STATUS_STYLE["extrapolated"][1] != roaplot.STATUS_STYLE["threshold_limited"][1],
          "pentagon and hexagon differ in fill")
    seen = {}
    for fig_name in ("fig5_small", "fig6_small"):
        r = roaplot.Results(os.path.join(d, fig_name + ".h5"))
        names = r.legend("status")
        fig, ax = plt.subplots()
        book = roaplot.LegendBook()
        x = np.arange(r.shape[-1], dtype=float)
        rows = [(i, slice(None)) for i in range(r.shape[0])] if len(r.shape) == 2 else [slice(None)]
        for idx in rows:
            roaplot.draw_roa(ax, x, r.series(idx), "#000000", "s", book)
        for (kind, *rest), (h, label) in book.marks.items():
            if kind == "status":
                name = names[rest[0]]
                got = (h.get_marker(), "filled" if h.get_markerfacecolor() not in ("none",) else "open")
                want = roaplot.STATUS_STYLE.get(name)
                if want:
                    check(got[0] == want[0], f"{fig_name}: {name} drawn as {got}, table says {want}")
                    check(seen.setdefault(name, got) == got, f"{name}: {seen[name]} in one figure, {got} in another")
        plt.close(fig)
    # scan_limit on its side only: a copy of fig6_small whose first point's upper side is
    # limited (decided by none) and carries the scan_limit bit.
    import shutil
    src, dst = os.path.join(d, "fig6_small.h5"), os.path.join(d, "side_check.h5")
    shutil.copyfile(src, dst)
    with h5py.File(dst, "r+") as f:
        res = f["results"]
        res["status"][0] = 4
        leg = "0 none, 1 converged, 2 captured, 3 escaped, 4 diverged, 5 undecided, 6 solver_failure"
        for side, code in (("x_L", 2), ("x_H", 0)):
            if side + "_decided_by" in res:
                del res[side + "_decided_by"]
            ds = res.create_dataset(side + "_decided_by", data=np.full(res["x_L"].shape, 2, np.int8))
            ds[0] = code
            ds.attrs["legend"] = leg
    r = roaplot.Results(dst)
    fig, ax = plt.subplots()
    book = roaplot.LegendBook()
    roaplot.draw_roa(ax, np.arange(r.shape[0], dtype=float), r.series(), "#000000", "s", book)
    ys = [y for ln in ax.lines if ln.get_marker() == "^" for y in ln.get_ydata()]
    check(len(ys) == 1 and ys[0] > 0, f"scan_limit drawn at {ys}: want one marker, on the x_H side")
    plt.close(fig)
    # The legend below the x label, not over it (Fig. 5 as plot_fig5.py draws it).
    import plot_fig5
    kept = []
    close = roaplot.plt.close
    roaplot.plt.close = kept.append
    try:
        plot_fig5.main(os.path.join(d, "fig5_small.h5"), os.path.join(d, "overlap_check.png"))
    finally:
        roaplot.plt.close = close
    fig = kept[0]
    rd = fig.canvas.get_renderer()
    leg = fig.legends[0].get_window_extent(rd)
    ax = fig.axes[0]
    for art in [ax.xaxis.label] + ax.get_xticklabels():
        bb = art.get_window_extent(rd)
        check(not leg.overlaps(bb) or not art.get_text(), f"the legend overlaps '{art.get_text()}'")
    check(leg.y0 >= 0, "the legend leaves the figure")
    plt.close(fig)


def main(argv):
    if len(argv) >= 4 and argv[1] == "setup":
        setup(argv[2], argv[3])
        return
    if len(argv) != 3:
        sys.exit(__doc__)
    what, d = argv[1], argv[2]
    h = lambda n: os.path.join(d, n + ".h5")  # noqa: E731
    png = os.path.join(d, what + ".png")
    if what == "fig5":
        meta = run_plot("plot_fig5.py", h("fig5_small"), png, ["vacuum", "corn syrup", "S = 81.62 mm/s"])
        notes_check(meta, "RECONSTRUCTED", "corn syrup viscosity 1.3806 Pa·s ASSUMED")
    elif what == "fig6":
        meta = run_plot("plot_fig6.py", h("fig6_small"), png, ["olive oil"])
        notes_check(meta, "RECONSTRUCTED")
        draw_check(d)
        marker_check(d)
    elif what == "fig7":
        run_plot("plot_fig7.py", h("fig7_small"), png, ["soybean oil"])
    elif what == "em1d":
        meta = run_plot("plot_sweep.py", h("em1d_small"), png)
        notes_check(meta, "ASSUMED")
    elif what == "future":
        run_plot("plot_fig6.py", h("future6"), os.path.join(d, "future6.png"))
        run_plot("plot_fig5.py", h("future5"), os.path.join(d, "future5.png"))
    elif what == "baselines":  # files written before the schema change (or re-blessed since)
        base = os.path.join(HERE, "..", "baselines")
        run_plot("plot_fig5.py", os.path.join(base, "ctest_small.h5"), png, ["vacuum", "soybean oil"])
        run_plot("plot_sweep.py", os.path.join(base, "nightly", "em1d.h5"), os.path.join(d, "baselines_em1d.png"))
    elif what == "compare":
        p = subprocess.run([PY, os.path.join(PLOT, "compare_paper.py"), h("fig5_small"), h("fig7_small")],
                           capture_output=True, text=True)
        check(p.returncode == 0, f"compare_paper.py: exit {p.returncode}: {p.stderr}")
        for name in ("fig5_small", "fig7_small"):
            with h5py.File(h(name), "r") as f:
                pxL, pxH = f["results/paper_x_L"][()], f["results/paper_x_H"][()]
                for idx in zip(*np.nonzero(np.isfinite(pxL))):
                    want = f"[-{1e3 * pxL[idx]:.1f}, {1e3 * pxH[idx]:.1f}]"
                    check(any(ln.startswith(name) and want in ln for ln in p.stdout.splitlines()),
                          f"compare_paper.py: no row of {name} with the paper's {want}:\n{p.stdout}")
    elif what == "analysis":
        h5 = h("basin_small")
        with h5py.File(h5, "r") as f:
            flagged = bool((f["results/status"][()] != 0).any())
            n = int(f["results/basin_samples"][()].max())
        extra = [f"basin-stability fraction ({n} samples per point)", "Wilson 95 % interval", "soybean oil"]
        del flagged  # every flag a point carries is named by expected()
        run_plot("plot_analysis.py", h5, png, extra)
        # A zip sweep: the zipped second axis is drawn and named, not hidden.
        meta = run_plot("plot_analysis.py", h("zip_small"), os.path.join(d, "zip_small.png"),
                        ["area of the (x,v_x) ray slice"])
        check("zipped with radius" in meta.get("Title", ""), f"zip sweep: title {meta.get('Title')!r}")
        # A two-axis grid: one line per value of the first axis, in both panels.
        run_plot("plot_analysis.py", h("grid2_small"), os.path.join(d, "grid2_small.png"),
                 ["medium = vacuum: basin-stability fraction", "medium = soybean oil: basin-stability fraction",
                  "medium = vacuum", "medium = soybean oil"])
        region_checks(d)
    elif what == "design":
        h5, table = h("design_small"), os.path.join(d, "design_small.md")
        if os.path.exists(png):
            os.remove(png)
        p = subprocess.run([PY, os.path.join(PLOT, "plot_design.py"), h5, png, table], capture_output=True, text=True)
        check(p.returncode == 0, f"plot_design.py: exit {p.returncode}: {p.stderr.strip()[-600:]}")
        labels = png_check(png).get("Legend", "").split("\n")
        for m in ("designed", "tuned"):
            check(any(lab.startswith(m) for lab in labels), f"plot_design.py: no legend entry '{m}' in {labels}")
        with h5py.File(h5, "r") as f:
            res = f["results"]
            k = float(res["x_L"].attrs["display_per_si"])
            P = np.minimum(res["x_L"][()], res["x_H"][()]) * k
            Pt = res["tuned_P"][()] * k
            status = res["status"][()].astype(np.int64)
            names = {int(c): n for c, n in (part.split()[:2] for part in s(res["status"].attrs["legend"]).split(","))}
        for bit, name in names.items():  # every flag a design carries is named in the legend, no other
            flagged = any(name in lab for lab in labels if lab.startswith("design flagged"))
            check(flagged == bool(np.any(status & bit)), f"plot_design.py: flag {name} in legend {labels}")
        rows = [ln.split("|")[1:-1] for ln in open(table).read().splitlines()[2:]]
        check(len(rows) == P.size, f"{table}: {len(rows)} rows for {P.size} points")
        for row, pt, pd in zip(rows, Pt.ravel(), P.ravel()):  # the table's P values are the file's
            check(abs(float(row[2]) - pt) < 6e-5 and abs(float(row[3]) - pd) < 6e-5, f"{table}: row {row}")
        # A design for another objective: the objective is drawn and tabled, P beside it.
        h5, table = h("design_objective_small"), os.path.join(d, "design_objective_small.md")
        png2 = os.path.join(d, "design_objective_small.png")
        p = subprocess.run([PY, os.path.join(PLOT, "plot_design.py"), h5, png2, table], capture_output=True, text=True)
        check(p.returncode == 0, f"plot_design.py (objective): exit {p.returncode}: {p.stderr.strip()[-600:]}")
        meta = png_check(png2)
        with h5py.File(h5, "r") as f:
            res = f["results"]
            objective = {s(v) for v in res["design_objective"][()].ravel()}
            k = float(res["design_objective_value"].attrs["display_per_si"])
            Y, Yt = res["design_objective_value"][()] * k, res["tuned_objective_value"][()] * k
            kp = float(res["x_L"].attrs["display_per_si"])
            P = np.minimum(res["x_L"][()], res["x_H"][()]) * kp
        check(objective == {"certified"}, f"design_objective_small: objectives {objective}")
        check("certified interval of the tuned and of the designed controller" in meta.get("Title", ""),
              f"plot_design.py (objective): title {meta.get('Title')!r}")
        lines = open(table).read().splitlines()
        check("certified tuned [mm]" in lines[0] and "P design [mm]" in lines[0], f"{table}: header {lines[0]}")
        rows = [ln.split("|")[1:-1] for ln in lines[2:]]
        check(len(rows) == Y.size, f"{table}: {len(rows)} rows for {Y.size} points")
        for row, yt, yd, pd in zip(rows, Yt.ravel(), Y.ravel(), P.ravel()):
            check(abs(float(row[2]) - yt) < 6e-5 and abs(float(row[3]) - yd) < 6e-5
                  and abs(float(row[6]) - pd) < 6e-5, f"{table}: row {row}")
    elif what == "regress":
        rep = os.path.join(d, "fig5_small.regress.json")
        with open(rep) as f:
            check(json.load(f)["comparable"], "regress report not comparable")
        if os.path.exists(png):
            os.remove(png)
        p = subprocess.run([PY, os.path.join(PLOT, "plot_regress.py"), png, rep], capture_output=True, text=True)
        check(p.returncode == 0, f"plot_regress.py: exit {p.returncode}: {p.stderr}")
        png_check(png)
    else:
        sys.exit(f"unknown check {what}\n{__doc__}")
    if failures:
        sys.exit(f"{len(failures)} check(s) failed")
    print(f"{what}: ok")


if __name__ == "__main__":
    main(sys.argv)
