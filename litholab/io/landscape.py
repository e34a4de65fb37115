"""CF-style snapshots of a Landlab raster with lithosphere columns under it.

The builder turns the state of a ``landscape`` scene (a
:class:`landlab.RasterModelGrid` and its
:class:`~litholab.components.LithosphereColumns`) into an
:class:`xarray.Dataset` without a time dimension, ready for
:class:`~litholab.io.SnapshotWriter`. It reads the grid and the columns and
imports neither Landlab nor the components.

The file follows the conventions of :mod:`litholab.io.conventions`. Its
masking rule: the fields the columns compute (those of
``LithosphereColumns._info`` that it writes) are masked at every node without
a column (the boundary nodes); every other field at the closed nodes.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
import xarray as xr

from litholab.io.conventions import depth_coord, node_fields, raster_coords


def landscape_snapshot(grid, columns, fields: Iterable[str], column_temperature: bool, *,
                       m_sp: float | None = None) -> xr.Dataset:
    """The grid's node fields (and, if asked, the column temperature) as one Dataset.

    Parameters
    ----------
    grid : landlab.RasterModelGrid
        The raster whose node fields are written.
    columns : LithosphereColumns
        The columns under the core nodes (materials, depth levels, temperature).
    fields : iterable of str
        Node fields to write, on (y, x) with their units in UDUNITS spelling
        (:func:`~litholab.io.conventions.udunits`; ``"1"`` for dimensionless ones); ``rock_type__id``
        carries CF ``flag_values`` and ``flag_meanings`` naming the rock types.
        The fields the columns compute (``rock_type__id``,
        ``rock__erodibility``, ``surface__heat_flux``,
        ``rock__cumulative_exhumation``, ``rock__temperature_at_depth``, the
        age fields) are NaN -- ``_FillValue`` for ``rock_type__id`` -- at the
        boundary nodes, which have no column; every other field (such as
        ``topographic__elevation``) at the closed nodes.
    column_temperature : bool
        Also write ``column_temperature`` (degC) on (y, x, depth); NaN under
        boundary nodes, which have no column.
    m_sp : float, optional
        The stream-power exponent of the run, for the units of
        ``rock__erodibility`` (:func:`~litholab.io.conventions.erodibility_units`; without it the
        units are ``"1"`` and ``units_note`` states the unit).

    Returns
    -------
    xarray.Dataset
        Every variable and coordinate with ``units`` and ``long_name``.

    Raises
    ------
    ValueError
        If ``fields`` names a node field the grid does not have (as the scene's
        ``[output] maps`` spells it).
    """
    coords = raster_coords(grid)
    no_column = np.ones(grid.number_of_nodes, dtype=bool)
    no_column[np.asarray(columns.column_nodes)] = False
    data = node_fields(grid, fields, info=getattr(columns, "_info", {}), m_sp=m_sp, materials=columns.materials,
                       computed_mask=no_column, computed_comment="the boundary nodes, which have no lithosphere column")
    if column_temperature:
        coords["depth"] = depth_coord(columns.depth)
        temp = np.full((grid.number_of_nodes, columns.depth.size), np.nan)
        temp[columns.column_nodes] = columns.temperature
        data["column_temperature"] = (("y", "x", "depth"), temp.reshape(grid.shape + (columns.depth.size,)),
                                      {"units": "degC", "long_name": "rock temperature in the column under each node",
                                       "comment": "NaN under the boundary nodes, which have no lithosphere column"})
    return xr.Dataset(data, coords=coords)


__all__ = ["landscape_snapshot"]
