"""Shared helpers of the figure scripts: read a roasweep results file (HDF5, layout in
docs/sweeps.md and `roasweep schema`) and draw ROA' = [-x_L, x_H] in the form of seed 000's
Figs. 5-7.

Everything drawn is read from the file: units and display factors from the datasets'
attributes (`display_unit`/`display_per_si`, axes `config_unit`/`config_per_si`), the
names of the status bits from /results/status's `legend`, the paper's quoted values from
/results/paper_x_L, paper_x_H. Quantities that only newer files carry are drawn when
present and skipped otherwise:
  /results/x_L_decided_by, x_H_decided_by  (enumeration of Outcome names, `legend`): sides
      decided by something other than an instability (undecided, solver_failure, ...) are
      marked;
  /results/x_L_spread, x_H_spread (m): a band of +-spread around each side;
  /results/x_L_certified, x_H_certified (m): the certified inner interval, a hatched band
      from -x_L_certified to x_H_certified with dashed edges, inside ROA'.
  /results/cell_lo, cell_hi, cell_x_L_certified, cell_x_H_certified, cell_status (sweeps
      with [roa] certify_cells): each cell's certified interval, proven for every value of
      the cell, as a step over [cell_lo, cell_hi] at -cell_x_L_certified and
      cell_x_H_certified; a refused cell as a cross on the axis at the cell's middle. Drawn
      when the figure's horizontal axis is the cell axis (the points' x equal cell_hi).
A side that sits on a model's stop threshold (em1d: x_H = escape_gap - x_e) is marked too
(MODEL_BOUNDS below).

Needs Debian's h5py and matplotlib: run with /usr/bin/python3.
"""
import csv
import os
import sys
import textwrap

import h5py
import matplotlib

import h5check

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

# One fixed colour per medium, from the Okabe-Ito colour-blind-safe palette: blood
# vermillion, olive oil bluish green, soybean oil golden orange, corn syrup reddish purple,
# vacuum blue. Media not listed take the remaining colours in order of appearance.
MEDIUM_COLOURS = {
    "vacuum": "#0072B2",
    "blood": "#D55E00",
    "soybean_oil": "#E69F00",
    "olive_oil": "#009E73",
    "corn_syrup": "#CC79A7",
}
SPARE_COLOURS = ["#56B4E9", "#000000", "#F0E442", "#999999"]
DEFAULT_COLOUR = "#0072B2"

# One marker per status flag, by flag name (the names are read from the file's legend), the
# same in every figure: distinct shapes, and open or filled so that similar outlines (the
# pentagon and the hexagon) differ in fill too. A flag not listed takes a spare marker.
STATUS_STYLE = {
    "settling_infeasible": ("o", "open"),
    "not_interval": ("s", "open"),
    "scan_limit": ("^", "open"),
    "solver_failure": ("X", "filled"),
    "error": ("x", "line"),
    "horizon_limited": ("P", "open"),
    "threshold_limited": ("H", "filled"),
    "extrapolated": ("p", "open"),
    "assumption_sensitive": ("*", "open"),
    "region_limited": ("d", "filled"),
}
SPARE_MARKERS = ["8", "h", "v", "D"]
# A few words after a flag's name in the legend (the name itself is read from the file).
STATUS_HINTS = {
    "settling_infeasible": "no tuning met T_s",
    "not_interval": "converging set not an interval",
    "scan_limit": "converged up to scan_max: a lower bound",
    "solver_failure": "a run's solver failed",
    "error": "point not evaluated, drawn at 0",
    "horizon_limited": "decided by a run undecided at the horizon",
    "threshold_limited": "decided by a stop threshold, not the loop",
    "extrapolated": "a run inside left the model's valid range",
    "assumption_sensitive": "moves under a perturbed assumption",
    "region_limited": "an [analysis] result is a bound",
}
# Outcomes that are an instability of the closed loop; a side decided by any other
# outcome (undecided, solver_failure, or a name a newer file adds) is marked.
REAL_INSTABILITY = {"captured", "escaped", "diverged"}
DECIDED_MARKERS = ["<", ">", "4", "3", "1"]  # none of STATUS_STYLE's

# Sides that can sit on a model's stop threshold instead of on an instability: the side,
# the bound as a function of the point's parameters (SI), and the legend text.
MODEL_BOUNDS = {
    "em1d": [
        ("x_H", lambda p: p("escape_gap") - p("set_point"), "bounded by the assumed escape gap (x_H = escape_gap - x_e)"),
        ("x_L", lambda p: p("set_point") - p("capture_gap"), "bounded by the assumed capture gap (x_L = x_e - capture_gap)"),
    ],
    "em2d-vertical": [
        ("x_H", lambda p: p("escape_gap") - p("set_point"), "bounded by the assumed escape gap (x_H = escape_gap - x_e)"),
        ("x_L", lambda p: p("set_point") - p("capture_gap"), "bounded by the assumed capture gap (x_L = x_e - capture_gap)"),
    ],
    "em2d-horizontal": [
        ("x_H", lambda p: p("gap_b") - p("capture_gap") - p("set_point"),
         "bounded by the assumed capture gap at coil 2 (x_H = b - capture_gap - x_e)"),
        ("x_L", lambda p: p("set_point") - p("capture_gap"),
         "bounded by the assumed capture gap at coil 1 (x_L = x_e - capture_gap)"),
    ],
    "ce152": [
        ("x_H", lambda p: -p("set_position"), "bounded by the travel: ball at the coil (x_H = -x_e)"),
        ("x_L", lambda p: p("set_position") - p("x_min"), "bounded by the travel: ball on the pad (x_L = x_e - x_min)"),
    ],
    "pm_levitation": [
        ("x_H", lambda p: p("escape_distance") - p("d"), "bounded by the escape distance (x_H = escape_distance - d)"),
        ("x_L", lambda p: p("d") - p("capture_distance"), "bounded by the capture distance (x_L = d - capture_distance)"),
    ],
}

# Where the model's paper quotes ROA' (the legend entry of the paper's values).
PAPER_LABELS = {"pm_levitation": "paper (seed 000 §IV)"}

# Inputs that are not the source paper's, by model: said under every figure of that model.
MODEL_NOTES = {
    "em1d": "Seed 002: capture/escape gaps and drive limits ASSUMED, lead compensator RECONSTRUCTED (docs/models.md).",
    "em2d-vertical": "Seed 002: capture/escape gaps and drive limits ASSUMED (docs/models.md).",
    "em2d-horizontal": "Seed 002: capture gap and drive limits ASSUMED; force signs corrected (docs/models.md).",
    "ce152": "Seed 003: drag k_x = 0 ASSUMED, the paper gives no value (docs/models.md).",
}
RECONSTRUCTED_FIELD = "data:magnet_axial_field.csv"
MEDIA_CSV = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "data", "media.csv")

# Display units of files written before the schema change (no display_unit attribute).
OLD_FILE_DISPLAY = {"m": (1e3, "mm")}

DIMENSION_SCALE_ATTRS = {"DIMENSION_LIST", "REFERENCE_LIST", "CLASS", "NAME", "DIMENSION_LABELS"}


def text(v):
    if isinstance(v, bytes):
        return v.decode()
    if isinstance(v, np.ndarray) and v.shape == ():
        return text(v[()])
    return str(v)


def pretty(name):
    return str(name).replace("_", " ")


def _attrs(obj):
    """The attributes of an HDF5 object as Python values, without the dimension-scale
    bookkeeping (object references) that h5py.dims adds."""
    out = {}
    for k in obj.attrs:
        if k in DIMENSION_SCALE_ATTRS:
            continue
        try:
            v = obj.attrs[k]
        except (OSError, TypeError, ValueError):
            continue
        out[k] = v.decode() if isinstance(v, bytes) else v
    return out


def parse_legend(s):
    """'1 settling_infeasible, 2 not_interval' -> {1: 'settling_infeasible', 2: 'not_interval'}."""
    out = {}
    for part in text(s).split(","):
        part = part.strip()
        if not part:
            continue
        code, _, name = part.partition(" ")
        try:
            out[int(code)] = name.strip() or code
        except ValueError:
            continue
    return out


class Results:
    """A roasweep results file, read whole. Per-point arrays are shaped like the sweep (grid:
    one dimension per axis; zip: one)."""

    def __init__(self, path):
        self.path = path
        # Read in a checking child process first: a damaged file that crashes the HDF5
        # library is a ValueError naming it, not a crash of the script (h5check.py).
        h5check.run_checked(path, self._read)

    def _read(self):
        path = self.path
        with h5py.File(path, "r") as f:
            self.attrs = _attrs(f)
            if text(self.attrs.get("format", "")) != "roasweep-results":
                sys.exit(f"{path}: not a roasweep results file")
            self.order = [a for a in text(self.attrs["axes"]).split(",") if a]
            self.axes, self.axis_attrs = {}, {}
            for name in self.order:
                d = f["axes"][name]
                self.axes[name] = [text(v) for v in d[()]] if d.dtype.kind in "OSU" else np.asarray(d[()], float)
                self.axis_attrs[name] = _attrs(d)
            self.data, self.data_attrs = {}, {}
            # Format version 2 also links the axes into /results and /derived (the same
            # objects, for netCDF readers): those are not per-point quantities.
            axis_ids = [f["axes"][n].id for n in f["axes"]] if "axes" in f else []
            for group in ("results", "derived"):
                if group not in f:
                    continue
                for k in f[group]:
                    d = f[group][k]
                    if any(d.id == i for i in axis_ids):
                        continue
                    v = d[()]
                    if d.dtype.kind in "OS":
                        v = np.vectorize(text, otypes=[object])(v) if v.size else v
                    self.data[f"{group}/{k}"] = v
                    self.data_attrs[f"{group}/{k}"] = _attrs(d)
            self.model_attrs = _attrs(f["model"]) if "model" in f else {}
        self.model = text(self.attrs.get("model", "?"))
        self.mode = text(self.attrs.get("mode", "grid"))
        self.shape = np.shape(self.data["results/x_L"])

    # ---- quantities --------------------------------------------------------------------
    def _key(self, q):
        for k in (q, "results/" + q, "derived/" + q):
            if k in self.data:
                return k
        return None

    def has(self, q):
        return self._key(q) is not None

    def get(self, q):
        """SI values of /results/q (else /derived/q), or None if the file has neither."""
        k = self._key(q)
        return None if k is None else self.data[k]

    def attrs_of(self, q):
        k = self._key(q)
        return {} if k is None else self.data_attrs[k]

    def display(self, q):
        """(factor, unit) that turn the SI values of q into its display unit."""
        a = self.attrs_of(q)
        if "display_per_si" in a:
            return float(a["display_per_si"]), text(a.get("display_unit", ""))
        unit = text(a.get("units", ""))
        return OLD_FILE_DISPLAY.get(unit, (1.0, unit))

    def legend(self, q):
        """{code: name} of an enumeration or bit set (attribute legend; files written before
        the schema change call it bits)."""
        a = self.attrs_of(q)
        return parse_legend(a.get("legend", a.get("bits", "")))

    def axis_display(self, name):
        """(values in the axis's config unit, unit) of a numeric axis; (values, '') of text."""
        v = self.axes[name]
        a = self.axis_attrs[name]
        if isinstance(v, list):
            return v, ""
        if "config_per_si" in a:
            unit = text(a.get("config_unit", ""))
            return np.asarray(v) * float(a["config_per_si"]), "" if unit == "1" else unit
        unit = text(a.get("units", ""))
        return np.asarray(v), "" if unit == "1" else unit

    def param(self, name):
        """Per-point values (SI) of a model parameter or derived quantity: the axis when it
        is swept, else /derived/name, else the fixed value in /model's attributes; None if
        the file has none of them."""
        if name in self.axes and not isinstance(self.axes[name], list):
            v = np.asarray(self.axes[name], float)
            if self.mode == "zip" or len(self.order) == 1:
                return v
            k = self.order.index(name)
            shape = [1] * len(self.order)
            shape[k] = len(v)
            return np.broadcast_to(v.reshape(shape), self.shape)
        d = self.get("derived/" + name) if ("derived/" + name) in self.data else None
        if d is not None:
            return np.asarray(d, float)
        if name in self.model_attrs:
            try:
                return np.full(self.shape, float(self.model_attrs[name]))
            except (TypeError, ValueError):
                return None
        return None

    def text_param(self, name):
        """A text parameter's value: per point (list) when swept, else /model's attribute."""
        if name in self.axes and isinstance(self.axes[name], list):
            return self.axes[name]
        v = self.model_attrs.get(name)
        return None if v is None else text(v)

    def tol(self):
        """The ROA' bisection tolerance (m)."""
        if "roa_tol_m" in self.attrs:
            return float(self.attrs["roa_tol_m"])
        return float(self.attrs_of("x_H").get("regress_abs", 1e-5)) or 1e-5

    def tuning_text(self):
        """'beta optimised', 'beta = 1e-06', or '' for a model without a tuning parameter."""
        name = text(self.attrs.get("tuning_name", ""))
        if not name and "beta_mode" in self.attrs:  # a file written before the schema change
            beta = self.get("beta")
            name = "beta" if beta is not None and np.isfinite(np.asarray(beta, float)).any() else ""
        mode = text(self.attrs.get("tuning_mode", self.attrs.get("beta_mode", "")))
        if not name or mode == "none":
            return ""
        if name in self.axes:
            return f"{name} swept"
        if mode == "optimize":
            return f"{name} optimised"
        v = self.get(name)
        if v is not None and np.size(v):
            vals = np.unique(np.asarray(v, float)[np.isfinite(v)])
            if len(vals) == 1:
                return f"{name} = {vals[0]:.3g}"
        return f"{name} fixed"

    def fixed(self, name, fmt="%.4g"):
        """'name = value unit' of a fixed (not swept) parameter, in the unit of its display;
        '' if the file lacks it."""
        if name in self.axes or name not in self.model_attrs:
            return ""
        v = self.model_attrs[name]
        if isinstance(v, str):
            return pretty(v)
        unit = text(self.model_attrs.get(name + "_units", ""))
        value, shown = float(v), unit
        if unit in ("m", "m/s"):  # the configs' unit for lengths and speeds
            value, shown = 1e3 * value, "mm" if unit == "m" else "mm/s"
        return f"{pretty(name)} = {fmt % value}{'' if shown in ('', '1') else ' ' + shown}"

    def notes(self, media=()):
        """Short notes on inputs that are not the source paper's (reconstructed, assumed)."""
        out = []
        field = self.text_param("field_data")
        if self.model == "pm_levitation" and (field is None or RECONSTRUCTED_FIELD in str(field)):
            out.append("Magnet field RECONSTRUCTED (data/README.md): the paper's measurement is unpublished, "
                       "so ROA' here is close to, not equal to, the paper's.")
        for m, eta, source in assumed_media(media):
            out.append(f"{pretty(m)} viscosity {eta:g} Pa·s ASSUMED ({source.split(';')[0].strip()}; "
                       "the paper does not state it).")
        if self.model in MODEL_NOTES:
            out.append(MODEL_NOTES[self.model])
        return out

    def series(self, index=slice(None)):
        return Series(self, index)


class Series:
    """One line of a plot: the per-point arrays of a Results at `index` (a row of a grid,
    a permutation, or everything)."""

    def __init__(self, results, index):
        self.r, self.index = results, index

    def get(self, q):
        v = self.r.get(q)
        return None if v is None else np.asarray(v)[self.index]

    def param(self, name):
        v = self.r.param(name)
        return None if v is None else np.asarray(v)[self.index]

    def display(self, q):
        return self.r.display(q)

    def legend(self, q):
        return self.r.legend(q)


def assumed_media(media):
    """(name, viscosity, source) of the media in data/media.csv whose source says ASSUMED."""
    out = []
    try:
        with open(MEDIA_CSV, newline="") as f:
            for row in csv.DictReader(f):
                if row.get("name") in media and "ASSUMED" in row.get("source", ""):
                    out.append((row["name"], float(row["viscosity_pa_s"]), row["source"]))
    except OSError:
        pass
    return out


def medium_colours(media):
    """A fixed colour for each medium (MEDIUM_COLOURS), spare colours for unknown ones."""
    spare = iter(SPARE_COLOURS)
    return {m: MEDIUM_COLOURS.get(m) or next(spare, "0.4") for m in media}


class LegendBook:
    """Legend entries in a stable order: the series first, then one entry per kind of mark
    (a flag, the paper's values, ...) however many series carry it."""

    def __init__(self):
        self.series, self.marks = [], {}

    def add_series(self, handle, label):
        self.series.append((handle, label))

    def add_mark(self, key, handle, label):
        if key not in self.marks:
            self.marks[key] = (handle, label)

    def entries(self):
        return self.series + [self.marks[k] for k in sorted(self.marks, key=_mark_order)]

    def labels(self):
        return [lab for _, lab in self.entries()]

    def draw(self, ax, **kw):
        entries = self.entries()
        if not entries:
            return None
        h, l = zip(*entries)
        kw.setdefault("fontsize", 7.5)
        kw.setdefault("loc", "upper center")
        kw.setdefault("bbox_to_anchor", (0.5, -0.11))
        kw.setdefault("borderaxespad", 0.0)
        kw.setdefault("frameon", False)
        longest = max(len(t) for t in l)
        kw.setdefault("ncol", 3 if longest < 34 else 2 if longest < 66 else 1)
        return ax.legend(h, l, **kw)


def _mark_order(key):
    kinds = ["line", "paper", "certified", "spread", "status", "decided", "bound"]
    return (kinds.index(key[0]) if key[0] in kinds else len(kinds), str(key[1:]))


def _proxy(marker, **kw):
    kw.setdefault("mfc", "none")
    kw.setdefault("mec", "0.25")
    return Line2D([], [], marker=marker, ls="none", ms=kw.pop("ms", 7), **kw)


def _sides(s):
    f, _ = s.display("x_L")
    return f, {"x_H": (1.0, np.asarray(s.get("x_H"), float)), "x_L": (-1.0, np.asarray(s.get("x_L"), float))}


ANALYSIS_FLAGS = ("region_limited",)  # status flags of [analysis] results, not of ROA'


def draw_roa(ax, x, s, colour, label, book):
    """Draws one series: -x_L below and x_H above the axis in one colour, the line broken at
    flagged points (status != 0), which are drawn as open markers, one per status bit; then
    every optional mark the file supports (paper values, spread band, certified lines,
    decided-by, stop-threshold bounds). `s` is a Series, `book` a LegendBook."""
    x = np.asarray(x, float)
    f, sides = _sides(s)
    status = s.get("status")
    status = np.zeros(x.shape, int) if status is None else np.asarray(status).astype(np.int64)
    # Flags of the analysis beyond the line (region_limited) say nothing about ROA': the
    # analysis panel draws them; here they neither break the line nor mark its sides.
    for bit, name in (s.legend("status") if status.any() else {}).items():
        if name in ANALYSIS_FLAGS:
            status = status & ~bit
    flagged = status != 0

    _draw_spread(ax, x, s, sides, f, colour, book)
    first = None
    for side, (sign, v) in sides.items():
        y = np.where(flagged, np.nan, sign * v * f)
        (h,) = ax.plot(x, y, "-", color=colour, lw=1.6, marker="o", ms=2.2, zorder=3)
        first = first or h
    book.add_series(first, label)
    _draw_certified(ax, x, s, sides, f, colour, book)
    _draw_cells(ax, x, s, f, colour, book)
    _draw_status(ax, x, s, sides, f, status, colour, book)
    _draw_paper(ax, x, s, f, colour, book)
    _draw_decided(ax, x, s, sides, f, colour, book)
    _draw_bounds(ax, x, s, sides, f, colour, book)


def open_size(name):
    """Marker size of an open flag mark: three sizes by the flag's row in STATUS_STYLE, so
    that open marks of one point nest instead of covering each other."""
    names = list(STATUS_STYLE)
    return 8.5 + 1.5 * ((names.index(name) if name in names else 0) % 3)


def status_style(name, spare):
    """(marker, fill) of a flag: STATUS_STYLE, else the next spare marker (open)."""
    return STATUS_STYLE.get(name) or (next(spare, "D"), "open")


def _side_of_flag(s, name, side, v):
    """Where a flag belongs on one side: a boolean per point, or None when the file does not
    say (the flag is then drawn on both sides)."""
    decided = s.get(side + "_decided_by")
    names = s.legend(side + "_decided_by") if decided is not None else {}
    decided_name = (np.vectorize(lambda c: names.get(int(c), ""), otypes=[object])(np.asarray(decided))
                    if decided is not None else None)
    if name == "scan_limit" and decided_name is not None:
        return decided_name == "none"
    if name == "horizon_limited" and decided_name is not None:
        return decided_name == "undecided"
    if name == "not_interval" and s.get(side + "_interval") is not None:
        return np.asarray(s.get(side + "_interval")).astype(int) == 0
    if name == "extrapolated" and s.get(side + "_inside_extrapolated") is not None:
        return np.asarray(s.get(side + "_inside_extrapolated")).astype(int) == 1
    if name == "threshold_limited" and s.get(side + "_threshold_limited") is not None:
        return np.asarray(s.get(side + "_threshold_limited")).astype(int) == 1
    if name == "assumption_sensitive" and s.get(side + "_spread") is not None:
        sp = np.asarray(s.get(side + "_spread"), float)
        return np.isfinite(sp) & (sp > 2 * s.r.tol())
    return None


def _draw_status(ax, x, s, sides, f, status, colour, book):
    if not status.any():
        return
    names = s.legend("status")
    bits = sorted(set(names) | {1 << k for k in range(31) if np.any(status & (1 << k))})
    spare = iter(SPARE_MARKERS)
    flagged = status != 0
    for sign, v in sides.values():  # the values of flagged points (the line is broken there)
        ok = flagged & np.isfinite(v)
        ax.plot(x[ok], sign * v[ok] * f, "o", ls="none", color=colour, ms=2.2, zorder=3)
    for bit in bits:
        mask = (status & bit) != 0
        name = names.get(bit, f"bit {bit}")
        marker, fill = status_style(name, spare)
        if not mask.any():
            continue
        per_side = {side: _side_of_flag(s, name, side, v) for side, (_, v) in sides.items()}
        known = [m for m in per_side.values() if m is not None]
        anywhere = np.logical_or.reduce(known) if known else np.zeros(mask.shape, bool)
        for side, (sign, v) in sides.items():
            on = per_side[side]
            # On this side where the file says so; on both where it does not say for the point.
            here = mask & (on | ~anywhere if on is not None else np.ones(mask.shape, bool))
            if not here.any():
                continue
            y = np.where(np.isfinite(v), sign * v * f, 0.0)  # a point without a value at 0
            # Filled marks small and on top, open ones larger around them: flags at the same
            # point stay visible together.
            filled = fill == "filled"
            ax.plot(x[here], y[here], marker, ls="none", mfc=colour if filled else "none", mec=colour,
                    color=colour, mew=1.5, ms=5.5 if filled else open_size(name), zorder=5 if filled else 4)
        hint = STATUS_HINTS.get(name)
        book.add_mark(("status", bit), _proxy(marker, mew=1.5, mfc="0.25" if fill == "filled" else "none",
                                              color="0.25"),
                      f"{name}" + (f": {hint}" if hint else ""))


def _draw_paper(ax, x, s, f, colour, book):
    drawn = False
    for q, sign in (("paper_x_H", 1.0), ("paper_x_L", -1.0)):
        v = s.get(q)
        if v is None:
            continue
        v = np.asarray(v, float)
        m = np.isfinite(v)
        if m.any():
            ax.plot(x[m], sign * v[m] * f, "D", mfc=colour, mec="k", mew=1.0, ms=7, zorder=6)
            drawn = True
    if drawn:
        label = PAPER_LABELS.get(s.r.model, "paper (quoted values)")
        book.add_mark(("paper",), _proxy("D", mfc="0.75", mec="k", mew=1.0), label)


def _draw_spread(ax, x, s, sides, f, colour, book):
    for side, (sign, v) in sides.items():
        sp = s.get(side + "_spread")
        if sp is None:
            continue
        sp = np.asarray(sp, float)
        y = sign * v * f
        ok = np.isfinite(y) & np.isfinite(sp)
        if not ok.any():  # sensitivity off: the columns are NaN, nothing to draw or list
            continue
        ax.fill_between(x, y - sp * f, y + sp * f, where=ok, color=colour, alpha=0.2, lw=0, zorder=1)
        book.add_mark(("spread",), Patch(facecolor="0.5", alpha=0.35, lw=0),
                      "±spread: sensitivity to the stop assumptions")


def _draw_certified(ax, x, s, sides, f, colour, book):
    """The certified inner interval: dashed edges on each side and, where both sides are
    proven, a band between them hatched in the series' colour (no face colour, so the bands
    of several series and the lines of ROA' stay visible through one another)."""
    edges = {}
    for side, (sign, _) in sides.items():
        c = s.get(side + "_certified")
        if c is None or not np.isfinite(np.asarray(c, float)).any():  # none proven: nothing drawn or listed
            continue
        edges[side] = sign * np.asarray(c, float) * f
        ax.plot(x, edges[side], "--", color=colour, lw=1.1, zorder=2)
    if not edges:
        return
    if len(edges) == 2:
        lo, hi = edges["x_L"], edges["x_H"]
        ok = np.isfinite(lo) & np.isfinite(hi)
        ax.fill_between(x, lo, hi, where=ok, facecolor="none", edgecolor=colour, hatch="////",
                        lw=0, alpha=0.45, zorder=1.5)
    book.add_mark(("certified",), Patch(facecolor="none", edgecolor="0.25", hatch="////", ls="--", lw=1.1),
                  "certified inner interval (proven, no simulation)")


def cell_steps(x, s, f):
    """The cells to draw, as (x_lo, x_hi, -low, high) in the figure's units per proven cell, and
    the middles of the refused ones; None when the file has no cells or the figure's x is not
    the cell axis (the points' x must equal cell_hi in its display unit)."""
    lo, hi = s.get("cell_lo"), s.get("cell_hi")
    if lo is None or hi is None or s.get("cell_x_L_certified") is None:
        return None
    k, _ = s.display("cell_lo")
    lo, hi = np.asarray(lo, float) * k, np.asarray(hi, float) * k
    x = np.asarray(x, float)
    has = np.isfinite(lo) & np.isfinite(hi)
    if not has.any() or not np.allclose(hi[has], x[has], rtol=1e-9, atol=0):
        return None
    low = np.asarray(s.get("cell_x_L_certified"), float) * f
    high = np.asarray(s.get("cell_x_H_certified"), float) * f
    proven = has & np.isfinite(low) & np.isfinite(high)
    status = s.get("cell_status")
    names = s.legend("cell_status") if status is not None else {}
    refused = np.zeros(x.shape, bool)
    if status is not None:
        code = {n: c for c, n in names.items()}.get("refused", -1)
        refused = has & (np.asarray(status).astype(int) == code)
    steps = [(lo[i], hi[i], -low[i], high[i]) for i in zip(*np.nonzero(proven))]
    middles = [0.5 * (lo[i] + hi[i]) for i in zip(*np.nonzero(refused))]
    return steps, middles


def _draw_cells(ax, x, s, f, colour, book):
    """Each cell's certified interval (valid for every value of the cell, the upper end's
    controller) as a step: a thick solid segment over [cell_lo, cell_hi] at -cell_x_L_certified
    and at cell_x_H_certified, translucent so the point's own band and ROA' show through; a
    refused cell as a cross on the axis. Listed only when drawn."""
    got = cell_steps(x, s, f)
    if got is None:
        return
    steps, middles = got
    for a, b, ylo, yhi in steps:
        for y in (ylo, yhi):
            ax.plot([a, b], [y, y], "-", color=colour, lw=3.2, alpha=0.55, solid_capstyle="butt", zorder=2.5)
    if steps:
        book.add_mark(("certified", "cell"), Line2D([], [], color="0.25", lw=3.2, alpha=0.55),
                      "certified for the whole cell [p_i, p_i+1] (the upper end's controller)")
    if middles:
        ax.plot(middles, np.zeros(len(middles)), "x", ls="none", color=colour, ms=7, mew=1.5, zorder=4)
        book.add_mark(("certified", "cell refused"), _proxy("x", color="0.25", mew=1.5),
                      "cell not proven (cell_reason says why)")


def _draw_decided(ax, x, s, sides, f, colour, book):
    markers = {}
    for side, (sign, v) in sides.items():
        d = s.get(side + "_decided_by")
        if d is None:
            continue
        names = s.legend(side + "_decided_by")
        d = np.asarray(d).astype(np.int64)
        for code in sorted(set(d.ravel().tolist())):
            name = names.get(code, f"code {code}")
            if name in REAL_INSTABILITY or name == "none":  # none: scan limit (its status marks it)
                continue
            mask = (d == code) & np.isfinite(v)
            if not mask.any():
                continue
            marker = markers.setdefault(name, DECIDED_MARKERS[len(markers) % len(DECIDED_MARKERS)])
            ax.plot(x[mask], sign * v[mask] * f, marker, ls="none", mfc="none", mec=colour, mew=1.3,
                    ms=9, zorder=4)
            book.add_mark(("decided", name), _proxy(marker, mew=1.3, ms=8),
                          f"side decided by {pretty(name)} (not an instability)")


def _draw_bounds(ax, x, s, sides, f, colour, book):
    tol = s.r.tol()
    for side, bound, label in MODEL_BOUNDS.get(s.r.model, []):
        try:
            b = bound(_require(s))
        except KeyError:
            continue
        sign, v = sides[side]
        b = np.asarray(b, float)
        at = np.isfinite(v) & np.isfinite(b) & (np.abs(v - b) <= 2 * tol)
        if not at.any():
            continue
        ax.plot(x, sign * b * f, ":", color=colour, lw=1.0, zorder=2)  # the bound at every point
        ax.plot(x[at], sign * v[at] * f, "_", color=colour, mew=2.5, ms=13, zorder=5)
        book.add_mark(("bound", side), Line2D([], [], ls=":", lw=1.0, color="0.25", marker="_", mec="0.25",
                                              mew=2.5, ms=11), label)


def _require(s):
    def p(name):
        v = s.param(name)
        if v is None:
            raise KeyError(name)
        return np.asarray(v, float)
    return p


def set_labels(ax, r):
    f, unit = r.display("x_L")
    ax.set_ylabel(f"ROA' boundaries  -x_L (below), x_H (above)  [{unit}]" if unit else "ROA' boundaries -x_L, x_H")


def legend_below(fig, ax, handles, labels, floor=0.0, **kw):
    """A figure legend under the axes' labels, never over them: anchored below the axes'
    tight box (tick labels and x label included); the axes are shrunk from below until the
    legend's bottom clears `floor` (figure fraction: the notes under it). Returns it."""
    if not handles:
        return None
    kw.setdefault("fontsize", 7.5)
    longest = max(len(t) for t in labels)
    kw.setdefault("ncol", 3 if longest < 34 else 2 if longest < 66 else 1)
    leg = None
    for _ in range(4):
        if leg is not None:
            leg.remove()
        r = fig.canvas.get_renderer()
        box = ax.get_tightbbox(r).transformed(fig.transFigure.inverted())
        leg = fig.legend(handles, labels, loc="upper center", bbox_to_anchor=(0.5, box.y0 - 0.008), frameon=False,
                         borderaxespad=0.0, **kw)
        lb = leg.get_window_extent(r).transformed(fig.transFigure.inverted())
        if floor + 0.004 <= lb.y0 <= floor + 0.03:
            break
        pos = ax.get_position()
        need = floor + 0.012 - lb.y0  # > 0: shrink the axes from below; < 0: give them the room back
        ax.set_position([pos.x0, pos.y0 + need, pos.width, max(0.1, pos.height - need)])
    return leg


def finish(fig, ax, out, title, book, notes=(), source=None, other_labels=(), title_ax=None):
    """Zero line, grid, title, the legend (below the axes' labels) and the notes (under it),
    then writes OUT. The PNG's text chunks carry the title, the legend labels ('Legend', one
    per line; then other_labels, the legends of other panels), the notes and the source
    file. Returns the legend labels."""
    ax.axhline(0.0, color="0.6", lw=0.8, zorder=0)
    (title_ax or ax).set_title(textwrap.fill(title, int(fig.get_figwidth() * 12)), fontsize=10)
    ax.grid(True, alpha=0.3)
    bottom = 0.0
    if notes:
        width = int(fig.get_figwidth() * 72 / (0.52 * 7))  # characters of 7 pt text across the figure
        wrapped = "\n".join(textwrap.fill(n, width) for n in notes)
        lines = wrapped.count("\n") + 1
        bottom = min(0.3, (0.06 + 0.135 * lines) / fig.get_figheight())
        fig.text(0.01, 0.01, wrapped, fontsize=7, va="bottom", ha="left", color="0.2")
    entries = book.entries()
    fig.tight_layout(rect=(0, bottom + (0.22 if entries else 0.0), 1, 1))
    if entries:
        h, l = zip(*entries)
        legend_below(fig, ax, list(h), list(l), floor=bottom)
    labels = book.labels() + list(other_labels)
    meta = {"Title": title, "Software": "roasweep outputs/plot", "Legend": "\n".join(labels),
            "Comment": "\n".join(notes)}
    if source:
        meta["Source"] = str(source)
    fig.savefig(out, dpi=130, metadata=meta)
    plt.close(fig)
    print(f"wrote {out}")
    return labels


def title_of(r, what, extra=()):
    """'ROA' vs WHAT (model, medium, S, fixed parameters..., tuning)': the figure names its
    model, the medium and slew rate when they are fixed, and the tuning."""
    parts = [r.model]
    for p in [r.fixed("medium"), r.fixed("slew_rate")] + list(extra):
        if p and p not in parts:
            parts.append(p)
    t = r.tuning_text()
    if t:
        parts.append(t)
    return f"ROA' vs {what}" + (f" ({', '.join(parts)})" if parts else "")
