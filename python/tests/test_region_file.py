"""roasweep.open_region, roasweep.roa(analysis=...) and roasweep.simulate(state=...) against
the CLI.

Sources: `roasweep slice --json` of the same settings (the same evaluation: equal values),
and the region file `roasweep slice -o` writes (h5py reads the same datasets).
"""
import json

import h5py
import numpy as np
import pytest

import roasweep
from conftest import cli

core = roasweep._core
needs_core = pytest.mark.skipif(core is None, reason="roasweep._core not built")

POINT = ["--medium", "vacuum", "--beta", "1e-6", "--rays", "8", "--threads", "2"]


def test_open_region_reads_rays_limits_and_units(tmp_path):
    out = tmp_path / "s.h5"
    cli("slice", *POINT, "-o", out)
    r = roasweep.open_region(out)
    assert r.analyses == ["slice"]
    with h5py.File(out, "r") as f:
        np.testing.assert_array_equal(r.slice["radius"], f["slice/radius"][()])
        assert r.slice.attrs["area_kind"] == f["slice"].attrs["area_kind"]
    assert r.slice.units("boundary_a") == "m"
    assert r.slice.units("radius") == "1"
    assert len(r.slice["limited"]) == 8
    assert r.slice.attrs["area_kind"] == ("lower_bound" if r.slice["limited"].any() else "boundary")
    assert r.attrs["settings"].startswith("roasweep slice --model pm_levitation")
    assert list(r.state["names"]) == ["x", "v_x", "y", "v_y"]
    ds = r.to_xarray("slice")
    assert ds["radius"].dims == ("ray",)
    assert ds["boundary_a"].attrs["units"] == "m"


def test_open_region_refuses_a_results_file(tmp_path):
    path = tmp_path / "not_region.h5"
    with h5py.File(path, "w") as f:
        f.attrs["format"] = "roasweep-results"
    with pytest.raises(ValueError, match="open_results"):
        roasweep.open_region(path)


@needs_core
def test_roa_with_an_analysis_returns_the_rays_of_slice_json():
    got = roasweep.roa(model="pm_levitation", medium="vacuum", beta=1e-6, analysis="slice", rays=8)
    want = json.loads(cli("slice", *POINT, "--json").stdout)
    assert got["slice"]["radius"] == want["slice"]["radius"]
    assert got["slice"]["outcome"] == want["slice"]["outcome"]
    assert got["slice"]["limited"] == want["slice"]["limited"]
    assert got["slice"]["boundary_x_mm"] == want["slice"]["boundary_x_mm"]


@needs_core
def test_simulate_replays_a_state():
    got = roasweep.simulate(model="pm_levitation", medium="vacuum", beta=1e-6, state="x=1,v_x=-5")
    assert got["initial_state"]["x_mm"] == 1.0
    assert got["initial_state"]["v_x_mm_per_s"] == -5.0
    np.testing.assert_allclose(got["state"][0], [1e-3, -5e-3, 0.0, 0.0], atol=1e-12)
    want = json.loads(cli("simulate", "--medium", "vacuum", "--beta", "1e-6", "--state", "x=1,v_x=-5",
                          "--json").stdout)
    assert got["outcome"] == want["outcome"]
    assert got["final_state"] == want["final_state"]
    with pytest.raises(roasweep.InputError, match="did you mean 'v_x'"):
        roasweep.simulate(model="pm_levitation", medium="vacuum", beta=1e-6, state="vx=1")
