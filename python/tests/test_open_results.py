"""roasweep.open_results and the HDF5 dimension scales of results format version 2, read by
xarray (h5netcdf engine) and h5py.

Sources: the values come from the roasweep CLI itself, independently of the reader under
test: `roasweep roa --json` at a point of the sweep (the same evaluation; the file holds SI
metres, the JSON millimetres, so they agree to the rounding of the factor 1e3: 1e-12 mm),
and the version-1 fixture tests/fixtures/v1_small*.h5 (written by the format-version-1
writer, main a60e685). Sweeps are small (beta fixed, bisection tolerance 0.05 mm): about a
second of CPU in all.
"""
import h5py
import numpy as np
import pytest
import xarray as xr

import roasweep
from conftest import FIXTURES, SOURCE_DIR, cli, run_sweep

# The six-point sweep of the reduced regression test (media x slew rates, beta fixed).
GRID = (SOURCE_DIR / "tests" / "baselines" / "ctest_small.toml").read_text()

ZIP = """[model]
medium = "olive_oil"
[controller]
beta = 1e-6
[roa]
tol_mm = 0.05
[sweep]
mode = "zip"
[[sweep.axis]]
key = "radius_mm"
values = [0.3, 0.5, 0.8]
[[sweep.axis]]
key = "slew_rate_mm_per_s"
values = [60, 120, 160]
"""

# A swept beta next to the per-point quantity /results/beta (outputs/results_file.h).
BETA = """[model]
medium = "soybean_oil"
[roa]
tol_mm = 0.05
[sweep]
mode = "grid"
[[sweep.axis]]
key = "beta"
values = [1e-7, 1e-5]
"""


@pytest.fixture(scope="module")
def grid(tmp_path_factory):
    return run_sweep(tmp_path_factory.mktemp("grid"), "grid", GRID)


def roa_json(medium, slew_rate_mm_per_s):
    import json
    r = cli("roa", "--json", "--medium", medium, "--slew-rate", slew_rate_mm_per_s,
            "--radius", 0.5, "--beta", "1e-6", "--tol-mm", 0.05)
    return json.loads(r.stdout)


@pytest.mark.parametrize("medium,slew_mm_s", [("soybean_oil", 40), ("vacuum", 160), ("soybean_oil", 81.62)])
def test_sel_by_medium_and_slew_rate_equals_roa_json(grid, medium, slew_mm_s):
    ds = roasweep.open_results(grid)
    at = ds.sel(medium=medium)
    if slew_mm_s == 81.62:
        # 81.62 mm/s in SI is the double nearest 81.62 x 1e-3 (not the literal 0.08162).
        at = at.sel(slew_rate=0.08162, method="nearest", tolerance=1e-12)
    else:
        at = at.sel(slew_rate=slew_mm_s / 1000)
    j = roa_json(medium, slew_mm_s)
    assert float(at.x_L) * 1e3 == pytest.approx(j["x_L_mm"], abs=1e-12)
    assert float(at.x_H) * 1e3 == pytest.approx(j["x_H_mm"], abs=1e-12)
    assert int(at.simulations) == j["simulations"]
    assert float(at.slew_rate) == pytest.approx(slew_mm_s * 1e-3, rel=1e-15)


def test_h5py_dims_show_the_axes(grid):
    with h5py.File(grid, "r") as f:
        media = list(f["axes/medium"].asstr()[()])
        slew = f["axes/slew_rate"][()]
        n = 0
        for group in ("results", "derived"):
            for name, d in f[group].items():
                if d.id in (f["axes/medium"].id, f["axes/slew_rate"].id):
                    continue  # the axes themselves, linked into the group
                assert [dim.label for dim in d.dims] == ["medium", "slew_rate"], f"{group}/{name}"
                assert list(d.dims[0][0].asstr()[()]) == media
                assert np.array_equal(d.dims[1][0][()], slew)
                n += 1
        assert n >= 20
        assert f["axes/slew_rate"].attrs["units"] == "m/s"
        assert f["axes/slew_rate"].attrs["long_name"]


def test_plain_xarray_h5netcdf_sees_labelled_coordinates(grid):
    res = xr.open_dataset(grid, engine="h5netcdf", group="results")
    der = xr.open_dataset(grid, engine="h5netcdf", group="derived")
    ours = roasweep.open_results(grid)
    assert res.x_L.dims == ("medium", "slew_rate")
    assert list(res.medium.values) == ["vacuum", "soybean_oil"]
    assert res.slew_rate.attrs["units"] == "m/s"
    assert float(res.x_L.sel(medium="soybean_oil", slew_rate=0.16)) == float(
        ours.x_L.sel(medium="soybean_oil", slew_rate=0.16))
    assert der.d.dims == ("medium", "slew_rate")
    np.testing.assert_array_equal(der.sigma.values, ours.sigma.values)


def test_open_results_units_attributes_and_provenance(grid):
    ds = roasweep.open_results(grid)
    assert ds.x_L.dims == ("medium", "slew_rate")
    assert ds.medium.dtype == object and list(ds.medium.values) == ["vacuum", "soybean_oil"]
    np.testing.assert_allclose(ds.slew_rate.values, [0.04, 0.08162, 0.16], rtol=1e-15)
    assert ds.slew_rate.attrs["units"] == "m/s"
    assert ds.slew_rate.attrs["config_key"] == "slew_rate"
    assert ds.x_L.attrs["units"] == "m" and ds.x_L.attrs["description"]
    assert ds.x_L.attrs["hdf5_path"] == "/results/x_L"
    assert ds.d.attrs["hdf5_path"] == "/derived/d" and ds.d.attrs["units"] == "m"
    assert "settling_infeasible" in ds.status.attrs["legend"]
    assert ds.message.dtype == object
    assert ds.attrs["format_version"] == 2
    assert ds.attrs["model"] == "pm_levitation"
    assert "[[sweep.axis]]" in ds.attrs["config"]
    assert ds.attrs["model.radius"] == pytest.approx(5e-4)
    with h5py.File(grid, "r") as f:
        names = {n for g in ("results", "derived") for n in f[g]} - {"medium", "slew_rate"}
    assert set(ds.data_vars) == names


def test_a_version_1_file_opens_like_its_version_2_merge(tmp_path):
    v1 = roasweep.open_results(FIXTURES / "v1_small.h5")
    assert v1.attrs["format_version"] == 1
    merged = tmp_path / "merged.h5"
    cli("merge", merged, FIXTURES / "v1_small_shard0of2.h5", FIXTURES / "v1_small_shard1of2.h5")
    v2 = roasweep.open_results(merged)
    assert v2.attrs["format_version"] == 2
    assert v1.x_L.dims == v2.x_L.dims == ("medium", "slew_rate")
    for c in ("medium", "slew_rate"):
        assert list(v1[c].values) == list(v2[c].values)
    assert set(v1.data_vars) == set(v2.data_vars)
    for name in v1.data_vars:
        if name != "wall_time":  # a measurement of each run
            xr.testing.assert_equal(v1[name], v2[name])  # values (NaN = NaN), dims, coordinates
            assert v1[name].attrs["units"] == v2[name].attrs["units"]
    assert "long_name" not in v1.x_L.attrs and v2.x_L.attrs["long_name"]  # new in version 2
    # And the selection of the acceptance test works on version 1 alike.
    assert float(v1.x_L.sel(medium="soybean_oil", slew_rate=0.04)) == float(
        v2.x_L.sel(medium="soybean_oil", slew_rate=0.04))


def test_zip_sweep_has_one_dimension_and_auxiliary_coordinates(tmp_path):
    path = run_sweep(tmp_path, "zip", ZIP)
    ds = roasweep.open_results(path)
    assert ds.x_L.dims == ("radius",)
    np.testing.assert_allclose(ds.radius.values, [3e-4, 5e-4, 8e-4], rtol=1e-15)
    assert ds.slew_rate.dims == ("radius",)
    np.testing.assert_allclose(ds.slew_rate.values, [0.06, 0.12, 0.16], rtol=1e-15)
    # the same through plain xarray: the `coordinates` attribute makes slew_rate a coordinate
    res = xr.open_dataset(path, engine="h5netcdf", group="results")
    assert "slew_rate" in res.x_L.coords and res.x_L.dims == ("radius",)
    np.testing.assert_array_equal(res.x_L.values, ds.x_L.values)
    with h5py.File(path, "r") as f:
        assert f["results/x_L"].dims[0].label == "radius"
        assert f["results/x_L"].attrs["coordinates"] == "slew_rate"


def test_a_shard_runs_over_point_index_with_the_axes_per_point(grid, tmp_path):
    whole = roasweep.open_results(grid)
    cfg = tmp_path / "grid.toml"
    cfg.write_text(GRID)
    out = tmp_path / "s1.h5"
    cli("run", cfg, "--quiet", "--shard", "1/2", "-o", out)
    s = roasweep.open_results(out)
    assert s.x_L.dims == ("point_index",)
    assert list(s.point_index.values) == [1, 3, 5]  # k mod 2 == 1 (outputs/merge.h)
    flat = whole.stack(point=("medium", "slew_rate"))
    for j, k in enumerate(s.point_index.values):
        assert s.medium.values[j] == flat.medium.values[k]
        assert s.slew_rate.values[j] == flat.slew_rate.values[k]
        assert s.x_L.values[j] == flat.x_L.values[k]  # bit-identical results


def test_a_swept_beta_keeps_the_quantity_beside_the_axis(tmp_path):
    path = run_sweep(tmp_path, "beta", BETA)
    ds = roasweep.open_results(path)
    assert list(ds.beta.values) == [1e-7, 1e-5]          # the axis
    assert ds.results_beta.attrs["hdf5_path"] == "/results/beta"
    np.testing.assert_array_equal(ds.results_beta.values, [1e-7, 1e-5])  # beta used per point
    assert ds.x_L.dims == ("beta",)
    der = xr.open_dataset(path, engine="h5netcdf", group="derived")  # no clash there
    assert der.d.dims == ("beta",) and list(der.beta.values) == [1e-7, 1e-5]


def test_not_a_results_file_is_a_value_error(tmp_path):
    p = tmp_path / "other.h5"
    with h5py.File(p, "w") as f:
        f["x"] = [1.0]
    with pytest.raises(ValueError, match="not a roasweep results file"):
        roasweep.open_results(p)
    with h5py.File(p, "a") as f:
        f.attrs["format"] = "roasweep-results"
        f.attrs["format_version"] = 3
    with pytest.raises(ValueError, match="format version 3; this roasweep reads versions 1 to 2"):
        roasweep.open_results(p)


# [roa] certify_cells: one certified interval per cell between adjacent slew rates, per medium.
CELLS = GRID.replace("\ntol_mm = 0.05\n", "\ntol_mm = 0.05\ncertify_cells = true\n").replace("[40, 81.62, 160]", "[40, 81.62]")


def test_the_cell_columns_are_data_variables_equal_to_roa_cell(tmp_path):
    import json
    ds = roasweep.open_results(run_sweep(tmp_path, "cells", CELLS))
    for q in ("cell_lo", "cell_hi", "cell_x_L_certified", "cell_x_H_certified", "cell_status", "cell_controller",
              "cell_reason", "cell_proof", "cell_pieces", "cell_boxes", "cell_wall_time"):
        assert ds[q].dims == ("medium", "slew_rate"), q
    assert ds.cell_x_L_certified.attrs["units"] == "m" and ds.cell_lo.attrs["units"] == "m/s"
    assert ds.cell_status.attrs["legend"] == "0 proven, 1 refused, 2 not_applicable"
    for medium in ("vacuum", "soybean_oil"):
        at = ds.sel(medium=medium)
        low = at.cell_x_L_certified.sel(slew_rate=0.04, method="nearest")
        assert np.isnan(float(low)) and int(at.cell_status.sel(slew_rate=0.04, method="nearest")) == 2
        top = at.sel(slew_rate=0.08162, method="nearest")
        assert int(top.cell_status) == 0 and float(top.cell_lo) == 0.04
        r = cli("roa", "--json", "--medium", medium, "--slew-rate", 81.62, "--radius", 0.5, "--beta", "1e-6",
                "--tol-mm", 0.05, "--cell", "slew_rate=40:81.62")
        cell = json.loads(r.stdout)["cell"]
        for side in ("x_L", "x_H"):
            si = float(top[f"cell_{side}_certified"])
            mm = cell[f"{side}_certified_mm"]
            assert mm <= si * 1e3 and si * 1e3 - mm < 1e-12, (medium, side, si, mm)  # mm rounded toward zero
        assert str(top.cell_proof.values) == cell["proof"]
