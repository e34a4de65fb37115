"""Runner of the ``section`` scene kind: a lithosphere section shortened under a Landlab landscape.

A section scene (see ``litholab/scenes/section.toml``) couples a vertical 2D
marker-in-cell section (:class:`~litholab.components.LithosphereSection`:
crust and mantle lithosphere under sticky air, Stokes flow with the
free-surface stabilisation, heat) to Landlab's eroders on a raster map of a
few rows along the section. Sections and keys (SI units; time in years):

``[grid]``
    The map: ``rows`` (node rows across the section, >= 3), ``spacing`` (m),
    ``width`` (m, the length along x), ``initial_relief`` (m of random
    relief), ``seed``. Its left and right edges are open (base level at 0 m),
    the other two closed, so rivers run along the section to both ends.
``[section]``
    ``depth`` (m below 0), ``air_thickness`` (m), ``rows`` (cells in y),
    ``columns`` (cells in x; default the map's, so that the section's nodes
    lie under the map's columns), ``layers`` (``[material, bottom depth m]``
    top to bottom; the last is ``[material]`` and reaches the base),
    ``sediment``, ``air``, ``profile_row``, ``surface`` (``row`` | ``mean``),
    ``markers_per_cell``, ``advection`` (an integrator name), ``courant``,
    ``seed``.
``[kinematics]``
    The kinematic boundary that shortens the section. ``kind``:
    ``basal_discontinuity`` (Willett 1999 style: both plates converge at
    half the ``convergence_rate`` through the sides, the base moves with
    them, no slip, with the velocity discontinuity at ``s_point``) or
    ``side_inflow`` (the left plate moves in at ``convergence_rate`` against
    a fixed right side, free-slip base). The plates are the rock below the
    initial surface; what flows in leaves through the base, uniformly, so the
    mean surface stays level while the crust thickens and the mantle is
    displaced downward (a rising range is balanced by subsiding flanks: the
    box has no isostatic compensation).
``[stokes]``
    ``fssa`` (free-surface stabilisation theta, or ``false``),
    ``viscosity_mean`` (a marker-mean name), ``gravity`` (m/s^2).
``[thermal]``
    ``scheme`` (a thermal-scheme name), ``surface_temperature`` and
    ``basal_temperature`` (degC); leave the section out to switch heat off.
``[thermochron]``
    Surface ages from the markers' temperature history (needs ``[thermal]``):
    ``systems`` (names of the ``thermochronometer`` registry family, e.g.
    ``["ahe", "zhe"]``) and ``interval`` (yr between marker temperature
    records, default 1e5). The age fields (``apatite_he__age``, ..., Myr)
    are written with the maps and drawn in ``<name>_ages.png``.
``[time]``
    ``dt``, ``duration``, ``output_interval`` (yr).
``[flow]``, ``[fluvial]``, ``[hillslope]``
    ``FlowAccumulator`` (``flow_director``, ``depression_finder``),
    ``FastscapeEroder`` (``m_sp``, ``n_sp``; ``K_sp`` is the surface rock's
    ``rock__erodibility``), ``LinearDiffuser`` (``linear_diffusivity``
    m^2/yr). Each is built only when its section is present.
``[materials.<name>]``
    Property overrides of the built-in rock types (SI units): material
    properties only, further named properties in ``[materials.<name>.extra]``.
``[output]``
    ``maps`` (node fields on (time, y, x)), ``section`` (section fields on
    (time, depth, x): ``material``, ``temperature``, ``viscosity``,
    ``velocity_x``, ``velocity_y``; default all), ``markers`` (write the markers' ragged
    file), ``marker_stride`` (keep markers whose id is a multiple of it),
    ``png``.

Every value is checked against :data:`SCHEMA` by :func:`parse` (types,
units, ranges, registered names); ``duration`` and ``output_interval`` must be
whole numbers of steps ``dt``; the Landlab components' parameters are checked
before Landlab sees them; a ``dt`` that the plates' velocity alone would
split into more than :data:`~litholab.scenes.schema.MAX_SUBSTEPS` sub-steps is
refused.

Per step of ``dt``: flow routing, fluvial erosion, hillslope diffusion on the
map, then the section (erosion in, the model over ``dt``, uplift and
horizontal advection applied to the topography by the section, surface rock
type and erodibility out). The run writes ``<name>.nc`` (every snapshot
flushed as it is written), ``<name>_markers.nc`` and the PNGs
``<name>_section.png`` (materials, isotherms and the surface at the end),
``<name>_profile.png`` (topography and exhumation along the profile over time)
and, with ``[thermochron]``, ``<name>_ages.png`` (ages along the profile).
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from litholab import SECONDS_PER_YEAR
from litholab.io import MarkerWriter, SnapshotWriter, scene_attrs
from litholab.scenes.schema import (
    FLOW_SCHEMA,
    FLUVIAL_SCHEMA,
    Boolean,
    Integer,
    Key,
    Names,
    Number,
    String,
    check_materials,
    check_scene_sections,
    check_substeps,
    check_table,
    check_value,
    landlab_processes,
    layer_stack,
    output_every,
    section_table,
    time_steps,
)
from litholab.scenes.summary import map_summary
from litholab.thermochron.tracking import age_fields, check_systems

#: Kinematic boundaries of ``[kinematics] kind``.
KINEMATICS = ("basal_discontinuity", "side_inflow")
#: Map fields written by default.
DEFAULT_MAPS = ("topographic__elevation", "rock_type__id", "rock__erodibility", "rock__exhumation_rate",
                "rock__cumulative_exhumation", "rock__uplift_rate", "surface__heat_flux")
#: The keys of the sections of a section scene, with types, defaults, units and ranges
#: (``[flow]``, ``[fluvial]``, ``[hillslope]``: :func:`litholab.scenes.schema.landlab_processes`).
SCHEMA: dict[str, dict[str, Key]] = {
    "model": {"kind": String("section", choices=("section",))},
    "grid": {"rows": Integer(5, ge=3), "spacing": Number(2500.0, "m", gt=0), "width": Number(400.0e3, "m", gt=0),
             "initial_relief": Number(5.0, "m", ge=0), "seed": Integer(0, ge=0)},
    "section": {"depth": Number(120.0e3, "m", gt=0), "air_thickness": Number(20.0e3, "m", gt=0),
                "rows": Integer(56, ge=2), "columns": Integer(None, ge=2), "layers": Key("any"),
                "sediment": String("sediment"), "air": String("sticky_air"), "profile_row": Integer(None, ge=0),
                "surface": String("row", choices=("row", "mean")), "markers_per_cell": Integer(16, ge=4),
                "advection": String("rk4", family="integrator"), "courant": Number(0.5, "cells per step", gt=0, le=1),
                "seed": Integer(0, ge=0)},
    "kinematics": {"kind": String("basal_discontinuity", choices=KINEMATICS),
                   "convergence_rate": Number(0.02, "m/yr", ge=0), "s_point": Number(None, "m")},
    "stokes": {"fssa": Key("any", 0.5), "viscosity_mean": String("geometric", family="marker_mean"),
               "gravity": Number(9.81, "m s-2", ge=0)},
    "thermal": {"scheme": String("implicit", family="thermal_scheme"),
                "surface_temperature": Number(0.0, "degC", ge=-273.15),
                "basal_temperature": Number(1300.0, "degC", ge=-273.15)},
    "thermochron": {"systems": Names([]), "interval": Number(1.0e5, "yr", gt=0)},
    "time": {"dt": Number(50.0e3, "yr", gt=0), "duration": Number(4.0e6, "yr", gt=0),
             "output_interval": Number(None, "yr", gt=0)},
    "output": {"maps": Names(None), "section": Names(None), "markers": Boolean(True),
               "marker_stride": Integer(4, ge=1), "png": Boolean(True)},
}
#: Sections of a section scene and the keys each may hold (None: free-form or checked on its own).
SECTIONS: dict[str, tuple[str, ...] | None] = {
    "description": None, "name": None, **{name: tuple(keys) for name, keys in SCHEMA.items()},
    "flow": tuple(FLOW_SCHEMA), "fluvial": tuple(FLUVIAL_SCHEMA), "hillslope": ("linear_diffusivity",),
    "materials": None,
}


# --------------------------------------------------------------------------- typed scene values
def number(section: str, table: Mapping, key: str, default, units: str = "", *, minimum: float | None = None,
           exclusive: bool = False, integer: bool = False):
    """Read ``[section] key`` as a number (or return ``default`` when absent), checking type and range.

    A wrapper of :func:`litholab.scenes.schema.check_value`.

    Parameters
    ----------
    section : str
        Scene section, for the message.
    table : mapping
        The section's table.
    key : str
        The key.
    default : float or int
        Value when the key is absent.
    units : str, optional
        Units shown in the message.
    minimum : float, optional
        Lower bound (inclusive unless ``exclusive``).
    exclusive : bool, optional
        The bound is exclusive.
    integer : bool, optional
        The value must be an integer.

    Raises
    ------
    TypeError
        If the value is not a number (booleans are not numbers here).
    ValueError
        If it is not finite or out of range.

    Examples
    --------
    >>> number("time", {"dt": 5e4}, "dt", 1.0, "yr", minimum=0, exclusive=True)
    50000.0
    >>> number("time", {"dt": "50 kyr"}, "dt", 1.0, "yr")
    Traceback (most recent call last):
    ...
    TypeError: scene [time] dt must be a number (yr), got '50 kyr' (str)
    >>> number("section", {"rows": 0}, "rows", 40, minimum=2, integer=True)
    Traceback (most recent call last):
    ...
    ValueError: scene [section] rows must be an integer >= 2, got 0
    """
    bounds = {"gt" if exclusive else "ge": minimum}
    spec = Integer(default, **bounds, units=units) if integer else Number(default, units, **bounds)
    return check_value(section, key, table.get(key, default), spec)


def string(section: str, table: Mapping, key: str, default: str | None) -> str | None:
    """Read ``[section] key`` as a string (``default`` when absent).

    Examples
    --------
    >>> string("section", {"air": 3}, "air", "sticky_air")
    Traceback (most recent call last):
    ...
    TypeError: scene [section] air must be a string, got 3 (int)
    """
    value = table.get(key, default)
    return None if value is None else check_value(section, key, value, String())


def boolean(section: str, table: Mapping, key: str, default: bool) -> bool:
    """Read ``[section] key`` as a boolean (``default`` when absent).

    Examples
    --------
    >>> boolean("output", {"png": "false"}, "png", True)
    Traceback (most recent call last):
    ...
    TypeError: scene [output] png must be true or false, got 'false' (str)
    """
    return check_value(section, key, table.get(key, default), Boolean())


def names_list(section: str, table: Mapping, key: str, default) -> list[str] | None:
    """Read ``[section] key`` as a list of strings (``default`` when absent)."""
    value = table.get(key, default)
    return None if value is None else check_value(section, key, value, Names())


# --------------------------------------------------------------------------- the parsed scene
@dataclass
class SectionScene:
    """A validated section scene: every value checked, defaults filled in, nothing built.

    Attributes
    ----------
    grid : dict
        Map grid: ``rows``, ``columns``, ``spacing`` (m), ``initial_relief`` (m), ``seed``.
    section : dict
        Keyword arguments of :class:`~litholab.components.LithosphereSection`
        other than the boundary conditions.
    kinematics : dict
        ``kind``, ``convergence_rate`` (m/yr), ``s_point`` (m).
    time : dict
        ``dt``, ``duration``, ``output_interval`` (yr), ``steps``, ``every``.
    flow, fluvial, hillslope : dict or None
        Keyword arguments of the eroders (None: not built).
    output : dict
        ``maps``, ``section``, ``markers``, ``marker_stride``, ``png``.
    name : str
        Stem of the output files.
    """

    grid: dict
    section: dict
    kinematics: dict
    time: dict
    flow: dict | None
    fluvial: dict | None
    hillslope: dict | None
    output: dict
    name: str = "section"
    raw: dict = field(default_factory=dict)




def _layers(table: Mapping, depth: float) -> list[tuple[str, float | None]]:
    return layer_stack("section", "layers", table.get("layers"),
                       default=[["basement", 20.0e3], ["lower_crust", 35.0e3], ["mantle"]], base=depth,
                       base_key="depth")


def validate(scene: Mapping) -> None:
    """Check every section, key and value of a section scene (:func:`parse` without its result)."""
    parse(scene)



def map_grid(g: Mapping) -> dict:
    """The map's grid from the checked ``[grid]`` table: rows, columns, spacing (m), relief (m), seed.

    Raises a ValueError if ``width`` is not a whole number (>= 2) of ``spacing``.
    """
    spacing, width = g["spacing"], g["width"]
    columns = int(round(width / spacing)) + 1
    if columns < 3 or abs((columns - 1) * spacing - width) > 1e-6 * width:
        raise ValueError(f"scene [grid] width = {width:g} m must be a whole number (>= 2) of [grid] spacing = "
                         f"{spacing:g} m")
    return {"rows": g["rows"], "columns": columns, "spacing": spacing, "initial_relief": g["initial_relief"],
            "seed": g["seed"]}


def checked_profile_row(profile_row: int | None, rows: int) -> int:
    """``[section] profile_row`` (default the middle row), checked against the map's ``rows``."""
    profile_row = rows // 2 if profile_row is None else profile_row
    if profile_row >= rows:
        raise ValueError(f"scene [section] profile_row must be a map node row in [0, {rows - 1}], "
                         f"got {profile_row!r}")
    return profile_row


def time_table(t: Mapping, kinematics: Mapping, width: float, section: Mapping) -> dict:
    """Steps and snapshots from the checked ``[time]`` table (yr); refuses a ``dt`` the plates split too finely.

    ``output_interval`` defaults to an eighth of ``duration``. The plates move
    at ``convergence_rate`` (half of it each for ``basal_discontinuity``);
    ``dt`` must not need more than :data:`~litholab.scenes.schema.MAX_SUBSTEPS`
    Courant-limited sub-steps over the section's cells.
    """
    dt, duration = t["dt"], t["duration"]
    interval = duration / 8 if t["output_interval"] is None else t["output_interval"]
    steps = time_steps("time", "dt", dt, "duration", duration, "yr")
    every = max(1, round(interval / dt))
    if t["output_interval"] is not None:
        every = output_every("time", "dt", dt, "output_interval", interval, "yr")
    plate = kinematics["convergence_rate"] * (0.5 if kinematics["kind"] == "basal_discontinuity" else 1.0)
    dx = width / section["number_of_columns"]
    check_substeps(dt * plate / (section["courant"] * dx),
                   f"[time] dt = {dt:g} yr with plates at {plate:g} m/yr ([kinematics] convergence_rate = "
                   f"{kinematics['convergence_rate']:g} m/yr) over cells of {dx:g} m at [section] courant = "
                   f"{section['courant']:g}")
    return {"dt": dt, "duration": duration, "output_interval": interval, "steps": steps, "every": every}


def map_processes(scene: Mapping, dt: float, spacing: float) -> tuple[dict | None, dict | None, dict | None]:
    """The Landlab processes of the map (:func:`~litholab.scenes.schema.landlab_processes`).

    Refuses a ``dt`` (yr) that LinearDiffuser would split into too many
    internal steps on the map's ``spacing`` (m).
    """
    flow, fluvial, hillslope = landlab_processes(scene, diffusivity_default=0.5)
    if hillslope is not None:
        kd = hillslope["linear_diffusivity"]
        stable = 0.15 * spacing * spacing / kd if kd > 0 else math.inf   # LinearDiffuser's internal stable step
        check_substeps(dt / stable, f"[time] dt = {dt:g} yr with [hillslope] linear_diffusivity = {kd:g} m2/yr on "
                                    f"[grid] spacing = {spacing:g} m (LinearDiffuser's stable step {stable:.4g} yr)")
    return flow, fluvial, hillslope


def parse(scene: Mapping) -> SectionScene:
    """Validate a section scene and fill in its defaults (nothing is built).

    ``scene`` is the loaded TOML mapping; the result is a :class:`SectionScene`.

    Raises
    ------
    ValueError, TypeError
        An unknown section or key (listing the valid ones), a value of the
        wrong type, out of range or not a registered name, a misspelled
        material property, a ``duration`` or ``output_interval`` that is not
        a whole number of steps ``dt``, or a ``dt`` that the plates'
        velocity alone would split into more than
        :data:`~litholab.scenes.schema.MAX_SUBSTEPS` Courant-limited
        sub-steps; the message names the section and the key as the scene
        spells them.
    """
    check_scene_sections(scene, SECTIONS)
    tables = {name: section_table(scene, name) for name in SCHEMA}
    v = {name: check_table(name, tables[name], schema) for name, schema in SCHEMA.items()}

    grid = map_grid(v["grid"])
    spacing, width, columns = grid["spacing"], v["grid"]["width"], grid["columns"]
    s = v["section"]
    profile_row = checked_profile_row(s["profile_row"], grid["rows"])
    section = {
        "depth": s["depth"], "air_thickness": s["air_thickness"], "number_of_rows": s["rows"],
        "number_of_columns": columns - 1 if s["columns"] is None else s["columns"],
        "layers": _layers(tables["section"], s["depth"]), "sediment": s["sediment"], "air": s["air"],
        "profile_row": profile_row, "surface": s["surface"], "markers_per_cell": s["markers_per_cell"],
        "advection": s["advection"], "courant": s["courant"], "seed": s["seed"],
    }
    section["material_overrides"] = check_materials(scene.get("materials"))

    st = v["stokes"]
    fssa = st["fssa"]
    if fssa is False:
        fssa = None
    else:
        fssa = check_value("stokes", "fssa", fssa, Number(gt=0, le=1))
    section.update(flow="stokes", fssa=fssa, viscosity_mean=st["viscosity_mean"], gravity=st["gravity"])
    if "thermal" in scene:
        th = v["thermal"]
        section.update(thermal=True, thermal_scheme=th["scheme"], surface_temperature=th["surface_temperature"],
                       basal_temperature=th["basal_temperature"])
    else:
        section["thermal"] = False
    if "thermochron" in scene:
        tc = v["thermochron"]
        systems = check_systems(tc["systems"], "scene [thermochron] systems")
        if systems and not section["thermal"]:
            raise ValueError(f"scene [thermochron] systems {list(systems)} need a [thermal] section "
                             "(ages come from the markers' temperature)")
        if systems:
            section.update(thermochronometers=systems, age_interval=tc["interval"])

    k = v["kinematics"]
    kinematics = {"kind": k["kind"], "convergence_rate": k["convergence_rate"],
                  "s_point": width / 2 if k["s_point"] is None else k["s_point"]}
    if not 0.0 < kinematics["s_point"] < width:
        raise ValueError(f"scene [kinematics] s_point must lie inside the section (0, {width:g}) m, "
                         f"got {kinematics['s_point']!r}")

    times = time_table(v["time"], kinematics, width, section)
    flow, fluvial, hillslope = map_processes(scene, times["dt"], spacing)

    o = v["output"]
    default_fields = ["material"] + (["temperature"] if section["thermal"] else []) + [
        "viscosity", "velocity_x", "velocity_y"]
    output = {"maps": list(DEFAULT_MAPS) if o["maps"] is None else o["maps"],
              "section": default_fields if o["section"] is None else o["section"],
              "markers": o["markers"], "marker_stride": o["marker_stride"], "png": o["png"]}
    if not section["thermal"] and o["maps"] is None:
        output["maps"] = [m for m in output["maps"] if m != "surface__heat_flux"]
    output["maps"] += [m for m in age_fields(section.get("thermochronometers", ())) if m not in output["maps"]]
    name = scene.get("name", "section") or "section"
    return SectionScene(grid, section, kinematics, times, flow, fluvial, hillslope, output, name, dict(scene))


# --------------------------------------------------------------------------- building
def build_map_grid(spec: Mapping):
    """The Landlab map above the section, with ``topographic__elevation``.

    Parameters
    ----------
    spec : mapping
        :attr:`SectionScene.grid`.

    Returns
    -------
    landlab.RasterModelGrid
        Left and right edges open at 0 m (base level), top and bottom edges
        closed; random relief of ``initial_relief`` (m) on the core nodes.
    """
    from landlab import RasterModelGrid

    grid = RasterModelGrid((spec["rows"], spec["columns"]), xy_spacing=spec["spacing"])
    z = grid.add_zeros("topographic__elevation", at="node", units="m")
    rng = np.random.default_rng(spec["seed"])
    z[grid.core_nodes] = spec["initial_relief"] * rng.random(grid.core_nodes.size)
    grid.set_closed_boundaries_at_grid_edges(right_is_closed=False, top_is_closed=True, left_is_closed=False,
                                             bottom_is_closed=True)
    return grid


def section_grid_of(grid, section: Mapping):
    """The :class:`~litholab.grid.StaggeredGrid` that :class:`LithosphereSection` builds for ``section``.

    The section spans the map's x, from ``depth`` below 0 to ``air_thickness``
    above the highest initial rock surface along the profile.
    """
    from litholab.grid import StaggeredGrid

    z = np.asarray(grid.at_node["topographic__elevation"]).reshape(grid.shape)
    profile = z[section["profile_row"]] if section["surface"] == "row" else z[1:-1].mean(axis=0)
    x = np.asarray(grid.x_of_node).reshape(grid.shape)[0]
    top = float(profile.max()) + section["air_thickness"]
    return StaggeredGrid(section["number_of_columns"], section["number_of_rows"], width=float(x[-1] - x[0]),
                         height=top + section["depth"], x0=float(x[0]), y0=-section["depth"])


def boundary_conditions(sgrid, kinematics: Mapping, surface: float = 0.0):
    """Velocity boundary conditions of ``[kinematics]`` on the section grid.

    The plates are the rock below ``surface`` (m): they cross the sides with
    the plate velocities, the sticky air above does not. What enters leaves
    through the base with a uniform downward velocity (m/s), so the box's
    volume balances.

    Parameters
    ----------
    sgrid : StaggeredGrid
        The section's grid.
    kinematics : mapping
        ``kind``, ``convergence_rate`` (m/yr), ``s_point`` (m).
    surface : float, optional
        Elevation of the initial surface (m).

    Returns
    -------
    litholab.stokes.BoundaryConditions
    """
    from litholab.stokes import BoundaryConditions, Side

    rate = kinematics["convergence_rate"] / SECONDS_PER_YEAR
    rock = sgrid.y_centres < surface
    if kinematics["kind"] == "basal_discontinuity":
        left_v, right_v = 0.5 * rate, -0.5 * rate
        base = np.where(sgrid.x_nodes < kinematics["s_point"], left_v, right_v)
        base[np.isclose(sgrid.x_nodes, kinematics["s_point"])] = 0.0
        bottom_kind = "no_slip"
    else:
        left_v, right_v = rate, 0.0
        base = 0.0
        bottom_kind = "free_slip"
    vx_left = np.where(rock, left_v, 0.0)
    vx_right = np.where(rock, right_v, 0.0)
    inflow = (vx_left.sum() - vx_right.sum()) * sgrid.dy
    vy_base = np.full(sgrid.nx, -inflow / sgrid.width)
    return BoundaryConditions(left=Side("free_slip", normal_velocity=vx_left),
                              right=Side("free_slip", normal_velocity=vx_right),
                              bottom=Side(bottom_kind, normal_velocity=vy_base, tangential_velocity=base),
                              top="free_slip")


@dataclass
class SectionRun:
    """The built processes of a section scene.

    Attributes
    ----------
    scene : SectionScene
    grid : landlab.RasterModelGrid
    section : LithosphereSection
    eroders : list of (str, callable(dt_yr))
        ``flow``, ``fluvial``, ``hillslope`` (those the scene names), in order.
    """

    scene: SectionScene
    grid: object
    section: object
    eroders: list

    def step(self, dt: float) -> dict[str, float]:
        """One coupled step of ``dt`` years; return wall seconds ``{"eroders": ..., **section.last_timings}``."""
        t0 = time.perf_counter()
        for _, fn in self.eroders:
            fn(dt)
        t1 = time.perf_counter()
        self.section.run_one_step(dt)
        return {"eroders": t1 - t0, **self.section.last_timings}


def build(scene: Mapping | SectionScene) -> SectionRun:
    """Validate a section scene and build the map grid, the section and the eroders it names.

    Parameters
    ----------
    scene : mapping or SectionScene
        The loaded TOML scene (or one already parsed).

    Returns
    -------
    SectionRun
    """
    from landlab.components import FastscapeEroder, FlowAccumulator, LinearDiffuser

    from litholab.components.lithosphere_section import LithosphereSection

    spec = scene if isinstance(scene, SectionScene) else parse(scene)
    grid = build_map_grid(spec.grid)
    sgrid = section_grid_of(grid, spec.section)
    bc = boundary_conditions(sgrid, spec.kinematics)
    section = LithosphereSection(grid, boundary_conditions=bc, inflow=[], **spec.section)
    built = section.section_grid
    if (built.nx, built.ny) != (sgrid.nx, sgrid.ny) or not np.isclose(built.y0, sgrid.y0) or not np.isclose(
            built.height, sgrid.height):
        raise RuntimeError(f"the section grid {built!r} differs from the one its boundary conditions were made "
                           f"for, {sgrid!r}")
    eroders = []
    if spec.flow is not None:
        flow = FlowAccumulator(grid, **spec.flow)
        eroders.append(("flow", lambda dt: flow.run_one_step()))
    if spec.fluvial is not None:
        fluvial = FastscapeEroder(grid, K_sp="rock__erodibility", **spec.fluvial)
        eroders.append(("fluvial", fluvial.run_one_step))
    if spec.hillslope is not None:
        hillslope = LinearDiffuser(grid, **spec.hillslope)
        eroders.append(("hillslope", hillslope.run_one_step))
    return SectionRun(spec, grid, section, eroders)


# --------------------------------------------------------------------------- running
def run(scene: dict, out_dir: Path, *, progress: bool) -> list[Path]:
    """Run a ``section`` scene; return the paths of the files written.

    Parameters
    ----------
    scene : dict
        A loaded section scene (its sections are listed in the module docstring).
    out_dir : pathlib.Path
        Where the files go (created if missing).
    progress : bool
        Show progress named after the scene (:func:`litholab.scenes.progress_bar`).

    Returns
    -------
    list of pathlib.Path
        ``<name>.nc``, ``<name>_markers.nc`` (with ``[output] markers``),
        ``<name>_section.png``, ``<name>_profile.png`` and, with
        ``[thermochron]``, ``<name>_ages.png`` (with ``[output] png``).
    """
    from litholab.io.output import RunOutput
    from litholab.io.restart import Checkpointer, start_or_resume
    from litholab.io.section import marker_variables, section_marker_snapshot, section_snapshot
    from litholab.scenes import progress_bar

    out_dir = Path(out_dir)
    spec = parse(scene)
    built = build(spec)
    out, times = spec.output, spec.time
    stem = spec.name
    attrs = {**scene_attrs(spec.raw), **built.section.materials.to_attrs(),
             "section_kinematics": f"{spec.kinematics['kind']} at {spec.kinematics['convergence_rate']:g} m/yr"}

    with RunOutput(out_dir, stem) as files:
        checkpoints = Checkpointer(files, scene)
        restored = checkpoints.load()
        if restored is not None:
            built = restored.state
        grid, section = built.grid, built.section
        nc_path = files.file(f"{stem}.nc")
        markers_path = files.file(f"{stem}_markers.nc") if out["markers"] else None
        with SnapshotWriter(nc_path, attrs, title=f"litholab section scene {stem!r}") as writer, \
                MarkerWriter.optional(markers_path, marker_variables(section.markers), attrs,
                                      title=f"litholab section scene {stem!r}: markers") as markers_writer:

            def save(n: int):
                t_yr = n * times["dt"]
                m_sp = None if spec.fluvial is None else spec.fluvial.get("m_sp", 0.5)
                writer.append(t_yr, section_snapshot(section, grid, out["maps"], fields=out["section"], m_sp=m_sp))
                if markers_writer is not None:
                    markers_writer.append(t_yr, section_marker_snapshot(section.markers, stride=out["marker_stride"]))
                checkpoints.save(n, built, time=t_yr, grid=writer, markers=markers_writer)

            start = start_or_resume(restored, save, grid=writer, markers=markers_writer)
            with progress_bar(times["steps"], desc=stem, enabled=progress, initial=start) as bar:
                for n in range(start + 1, times["steps"] + 1):
                    built.step(times["dt"])
                    bar.update()
                    if n % times["every"] == 0 or n == times["steps"]:
                        save(n)
                        bar.set_postfix(relief=f"{float(np.ptp(section.surface_elevation)):.0f} m")
        if out["png"]:
            import xarray as xr

            from .section_plots import plot_ages, plot_profile, plot_section

            with xr.open_dataset(nc_path) as ds:
                plot_section(ds, files.file(f"{stem}_section.png"))
                row = spec.section["profile_row"] if spec.section["surface"] == "row" else None
                exhumation = "rock__cumulative_exhumation" if "rock__cumulative_exhumation" in ds else None
                plot_profile(ds, files.file(f"{stem}_profile.png"), row=row, exhumation=exhumation)
                ages = [m for m, spec in age_fields(section.thermochronometers).items() if spec[1] == "Myr"]
                if ages:
                    plot_ages(ds, files.file(f"{stem}_ages.png"), ages, row=row)
        return files.commit()


__all__ = ["DEFAULT_MAPS", "KINEMATICS", "SCHEMA", "SECTIONS", "SectionRun", "SectionScene", "boundary_conditions",
           "build", "build_map_grid", "checked_profile_row", "map_grid", "map_processes", "parse", "run",
           "section_grid_of", "time_table", "validate"]


summary = map_summary  # the per-run summary of a sweep (litholab.scenes.summary.map_summary)
