"""roasweep from Python: regions of attraction ROA' = [-x_L, x_H] of magnetic-levitation
control systems, and sweeps of them (docs/python.md).

    import roasweep
    ds = roasweep.open_results("results/fig5.h5")       # an xarray.Dataset, SI
    ds.x_L.sel(medium="corn_syrup", slew_rate=0.04)      # metres; axes in SI
    r = roasweep.roa(medium="soybean_oil", radius=0.5e-3)
    r.x_H, r["x_H_mm"], r.flags                          # 0.00466 (m), 4.66 (mm), []
    roasweep.models()                                    # parameters, settings, states

The unit rule: every number is in SI unless its name carries a unit. `radius=0.5e-3` is
metres, `radius_mm=0.5` millimetres (the settings schema's unit-qualified key, as in
configs); `r.x_L` is metres, `r["x_L_mm"]` millimetres (the key of `roasweep roa --json`);
open_results and time series are SI. Numbers may be Python or NumPy scalars, lists may be
lists, tuples or NumPy arrays.

Pure Python (NumPy, h5py, xarray): open_results. Compiled (roasweep._core, pybind11, built
by CMake into <build>/python): models(), roa(), simulate(). Bad input raises InputError, a
ValueError whose message is the CLI's.

Use Debian's /usr/bin/python3 with PYTHONPATH=<build>/python (e.g. build/release/python).
"""
import json as _json
import numbers as _numbers
import os as _os
import sys as _sys

from ._region import open_region
from ._results import open_results

__all__ = ["open_results", "open_region", "models", "model", "roa", "simulate", "design", "require", "Result",
           "InputError"]


def _load_core():
    """(module, None), or (None, why it is missing: what to build and where)."""
    try:
        from . import _core
        return _core, None
    except ImportError as e:
        here = _os.path.dirname(_os.path.abspath(__file__))
        built = [n for n in _os.listdir(here) if n.startswith("_core") and n.endswith((".so", ".pyd"))]
        if not built:
            return None, (
                f"the compiled module roasweep._core is not built in {here}. Build it with "
                "`cmake --build --preset release --target roasweep_python_core` (./scripts/reproduce.sh "
                "and ./scripts/test.sh do) and put the build's python folder on PYTHONPATH "
                "(PYTHONPATH=build/release/python), not the source folder python/")
        return None, (f"roasweep._core ({built[0]} in {here}) did not import: {e}; rebuild it for this "
                      f"Python ({_sys.executable}, {_sys.version.split()[0]})")


_core, _core_error = _load_core()


def _need_core(what):
    if _core is None:
        raise ImportError(f"roasweep.{what}: {_core_error}")
    return _core


if _core is not None:
    InputError = _core.InputError
    __version__ = _core.version
else:
    class InputError(ValueError):
        """Bad input (a value out of range, an unknown name): the CLI's one-line message."""

    __version__ = "unknown"


def models():
    """Every registered model as a dict: name, summary, source, parameters (name, kind
    "number"/"text", unit (what configs and unit-qualified keywords use), si_unit,
    si_per_unit, default (in unit; None if unset), min, max, min_exclusive, range,
    config_key, cli_flag, help, sweepable), settings (every keyword roa()/simulate() take:
    name, section, kind, unit, si_per_unit, qualified_key, aliases, range, default, help,
    analyses (the [analysis] kinds it applies to; [] all), simulate (whether simulate()
    takes it)), states (the closed loop's state components: name, unit (SI), meaning,
    aliases), tuning (name, help, search_min, search_max, fixed_default, exclusive_min; None
    without a tuning parameter), roa_defaults (scan_step_m, scan_max_m, tol_m) and
    line_unit."""
    return _need_core("models").models()


def model(name):
    """One model, as in models(); InputError (a ValueError) naming the known models if
    `name` is unknown."""
    return _need_core("model").model(name)


# ---- keyword arguments ------------------------------------------------------------------

def _is_bool(v):
    return isinstance(v, bool) or type(v).__name__ == "bool_"  # NumPy's bool_


def _is_number(v):
    return isinstance(v, _numbers.Real) and not _is_bool(v)


def _number_text(v):
    """The shortest text that reads back as the same double (NumPy scalars as their value)."""
    if isinstance(v, _numbers.Integral):
        return str(int(v))
    return repr(float(v))


def _plain(value):
    """NumPy arrays and 0-d arrays as lists and scalars; tuples as lists."""
    if hasattr(value, "tolist") and hasattr(value, "ndim"):
        return value.tolist() if value.ndim else value.item()
    if isinstance(value, tuple):
        return list(value)
    return value


def _setting_text(key, value):
    """A keyword argument as the text a config file or flag would hold."""
    value = _plain(value)
    if _is_bool(value):
        return "true" if value else "false"
    if _is_number(value):
        return _number_text(value)
    if isinstance(value, str):
        return value
    if isinstance(value, list) and value and all(_is_number(v) for v in value):
        return ",".join(_number_text(v) for v in value)  # a list setting (scales, basin_low, ...)
    raise TypeError(f"roasweep: setting {key}: expected a number, bool, string or list of numbers, "
                    f"got {type(value).__name__}")


def _settings(kwargs):
    return {k: _setting_text(k, v) for k, v in kwargs.items()}


def _scaled(value, factor):
    value = _plain(value)
    if isinstance(value, list):
        return [v / factor if _is_number(v) else v for v in value]
    return value / factor if _is_number(value) else value


def _schema_units(kwargs, extra=()):
    """The unit rule on inputs: a keyword that is a setting's plain name and has a unit is
    SI, given to the schema as its unit-qualified key in the schema's unit (radius=5e-4 ->
    radius_mm=0.5). Unit-qualified keys, aliases and dimensionless settings pass unchanged.
    `extra`: (name, unit, si_per_unit) of keywords that are not settings (simulate's x0).
    Returns (settings as text, {sent key: (keyword, value)} of the converted ones)."""
    core = _need_core("roa")
    spec = core.model(str(kwargs.get("model", "pm_levitation"))) if hasattr(core, "model") else None
    by_name = {}
    if spec is not None:
        for s in spec["settings"]:
            if s.get("unit") and s.get("si_per_unit", 1.0) != 1.0 and s["kind"] in ("real", "numbers"):
                by_name[s["name"]] = (s["qualified_key"], s["si_per_unit"])
    for name, unit, factor in extra:
        if factor != 1.0:
            by_name[name] = (f"{name}_{unit}", factor)
    out, converted = {}, {}
    for k, v in kwargs.items():
        if k in by_name:
            key, factor = by_name[k]
            out[key] = _setting_text(k, _scaled(v, factor))
            converted[key] = (k, v)
        else:
            out[k] = _setting_text(k, v)
    return out, converted


def _call(fn, settings, converted):
    """fn(settings); an InputError about a converted keyword says how it was read."""
    try:
        return fn(settings)
    except ValueError as e:
        msg = str(e)
        for key, (k, v) in converted.items():
            if msg.startswith(key + " ") or msg.startswith(key + ":"):
                raise InputError(f"{msg} ({k}={v!r} is SI, read as {key}={settings[key]}; give {key}= "
                                 "for a value in that unit)") from None
        raise


# ---- results ----------------------------------------------------------------------------

class Result(dict):
    """One evaluation. As a dict it is the JSON of the CLI (`roasweep roa --json`): keys with
    the unit in the name (r["x_L_mm"]), nested objects (r["outcomes"]["converged"]).
    Attributes follow the unit rule: r.x_L is SI (metres), r.count_converged a count,
    r.flags the status flags as a list; r.units[name] and r.descriptions[name] say what
    each attribute is. to_dict() gives a plain copy of the JSON."""

    def __init__(self, data, columns=()):
        super().__init__(data)
        si, units, desc = {}, {}, {}
        for c in columns:
            holder = data.get(c["group"], {}) if c["group"] else data
            if not isinstance(holder, dict) or c["key"] not in holder:
                continue
            v = holder[c["key"]]
            f = c["display_per_si"] or 1.0
            if c["unit"] and f != 1.0:
                v = [x / f if _is_number(x) else x for x in v] if isinstance(v, list) else (
                    v / f if _is_number(v) else v)
            si[c["name"]] = v
            units[c["name"]] = c["unit"]
            desc[c["name"]] = c["description"]
        object.__setattr__(self, "_si", si)
        object.__setattr__(self, "units", units)
        object.__setattr__(self, "descriptions", desc)

    def __getattr__(self, name):
        if name.startswith("__"):
            raise AttributeError(name)
        si = object.__getattribute__(self, "_si")
        if name in si:
            return si[name]
        if name == "flags":
            st = self.get("status", "ok")
            return [] if st == "ok" else str(st).split("+")
        if name in self:
            return self[name]
        import difflib
        near = difflib.get_close_matches(name, list(si) + [k for k in self if isinstance(k, str)], n=1)
        raise AttributeError(f"roasweep result has no '{name}'" + (f" (did you mean '{near[0]}'?)" if near else ""))

    def __dir__(self):
        return sorted(set(super().__dir__()) | set(object.__getattribute__(self, "_si")) | {"flags"})

    def to_dict(self):
        """The JSON of the CLI as a plain dict (a deep copy)."""
        return _json.loads(_json.dumps(dict(self)))

    def __repr__(self):
        st = self.get("status", "")
        keys = ", ".join(f"{k}={v!r}" for k, v in list(object.__getattribute__(self, "_si").items())[:6])
        return f"roasweep.Result({keys}, ..., status={st!r})"


def roa(**settings):
    return _roa(settings)


def _cell_text(cell, model):
    """cell={"viscosity": (0.8, 2.5), "radius": (4e-4, 6e-4)} (SI by the unit rule; a
    unit-qualified name such as "radius_mm" in its unit) as the C++ "NAME=LO:HI;..." in the
    parameter rows' units."""
    if not isinstance(cell, dict) or not cell:
        raise InputError("cell: a dict {name: (lo, hi)}, e.g. cell={'viscosity': (0.8, 2.5)}")
    core = _need_core("roa")
    rows = {}
    if hasattr(core, "model"):
        for s in core.model(str(model))["settings"]:
            if s.get("section") in (None, "model"):
                rows[s["name"]] = (s["name"], s.get("si_per_unit", 1.0) or 1.0)
                if s.get("qualified_key"):
                    rows.setdefault(s["qualified_key"], (s["name"], 1.0))
    items = []
    for k, v in cell.items():
        name, factor = rows.get(k, (k, 1.0))
        try:
            lo, hi = (_plain(x) for x in v)
        except (TypeError, ValueError):
            raise InputError(f"cell {k}: a pair (lo, hi), got {v!r}") from None
        if not (_is_number(lo) and _is_number(hi)):
            raise InputError(f"cell {k}: a pair of numbers (lo, hi), got {v!r}")
        items.append(f"{name}={float(lo) / factor!r}:{float(hi) / factor!r}")
    return ";".join(items)


def _roa(settings):
    core = _need_core("roa")
    settings = dict(settings)
    if "cell" in settings:
        settings["cell"] = _cell_text(settings.pop("cell"), settings.get("model", "pm_levitation"))
    text, converted = _schema_units(settings)
    data = _call(core.roa_json, text, converted)
    columns = _json.loads(core.result_columns(text)) if hasattr(core, "result_columns") else []
    return Result(_json.loads(data), columns)


def design(**settings):
    """The controller of one configuration designed for the largest P = min(x_L, x_H) (or
    objective="slice_area", "min_lost_displacement", "basin_fraction", "certified") under
    the settling constraint, as `roasweep design --json` prints it (docs/design.md): "tuned"
    and "design" (each as roa()), "gains" (give them back as roa(gains=...) to replay the
    design exactly), "design_space", "history", and "objective" (its value for the tuned and
    the designed controller, and what it is) for an objective other than P. Besides the
    settings of roa(), the design options objective, global_points, step, min_step,
    max_evaluations, threads. GIL released."""
    return _json.loads(_need_core("design").design_json(_settings(settings)))


def require(param, need, bracket, **settings):
    """The smallest (largest=True: largest) value of the model parameter `param` in
    `bracket` = (lo, hi) (the parameter's unit) for which ROA' contains [-a, b], `need` =
    (a, b) or a (the line's unit), the tuning optimised at each trial (design=True: designed),
    as `roasweep require --json` prints it: "value", "not_met_at", "monotone", "trials", ...
    Other keywords: param_tol, scan_points, the design options and the settings of roa()."""
    lo, hi = bracket
    need_text = _setting_text("need", list(need) if isinstance(need, (list, tuple)) else [need])
    kv = _settings(settings)
    kv.update({"param": param, "need": need_text, "from": repr(float(lo)), "to": repr(float(hi))})
    return _json.loads(_need_core("require").require_json(kv))


def simulate(**settings):
    core = _need_core("simulate")
    import numpy as np

    spec = core.model(str(settings.get("model", "pm_levitation"))) if hasattr(core, "model") else None
    unit = spec["line_unit"] if spec else "mm"
    text, converted = _schema_units(settings, [("x0", unit, spec.get("line_si_per_unit", 1e-3) if spec else 1e-3)])
    js, t, names, states = _call(core.simulate, text, converted)
    out = Result(_json.loads(js))
    out["t"] = np.asarray(t)
    out["state_names"] = list(names)
    out["state"] = np.asarray(states).reshape(len(out["t"]), len(names))
    return out


_ROA_DOC = """ROA' of one configuration, as `roasweep roa` computes it: a Result (a dict of the
CLI's JSON, keys with the unit in the name, plus SI attributes: r.x_L, r.x_H in metres,
r.flags, r.to_dict()).

Keyword arguments are the settings of the schema (`roasweep schema`, docs/schema.md), by
name: SI unless the name carries a unit (radius=0.5e-3 or radius_mm=0.5); an omitted
tuning (beta, rho) is optimised. model= selects the model (default pm_levitation);
threads=N runs an [analysis] (analysis="slice", ...) on N threads (results do not depend
on it). The GIL is released while it runs. Bad input: InputError (a ValueError) with the
CLI's message.

cell={"viscosity": (0.8, 2.5), ...}: also prove an inner interval of ROA' valid for every
value of each named parameter in its range (SI, or the unit in a qualified name such as
"radius_mm"), the point's gains held fixed (cell_mismatch=True: its whole controller), as
`roasweep roa --cell` does: r["cell"] (its ranges, x_L_certified_mm, x_H_certified_mm, the
proof; docs/certificates.md, "Whole parameter cells").
"""

_SIMULATE_DOC = """One trajectory, as `roasweep simulate` runs it: a Result with the JSON keys
of `roasweep simulate --json` and "t" (s, a NumPy array of n), "state" (n x dim, SI),
"state_names".

x0 is the initial displacement along the ROA' line (SI: x0=1e-3, or x0_mm=1.0);
sample_dt the sampling interval (s, default 1e-3); the other keywords are the settings
below (SI unless the name carries a unit), without the [analysis] ones.
"""


def _settings_doc(name, for_simulate):
    """The settings of model `name` as docstring lines (generated from the schema)."""
    lines = []
    for s in model(name)["settings"]:
        if for_simulate and not s.get("simulate", True):
            continue
        unit = s.get("unit") or ""
        if unit and s.get("si_per_unit", 1.0) != 1.0 and s["kind"] in ("real", "numbers"):
            key = f"{s['name']} (SI) or {s['qualified_key']} ({unit})"
        else:
            key = s["name"] + (f" ({unit})" if unit else "")
        default = s.get("default")
        where = f"; analysis {', '.join(s['analyses'])}" if s.get("analyses") else ""
        shown = "unset" if default is None else f"{default} {unit}" if unit and default[:1].isdigit() else default
        lines.append(f"    {key}: {s['help']} [default {shown}{where}]")
    return "\n".join(lines)


def _document():
    roa.__doc__ = _ROA_DOC
    simulate.__doc__ = _SIMULATE_DOC
    if _core is None:
        note = f"\n(The settings are listed once roasweep._core imports: {_core_error}.)\n"
        roa.__doc__ += note
        simulate.__doc__ += note
        return
    names = [m["name"] for m in models()]
    tail = f"\nOther models ({', '.join(n for n in names if n != 'pm_levitation')}): roasweep.model(NAME)['settings'].\n"
    roa.__doc__ += "\nSettings of pm_levitation (generated from the schema):\n" + _settings_doc(
        "pm_levitation", False) + "\n" + tail
    simulate.__doc__ += "\nSettings of pm_levitation (generated from the schema):\n" + _settings_doc(
        "pm_levitation", True) + "\n" + tail


_document()
