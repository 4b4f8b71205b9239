"""roasweep.design and roasweep.require against the CLI (docs/design.md).

Source: `roasweep design --json` / `roasweep require --json` with the same settings (the same
evaluation: equal values), and the replay: roa(gains=...) with the design's gains gives the
design's ROA' exactly.
"""
import json

import pytest

import roasweep
from conftest import cli

core = roasweep._core
needs_design = pytest.mark.skipif(core is None or not hasattr(core, "design_json"),
                                  reason="roasweep._core.design_json not in this build")

# A small design (16 Halton points, coarse compass steps) keeps the test short.
SMALL = dict(global_points=16, min_step=0.05)
SMALL_FLAGS = ["--global-points", "16", "--min-step", "0.05"]


def _strip(d):
    for k in ("wall_s", "wall_time_s", "threads"):
        d.pop(k, None)
    for k in ("tuned", "design"):
        if k in d:
            d[k].pop("wall_time_s", None)
    return d


@needs_design
def test_design_agrees_with_the_cli_and_replays():
    ours = roasweep.design(medium="soybean_oil", **SMALL)
    theirs = json.loads(cli("design", "--json", "--medium", "soybean_oil", *SMALL_FLAGS).stdout)
    assert ours["gains"] == theirs["gains"]
    assert ours["history"] == theirs["history"]
    assert ours["design"]["x_L_mm"] == theirs["design"]["x_L_mm"]
    assert ours["design"]["P_mm"] >= ours["tuned"]["P_mm"]
    # The printed replay line is a command the CLI accepts (values such as soybean_oil as given).
    assert "--medium soybean_oil" in ours["replay"]
    replayed = json.loads(cli(*ours["replay"].split()[1:], "--json").stdout)
    assert replayed["x_L_mm"] == ours["design"]["x_L_mm"]
    replay = roasweep.roa(medium="soybean_oil", gains=ours["gains"])
    assert replay["x_L_mm"] == ours["design"]["x_L_mm"]
    assert replay["x_H_mm"] == ours["design"]["x_H_mm"]


@needs_design
def test_require_agrees_with_the_cli():
    ours = roasweep.require("slew_rate", (2.5, 2.5), (20, 120), medium="soybean_oil", param_tol=1)
    theirs = json.loads(cli("require", "--json", "--medium", "soybean_oil", "--param", "slew_rate", "--need",
                            "2.5,2.5", "--from", "20", "--to", "120", "--param-tol", "1").stdout)
    assert ours["found"] and ours["value"] == theirs["value"]
    assert ours["trials"] == theirs["trials"]


@needs_design
def test_require_bad_parameter_is_a_value_error():
    with pytest.raises(ValueError, match="not a numeric parameter"):
        roasweep.require("medium", 1, (1, 2))


@needs_design
def test_roa_with_tuning_design_gives_the_designed_point_and_its_gains_replay():
    # roa(tuning="design") is the CLI's `roa --tuning design` (same JSON), never worse than
    # the tuned controller, and its gain_* keys given back as gains reproduce its ROA'.
    kw = dict(model="em1d", v_min=0, v_max=12, tuning="design", design_global_points=8, design_max_evaluations=60)
    ours = roasweep.roa(**kw)
    flags = [a for k, v in kw.items() for a in ("--" + k.replace("_", "-"), str(v))]
    theirs = json.loads(cli("roa", "--json", *flags).stdout)
    assert ours["gain_lead_gain"] == theirs["gain_lead_gain"] and ours["P_mm"] == theirs["P_mm"]
    assert ours["P_mm"] >= ours["tuned_P_mm"]
    assert ours["check_agrees"] is True
    gains = [ours["gain_lead_gain"], ours["gain_lead_zero"], ours["gain_lead_pole"]]
    replay = roasweep.roa(model="em1d", v_min=0, v_max=12, gains=gains)
    assert replay["x_L_mm"] == ours["x_L_mm"]
    assert replay["x_H_mm"] == ours["x_H_mm"]


@needs_design
def test_design_for_the_certified_interval_agrees_with_the_cli():
    # objective="certified" is `design --objective certified` (same JSON): the objective
    # block says it is a proven lower bound, never below the tuned controller's.
    kw = dict(global_points=8, max_evaluations=40)
    ours = roasweep.design(medium="vacuum", objective="certified", **kw)
    theirs = json.loads(cli("design", "--json", "--medium", "vacuum", "--objective", "certified",
                            "--global-points", "8", "--max-evaluations", "40").stdout)
    assert ours["objective"]["name"] == "certified" and ours["objective"]["is"] == "lower_bound"
    assert ours["objective"] == theirs["objective"]
    assert ours["history"] == theirs["history"]
    assert ours["objective"]["design"] >= ours["objective"]["tuned"] > 0
    with pytest.raises(ValueError, match="not one of"):
        roasweep.design(medium="vacuum", objective="area")


@needs_design
def test_design_for_an_analysis_objective_takes_its_settings_without_analysis():
    # objective="basin_fraction" makes the default analysis basin_fraction, so basin_samples
    # applies without analysis= (as `design --objective basin_fraction --basin-samples 50`:
    # same JSON); the replay line carries the implied --analysis.
    kw = dict(global_points=2, max_evaluations=6)
    ours = roasweep.design(medium="vacuum", objective="basin_fraction", basin_samples=50, **kw)
    theirs = json.loads(cli("design", "--json", "--medium", "vacuum", "--objective", "basin_fraction",
                            "--basin-samples", "50", "--global-points", "2", "--max-evaluations", "6").stdout)
    assert ours["objective"]["name"] == "basin_fraction"
    assert ours["objective"] == theirs["objective"]
    assert ours["history"] == theirs["history"]
    assert 0 < ours["objective"]["design"] <= 1
    assert "--analysis basin_fraction" in ours["replay"] and "--analysis basin_fraction" in theirs["replay"]
