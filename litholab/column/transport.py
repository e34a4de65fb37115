"""Eulerian transport of the rock-type field and material mixing at the nodes.

The rock type is carried as volume fractions ``fractions[j, m, i]`` of each
material ``m`` at node ``i`` of column ``j`` (they sum to one). Every transport
method (upwind finite differences here, markers in
:mod:`litholab.column.markers`, interface tracking in
:mod:`litholab.column.interface`) produces such fractions, and
:func:`mix_properties` turns them into node properties in one place.

The upwind formula is the lecture's (Gerya 2010, ch. 9): with rock moving up
at ``v > 0`` the value at node ``i`` is taken from the deeper node ``i + 1``,
``f_i <- f_i + v dt / dz (f_{i+1} - f_i)``, with the base material flowing in
below the last node; with ``v < 0`` from node ``i - 1``, with the sediment
flowing in at the surface. It is stable for ``|v| dt / dz <= 1`` and smears a
sharp interface with a numerical diffusivity ``|v| dz / 2 (1 - C)``.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from litholab.materials import MaterialTable


@njit(cache=True)
def upwind_fractions(fractions, velocity, dz, dt, base_material, top_material):
    """Advance material fractions by one upwind step, in place (numba).

    Parameters
    ----------
    fractions : ndarray, shape (ncol, nmat, nlev)
        Volume fractions, updated in place.
    velocity : ndarray, shape (ncol,)
        Exhumation rate (m/s), positive up.
    dz, dt : float
        Node spacing (m) and time step (s); ``|v| dt / dz <= 1`` (not checked).
    base_material, top_material : ndarray of int, shape (ncol,)
        Material entering at the base (exhumation) and at the surface
        (deposition); ``top_material < 0`` means none is defined.
    """
    ncol, nmat, n = fractions.shape
    for j in range(ncol):
        c = velocity[j] * dt / dz
        if c > 0.0:
            for m in range(nmat):
                for i in range(n - 1):
                    fractions[j, m, i] += c * (fractions[j, m, i + 1] - fractions[j, m, i])
                inflow = 1.0 if m == base_material[j] else 0.0
                fractions[j, m, n - 1] += c * (inflow - fractions[j, m, n - 1])
        elif c < 0.0:
            for m in range(nmat):
                for i in range(n - 1, 0, -1):
                    fractions[j, m, i] -= c * (fractions[j, m, i - 1] - fractions[j, m, i])
                inflow = 1.0 if m == top_material[j] else 0.0
                fractions[j, m, 0] -= c * (inflow - fractions[j, m, 0])


#: Node properties derived from material fractions, and their units.
NODE_PROPERTIES = {
    "density": "kg m-3",
    "thermal_conductivity": "W m-1 K-1",
    "heat_capacity": "J kg-1 K-1",
    "heat_production": "W m-3",
}


@njit(cache=True)
def _mix(fractions, density, conductivity, rho_c, heat_production, with_heat):
    ncol, nmat, n = fractions.shape
    out_density = np.zeros((ncol, n))
    out_conductivity = np.zeros((ncol, n))
    out_rho_c = np.zeros((ncol, n))
    out_h = np.zeros((ncol, n)) if with_heat else np.zeros((0, 0))
    for j in range(ncol):
        for m in range(nmat):
            for i in range(n):
                f = fractions[j, m, i]
                out_density[j, i] += f * density[m]
                out_conductivity[j, i] += f * conductivity[m]
                out_rho_c[j, i] += f * rho_c[m]
                if with_heat:
                    out_h[j, i] += f * heat_production[m]
    return out_density, out_conductivity, out_rho_c, out_h


class PropertyMixer:
    """Turns material fractions into node properties (arithmetic volume averages).

    Density, conductivity and volumetric heat capacity ``rho c`` are averaged
    with the volume fractions (the lecture's weighted averaging when the
    fractions come from markers); heat capacity per mass is ``(rho c) / rho``.

    Parameters
    ----------
    materials : MaterialTable
        The rock types, by id.
    heat_production : bool
        Whether to compute the heat-production field at all.

    Examples
    --------
    >>> from litholab.materials import load_materials
    >>> mixer = PropertyMixer(load_materials(["weak_cover", "basement"]), heat_production=False)
    >>> f = np.array([[[1.0, 0.5], [0.0, 0.5]]])          # (ncol=1, nmat=2, nlev=2)
    >>> p = mixer(f)
    >>> p["density"], "heat_production" in p
    (array([[2400., 2550.]]), False)
    """

    def __init__(self, materials: MaterialTable, heat_production: bool):
        self.materials = materials
        self.heat_production = bool(heat_production)
        self._density = materials.values("density")
        self._conductivity = materials.values("thermal_conductivity")
        self._rho_c = self._density * materials.values("heat_capacity")
        self._h = materials.values("heat_production")

    def __call__(self, fractions: np.ndarray) -> dict[str, np.ndarray]:
        """Return ``{density, thermal_conductivity, rho_c, heat_capacity[, heat_production]}``, each (ncol, nlev)."""
        density, conductivity, rho_c, h = _mix(fractions, self._density, self._conductivity, self._rho_c, self._h,
                                               self.heat_production)
        out = {"density": density, "thermal_conductivity": conductivity, "rho_c": rho_c,
               "heat_capacity": rho_c / density}
        if self.heat_production:
            out["heat_production"] = h
        return out


def dominant_material(fractions: np.ndarray) -> np.ndarray:
    """Material id with the largest fraction at each node, shape (ncol, nlev).

    Examples
    --------
    >>> dominant_material(np.array([[[0.9, 0.2], [0.1, 0.8]]]))
    array([[0, 1]])
    """
    return np.argmax(fractions, axis=1)
