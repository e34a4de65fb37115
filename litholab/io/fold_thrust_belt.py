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
* ``surface_elevation`` and ``topography`` on ``(transport, x_profile)``:
  the section's rock surface and Landlab's ``topographic__elevation`` along
  the profile (m);
* ``plastic_strain`` on ``(transport, depth_cell, x_cell)``: the markers'
  mean accumulated plastic strain in each cell (NaN without markers or
  without the property);
* ``strain_rate`` and ``viscosity`` on ``(transport, depth, x)``: the
  second invariant of the deviatoric strain rate (1/s) and the viscosity
  (Pa s) of the last Stokes solve at the basic nodes (NaN before the first);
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
from litholab.model import strain_rate_invariant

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


def cell_mean_strain(section_grid, markers) -> np.ndarray:
    """Mean ``accumulated_strain`` of the markers in each cell, shape ``(ny, nx)`` rows upward (dimensionless).

    NaN in a cell without markers, and everywhere when the markers carry no
    ``accumulated_strain`` (no material softens).

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> from litholab.grid import StaggeredGrid
    >>> g = StaggeredGrid(2, 2, 2.0, 2.0)
    >>> sw = SimpleNamespace(x=np.array([0.5, 0.5, 1.5]), y=np.array([0.5, 0.5, 1.5]),
    ...                      properties={"accumulated_strain": np.array([1.0, 3.0, 0.5])})
    >>> cell_mean_strain(g, sw).tolist()
    [[2.0, nan], [nan, 0.5]]
    """
    g = section_grid
    strain = getattr(markers, "properties", {}).get("accumulated_strain")
    if strain is None:
        return np.full((g.ny, g.nx), np.nan)
    col = np.clip(((np.asarray(markers.x) - g.x0) / g.dx).astype(np.int64), 0, g.nx - 1)
    row = np.clip(((np.asarray(markers.y) - g.y0) / g.dy).astype(np.int64), 0, g.ny - 1)
    cell = row * g.nx + col
    total = np.bincount(cell, weights=np.asarray(strain, dtype=float), minlength=g.nx * g.ny)
    count = np.bincount(cell, minlength=g.nx * g.ny)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(count > 0, total / count, np.nan).reshape(g.ny, g.nx)


def flow_fields(section) -> tuple[np.ndarray, np.ndarray]:
    """``(strain rate second invariant (1/s), viscosity (Pa s))`` of a section's last Stokes solve at the basic nodes.

    Both have shape ``(ny + 1, nx + 1)`` rows upward; NaN before the first
    solve (no velocity or viscosity in the model's fields yet).
    """
    g = section.section_grid
    fields = section.model.fields
    shape = g.shape("basic")
    eps = (np.asarray(strain_rate_invariant(g, fields["vx"], fields["vy"]), dtype=float).reshape(shape)
           if "vx" in fields and "vy" in fields else np.full(shape, np.nan))
    eta = (np.asarray(fields["viscosity_basic"], dtype=float).reshape(shape) if "viscosity_basic" in fields
           else np.full(shape, np.nan))
    return eps, eta


def map_topography(section) -> np.ndarray:
    """Landlab's ``topographic__elevation`` (m) along a section's profile, at its ``profile_x``."""
    profile = section.profile
    return np.asarray(profile.at_samples(profile.elevation(section.grid.at_node["topographic__elevation"])),
                      dtype=float)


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
    topography = np.stack([map_topography(sections[m]) for m in methods])
    plastic = np.stack([cell_mean_strain(sgrid, sections[m].markers)[::-1] for m in methods])
    flows = [flow_fields(sections[m]) for m in methods]
    strain_rate = np.stack([on_depth(sgrid, eps, "strain_rate") for eps, _ in flows])
    viscosity = np.stack([on_depth(sgrid, eta, "viscosity") for _, eta in flows])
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
        "topography": (("transport", "x_profile"), topography, {
            "units": "m", "long_name": "Landlab topographic__elevation along the section's profile"}),
        "plastic_strain": (("transport", "depth_cell", "x_cell"), plastic, {
            "units": "1", "long_name": "accumulated plastic strain, mean of the markers in each cell "
                                       "(NaN: no markers or no softening material)"}),
        "strain_rate": (("transport", "depth", "x"), strain_rate, {
            "units": "s-1", "long_name": "second invariant of the deviatoric strain rate of the last Stokes solve"}),
        "viscosity": (("transport", "depth", "x"), viscosity, {
            "units": "Pa s", "long_name": "effective viscosity of the last Stokes solve"}),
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


__all__ = ["METRIC_ATTRS", "cell_coords", "cell_mean_strain", "flow_fields", "map_topography",
           "transport_snapshot"]
