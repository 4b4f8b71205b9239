"""roasweep.roa and roasweep.simulate against the CLI.

Source: `roasweep roa --json` / `roasweep simulate --json` with the same settings (the same
evaluation: equal values). The GIL test checks that another Python thread runs while roa()
computes (no timing threshold: with the GIL held it could not run at all).
"""
import json

import pytest

import roasweep
from conftest import cli

core = roasweep._core
needs_roa = pytest.mark.skipif(core is None, reason="roasweep._core not built")
needs_simulate = needs_roa

# (keyword arguments of roasweep.roa, the same as CLI flags)
CASES = [
    (dict(model="pm_levitation", medium="soybean_oil", beta=1e-6, tol_mm=0.05),
     ["--medium", "soybean_oil", "--beta", "1e-06", "--tol-mm", "0.05"]),
    (dict(model="pm_levitation", medium="olive_oil", radius_mm=0.3, slew_rate_mm_per_s=120, beta=1e-6,
          tol_mm=0.05),
     ["--medium", "olive_oil", "--radius", "0.3", "--slew-rate", "120", "--beta", "1e-06", "--tol-mm", "0.05"]),
    (dict(model="em1d", tol_mm=0.05), ["--model", "em1d", "--tol-mm", "0.05"]),
]


@needs_roa
@pytest.mark.parametrize("kwargs,flags", CASES)
def test_roa_agrees_with_the_clis_json(kwargs, flags):
    ours = roasweep.roa(**kwargs)
    theirs = json.loads(cli("roa", "--json", *flags).stdout)
    ours.pop("wall_time_s", None)
    theirs.pop("wall_time_s", None)
    assert ours == theirs


@needs_roa
@pytest.mark.parametrize("kwargs,flags", [
    (dict(radius_mm=-1), ["--radius", "-1"]),
    (dict(medium="honey"), ["--medium", "honey"]),
    (dict(beta=0), ["--beta", "0"]),
])
def test_a_bad_value_raises_value_error_with_the_clis_message(kwargs, flags):
    r = cli("roa", *flags, check=False)
    assert r.returncode == 2
    with pytest.raises(ValueError) as e:
        roasweep.roa(**kwargs)
    # The same message; each interface names the value its own way (the flag, the keyword).
    key, flag, msg = next(iter(kwargs)), flags[0], str(e.value)
    if msg.startswith(key + " "):
        assert msg[len(key):] in r.stderr.replace(flag, "", 1), (msg, r.stderr)
    else:
        assert msg in r.stderr, (msg, r.stderr)


@needs_simulate
def test_simulate_returns_the_time_series():
    out = roasweep.simulate(x0_mm=1.0, medium="soybean_oil", beta=1e-6)
    theirs = json.loads(cli("simulate", "--json", "--x0", "1.0", "--medium", "soybean_oil",
                            "--beta", "1e-6").stdout)
    assert out["outcome"] == theirs["outcome"]
    assert out["state"].shape == (len(out["t"]), len(out["state_names"]))
    assert out["t"][0] == 0.0


@needs_simulate
def test_simulate_samples_the_trajectory_the_cli_writes(tmp_path):
    out = roasweep.simulate(x0_mm=1.0, medium="soybean_oil", beta=1e-6, sample_dt=0.01, horizon=0.5,
                            early_stop=False)
    csv = tmp_path / "t.csv"
    cli("simulate", "--x0", "1.0", "--medium", "soybean_oil", "--beta", "1e-6", "--sample-dt", "0.01",
        "--horizon", "0.5", "--no-early-stop", "--out", csv)
    import numpy as np
    rows = np.loadtxt(csv, delimiter=",", skiprows=1)
    np.testing.assert_allclose(out["t"], rows[:, 0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(out["state"], rows[:, 1:1 + len(out["state_names"])], rtol=1e-10, atol=1e-15)


@needs_roa
def test_another_python_thread_runs_while_roa_computes():
    """The GIL is released inside roa(): a spinning Python thread keeps counting during the
    call. With the GIL held it could count only in the switch intervals around the call
    (<= ~2 ms of a ~0.2 s call); released, for a large share of it even on one free core.
    The threshold is a tenth of the spinner's own rate (measured alone, just before) over
    the call's duration: a ratio within one run, not an absolute time."""
    import sys
    import threading
    import time
    old = sys.getswitchinterval()
    sys.setswitchinterval(0.001)
    try:
        n, t0 = 0, time.perf_counter()
        while time.perf_counter() - t0 < 0.05:
            n += 1
        rate = n / (time.perf_counter() - t0)  # spins per second, alone
        go, done = threading.Event(), threading.Event()
        ticks = [0]

        def spin():
            go.wait()
            while not done.is_set():
                ticks[0] += 1

        th = threading.Thread(target=spin)
        th.start()
        go.set()
        start_ticks, start = ticks[0], time.perf_counter()
        roasweep.roa(medium="corn_syrup")  # beta optimised, BDF: ~0.2 s in C++
        call_s = time.perf_counter() - start
        during = ticks[0] - start_ticks
        done.set()
        th.join()
    finally:
        sys.setswitchinterval(old)
    assert call_s > 0.02, call_s  # long enough to tell the two cases apart
    assert during > 0.1 * rate * call_s, (during, rate, call_s)


@needs_roa
def test_a_bad_keyword_gets_did_you_mean():
    with pytest.raises(ValueError, match="did you mean 'slew_rate'"):
        roasweep.roa(slewrate=100)


def test_keyword_arguments_become_the_text_a_config_holds():
    s = roasweep._settings(dict(model="em1d", radius_mm=0.3, beta=1e-6, slew_rate_mm_per_s=120,
                                early_stop=False, s=81.62 * 1e-3))
    assert s == {"model": "em1d", "radius_mm": "0.3", "beta": "1e-06", "slew_rate_mm_per_s": "120",
                 "early_stop": "false", "s": "0.08162000000000001"}  # repr: round-trips exactly
    # NumPy scalars, arrays and tuples as Python numbers and lists.
    import numpy as np
    assert roasweep._settings(dict(rays=np.int64(8), tol_mm=np.float64(0.05), scales=np.array([1.0, 10.0]),
                                   basin_low=(1, 2), early_stop=np.bool_(False))) == {
        "rays": "8", "tol_mm": "0.05", "scales": "1.0,10.0", "basin_low": "1,2", "early_stop": "false"}
    # A list of numbers is a list setting's comma-separated text (scales, basin_low, ...).
    assert roasweep._settings(dict(scales=[1, 10.5, 1e-3])) == {"scales": "1,10.5,0.001"}
    with pytest.raises(TypeError, match="setting radius_mm: expected a number, bool, string or list of numbers"):
        roasweep._settings(dict(radius_mm={"r": 0.3}))
    with pytest.raises(TypeError, match="setting scales: expected"):
        roasweep._settings(dict(scales=[1, "a"]))


def test_roa_passes_text_settings_and_returns_the_json_as_a_dict(monkeypatch):
    seen = {}

    class FakeCore:  # stands in for roasweep._core: the wrapper's contract only
        @staticmethod
        def model(name):
            return {"settings": [{"name": "radius", "unit": "mm", "si_per_unit": 1e-3, "kind": "real",
                                  "qualified_key": "radius_mm"}]}

        @staticmethod
        def roa_json(settings):
            seen.update(settings)
            return '{"x_L_mm": 1.5, "status": "ok"}'

        @staticmethod
        def result_columns(settings):
            return ('[{"key": "x_L_mm", "group": "", "name": "x_L", "unit": "m", "display_unit": "mm", '
                    '"display_per_si": 1000.0, "description": "low side"}]')

    monkeypatch.setattr(roasweep, "_core", FakeCore)
    r = roasweep.roa(medium="olive_oil", radius_mm=0.3)
    assert r == {"x_L_mm": 1.5, "status": "ok"} and r.x_L == 1.5e-3 and r.flags == []
    assert seen == {"medium": "olive_oil", "radius_mm": "0.3"}
    seen.clear()
    roasweep.roa(radius=0.3e-3)  # SI: the schema's unit-qualified key in its unit
    assert seen == {"radius_mm": "0.3"}


@needs_roa
def test_roa_cell_equals_the_cli_and_is_within_the_point_certificate():
    # Source: `roasweep roa --cell` with the same settings (the same proof: equal values), and
    # the point's own certified interval, which a cell containing the point cannot exceed.
    r = roasweep.roa(medium="soybean_oil", beta=1e-6, cell={"slew_rate": (0.06, 0.08162)})
    out = json.loads(cli("roa", "--medium", "soybean_oil", "--beta", "1e-06", "--json",
                         "--cell", "slew_rate=60:81.62").stdout)
    same = ("controller", "x_L_certified_mm", "x_H_certified_mm", "proof", "pieces", "boxes")
    assert {k: r["cell"][k] for k in same} == {k: out["cell"][k] for k in same}
    (rng,) = r["cell"]["ranges"]  # SI 0.08162 m/s read back in mm/s: equal up to the conversion
    assert (rng["name"], rng["unit"]) == ("slew_rate", "mm/s")
    assert rng["lo"] == pytest.approx(60.0, rel=1e-14) and rng["hi"] == pytest.approx(81.62, rel=1e-14)
    assert 0 < r["cell"]["x_L_certified_mm"] <= r["x_L_certified_mm"]
    assert 0 < r["cell"]["x_H_certified_mm"] <= r["x_H_certified_mm"]
    # a unit-qualified name takes its unit
    r2 = roasweep.roa(medium="soybean_oil", beta=1e-6, cell={"slew_rate_mm_per_s": (60, 81.62)})
    assert r2["cell"]["x_L_certified_mm"] == r["cell"]["x_L_certified_mm"]


@needs_roa
def test_roa_cell_with_certify_corner_is_extended():
    # Source: the same cell without the options (its ellipsoids alone), which the extension can
    # only grow, and the proof text naming the method (docs/certificates.md, "Cells extended by
    # the corner model"; measured [-0.467, 0.500] -> [-0.631, 0.676] mm).
    kw = dict(medium="vacuum", slew_rate=0.08, beta=1e-6, cell={"slew_rate": (0.0799, 0.08)})
    plain = roasweep.roa(**kw)
    ext = roasweep.roa(**kw, certify_corner=True, certify_extend=3000)
    assert "the corner model" in ext["cell"]["proof"]
    assert "corner model" not in plain["cell"]["proof"]
    assert ext["cell"]["x_L_certified_mm"] > 1.2 * plain["cell"]["x_L_certified_mm"]
    assert ext["cell"]["x_H_certified_mm"] > 1.2 * plain["cell"]["x_H_certified_mm"]


@needs_roa
def test_roa_cell_refusals_are_input_errors():
    with pytest.raises(roasweep.InputError, match="does not contain the point's value"):
        roasweep.roa(medium="soybean_oil", beta=1e-6, cell={"slew_rate": (0.01, 0.05)})
    with pytest.raises(roasweep.InputError, match="unknown parameter"):
        roasweep.roa(medium="soybean_oil", beta=1e-6, cell={"viscositee": (0.01, 0.05)})
    with pytest.raises(roasweep.InputError, match="a pair"):
        roasweep.roa(medium="soybean_oil", beta=1e-6, cell={"viscosity": 0.02})
    # certify_cells is a sweep's (cells between adjacent axis values): one point gives its cell.
    with pytest.raises(roasweep.InputError, match="certify_cells applies only to sweeps"):
        roasweep.roa(medium="soybean_oil", beta=1e-6, certify_cells=True)
