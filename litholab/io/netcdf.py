"""CF-style NetCDF writers that append one snapshot at a time.

:class:`SnapshotWriter` appends gridded snapshots (an :class:`xarray.Dataset`
without a time dimension) along an unlimited ``time`` dimension;
:class:`MarkerWriter` appends marker snapshots, whose count changes, as a CF
contiguous ragged array (``row_size(time)`` over an unlimited ``obs``
dimension). Both flush the file after every snapshot, so a run that is killed
keeps every snapshot it wrote readable.

Every variable and coordinate must carry ``units`` and ``long_name``; the
writers refuse a variable without them.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from datetime import datetime, timezone
from pathlib import Path

import netCDF4
import numpy as np
import xarray as xr

from litholab import __version__


def scene_attrs(scene: Mapping, prefix: str = "scene") -> dict[str, str | float | int]:
    """Flatten a scene (nested dict) into NetCDF global attributes.

    The whole scene is kept as JSON in ``scene_json`` and every leaf as its own
    attribute ``scene.section.key`` so that a file describes its own run.

    Examples
    --------
    >>> a = scene_attrs({"model": {"kind": "column"}, "grid": {"nodes": 51}})
    >>> a["scene.grid.nodes"], a["scene.model.kind"]
    (51, 'column')
    """
    out: dict = {f"{prefix}_json": json.dumps(scene, default=str)}

    def walk(node, path):
        if isinstance(node, Mapping):
            for k, v in node.items():
                walk(v, f"{path}.{k}")
        elif isinstance(node, bool):
            out[path] = int(node)
        elif isinstance(node, (int, float, str)):
            out[path] = node
        elif isinstance(node, (list, tuple)) and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in node):
            out[path] = np.asarray(node)
        else:
            out[path] = json.dumps(node, default=str)

    walk(scene, prefix)
    return out


def _check_cf(name: str, var: xr.DataArray):
    missing = [k for k in ("units", "long_name") if k not in var.attrs]
    if missing:
        raise ValueError(
            f"variable {name!r} must carry attributes {missing} for CF output; got attrs {sorted(var.attrs)}"
        )


def _global_attrs(attrs: Mapping | None, title: str) -> dict:
    base = {
        "Conventions": "CF-1.8",
        "title": title,
        "institution": "litholab",
        "source": f"litholab {__version__}",
        "history": f"{datetime.now(timezone.utc).isoformat(timespec='seconds')} created by litholab",
    }
    base.update(dict(attrs or {}))
    return base


def _nc_dtype(arr: np.ndarray):
    if arr.dtype.kind == "b":
        return np.int8
    if arr.dtype.kind in "U" or arr.dtype == object:
        return str
    return arr.dtype


class _AppendingFile:
    """A NetCDF4 file with an unlimited ``time`` coordinate, flushed per snapshot."""

    def __init__(self, path, attrs: Mapping | None, title: str, time_units: str):
        self.path = Path(path)
        self.attrs = _global_attrs(attrs, title)
        self.time_units = time_units
        self._nc: netCDF4.Dataset | None = None
        self.count = 0

    def _open(self) -> netCDF4.Dataset:
        """Create the file with its ``time`` dimension and coordinate."""
        self.path.parent.mkdir(parents=True, exist_ok=True)
        nc = netCDF4.Dataset(self.path, "w", format="NETCDF4")
        nc.createDimension("time", None)
        t = nc.createVariable("time", "f8", ("time",))
        t.setncatts({"units": self.time_units, "long_name": "model time", "standard_name": "time", "axis": "T"})
        return nc

    def close(self):
        """Close the file (snapshots are already on disk)."""
        if self._nc is not None:
            self._nc.close()
            self._nc = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class SnapshotWriter(_AppendingFile):
    """Append gridded snapshots to a CF-style NetCDF file along ``time``.

    Parameters
    ----------
    path : path
        Output file; it is created (overwritten) at the first :meth:`append`.
    attrs : mapping, optional
        Global attributes (for example :func:`scene_attrs` of the scene).
    title : str, optional
        The file's ``title`` attribute.
    time_units : str, optional
        Units of the time coordinate (default ``"yr"``, Landlab's convention).

    Examples
    --------
    >>> import tempfile, os
    >>> depth = xr.DataArray([0.0, 1.0], dims="depth", attrs={"units": "m", "long_name": "depth"})
    >>> snap = xr.Dataset({"T": ("depth", [0.0, 10.0], {"units": "degC", "long_name": "temperature"})},
    ...                   coords={"depth": depth})
    >>> path = os.path.join(tempfile.mkdtemp(), "out.nc")
    >>> with SnapshotWriter(path) as w:
    ...     w.append(0.0, snap)
    ...     w.append(1.0, snap + 1)
    >>> xr.open_dataset(path)["T"].shape
    (2, 2)
    """

    def __init__(self, path, attrs: Mapping | None = None, *, title: str = "litholab output", time_units: str = "yr"):
        super().__init__(path, attrs, title, time_units)
        self._names: list[str] = []

    def _create(self, snapshot: xr.Dataset):
        nc = self._open()
        for dim, size in snapshot.sizes.items():
            nc.createDimension(dim, size)
        for name, coord in snapshot.coords.items():
            _check_cf(name, coord)
            arr = np.asarray(coord.values)
            v = nc.createVariable(name, _nc_dtype(arr), coord.dims)
            v.setncatts({k: val for k, val in coord.attrs.items()})
            v[...] = arr
        for name, var in snapshot.data_vars.items():
            _check_cf(name, var)
            arr = np.asarray(var.values)
            fill = {}
            if arr.dtype.kind == "f":
                fill = {"fill_value": np.nan}
            v = nc.createVariable(name, _nc_dtype(arr), ("time",) + var.dims, zlib=True, complevel=1, **fill)
            v.setncatts({k: val for k, val in var.attrs.items()})
            self._names.append(name)
        nc.setncatts(self.attrs)
        self._nc = nc

    def append(self, time: float, snapshot: xr.Dataset):
        """Append ``snapshot`` (no time dimension) at model time ``time`` and flush."""
        if self._nc is None:
            self._create(snapshot)
        names = list(snapshot.data_vars)
        if names != self._names:
            raise ValueError(f"snapshot variables must stay {self._names}, got {names}")
        i = self.count
        self._nc["time"][i] = float(time)
        for name in names:
            arr = np.asarray(snapshot[name].values)
            if arr.dtype.kind == "b":
                arr = arr.astype(np.int8)
            self._nc[name][i, ...] = arr
        self._nc.sync()
        self.count += 1


class MarkerWriter(_AppendingFile):
    """Append marker snapshots as a CF contiguous ragged array.

    Each snapshot is a mapping ``{name: 1D array}`` of equal length (one entry
    per marker). ``row_size[t]`` holds the number of markers at time ``t``; the
    markers of snapshot ``t`` are ``obs[sum(row_size[:t]) : sum(row_size[:t+1])]``
    (:func:`read_marker_snapshot` does this).

    Parameters
    ----------
    path : path
        Output file.
    variables : mapping
        ``{name: {"units": ..., "long_name": ...}}`` for every marker property.
    attrs : mapping, optional
        Global attributes.
    time_units : str, optional
        Units of the time coordinate (default ``"yr"``).
    """

    def __init__(self, path, variables: Mapping[str, Mapping], attrs: Mapping | None = None, *,
                 title: str = "litholab markers", time_units: str = "yr"):
        super().__init__(path, attrs, title, time_units)
        self.variables = {k: dict(v) for k, v in variables.items()}
        for name, meta in self.variables.items():
            _check_cf(name, xr.DataArray(0, attrs=meta))
        self.attrs.setdefault("featureType", "point")
        self._nobs = 0

    def _create(self, snapshot: Mapping[str, np.ndarray]):
        nc = self._open()
        nc.createDimension("obs", None)
        rs = nc.createVariable("row_size", "i8", ("time",))
        rs.setncatts({"long_name": "number of markers in each snapshot", "units": "1", "sample_dimension": "obs"})
        for name, meta in self.variables.items():
            arr = np.asarray(snapshot[name])
            v = nc.createVariable(name, _nc_dtype(arr), ("obs",), zlib=True, complevel=1, chunksizes=(65536,))
            v.setncatts(meta)
        nc.setncatts(self.attrs)
        self._nc = nc

    def append(self, time: float, snapshot: Mapping[str, np.ndarray]):
        """Append one marker snapshot at model time ``time`` and flush."""
        missing = sorted(set(self.variables) - set(snapshot))
        if missing:
            raise ValueError(f"marker snapshot must give {missing}; got {sorted(snapshot)}")
        n = len(np.asarray(snapshot[next(iter(self.variables))]))
        for name in self.variables:
            if len(snapshot[name]) != n:
                raise ValueError(f"marker property {name!r} must have {n} entries, got {len(snapshot[name])}")
        if self._nc is None:
            self._create(snapshot)
        i = self.count
        self._nc["time"][i] = float(time)
        self._nc["row_size"][i] = n
        for name in self.variables:
            self._nc[name][self._nobs:self._nobs + n] = np.asarray(snapshot[name])
        self._nc.sync()
        self._nobs += n
        self.count += 1


def read_marker_snapshot(path, index: int = -1) -> xr.Dataset:
    """Read snapshot ``index`` of a :class:`MarkerWriter` file as a Dataset over ``marker``."""
    with xr.open_dataset(path) as ds:
        sizes = np.asarray(ds["row_size"].values, dtype=np.int64)
        index = range(len(sizes))[index]
        start = int(sizes[:index].sum())
        stop = start + int(sizes[index])
        sub = ds.drop_vars(["row_size", "time"]).isel(obs=slice(start, stop)).load()
        sub = sub.rename({"obs": "marker"})
        sub.attrs["time"] = float(ds["time"].values[index])
        return sub
