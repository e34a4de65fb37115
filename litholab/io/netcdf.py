"""CF-style NetCDF writers that append one snapshot at a time.

:class:`SnapshotWriter` appends gridded snapshots (an :class:`xarray.Dataset`
without a time dimension) along an unlimited ``time`` dimension;
:class:`MarkerWriter` appends marker snapshots, whose count changes, as a CF
contiguous ragged array (``row_size(time)`` over an unlimited ``obs``
dimension), one small file per snapshot while the run goes and one gathered
file at :meth:`~MarkerWriter.close`. The grid file is flushed after every
snapshot; every marker snapshot file is complete once written. A run that is
killed keeps every snapshot whose ``append`` returned readable. Both writers
can :meth:`~SnapshotWriter.resume` such a file after its first ``count``
snapshots (cutting later ones), which is how an interrupted run continues
(:mod:`litholab.io.restart`).

Every variable and coordinate must carry ``units`` and ``long_name``; the
writers refuse a variable without them.

xarray and netCDF4 are imported when first used, so that importing this module
(and :mod:`litholab.io.output`, which ``litholab run`` uses before anything
else) stays fast.
"""

from __future__ import annotations

import contextlib
import errno
import json
import os
import shutil
from collections.abc import Mapping
from datetime import UTC, datetime
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from litholab import __version__
from litholab.io.conventions import CONVENTIONS
from litholab.io.output import marker_snapshot_dir

if TYPE_CHECKING:
    import netCDF4
    import xarray as xr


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
        elif isinstance(node, (list, tuple)) and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                                      for v in node):
            out[path] = np.asarray(node)
        else:
            out[path] = json.dumps(node, default=str)

    walk(scene, prefix)
    return out


def _check_cf(name: str, var):
    missing = [k for k in ("units", "long_name") if k not in var.attrs]
    if missing:
        raise ValueError(
            f"variable {name!r} must carry attributes {missing} for CF output; got attrs {sorted(var.attrs)}"
        )


class _Attrs:
    """Just the ``attrs`` of a variable, for :func:`_check_cf`."""

    def __init__(self, attrs: Mapping):
        self.attrs = dict(attrs)


def _global_attrs(attrs: Mapping | None, title: str) -> dict:
    base = {
        "Conventions": CONVENTIONS,
        "title": title,
        "institution": "litholab",
        "source": f"litholab {__version__}",
        "history": f"{datetime.now(UTC).isoformat(timespec='seconds')} created by litholab",
    }
    base.update(dict(attrs or {}))
    return base


@contextlib.contextmanager
def _errors_name(path: Path):
    """Re-raise a NetCDF failure while writing ``path`` as an :class:`OSError` that names the file.

    The NetCDF library reports a failed write (a full disk, a file size limit)
    as ``RuntimeError("NetCDF: HDF error")`` without the file.
    """
    try:
        yield
    except OSError as err:
        if err.filename is None:
            raise OSError(err.errno, err.strerror or str(err), str(path)) from err
        raise
    except RuntimeError as err:
        if not str(err).startswith("NetCDF:"):
            raise
        raise OSError(errno.EIO, f"{err} while writing (is the disk full?)", str(path)) from err


def _nc_dtype(arr: np.ndarray):
    if arr.dtype.kind == "b":
        return np.int8
    if arr.dtype.kind in "U" or arr.dtype == object:
        return str
    return arr.dtype


def _copy_records(src: Path, dst: Path, count: int) -> None:
    """Copy NetCDF file ``src`` to ``dst`` keeping only the first ``count`` records of its unlimited ``time``.

    Dimensions, variables (type, compression, chunks, fill value), attributes
    and the raw values are copied unchanged.

    Raises
    ------
    ValueError
        If ``src`` holds fewer than ``count`` records.
    """
    import netCDF4

    with netCDF4.Dataset(src) as s:
        have = len(s.dimensions["time"]) if "time" in s.dimensions else 0
        if have < count:
            raise ValueError(f"{src} holds {have} snapshot(s), the checkpoint needs {count}")
        with netCDF4.Dataset(dst, "w", format="NETCDF4") as d:
            for name, dim in s.dimensions.items():
                d.createDimension(name, None if dim.isunlimited() else len(dim))
            for name, v in s.variables.items():
                attrs = v.ncattrs()
                kwargs = {}
                filters = v.filters() or {}
                if filters.get("zlib"):
                    kwargs.update(zlib=True, complevel=filters.get("complevel", 4))
                kwargs["shuffle"] = bool(filters.get("shuffle", False))
                chunks = v.chunking()
                if chunks != "contiguous" and chunks is not None:
                    kwargs["chunksizes"] = chunks
                if "_FillValue" in attrs:
                    kwargs["fill_value"] = v.getncattr("_FillValue")
                dtype = str if v.dtype is str else v.dtype
                nv = d.createVariable(name, dtype, v.dimensions, **kwargs)
                nv.setncatts({k: v.getncattr(k) for k in attrs if k != "_FillValue"})
                v.set_auto_maskandscale(False)
                nv.set_auto_maskandscale(False)
                if not v.dimensions:
                    nv.assignValue(v.getValue())
                elif v.dimensions[0] == "time":
                    if count:
                        nv[:count] = v[:count]
                else:
                    nv[...] = v[...]
            d.setncatts({k: s.getncattr(k) for k in s.ncattrs()})


class _AppendingFile:
    """A NetCDF4 file with an unlimited ``time`` coordinate, flushed per snapshot."""

    def __init__(self, path, attrs: Mapping | None, title: str, time_units: str):
        self.path = Path(path)
        self.attrs = _global_attrs(attrs, title)
        self.time_units = time_units
        self._nc: netCDF4.Dataset | None = None
        self.count = 0
        # The file is created aside and renamed to ``path`` once it holds its first snapshot,
        # so that ``path`` never names a file that is being set up.
        self._creating = self.path.with_name(f".{self.path.name}.new")

    def _open(self) -> netCDF4.Dataset:
        """Create the file with its ``time`` dimension and coordinate."""
        import netCDF4

        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._creating.unlink(missing_ok=True)
        nc = netCDF4.Dataset(self._creating, "w", format="NETCDF4")
        nc.createDimension("time", None)
        t = nc.createVariable("time", "f8", ("time",))
        t.setncatts({"units": self.time_units, "long_name": "model time", "standard_name": "time", "axis": "T"})
        return nc

    def close(self):
        """Close the file (snapshots are already on disk)."""
        if self._nc is not None:
            nc, self._nc = self._nc, None
            with _errors_name(self.path):
                nc.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class SnapshotWriter(_AppendingFile):
    """Append gridded snapshots to a CF-style NetCDF file along ``time``.

    Parameters
    ----------
    path : path
        Output file; it is created (overwritten) at the first :meth:`append`,
        set up under the hidden name ``.<name>.new`` and renamed to ``path``
        once it holds that first snapshot.
    attrs : mapping, optional
        Global attributes (for example :func:`scene_attrs` of the scene).
    title : str, optional
        The file's ``title`` attribute.
    time_units : str, optional
        Units of the time coordinate (default ``"yr"``, Landlab's convention).

    Examples
    --------
    >>> import tempfile, os
    >>> import xarray as xr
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
        for name, var in list(snapshot.coords.items()) + list(snapshot.data_vars.items()):
            _check_cf(name, var)
        nc = self._open()
        try:
            self._define(nc, snapshot)
        except BaseException:
            nc.close()
            self._creating.unlink(missing_ok=True)
            raise
        self._nc = nc

    def _define(self, nc, snapshot: xr.Dataset):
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

    def append(self, time: float, snapshot: xr.Dataset):
        """Append ``snapshot`` (no time dimension) at model time ``time`` and flush.

        Raises
        ------
        OSError
            If the file cannot be written (naming it), for example on a full disk.
        """
        with _errors_name(self.path):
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
            if i == 0:
                os.replace(self._creating, self.path)  # the open file keeps being written under its new name
        self.count += 1

    def resume(self, count: int) -> None:
        """Continue the file at ``path`` after its first ``count`` snapshots; later snapshots are cut.

        The file is copied (its first ``count`` snapshots, bit for bit) under
        the set-up name, renamed back and opened for appending; the next
        :meth:`append` writes snapshot ``count``. With ``count = 0`` the file is
        removed and the writer starts afresh.

        Raises
        ------
        FileNotFoundError
            If ``count > 0`` and the file does not exist.
        ValueError
            If the file holds fewer than ``count`` snapshots.
        """
        import netCDF4

        if self._nc is not None or self.count:
            raise RuntimeError(f"SnapshotWriter for {str(self.path)!r} has written already; it cannot resume")
        count = int(count)
        self._creating.unlink(missing_ok=True)
        if count == 0:
            self.path.unlink(missing_ok=True)
            return
        if not self.path.is_file():
            raise FileNotFoundError(errno.ENOENT, f"cannot resume: the run's grid file is missing (it held "
                                    f"{count} snapshot(s) at the checkpoint)", str(self.path))
        with _errors_name(self.path):
            _copy_records(self.path, self._creating, count)
            os.replace(self._creating, self.path)
            nc = netCDF4.Dataset(self.path, "a")
        self._names = [name for name, v in nc.variables.items() if name != "time" and v.dimensions[:1] == ("time",)]
        self._nc = nc
        self.count = count


class MarkerWriter:
    """Append marker snapshots; on :meth:`close`, one CF contiguous ragged array file.

    Each snapshot is a mapping ``{name: 1D array}`` of equal length (one entry
    per marker). While the writer is open, every snapshot is written as its own
    small NetCDF file in the folder :func:`~litholab.io.output.marker_snapshot_dir`
    (``<stem>.snapshots/000000.nc``, ...), each under a temporary name renamed
    once complete, so a run that is killed keeps every snapshot whose
    :meth:`append` returned, each file readable (an appending HDF5 file killed
    mid-write is often not). :meth:`close` gathers them into ``path``: a CF
    contiguous ragged array where ``row_size[t]`` holds the number of markers at
    time ``t`` and the markers of snapshot ``t`` are
    ``obs[sum(row_size[:t]) : sum(row_size[:t+1])]``; then it removes the folder.
    :func:`read_marker_snapshot` reads either form.

    Parameters
    ----------
    path : path
        Output file; an earlier file there is removed at the first :meth:`append`.
    variables : mapping
        ``{name: {"units": ..., "long_name": ...}}`` for every marker property.
    attrs : mapping, optional
        Global attributes.
    title : str, optional
        The file's ``title`` attribute.
    time_units : str, optional
        Units of the time coordinate (default ``"yr"``).

    Examples
    --------
    >>> import tempfile, os
    >>> import xarray as xr
    >>> path = os.path.join(tempfile.mkdtemp(), "m.nc")
    >>> with MarkerWriter(path, {"x": {"units": "m", "long_name": "x"}}) as w:
    ...     w.append(0.0, {"x": np.array([1.0, 2.0])})
    ...     w.append(1.0, {"x": np.array([3.0])})
    >>> xr.open_dataset(path)["row_size"].values.tolist()
    [2, 1]
    """

    def __init__(self, path, variables: Mapping[str, Mapping], attrs: Mapping | None = None, *,
                 title: str = "litholab markers", time_units: str = "yr"):
        self.path = Path(path)
        self.snapshot_dir = marker_snapshot_dir(self.path)
        self.attrs = _global_attrs(attrs, title)
        self.attrs.setdefault("featureType", "point")
        self.time_units = time_units
        self.variables = {k: dict(v) for k, v in variables.items()}
        for name, meta in self.variables.items():
            _check_cf(name, _Attrs(meta))
        self.count = 0
        self._closed = False

    def _snapshot_path(self, i: int) -> Path:
        return self.snapshot_dir / f"{i:06d}.nc"

    def _write(self, path: Path, times: list[float], sizes: list[int], chunks) -> netCDF4.Dataset:
        """Create a ragged-array file at ``path`` for ``sizes`` markers per time; return it open."""
        import netCDF4

        nc = netCDF4.Dataset(path, "w", format="NETCDF4")
        nc.createDimension("time", len(times))
        nc.createDimension("obs", int(sum(sizes)))
        t = nc.createVariable("time", "f8", ("time",))
        t.setncatts({"units": self.time_units, "long_name": "model time", "standard_name": "time", "axis": "T"})
        t[:] = np.asarray(times, dtype=float)
        rs = nc.createVariable("row_size", "i8", ("time",))
        rs.setncatts({"long_name": "number of markers in each snapshot", "units": "1", "sample_dimension": "obs"})
        rs[:] = np.asarray(sizes, dtype=np.int64)
        chunk = max(1, min(int(sum(sizes)), 65536))
        for name, meta in self.variables.items():
            v = nc.createVariable(name, chunks[name], ("obs",), zlib=True, complevel=1, chunksizes=(chunk,))
            v.setncatts(meta)
        nc.setncatts(self.attrs)
        return nc

    def append(self, time: float, snapshot: Mapping[str, np.ndarray]):
        """Write one marker snapshot at model time ``time``; it is complete on disk when this returns."""
        if self._closed:
            raise ValueError(f"marker file {str(self.path)!r} is closed; no snapshot can be appended")
        missing = sorted(set(self.variables) - set(snapshot))
        if missing:
            raise ValueError(f"marker snapshot must give {missing}; got {sorted(snapshot)}")
        arrays = {name: np.asarray(snapshot[name]) for name in self.variables}
        n = len(next(iter(arrays.values())))
        for name, arr in arrays.items():
            if len(arr) != n:
                raise ValueError(f"marker property {name!r} must have {n} entries, got {len(arr)}")
        if self.count == 0:
            if self.snapshot_dir.exists():
                shutil.rmtree(self.snapshot_dir)
            self.path.unlink(missing_ok=True)
            self.snapshot_dir.mkdir(parents=True)
        self._write_snapshot(self.count, float(time), arrays)
        self.count += 1

    def _write_snapshot(self, i: int, time: float, arrays: Mapping[str, np.ndarray]) -> None:
        """Write snapshot file ``i`` under a temporary name and rename it once complete."""
        final = self._snapshot_path(i)
        tmp = final.with_name(f".{final.name}.tmp")
        n = len(next(iter(arrays.values())))
        with _errors_name(final):
            nc = self._write(tmp, [time], [n], {k: _nc_dtype(np.asarray(a)) for k, a in arrays.items()})
            try:
                for name, arr in arrays.items():
                    nc[name][:] = arr.astype(np.int8) if arr.dtype.kind == "b" else arr
            finally:
                nc.close()
        os.replace(tmp, final)  # a snapshot file exists only once complete

    def resume(self, count: int) -> None:
        """Continue after the first ``count`` snapshots of an interrupted writer of ``path``; later ones are cut.

        The snapshots are those in :attr:`snapshot_dir`; those missing there
        (a run killed while it gathered them) are split out of the gathered
        file ``path``, bit for bit. Snapshots ``count`` and later, unfinished
        snapshot files and the gathered file are removed; the next
        :meth:`append` writes snapshot ``count``.

        Raises
        ------
        FileNotFoundError
            If one of the first ``count`` snapshots is in neither place.
        """
        import netCDF4

        if self.count or self._closed:
            raise RuntimeError(f"MarkerWriter for {str(self.path)!r} has written already; it cannot resume")
        count = int(count)
        if count == 0:
            return
        self.snapshot_dir.mkdir(parents=True, exist_ok=True)
        for tmp in self.snapshot_dir.glob(".*"):
            tmp.unlink()
        present = {int(p.stem) for p in self.snapshot_dir.glob("[0-9]*.nc")}
        missing = [i for i in range(count) if i not in present]
        if missing and not self.path.is_file():
            raise FileNotFoundError(errno.ENOENT, f"cannot resume: marker snapshot(s) {missing[:5]} of the "
                                    f"{count} at the checkpoint are missing", str(self.snapshot_dir))
        if missing:
            with netCDF4.Dataset(self.path) as src:
                src.set_auto_maskandscale(False)
                sizes = np.asarray(src["row_size"][:], dtype=np.int64)
                if len(sizes) < count:
                    raise ValueError(f"{self.path} holds {len(sizes)} marker snapshot(s), the checkpoint "
                                     f"needs {count}")
                starts = np.concatenate([[0], np.cumsum(sizes)])
                for i in missing:
                    arrays = {name: np.asarray(src[name][starts[i]:starts[i + 1]]) for name in self.variables}
                    self._write_snapshot(i, float(src["time"][i]), arrays)
        for i in sorted(present):
            if i >= count:
                self._snapshot_path(i).unlink()
        self.path.unlink(missing_ok=True)
        self.count = count

    def close(self):
        """Gather the snapshots into ``path`` (written aside, then renamed) and remove the snapshot folder."""
        if self._closed:
            return
        self._closed = True
        if self.count == 0:
            return
        import netCDF4

        files = [self._snapshot_path(i) for i in range(self.count)]
        times, sizes, dtypes = [], [], {}
        for f in files:
            with netCDF4.Dataset(f) as src:
                times.append(float(src["time"][0]))
                sizes.append(int(src["row_size"][0]))
                dtypes = {name: src[name].dtype for name in self.variables}
        tmp = self.snapshot_dir / ".gathered.nc.tmp"
        with _errors_name(self.path):
            nc = self._write(tmp, times, sizes, dtypes)
            try:
                start = 0
                for f, n in zip(files, sizes):
                    with netCDF4.Dataset(f) as src:
                        src.set_auto_maskandscale(False)
                        for name in self.variables:
                            nc[name][start:start + n] = src[name][:]
                    start += n
            finally:
                nc.close()
        os.replace(tmp, self.path)
        shutil.rmtree(self.snapshot_dir)

    def abandon(self):
        """Stop without gathering: the complete snapshots stay in :attr:`snapshot_dir` (after a failure)."""
        self._closed = True

    @classmethod
    def optional(cls, path, variables: Mapping[str, Mapping], attrs: Mapping | None = None, **kwargs):
        """Return a writer for ``path``, or a context that yields None when ``path`` is None."""
        return contextlib.nullcontext() if path is None else cls(path, variables, attrs, **kwargs)

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        """Gather the snapshots on success; after an exception keep them as they are (:meth:`abandon`)."""
        if exc_type is None:
            self.close()
        else:
            self.abandon()


def marker_snapshot_files(path) -> list[Path] | None:
    """Return the complete snapshot files of an open or interrupted :class:`MarkerWriter`, or None.

    ``path`` is the marker file (``<stem>.nc``, whose snapshot folder is
    ``<stem>.snapshots``) or the snapshot folder itself. None means that the
    gathered file ``path`` exists (the writer was closed) or nothing was written.
    """
    path = Path(path)
    if path.is_file():
        return None
    folder = path if path.is_dir() else marker_snapshot_dir(path)
    if not folder.is_dir():
        return None
    return sorted(p for p in folder.glob("[0-9]*.nc"))


def read_marker_snapshot(path, index: int = -1) -> xr.Dataset:
    """Read snapshot ``index`` of a :class:`MarkerWriter` output as a Dataset over ``marker``.

    Parameters
    ----------
    path : path
        The marker file, or (for a run that was interrupted before the writer
        closed) the marker file's name or its snapshot folder
        ``<stem>.snapshots``: the complete snapshots kept there are read.
    index : int, optional
        Snapshot number (default -1, the last); negative counts from the end.

    Returns
    -------
    xarray.Dataset
        One variable per marker property over dimension ``marker``, with the
        snapshot's model time in ``attrs["time"]``.

    Raises
    ------
    FileNotFoundError
        If neither the file nor a snapshot folder exists.
    IndexError
        If there is no snapshot ``index``.
    """
    import xarray as xr

    files = marker_snapshot_files(path)
    if files is not None:
        if not files:
            raise FileNotFoundError(f"marker snapshot folder of {str(path)!r} holds no complete snapshot")
        path, index = files[range(len(files))[index]], 0
    elif not Path(path).is_file():
        raise FileNotFoundError(f"marker file {str(path)!r} does not exist, nor does its snapshot folder "
                                f"{str(marker_snapshot_dir(path))!r}")
    with xr.open_dataset(path) as ds:
        sizes = np.asarray(ds["row_size"].values, dtype=np.int64)
        index = range(len(sizes))[index]
        start = int(sizes[:index].sum())
        stop = start + int(sizes[index])
        sub = ds.drop_vars(["row_size", "time"]).isel(obs=slice(start, stop)).load()
        sub = sub.rename({"obs": "marker"})
        sub.attrs["time"] = float(ds["time"].values[index])
        return sub
