"""The Landlab component :class:`LithosphereSection`: a 2D marker-in-cell lithosphere under a map profile.

An adapter only: the numerics are those of :class:`litholab.model.Model`
(markers, Stokes or a prescribed flow, heat) with the surface process
:class:`litholab.surface.erosion.SurfaceErosion`. This module builds them from
the component's parameters, turns Landlab's topography changes along a
profile into a new rock surface, and writes the section's tectonics and
surface state back to node (and link) fields.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence

import numpy as np
from landlab import Component, RasterModelGrid

from litholab import SECONDS_PER_YEAR, ZERO_CELSIUS
from litholab.grid import StaggeredGrid
from litholab.markers import Inflow, MarkerSwarm, PopulationControl, grid_to_markers, marker_velocity
from litholab.materials import MaterialTable, load_materials
from litholab.model import PHASES, AccumulatedStrain, Model, PrescribedFlow, StokesFlow, Thermal, UpwindComposition
from litholab.registry import names as registry_names
from litholab.stokes import BoundaryConditions
from litholab.surface.erosion import SurfaceErosion
from litholab.thermal.boundary import ThermalBC
from litholab.thermochron.tracking import MarkerHistory, age_fields, check_systems, path_ages
from litholab.validation import check_choice, check_finite, check_positive

from .fields import GERYA_2019_BIBTEX as _BIBTEX
from .fields import SURFACE_FIELDS, node_field

#: Landlab node status of a closed node (no flux, elevation not used).
_CLOSED = 4
#: Landlab node status of a core node.
_CORE = 0


#: Surface modes: the profile is one row, or the mean of the core rows.
SURFACE_MODES = ("row", "mean")
#: Flow modes.
FLOWS = ("stokes", "kinematic")
#: When the age fields are recomputed.
AGE_UPDATES = ("record", "request")
#: What carries the rock type: the markers, or the Eulerian upwind foil of cell fractions.
MATERIAL_TRANSPORTS = ("markers", "upwind")
#: Seconds in one Myr.
_SECONDS_PER_MYR = 1.0e6 * SECONDS_PER_YEAR


def _age_info() -> dict:
    """Optional ``_info`` entries of the age fields of every registered thermochronometer."""
    return {field: node_field(long_name[0].upper() + long_name[1:], units,
                              optional=True)
            for field, (_, units, long_name) in age_fields(registry_names("thermochronometer")).items()}


class LithosphereSection(Component):
    """A 2D marker-in-cell lithosphere section (x, depth) under a raster map, coupled to its topography.

    The section is a vertical slice in the map's x direction, from ``depth``
    below elevation 0 up to ``air_thickness`` above the highest initial rock
    surface; ``y`` is up (elevation, m). It holds markers of the ``layers``
    (rock types by depth below the initial surface), sticky ``air`` above the
    rock surface, the flow the caller names (``flow="stokes"``: Stokes with the
    free-surface stabilisation ``fssa``; ``flow="kinematic"``: a prescribed
    velocity), heat on markers and grid (``thermal=True``) and population
    control. What is not named is not built.

    **Profile and interpolation.** The profile is row ``profile_row`` of the
    map (``surface="row"``, default the middle row) or the mean of the core
    rows (``surface="mean"``). Its support is the profile's nodes inside the
    section's x extent that are not closed. The rock surface is sampled at the
    support nodes' x plus the extent's two ends (:attr:`profile_x`), so every
    support node is a sample; map -> section values are interpolated linearly
    between support nodes (constant beyond the outermost ones), section -> map
    values linearly between samples. The Stokes/heat grid has its own spacing
    (``number_of_columns``, ``number_of_rows``).

    **One exchange per** :meth:`run_one_step` ``(dt)`` (dt in years):

    1. *Erosion in.* At core support nodes the erosion/deposition increment
       is the change of the profile since the component's last write
       ("pure erosion" differencing, so interpolation never accumulates): the
       samples' surface moves by the interpolated increment. At non-core
       support nodes (fixed-value boundaries such as base level) the surface is
       set to Landlab's elevation. Markers of rock (any non-air material) above
       the new surface become air (counted in ``budget["rock_to_air"]``); air
       markers below it become ``sediment`` with the model time as their
       ``deposition_time`` (s) (``budget["air_to_sediment"]``); the volumes
       from the elevation change are ``budget["eroded"]`` and
       ``budget["deposited"]`` (m^2 per unit width).
    2. *Model.* The model advances ``dt`` exactly (:meth:`litholab.model.Model.run`,
       sub-stepping at its Courant and thermal limits); the surface chain is
       advected with the markers.
    3. *Tectonics out.* The advected surface is put back on the samples
       (semi-Lagrangian, linear interpolation: the horizontal advection of
       the surface). The surface's vertical and horizontal velocity, from the
       last sub-step's flow evaluated on this deformed surface, go to
       ``rock__uplift_rate`` and ``rock__horizontal_velocity`` at every node
       (extruded along y) and to ``advection__velocity`` at links (the x
       velocity on horizontal links, 0 on vertical ones). With
       ``apply_tectonics=True`` (default) the component owns uplift and
       horizontal advection of topography: it adds the surface's change at
       fixed x over the step (uplift and advection together), interpolated to
       the map and extruded along y, to ``topographic__elevation`` at the core
       nodes; the driver must not uplift or advect the topography. With
       ``apply_tectonics=False`` the driver owns both (e.g. ``z += uplift * dt``
       and ``AdvectionSolverTVD`` on ``advection__velocity``) and the component
       never writes ``topographic__elevation``; the change it expects the
       driver to make is ``topographic__tectonic_change`` (m, the section's own
       change over the step just run), which it subtracts at the next call, so
       whatever the driver does differently is taken as erosion/deposition
       and the section keeps Landlab's topography at the support nodes.
    4. *Surface state out* at every node (extruded along y): ``rock_type__id``
       (the topmost rock marker's material near each sample), its
       ``rock__erodibility`` (for ``FastscapeEroder(K_sp="rock__erodibility")``),
       ``surface__heat_flux`` (with ``thermal``), ``rock__exhumation_rate``
       (the erosion rate of step 1, m/yr) and ``rock__cumulative_exhumation``.

    Either way the section's surface and Landlab's profile agree at the core
    support nodes to round-off after every call.

    **Thermochronometer ages** (with ``thermal``, for the systems named in
    ``thermochronometers``: ``"ahe"``, ``"zhe"``, ``"mar"``, ``"aft"``). The
    component records the temperature of every marker, by its stable id
    (:attr:`MarkerSwarm.ids <litholab.markers.MarkerSwarm.ids>`), at
    construction and then at the end of every call at least ``age_interval``
    years after the last record (:class:`~litholab.thermochron.tracking.MarkerHistory`).
    Air markers record the air temperature, so sediment deposited during the
    run has the surface temperature before its deposition (no inherited
    age). A marker that appears after the first record (population control
    refilling a cell) takes, for the records before its own first one, the
    history of the nearest marker recorded before (and that marker's
    inherited history in turn): every marker present has a path from the
    first record. The surface sample of each profile point is the marker
    the surface rock type comes from (the topmost rock marker within two
    cells below the surface near the sample; the nearest sample's where none
    is; :attr:`surface_marker_depth` says how deep it lies, which where
    markers are sparse can be a cell or more); its path -- plus its current
    temperature when the state is newer than the last record -- goes to
    :func:`litholab.thermochron.ages`. Ages
    are in Myr before the time they are computed and count from the first
    record (an age equal to the run time means rock already closed at the
    start). The node fields (``apatite_he__age``, ...; ``apatite_ft__mean_track_length``
    with ``"aft"``) exist only for the named systems, extruded along y like the
    rock type, NaN until the second record, and are updated at every record
    (``age_update="record"``) or by :meth:`update_ages`
    (``age_update="request"``). :meth:`marker_path` gives the T-t path of any
    recorded marker. Memory is one float64 per marker ever present per record.

    **Heat.** The top and base of the section are held at
    ``surface_temperature`` and ``basal_temperature``, the sides insulated;
    air markers are reset to ``surface_temperature`` at every sub-step. For
    the rock surface itself to sit at that temperature, give the air a high
    heat capacity and a rock-like conductivity (e.g. ``material_overrides=
    {"sticky_air": {"heat_capacity": 1e9, "thermal_conductivity": 3.0}}``): a
    node whose markers include air then keeps the air's temperature, while a
    highly conductive air would short-circuit the top rock cell and move the
    effective surface one cell down. ``surface__heat_flux`` is
    ``k (T(h - dy) - T(h)) / dy`` at the rock surface ``h``, k of the surface
    rock. Landlab time is in years at
    the boundary; the core runs in SI seconds and kelvin.

    **Rheology.** Each material's law (:attr:`litholab.materials.Material.law`)
    gives its viscosity; a law that depends on the strain rate or pressure
    is iterated on when ``nonlinear_tolerance`` is given (Picard). A
    material whose law softens with accumulated strain (a Drucker-Prager law
    with ``cohesion_softened`` or ``friction_angle_softened``, alone or as a
    composite's yield member) makes the markers carry ``accumulated_strain``,
    integrated from the plastic part of the strain rate
    (:class:`~litholab.model.AccumulatedStrain` with ``plastic=True``);
    without one, no strain is computed.

    Parameters
    ----------
    grid : RasterModelGrid
        The map, at least 3 rows of nodes; needs ``topographic__elevation``.
    profile_row : int or None, optional
        Map row of the profile (``surface="row"``); default the middle row.
    surface : {"row", "mean"}, optional
        The profile: one row, or the mean of the core rows (default ``"row"``).
    x_extent : (float, float) or None, optional
        The section's x range (m), inside the map's; default the map's.
    depth : float, optional
        Depth of the section's base below elevation 0 (m), default 100 km.
    air_thickness : float, optional
        Sticky air above the highest initial rock surface (m), default 20 km.
    number_of_columns : int or None, optional
        Cells of the section in x; default the map's cells across the extent.
    number_of_rows : int, optional
        Cells of the section in y (default 40).
    layers : sequence of (str, float or None), optional
        The initial rock, top to bottom: material name and bottom depth below
        the initial surface (m); the last layer (depth None) reaches the base.
        Default ``(("basement", None),)``.
    materials : MaterialTable or None, optional
        The rock types; default the layers, ``sediment`` and ``air`` from the
        built-in table.
    material_overrides : mapping, optional
        ``{name: {property: value}}`` applied to the built-in table (SI units).
    sediment : str or None, optional
        Material of deposited markers (default ``"sediment"``); None forbids
        deposition.
    air : str, optional
        Material above the rock surface (default ``"sticky_air"``).
    flow : {"stokes", "kinematic"}, optional
        Stokes flow (default) or a prescribed velocity.
    boundary_conditions : BoundaryConditions or None, optional
        Stokes velocity conditions; default free slip on all sides.
    gravity : float, optional
        Gravity (m/s^2), default 9.81.
    fssa : float or None, optional
        Free-surface stabilisation theta of the Stokes flow (default 0.5; None: off).
    viscosity_mean : str, optional
        Marker -> node viscosity averaging (default ``"geometric"``).
    nonlinear_tolerance : float or None, optional
        Picard iterations of the Stokes flow when a material's law depends on
        the strain rate or pressure (:class:`~litholab.model.StokesFlow`):
        the relative velocity change (dimensionless) at which they stop.
        None (default): one solve per step.
    max_picard : int, optional
        Most Stokes solves per step of the Picard iterations (default 25).
    picard_acceleration : str, optional
        A member of the family ``picard_acceleration``: ``"anderson"`` mixes
        the Picard iterates (:class:`~litholab.model.StokesFlow`); ``"none"``
        (default): plain Picard.
    material_transport : {"markers", "upwind"}, optional
        What carries the rock type: the markers (default) or the Eulerian
        foil of cell fractions advected by donor-cell upwind
        (:class:`litholab.model.UpwindComposition`), which smears a thin
        layer. With ``"upwind"`` the equations, the surface rock type and the
        ``material`` section field come from the fractions (the dominant
        rock type: argmax of the fractions), and the markers carry only
        temperature and history.
    kinematic_velocity : callable or None, optional
        ``f(x, y) -> (vx, vy)`` in m/yr for ``flow="kinematic"``, evaluated on
        the staggered velocity nodes (x, y in m); default the uniform
        ``(0, rock_uplift_rate)``.
    rock_uplift_rate : float, optional
        Uniform vertical velocity of ``flow="kinematic"`` without
        ``kinematic_velocity`` (m/yr), default 0.
    thermal : bool, optional
        Heat on markers and grid (default True).
    surface_temperature : float, optional
        Temperature of the air and of the section's top (degC), default 0.
    basal_temperature : float, optional
        Temperature of the section's base (degC), default 1300.
    initial_temperature : callable or None, optional
        ``f(x, y) -> T`` in degC on the markers; default linear in depth below
        the rock surface from ``surface_temperature`` to ``basal_temperature``.
    thermal_scheme : str, optional
        Heat time scheme (default ``"implicit"``).
    markers_per_cell : int, optional
        Initial markers per cell and refill count (default 16).
    inflow : sequence of (str, str) or None, optional
        ``(side, material)`` where material enters; default the deepest layer
        through the bottom.
    advection : str, optional
        Marker integrator (default ``"rk4"``).
    courant : float, optional
        Marker Courant number of the sub-steps (default 0.5).
    max_substeps : int, optional
        The most model sub-steps one :meth:`run_one_step` may take (default
        1000); a step that needs more raises (use a smaller dt).
    apply_tectonics : bool, optional
        Whether the component applies uplift and horizontal advection to
        ``topographic__elevation`` (default True; see above).
    seed : int, optional
        Seed of the marker layout and population control (default 0).
    thermochronometers : sequence of str, optional
        Systems whose surface ages are computed (default none: no record is
        kept and no age field is made); needs ``thermal``.
    age_interval : float, optional
        Minimum time between marker temperature records (yr), default 1e5.
    age_update : {"record", "request"}, optional
        When the age fields are recomputed (default at every record).
    age_options : mapping, optional
        ``{system: {option: value}}`` passed to the system's ``ages``.

    Attributes
    ----------
    model : litholab.model.Model
    section_grid : litholab.grid.StaggeredGrid
    markers : MarkerSwarm
    materials : MaterialTable
    profile_x : ndarray
        x of the surface samples (m).
    surface_elevation : ndarray
        Rock-surface height at :attr:`profile_x` (m).
    budget : dict
        Cumulative ``"eroded"``, ``"deposited"``, ``"rock_to_air"``,
        ``"air_to_sediment"`` (m^2 per unit width).
    last_timings : dict
        Wall seconds of the last :meth:`run_one_step`: ``"exchange"``, the
        model phases summed over sub-steps and, with thermochronometers,
        ``"ages"`` (recording and age computation).
    last_reports : list of litholab.model.StepReport
        The model's report of every sub-step of the last :meth:`run_one_step`
        (time step, Picard iterations and residuals in ``info``).

    References
    ----------
    **Required Software Citation(s) Specific to this Component**

    Gerya, T. (2019). Introduction to Numerical Geodynamic Modelling, 2nd
    edition. Cambridge University Press. https://doi.org/10.1017/9781316534243

    **Additional References**

    Kaus, B. J. P., Muehlhaus, H., May, D. A. (2010). A stabilization
    algorithm for geodynamic numerical simulations with a free surface.
    Physics of the Earth and Planetary Interiors 181, 12-20.

    Examples
    --------
    A kinematic section uplifted at 1 mm/yr under a 3-row map; the driver
    holds the surface at 0 (erosion balances uplift):

    >>> grid = RasterModelGrid((3, 11), xy_spacing=1000.0)
    >>> z = grid.add_zeros("topographic__elevation", at="node")
    >>> sec = LithosphereSection(grid, flow="kinematic", rock_uplift_rate=1e-3, depth=5e3,
    ...                          air_thickness=1e3, number_of_rows=12, thermal=False)
    >>> for _ in range(3):
    ...     sec.run_one_step(100e3)          # 100 m of uplift, applied to z by the component
    ...     z[grid.core_nodes] = 0.0         # an eroder removes it
    >>> sec.run_one_step(100e3)
    >>> f = grid.at_node
    >>> round(float(f["rock__uplift_rate"][5]), 9), round(float(f["rock__exhumation_rate"][16]), 9)
    (0.001, 0.001)
    >>> round(sec.budget["eroded"] / 10e3, 6)
    300.0
    """

    _name = "LithosphereSection"

    _unit_agnostic = False

    _cite_as = _BIBTEX

    _info = {
        **SURFACE_FIELDS,
        "surface__heat_flux": {**SURFACE_FIELDS["surface__heat_flux"], "optional": True},  # with thermal only
        "rock__exhumation_rate": node_field(
            "Erosion rate of the rock surface over the last step (negative: deposition)", "m/yr"),
        "rock__uplift_rate": node_field("Vertical velocity of the rock at the deformed land surface (positive up)",
                                        "m/yr"),
        "rock__horizontal_velocity": node_field(
            "Velocity of the rock at the deformed land surface along the grid's x axis", "m/yr"),
        "topographic__tectonic_change": node_field(
            "Change of the land surface at fixed x due to rock uplift and horizontal advection over the last step",
            "m"),
        "advection__velocity": node_field("Link-parallel advection velocity magnitude", "m/y", mapping="link"),
        **_age_info(),
    }

    def __init__(
        self,
        grid,
        *,
        profile_row: int | None = None,
        surface: str = "row",
        x_extent: Sequence[float] | None = None,
        depth: float = 100.0e3,
        air_thickness: float = 20.0e3,
        number_of_columns: int | None = None,
        number_of_rows: int = 40,
        layers: Sequence = (("basement", None),),
        materials: MaterialTable | None = None,
        material_overrides: Mapping[str, Mapping[str, float]] | None = None,
        sediment: str | None = "sediment",
        air: str = "sticky_air",
        flow: str = "stokes",
        boundary_conditions: BoundaryConditions | None = None,
        gravity: float = 9.81,
        fssa: float | None = 0.5,
        viscosity_mean: str = "geometric",
        nonlinear_tolerance: float | None = None,
        max_picard: int = 25,
        picard_acceleration: str = "none",
        material_transport: str = "markers",
        kinematic_velocity: Callable | None = None,
        rock_uplift_rate: float = 0.0,
        thermal: bool = True,
        surface_temperature: float = 0.0,
        basal_temperature: float = 1300.0,
        initial_temperature: Callable | None = None,
        thermal_scheme: str = "implicit",
        markers_per_cell: int = 16,
        inflow: Sequence | None = None,
        advection: str = "rk4",
        courant: float = 0.5,
        max_substeps: int = 1000,
        apply_tectonics: bool = True,
        seed: int = 0,
        thermochronometers: Sequence[str] = (),
        age_interval: float = 1.0e5,
        age_update: str = "record",
        age_options: Mapping[str, Mapping] | None = None,
    ):
        if not isinstance(grid, RasterModelGrid):
            raise TypeError(f"grid must be a landlab RasterModelGrid (the section lies under one of its rows), "
                            f"got {type(grid).__name__}")
        nrows, ncols = grid.shape
        if nrows < 3:
            raise ValueError(f"grid must have at least 3 rows of nodes (core nodes between two boundary rows), "
                             f"got {nrows}")
        check_choice("surface", surface, SURFACE_MODES)
        check_choice("flow", flow, FLOWS)
        check_choice("material_transport", material_transport, MATERIAL_TRANSPORTS)
        systems = check_systems(thermochronometers, "thermochronometers")
        if systems and not thermal:
            raise ValueError(f"thermochronometers {list(systems)} need the section's heat: pass thermal=True")
        age_interval = float(check_positive("age_interval", age_interval, "yr"))
        check_choice("age_update", age_update, AGE_UPDATES)
        if age_options is not None and (not isinstance(age_options, Mapping)
                                        or not all(isinstance(v, Mapping) for v in age_options.values())):
            raise TypeError(f"age_options must map system names to option mappings, got {age_options!r}")
        extra = [n for n in (age_options or {}) if n not in systems]
        if extra:
            raise ValueError(f"age_options names systems {extra} that thermochronometers does not name "
                             f"({list(systems)})")
        if profile_row is None:
            profile_row = nrows // 2
        if isinstance(profile_row, bool) or int(profile_row) != profile_row or not 0 <= profile_row < nrows:
            raise ValueError(f"profile_row must be a row index in [0, {nrows - 1}], got {profile_row!r}")
        super().__init__(grid)
        self._row = int(profile_row)
        self._surface_mode = surface
        self._apply_tectonics = bool(apply_tectonics)
        if isinstance(max_substeps, bool) or not isinstance(max_substeps, (int, np.integer)) or max_substeps < 1:
            raise ValueError(f"max_substeps must be an integer >= 1, got {max_substeps!r}")
        self._max_substeps = int(max_substeps)
        self._thermal_on = bool(thermal)
        self._ncols = ncols
        self._col_x = np.asarray(grid.x_of_node[:ncols], dtype=float)

        # --- extent and the profile's support ------------------------------------------------
        gx0, gx1 = float(self._col_x[0]), float(self._col_x[-1])
        if x_extent is None:
            x0, x1 = gx0, gx1
        else:
            ext = check_finite("x_extent", x_extent, "m")
            if ext.shape != (2,) or not ext[0] < ext[1]:
                raise ValueError(f"x_extent must be (x_min, x_max) with x_min < x_max, got {x_extent!r}")
            x0, x1 = float(ext[0]), float(ext[1])
            tol = 1e-9 * (gx1 - gx0)
            if x0 < gx0 - tol or x1 > gx1 + tol:
                raise ValueError(f"x_extent {x_extent!r} is wider than the grid: the section must lie within the "
                                 f"grid's x range [{gx0:g}, {gx1:g}] m")
            x0, x1 = max(x0, gx0), min(x1, gx1)
        status = np.asarray(grid.status_at_node).reshape(nrows, ncols)[self._row]
        inside = (self._col_x >= x0 - 1e-9 * (x1 - x0)) & (self._col_x <= x1 + 1e-9 * (x1 - x0))
        support = np.flatnonzero(inside & (status != _CLOSED))
        if support.size == 0:
            raise ValueError(f"x_extent [{x0:g}, {x1:g}] m holds no open node of profile row {self._row}")
        self._support = support
        self._support_core = status[support] == _CORE
        self._x_support = self._col_x[support]
        self._profile_x = np.unique(np.concatenate([[x0], self._x_support, [x1]]))
        mid = 0.5 * (self._profile_x[1:] + self._profile_x[:-1])
        self._col_sample = np.searchsorted(mid, self._col_x)          # nearest sample of each map column
        self._node_col = np.arange(grid.number_of_nodes) % ncols
        self._core = np.asarray(grid.core_nodes)
        self._core_rows = np.arange(1, nrows - 1)

        z = grid.at_node["topographic__elevation"]
        check_finite("topographic__elevation", z, "m")
        profile = self._profile(z)
        h0 = np.interp(self._profile_x, self._x_support, profile[support])

        # --- materials, grid, markers ---------------------------------------------------------
        names, bottoms = self._parse_layers(layers)
        wanted = list(dict.fromkeys(names + ([sediment] if sediment else []) + [air]))
        if isinstance(materials, MaterialTable):
            if material_overrides:
                raise ValueError("material_overrides apply to the built-in table; pass a MaterialTable or "
                                 f"overrides, not both (got overrides for {sorted(material_overrides)})")
            table = materials
        elif materials is None:
            try:
                table = load_materials(wanted, material_overrides)
            except KeyError as err:
                raise ValueError(f"layers/sediment/air: {err.args[0]}") from None
        else:
            raise TypeError(f"materials must be a MaterialTable or None, got {type(materials).__name__}")
        missing = [n for n in wanted if n not in table.names]
        if missing:
            raise ValueError(f"layers/sediment/air name materials {missing} missing from materials {table.names}")
        self._materials = table
        self._air = table.id(air)
        self._sediment = table.id(sediment) if sediment else None
        self._erodibility = table.values("erodibility")
        self._conductivity = table.values("thermal_conductivity")

        depth = float(check_positive("depth", depth, "m"))
        air_thickness = float(check_positive("air_thickness", air_thickness, "m"))
        top = float(np.max(h0)) + air_thickness
        if np.min(h0) <= -depth:
            raise ValueError(f"depth must reach below the lowest surface ({np.min(h0):g} m), got {depth!r}")
        if number_of_columns is None:
            number_of_columns = max(2, int(support.size - 1) if support.size > 2 else 2)
        for name, n in (("number_of_columns", number_of_columns), ("number_of_rows", number_of_rows)):
            if isinstance(n, bool) or int(n) != n or n < 2:
                raise ValueError(f"{name} must be an integer >= 2 cells, got {n!r}")
        self._section_grid = StaggeredGrid(int(number_of_columns), int(number_of_rows), width=x1 - x0,
                                           height=top + depth, x0=x0, y0=-depth)
        g = self._section_grid
        swarm = MarkerSwarm.regular(g, markers_per_cell, seed=seed)
        below = np.interp(swarm.x, self._profile_x, h0) - swarm.y   # depth below the initial surface
        material = np.full(len(swarm), table.id(names[-1]), dtype=np.int32)
        for name, bottom in zip(names[-2::-1], bottoms[::-1]):
            material[below < bottom] = table.id(name)
        material[below < 0.0] = self._air
        swarm.material = material
        swarm.add_property("deposition_time", -1.0, units="s",
                           long_name="model time at which the marker became sediment (-1: not deposited)")

        # --- processes -------------------------------------------------------------------------
        Ts = float(check_finite("surface_temperature", surface_temperature, "degC")) + ZERO_CELSIUS
        Tb = float(check_finite("basal_temperature", basal_temperature, "degC")) + ZERO_CELSIUS
        self._surface_temperature = Ts
        heat = None
        if self._thermal_on:
            if initial_temperature is None:
                frac = np.clip(below / np.maximum(np.interp(swarm.x, self._profile_x, h0) + depth, 1e-30), 0, 1)
                T = Ts + (Tb - Ts) * frac
            else:
                T = check_finite("initial_temperature", initial_temperature(swarm.x, swarm.y), "degC") + ZERO_CELSIUS
                T = np.broadcast_to(T, swarm.x.shape).copy()
            T[material == self._air] = Ts
            swarm.add_property("temperature", T, units="K", long_name="temperature", new_value="grid")
            heat = Thermal(bc=ThermalBC(top=("temperature", Ts), bottom=("temperature", Tb)), scheme=thermal_scheme)
        if flow == "stokes":
            stokes = StokesFlow(bc=boundary_conditions or BoundaryConditions(), gravity=gravity, fssa=fssa,
                                viscosity_mean=viscosity_mean, nonlinear_tolerance=nonlinear_tolerance,
                                max_picard=max_picard, picard_acceleration=picard_acceleration)
        else:
            rate = float(check_finite("rock_uplift_rate", rock_uplift_rate, "m/yr"))
            vel = kinematic_velocity or (lambda x, y: (np.zeros_like(x), np.full_like(y, rate)))
            Xx, Yx = g.family("vx").meshgrid()
            Xy, Yy = g.family("vy").meshgrid()
            vx = check_finite("kinematic_velocity vx", np.broadcast_to(vel(Xx, Yx)[0], Xx.shape), "m/yr")
            vy = check_finite("kinematic_velocity vy", np.broadcast_to(vel(Xy, Yy)[1], Xy.shape), "m/yr")
            stokes = PrescribedFlow(vx / SECONDS_PER_YEAR, vy / SECONDS_PER_YEAR)
        if inflow is None:
            inflow = [("bottom", names[-1])]
        sides = [Inflow(side, table.id(name)) for side, name in inflow]
        per_cell = int(markers_per_cell)
        population = PopulationControl(min_per_cell=max(1, per_cell // 4), per_cell=per_cell, inflow=sides,
                                       seed=seed)
        self._process = SurfaceErosion(self._profile_x, h0, air=self._air, sediment=self._sediment,
                                       air_temperature=Ts if self._thermal_on else None,
                                       deposition_time="deposition_time")
        extra = {}
        if "accumulated_strain" in table.needs():
            extra["marker_updates"] = [AccumulatedStrain(plastic=True)]
        self._transport = material_transport
        if material_transport == "upwind":
            extra["composition"] = UpwindComposition()
        self._model = Model(g, swarm, table, stokes=stokes, thermal=heat, population=population,
                            advection=advection, courant=courant, surface=self._process, **extra)

        # --- Landlab state ---------------------------------------------------------------------
        self._reference = profile.copy()           # the profile the component expects before erosion
        self.last_timings = dict.fromkeys(("exchange",) + tuple(PHASES), 0.0)
        self.last_reports = []
        self.initialize_output_fields()
        if self._thermal_on and "surface__heat_flux" not in grid.at_node:
            grid.add_zeros("surface__heat_flux", at="node")
        f = grid.at_node
        for name in ("rock__exhumation_rate", "rock__cumulative_exhumation", "rock__uplift_rate",
                     "rock__horizontal_velocity", "topographic__tectonic_change"):
            f[name].fill(0.0)
        grid.at_link["advection__velocity"].fill(0.0)
        self._write_surface_state()
        self._heat_state_initial()

        # --- thermochronometer records (only for the named systems) -------------------------------
        self._systems = systems
        self._age_interval = age_interval / 1.0e6          # Myr
        self._age_update = age_update
        self._age_options = {k: dict(v) for k, v in (age_options or {}).items()}
        self._age_fields = age_fields(systems)
        self._history = None
        self._sample_ages: dict[str, np.ndarray] = {}
        self._sample_ids = np.empty(0, dtype=np.int64)
        self._sample_depth = np.empty(0)
        self._ages_time = None
        if systems:
            for name, (_, units, _) in self._age_fields.items():
                if name in grid.at_node:
                    grid.at_node[name].fill(np.nan)
                else:
                    grid.add_field(name, np.full(grid.number_of_nodes, np.nan), at="node", units=units)
            self._history = MarkerHistory()
            self._record()

    # -- set-up helpers ------------------------------------------------------------------------------
    @staticmethod
    def _parse_layers(layers):
        layers = [tuple(layer) for layer in layers]
        if not layers or any(len(layer) != 2 or not isinstance(layer[0], str) for layer in layers):
            raise ValueError(f"layers must be a non-empty sequence of (material name, bottom depth in m) pairs, "
                             f"got {layers!r}")
        names = [n for n, _ in layers]
        bottoms = [float(check_positive(f"layers: bottom depth of {n!r}", b, "m")) for n, b in layers[:-1]]
        if any(b1 <= b0 for b0, b1 in zip(bottoms[:-1], bottoms[1:])):
            raise ValueError(f"layers: bottom depths must increase downward, got {bottoms}")
        return names, bottoms

    def _profile(self, z: np.ndarray) -> np.ndarray:
        """Elevation along the profile at every map column (m)."""
        zz = np.asarray(z).reshape(-1, self._ncols)
        if self._surface_mode == "row":
            return zz[self._row].astype(float, copy=True)
        return zz[self._core_rows].mean(axis=0)

    def _to_columns(self, values: np.ndarray) -> np.ndarray:
        """Section samples -> map columns, linear between samples."""
        return np.interp(self._col_x, self._profile_x, values)

    # -- public attributes ---------------------------------------------------------------------------
    model = property(lambda self: self._model, doc="The :class:`litholab.model.Model` the component steps.")
    section_grid = property(lambda self: self._section_grid,
                            doc="The section's staggered grid (x along the map's x, y up, m).")
    markers = property(lambda self: self._model.markers, doc="The model's markers (MarkerSwarm).")
    materials = property(lambda self: self._materials, doc="The rock types; ``rock_type__id`` indexes this table.")
    surface_process = property(lambda self: self._process,
                               doc="The surface process (rock-surface chain, erosion -> material changes, budget).")
    profile_x = property(lambda self: self._profile_x, doc="x of the surface samples (m).")
    surface_elevation = property(lambda self: self._process.height,
                                 doc="Rock-surface height at :attr:`profile_x` (m).")
    budget = property(lambda self: self._process.budget,
                      doc="Cumulative eroded/deposited volume and converted marker area (m^2 per unit width).")

    @property
    def time(self) -> float:
        """Model time (yr)."""
        return self._model.time / SECONDS_PER_YEAR

    material_transport = property(lambda self: self._transport,
                                  doc="What carries the rock type: 'markers' or 'upwind' (cell fractions).")

    # -- rock type from markers or fractions --------------------------------------------------------------
    def cell_fractions(self) -> np.ndarray:
        """Fraction of every material in each cell, shape ``(n_materials, ny, nx)`` (dimensionless).

        With ``material_transport="upwind"`` these are the model's advected
        fractions (``model.fields["material_fraction"]``); with markers, the
        share of each cell's markers of each material (cells without a
        marker: 0 for every material).
        """
        if self._transport == "upwind":
            return np.array(self._model.fields["material_fraction"], dtype=float)
        from litholab.model.composition import material_fractions

        return material_fractions(self._section_grid, self.markers, len(self._materials))

    def material_fraction(self, name: str) -> np.ndarray:
        """Fraction of material ``name`` in each cell, shape ``(ny, nx)`` (see :meth:`cell_fractions`).

        Raises
        ------
        ValueError
            If ``name`` is not one of :attr:`materials`.
        """
        if name not in self._materials.names:
            raise ValueError(f"material_fraction: material must be one of {self._materials.names}, got {name!r}")
        mid = self._materials.id(name)
        if self._transport == "upwind":
            return np.array(self._model.fields["material_fraction"][mid], dtype=float)
        from litholab.model.composition import cell_fraction_from_markers

        return cell_fraction_from_markers(self._section_grid, self.markers, mid)

    def _node_fractions(self) -> np.ndarray:
        """The upwind fractions carried to the basic nodes (mean of the cells around each node)."""
        f = np.asarray(self._model.fields["material_fraction"], dtype=float)
        padded = np.pad(f, ((0, 0), (1, 1), (1, 1)), mode="edge")
        return 0.25 * (padded[:, :-1, :-1] + padded[:, 1:, :-1] + padded[:, :-1, 1:] + padded[:, 1:, 1:])

    def _fraction_surface_material(self) -> np.ndarray:
        """Dominant rock (non-air) fraction in the cell just below the rock surface at each sample."""
        g = self._section_grid
        f = np.array(self._model.fields["material_fraction"], dtype=float)
        f[self._air] = 0.0
        ix = np.clip(((self._profile_x - g.x0) / g.dx).astype(np.int64), 0, g.nx - 1)
        h = np.clip(self._process.height, g.y0, g.y1)
        out = np.zeros(ix.size, dtype=np.int64)
        found = np.zeros(ix.size, dtype=bool)
        for below in (0.5, 1.5, 2.5):              # the first cell down with rock in it
            iy = np.clip(((h - below * g.dy - g.y0) / g.dy).astype(np.int64), 0, g.ny - 1)
            cell = f[:, iy, ix]
            take = ~found & (cell.sum(axis=0) > 1e-6)
            out[take] = cell[:, take].argmax(axis=0)
            found |= take
        if not found.any():
            return np.full(ix.size, int(self.markers.material[0]), dtype=np.int64)
        have = np.flatnonzero(found)
        xs = self._profile_x
        right = have[np.clip(np.searchsorted(xs[have], xs), 0, have.size - 1)]
        left = have[np.clip(np.searchsorted(xs[have], xs) - 1, 0, have.size - 1)]
        return out[np.where(np.abs(xs[left] - xs) <= np.abs(xs[right] - xs), left, right)]

    # -- thermochronometer ages -------------------------------------------------------------------------
    @property
    def thermochronometers(self) -> tuple[str, ...]:
        """The systems whose ages the component computes."""
        return self._systems

    @property
    def age_history(self) -> MarkerHistory | None:
        """The marker temperature records (time in Myr of model time); None without thermochronometers."""
        return self._history

    @property
    def ages_time(self) -> float | None:
        """Model time (yr) the age fields refer to; None before they are first computed."""
        return self._ages_time

    def _require_history(self) -> MarkerHistory:
        if self._history is None:
            raise RuntimeError("the section keeps no temperature records: pass thermochronometers=[...]")
        return self._history

    def marker_paths(self, ids):
        """Recorded T-t paths of the markers ``ids``.

        Parameters
        ----------
        ids : array_like of int
            Marker ids (:attr:`MarkerSwarm.ids`), each recorded at least once.

        Returns
        -------
        time : ndarray, shape (nt,)
            Record times (Myr of model time).
        temperature : ndarray, shape (n, nt)
            Temperature (K); before a marker's first record its inherited
            history (see the class notes), NaN after the marker is gone.

        Raises
        ------
        RuntimeError
            Without ``thermochronometers``.
        KeyError
            For an id never recorded.
        """
        return self._require_history().paths(ids)

    def marker_path(self, marker_id: int):
        """The recorded T-t path ``(time in Myr, temperature in K)`` of one marker (see :meth:`marker_paths`)."""
        time_myr, temp = self.marker_paths([int(marker_id)])
        return time_myr, temp[0]

    @property
    def surface_marker_ids(self) -> np.ndarray:
        """Ids of the markers that gave the last ages, one per surface sample (:attr:`profile_x`)."""
        return self._sample_ids.copy()

    @property
    def surface_marker_depth(self) -> np.ndarray:
        """Depth below the rock surface (m) of the markers that gave the last ages, one per surface sample."""
        return self._sample_depth.copy()

    def surface_ages(self) -> dict[str, np.ndarray]:
        """The last computed ages (Myr) and AFT track lengths (um) at the surface samples (:attr:`profile_x`)."""
        return {k: v.copy() for k, v in self._sample_ages.items()}

    def _surface_marker_index(self) -> np.ndarray:
        """Index of the topmost rock marker near each surface sample (the rule of the surface rock type)."""
        g, sw = self._section_grid, self.markers
        xs = self._profile_x
        chain = self._process.chain
        depth = np.interp(sw.x, chain.x, chain.y) - sw.y
        sel = np.flatnonzero((sw.material != self._air) & (depth >= -1e-9 * g.dy) & (depth <= 2.0 * g.dy))
        out = np.full(xs.size, -1, dtype=np.int64)
        if sel.size:
            bins = np.searchsorted(0.5 * (xs[1:] + xs[:-1]), sw.x[sel])
            order = np.lexsort((depth[sel], bins))
            b_sorted = bins[order]
            first = np.flatnonzero(np.r_[True, b_sorted[1:] != b_sorted[:-1]])
            out[b_sorted[first]] = sel[order[first]]
        have = np.flatnonzero(out >= 0)
        if have.size == 0:
            return out
        right = have[np.clip(np.searchsorted(xs[have], xs), 0, have.size - 1)]
        left = have[np.clip(np.searchsorted(xs[have], xs) - 1, 0, have.size - 1)]
        return out[np.where(np.abs(xs[left] - xs) <= np.abs(xs[right] - xs), left, right)]

    def update_ages(self) -> dict[str, np.ndarray]:
        """Compute the ages of the surface markers now and write the age fields.

        Returns
        -------
        dict
            ``{field name: values at the surface samples}`` (ages in Myr, AFT
            mean track length in um; NaN where no rock marker is found); empty
            before there are two records.
        """
        history = self._require_history()
        sw = self.markers
        index = self._surface_marker_index()
        if index.size == 0 or np.all(index < 0) or len(history) == 0:
            return {}
        ids = sw.ids[np.maximum(index, 0)]
        time_myr, temp = history.paths(ids)
        now = self._model.time / _SECONDS_PER_MYR
        if now > time_myr[-1] * (1.0 + 1e-12) + 1e-12:
            time_myr = np.append(time_myr, now)
            temp = np.concatenate([temp, sw["temperature"][np.maximum(index, 0)][:, None]], axis=1)
        if time_myr.size < 2:
            return {}
        ok = (index >= 0) & np.all(np.isfinite(temp), axis=1)
        values = {name: np.full(index.size, np.nan) for name in self._age_fields}
        if ok.any():
            for name, v in path_ages(self._systems, time_myr, temp[ok], options=self._age_options).items():
                values[name][ok] = v
        f = self.grid.at_node
        for name, v in values.items():
            f[name][:] = v[self._col_sample][self._node_col]
        safe = np.maximum(index, 0)
        depth = np.interp(sw.x[safe], self._process.chain.x, self._process.chain.y) - sw.y[safe]
        self._sample_depth = np.where(index >= 0, depth, np.nan)
        self._sample_ages, self._sample_ids, self._ages_time = values, ids, self.time
        return {k: v.copy() for k, v in values.items()}

    def _record(self) -> None:
        """Record every marker's temperature if ``age_interval`` has passed since the last record."""
        history = self._history
        now = self._model.time / _SECONDS_PER_MYR
        if len(history) and now - float(history.time[-1]) < self._age_interval * (1.0 - 1e-9):
            return
        sw = self.markers
        history.append(now, sw.ids, sw.x, sw.y, sw["temperature"])
        if self._age_update == "record" and len(history) >= 2:
            self.update_ages()

    def section_fields(self) -> dict[str, tuple[np.ndarray, str, str]]:
        """The section's fields on its basic nodes, shape ``(ny + 1, nx + 1)``.

        Returns
        -------
        dict
            ``name -> (values, units, long_name)``: ``"material"`` (dominant
            marker material id at each node: markers counted at their nearest
            node; with ``material_transport="upwind"`` the largest of the
            cell fractions averaged to the node) and, with ``thermal``,
            ``"temperature"`` (K).
        """
        g, sw = self._section_grid, self.markers
        if self._transport == "upwind":
            out = {"material": (self._node_fractions().argmax(axis=0), "1",
                                "dominant material id of the upwind cell fractions")}
        else:
            ix = np.clip(np.rint((sw.x - g.x0) / g.dx).astype(np.int64), 0, g.nx)
            iy = np.clip(np.rint((sw.y - g.y0) / g.dy).astype(np.int64), 0, g.ny)
            nmat = len(self._materials)
            counts = np.bincount((iy * (g.nx + 1) + ix) * nmat + sw.material,
                                 minlength=(g.nx + 1) * (g.ny + 1) * nmat).reshape(-1, nmat)
            out = {"material": (counts.argmax(axis=1).reshape(g.ny + 1, g.nx + 1), "1",
                                "dominant marker material id")}
        if self._thermal_on:
            T = self._model.fields.get("temperature")
            if T is None:
                T = self._grid_temperature()
            out["temperature"] = (np.asarray(T).copy(), "K", "temperature")
        return out

    # -- stepping -------------------------------------------------------------------------------------
    def run_one_step(self, dt: float) -> None:
        """Erosion in, the model over ``dt`` years, tectonics and surface state out.

        Parameters
        ----------
        dt : float
            The caller's step in years (> 0), honoured exactly by the model's sub-steps.

        A ValueError is raised (before anything changes) for a ``dt`` that is
        not positive and finite, a ``topographic__elevation`` that is not
        finite on the profile, or deposition without a sediment material.
        """
        dt = float(check_positive("dt", dt, "yr"))
        t0 = time.perf_counter()
        z = self.grid.at_node["topographic__elevation"]
        profile = self._profile(z)
        sup = self._support
        check_finite("topographic__elevation", profile[sup], "m")
        h_old = self._process.height
        h_old_sup = np.interp(self._x_support, self._profile_x, h_old)
        increment = np.where(self._support_core, profile[sup] - self._reference[sup], profile[sup] - h_old_sup)
        change = np.interp(self._profile_x, self._x_support, increment)
        self._process.set_surface(np.clip(h_old + change, self._section_grid.y0, self._section_grid.y1))
        exchange = time.perf_counter() - t0

        try:
            reports = self._model.run(dt * SECONDS_PER_YEAR, max_steps=self._max_substeps)
        except RuntimeError as err:
            raise ValueError(f"dt = {dt!r} yr needs more than max_substeps = {self._max_substeps} model steps "
                             f"({err}); use a smaller dt") from None

        t1 = time.perf_counter()
        tectonic = self._process.resample(self._section_grid)
        tect_cols = self._to_columns(tectonic)
        f = self.grid.at_node
        if self._apply_tectonics:
            z[self._core] += tect_cols[self._node_col[self._core]]
            self._reference = self._profile(z)
        else:
            self._reference = profile + tect_cols
        f["topographic__tectonic_change"][:] = tect_cols[self._node_col]
        erosion_cols = -self._to_columns(change)
        f["rock__exhumation_rate"][:] = erosion_cols[self._node_col] / dt
        f["rock__cumulative_exhumation"][:] += erosion_cols[self._node_col]
        self._write_velocity()
        self._write_surface_state()
        if self._thermal_on:
            self._write_heat_flux()
        t2 = time.perf_counter()
        if self._history is not None:
            self._record()
        timings = dict.fromkeys(("exchange",) + tuple(PHASES), 0.0)
        for r in reports:
            for k, v in r.timings.items():
                timings[k] = timings.get(k, 0.0) + v
        timings["exchange"] = exchange + t2 - t1
        if self._history is not None:
            timings["ages"] = time.perf_counter() - t2
        self.last_timings = timings
        self.last_reports = reports

    # -- out fields -------------------------------------------------------------------------------------
    def _write_velocity(self) -> None:
        g = self._section_grid
        vx, vy = self._model.fields["vx"], self._model.fields["vy"]
        h = np.clip(self._process.height, g.y0, g.y1)
        ux, uy = marker_velocity(g, vx, vy, self._profile_x, h)
        ux_cols = self._to_columns(ux * SECONDS_PER_YEAR)
        f = self.grid.at_node
        f["rock__uplift_rate"][:] = self._to_columns(uy * SECONDS_PER_YEAR)[self._node_col]
        f["rock__horizontal_velocity"][:] = ux_cols[self._node_col]
        links = self.grid.at_link["advection__velocity"]
        links.fill(0.0)
        hl = self.grid.horizontal_links
        tail, head = self.grid.node_at_link_tail[hl], self.grid.node_at_link_head[hl]
        links[hl] = 0.5 * (ux_cols[self._node_col[tail]] + ux_cols[self._node_col[head]])

    def _write_surface_state(self) -> None:
        if self._transport == "upwind":
            rock = self._fraction_surface_material()
        else:
            rock = self._process.surface_material(self._section_grid, self.markers,
                                                  default=int(self.markers.material[0]))
        cols = rock[self._col_sample]
        f = self.grid.at_node
        f["rock_type__id"][:] = cols[self._node_col]
        f["rock__erodibility"][:] = self._erodibility[cols][self._node_col]
        self._surface_rock = rock

    def _grid_temperature(self) -> np.ndarray:
        from litholab.thermal.transfer import temperature_to_grid

        sw = self.markers
        rho_c = (self._materials.values("density") * self._materials.values("heat_capacity"))[sw.material]
        return temperature_to_grid(self._section_grid, sw.x, sw.y, sw["temperature"], rho_c)

    def _heat_state_initial(self) -> None:
        if self._thermal_on:
            self._write_heat_flux(self._grid_temperature())

    def _write_heat_flux(self, T: np.ndarray | None = None) -> None:
        """``k (T(h - dy) - T(h)) / dy`` at the samples, k of the surface rock (W/m^2, positive up)."""
        g = self._section_grid
        T = self._model.fields["temperature"] if T is None else T
        h = np.clip(self._process.height, g.y0 + g.dy, g.y1)
        t_top = grid_to_markers(g, "basic", T, self._profile_x, h)
        t_below = grid_to_markers(g, "basic", T, self._profile_x, h - g.dy)
        q = self._conductivity[self._surface_rock] * (t_below - t_top) / g.dy
        self.grid.at_node["surface__heat_flux"][:] = self._to_columns(q)[self._node_col]
