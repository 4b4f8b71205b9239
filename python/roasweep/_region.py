"""open_region: a roasweep region file (HDF5, format roasweep-region; outputs/slice_file.h,
docs/regions.md), the output of `roasweep slice -o`, as plain Python: a Region object whose
groups (state, slice, grid, min_displacement, basin) are dicts of NumPy arrays with their
units, in SI as in the file.

    r = roasweep.open_region("soybean_slice.h5")
    r.attrs["settings"]                    # the command line that replays the run
    r.slice["radius"], r.units("slice", "radius")
    r.slice["limited"]                     # 1: the ray converged up to the scan limit
    r.slice.attrs["area_kind"]             # "boundary" or "lower_bound"
    r.to_xarray("slice")                   # an xarray.Dataset, if xarray is installed
"""
import h5py
import numpy as np

FORMAT = "roasweep-region"
VERSIONS = (1,)
GROUPS = ("state", "model", "slice", "grid", "min_displacement", "basin")


def _value(v):
    if isinstance(v, bytes):
        return v.decode("utf-8")
    if isinstance(v, np.generic):
        return v.item()
    return v


class RegionGroup(dict):
    """One group: dataset name -> NumPy array (SI). `attrs` holds the group's attributes,
    `dataset_attrs[name]` each dataset's (units, description, legend)."""

    def __init__(self, data, attrs, dataset_attrs):
        super().__init__(data)
        self.attrs = attrs
        self.dataset_attrs = dataset_attrs

    def units(self, name):
        """The SI units of dataset `name` ("1": dimensionless; per-component vectors list one
        unit per component, comma-joined)."""
        return self.dataset_attrs.get(name, {}).get("units", "")

    def description(self, name):
        return self.dataset_attrs.get(name, {}).get("description", "")


class Region:
    """A region file in memory. Attributes: attrs (root: format, provenance, settings,
    status, ...), and one RegionGroup per group present (state, model, slice, grid,
    min_displacement, basin; None when absent)."""

    def __init__(self, path, attrs, groups):
        self.path = path
        self.attrs = attrs
        for g in GROUPS:
            setattr(self, g, groups.get(g))

    @property
    def analyses(self):
        return [g for g in GROUPS[2:] if getattr(self, g) is not None]

    def units(self, group, name):
        return getattr(self, group).units(name)

    def to_xarray(self, group):
        """The group as an xarray.Dataset: per-ray datasets along dimension `ray` (slice) or
        `direction` (min_displacement), grid vertices along `vertex` and leaves along `cell`,
        basin samples along `sample`; every variable with its units and description."""
        import xarray as xr

        g = getattr(self, group)
        if g is None:
            raise KeyError(f"{self.path}: no /{group} group (the file holds {', '.join(self.analyses)})")
        dims_by_len = {}
        if group == "slice":
            dims_by_len[len(g["radius"])] = "ray"
        elif group == "min_displacement":
            dims_by_len[len(g["radius"])] = "direction"
        elif group == "grid":
            dims_by_len[len(g["point_a"])] = "vertex"
            dims_by_len.setdefault(len(g["leaf_a_lo"]), "cell")
        elif group == "basin":
            dims_by_len[len(g["sample_outcome"])] = "sample"
        variables = {}
        for name, arr in g.items():
            a = np.asarray(arr)
            if a.ndim == 0:
                dims = ()
            elif a.ndim == 1:
                dims = (dims_by_len.get(len(a), f"{name}_dim"),)
            else:
                dims = (dims_by_len.get(a.shape[0], f"{name}_dim0"),) + tuple(
                    f"{name}_dim{k}" for k in range(1, a.ndim))
            variables[name] = xr.Variable(dims, a, attrs=dict(g.dataset_attrs.get(name, {})))
        return xr.Dataset(variables, attrs={**self.attrs, **g.attrs})


def _read_group(h):
    data, dattrs = {}, {}
    for name, ds in h.items():
        if not isinstance(ds, h5py.Dataset):
            continue
        if ds.dtype.kind in "OS":
            data[name] = np.asarray(ds.asstr()[()], dtype=object)
        else:
            data[name] = ds[()]
        dattrs[name] = {k: _value(v) for k, v in ds.attrs.items()}
    return RegionGroup(data, {k: _value(v) for k, v in h.attrs.items()}, dattrs)


def open_region(path):
    """Opens a roasweep region file (format roasweep-region, `roasweep slice -o`) and loads
    it into memory: a Region with the root attributes and one dict of NumPy arrays per
    group, SI units as in the file (Region.units(group, name)). ValueError if the file is
    not a region file (a results file: open_results)."""
    path = str(path)
    with h5py.File(path, "r") as f:
        fmt = _value(f.attrs.get("format", ""))
        if fmt != FORMAT:
            hint = " (a results file: use roasweep.open_results)" if fmt == "roasweep-results" else ""
            raise ValueError(f"{path}: format '{fmt}' is not {FORMAT}{hint}")
        version = _value(f.attrs.get("format_version", 0))
        if version not in VERSIONS:
            raise ValueError(f"{path}: {FORMAT} version {version}; this reader knows {VERSIONS}")
        attrs = {k: _value(v) for k, v in f.attrs.items()}
        groups = {g: _read_group(f[g]) for g in GROUPS if g in f}
    return Region(path, attrs, groups)
