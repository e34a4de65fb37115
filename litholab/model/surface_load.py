"""The rock surface finer than the markers: the nodes the surface chain cuts, for Stokes and for heat.

Markers turn from rock to air (or air to sediment) only once the surface
passes them, so a surface change smaller than one marker spacing moves no
marker density: the Stokes body force does not see it. The family
``surface_load`` (:func:`litholab.registry.names`) names where the nodes at
the surface take their properties from (``StokesFlow(surface_load=...)``: the
density of the vy nodes; ``Thermal(surface_heat=...)``: the heat capacity and
temperature of the basic nodes):

``"markers"``
    The bilinear marker mean of every marker around the node
    (:func:`~litholab.markers.markers_to_grid`, Gerya 2019, ch. 8).
``"chain"``
    The rock surface (an :class:`~litholab.surface.InterfaceChain`) splits
    each node's control interval ``[y - dy/2, y + dy/2]`` at the node's x
    into the fraction ``f`` below it (:func:`~litholab.surface.fraction_below`)
    and ``1 - f`` above, and

        rho = f rho_rock + (1 - f) rho_air,

    with ``rho_rock`` the bilinear mean over the *rock* markers around the
    node only and ``rho_air`` that over the *air* markers only
    (:func:`chain_density`). A node entirely below the surface (``f = 1``)
    therefore takes the density of the rock markers around it, one entirely
    above (``f = 0``) that of the air markers: the markers that the bilinear
    stencil (which reaches one cell up and down, beyond the control interval
    of half a cell) picks up across the surface from a neighbouring cell do
    not count, because the fraction ``f`` of the cut node already holds that
    mass. In every column the load is then that of the chain's geometry:
    ``sum_rows rho dy = rho_rock (h - y_low) + rho_air (y_high - h)`` for
    uniform densities, ``h`` the chain at the column's centre and
    ``[y_low, y_high]`` the column of control intervals, whatever the
    marker layout -- the sharp-interface volume fraction that the Stokes
    verification uses for the topography relaxation
    (:mod:`litholab.verify.stokes`, Crameri et al. 2012's free-surface case),
    with the densities still from the markers.

    For heat (:func:`surface_heat_content`) the same rule gives the basic
    nodes' ``rho c`` and heat content ``rho c T``, the temperature their
    ratio: with a sticky air of large heat capacity (the air's ``rho c``
    holds the rock surface at the air's temperature), the marker mean lets
    the air markers within a node's stencil pull the temperature and the
    heat capacity of a node wholly in the rock towards the air's.

Which markers are rock: every marker not of the air material (with an
Eulerian composition, each marker's rock weight is ``1 -`` its air fraction,
its rock values the non-air materials' mean by the fractions). The density
at a marker has the thermal expansion ``rho0 (1 - alpha (T - T0))`` that
:class:`~litholab.model.StokesFlow` applies to the markers.
"""

from __future__ import annotations

import numpy as np

from ..grid import StaggeredGrid
from ..markers import markers_to_grid
from ..registry import register_names
from ..thermal.coupling import thermal_density
from ..validation import check_finite

#: Members of the family ``surface_load`` (what StokesFlow's ``surface_load`` and Thermal's ``surface_heat`` take).
SURFACE_LOADS = register_names("surface_load", {
    "markers": "the bilinear mean of every marker around the node (a surface change counts once it passes a "
               "marker)",
    "chain": "nodes cut by the surface chain mix the rock and the air markers' values by the chain's fraction f "
             "below the node; nodes with f = 1 or 0 take only their own side's markers",
})


def chain_density(grid: StaggeredGrid, chain_x, chain_h, x, y, rock_density, air_density, rock_weight, *,
                  family: str = "vy", sea_level: float | None = None,
                  water_density: float | None = None) -> np.ndarray:
    """Density on a node family (kg/m^3, vy by default): ``f rho_rock + (1 - f) rho_air`` by the surface chain.

    Parameters
    ----------
    grid : StaggeredGrid
        The staggered grid.
    chain_x, chain_h : array_like
        The rock surface: non-decreasing x (m) and height (m) of its points,
        linear between them and constant beyond the ends.
    x, y : array_like
        Marker positions (m), inside the grid.
    rock_density, air_density : array_like
        Each marker's density as rock and as air (kg/m^3; or any other
        per-volume property, in its units); only the one of a side the marker
        has weight on is read.
    rock_weight : array_like
        Each marker's weight on the rock side, in [0, 1] (1 rock, 0 air, a
        fraction with an Eulerian composition); ``1 - rock_weight`` is its
        weight on the air side.
    family : str, optional
        The node family (default ``"vy"``, where Stokes reads density); the
        fraction ``f`` is that of the family's vertical control intervals.
    sea_level, water_density : float, optional
        A sea (m, kg/m^3): the part ``f_w`` of a node's interval above the
        chain and below ``sea_level`` holds water, so that
        ``rho = f rho_rock + f_w rho_w + (1 - f - f_w) rho_air``; the
        water column loads the seafloor (a "sticky water" layer cut as
        sharply as the rock surface). None: no sea.

    Returns
    -------
    ndarray
        Shape ``grid.shape(family)``, the units of the densities.

    Notes
    -----
    ``rho_rock`` at a node is ``sum(w a rho_rock) / sum(w a)`` over the
    markers, ``w`` the bilinear weight of :func:`~litholab.markers.markers_to_grid`
    and ``a`` the rock weight; ``rho_air`` the same with ``1 - a``. Where no
    rock marker reaches a node (a sparsely filled cell), ``rho_rock`` is the
    nearest node's below it in its column that has one (else above it);
    ``rho_air`` the nearest node's above it (else below it); a column
    without any takes the side's mean over all markers, and a side without
    markers at all the other side's density.

    Examples
    --------
    A flat surface at 0.3 m in a grid of 2 x 2 cells of 1 m: rock markers of 3000
    under air markers of 1 kg/m^3. The vy nodes sit at y = 0, 1, 2 m; the
    node at 0 is cut (its interval [-0.5, 0.5] has 0.8 m below 0.3 m), the
    others lie in the air, whose markers alone count there:

    >>> from litholab.markers import MarkerSwarm
    >>> g = StaggeredGrid(2, 2, width=2.0, height=2.0)
    >>> sw = MarkerSwarm.regular(g, 100, jitter=0.0)
    >>> rock = (sw.y < 0.3).astype(float)
    >>> rho = chain_density(g, [0.0, 2.0], [0.3, 0.3], sw.x, sw.y, np.full(len(sw), 3000.0),
    ...                     np.full(len(sw), 1.0), rock)
    >>> rho[:, 0].round(6).tolist()   # 0.8 * 3000 + 0.2 * 1
    [2400.2, 1.0, 1.0]
    """
    xs = check_finite("chain_x", chain_x, "m")
    hs = check_finite("chain_h", chain_h, "m")
    if xs.ndim != 1 or xs.size < 1 or hs.shape != xs.shape:
        raise ValueError(f"chain_x and chain_h must be two 1D arrays of one shape (at least one point), got shapes "
                         f"{xs.shape} and {hs.shape}")
    if np.any(np.diff(xs) < 0):
        at = int(np.argmax(np.diff(xs) < 0))
        raise ValueError(f"chain_x must be non-decreasing (m), got {xs[at]!r} then {xs[at + 1]!r} at index {at}")
    n = np.shape(x)
    for label, values in (("y", y), ("rock_density", rock_density), ("air_density", air_density),
                          ("rock_weight", rock_weight)):
        if np.shape(values) != n:
            raise ValueError(f"{label} must have one entry per marker, shape {n}, got shape {np.shape(values)}")
    a = np.asarray(rock_weight, dtype=float)
    if np.any(~(a >= 0.0) | ~(a <= 1.0)):
        raise ValueError(f"rock_weight must lie in [0, 1], got values in [{np.nanmin(a):g}, {np.nanmax(a):g}]")
    # the fraction of each control interval below the chain, as fraction_below computes it (here without
    # its strictly-increasing check: an advected chain may pile points up at a side wall)
    nodes = grid.family(family)
    h = np.interp(nodes.x, xs, hs)[None, :]
    below = np.clip((h - (nodes.y[:, None] - 0.5 * grid.dy)) / grid.dy, 0.0, 1.0)
    rock = _side_mean(grid, family, x, y, rock_density, a, prefer_below=True)
    air = _side_mean(grid, family, x, y, air_density, 1.0 - a, prefer_below=False)
    if rock is None and air is None:
        raise ValueError("chain_density: no marker has a weight on either side (rock_weight and 1 - rock_weight)")
    rock = air if rock is None else rock
    air = rock if air is None else air
    if sea_level is None:
        return below * rock + (1.0 - below) * air
    rho_w = float(check_finite("water_density", water_density, "kg/m^3"))
    sea = np.clip((float(check_finite("sea_level", sea_level, "m")) - (nodes.y[:, None] - 0.5 * grid.dy)) / grid.dy,
                  0.0, 1.0)
    wet = np.maximum(sea - below, 0.0)
    return below * rock + wet * rho_w + (1.0 - below - wet) * air


def _side_mean(grid, family, x, y, density, weight, *, prefer_below: bool) -> np.ndarray | None:
    """The bilinear mean on the ``family`` nodes of ``density`` over one side's ``weight``, gaps filled (or None).

    A side whose value is the same at every marker (the sticky air's density, heat capacity or
    conductivity) has that value on every node, gaps included: it is returned without a scatter.
    """
    if not np.any(weight > 0.0):
        return None
    values = np.asarray(density, dtype=float)
    if values.size and np.all(values == values.flat[0]):
        return np.full(grid.shape(family), values.flat[0])
    mean, reached = markers_to_grid(grid, family, x, y, density, weights=weight, fill=np.nan)
    has = reached > 0.0
    if has.all():
        return mean
    rows = np.arange(mean.shape[0])[:, None]
    last_below = np.maximum.accumulate(np.where(has, rows, -1), axis=0)
    first_above = np.minimum.accumulate(np.where(has, rows, mean.shape[0])[::-1], axis=0)[::-1]
    near, far = (last_below, first_above) if prefer_below else (first_above, last_below)
    take = np.where((near >= 0) & (near < mean.shape[0]), near, far)
    found = (take >= 0) & (take < mean.shape[0])
    cols = np.broadcast_to(np.arange(mean.shape[1]), mean.shape)
    out = np.where(found, mean[np.clip(take, 0, mean.shape[0] - 1), cols], 0.0)
    w = np.asarray(weight, dtype=float)
    out[~found] = float(np.sum(w * np.asarray(density, dtype=float)) / np.sum(w))
    return out


class MarkerSides:
    """Each marker's share of rock and its rock and air values in a model state (the ``"chain"`` rule's input).

    Parameters
    ----------
    state : ModelState
        Its ``surface`` is the model's surface process: ``surface.chain`` (an
        :class:`~litholab.surface.InterfaceChain`, the rock surface) and
        ``surface.air`` (the material id of air).
    owner : str, optional
        Who asks, for the error messages (``"StokesFlow(surface_load='chain')"``).

    Attributes
    ----------
    rock_weight : ndarray
        1 for a rock marker and 0 for an air marker; with an Eulerian
        composition, 1 minus the air fraction at the marker.

    Raises
    ------
    ValueError
        Without a surface process, or one without an ``air`` material id.
    """

    def __init__(self, state, owner: str = "surface_load='chain'"):
        surface = getattr(state, "surface", None)
        if surface is None:
            raise ValueError(f"{owner} needs the model's surface process (Model(surface=...)): its chain is the rock "
                             "surface; use 'markers' without one")
        air = getattr(surface, "air", None)
        if air is None or not isinstance(air, (int, np.integer)) or not 0 <= air < len(state.materials):
            raise ValueError(f"{owner} needs the surface process's air material id (surface.air, an integer "
                             f"< {len(state.materials)}), got {air!r}")
        self.state, self.air, self.chain = state, int(air), surface.chain
        self.weights = state.marker_weights()
        sw = state.markers
        if self.weights is None:
            self.rock_weight = (sw.material != self.air).astype(float)
        else:
            self.solid = np.arange(len(state.materials)) != self.air
            self.rock_weight = np.clip(self.weights[self.solid].sum(axis=0), 0.0, 1.0)

    def values(self, per_material) -> tuple[np.ndarray, np.ndarray]:
        """``(rock, air)`` value of a material property at every marker (``per_material`` one value per material).

        A rock marker's own material's value (with a composition, the non-air
        materials' mean by the fractions at the marker; the air's value where
        it holds no rock), and the air's value at every marker.
        """
        v = np.asarray(per_material, dtype=float)
        sw = self.state.markers
        air = np.full(len(sw), v[self.air])
        if self.weights is None:
            return v[sw.material], air
        a = self.rock_weight
        mixed = v[self.solid] @ self.weights[self.solid] / np.where(a > 0.0, a, 1.0)
        return np.where(a > 0.0, mixed, v[self.air]), air

    def on_nodes(self, rock, air, family: str = "vy", *, sea_level: float | None = None,
                 water_density: float | None = None) -> np.ndarray:
        """:func:`chain_density` of the per-marker ``rock`` and ``air`` values on ``family`` (a sea optional)."""
        sw = self.state.markers
        return chain_density(self.state.grid, self.chain.x, self.chain.y, sw.x, sw.y, rock, air, self.rock_weight,
                             family=family, sea_level=sea_level, water_density=water_density)


def surface_load_density(state, temperature=None, reference_temperature: float = 273.0) -> np.ndarray:
    """The ``"chain"`` density on the vy nodes of a model state (kg/m^3, :func:`chain_density`).

    Parameters
    ----------
    state : ModelState
        With the model's surface process (:class:`MarkerSides`).
    temperature : ndarray, optional
        Marker temperature (K) for the thermal expansion
        ``rho0 (1 - alpha (T - T0))`` of each side; None: none.
    reference_temperature : float, optional
        ``T0`` of the thermal expansion (K).

    With a sea on the surface process (its ``sea_level``, m, not None, and
    ``water_density``, kg/m^3) the water between the rock surface and the sea
    level loads the seafloor.
    """
    sides = MarkerSides(state, "StokesFlow(surface_load='chain')")
    mats = state.materials
    rock0, air0 = sides.values(mats.values("density"))
    if temperature is not None:
        rock_alpha, air_alpha = sides.values(mats.values("thermal_expansion"))
        rock0 = thermal_density(rock0, rock_alpha, temperature, reference_temperature)
        air0 = thermal_density(air0, air_alpha, temperature, reference_temperature)
    surface = state.surface
    sea_level = getattr(surface, "sea_level", None)
    return sides.on_nodes(rock0, air0, sea_level=sea_level,
                          water_density=None if sea_level is None else surface.water_density)


def surface_heat_content(state, temperature) -> tuple[np.ndarray, np.ndarray]:
    """The ``"chain"`` heat capacity ``rho c`` (J/m^3/K) and temperature (K) on the basic nodes of a model state.

    ``rho c`` is :func:`chain_density` of the markers' ``rho c`` (the table's
    density times heat capacity, as the marker rule takes it), the node's
    temperature its heat content over its heat capacity: the same rule for
    ``rho c T``, divided by that ``rho c``. A node wholly below the surface
    thus averages only the rock markers' temperature, by their heat content,
    and the air's (usually huge) heat capacity stays in the nodes the chain
    gives air to.

    Parameters
    ----------
    state : ModelState
        With the model's surface process (:class:`MarkerSides`).
    temperature : ndarray
        Marker temperature (K).
    """
    sides = MarkerSides(state, "Thermal(surface_heat='chain')")
    mats = state.materials
    rock, air = sides.values(mats.values("density") * mats.values("heat_capacity"))
    T = check_finite("temperature", temperature, "K")
    rho_c = sides.on_nodes(rock, air, "basic")
    return rho_c, sides.on_nodes(rock * T, air * T, "basic") / rho_c


def surface_conductivity(state) -> np.ndarray:
    """The ``"chain"`` thermal conductivity (W/m/K) on the basic nodes of a model state.

    The rule of :func:`surface_heat_content` for the markers' conductivity: a
    node wholly below the rock surface averages only the rock markers, one the
    chain cuts mixes rock and air by the chain's fraction below it. The sticky
    air's large conductivity (which holds its surface temperature, Gerya 2019,
    ch. 17) thus no longer leaks into the rock nodes next to the surface, where
    it would pull the near-surface rock towards the air's temperature.

    Parameters
    ----------
    state : ModelState
        With the model's surface process (:class:`MarkerSides`).
    """
    sides = MarkerSides(state, "Thermal(surface_heat='chain')")
    rock, air = sides.values(1.0 / state.materials.values("thermal_conductivity"))
    return 1.0 / sides.on_nodes(rock, air, "basic")


__all__ = ["SURFACE_LOADS", "MarkerSides", "chain_density", "surface_conductivity", "surface_heat_content",
           "surface_load_density"]
