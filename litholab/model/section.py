"""A layered 2D lithosphere section under sticky air, built as a :class:`~litholab.model.Model` without Landlab.

:func:`build_section` composes what :class:`~litholab.components.LithosphereSection`
runs, from a rock surface given at sample points: a staggered grid from
``depth`` below elevation 0 to ``air_thickness`` above the highest initial
surface (:func:`section_grid`), markers of the layers (rock types by depth
below the initial surface, :func:`layer_materials`) with sticky air above, the
flow the caller names (Stokes, or a prescribed velocity), heat on markers and
grid from the initial geotherm named (family ``initial_geotherm``,
:mod:`litholab.model.initial_geotherm`: linear in depth, or the layers' steady
radiogenic geotherm over an adiabatic asthenosphere), population control with inflow through
the sides, and the surface process
:class:`~litholab.surface.erosion.SurfaceErosion` that turns erosion and
deposition into marker material changes. What is not named is not built. A
scene or a verification case that needs a section calls this directly; the
component adds only the exchange with a Landlab grid.

Units are the core's: m, s, K (the component converts from years and degC).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, fields, replace

import numpy as np

from .. import SECONDS_PER_YEAR
from ..grid import StaggeredGrid
from ..grid.operators import pressure_to_basic
from ..markers import Inflow, MarkerSwarm, PopulationControl, grid_to_markers, marker_velocity, markers_to_grid
from ..materials import MaterialTable
from ..registry import check_name, choose
from ..stokes import BoundaryConditions
from ..surface.erosion import SurfaceErosion, nearest_found
from ..thermal.boundary import ThermalBC
from ..thermal.transfer import temperature_to_grid
from ..validation import check_finite
from .advection import AccumulatedStrain
from .composition import cell_fraction_from_markers, material_fractions, node_material
from .core import Model
from .flow import PrescribedFlow, StokesFlow
from .heat import Thermal
from .initial_geotherm import initial_geotherm, linear_geotherm
from .surface_load import surface_heat_content

#: Stokes options a section takes unless its caller says otherwise: a free surface needs the
#: stabilisation of Kaus et al. (2010) at the time steps a coupled section takes, and its load
#: comes from the surface chain in the cells it cuts (:mod:`litholab.model.surface_load`), so that
#: erosion and deposition finer than the marker spacing load Stokes at once.
SECTION_STOKES_DEFAULTS: dict = {"fssa": 0.5, "surface_load": "chain"}


@dataclass
class Section:
    """A built section: the model, its surface process and the ids it needs.

    Attributes
    ----------
    model : Model
        The composed model (markers, flow, heat, population, surface).
    surface : SurfaceErosion
        The rock surface and its erosion/deposition bookkeeping.
    materials : MaterialTable
        The rock types; marker material ids index it.
    air : int
        Material id of the sticky air.
    sediment : int or None
        Material id of deposited markers (None: deposition is refused).
    geotherm : object or None
        The initial geotherm (:mod:`litholab.model.initial_geotherm`; None
        without heat): ``temperature(below, surface)`` and
        ``base_temperature(surface)`` in K.
    """

    model: Model
    surface: SurfaceErosion
    materials: MaterialTable
    air: int
    sediment: int | None
    geotherm: object | None = None

    #: What a restart file keeps (:mod:`litholab.persist`): the model (its surface process included).
    restart_fields = ("model",)

    @property
    def grid(self) -> StaggeredGrid:
        """The section's staggered grid."""
        return self.model.grid

    @property
    def upwind(self) -> bool:
        """True when cell fractions (an Eulerian composition), not the markers, carry the rock type."""
        return self.model.composition is not None

    def cell_fractions(self) -> np.ndarray:
        """Fraction of every material in each cell, shape ``(n_materials, ny, nx)`` (dimensionless).

        The advected fractions with an Eulerian composition; else the share of
        each cell's markers of each material (0 in a cell without markers).
        """
        if self.upwind:
            return np.array(self.model.fields["material_fraction"], dtype=float)
        return material_fractions(self.grid, self.model.markers, len(self.materials))

    def material_fraction(self, material: int) -> np.ndarray:
        """Fraction of material id ``material`` in each cell, shape ``(ny, nx)`` (see :meth:`cell_fractions`)."""
        if self.upwind:
            return np.array(self.model.fields["material_fraction"][material], dtype=float)
        return cell_fraction_from_markers(self.grid, self.model.markers, material)

    def node_material(self) -> np.ndarray:
        """Dominant material id at every basic node, shape ``(ny + 1, nx + 1)``.

        From the markers (each counted at its nearest node, -1 at a node
        without markers, :func:`~litholab.model.composition.node_material`),
        or the largest of the cell fractions averaged to the node.
        """
        if self.upwind:
            return pressure_to_basic(self.grid, self.model.fields["material_fraction"]).argmax(axis=0)
        sw = self.model.markers
        return node_material(self.grid, sw.x, sw.y, sw.material, len(self.materials))

    def surface_rock(self) -> np.ndarray:
        """Material id of the rock at the surface at every sample of the surface process.

        From the markers, the one rule of
        :meth:`~litholab.surface.erosion.SurfaceErosion.surface_material`; from
        cell fractions, the dominant rock fraction of the first cell down
        (within three cells) that holds rock, filled from the nearest sample.
        """
        sw = self.model.markers
        if not self.upwind:
            return self.surface.surface_material(self.grid, sw, default=int(sw.material[0]))
        g = self.grid
        f = np.array(self.model.fields["material_fraction"], dtype=float)
        f[self.air] = 0.0
        xs = self.surface.x
        ix = np.clip(((xs - g.x0) / g.dx).astype(np.int64), 0, g.nx - 1)
        h = np.clip(self.surface.height, g.y0, g.y1)
        out = np.zeros(ix.size, dtype=np.int64)
        found = np.zeros(ix.size, dtype=bool)
        for below in (0.5, 1.5, 2.5):
            iy = np.clip(((h - below * g.dy - g.y0) / g.dy).astype(np.int64), 0, g.ny - 1)
            cell = f[:, iy, ix]
            take = ~found & (cell.sum(axis=0) > 1e-6)
            out[take] = cell[:, take].argmax(axis=0)
            found |= take
        if not found.any():
            return np.full(ix.size, int(sw.material[0]), dtype=np.int64)
        return out[nearest_found(xs, found)]

    def surface_velocity(self) -> tuple[np.ndarray, np.ndarray]:
        """Velocity ``(vx, vy)`` (m/s) of the last flow at the rock surface at every sample (bilinear)."""
        g, fields = self.grid, self.model.fields
        h = np.clip(self.surface.height, g.y0, g.y1)
        return marker_velocity(g, fields["vx"], fields["vy"], self.surface.x, h)

    def surface_heat_flow(self, rock, temperature=None) -> np.ndarray:
        """Surface heat flow ``k dT/dz`` at every sample (W/m^2, positive up), k of the surface ``rock`` ids.

        The second-order one-sided difference ``k (4 T(h - dy) - T(h - 2 dy)
        - 3 T(h)) / (2 dy)`` of the grid temperature read (bilinear) at the
        rock surface ``h`` and one and two rows below it: exact for a
        temperature quadratic in depth over the top two rows (uniform heat
        production there, the steady radiogenic geotherm), where the one-row
        difference is off by ``H dy / 2``. The same interpolation offset at
        the three points cancels for a quadratic; a surface between node
        rows adds the first-order error of reading the kink of the
        temperature at the surface. ``temperature`` on the basic nodes (K)
        defaults to the model's.
        """
        g = self.grid
        T = self.model.fields["temperature"] if temperature is None else temperature
        h = np.clip(self.surface.height, g.y0 + 2 * g.dy, g.y1)
        t = [grid_to_markers(g, "basic", T, self.surface.x, h - j * g.dy) for j in (0, 1, 2)]
        return self.materials.values("thermal_conductivity")[rock] * (4 * t[1] - t[2] - 3 * t[0]) / (2 * g.dy)

    def marker_surface_heat_flow(self, rock, *, band: float = 2.0) -> np.ndarray:
        """Surface heat flow ``k dT/dz`` at every sample from the rock markers (W/m^2, positive up).

        Per surface sample, the least-squares quadratic ``T = T_s + a d + b
        d^2`` of the temperature of the markers nearest to it in x against
        their depth ``d`` below the surface, over ``0 <= d < band * dy``;
        the heat flow is ``k a`` with ``k`` of the surface ``rock`` ids.
        Exact for a temperature quadratic in depth over the band (the steady
        radiogenic geotherm within one layer). Unlike :meth:`surface_heat_flow`
        it reads no grid node that the surface cuts: a rock/air node averages
        the kink of the temperature at the surface and underestimates the
        gradient by a fraction of a row. A sample with fewer than eight
        markers in its band takes its nearest neighbour's value.
        """
        g, sw = self.grid, self.model.markers
        xs, hs = self.surface.x, self.surface.height
        depth = (np.interp(sw.x, xs, hs) - sw.y) / g.dy                  # rows below the surface
        keep = (depth >= 0.0) & (depth < band)
        if not self.upwind:
            keep &= sw.material != self.air
        edges = 0.5 * (xs[1:] + xs[:-1])
        sample = np.searchsorted(edges, sw.x[keep])
        d, T = depth[keep], sw["temperature"][keep]
        n = xs.size
        powers = [np.bincount(sample, d**p, minlength=n) for p in range(5)]
        normal = np.stack([np.stack(powers[i:i + 3], axis=-1) for i in range(3)], axis=-2)   # (n, 3, 3)
        rhs = np.stack([np.bincount(sample, T * d**p, minlength=n) for p in range(3)], axis=-1)
        enough = powers[0] >= 8
        slope = np.zeros(n)
        if enough.any():
            slope[enough] = np.linalg.solve(normal[enough], rhs[enough][..., None])[:, 1, 0] / g.dy
        if not enough.all():
            slope = slope[nearest_found(xs, enough)] if enough.any() else np.full(n, np.nan)
        return self.materials.values("thermal_conductivity")[rock] * slope

    def sediment_deposition_time(self) -> np.ndarray | None:
        """Model time (yr) at which the sediment around every basic node was deposited; None without markers.

        The bilinear mean of the sediment markers' ``deposition_time`` near
        the node (NaN where none is): the section's chronostratigraphy. None
        when the rock type is carried by cell fractions or the section has
        no sediment material.
        """
        sw = self.model.markers
        if self.upwind or self.sediment is None or "deposition_time" not in sw.properties:
            return None
        sediment = sw.material == self.sediment
        t, _ = markers_to_grid(self.grid, "basic", sw.x[sediment], sw.y[sediment],
                               np.asarray(sw["deposition_time"])[sediment], fill=np.nan)
        return t / SECONDS_PER_YEAR

    def grid_temperature(self) -> np.ndarray:
        """Marker temperature on the basic nodes (K), weighted by ``rho c`` (by the fractions with a composition).

        With the heat process's ``surface_heat="chain"``, the nodes at the
        surface by the chain's rule (:func:`~litholab.model.surface_load.surface_heat_content`).
        """
        state, sw = self.model.state, self.model.markers
        if getattr(self.model.thermal, "surface_heat", "markers") == "chain":
            return surface_heat_content(state, sw["temperature"])[1]
        mats = self.materials
        rho_c = state.marker_values(mats.values("density") * mats.values("heat_capacity"))
        return temperature_to_grid(self.grid, sw.x, sw.y, sw["temperature"], rho_c)


def section_grid(x, surface, *, depth: float, air_thickness: float, number_of_columns: int,
                 number_of_rows: int) -> StaggeredGrid:
    """The grid of a section from ``depth`` below 0 to ``air_thickness`` above the highest of ``surface``.

    Parameters
    ----------
    x : array_like
        Increasing sample positions of the rock surface (m); the grid spans
        ``x[0]`` to ``x[-1]``.
    surface : array_like
        Initial rock-surface height at ``x`` (m).
    depth, air_thickness : float
        Depth of the base below elevation 0 and sticky air above the highest
        surface (m, > 0).
    number_of_columns, number_of_rows : int
        Cells in x and in y.

    Examples
    --------
    >>> g = section_grid([0.0, 10e3], [500.0, 0.0], depth=5e3, air_thickness=1e3, number_of_columns=10,
    ...                  number_of_rows=13)
    >>> g.y0, g.y1, g.dx
    (-5000.0, 1500.0, 1000.0)
    """
    x = np.asarray(x, dtype=float)
    top = float(np.max(surface)) + float(air_thickness)
    return StaggeredGrid(int(number_of_columns), int(number_of_rows), width=float(x[-1] - x[0]),
                         height=top + float(depth), x0=float(x[0]), y0=-float(depth))


def layer_materials(below, layers: Sequence[tuple[str, float | None]], materials: MaterialTable,
                    air: int) -> np.ndarray:
    """Material ids of the layering at depths ``below`` the initial surface (m; negative: air).

    ``layers`` are ``(material name, bottom depth in m)`` top to bottom; the
    last layer (bottom None) reaches the base.

    Examples
    --------
    >>> from litholab.materials import load_materials
    >>> t = load_materials(["basement", "mantle", "sticky_air"])
    >>> layer_materials(np.array([-1.0, 10.0, 50e3]), [("basement", 30e3), ("mantle", None)], t, 2).tolist()
    [2, 0, 1]
    """
    names = [name for name, _ in layers]
    bottoms = [float(bottom) for _, bottom in layers[:-1]]
    material = np.full(np.shape(below), materials.id(names[-1]), dtype=np.int32)
    for name, bottom in zip(names[-2::-1], bottoms[::-1]):
        material[below < bottom] = materials.id(name)
    material[below < 0.0] = air
    return material


#: The pressure constant of a closed section: zero in the top-left cell, the top of the sticky air, so that
#: the rock's pressure is its overburden. A zero mean over the cells (:class:`BoundaryConditions`' default)
#: shifts it down by the box's mean lithostatic pressure, negative in the upper kilometres of the rock,
#: where a pressure-dependent yield stress clips it to zero. An open side's traction fixes the pressure
#: instead.
AIR_TOP_PRESSURE = {"pressure": "point", "pressure_value": 0.0, "pressure_cell": (-1, 0)}


def stokes_flow(stokes, boundary_conditions, grid: StaggeredGrid) -> StokesFlow:
    """The section's :class:`StokesFlow` from its options and boundary conditions.

    Parameters
    ----------
    stokes : StokesFlow or mapping or None
        A flow as it is, or :class:`StokesFlow` options (``gravity``,
        ``fssa``, ``viscosity_mean``, ``nonlinear_tolerance``, ...) over
        :data:`SECTION_STOKES_DEFAULTS`.
    boundary_conditions : BoundaryConditions or callable or None
        The velocity conditions, or a function of the section grid that makes
        them; None: those of ``stokes`` or free slip on every side with the
        pressure zero at the top of the air (:data:`AIR_TOP_PRESSURE`).
    grid : StaggeredGrid
        The section grid.

    Raises
    ------
    ValueError
        For an option that :class:`StokesFlow` does not take (listing those it
        does), or boundary conditions given twice.
    """
    bc = boundary_conditions(grid) if callable(boundary_conditions) else boundary_conditions
    if bc is not None and not isinstance(bc, BoundaryConditions):
        raise TypeError(f"boundary_conditions must be a BoundaryConditions or a function of the section grid "
                        f"returning one, got {type(bc).__name__}")
    if isinstance(stokes, StokesFlow):
        if bc is not None and stokes.bc is not None:
            raise ValueError("boundary_conditions are given twice: as boundary_conditions and as stokes.bc")
        return replace(stokes, bc=bc or stokes.bc or BoundaryConditions(**AIR_TOP_PRESSURE))
    if stokes is not None and not isinstance(stokes, Mapping):
        raise TypeError(f"stokes must be a StokesFlow, a mapping of its options or None, got {type(stokes).__name__}")
    options = {**SECTION_STOKES_DEFAULTS, **(stokes or {})}
    allowed = [f.name for f in fields(StokesFlow) if f.init and f.name != "bc"]
    unknown = sorted(set(options) - set(allowed))
    if unknown:
        raise ValueError(f"stokes: unknown option(s) {unknown}; StokesFlow takes {', '.join(allowed)} "
                         "(the boundary conditions are boundary_conditions)")
    return StokesFlow(bc=bc or BoundaryConditions(**AIR_TOP_PRESSURE), **options)


def prescribed_flow(velocity: Callable, grid: StaggeredGrid) -> PrescribedFlow:
    """A :class:`PrescribedFlow` from ``velocity(x, y) -> (vx, vy)`` (m/s) on the staggered velocity nodes.

    Raises a ValueError naming ``kinematic_velocity`` if a value is not finite.
    """
    Xx, Yx = grid.family("vx").meshgrid()
    Xy, Yy = grid.family("vy").meshgrid()
    vx = check_finite("kinematic_velocity vx", np.broadcast_to(velocity(Xx, Yx)[0], Xx.shape), "m/s")
    vy = check_finite("kinematic_velocity vy", np.broadcast_to(velocity(Xy, Yy)[1], Xy.shape), "m/s")
    return PrescribedFlow(vx, vy)


def _at_rest(x, y):
    """No motion: the default prescribed flow."""
    return np.zeros_like(x), np.zeros_like(y)


def _populated(swarm: MarkerSwarm, below, surface, layers, table: MaterialTable, air: int, *, geotherm,
               surface_t: float, initial_temperature) -> None:
    """Give the swarm its materials, deposition time and (with a ``geotherm``) temperature, in place."""
    swarm.material = layer_materials(below, layers, table, air)
    swarm.add_property("deposition_time", -1.0, units="s",
                       long_name="model time at which the marker became sediment (-1: not deposited)")
    if geotherm is not None:
        if initial_temperature is None:
            T = np.array(geotherm.temperature(below, surface), dtype=float)
        else:
            T = np.broadcast_to(initial_temperature(swarm.x, swarm.y), swarm.x.shape).copy()
        T[swarm.material == air] = surface_t
        swarm.add_property("temperature", T, units="K", long_name="temperature", new_value="grid")


def build_section(x, surface, *, depth: float = 100.0e3, air_thickness: float = 20.0e3,
                  number_of_columns: int, number_of_rows: int = 40, layers: Sequence = (("basement", None),),
                  materials: MaterialTable, air: str = "sticky_air", sediment: str | None = "sediment",
                  flow: str = "stokes", stokes=None, boundary_conditions=None,
                  kinematic_velocity: Callable | None = None, material_transport: str = "markers",
                  thermal: bool = True, surface_temperature: float = 273.15, basal_temperature: float | None = None,
                  geotherm=None, initial_temperature: Callable | None = None, thermal_scheme: str = "implicit",
                  markers_per_cell: int = 16, inflow: Sequence | None = None, advection: str = "rk4",
                  courant: float = 0.5, seed: int = 0) -> Section:
    """Build a layered section under sticky air as a model (module notes).

    Parameters
    ----------
    x, surface : array_like
        Sample positions (m, increasing) and initial rock-surface height there (m).
    depth, air_thickness : float, optional
        Base below elevation 0 and sticky air above the highest surface (m).
    number_of_columns, number_of_rows : int
        Cells in x and in y.
    layers : sequence of (str, float or None), optional
        Material and bottom depth below the initial surface (m), top to bottom.
    materials : MaterialTable
        Holds every layer, ``air`` and ``sediment``.
    air, sediment : str, optional
        Names of the sticky air and of deposited markers (None: no deposition).
    flow : str, optional
        Family ``flow``: ``"stokes"`` (:func:`stokes_flow`) or ``"kinematic"`` (``kinematic_velocity``).
    stokes : StokesFlow or mapping, optional
        See :func:`stokes_flow`.
    boundary_conditions : BoundaryConditions or callable, optional
        See :func:`stokes_flow`.
    kinematic_velocity : callable, optional
        ``f(x, y) -> (vx, vy)`` in m/s for ``flow="kinematic"`` (default at rest).
    material_transport : str, optional
        Member of the family ``material_transport`` (``"markers"``, ``"upwind"``).
    thermal : bool, optional
        Heat on markers and grid: top and base at fixed temperature, sides insulated.
    surface_temperature : float, optional
        Temperature of the air and the top (K).
    basal_temperature : float, optional
        Temperature of the base (K); None: 1573.15 K, or a steady geotherm's
        own (:mod:`litholab.model.initial_geotherm` refuses one that disagrees).
    geotherm : str or mapping, optional
        The initial temperature: a member of the family ``initial_geotherm``
        (``"linear"``, ``"steady_radiogenic"``) or ``{"kind": name, option:
        value, ...}`` (SI units, K; :func:`~litholab.model.initial_geotherm.initial_geotherm`);
        None is ``"linear"``. Needs ``thermal``; not with ``initial_temperature``.
    initial_temperature : callable, optional
        ``f(x, y) -> T`` (K) on the markers, in place of a geotherm.
    thermal_scheme : str, optional
        Family ``thermal_scheme``.
    markers_per_cell : int, optional
        Initial markers per cell and refill count (refill below a quarter of it).
    inflow : sequence or callable, optional
        :class:`~litholab.markers.Inflow` objects or ``(side, material name)``
        pairs, or a function of the section grid and ``materials`` returning
        them; default the deepest layer through the bottom.
    advection : str, optional
        Member of the family ``integrator``.
    courant : float, optional
        Marker Courant number of the model's steps.
    seed : int, optional
        Seed of the marker layout and of population control.

    Returns
    -------
    Section

    Raises
    ------
    ValueError
        For ``geotherm`` without ``thermal`` or beside ``initial_temperature``, or refused by it.
    """
    check_name("flow", flow, "flow")
    x = np.asarray(x, dtype=float)
    h0 = np.asarray(surface, dtype=float)
    geo = _checked_geotherm(geotherm, thermal, initial_temperature, layers=list(layers), materials=materials,
                            surface_temperature=surface_temperature, basal_temperature=basal_temperature,
                            depth=depth, surface=h0)
    grid = section_grid(x, h0, depth=depth, air_thickness=air_thickness, number_of_columns=number_of_columns,
                        number_of_rows=number_of_rows)
    air_id = materials.id(air)
    swarm = _layered_markers(grid, x, h0, list(layers), materials, air_id, int(markers_per_cell), seed,
                             geotherm=geo, surface_t=surface_temperature, initial_temperature=initial_temperature)
    heat = None if geo is None else _heat(grid, geo.base_temperature(np.interp(grid.x_nodes, x, h0)),
                                          surface_temperature, thermal_scheme)
    motion = (stokes_flow(stokes, boundary_conditions, grid) if flow == "stokes"
              else prescribed_flow(kinematic_velocity or _at_rest, grid))
    population = _population(inflow, grid, materials, list(layers), int(markers_per_cell), seed)
    sediment_id = materials.id(sediment) if sediment else None
    process = SurfaceErosion(x, h0, air=air_id, sediment=sediment_id,
                             air_temperature=surface_temperature if thermal else None,
                             deposition_time="deposition_time")
    model = Model(grid, swarm, materials, stokes=motion, thermal=heat, population=population,
                  advection=advection, courant=courant, surface=process,
                  **_marker_updates_and_composition(materials, material_transport))
    return Section(model, process, materials, air_id, sediment_id, geo)


def _layered_markers(grid: StaggeredGrid, x, h0, layers: list, materials: MaterialTable, air_id: int, per_cell: int,
                     seed: int, **temperature) -> MarkerSwarm:
    """The section's markers: regular columns with random phases (``column_phase``), the layers, air, temperature."""
    swarm = MarkerSwarm.regular(grid, per_cell, seed=seed, column_phase=True)
    surface_at_markers = np.interp(swarm.x, x, h0)
    _populated(swarm, surface_at_markers - swarm.y, surface_at_markers, layers, materials, air_id, **temperature)
    return swarm


def _heat(grid: StaggeredGrid, base_temperature, surface_temperature: float, scheme: str) -> Thermal:
    """Heat with the top at ``surface_temperature`` and the base at ``base_temperature`` (K), sides insulated."""
    return Thermal(bc=ThermalBC(top=("temperature", surface_temperature), bottom=("temperature", base_temperature)),
                   scheme=scheme, surface_heat="chain")


def _checked_geotherm(geotherm, thermal: bool, initial_temperature, **setting):
    """The built initial geotherm (None without heat); refuses one without heat or beside ``initial_temperature``."""
    if geotherm is not None and not thermal:
        raise ValueError(f"geotherm is the initial temperature of the heat process; with thermal=False give "
                         f"geotherm=None, got {geotherm!r}")
    if geotherm is not None and initial_temperature is not None:
        raise ValueError(f"give geotherm or initial_temperature, not both; got geotherm={geotherm!r} and an "
                         "initial_temperature function")
    return initial_geotherm(geotherm, **setting) if thermal else None


def _population(inflow, grid: StaggeredGrid, materials: MaterialTable, layers: list, per_cell: int,
                seed: int) -> PopulationControl:
    """Population control with the section's inflow (default the deepest layer through the bottom)."""
    if callable(inflow):
        inflow = inflow(grid, materials)
    for side in () if inflow is None else inflow:
        if not (isinstance(side, Inflow) or (isinstance(side, (tuple, list)) and len(side) == 2
                                             and all(isinstance(v, str) for v in side))):
            raise TypeError(f"inflow entries must be Inflow objects or (side, material name) pairs such as "
                            f"('bottom', 'mantle'), got {side!r}")
    sides = [side if isinstance(side, Inflow) else Inflow(side[0], materials.id(side[1]))
             for side in ([("bottom", layers[-1][0])] if inflow is None else inflow)]
    return PopulationControl(min_per_cell=max(1, per_cell // 4), per_cell=per_cell, inflow=sides, seed=seed)


def _marker_updates_and_composition(materials: MaterialTable, material_transport: str) -> dict:
    """Accumulated plastic strain where a law softens with it; the Eulerian composition if one is named."""
    extra = {}
    if "accumulated_strain" in materials.needs():
        extra["marker_updates"] = [AccumulatedStrain(plastic=True)]
    transport = choose("material_transport", material_transport, "material_transport")
    if transport is not None:
        extra["composition"] = transport()
    return extra


__all__ = ["AIR_TOP_PRESSURE", "SECTION_STOKES_DEFAULTS", "Section", "build_section", "layer_materials",
           "linear_geotherm", "prescribed_flow", "section_grid", "stokes_flow"]
