"""open_results: a roasweep results file (HDF5, docs/sweeps.md) as an xarray.Dataset.

Reads format versions 1 and 2. Version 2 declares its dimensions as HDF5 dimension scales
(outputs/results_file.h); version 1 files have none, and the same dimensions follow from the
root attributes `mode` and `axes` (and /shard/point_index in a shard file).
"""
import os

import h5py
import numpy as np
import xarray as xr

from ._h5check import run_checked

FORMAT = "roasweep-results"
VERSIONS = (1, 2)

# Attributes that describe the HDF5 layout, not the data (HDF5 dimension scales, the zip
# layout's `coordinates`, netCDF-4's own): not copied into the Dataset.
_LAYOUT_ATTRS = {"CLASS", "NAME", "REFERENCE_LIST", "DIMENSION_LIST", "DIMENSION_LABELS",
                 "coordinates", "_Netcdf4Dimid", "_Netcdf4Coordinates"}


def _value(v):
    """An HDF5 attribute as a plain Python value (str, int, float)."""
    if isinstance(v, bytes):
        return v.decode("utf-8")
    if isinstance(v, np.generic):
        return v.item()
    return v


def _attrs(obj, name=None):
    """The attributes of a dataset; with `name`, long_name is the short name (a plot label)
    and description the full sentence (the file's long_name when it has no description)."""
    a = {k: _value(v) for k, v in obj.attrs.items() if k not in _LAYOUT_ATTRS}
    if name is not None and "long_name" in a:  # version 2 (version 1 files have none)
        if not a.get("description"):
            a["description"] = a["long_name"]
        a["long_name"] = name
    return a


def _data(ds):
    if ds.dtype.kind in "OS":  # variable-length strings: medium names, messages
        return np.asarray(ds.asstr()[()], dtype=object)
    return ds[()]


def _dims_from_scales(ds):
    """The names of the scales attached to each dimension (version 2); None if a dimension
    has none."""
    names = []
    for dim in ds.dims:
        if len(dim) == 0:
            return None
        names.append(dim.label or dim[0].name.rsplit("/", 1)[-1])
    return names


def open_results(path):
    """Opens a roasweep results file as an xarray.Dataset (loaded into memory); see
    _open_results. The file is read in a checking child process (roasweep._h5check), which
    sends the Dataset back: a file that crashes the HDF5 library raises ValueError here
    instead, and this process never opens the file."""
    path = os.fspath(path)
    if not os.path.exists(path):
        raise FileNotFoundError(f"{path}: no such file")
    if not os.path.isfile(path):
        raise ValueError(f"{path}: not a regular file (not an HDF5 file)")
    def read():
        try:
            return _open_results(path)
        except (KeyError, IndexError, TypeError, AttributeError, UnicodeDecodeError) as e:
            raise ValueError(f"{path}: not a readable roasweep results file ({type(e).__name__}: {e})") from e
    return run_checked(path, read, from_child=True)


def _open_results(path):
    """Opens a roasweep results file as an xarray.Dataset (loaded into memory).

    - Coordinates: the sweep axes under their names (medium as strings; numbers in SI, e.g.
      slew_rate in m/s, radius in m), with the attributes units, long_name (the short name,
      what plots label an axis with), description (the sentence),
      config_key, config_unit and config_per_si (config value = SI value x config_per_si).
      grid: one dimension per axis. zip: one dimension named after the first axis, the
      other axes as coordinates along it. A shard file: the dimension point_index (flat
      index in the whole sweep), every axis as a coordinate along it.
    - Data variables: every quantity of /results and /derived (SI, with units, long_name
      (short), description and any other attribute, e.g. the bits of status), in file order. A
      quantity whose name is taken (by an axis, as a swept beta is next to /results/beta,
      or by the other group) is named "<group>_<name>" ("results_beta"); attrs["hdf5_path"]
      always gives the dataset it came from.
    - ds.attrs: the root attributes (provenance: format_version, program_version,
      git_commit, date_utc, host, config text, model, mode, axes, ...), and the fixed model
      parameters of /model as "model.<name>".

    Select by label: ds.x_L.sel(medium="olive_oil", slew_rate=0.04). Axis values are SI
    doubles, so a value such as 81.62 mm/s is the double nearest 81.62 x 1e-3 as computed
    by the runner; select it with .sel(slew_rate=0.08162, method="nearest") (after
    selecting any text axis, which has no distance).

    Raises ValueError if the file is not a roasweep results file, is of an unknown format
    version, or is damaged (also when the HDF5 library crashes on it: the read runs in a
    checking child process first); OSError if it cannot be read.
    """
    with h5py.File(path, "r") as f:
        if _value(f.attrs.get("format", "")) != FORMAT:
            raise ValueError(f"{path}: not a roasweep results file (no format = '{FORMAT}' "
                             "root attribute)")
        version = int(_value(f.attrs.get("format_version", 1)))
        if version not in VERSIONS:
            raise ValueError(f"{path}: results format version {version}; this roasweep reads "
                             f"versions {VERSIONS[0]} to {VERSIONS[-1]}")
        root = {k: _value(v) for k, v in f.attrs.items()}
        order = [a for a in str(root.get("axes", "")).split(",") if a]
        axes_group = f["axes"]
        order += sorted(set(axes_group) - set(order))
        axes = {name: axes_group[name] for name in order}
        zip_mode = root.get("mode") == "zip"
        shard = f["shard"]["point_index"] if "shard" in f and "point_index" in f["shard"] else None

        # Objects that are part of the layout: the axes and /shard, also linked (same
        # objects) into /results and /derived in version 2.
        layout_ids = [d.id for d in axes.values()] + ([shard.id] if shard is not None else [])

        def per_point(group):
            if group not in f:
                return []
            g = f[group]
            return [(name, g[name]) for name in g
                    if isinstance(g[name], h5py.Dataset)
                    and not any(g[name].id == i for i in layout_ids)]

        results, derived = per_point("results"), per_point("derived")
        first = (results + derived)[0][1] if results + derived else None

        # The dimensions of the per-point datasets.
        if shard is not None:
            expected = ["point_index"]
        elif zip_mode:
            expected = order[:1]
        else:
            expected = order
        dims = _dims_from_scales(first) if first is not None else None
        if dims is None:  # version 1 (or no per-point data)
            dims = expected
        if first is not None and len(dims) != first.ndim:
            raise ValueError(f"{path}: the per-point datasets have {first.ndim} dimensions, the "
                             f"axes give {len(dims)} ({', '.join(dims)})")

        coords = {}
        axis_values = {name: _data(d) for name, d in axes.items()}
        if shard is not None:
            k = shard[()].astype(np.int64)
            coords["point_index"] = ("point_index", k, _attrs(shard, "point_index"))
            if zip_mode:
                per_axis = {name: v[k] for name, v in axis_values.items()}
            else:
                shape = tuple(len(axis_values[name]) for name in order)
                idx = np.unravel_index(k, shape)
                per_axis = {name: axis_values[name][i] for name, i in zip(order, idx)}
            for name in order:
                coords[name] = ("point_index", per_axis[name], _attrs(axes[name], name))
        elif zip_mode:
            for name in order:
                coords[name] = (dims[0], axis_values[name], _attrs(axes[name], name))
        else:
            for name in order:
                coords[name] = (name, axis_values[name], _attrs(axes[name], name))

        data_vars = {}
        taken = set(coords)
        for group, members in (("results", results), ("derived", derived)):
            for name, d in members:
                key = name if name not in taken else f"{group}_{name}"
                taken.add(key)
                attrs = _attrs(d, name)
                attrs["hdf5_path"] = f"/{group}/{name}"
                data_vars[key] = (dims, _data(d), attrs)

        attrs = dict(root)
        if "model" in f:
            for k, v in f["model"].attrs.items():
                attrs[f"model.{k}"] = _value(v)
    return xr.Dataset(data_vars=data_vars, coords=coords, attrs=attrs)
