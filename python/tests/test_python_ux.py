"""The package as Python users expect it (docs/python.md): one unit rule (SI unless the name
carries a unit), a result object with attributes and to_dict(), NumPy inputs, threads=,
docstrings generated from the schema, the models' state tables, a clear message when the
compiled module is missing.

Sources: `roasweep roa --json` with the same settings (the same evaluation: equal values;
the SI attributes are its millimetres / 1000), `roasweep schema --table states`.
"""
import json
import os
import subprocess
import sys

import numpy as np
import pytest

import roasweep
from conftest import cli

needs_core = pytest.mark.skipif(roasweep._core is None, reason="roasweep._core not built")


@needs_core
def test_si_keywords_equal_the_unit_qualified_ones_and_attributes_are_si():
    cli_json = json.loads(cli("roa", "--json", "--medium", "soybean_oil", "--beta", "1e-6", "--tol-mm", "0.05",
                              "--radius", "0.5").stdout)
    r = roasweep.roa(medium="soybean_oil", beta=np.float64(1e-6), tol=5e-5, radius=np.float64(0.5e-3))
    assert r["x_H_mm"] == cli_json["x_H_mm"] and r["x_L_mm"] == cli_json["x_L_mm"]
    assert r.x_H == pytest.approx(cli_json["x_H_mm"] * 1e-3, rel=1e-15)
    assert r.units["x_H"] == "m" and r.descriptions["x_H"]
    assert r.flags == ([] if cli_json["status"] == "ok" else cli_json["status"].split("+"))
    d = r.to_dict()
    assert type(d) is dict and d["x_H_mm"] == cli_json["x_H_mm"]
    with pytest.raises(AttributeError, match="did you mean 'x_H'"):
        r.x_HH


@needs_core
def test_an_si_value_out_of_range_says_how_it_was_read():
    with pytest.raises(ValueError, match=r"radius=0.5 is SI, read as radius_mm=500"):
        roasweep.roa(radius=0.5)


@needs_core
def test_threads_is_accepted_and_results_do_not_depend_on_it():
    kw = dict(medium="soybean_oil", beta=1e-6, tol_mm=0.05, analysis="slice", rays=8)
    one = roasweep.roa(**kw).to_dict()
    two = roasweep.roa(threads=np.int64(2), **kw).to_dict()
    for d in (one, two):
        d.pop("wall_time_s", None)
    assert one == two
    with pytest.raises(ValueError, match="threads"):
        roasweep.roa(threads=0)


@needs_core
def test_an_inapplicable_setting_is_refused_naming_where_it_applies():
    with pytest.raises(ValueError, match="rays applies only to analysis slice, not to analysis roa"):
        roasweep.roa(rays=8)
    with pytest.raises(ValueError, match="plane does not apply to simulate"):
        roasweep.simulate(x0_mm=1.0, plane="x,y")


@needs_core
def test_simulate_takes_x0_in_si_or_in_the_line_unit():
    a = roasweep.simulate(x0=1e-3, medium="soybean_oil", beta=1e-6, horizon=0.2, early_stop=False)
    b = roasweep.simulate(x0_mm=1.0, medium="soybean_oil", beta=1e-6, horizon=0.2, early_stop=False)
    np.testing.assert_array_equal(a["state"], b["state"])
    assert a.outcome == b["outcome"]


@needs_core
def test_models_list_the_states_of_the_schema():
    for m in roasweep.models():
        table = cli("schema", "--table", "states", "--model", m["name"]).stdout
        names = [line.split("|")[1].strip().strip("`") for line in table.splitlines()[2:]]
        assert [s["name"] for s in m["states"]] == names
        assert m["states"][1]["name"] == "v_x"  # one name per quantity across models
    ce = roasweep.model("ce152")
    assert ce["states"][1]["aliases"] == ["v"]


@needs_core
def test_docstrings_are_generated_from_the_schema():
    doc = roasweep.roa.__doc__
    assert "NotImplementedError" not in doc and "issue" not in doc.lower()
    for s in roasweep.model("pm_levitation")["settings"]:
        assert s["name"] in doc
    assert "rays" not in roasweep.simulate.__doc__.split("generated from the schema")[1]


def test_a_missing_compiled_module_says_what_to_build(tmp_path):
    pkg = tmp_path / "roasweep"
    pkg.mkdir()
    src = os.path.dirname(roasweep.__file__)
    for name in os.listdir(src):  # every pure-Python module of the package, not the extension
        if name.endswith(".py"):
            (pkg / name).write_text(open(os.path.join(src, name)).read())
    code = "import roasweep\ntry:\n    roasweep.models()\nexcept ImportError as e:\n    print(e)\n"
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       env={**os.environ, "PYTHONPATH": str(tmp_path)})
    assert p.returncode == 0, p.stderr
    assert "is not built" in p.stdout and "roasweep_python_core" in p.stdout, p.stdout
    assert "circular import" not in p.stdout
