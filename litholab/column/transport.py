"""Rock-type transport of the column (registry family ``transport``) and material mixing at the nodes.

The rock type is carried as volume fractions ``fractions[j, m, i]`` of each
material ``m`` at node ``i`` of column ``j`` (they sum to one), or, with
interface tracking, as the layers themselves. :class:`PropertyMixer` turns
either into node properties in one place.

Every transport has one calling shape, :class:`Transport`: it is built from
the column's :class:`ColumnLayout` (resolution, layers, materials), moves the
rock by a displacement per column in :meth:`Transport.step`, and gives node
properties, material fractions and the material at a depth. :class:`Column`
picks it by name from the registry family ``transport``; the built-in members,
registered here, are

* ``markers`` (:class:`MarkerTransport`): Lagrangian markers,
  :mod:`litholab.column.markers`;
* ``upwind`` (:class:`UpwindTransport`): first-order upwind finite
  differences of the fractions (Gerya 2019, ch. 8), on the donor-cell kernel of
  :mod:`litholab.eulerian`: with rock moving up at ``v > 0`` the value at node
  ``i`` is taken from the deeper node ``i + 1``, with the base material
  flowing in below the last node; with ``v < 0`` from node ``i - 1``, with the
  sediment flowing in at the surface. It is stable for ``|v| dt / dz <= 1``
  and smears a sharp interface with a numerical diffusivity
  ``|v| dz / 2 (1 - C)``;
* ``interface`` (:class:`InterfaceTransport`): 1D interface tracking,
  :mod:`litholab.column.interface`.

A user registers another subclass of :class:`Transport` with
``litholab.registry.register("transport", name, cls, description=...)`` and names it in
``Column(transport=name)``.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from litholab.eulerian import donor_cell_columns
from litholab.materials import MaterialTable
from litholab.registry import register

from .interface import InterfaceTracker
from .markers import ColumnMarkers


def _inflow_indicator(material: np.ndarray, nmat: int) -> np.ndarray:
    """(ncol, nmat) volume fractions of the material flowing in (all zero where the id is < 0)."""
    material = np.asarray(material)
    return (material[:, None] == np.arange(nmat)[None, :]).astype(float)


def upwind_fractions(fractions, velocity, dz, dt, base_material, top_material):
    """Advance material fractions by one upwind step, in place.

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

    Examples
    --------
    >>> f = np.array([[[1.0, 1.0, 0.0], [0.0, 0.0, 1.0]]])   # cover over basement, one column
    >>> upwind_fractions(f, np.array([1.0]), 1.0, 0.5, np.array([1]), np.array([-1]))
    >>> f[0, 1]
    array([0. , 0.5, 1. ])
    """
    nmat = fractions.shape[1]
    donor_cell_columns(fractions, -np.asarray(velocity, dtype=float), float(dt) / float(dz),
                       _inflow_indicator(top_material, nmat), _inflow_indicator(base_material, nmat))


@dataclass(frozen=True)
class ColumnLayout:
    """What a transport is built from: the resolution, layers and materials of a :class:`Column` batch.

    Parameters
    ----------
    ncol, nlev : int
        Columns and nodes per column.
    dz : float
        Node spacing (m).
    nmat : int
        Materials in the table.
    layer_materials : ndarray of int, shape (nlayers,)
        Material id of each layer, top to bottom.
    interfaces : ndarray, shape (ncol, nlayers - 1)
        Initial depths of the layer interfaces (m), increasing along each column.
    base_material, top_material : ndarray of int, shape (ncol,)
        Material entering at the base while rock moves up, and at the surface
        during deposition (-1: none).
    markers_per_cell, min_markers_per_cell : int
        Marker population, for transports that use markers.
    """

    ncol: int
    nlev: int
    dz: float
    nmat: int
    layer_materials: np.ndarray
    interfaces: np.ndarray
    base_material: np.ndarray
    top_material: np.ndarray
    markers_per_cell: int = 40
    min_markers_per_cell: int = 5

    @property
    def thickness(self) -> float:
        """Column depth (m)."""
        return self.dz * (self.nlev - 1)


class Transport(ABC):
    """How a :class:`~litholab.column.Column` moves its rock types (one calling shape for every member).

    Parameters
    ----------
    layout : ColumnLayout
        The column's resolution, layers and materials.

    Attributes
    ----------
    courant_limit : float or None
        Largest stable ``|displacement| / dz`` of one :meth:`step`; None when
        any step is stable. The column refuses (or sub-steps) longer steps.
    markers : ColumnMarkers or None
        The markers, for transports that carry them (output, diagnostics).
    interfaces : InterfaceTracker or None
        The tracked interfaces, for transports that track them.
    """

    courant_limit: float | None = None
    markers: ColumnMarkers | None = None
    interfaces: InterfaceTracker | None = None
    #: What a restart file keeps of the transport (:mod:`litholab.persist`); a member with state names it.
    restart_fields: tuple[str, ...] = ()

    def __init__(self, layout: ColumnLayout):
        self.layout = layout

    @abstractmethod
    def mix(self, mixer: PropertyMixer, out: np.ndarray, *, parallel: bool) -> np.ndarray:
        """Node properties of the current rock into ``out`` (level-major (nprop, nlev, ncol)); return ``out``."""

    @abstractmethod
    def step(self, displacement: np.ndarray, mixer: PropertyMixer, out: np.ndarray, *, parallel: bool) -> None:
        """Move the rock up by ``displacement`` (m per column; negative: deposition) and update ``out``.

        ``out`` holds :meth:`mix` of the state before the step; after it, of
        the state after. ``parallel`` selects the parallel builds of the
        kernels (large batches).
        """

    @abstractmethod
    def fractions(self) -> np.ndarray:
        """Material volume fractions at the nodes, shape (ncol, nmat, nlev)."""

    def material_at(self, depth: np.ndarray) -> np.ndarray:
        """Material id of the rock at ``depth`` (m below the surface, >= 0, per column), shape (ncol,).

        Default: the dominant material of the node nearest that depth.
        """
        layout = self.layout
        level = np.clip(np.rint(np.asarray(depth) / layout.dz).astype(int), 0, layout.nlev - 1)
        return np.argmax(self.fractions()[np.arange(layout.ncol), :, level], axis=1)


class _FractionTransport(Transport):
    """A transport that carries node volume fractions; properties are their mix."""

    _fractions: np.ndarray

    def fractions(self) -> np.ndarray:
        """Material volume fractions at the nodes after the last step, shape (ncol, nmat, nlev)."""
        return self._fractions

    def mix(self, mixer, out, *, parallel):
        return mixer.mix_into(self._fractions, out, parallel=parallel)

    def step(self, displacement, mixer, out, *, parallel):
        self._move(np.ascontiguousarray(displacement, dtype=float))
        mixer.mix_into(self._fractions, out, parallel=parallel)

    @abstractmethod
    def _move(self, displacement: np.ndarray) -> None:
        """Update ``_fractions`` for a displacement (m per column)."""


class MarkerTransport(_FractionTransport):
    """Rock type on Lagrangian markers (:class:`ColumnMarkers`), weighed onto the nodes.

    Raises
    ------
    ValueError
        ``markers_per_cell`` or ``min_markers_per_cell`` not positive integers,
        or the minimum above the population.
    """

    restart_fields = ("markers",)

    def __init__(self, layout: ColumnLayout):
        super().__init__(layout)
        per_cell, min_per_cell = layout.markers_per_cell, layout.min_markers_per_cell
        for name, n in (("markers_per_cell", per_cell), ("min_markers_per_cell", min_per_cell)):
            if isinstance(n, bool) or int(n) != n or n < 1:
                raise ValueError(f"{name} must be a positive integer, got {n!r}")
        if min_per_cell > per_cell:
            raise ValueError(f"min_markers_per_cell must be <= markers_per_cell = {per_cell}, got {min_per_cell}")
        self.markers = ColumnMarkers(layout.ncol, layout.nlev, layout.dz, layout.layer_materials, layout.interfaces,
                                     layout.nmat, layout.base_material, layout.top_material,
                                     per_cell=int(per_cell), min_per_cell=int(min_per_cell))
        self._fractions = self.markers.fractions()

    def _move(self, displacement):
        self._fractions = self.markers.step(displacement)

    def after_restore(self) -> None:
        """The fractions are the markers' last ones (:mod:`litholab.persist`)."""
        self._fractions = self.markers._fractions

    def material_at(self, depth):
        """Material id of the marker nearest to ``depth`` (m, per column), shape (ncol,)."""
        return self.markers.material_at(depth)


class UpwindTransport(_FractionTransport):
    """Rock type as node volume fractions advected by upwind finite differences (Courant number <= 1).

    The initial fractions are the exact control-volume shares of the layers,
    as interface tracking computes them.
    """

    courant_limit = 1.0
    restart_fields = ("_fractions",)

    def __init__(self, layout: ColumnLayout):
        super().__init__(layout)
        self._fractions = InterfaceTracker(layout.interfaces, layout.layer_materials, layout.top_material).fractions(
            layout.dz, layout.nlev, layout.nmat)
        self._inflow_top = _inflow_indicator(layout.top_material, layout.nmat)
        self._inflow_base = _inflow_indicator(layout.base_material, layout.nmat)

    def _move(self, displacement):
        donor_cell_columns(self._fractions, -displacement, 1.0 / self.layout.dz, self._inflow_top, self._inflow_base)


class InterfaceTransport(Transport):
    """Rock type as tracked layer interfaces (:class:`InterfaceTracker`): exact, never smeared.

    Node properties come from the layers directly and only the nodes an
    interface swept through are recomputed in a step; fractions are computed
    on request; :meth:`material_at` is exact.
    """

    restart_fields = ("interfaces",)

    def __init__(self, layout: ColumnLayout):
        super().__init__(layout)
        self.interfaces = InterfaceTracker(layout.interfaces, layout.layer_materials, layout.top_material)

    def mix(self, mixer, out, *, parallel):
        return self.interfaces.mix(self.layout.dz, mixer.values, out, parallel=parallel)

    def step(self, displacement, mixer, out, *, parallel):
        self.interfaces.step_and_mix(displacement, self.layout.dz, mixer.values, out, parallel=parallel)

    def fractions(self):
        layout = self.layout
        return self.interfaces.fractions(layout.dz, layout.nlev, layout.nmat)

    def material_at(self, depth):
        return self.interfaces.material_at(depth)


register("transport", "markers", MarkerTransport, description="Lagrangian markers moved with the rock")
register("transport", "upwind", UpwindTransport,
         description="first-order upwind finite differences of the fractions (smears an interface)")
register("transport", "interface", InterfaceTransport,
         description="interface tracking: layer boundaries as depths, exact for layered stacks")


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
    with the volume fractions (the marker -> node weighted averaging of
    Gerya 2019, ch. 8, when the fractions come from markers); heat capacity per mass is ``(rho c) / rho``.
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


class SingleLayer(Transport):
    """The rock of a one-layer column: nothing to transport (not registered; :class:`Column` uses it for one layer)."""

    def __init__(self, layout: ColumnLayout):
        super().__init__(layout)
        self._fractions = np.zeros((layout.ncol, layout.nmat, layout.nlev))
        self._fractions[:, layout.layer_materials[0], :] = 1.0

    def mix(self, mixer, out, *, parallel):
        return mixer.mix_into(self._fractions, out, parallel=parallel)

    def step(self, displacement, mixer, out, *, parallel):
        return None

    def fractions(self):
        return self._fractions
