"""Eulerian transport of the rock-type field and material mixing at the nodes.

The rock type is carried as volume fractions ``fractions[j, m, i]`` of each
material ``m`` at node ``i`` of column ``j`` (they sum to one). Every transport
method (upwind finite differences here, markers in
:mod:`litholab.column.markers`, interface tracking in
:mod:`litholab.column.interface`) produces such fractions, and
:class:`PropertyMixer` turns them into node properties in one place.

The upwind formula is the lecture's (Gerya 2010, ch. 9): with rock moving up
at ``v > 0`` the value at node ``i`` is taken from the deeper node ``i + 1``,
``f_i <- f_i + v dt / dz (f_{i+1} - f_i)``, with the base material flowing in
below the last node; with ``v < 0`` from node ``i - 1``, with the sediment
flowing in at the surface. It is stable for ``|v| dt / dz <= 1`` and smears a
sharp interface with a numerical diffusivity ``|v| dz / 2 (1 - C)``.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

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


@njit(cache=True, parallel=True)
def mix_fractions(fractions, values, out):
    """Volume-fraction averages of material values at the nodes, into ``out`` (numba, parallel over columns).

    Parameters
    ----------
    fractions : ndarray, shape (ncol, nmat, nlev)
        Material volume fractions.
    values : ndarray, shape (nprop, nmat)
        Property ``p`` of material ``m`` (SI units).
    out : ndarray, shape (nprop, nlev, ncol)
        Level-major node properties, overwritten.
    """
    for j in prange(fractions.shape[0]):
        _mix_fractions_column(j, fractions, values, out)


@njit(cache=True)
def mix_fractions_serial(fractions, values, out):
    """:func:`mix_fractions` on the calling thread only (small batches: no worker launch)."""
    for j in range(fractions.shape[0]):
        _mix_fractions_column(j, fractions, values, out)


@njit(cache=True, inline="always")
def _mix_fractions_column(j, fractions, values, out):
    """Column ``j`` of :func:`mix_fractions`."""
    _, nmat, n = fractions.shape
    for p in range(values.shape[0]):
        for i in range(n):
            total = 0.0
            for m in range(nmat):
                total += fractions[j, m, i] * values[p, m]
            out[p, i, j] = total


class PropertyMixer:
    """Turns material fractions into node properties (arithmetic volume averages).

    Density, conductivity and volumetric heat capacity ``rho c`` are averaged
    with the volume fractions (the lecture's weighted averaging when the
    fractions come from markers); heat capacity per mass is ``(rho c) / rho``.
    Node properties are kept level-major, one ``(nprop, nlev, ncol)`` array in
    the order of :attr:`names`, so that the thermal kernel reads each level of
    many columns contiguously; :meth:`as_dict` gives the ``(ncol, nlev)`` views.

    Parameters
    ----------
    materials : MaterialTable
        The rock types, by id.
    heat_production : bool
        Whether to compute the heat-production field at all.

    Attributes
    ----------
    names : tuple of str
        ``density`` (kg/m^3), ``thermal_conductivity`` (W/m/K), ``rho_c``
        (J/m^3/K) and, only with heat production, ``heat_production`` (W/m^3).
    values : ndarray, shape (nprop, nmat)
        Those properties of every material.
    diffusivity_range : tuple of float
        Smallest and largest material diffusivity ``k / (rho c)`` (m^2/s):
        bounds of every mixed node's diffusivity (a ratio of two averages with
        the same weights lies between the materials' ratios).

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
        density = materials.values("density")
        conductivity = materials.values("thermal_conductivity")
        rho_c = density * materials.values("heat_capacity")
        rows = [density, conductivity, rho_c]
        self.names = ("density", "thermal_conductivity", "rho_c")
        if self.heat_production:
            rows.append(materials.values("heat_production"))
            self.names += ("heat_production",)
        self.values = np.ascontiguousarray(np.array(rows, dtype=float))
        kappa = conductivity / rho_c
        self.diffusivity_range = (float(kappa.min()), float(kappa.max()))

    def empty(self, nlev: int, ncol: int) -> np.ndarray:
        """An uninitialised level-major property array, shape (nprop, nlev, ncol)."""
        return np.empty((len(self.names), nlev, ncol))

    def mix_into(self, fractions: np.ndarray, out: np.ndarray, *, parallel: bool = True) -> np.ndarray:
        """Mix ``fractions`` (ncol, nmat, nlev) into the level-major ``out`` (nprop, nlev, ncol); return ``out``.

        ``parallel`` False runs :func:`mix_fractions_serial`.
        """
        (mix_fractions if parallel else mix_fractions_serial)(fractions, self.values, out)
        return out

    def as_dict(self, properties: np.ndarray) -> dict[str, np.ndarray]:
        """``{density, thermal_conductivity, rho_c, heat_capacity[, heat_production]}`` as (ncol, nlev) views.

        ``heat_capacity`` (J/kg/K) is computed, the others view ``properties``.
        """
        out = {name: properties[p].T for p, name in enumerate(self.names)}
        out["heat_capacity"] = out["rho_c"] / out["density"]
        return out

    def __call__(self, fractions: np.ndarray) -> dict[str, np.ndarray]:
        """Return ``{density, thermal_conductivity, rho_c, heat_capacity[, heat_production]}``, each (ncol, nlev)."""
        ncol, _, nlev = fractions.shape
        return self.as_dict(self.mix_into(fractions, self.empty(nlev, ncol)))


def dominant_material(fractions: np.ndarray) -> np.ndarray:
    """Material id with the largest fraction at each node, shape (ncol, nlev).

    Examples
    --------
    >>> dominant_material(np.array([[[0.9, 0.2], [0.1, 0.8]]]))
    array([[0, 1]])
    """
    return np.argmax(fractions, axis=1)
