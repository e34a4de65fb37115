"""The 2D model's grid fields as a CF-style xarray Dataset."""

from __future__ import annotations

import xarray as xr

__all__ = ["FIELD_ATTRS", "model_dataset"]

#: CF metadata of the grid fields a 2D model may hold: ``name: (node family, units, long_name)``.
FIELD_ATTRS = {
    "temperature": ("basic", "K", "temperature"),
    "conductivity": ("basic", "W m-1 K-1", "thermal conductivity"),
    "rho_c": ("basic", "J m-3 K-1", "volumetric heat capacity"),
    "heat_production": ("basic", "W m-3", "radiogenic heat production"),
    "boundary_heat_flow": ("basic", "W m-1",
                           "heat flow into the markers at fixed-temperature nodes over the last step"),
    "viscosity_basic": ("basic", "Pa s", "shear viscosity"),
    "viscosity_pressure": ("pressure", "Pa s", "normal viscosity"),
    "pressure": ("pressure", "Pa", "pressure"),
    "vx": ("vx", "m s-1", "x velocity"),
    "vy": ("vy", "m s-1", "y velocity (upward)"),
}


def model_dataset(state) -> xr.Dataset:
    """The grid fields of a :class:`~litholab.model.ModelState` as a Dataset.

    Each field lies on its node family's coordinates ``(y_<family>, x_<family>)``
    (m); only fields the model's processes computed are present. With a
    composition, ``material_fraction`` (dimensionless) lies on
    ``(material, y_pressure, x_pressure)`` with the material names as the
    ``material`` coordinate.

    Raises
    ------
    KeyError
        For a field without metadata in :data:`FIELD_ATTRS`.
    """
    coords, data = {}, {}
    for name, arr in state.fields.items():
        if name == "material_fraction":
            coords["material"] = xr.DataArray(state.materials.names, dims="material",
                                              attrs={"long_name": "material name"})
            name_family, units, long_name = "pressure", "1", "volume fraction of each material in the cell"
            fam = state.grid.family(name_family)
            coords.update(_axes(fam, name_family))
            data[name] = xr.DataArray(arr, dims=("material", f"y_{name_family}", f"x_{name_family}"),
                                      attrs={"units": units, "long_name": long_name})
            continue
        if name not in FIELD_ATTRS:
            raise KeyError(f"grid field {name!r} has no CF metadata; known: {sorted(FIELD_ATTRS)}")
        family, units, long_name = FIELD_ATTRS[name]
        coords.update(_axes(state.grid.family(family), family))
        data[name] = xr.DataArray(arr, dims=(f"y_{family}", f"x_{family}"),
                                  attrs={"units": units, "long_name": long_name})
    return xr.Dataset(data, coords=coords)


def _axes(fam, family: str) -> dict[str, xr.DataArray]:
    """The ``x_<family>`` and ``y_<family>`` coordinates (m) of a node family."""
    xd, yd = f"x_{family}", f"y_{family}"
    return {xd: xr.DataArray(fam.x, dims=xd, attrs={"units": "m", "long_name": f"x of {family} nodes", "axis": "X"}),
            yd: xr.DataArray(fam.y, dims=yd, attrs={"units": "m", "long_name": f"y of {family} nodes (upward)",
                                                    "axis": "Y", "positive": "up"})}
