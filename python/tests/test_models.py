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
    listed = re.search(r"--model NAME\s+the system: (.*?); --help", help_text).group(1)
    assert list(registry) == [n.strip() for n in listed.split(",")]


def test_every_setting_matches_roa_help(registry):
    # --help lists the flags of the model --model names (sweeps/cli/cli_common.cpp), each with
    # "[unit; range; default]" from the settings schema: compare every model's settings.
    checked = 0
    for m in registry.values():
        lines = cli("roa", "--model", m["name"], "--help").stdout.splitlines()
        for s in m["settings"]:
            at = next((i for i, l in enumerate(lines) if l.startswith("  " + s["cli_flag"] + " ")), None)
            if s["sweep_only"]:  # a sweep config's setting (certify_cells): roa does not list it
                assert at is None, f"{m['name']}: {s['cli_flag']} in roa --help"
                continue
            assert at is not None, f"{m['name']}: {s['cli_flag']} not in roa --help"
            # CLI11 puts the help on the next line when the flag's column is full.
            line = " ".join(l.strip() for l in lines[at:at + 2] if l.startswith("  " + s["cli_flag"]) or
                            not l.lstrip().startswith("-"))
            assert s["help"] in line
            if "range" in s:
                lo_hi = s["range"][: len(s["range"]) - len(s["unit"])].strip() if s["unit"] else s["range"]
                assert lo_hi in line, (lo_hi, line)
            if s["default"] is not None:
                assert f"default {s['default']}]" in line, line
            checked += 1
    assert checked >= 100


def test_pm_levitation_parameters_in_units_and_si(registry):
    pm = registry["pm_levitation"]
    params = {p["name"]: p for p in pm["parameters"]}
    s = params["slew_rate"]
    assert (s["unit"], s["si_unit"], s["config_key"], s["cli_flag"]) == (
        "mm/s", "m/s", "slew_rate", "--slew-rate")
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
        j = json.loads(cli("roa", "--model", name, "--json", "--" + t["name"], t["fixed_default"],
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
