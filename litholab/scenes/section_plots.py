"""PNG figures of a ``section`` run, drawn from the NetCDF file it wrote.

:func:`plot_section`
    The section's materials at the last snapshot, with isotherms and the rock
    surface (and a panel of the surface elevation above it); with a sea, the
    water above the submarine surface.
:func:`plot_profile`
    Topography and cumulative exhumation along the profile, one line per
    snapshot, coloured by time (and the sea level, dashed).
:func:`plot_ages`
    Thermochronometer ages along the profile at the last snapshot, with the
    topography and the cumulative exhumation they record.
:func:`plot_detrital`
    The detrital age densities of the sediment leaving each outlet.

Both read the Dataset that :func:`litholab.io.section.section_snapshot` builds
(after :class:`~litholab.io.SnapshotWriter` has added ``time``), so they can
redraw any finished or interrupted run: ``plot_section(xr.open_dataset(path), ...)``.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import xarray as xr

from litholab import ZERO_CELSIUS
from litholab.io.figures import pyplot, save_png

#: Isotherms drawn on the section (degC).
ISOTHERMS_C = (200.0, 400.0, 600.0, 800.0, 1000.0, 1200.0)


def _flag_names(var: xr.DataArray) -> tuple[np.ndarray, list[str]]:
    """CF flag values and meanings of an integer field (values found, as names when it has none)."""
    if "flag_values" in var.attrs and "flag_meanings" in var.attrs:
        return np.atleast_1d(var.attrs["flag_values"]), str(var.attrs["flag_meanings"]).split()
    values = np.unique(var.values)
    return values, [str(v) for v in values]


def _profile(ds: xr.Dataset, name: str, row: int | None) -> xr.DataArray:
    """Map field ``name`` along the profile: node row ``row``, or the mean over rows when None."""
    var = ds[name]
    return var.mean("y") if row is None else var.isel(y=int(row))


def plot_section(ds: xr.Dataset, path: str | Path, *, index: int = -1, isotherms_c: Sequence[float] = ISOTHERMS_C,
                 title: str | None = None) -> Path:
    """Draw the section's materials with isotherms and the rock surface at snapshot ``index``.

    Parameters
    ----------
    ds : xarray.Dataset
        A section run's output (variables ``material`` and, if present,
        ``temperature`` (K) on ``(time, depth, x)``; ``surface_elevation``
        along the profile; ``base_deflection`` (m) of a Winkler base, drawn
        below the box as the root and the Moho).
    path : path
        The PNG to write.
    index : int, optional
        Snapshot (default the last).
    isotherms_c : sequence of float, optional
        Isotherm temperatures (degC).
    title : str, optional
        Figure title (default: the model time).

    Returns
    -------
    pathlib.Path
    """
    from matplotlib.colors import BoundaryNorm, ListedColormap

    plt = pyplot()
    snap = ds.isel(time=index)
    material = snap["material"]
    xdim = material.dims[1]
    x_km = snap[xdim].values / 1e3
    depth_km = snap["depth"].values / 1e3
    values, names = _flag_names(ds["material"])
    present = [i for i, v in enumerate(values) if v >= 0 or np.any(material.values == v)]
    values, names = values[present], [names[i] for i in present]
    colours = {"sticky_air": "#e8f1fa", "no_marker": "#ffffff", "sediment": "#e6c26e", "weak_cover": "#c9a25a",
               "basement": "#c0605a", "lower_crust": "#8c5a7a", "mantle": "#6b8e4e", "evaporite": "#f0e0f0"}
    palette = [colours.get(n, plt.cm.tab10(i % 10)) for i, n in enumerate(names)]
    index_of = {int(v): i for i, v in enumerate(values)}
    codes = np.vectorize(lambda v: index_of.get(int(v), 0))(material.values)

    fig, (top, ax) = plt.subplots(2, 1, figsize=(11, 5.6), sharex=True, gridspec_kw={"height_ratios": [1, 3.2]})
    mesh = ax.pcolormesh(x_km, depth_km, codes, shading="nearest", rasterized=True,
                         cmap=ListedColormap(palette), norm=BoundaryNorm(np.arange(len(names) + 1) - 0.5, len(names)))
    bar = fig.colorbar(mesh, ax=[top, ax], shrink=0.8, pad=0.01)
    bar.set_ticks(range(len(names)), labels=names)
    if "temperature" in snap:
        T_c = snap["temperature"].values - ZERO_CELSIUS
        levels = [t for t in isotherms_c if np.nanmin(T_c) < t < np.nanmax(T_c)]
        if levels:
            cs = ax.contour(x_km, depth_km, T_c, levels=levels, colors="k", linewidths=0.8)
            ax.clabel(cs, fmt="%g \u00b0C", fontsize=7)
    if "surface_elevation" in snap:
        surf = snap["surface_elevation"]
        sx = snap[surf.dims[0]].values / 1e3
        ax.plot(sx, -surf.values / 1e3, color="navy", lw=1.0, label="rock surface")
        top.plot(sx, surf.values, color="navy", lw=1.2)
        top.set_ylabel("surface (m)")
        top.axhline(0.0, color="0.6", lw=0.6)
        if "sea_level" in snap:
            _sea(top, ax, sx, surf.values, float(snap["sea_level"]))
    bottom = depth_km.max()
    if "base_deflection" in snap:
        deepest = material.values[np.argmax(depth_km)]
        rock = np.bincount(np.where(deepest >= 0, deepest, 0).astype(int)).argmax()
        bottom = _root(ax, snap, bottom, palette[index_of.get(int(rock), 0)])
    ax.set_ylim(bottom, depth_km.min())
    ax.set_xlabel("x (km)")
    ax.set_ylabel("depth (km)")
    t = float(ds["time"].values[index])
    top.set_title(title or f"section at t = {t / 1e6:.3g} Myr: materials, isotherms and the rock surface")
    return save_png(fig, path, tight=True)


def _sea(top, ax, x_km, surface_m, sea_m: float) -> None:
    """Shade the sea above a submarine rock surface: in the surface panel (m) and on the section (km depth)."""
    wet = surface_m < sea_m
    top.axhline(sea_m, color="tab:blue", lw=0.8, ls="--", label=f"sea level {sea_m:g} m")
    top.fill_between(x_km, surface_m, sea_m, where=wet, color="tab:blue", alpha=0.35, lw=0.0)
    ax.fill_between(x_km, -surface_m / 1e3, -sea_m / 1e3, where=wet, color="tab:blue", alpha=0.45, lw=0.0,
                    label="sea")
    top.legend(loc="upper right", fontsize=7, framealpha=0.8)


def _root(ax, snap, base_km: float, colour) -> float:
    """Draw the Winkler base's deflection below the box as the crust's root and the Moho; the new axis bottom (km)."""
    w = snap["base_deflection"]
    x_km = snap[w.dims[0]].values / 1e3
    moho = base_km + np.maximum(w.values, 0.0) / 1e3
    ax.fill_between(x_km, base_km, moho, facecolor=colour, edgecolor="0.3", hatch="///", lw=0.0,
                    label="root below the Winkler base")
    ax.plot(x_km, moho, color="k", lw=1.2, ls="--", label="Moho (box base + Winkler deflection)")
    ax.axhline(base_km, color="0.4", lw=0.6)
    ax.legend(loc="lower left", fontsize=7, framealpha=0.8)
    return float(max(moho.max(), base_km) + 0.05 * base_km)


def plot_strata(ds: xr.Dataset, path: str | Path, *, index: int = -1, markers: xr.Dataset | None = None) -> Path:
    """Draw the chronostratigraphy: the sediment coloured by deposition age over the other rock in grey.

    Parameters
    ----------
    ds : xarray.Dataset
        A section run's output with ``material``, ``sediment_deposition_time``
        (yr) and ``surface_elevation``.
    path : path
        The PNG to write.
    index : int, optional
        Snapshot (default the last).
    markers : xarray.Dataset, optional
        The markers of the same snapshot
        (:func:`litholab.io.netcdf.read_marker_snapshot`: ``x``, ``y`` in m,
        ``material``, ``deposition_time`` in yr): the sediment is then drawn
        marker by marker, finer than the section's nodes; without them, node
        by node.

    Returns
    -------
    pathlib.Path
    """
    plt = pyplot()
    snap = ds.isel(time=index)
    t = float(ds["time"].values[index])
    age = (t - snap["sediment_deposition_time"].values) / 1e6
    xdim = snap["sediment_deposition_time"].dims[1]
    x_km, depth_km = snap[xdim].values / 1e3, snap["depth"].values / 1e3
    surf = snap["surface_elevation"]
    sx = snap[surf.dims[0]].values / 1e3
    top_km = -surf.values / 1e3                                   # the rock surface as depth (km)
    below = depth_km[:, None] >= np.interp(x_km, sx, top_km)[None, :]
    age = np.where(below, age, np.nan)                            # nodes above the rock surface hold no sediment
    fig, ax = plt.subplots(figsize=(11, 4.2))
    if markers is None:
        mesh = ax.pcolormesh(x_km, depth_km, age, shading="nearest", cmap="viridis_r", rasterized=True, zorder=2)
        deepest = depth_km[np.isfinite(age).any(axis=1)]
    else:
        values, names = _flag_names(ds["material"])
        sediment = [int(v) for v, n in zip(values, names) if n == "sediment"]
        on = np.isin(markers["material"].values, sediment) & np.isfinite(markers["deposition_time"].values)
        marker_age = (t - markers["deposition_time"].values[on]) / 1e6
        mesh = ax.scatter(markers["x"].values[on] / 1e3, -markers["y"].values[on] / 1e3, c=marker_age, s=8,
                          cmap="viridis_r", linewidths=0, rasterized=True, zorder=2)
        deepest = -markers["y"].values[on] / 1e3
    fig.colorbar(mesh, ax=ax, pad=0.01, label="deposition age (Myr)")
    shallowest = float(top_km.min())
    bottom = max(float(deepest.max()) if deepest.size else float(top_km.max()), float(top_km.max()))
    bottom += 0.25 * (bottom - shallowest) + 0.1
    ax.fill_between(sx, top_km, bottom, color="0.85", lw=0.0, zorder=1, label="other rock")
    ax.plot(sx, top_km, color="navy", lw=1.0, zorder=3, label="rock surface")
    if "sea_level" in snap:
        sea_km = -float(snap["sea_level"]) / 1e3
        ax.fill_between(sx, top_km, sea_km, where=top_km > sea_km, color="tab:blue", alpha=0.45, lw=0.0,
                        zorder=1, label="sea")
    ax.set_ylim(bottom, shallowest - 0.1)
    ax.set_xlabel("x (km)")
    ax.set_ylabel("depth (km)")
    ax.legend(loc="lower left", fontsize=7, framealpha=0.8)
    carrier = "markers" if markers is not None else "nodes"
    ax.set_title(f"chronostratigraphy at t = {t / 1e6:.3g} Myr: sediment ({carrier}) by deposition age")
    return save_png(fig, path, tight=True)


def plot_detrital(ds: xr.Dataset, path: str | Path, *, index: int = -1) -> Path:
    """Draw the detrital age densities of each outlet at snapshot ``index``, one panel per system.

    Parameters
    ----------
    ds : xarray.Dataset
        A section run's output with ``detrital_<system>_density`` (1/Myr) on
        ``(time, outlet, detrital_age)``.
    path : path
        The PNG to write.
    index : int, optional
        Snapshot (default the last).

    Returns
    -------
    pathlib.Path
    """
    plt = pyplot()
    names = [n for n in ds.data_vars if n.startswith("detrital_") and n.endswith("_density")]
    snap = ds.isel(time=index)
    t = float(ds["time"].values[index])
    fig, axes = plt.subplots(len(names), 1, figsize=(8, 2.6 * len(names) + 0.6), squeeze=False)
    for ax, name in zip(axes[:, 0], names):
        system = name[len("detrital_"):-len("_density")]
        for outlet in snap["outlet"].values:
            ax.plot(snap["detrital_age"].values, snap[name].sel(outlet=outlet).values, lw=1.2,
                    label=f"{outlet} outlet")
        ax.axvline(t / 1e6, color="0.5", lw=0.8, ls="--", label="run time (not reset)")
        ax.set_ylabel(f"{system.replace('_', ' ')}\ndensity (1/Myr)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    axes[-1, 0].set_xlabel("detrital grain age (Myr)")
    axes[0, 0].set_title(f"detrital ages of the sediment leaving each outlet at t = {t / 1e6:.3g} Myr "
                         "(erosion-weighted)")
    return save_png(fig, path, tight=True)


def plot_profile(ds: xr.Dataset, path: str | Path, *, row: int | None = None,
                 elevation: str = "topographic__elevation", exhumation: str | None = None) -> Path:
    """Draw topography and cumulative exhumation along the profile over time.

    Parameters
    ----------
    ds : xarray.Dataset
        A section run's output with map fields on ``(time, y, x)``.
    path : path
        The PNG to write.
    row : int, optional
        Map node row of the profile; None: the mean over rows.
    elevation : str, optional
        The elevation field.
    exhumation : str, optional
        The cumulative exhumation field (m); None: only topography is drawn.

    Returns
    -------
    pathlib.Path
    """
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize

    plt = pyplot()
    panels = [(elevation, "topography (m)")]
    if exhumation is not None and exhumation in ds:
        panels.append((exhumation, "cumulative exhumation (m)"))
    fig, axes = plt.subplots(len(panels), 1, figsize=(9, 2.8 * len(panels) + 0.6), sharex=True, squeeze=False)
    times_myr = ds["time"].values / 1e6
    norm = Normalize(times_myr.min(), max(times_myr.max(), times_myr.min() + 1e-12))
    cmap = plt.cm.viridis
    x_km = ds["x"].values / 1e3
    for ax, (name, label) in zip(axes[:, 0], panels):
        prof = _profile(ds, name, row)
        for i, t in enumerate(times_myr):
            ax.plot(x_km, prof.isel(time=i).values, color=cmap(norm(t)), lw=1.0)
        if name == elevation and "sea_level" in ds:
            for i, t in enumerate(times_myr):
                ax.axhline(float(ds["sea_level"][i]), color=cmap(norm(t)), lw=0.8, ls="--")
            ax.plot([], [], color="0.3", lw=0.8, ls="--", label="sea level (same colours)")
            ax.legend(loc="upper right", fontsize=7)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("x (km)")
    where = "mean over the map rows" if row is None else f"map row {row}"
    axes[0, 0].set_title(f"along the profile ({where}), one line per snapshot")
    fig.colorbar(ScalarMappable(norm=norm, cmap=cmap), ax=axes[:, 0].tolist(), label="time (Myr)")
    return save_png(fig, path, tight=True)


def plot_ages(ds: xr.Dataset, path: str | Path, ages: Sequence[str], *, row: int | None = None, index: int = -1,
              elevation: str = "topographic__elevation",
              exhumation: str = "rock__cumulative_exhumation") -> Path:
    """Draw thermochronometer ages along the profile at snapshot ``index`` (one line per system).

    Parameters
    ----------
    ds : xarray.Dataset
        A section run's output with the age map fields (Myr) on ``(time, y, x)``.
    path : path
        The PNG to write.
    ages : sequence of str
        The age fields (``apatite_he__age``, ...).
    row : int, optional
        Map node row of the profile; None: the mean over rows.
    index : int, optional
        Snapshot (default the last).
    elevation, exhumation : str, optional
        Fields drawn in the panel above (those present).

    Returns
    -------
    pathlib.Path
    """
    plt = pyplot()
    snap = ds.isel(time=index)
    x_km = ds["x"].values / 1e3
    fig, (top, ax) = plt.subplots(2, 1, figsize=(9, 5.6), sharex=True, gridspec_kw={"height_ratios": [1, 2]})
    if elevation in snap:
        top.plot(x_km, _profile(snap, elevation, row).values, color="0.3", lw=1.2, label="topography (m)")
    if exhumation in snap:
        top.plot(x_km, _profile(snap, exhumation, row).values, color="tab:red", lw=1.0,
                 label="cumulative exhumation (m)")
    top.legend(fontsize=8, loc="best")
    top.grid(alpha=0.3)
    top.set_ylabel("m")
    colours = {}
    for name in ages:
        label = str(ds[name].attrs.get("long_name", name)).split(" age")[0]
        system = name.split("__")[0]                 # a system's raw age dashed in its age's colour
        colour = colours.setdefault(system, f"C{len(colours)}")
        raw = name.endswith("__raw_age")
        ax.plot(x_km, _profile(snap, name, row).values, lw=1.0 if raw else 1.4, ls="--" if raw else "-",
                marker=None if raw else ".", ms=3, color=colour, label=label)
    t_myr = float(ds["time"].values[index]) / 1e6
    ax.axhline(t_myr, color="0.5", lw=0.8, ls="--", label="run time (not reset)")
    ax.set_ylabel("age (Myr)")
    ax.set_xlabel("x (km)")
    ax.set_ylim(bottom=0.0)
    ax.legend(fontsize=8, loc="best")
    ax.grid(alpha=0.3)
    where = "mean over the map rows" if row is None else f"map row {row}"
    top.set_title(f"surface ages along the profile ({where}) at t = {t_myr:.3g} Myr")
    return save_png(fig, path, tight=True)


__all__ = ["ISOTHERMS_C", "plot_ages", "plot_profile", "plot_section"]
