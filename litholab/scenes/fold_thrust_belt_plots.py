"""PNG figures of a ``fold_thrust_belt`` run, drawn from the NetCDF file it wrote.

:func:`plot_materials`
    The materials of every transport method at one snapshot (default the
    last): the dominant rock type of each cell, one panel per method, same
    colours and extent, each titled with its layer metrics.
:func:`plot_layer`
    The tracked layer's fraction in each cell, one panel per method.
:func:`plot_metrics`
    The tracked layer's area error and smeared fraction over time, one line
    per method.
:func:`plot_strain_rate`
    log10 of the strain-rate second invariant of one method at several
    snapshots (default after every 10 km of shortening), with the layer
    boundaries (contours of the dominant material) and the topography over it.

Both read the Dataset of :func:`litholab.io.fold_thrust_belt.transport_snapshot`
(after :class:`~litholab.io.SnapshotWriter` added ``time``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr

from litholab.io.figures import pyplot, save_png

#: Colours of the scene's rock types (others: matplotlib's tab10).
COLOURS = {"sticky_air": "#e8f1fa", "sediment": "#8fc46a", "carbonate": "#7fa7c9", "sandstone": "#d9b36c",
           "evaporite": "#d0306a", "basement": "#8a8a8a", "weak_cover": "#c9a25a"}


def _layer(ds: xr.Dataset) -> str:
    """The tracked layer's name, from its ``<layer>_smeared_fraction`` variable."""
    names = [str(n)[: -len("_smeared_fraction")] for n in ds.data_vars if str(n).endswith("_smeared_fraction")]
    if len(names) != 1:
        raise ValueError(f"the dataset must hold one <layer>_smeared_fraction variable, got {names}")
    return names[0]


def plot_materials(ds: xr.Dataset, path: str | Path, *, index: int = -1, air_depth: float | None = None) -> Path:
    """Draw every method's materials at snapshot ``index``, one panel per method, same colours and extent.

    Parameters
    ----------
    ds : xarray.Dataset
        A fold-and-thrust-belt run's output (``material_cell`` on
        ``(time, transport, depth_cell, x_cell)``, ``surface_elevation``, the
        layer's metrics).
    path : path
        The PNG to write.
    index : int, optional
        Snapshot (default the last).
    air_depth : float, optional
        Top of the drawn extent (m of depth, negative above 0); default 3 km
        above the highest rock surface of the snapshot, at most the section's top.

    Returns
    -------
    pathlib.Path
    """
    from matplotlib.colors import BoundaryNorm, ListedColormap

    plt = pyplot()
    snap = ds.isel(time=index)
    layer = _layer(ds)
    names = str(ds["material_cell"].attrs["flag_meanings"]).split()
    palette = [COLOURS.get(n, plt.cm.tab10(i % 10)) for i, n in enumerate(names)]
    cmap, norm = ListedColormap(palette), BoundaryNorm(np.arange(len(names) + 1) - 0.5, len(names))
    methods = [str(m) for m in snap["transport"].values]
    x_km = snap["x_cell"].values / 1e3
    depth_km = snap["depth_cell"].values / 1e3
    bottom = float(snap["depth"].values.max()) / 1e3
    top = air_depth if air_depth is not None else -(float(np.nanmax(snap["surface_elevation"].values)) + 3.0e3)
    top = max(top, float(snap["depth"].values.min()))       # not above the section's top
    fig, axes = plt.subplots(len(methods), 1, figsize=(11, 2.2 + 2.3 * len(methods)), sharex=True, sharey=True,
                             squeeze=False)
    t_myr = float(ds["time"].values[index]) / 1e6
    for ax, method in zip(axes[:, 0], methods):
        s = snap.sel(transport=method)
        mesh = ax.pcolormesh(x_km, depth_km, s["material_cell"].values, shading="nearest", cmap=cmap, norm=norm,
                             rasterized=True)
        ax.plot(s["x_profile"].values / 1e3, -s["surface_elevation"].values / 1e3, color="navy", lw=0.8)
        ax.set_ylim(bottom, top / 1e3)
        ax.set_ylabel("depth (km)")
        err, smear = float(s[f"{layer}_area_error"]), float(s[f"{layer}_smeared_fraction"])
        ax.set_title(f"{method}: {layer} area error {100 * err:+.2f} %, smeared fraction {100 * smear:.1f} %",
                     fontsize=10)
    axes[-1, 0].set_xlabel("x (km)")
    bar = fig.colorbar(mesh, ax=axes[:, 0].tolist(), shrink=0.9, pad=0.01)
    bar.set_ticks(range(len(names)), labels=names)
    fig.suptitle(f"materials after {t_myr:.3g} Myr of shortening, by carrier of rock type")
    return save_png(fig, path, tight=True)


def plot_layer(ds: xr.Dataset, path: str | Path, *, index: int = -1, layer: str | None = None,
               depth_range: tuple[float, float] | None = None) -> Path:
    """Draw the tracked layer's fraction in each cell for every method at snapshot ``index``.

    A layer carried by markers stays a band of cells full of it; the upwind
    foil spreads it into cells where it is only a part (the smearing the
    smeared fraction measures).

    Parameters
    ----------
    ds : xarray.Dataset
        A fold-and-thrust-belt run's output (``<layer>_fraction`` on
        ``(time, transport, depth_cell, x_cell)``).
    path : path
        The PNG to write.
    index : int, optional
        Snapshot (default the last).
    layer : str, optional
        The tracked layer (default: the one the dataset holds).
    depth_range : (float, float), optional
        Depths drawn (m, top and bottom); default 2.5 km around the layer's
        initial depth range.

    Returns
    -------
    pathlib.Path
    """
    plt = pyplot()
    layer = layer or _layer(ds)
    snap = ds.isel(time=index)
    frac = snap[f"{layer}_fraction"]
    x_km = snap["x_cell"].values / 1e3
    depth = snap["depth_cell"].values
    if depth_range is None:
        rows = np.flatnonzero(ds[f"{layer}_fraction"].isel(time=0).max(("transport", "x_cell")).values > 0.5)
        depth_range = (float(depth[rows].min()) - 2.5e3, float(depth[rows].max()) + 2.5e3)
    methods = [str(m) for m in snap["transport"].values]
    fig, axes = plt.subplots(len(methods), 1, figsize=(11, 1.6 + 2.0 * len(methods)), sharex=True, sharey=True,
                             squeeze=False)
    for ax, method in zip(axes[:, 0], methods):
        mesh = ax.pcolormesh(x_km, depth / 1e3, frac.sel(transport=method).values, shading="nearest",
                             cmap="magma_r", vmin=0.0, vmax=1.0, rasterized=True)
        ax.set_ylim(depth_range[1] / 1e3, depth_range[0] / 1e3)
        ax.set_ylabel("depth (km)")
        smear = float(snap[f"{layer}_smeared_fraction"].sel(transport=method))
        ax.set_title(f"{method}: {100 * smear:.1f} % of the {layer} in cells where it is not the majority",
                     fontsize=10)
    axes[-1, 0].set_xlabel("x (km)")
    fig.colorbar(mesh, ax=axes[:, 0].tolist(), shrink=0.9, pad=0.01, label=f"{layer} fraction")
    fig.suptitle(f"{layer} fraction per cell after {float(ds['time'].values[index]) / 1e6:.3g} Myr")
    return save_png(fig, path, tight=True)


def plot_metrics(ds: xr.Dataset, path: str | Path, *, layer: str | None = None) -> Path:
    """Draw the layer's area error and smeared fraction over time, one line per method.

    Parameters
    ----------
    ds : xarray.Dataset
        A fold-and-thrust-belt run's output.
    path : path
        The PNG to write.
    layer : str, optional
        The tracked layer (default: the one the dataset holds).

    Returns
    -------
    pathlib.Path
    """
    plt = pyplot()
    layer = layer or _layer(ds)
    t_myr = ds["time"].values / 1e6
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.6))
    for method in ds["transport"].values:
        s = ds.sel(transport=method)
        a1.plot(t_myr, 100 * s[f"{layer}_area_error"].values, marker="o", ms=3, label=str(method))
        a2.plot(t_myr, 100 * s[f"{layer}_smeared_fraction"].values, marker="o", ms=3, label=str(method))
    a1.axhline(0.0, color="0.6", lw=0.6)
    a1.set_ylabel(f"{layer} area error (%)")
    a2.set_ylabel(f"{layer} smeared fraction (%)")
    for ax in (a1, a2):
        ax.set_xlabel("time (Myr)")
        ax.legend()
    fig.suptitle(f"numerical diffusion of the {layer} layer")
    return save_png(fig, path)


def shortening_snapshots(ds: xr.Dataset, step: float = 10.0e3) -> list[int]:
    """Indices of the snapshots after every ``step`` (m) of shortening, and the last.

    The shortening is ``convergence_rate * time``, the rate (m/yr) read from
    the file's ``section_kinematics`` attribute (``"<kind> at <rate> m/yr"``).
    A ValueError if ``step`` is not > 0 or the attribute is missing.
    """
    if not step > 0:
        raise ValueError(f"step must be > 0 m of shortening, got {step!r}")
    kin = str(ds.attrs.get("section_kinematics", ""))
    if " at " not in kin:
        raise ValueError(f"the dataset must carry section_kinematics = '<kind> at <rate> m/yr', got {kin!r}")
    rate = float(kin.split(" at ")[1].split()[0])
    shortening = rate * np.asarray(ds["time"].values, dtype=float)
    marks = np.arange(step, shortening[-1] + 0.5 * step, step)
    idx = [int(np.argmin(np.abs(shortening - m))) for m in marks if np.min(np.abs(shortening - m)) < 0.5 * step]
    return sorted(set(idx) | {len(shortening) - 1})


def plot_strain_rate(ds: xr.Dataset, path: str | Path, *, method: str | None = None, indices=None,
                     vmin: float = -16.0, vmax: float = -13.0) -> Path:
    """Draw log10 of the strain-rate second invariant with the layer boundaries and the topography.

    One panel per snapshot: ``strain_rate`` (1/s) at the basic nodes, the
    boundaries between materials as contours of the dominant material id,
    and the section's rock surface; a thrust is a narrow band of high strain
    rate cutting up from the detachment.

    Parameters
    ----------
    ds : xarray.Dataset
        A fold-and-thrust-belt run's output (``strain_rate``, ``material`` on
        ``(time, transport, depth, x)``, ``surface_elevation``).
    path : path
        The PNG to write.
    method : str, optional
        The transport method drawn (default the first, the markers).
    indices : sequence of int, optional
        Snapshots (default :func:`shortening_snapshots`).
    vmin, vmax : float, optional
        Colour range of log10 strain rate (log10 of 1/s).

    Returns
    -------
    pathlib.Path
    """
    if "strain_rate" not in ds:
        raise ValueError("the dataset holds no strain_rate variable (a run of the current fold_thrust_belt writes it)")
    plt = pyplot()
    method = str(ds["transport"].values[0]) if method is None else method
    if method not in [str(m) for m in ds["transport"].values]:
        raise ValueError(f"method must be one of {[str(m) for m in ds['transport'].values]}, got {method!r}")
    indices = shortening_snapshots(ds) if indices is None else list(indices)
    s = ds.sel(transport=method)
    x_km, depth_km = s["x"].values / 1e3, s["depth"].values / 1e3
    names = str(ds["material"].attrs.get("flag_meanings", "")).split()
    n_mat = len(names)
    air = names.index("sticky_air") if "sticky_air" in names else None
    rate = str(ds.attrs.get("section_kinematics", "")).split(" at ")[-1].split()[0]
    top = -(float(np.nanmax(s["surface_elevation"].values)) + 1.5e3) / 1e3
    top = max(top, float(depth_km.min()))
    fig, axes = plt.subplots(len(indices), 1, figsize=(11, 1.2 + 1.9 * len(indices)), sharex=True, squeeze=False)
    for ax, i in zip(axes[:, 0], indices):
        snap = s.isel(time=i)
        eps = snap["strain_rate"].values
        with np.errstate(divide="ignore", invalid="ignore"):
            log_eps = np.log10(np.where(eps > 0, eps, np.nan))
        if air is not None:                                      # the air's flow is not the wedge's
            log_eps = np.where(snap["material"].values == air, np.nan, log_eps)
        ax.set_facecolor("#d8e6f2")
        mesh = ax.pcolormesh(x_km, depth_km, log_eps, shading="nearest", cmap="inferno", vmin=vmin, vmax=vmax,
                             rasterized=True)
        ax.contour(x_km, depth_km, snap["material"].values, levels=np.arange(n_mat) + 0.5, colors="cyan",
                   linewidths=0.5)
        ax.plot(snap["x_profile"].values / 1e3, -snap["surface_elevation"].values / 1e3, color="white", lw=1.0)
        ax.set_ylim(float(depth_km.max()), top)
        ax.set_ylabel("depth (km)")
        t_myr = float(ds["time"].values[i]) / 1e6
        try:
            label = f"{float(rate) * float(ds['time'].values[i]) / 1e3:.0f} km of shortening, "
        except ValueError:
            label = ""
        ax.set_title(f"{method}: {label}{t_myr:.3g} Myr", fontsize=9)
    axes[-1, 0].set_xlabel("x (km), push wall at x = 0")
    fig.colorbar(mesh, ax=axes[:, 0].tolist(), shrink=0.9, pad=0.01, label="log10 strain rate II (1/s)")
    fig.suptitle("strain rate of the rock (air pale blue) with the layer boundaries (cyan) and the rock surface "
                 "(white)")
    return save_png(fig, path, tight=True)


__all__ = ["COLOURS", "plot_layer", "plot_materials", "plot_metrics", "plot_strain_rate", "shortening_snapshots"]
