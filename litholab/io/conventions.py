"""The CF conventions every Dataset builder of :mod:`litholab.io` follows, and the helpers that apply them.

What a user of xarray, cf_xarray and UDUNITS expects of a litholab file:

* the global attribute ``Conventions`` is :data:`CONVENTIONS`;
* every variable and coordinate has ``units`` and ``long_name``; units are
  UDUNITS strings (:func:`udunits`: Landlab's ``"m/yr"`` is written
  ``"m yr-1"``, ``"-"`` is ``"1"``). The stream-power erodibility
  ``rock__erodibility`` has the unit ``m^(1 - 2 m_sp) yr-1``, which UDUNITS
  can only spell for integer ``2 m_sp``: :func:`erodibility_units` writes it
  then (``"yr-1"`` for ``m_sp = 0.5``) and ``"1"`` otherwise, always with a
  ``units_note`` that states the real unit;
* coordinates carry ``axis`` and ``standard_name`` (``x``/``y``:
  ``projection_x_coordinate``/``projection_y_coordinate``, :func:`raster_coords`;
  ``depth``: ``depth``, ``axis = "Z"``, ``positive = "down"``,
  :func:`depth_coord`); ``topographic__elevation`` is ``surface_altitude``
  (:data:`STANDARD_NAMES`);
* map fields hold no made-up values: where the model computes nothing, a
  float field is NaN and an integer field holds :data:`INT_FILL` (its
  ``_FillValue``, so xarray reads NaN there); what is masked is stated in
  each field's ``comment`` (:func:`mask_nodes`). Which nodes a builder masks
  is the builder's rule (:mod:`litholab.io.landscape`, :mod:`litholab.io.section`).

The helpers read a Landlab grid's arrays and attributes and import neither
Landlab nor the components; xarray is imported where a coordinate is built, so
that the writers of :mod:`litholab.io.netcdf` can take :data:`CONVENTIONS`
without loading it.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import xarray as xr

CONVENTIONS = "CF-1.8"
"""The global ``Conventions`` attribute of every file litholab writes."""

#: CF standard names of node fields that have one (others carry ``long_name`` only).
STANDARD_NAMES = {
    "topographic__elevation": "surface_altitude",
    "surface_elevation": "surface_altitude",
}

#: ``_FillValue`` of integer map fields (the NetCDF default fill of a 32-bit integer).
INT_FILL = np.int32(-2147483647)

#: Landlab's spellings of "no unit".
_NO_UNITS = (None, "", "-", "?", "none", "None")

_TOKEN = re.compile(r"^([A-Za-z]+)(?:\^?\(?([+-]?\d+)\)?)?$")


def udunits(units) -> str:
    """The UDUNITS spelling of a Landlab unit string.

    ``"-"``, ``""`` and None become ``"1"`` (dimensionless); a quotient such
    as ``"m/yr"``, ``"W/m^2"`` or ``"m**2/s"`` becomes a product of powers
    (``"m yr-1"``, ``"W m-2"``, ``"m2 s-1"``); Landlab's ``"y"`` for year is
    ``"yr"``. A string this function cannot read is returned unchanged.

    Examples
    --------
    >>> udunits("m/yr"), udunits("W/m^2"), udunits("-"), udunits("m**2/s"), udunits("m/y"), udunits("Pa s")
    ('m yr-1', 'W m-2', '1', 'm2 s-1', 'm yr-1', 'Pa s')
    """
    if units in _NO_UNITS:
        return "1"
    text = str(units).strip().replace("**", "^")
    if "/" not in text and "^" not in text and not re.search(r"\by\b", text):
        return text
    terms = []
    for k, part in enumerate(text.split("/")):
        for token in re.split(r"[\s*]+", part.strip()):
            if token in ("", "1"):
                continue
            match = _TOKEN.match(token)
            if match is None:
                return str(units)
            symbol, power = match.group(1), int(match.group(2) or 1) * (1 if k == 0 else -1)
            symbol = "yr" if symbol == "y" else symbol
            terms.append(symbol if power == 1 else f"{symbol}{power}")
    return " ".join(terms) or "1"


#: The ``units_note`` of ``rock__erodibility``.
ERODIBILITY_NOTE = ("stream-power erodibility K_sp of E = K_sp A^m_sp S^n_sp (E in m yr-1, drainage area A in m2): "
                    "its unit is m^(1 - 2 m_sp) yr-1, which UDUNITS spells only for integer 2 m_sp")


def erodibility_units(m_sp: float | None = None) -> dict[str, str]:
    """``units`` and ``units_note`` of the stream-power erodibility ``K_sp`` (unit m^(1 - 2 m_sp) yr-1).

    Parameters
    ----------
    m_sp : float, optional
        The drainage-area exponent of the stream-power law. When ``2 m_sp``
        is an integer, ``units`` is the exact UDUNITS unit (``"yr-1"`` for
        ``m_sp = 0.5``, ``"m yr-1"`` for 0, ``"m-1 yr-1"`` for 1); otherwise
        and when it is not given, ``units = "1"`` and only ``units_note``
        states the unit.

    Returns
    -------
    dict
        ``{"units": ..., "units_note": ...}``.

    Examples
    --------
    >>> erodibility_units(0.5)["units"], erodibility_units(0.4)["units"], erodibility_units()["units"]
    ('yr-1', '1', '1')
    """
    note = ERODIBILITY_NOTE
    if m_sp is None or not math.isfinite(float(m_sp)):
        return {"units": "1", "units_note": note + "; m_sp is not recorded with this field"}
    power = 1.0 - 2.0 * float(m_sp)
    if abs(power - round(power)) > 1e-9:
        return {"units": "1", "units_note": f"{note}; here m_sp = {float(m_sp):g}: m^{power:g} yr-1"}
    power = int(round(power))
    units = "yr-1" if power == 0 else ("m yr-1" if power == 1 else f"m{power} yr-1")
    return {"units": units, "units_note": f"{note}; here m_sp = {float(m_sp):g}: {units}"}


def field_attrs(name: str, units, info: Mapping | None = None, *, m_sp: float | None = None) -> dict:
    """CF attributes of node field ``name``: UDUNITS ``units``, ``long_name`` and ``standard_name`` where CF has one.

    Parameters
    ----------
    name : str
        The Landlab field name.
    units : str or None
        Its Landlab units (converted with :func:`udunits`).
    info : mapping, optional
        A component's ``_info``; the field's ``doc`` becomes the ``long_name``.
    m_sp : float, optional
        Stream-power exponent, for the units of ``rock__erodibility``
        (:func:`erodibility_units`).

    Examples
    --------
    >>> field_attrs("topographic__elevation", "m")["standard_name"]
    'surface_altitude'
    >>> field_attrs("rock__erodibility", "m^(1-2m)/yr", m_sp=0.5)["units"]
    'yr-1'
    """
    doc = (info or {}).get(name, {}).get("doc")
    attrs = {"units": udunits(units), "long_name": doc or name.replace("__", " ").replace("_", " ")}
    if name == "rock__erodibility":
        attrs.update(erodibility_units(m_sp))
    if name in STANDARD_NAMES:
        attrs["standard_name"] = STANDARD_NAMES[name]
    return attrs


def mask_nodes(values, masked, comment: str) -> tuple[np.ndarray, dict]:
    """Node values with the ``masked`` nodes set to NaN (floats) or :data:`INT_FILL` (integers).

    Parameters
    ----------
    values : array_like
        One value per node.
    masked : array_like of bool
        True at the nodes where the model computes no value.
    comment : str
        What is masked, for the field's ``comment`` attribute.

    Returns
    -------
    values : ndarray
        A copy: float fields as float, integer and boolean ones as int32.
    attrs : dict
        ``comment`` and, for integers, ``_FillValue``.

    Examples
    --------
    >>> v, a = mask_nodes(np.array([1, 2, 3]), np.array([True, False, False]), "boundary nodes")
    >>> v.tolist(), int(a["_FillValue"])
    ([-2147483647, 2, 3], -2147483647)
    """
    arr = np.asarray(values)
    masked = np.asarray(masked, dtype=bool)
    if arr.dtype.kind == "f":
        out = arr.astype(arr.dtype, copy=True)
        out[masked] = np.nan
        return out, {"comment": f"NaN at {comment}"}
    out = arr.astype(np.int32)
    out[masked] = INT_FILL
    return out, {"comment": f"_FillValue at {comment}", "_FillValue": INT_FILL}


def closed_nodes(grid) -> np.ndarray:
    """True at the grid's closed nodes (Landlab status ``BC_NODE_IS_CLOSED``)."""
    return np.asarray(grid.status_at_node) == grid.BC_NODE_IS_CLOSED


def component_outputs(info: Mapping | None) -> set[str]:
    """Names of the node fields a component writes (``intent`` "out", not "inout") of its ``_info``."""
    return {name for name, meta in (info or {}).items()
            if meta.get("mapping", "node") == "node" and meta.get("intent") == "out"}


def raster_coords(grid) -> dict[str, xr.DataArray]:
    """CF coordinates ``y`` and ``x`` (m) of a raster grid's node rows and columns.

    Parameters
    ----------
    grid : landlab.RasterModelGrid
        The raster (``shape`` rows x columns of nodes).

    Returns
    -------
    dict of xarray.DataArray
        ``{"y": ..., "x": ...}``, each with ``units``, ``long_name``, ``axis`` and
        ``standard_name`` (``projection_y_coordinate``/``projection_x_coordinate``).

    Examples
    --------
    >>> from landlab import RasterModelGrid
    >>> c = raster_coords(RasterModelGrid((3, 4), xy_spacing=100.0))
    >>> c["x"].values, c["y"].attrs["units"]
    (array([  0., 100., 200., 300.]), 'm')
    """
    import xarray as xr

    return {
        "y": xr.DataArray(grid.y_of_node.reshape(grid.shape)[:, 0], dims="y",
                          attrs={"units": "m", "long_name": "y (northing) of node rows", "axis": "Y",
                                 "standard_name": "projection_y_coordinate"}),
        "x": xr.DataArray(grid.x_of_node.reshape(grid.shape)[0, :], dims="x",
                          attrs={"units": "m", "long_name": "x (easting) of node columns", "axis": "X",
                                 "standard_name": "projection_x_coordinate"}),
    }


def depth_coord(depth, long_name: str = "depth below the land surface") -> xr.DataArray:
    """The CF ``depth`` coordinate (m, ``positive = "down"``, ``axis = "Z"``, ``standard_name = "depth"``).

    Examples
    --------
    >>> depth_coord([0.0, 500.0]).attrs["axis"]
    'Z'
    """
    import xarray as xr

    return xr.DataArray(np.asarray(depth, dtype=float), dims="depth", attrs={
        "units": "m", "long_name": long_name, "standard_name": "depth", "positive": "down", "axis": "Z"})


def node_field_attrs(grid, name: str, info=None, m_sp: float | None = None) -> dict:
    """CF attributes of node field ``name`` of ``grid``; a name the grid lacks raises naming ``[output] maps``."""
    if name not in grid.at_node:
        raise ValueError(f"[output] maps names node field {name!r}, which the run does not make; "
                         f"node fields: {sorted(grid.at_node)}")
    return field_attrs(name, grid.field_units(name, at="node"), info, m_sp=m_sp)


def node_fields(grid, names, *, info: Mapping | None = None, m_sp: float | None = None, materials=None,
                computed_mask=None, computed_comment: str = "") -> dict:
    """Landlab node fields as Dataset variables on ``(y, x)``, masked where nothing is computed.

    Parameters
    ----------
    grid : landlab.RasterModelGrid
        The map grid.
    names : iterable of str
        Node fields to write (as the scene's ``[output] maps`` spells them);
        a name the grid lacks raises a ValueError (:func:`node_field_attrs`).
    info : mapping, optional
        A component's ``_info``: its ``doc`` is the ``long_name``, and the
        fields it writes (:func:`component_outputs`) are masked by
        ``computed_mask``.
    m_sp : float, optional
        Stream-power exponent, for the units of ``rock__erodibility``.
    materials : MaterialTable, optional
        Names the rock types of ``rock_type__id`` (CF ``flag_values``/``flag_meanings``).
    computed_mask : array_like of bool, optional
        Nodes where the component computes nothing (NaN or ``_FillValue``
        there); None: its fields are masked like every other, at the closed nodes.
    computed_comment : str, optional
        What ``computed_mask`` masks, for the fields' ``comment``.

    Returns
    -------
    dict
        ``{name: (("y", "x"), values, attrs)}``, ready for :class:`xarray.Dataset`.
    """
    computed = component_outputs(info)
    closed = closed_nodes(grid)
    data = {}
    for name in names:
        attrs = node_field_attrs(grid, name, info, m_sp)
        if name in computed and computed_mask is not None:
            values, extra = mask_nodes(grid.at_node[name], computed_mask, computed_comment)
        else:
            values, extra = mask_nodes(grid.at_node[name], closed, "the closed nodes")
        attrs.update(extra)
        if name == "rock_type__id" and materials is not None:
            attrs.update(flag_values=np.arange(len(materials), dtype=np.int32), flag_meanings=" ".join(materials.names))
        data[name] = (("y", "x"), values.reshape(tuple(grid.shape)), attrs)
    return data


__all__ = ["CONVENTIONS", "INT_FILL", "STANDARD_NAMES", "closed_nodes", "component_outputs", "depth_coord",
           "erodibility_units", "field_attrs", "mask_nodes", "node_field_attrs", "node_fields", "raster_coords",
           "udunits"]
