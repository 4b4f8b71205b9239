"""roasweep from Python: regions of attraction ROA' = [-x_L, x_H] of magnetic-levitation
control systems, and sweeps of them (docs/python.md).

    import roasweep
    ds = roasweep.open_results("results/fig5.h5")       # an xarray.Dataset
    ds.x_L.sel(medium="corn_syrup", slew_rate=0.04)      # metres; axes in SI
    roasweep.models()                                    # parameters, units, ranges, defaults

Pure Python (NumPy, h5py, xarray): open_results. Compiled (roasweep._core, pybind11; built
into the build tree by CMake with ROASWEEP_PYTHON=ON): models(), and roa() / simulate()
once the C++ entry points exist. Bad input raises InputError, a ValueError whose message is
the CLI's.

Use Debian's /usr/bin/python3 with PYTHONPATH=<build>/python (e.g. build/release/python).
"""
import json as _json

from ._region import open_region
from ._results import open_results

try:
    from . import _core
except ImportError as _e:  # the pure-Python parts work without the extension
    _core = None
    _core_error = _e

__all__ = ["open_results", "open_region", "models", "model", "roa", "simulate", "design", "require",
           "InputError"]


def _need_core(what):
    if _core is None:
        raise ImportError(
            f"roasweep.{what} needs the compiled module roasweep._core, which did not import "
            f"({_core_error}); build it with CMake (ROASWEEP_PYTHON=ON) and put "
            "<build>/python on PYTHONPATH")
    return _core


if _core is not None:
    InputError = _core.InputError
    __version__ = _core.version
else:
    class InputError(ValueError):
        """Bad input (a value out of range, an unknown name): the CLI's one-line message."""

    __version__ = "unknown"


def models():
    """Every registered model as a dict: name, summary, source, parameters (a list of dicts:
    name, kind "number"/"text", unit (what configs and keyword arguments use), si_unit,
    si_per_unit, default (in unit; None if unset), min, max (None: unbounded),
    min_exclusive, range (text), config_key, cli_flag, help, sweepable), tuning (name,
    help, search_min, search_max, fixed_default, exclusive_min; None for a model without
    a tuning parameter) and roa_defaults (scan_step_m, scan_max_m, tol_m)."""
    return _need_core("models").models()


def model(name):
    """One model, as in models(); InputError (a ValueError) naming the known models if
    `name` is unknown."""
    return _need_core("model").model(name)


def _setting_text(key, value):
    """A keyword argument as the text a config file or flag would hold."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)  # shortest text that reads back as the same double
    if isinstance(value, str):
        return value
    if isinstance(value, (list, tuple)) and value and all(
            isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
        return ",".join(repr(v) for v in value)  # a list setting (scales, basin_low, ...)
    raise TypeError(f"roasweep: setting {key}: expected a number, bool, string or list of numbers, "
                    f"got {type(value).__name__}")


def _settings(kwargs):
    return {k: _setting_text(k, v) for k, v in kwargs.items()}


def roa(**settings):
    """ROA' of one configuration, as `roasweep roa --json` prints it: a dict with the same
    keys and units (x_L_mm, x_H_mm, P_mm, d_mm, beta, status, ...).

    Keyword arguments are settings by their config names with the unit in the name, e.g.
    roa(model="pm_levitation", medium="olive_oil", radius_mm=0.3, beta=1e-6);
    beta omitted: optimised. The GIL is released while it runs.

    NEEDS the C++ entry point roa_json (issue 11, part 2: provided with the schema rewrite
    of sweeps/); until then this raises NotImplementedError."""
    core = _need_core("roa")
    if not hasattr(core, "roa_json"):
        raise NotImplementedError(
            "roasweep.roa: this build's roasweep._core has no roa_json yet (issue 11, part 2)")
    return _json.loads(core.roa_json(_settings(settings)))


def design(**settings):
    """The controller of one configuration designed for the largest P = min(x_L, x_H) under
    the settling constraint, as `roasweep design --json` prints it (docs/design.md): "tuned"
    and "design" (each as roa()), "gains" (give them back as roa(gains=...) to replay the
    design exactly), "design_space", "history". Besides the settings of roa(), the design
    options global_points, step, min_step, max_evaluations, threads. GIL released."""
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
    """One trajectory, as `roasweep simulate --json` reports it, plus its time series:
    a dict with the JSON keys and "t" (s, a NumPy array of n) and "state" (n x dim, SI),
    "state_names".

    NEEDS the C++ entry point simulate (issue 11, part 2); until then this raises
    NotImplementedError."""
    core = _need_core("simulate")
    if not hasattr(core, "simulate"):
        raise NotImplementedError(
            "roasweep.simulate: this build's roasweep._core has no simulate yet (issue 11, part 2)")
    import numpy as np

    text, t, names, states = core.simulate(_settings(settings))
    out = _json.loads(text)
    out["t"] = np.asarray(t)
    out["state_names"] = list(names)
    out["state"] = np.asarray(states).reshape(len(out["t"]), len(names))
    return out
