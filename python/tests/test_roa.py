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
needs_roa = pytest.mark.skipif(core is None or not hasattr(core, "roa_json"),
                               reason="roasweep._core.roa_json not bound in this build")
needs_simulate = pytest.mark.skipif(core is None or not hasattr(core, "simulate"),
                                    reason="roasweep._core.simulate not bound in this build")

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


def test_without_the_entry_points_roa_says_what_is_missing():
    if core is not None and hasattr(core, "roa_json"):
        pytest.skip("roa_json is bound")
    with pytest.raises((NotImplementedError, ImportError), match="roa"):
        roasweep.roa(medium="soybean_oil")


def test_keyword_arguments_become_the_text_a_config_holds():
    s = roasweep._settings(dict(model="em1d", radius_mm=0.3, beta=1e-6, slew_rate_mm_per_s=120,
                                early_stop=False, s=81.62 * 1e-3))
    assert s == {"model": "em1d", "radius_mm": "0.3", "beta": "1e-06", "slew_rate_mm_per_s": "120",
                 "early_stop": "false", "s": "0.08162000000000001"}  # repr: round-trips exactly
    # A list of numbers is a list setting's comma-separated text (scales, basin_low, ...).
    assert roasweep._settings(dict(scales=[1, 10.5, 1e-3])) == {"scales": "1,10.5,0.001"}
    with pytest.raises(TypeError, match="setting radius_mm: expected a number, bool, string or list of numbers"):
        roasweep._settings(dict(radius_mm={"r": 0.3}))
    with pytest.raises(TypeError, match="setting scales: expected"):
        roasweep._settings(dict(scales=[1, "a"]))


def test_roa_passes_text_settings_and_returns_the_json_as_a_dict(monkeypatch):
    seen = {}

    class FakeCore:  # stands in for the lead's roa_json: the wrapper's contract only
        @staticmethod
        def roa_json(settings):
            seen.update(settings)
            return '{"x_L_mm": 1.5, "status": "ok"}'

    monkeypatch.setattr(roasweep, "_core", FakeCore)
    assert roasweep.roa(medium="olive_oil", radius_mm=0.3) == {"x_L_mm": 1.5, "status": "ok"}
    assert seen == {"medium": "olive_oil", "radius_mm": "0.3"}
