"""CF-style snapshots of a ``fold_thrust_belt`` run: the same section under several carriers of rock type.

:func:`transport_snapshot` turns the sections of one snapshot -- one
:class:`~litholab.components.LithosphereSection` per material-transport
method (``markers``, ``upwind``) -- into an :class:`xarray.Dataset` without a
time dimension, ready for :class:`~litholab.io.SnapshotWriter`, with a
``transport`` dimension:

* ``material`` on ``(transport, depth, x)``: the dominant rock type at the
  section's basic nodes (CF flags naming the materials);
* ``material_cell`` and ``<layer>_fraction`` on ``(transport, depth_cell,
  x_cell)``: the dominant rock type in each cell and the tracked layer's
  fraction there (from the markers' counts per cell, or the advected
  fractions);
* ``surface_elevation`` on ``(transport, x_profile)``: the rock surface;
* on ``(transport,)``: ``<layer>_area``, ``<layer>_area_reference``,
  ``<layer>_area_error``, ``<layer>_smeared_fraction`` (see
  :mod:`litholab.scenes.fold_thrust_belt`), ``wall_time`` and ``stokes_solves``.

The builder reads arrays and attributes only; it imports neither Landlab nor
the components.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import xarray as xr

from litholab.io.conventions import udunits
from litholab.io.section import on_depth, section_coords

#: ``(units, long_name)`` of the layer's metrics; ``{layer}`` is the layer's name.
METRIC_ATTRS = {
    "area": ("m2", "area of the {layer} layer in the section (per unit width along y)"),
    "reference_area": ("m2", "initial area of the {layer} layer plus its area that entered through the sides "
                             "(per unit width along y)"),
    "area_error": ("1", "relative error of the {layer} layer's area against the reference area"),
    "smeared_fraction": ("1", "fraction of the {layer} layer's area in cells where it is not the majority "
                              "(smeared beyond its initial thickness)"),
}


def cell_coords(section_grid, *, reference_level: float = 0.0) -> dict[str, xr.DataArray]:
    """Coordinates ``depth_cell`` (m, positive down, increasing) and ``x_cell`` (m) of the section's cell centres.

    Examples
    --------
    >>> from litholab.grid import StaggeredGrid
    >>> c = cell_coords(StaggeredGrid(2, 3, 200.0, 300.0, y0=-200.0))
    >>> c["depth_cell"].values.tolist(), c["x_cell"].values.tolist()
    ([-50.0, 50.0, 150.0], [50.0, 150.0])
    """
    y = np.asarray(section_grid.y_centres)[::-1]
    return {
        "depth_cell": xr.DataArray(reference_level - y, dims="depth_cell", attrs={
            "units": "m", "long_name": f"depth of the section's cell centres below y = {reference_level:g} m "
                                       "(negative in the sticky air)", "positive": "down"}),
        "x_cell": xr.DataArray(np.asarray(section_grid.x_centres), dims="x_cell", attrs={
            "units": "m", "long_name": "x of the section's cell centres"}),
    }


def transport_snapshot(sections: Mapping[str, object], metrics: Mapping[str, Mapping[str, float]], *, layer: str,
                       wall_s: Mapping[str, float] | None = None, stokes_solves: Mapping[str, int] | None = None,
                       reference_level: float = 0.0) -> xr.Dataset:
    """One snapshot of every method's section, on a ``transport`` dimension.

    Parameters
    ----------
    sections : mapping
        ``{method: LithosphereSection}`` (``section_grid``, ``materials``,
        ``section_fields()``, ``cell_fractions()``, ``profile_x``,
        ``surface_elevation``); the sections share one grid and material table.
    metrics : mapping
        ``{method: {"area": m^2, "reference_area": m^2, "area_error": 1,
        "smeared_fraction": 1}}``.
    layer : str
        The tracked material (names the layer's variables).
    wall_s : mapping, optional
        ``{method: wall seconds so far}``.
    stokes_solves : mapping, optional
        ``{method: Stokes solves so far}``.
    reference_level : float, optional
        ``y`` (m) of zero depth.

    Returns
    -------
    xarray.Dataset
        Every method's section on a ``transport`` dimension; a ValueError if
        the sections do not share their grid shape or a method lacks metrics.
    """
    methods = list(sections)
    if not methods:
        raise ValueError("sections must hold at least one method's section, got none")
    missing = [m for m in methods if m not in metrics]
    if missing:
        raise ValueError(f"metrics lack the method(s) {missing}; sections are {methods}")
    first = sections[methods[0]]
    sgrid, materials = first.section_grid, first.materials
    for m in methods[1:]:
        g = sections[m].section_grid
        if (g.nx, g.ny) != (sgrid.nx, sgrid.ny):
            raise ValueError(f"section of method {m!r} has {g.nx} x {g.ny} cells, {methods[0]!r} has "
                             f"{sgrid.nx} x {sgrid.ny}: every method must share the grid")
    coords = {**section_coords(sgrid, reference_level=reference_level),
              **cell_coords(sgrid, reference_level=reference_level)}
    coords["transport"] = xr.DataArray(np.array(methods, dtype=object), dims="transport", attrs={
        "units": "1", "long_name": "carrier of rock type: markers, or the Eulerian upwind cell fractions"})
    px = np.asarray(first.profile_x, dtype=float)
    coords["x_profile"] = xr.DataArray(px, dims="x_profile", attrs={"units": "m", "long_name": "x along the profile"})

    material = np.stack([on_depth(sgrid, sections[m].section_fields()["material"][0], "material")
                         for m in methods]).astype(np.int32)
    cells = [np.asarray(sections[m].cell_fractions()) for m in methods]
    fraction = np.stack([c[materials.id(layer)][::-1] for c in cells])
    material_cell = np.stack([c.argmax(axis=0)[::-1] for c in cells]).astype(np.int32)
    surface = np.stack([np.asarray(sections[m].surface_elevation, dtype=float) for m in methods])
    data = {
        "material": (("transport", "depth", "x"), material, {
            "units": "1", "long_name": "dominant material id", "flag_values": np.arange(len(materials), dtype=np.int32),
            "flag_meanings": " ".join(materials.names)}),
        "material_cell": (("transport", "depth_cell", "x_cell"), material_cell, {
            "units": "1", "long_name": "dominant material id in each cell (largest fraction)",
            "flag_values": np.arange(len(materials), dtype=np.int32), "flag_meanings": " ".join(materials.names)}),
        f"{layer}_fraction": (("transport", "depth_cell", "x_cell"), fraction, {
            "units": "1", "long_name": f"fraction of {layer} in each cell"}),
        "surface_elevation": (("transport", "x_profile"), surface, {
            "units": "m", "long_name": "elevation of the section's rock surface along the profile",
            "standard_name": "surface_altitude"}),
    }
    for key, (units, long_name) in METRIC_ATTRS.items():
        name = f"{layer}_{key}"
        data[name] = (("transport",), np.array([float(metrics[m][key]) for m in methods]),
                      {"units": udunits(units), "long_name": long_name.format(layer=layer)})
    if wall_s is not None:
        data["wall_time"] = (("transport",), np.array([float(wall_s[m]) for m in methods]), {
            "units": "s", "long_name": "wall time spent stepping the method so far"})
    if stokes_solves is not None:
        data["stokes_solves"] = (("transport",), np.array([int(stokes_solves[m]) for m in methods], dtype=np.int64),
                                 {"units": "1", "long_name": "Stokes solves so far (Picard iterations included)"})
    return xr.Dataset(data, coords=coords)


__all__ = ["METRIC_ATTRS", "cell_coords", "transport_snapshot"]
