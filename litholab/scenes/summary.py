"""Per-run summaries of finished scene runs: a few scalars read back from a run's NetCDF file.

A scene kind offers its summary as ``summary(out_dir, scene) -> dict``
(:class:`litholab.scenes.kinds.SceneKind`); a parameter sweep
(the ``sweep`` command and package, a layer above) calls it once per member and gathers the values
over the swept dimensions. The built-in kinds take theirs from here:

* :func:`map_summary` (``landscape``, ``section``): the last snapshot of the
  node maps, :func:`summarise_maps`;
* :func:`column_summary` (``column``): the last temperature profile.

Each function returns ``{name: xarray.DataArray}``, 0-d arrays with ``units``
and ``long_name`` attributes; the units are those of the file (m, Myr, K, yr).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

from litholab.scenes.kinds import run_name


def _scalar(value, units: str, long_name: str):
    """A 0-d DataArray of ``value`` with its ``units`` and ``long_name``."""
    import xarray as xr

    return xr.DataArray(float(value), attrs={"units": units, "long_name": long_name})


def run_file(out_dir: str | Path, scene: Mapping, kind: str | None = None) -> Path:
    """Return the path of the NetCDF file ``<name>.nc`` of the run of ``scene`` in ``out_dir``.

    Parameters
    ----------
    out_dir : str or pathlib.Path
        The run's output folder.
    scene : mapping
        The scene that ran; its run name (:func:`~litholab.scenes.kinds.run_name`) names its files.
    kind : str, optional
        The scene's kind when it may not say (default: its ``[model] kind``).

    Returns
    -------
    pathlib.Path
        ``out_dir / "<name>.nc"``.

    Examples
    --------
    >>> run_file("out", {"model": {"kind": "landscape"}}).as_posix()
    'out/landscape.nc'
    """
    return Path(out_dir) / f"{run_name(scene, kind)}.nc"


def map_summary(out_dir: str | Path, scene: Mapping) -> dict:
    """Summary variables of a finished landscape or section run of ``scene`` in ``out_dir``.

    The ``summary`` of those scene kinds: :func:`summarise_maps` of the last
    snapshot of ``<name>.nc`` (``name`` the scene's, default its kind):
    ``mean_elevation``, ``max_elevation``, ``relief`` and ``mean_exhumation``,
    ``max_exhumation`` over the nodes with a column (m), ``mean_<age field>``
    per thermochronometer (Myr) and the snapshot's model time ``final_time`` (yr).

    Parameters
    ----------
    out_dir : str or pathlib.Path
        The run's output folder.
    scene : mapping
        The scene that ran.

    Returns
    -------
    dict of str to xarray.DataArray
        0-d arrays with ``units`` and ``long_name``.
    """
    return summarise_maps(run_file(out_dir, scene))


def summarise_maps(path: str | Path, *, mask_field: str = "rock__cumulative_exhumation") -> dict:
    """Summary variables of the last snapshot of a map NetCDF file (landscape and section scenes).

    Parameters
    ----------
    path : str or pathlib.Path
        The run's NetCDF file, with node fields on ``(time, y, x)``.
    mask_field : str, optional
        Means and extremes of the elevation are taken over the nodes where
        this field is not NaN (the nodes with a lithosphere column), when the
        file has it; otherwise over the nodes where the elevation is not NaN.

    Returns
    -------
    dict of str to xarray.DataArray
        0-d arrays with ``units`` and ``long_name``: ``mean_elevation``,
        ``max_elevation``, ``relief`` (max - min elevation), m;
        ``mean_exhumation``, ``max_exhumation`` (cumulative exhumation), m;
        ``mean_<age field>`` (Myr) for each surface age field in the file;
        ``final_time``, the model time of the snapshot (yr). Only what the file holds.
    """
    import xarray as xr

    out = {}
    with xr.open_dataset(path) as ds:
        last = ds.isel(time=-1)
        mask = np.isfinite(last[mask_field].values) if mask_field in last else None
        out.update(_elevation(last, mask))
        out.update(_exhumation(last))
        out.update(_mean_ages(last))
        out["final_time"] = _scalar(last["time"].values, ds["time"].attrs.get("units", "yr"),
                                    "model time of the summary")
    return out


def _elevation(last, mask) -> dict:
    """Mean, maximum and relief of the surface elevation (m) over ``mask`` (all finite nodes if None)."""
    if "topographic__elevation" not in last:
        return {}
    z = last["topographic__elevation"].values
    z = z[np.isfinite(z) if mask is None else mask & np.isfinite(z)]
    if not z.size:
        return {}
    return {"mean_elevation": _scalar(z.mean(), "m", "final mean surface elevation"),
            "max_elevation": _scalar(z.max(), "m", "final maximum surface elevation"),
            "relief": _scalar(z.max() - z.min(), "m", "final relief (maximum minus minimum elevation)")}


def _exhumation(last) -> dict:
    """Mean and maximum cumulative exhumation (m) over the nodes that have it."""
    if "rock__cumulative_exhumation" not in last:
        return {}
    e = last["rock__cumulative_exhumation"].values
    e = e[np.isfinite(e)]
    if not e.size:
        return {}
    return {"mean_exhumation": _scalar(e.mean(), "m", "final mean cumulative exhumation"),
            "max_exhumation": _scalar(e.max(), "m", "final maximum cumulative exhumation")}


def _mean_ages(last) -> dict:
    """Mean of every surface age field in Myr (``<system>__age``), over the nodes that have an age."""
    out = {}
    for name, var in last.data_vars.items():
        if name.endswith("__age") and var.attrs.get("units") == "Myr":
            a = var.values[np.isfinite(var.values)]
            if a.size:
                out[f"mean_{name}"] = _scalar(a.mean(), "Myr", f"final mean of: {var.attrs.get('long_name', name)}")
    return out


def column_summary(out_dir: str | Path, scene: Mapping) -> dict:
    """Summary variables of a finished column run of ``scene`` in ``out_dir``.

    The ``summary`` of the ``column`` scene kind, read from the last snapshot
    of ``<name>.nc`` (``name`` the scene's, default ``column``), in its first
    column: ``mean_temperature`` (K, over the nodes, which are evenly spaced),
    ``surface_gradient`` (K km-1, the temperature difference of the two top
    nodes over their spacing) and the snapshot's model time ``final_time`` (yr).

    Parameters
    ----------
    out_dir, scene
        The finished run's folder and its scene, as for :func:`map_summary`.

    Returns
    -------
    dict of str to xarray.DataArray
        The three 0-d variables, each with its ``units`` and ``long_name``.
    """
    import xarray as xr

    with xr.open_dataset(run_file(out_dir, scene, "column")) as ds:
        last = ds.isel(time=-1)
        temp = np.asarray(last["temperature"].values, dtype=float).reshape(-1, ds["depth"].size)[0]
        depth = np.asarray(ds["depth"].values, dtype=float)  # m
        gradient = (temp[1] - temp[0]) / (depth[1] - depth[0]) * 1e3  # K/m to K/km
        return {
            "mean_temperature": _scalar(temp.mean(), "K", "final mean temperature of the column"),
            "surface_gradient": _scalar(gradient, "K km-1",
                                        "final temperature gradient at the surface (top two nodes)"),
            "final_time": _scalar(last["time"].values, ds["time"].attrs.get("units", "yr"),
                                  "model time of the summary"),
        }


__all__ = ["column_summary", "map_summary", "run_file", "summarise_maps"]
