"""roasweep.models(): the model registry (models/registry.h) through roasweep._core.

Sources: the CLI's own views of the same registry, independent of the binding under test:
`roasweep roa --help` (every parameter's flag, help, unit, range and default) and its
messages for an unknown model; seed 000 section IV for the values pinned (S = 81.62 mm/s,
r = 0.5 mm); README ("beta optimised over [1e-10, 1e-2]").
"""
import re

import pytest

import roasweep
from conftest import cli


@pytest.fixture(scope="module")
def help_text():
    return cli("roa", "--help").stdout


@pytest.fixture(scope="module")
def registry():
    return {m["name"]: m for m in roasweep.models()}


def test_the_models_are_the_clis(registry, help_text):
    listed = re.search(r"--model TEXT=\S+\s+model: (.*)", help_text).group(1)
    assert list(registry) == [n.strip() for n in listed.split(",")]


def test_every_parameter_matches_roa_help(registry, help_text):
    # --help shows a flag shared by several models once, with the first model's text
    # (sweeps/cli_common.cpp): compare each flag with that first model's parameter.
    lines = help_text.splitlines()
    checked = 0
    seen = set()
    for m in registry.values():
        for p in m["parameters"]:
            if p["cli_flag"] in seen:
                continue
            seen.add(p["cli_flag"])
            line = next((l for l in lines if l.startswith("  " + p["cli_flag"] + " ")), None)
            assert line is not None, f"{m['name']}: {p['cli_flag']} not in roa --help"
            assert p["help"] in line
            if p["kind"] == "number":
                assert f"range {p['range']}" in line, line
                if p["default"] is not None:
                    assert f"default {p['default']:g}]" in line, line
            checked += 1
    assert checked >= 30


def test_pm_levitation_parameters_in_units_and_si(registry):
    pm = registry["pm_levitation"]
    params = {p["name"]: p for p in pm["parameters"]}
    s = params["slew_rate"]
    assert (s["unit"], s["si_unit"], s["config_key"], s["cli_flag"]) == (
        "mm/s", "m/s", "slew_rate_mm_per_s", "--slew-rate")
    assert s["si_per_unit"] == pytest.approx(1e-3, rel=1e-15)
    assert s["default"] == pytest.approx(81.62)          # seed 000 section IV
    assert s["min"] == 0 and s["min_exclusive"] and s["max"] == 1e5
    assert params["radius"]["default"] == pytest.approx(0.5)
    assert params["medium"]["kind"] == "text" and params["medium"]["default"] == "vacuum"
    assert params["viscosity"]["default"] is None       # unset: the medium's
    t = pm["tuning"]
    assert t["name"] == "beta"
    assert (t["search_min"], t["search_max"]) == (1e-10, 1e-2)
    assert pm["roa_defaults"]["tol_m"] == pytest.approx(1e-5)  # 0.01 mm, roa --help


def test_the_tuning_parameter_is_the_one_roa_json_reports(registry):
    import json
    for name in ("pm_levitation", "ce152"):
        t = registry[name]["tuning"]
        assert t is not None, name
        j = json.loads(cli("roa", "--model", name, "--json", f"--beta", t["fixed_default"],
                           "--tol-mm", 0.5, check=False).stdout)
        assert j["tuning_name"] == t["name"], name


def test_an_unknown_model_is_a_value_error_with_the_clis_message():
    r = cli("roa", "--model", "nope", check=False)
    assert r.returncode == 2
    with pytest.raises(ValueError) as e:
        roasweep.model("nope")
    assert isinstance(e.value, roasweep.InputError)
    assert str(e.value) in r.stderr
    assert str(e.value).startswith("unknown model 'nope' (known: pm_levitation, ")
