"""Runner of the ``fold_thrust_belt`` scene kind: a thin weak layer carried by markers and by upwind.

The lecture's example of why numerical diffusion of rock type is
unacceptable. A layered sedimentary cover over a thin weak evaporite
detachment and a stiff basement, under sticky air
(:class:`~litholab.components.LithosphereSection`, Stokes flow with
frictional-plastic layers and Picard iterations, no heat), is shortened from
one side and eroded by Landlab's FlowAccumulator + FastscapeEroder +
LinearDiffuser on a raster map of a few rows, as in the ``section`` scene.
The same set-up runs once per method of ``[transport] methods``: ``markers``
(the rock type rides on the markers) and ``upwind`` (the Eulerian foil: cell
fractions advected by donor-cell upwind,
:class:`litholab.model.UpwindComposition`). The methods step in lockstep, so
every snapshot holds both.

Sections and keys (SI units; time in years):

``[grid]``
    The map: ``rows`` (>= 3), ``spacing`` (m), ``width`` (m),
    ``initial_relief`` (m of random relief, default 0 so that the layers lie
    on whole cells), ``seed``; left and right edges open at base level 0 m.
``[section]``
    As in the ``section`` scene: ``depth`` (m below 0), ``air_thickness``
    (m), ``rows``, ``columns``, ``layers`` (``[material, bottom depth m]`` top
    to bottom, the last ``[material]``), ``sediment``, ``air``,
    ``profile_row``, ``surface``, ``markers_per_cell``, ``advection``,
    ``courant``, ``seed``.
``[transport]``
    ``methods`` (names among ``markers``, ``upwind``; default both) and
    ``layer`` (the material whose area and smearing are tracked, default
    ``evaporite``; it must be one of the ``layers``).
``[kinematics]``
    ``kind``: ``cover_push`` (default; :func:`cover_push_conditions`): the
    rock above ``push_depth`` (m below the initial surface; default the
    top of the tracked layer, so that the layer is the detachment)
    enters through the left side at ``convergence_rate`` (m/yr), the
    basement below it and the right side are fixed, the base is free slip,
    and sticky air leaves through the top as much as rock enters; or the
    ``section`` scene's ``side_inflow`` and ``basal_discontinuity`` (with
    ``s_point``, m), whose inflow leaves through the base
    (:func:`litholab.scenes.section.boundary_conditions`).
``[stokes]``
    ``fssa``, ``viscosity_mean``, ``gravity`` (m/s^2), ``nonlinear_tolerance``
    (relative velocity change of the Picard iterations, or ``false`` for one
    solve per step), ``max_picard`` (Stokes solves per step) and
    ``picard_acceleration`` (``"none"`` or ``"anderson"``).
``[time]``
    ``dt``, ``duration``, ``output_interval`` (yr; whole numbers of ``dt``).
``[flow]``, ``[fluvial]``, ``[hillslope]``
    The Landlab eroders, as in the ``section`` scene.
``[materials.<name>]``
    Property overrides of the built-in rock types, or complete new ones
    (density, thermal_conductivity, heat_capacity, ...), with their
    ``rheology`` (e.g. a composite law capped by Drucker-Prager yield with
    strain softening).
``[output]``
    ``png`` (write the figures).

**The layer's metrics** (per method, at every snapshot; cell fractions from
the markers' counts per cell for ``markers``, the advected fractions for
``upwind``; :func:`litholab.model.composition.layer_metrics`): the layer's
area (m^2 per unit width), its error against the reference area -- the
initial area plus the layer's area that entered through the pushing side
(the inflow velocity times the layer's fraction in the boundary column,
summed over the steps) -- and the smeared fraction, the part of the layer
in cells where it is no longer the majority (spread beyond its initial
thickness; 0 at the start, the layer lying on whole cells).

The run writes ``<name>.nc`` (a ``transport`` dimension, one snapshot per
``output_interval`` flushed as written: the materials and the layer's
fraction of each method on the section, the rock surface, the metrics, the
wall time so far) and, with ``[output] png``, ``<name>_materials.png`` (the
materials of every method after shortening, same colours and extent),
``<name>_layer.png`` (the tracked layer's fraction per cell, per method) and
``<name>_metrics.png`` (area error and smeared fraction over time).
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from litholab import SECONDS_PER_YEAR
from litholab.io import SnapshotWriter, scene_attrs
from litholab.scenes import section as section_kind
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
    check_table,
    check_value,
    layer_stack,
    section_table,
)

#: Carriers of rock type, as ``[transport] methods`` names them.
METHODS = ("markers", "upwind")
#: Kinematic boundaries of ``[kinematics] kind``: the cover pushed over a fixed basement, or the section scene's.
KINEMATICS = ("cover_push", *section_kind.KINEMATICS)
#: Default layers: a two-layer cover over the evaporite and the basement (bottom depths in m).
DEFAULT_LAYERS = [["carbonate", 2.0e3], ["sandstone", 4.0e3], ["evaporite", 5.0e3], ["basement"]]
#: The keys of the sections of a fold-and-thrust-belt scene, with types, defaults, units and ranges.
SCHEMA: dict[str, dict[str, Key]] = {
    "model": {"kind": String("fold_thrust_belt", choices=("fold_thrust_belt",))},
    "grid": {"rows": Integer(3, ge=3), "spacing": Number(1000.0, "m", gt=0), "width": Number(120.0e3, "m", gt=0),
             "initial_relief": Number(0.0, "m", ge=0), "seed": Integer(0, ge=0)},
    "section": {"depth": Number(10.0e3, "m", gt=0), "air_thickness": Number(5.0e3, "m", gt=0),
                "rows": Integer(30, ge=2), "columns": Integer(None, ge=2), "layers": Key("any"),
                "sediment": String("sediment"), "air": String("sticky_air"), "profile_row": Integer(None, ge=0),
                "surface": String("row", choices=("row", "mean")), "markers_per_cell": Integer(16, ge=4),
                "advection": String("rk2", family="integrator"), "courant": Number(0.5, "cells per step", gt=0, le=1),
                "seed": Integer(0, ge=0)},
    "transport": {"methods": Names(list(METHODS)), "layer": String("evaporite")},
    "kinematics": {"kind": String("cover_push", choices=KINEMATICS), "convergence_rate": Number(0.01, "m/yr", ge=0),
                   "push_depth": Number(None, "m", gt=0), "s_point": Number(None, "m")},
    "stokes": {"fssa": Key("any", 0.5), "viscosity_mean": String("geometric", family="marker_mean"),
               "gravity": Number(9.81, "m s-2", ge=0), "nonlinear_tolerance": Key("any", 1.0e-2),
               "max_picard": Integer(8, ge=1),
               "picard_acceleration": String("none", family="picard_acceleration")},
    "time": {"dt": Number(25.0e3, "yr", gt=0), "duration": Number(3.0e6, "yr", gt=0),
             "output_interval": Number(None, "yr", gt=0)},
    "output": {"png": Boolean(True)},
}
#: Sections of the scene and the keys each may hold (None: free-form or checked on its own).
SECTIONS: dict[str, tuple[str, ...] | None] = {
    "description": None, "name": None, **{name: tuple(keys) for name, keys in SCHEMA.items()},
    "flow": tuple(FLOW_SCHEMA), "fluvial": tuple(FLUVIAL_SCHEMA), "hillslope": ("linear_diffusivity",),
    "materials": None,
}


@dataclass
class FoldThrustBeltScene:
    """A validated fold-and-thrust-belt scene: every value checked, defaults filled in, nothing built.

    Attributes
    ----------
    grid : dict
        Map grid (as :attr:`litholab.scenes.section.SectionScene.grid`).
    section : dict
        Keyword arguments of :class:`~litholab.components.LithosphereSection`
        other than the boundary conditions and ``material_transport``.
    methods : tuple of str
        The carriers of rock type to run (:data:`METHODS`).
    layer : str
        The material whose metrics are tracked.
    kinematics : dict
        ``kind``, ``convergence_rate`` (m/yr), ``s_point`` (m).
    time : dict
        ``dt``, ``duration``, ``output_interval`` (yr), ``steps``, ``every``.
    flow, fluvial, hillslope : dict or None
        Keyword arguments of the eroders (None: not built).
    output : dict
        ``png``.
    name : str
        Stem of the output files.
    """

    grid: dict
    section: dict
    methods: tuple
    layer: str
    kinematics: dict
    time: dict
    flow: dict | None
    fluvial: dict | None
    hillslope: dict | None
    output: dict
    name: str = "fold_thrust_belt"
    raw: dict = field(default_factory=dict)


def validate(scene: Mapping) -> None:
    """Check every section, key and value of the scene (:func:`parse` without its result)."""
    parse(scene)


def parse(scene: Mapping) -> FoldThrustBeltScene:
    """Validate a fold-and-thrust-belt scene and fill in its defaults (nothing is built).

    Raises
    ------
    ValueError, TypeError
        An unknown section or key (listing the valid ones), a value of the
        wrong type, out of range or not a registered name, a method that is
        not one of :data:`METHODS`, a tracked ``layer`` that is not one of
        the ``layers``, a misspelled material property, a ``duration`` or
        ``output_interval`` that is not a whole number of steps ``dt``, or a
        ``dt`` that the plates' velocity or the hillslope diffusion alone
        would split into too many sub-steps; the message names the section
        and the key as the scene spells them.
    """
    check_scene_sections(scene, SECTIONS)
    tables = {name: section_table(scene, name) for name in SCHEMA}
    v = {name: check_table(name, tables[name], schema) for name, schema in SCHEMA.items()}

    grid = section_kind.map_grid(v["grid"])
    spacing, width, columns = grid["spacing"], v["grid"]["width"], grid["columns"]
    s = v["section"]
    profile_row = section_kind.checked_profile_row(s["profile_row"], grid["rows"])
    layers = layer_stack("section", "layers", tables["section"].get("layers"), default=DEFAULT_LAYERS,
                         base=s["depth"], base_key="depth")
    section = {
        "depth": s["depth"], "air_thickness": s["air_thickness"], "number_of_rows": s["rows"],
        "number_of_columns": columns - 1 if s["columns"] is None else s["columns"], "layers": layers,
        "sediment": s["sediment"], "air": s["air"], "profile_row": profile_row, "surface": s["surface"],
        "markers_per_cell": s["markers_per_cell"], "advection": s["advection"], "courant": s["courant"],
        "seed": s["seed"], "thermal": False, "material_overrides": check_materials(scene.get("materials")),
    }

    tr = v["transport"]
    methods = tuple(check_value("transport", "methods", m, String(choices=METHODS)) for m in tr["methods"])
    if not methods or len(set(methods)) != len(methods):
        raise ValueError(f"scene [transport] methods must name each of {list(METHODS)} at most once and at least "
                         f"one, got {list(tr['methods'])!r}")
    layer = tr["layer"]
    if layer not in [name for name, _ in layers]:
        raise ValueError(f"scene [transport] layer must be one of the [section] layers "
                         f"{[name for name, _ in layers]}, got {layer!r}")

    st = v["stokes"]
    fssa = None if st["fssa"] is False else check_value("stokes", "fssa", st["fssa"], Number(gt=0, le=1))
    tol = st["nonlinear_tolerance"]
    tol = None if tol is False else check_value("stokes", "nonlinear_tolerance", tol, Number(gt=0, lt=1))
    section.update(flow="stokes", fssa=fssa, viscosity_mean=st["viscosity_mean"], gravity=st["gravity"],
                   nonlinear_tolerance=tol, max_picard=st["max_picard"],
                   picard_acceleration=st["picard_acceleration"])

    k = v["kinematics"]
    names = [name for name, _ in layers]
    push_depth = k["push_depth"]
    if push_depth is None and k["kind"] == "cover_push":
        above = names.index(layer) - 1
        if above < 0:
            raise ValueError(f"scene [kinematics] push_depth must be given when the tracked layer {layer!r} is the "
                             "top layer (by default the rock above the layer is pushed)")
        push_depth = layers[above][1]
    kinematics = {"kind": k["kind"], "convergence_rate": k["convergence_rate"],
                  "s_point": width / 2 if k["s_point"] is None else k["s_point"],
                  "push_depth": s["depth"] if push_depth is None else push_depth}
    if not kinematics["push_depth"] <= s["depth"]:
        raise ValueError(f"scene [kinematics] push_depth must lie above the base ([section] depth = "
                         f"{s['depth']:g} m), got {kinematics['push_depth']!r}")
    if not 0.0 < kinematics["s_point"] < width:
        raise ValueError(f"scene [kinematics] s_point must lie inside the section (0, {width:g}) m, "
                         f"got {kinematics['s_point']!r}")

    times = section_kind.time_table(v["time"], kinematics, width, section)
    flow, fluvial, hillslope = section_kind.map_processes(scene, times["dt"], spacing)
    name = scene.get("name", "fold_thrust_belt") or "fold_thrust_belt"
    return FoldThrustBeltScene(grid, section, methods, layer, kinematics, times, flow, fluvial, hillslope,
                               {"png": v["output"]["png"]}, name, dict(scene))


# --------------------------------------------------------------------------- building
def cover_push_conditions(sgrid, kinematics: Mapping, surface: float = 0.0):
    """Velocity boundary conditions of ``[kinematics] kind = "cover_push"`` on the section grid.

    The rock between ``surface - push_depth`` and ``surface`` (m) enters
    through the left side at ``convergence_rate`` (m/yr) -- the cell rows
    whose centres lie in that range --; the left side below it, the right
    side and the base are fixed walls with free slip; sticky air leaves
    through the top with a uniform upward velocity (m/s) that balances the
    inflow.

    Parameters
    ----------
    sgrid : StaggeredGrid
        The section's grid.
    kinematics : mapping
        ``convergence_rate`` (m/yr) and ``push_depth`` (m).
    surface : float, optional
        Elevation of the initial surface (m).

    Returns
    -------
    litholab.stokes.BoundaryConditions

    Examples
    --------
    >>> from litholab.grid import StaggeredGrid
    >>> from litholab.stokes.boundary import resolve
    >>> g = StaggeredGrid(4, 4, 40.0e3, 8.0e3, y0=-6.0e3)
    >>> bc = cover_push_conditions(g, {"convergence_rate": 0.01, "push_depth": 2.0e3})
    >>> v = resolve(bc, g)       # the box balances
    >>> (v.vx_left * SECONDS_PER_YEAR).round(6).tolist()
    [0.0, 0.0, 0.01, 0.0]
    """
    from litholab.stokes import BoundaryConditions, Side

    rate = kinematics["convergence_rate"] / SECONDS_PER_YEAR
    y = sgrid.y_centres
    vx_left = np.where((y < surface) & (y > surface - kinematics["push_depth"]), rate, 0.0)
    vy_top = np.full(sgrid.nx, vx_left.sum() * sgrid.dy / sgrid.width)
    return BoundaryConditions(left=Side("free_slip", normal_velocity=vx_left), right="free_slip",
                              bottom="free_slip", top=Side("free_slip", normal_velocity=vy_top))


# --------------------------------------------------------------------------- one method's run
class MethodRun:
    """One carrier of rock type: its map, section, eroders, layer bookkeeping and wall time.

    Parameters
    ----------
    spec : FoldThrustBeltScene
    method : str
        ``"markers"`` or ``"upwind"``.

    Attributes
    ----------
    method : str
    grid : landlab.RasterModelGrid
    section : LithosphereSection
    layer_id : int
        Material id of the tracked layer.
    initial_area : float
        The layer's area at the start (m^2 per unit width).
    inflow_area : float
        The layer's area that entered through the sides so far (m^2 per unit width).
    build_s : float
        Wall seconds spent building it (the first method built also pays for importing Landlab).
    wall_s : float
        Wall seconds spent stepping it.
    stokes_solves : int
        Stokes solves so far (Picard iterations included).
    """

    def __init__(self, spec: FoldThrustBeltScene, method: str):
        t0 = time.perf_counter()
        if spec.kinematics["kind"] == "cover_push":
            self.grid, self.section, self.eroders = _build_pushed(spec, method)
        else:
            built = section_kind.build(section_kind.SectionScene(
                spec.grid, {**spec.section, "material_transport": method}, spec.kinematics, spec.time, spec.flow,
                spec.fluvial, spec.hillslope, {}, spec.name))
            self.grid, self.section, self.eroders = built.grid, built.section, built.eroders
        self.method = method
        self.layer = spec.layer
        self.layer_id = self.section.materials.id(spec.layer)
        bc = self.section.model.stokes.bc
        # inflow velocity through the left and right sides at each cell row (m/s, positive inward)
        self._left = np.broadcast_to(np.asarray(bc.left.normal_velocity, dtype=float), (self.sgrid.ny,))
        self._right = np.broadcast_to(np.asarray(bc.right.normal_velocity, dtype=float), (self.sgrid.ny,))
        self._inflow_rows = (self._left > 0.0, self._right < 0.0)
        self._surface0 = (float(self.section.surface_elevation[0]), float(self.section.surface_elevation[-1]))
        names = [name for name, _ in spec.section["layers"]]
        self._layer_ids = np.array([self.section.materials.id(n) for n in names], dtype=np.int32)
        self._layer_bottoms = np.array([b for _, b in spec.section["layers"][:-1]], dtype=float)
        self._air = self.section.materials.id(spec.section["air"])
        self.initial_area = float(self.fraction().sum()) * self.sgrid.dx * self.sgrid.dy
        if not self.initial_area > 0:
            raise ValueError(f"scene [transport] layer {spec.layer!r} has no area on the section grid: make it at "
                             "least one cell row thick")
        self.inflow_area = 0.0
        self.stokes_solves = 0
        self.build_s = time.perf_counter() - t0
        self.wall_s = 0.0

    @property
    def sgrid(self):
        """The section's staggered grid."""
        return self.section.section_grid

    def fraction(self) -> np.ndarray:
        """The layer's fraction in each cell, shape ``(ny, nx)`` (dimensionless)."""
        return self.section.material_fraction(self.layer)

    def step(self, dt: float) -> None:
        """One coupled step of ``dt`` years; the layer's inflow over it is counted from the boundary columns."""
        t0 = time.perf_counter()
        f = self.fraction()
        dt_s = dt * SECONDS_PER_YEAR
        self.inflow_area += float(np.sum(np.maximum(self._left, 0.0) * f[:, 0])
                                  + np.sum(np.maximum(-self._right, 0.0) * f[:, -1])) * self.sgrid.dy * dt_s
        for _, fn in self.eroders:
            fn(dt)
        self.section.run_one_step(dt)
        if self.method == "markers":
            self._inflow_stratigraphy()
        self.stokes_solves += sum(int(r.info.get("picard_iterations", 1)) for r in self.section.last_reports)
        self.wall_s += time.perf_counter() - t0

    def _inflow_stratigraphy(self) -> None:
        """Rock markers in the boundary cell column of an inflow row get the initial stratigraphy.

        The rock that enters is the initial layering (the boundary condition
        on rock type); without this, the markers that population control
        injects into the cells the inflow empties copy their nearest marker,
        which near a layer boundary carries the layer below upward along the
        wall. The upwind foil's counterpart is its zero-gradient inflow.
        """
        g, sw = self.sgrid, self.section.markers
        row = np.clip(((sw.y - g.y0) / g.dy).astype(np.int64), 0, g.ny - 1)
        for (rows, surface, column) in ((self._inflow_rows[0], self._surface0[0], sw.x < g.x0 + g.dx),
                                        (self._inflow_rows[1], self._surface0[1], sw.x > g.x1 - g.dx)):
            if not rows.any():
                continue
            sel = np.flatnonzero(column & rows[row] & (sw.material != self._air))
            layer = np.searchsorted(self._layer_bottoms, surface - sw.y[sel], side="right")
            sw.material[sel] = self._layer_ids[layer]

    def metrics(self) -> dict[str, float]:
        """``area``, ``reference_area`` (initial + inflow), ``area_error``, ``smeared_fraction`` of the layer now."""
        from litholab.model.composition import layer_metrics

        reference = self.initial_area + self.inflow_area
        m = layer_metrics(self.sgrid, self.fraction(), reference)
        return {"area": m["area"], "reference_area": reference, "area_error": m["area_error"],
                "smeared_fraction": m["smeared_fraction"]}


def _build_pushed(spec: FoldThrustBeltScene, method: str):
    """Map grid, section and eroders of a ``cover_push`` scene for one method."""
    from landlab.components import FastscapeEroder, FlowAccumulator, LinearDiffuser

    from litholab.components.lithosphere_section import LithosphereSection

    grid = section_kind.build_map_grid(spec.grid)
    sgrid = section_kind.section_grid_of(grid, spec.section)
    bc = cover_push_conditions(sgrid, spec.kinematics)
    section = LithosphereSection(grid, boundary_conditions=bc, inflow=[], material_transport=method, **spec.section)
    built = section.section_grid
    if (built.nx, built.ny) != (sgrid.nx, sgrid.ny) or not np.isclose(built.height, sgrid.height):
        raise RuntimeError(f"the section grid {built!r} differs from the one its boundary conditions were made "
                           f"for, {sgrid!r}")
    eroders = []
    if spec.flow is not None:
        flow = FlowAccumulator(grid, **spec.flow)
        eroders.append(("flow", lambda dt: flow.run_one_step()))
    if spec.fluvial is not None:
        eroders.append(("fluvial", FastscapeEroder(grid, K_sp="rock__erodibility", **spec.fluvial).run_one_step))
    if spec.hillslope is not None:
        eroders.append(("hillslope", LinearDiffuser(grid, **spec.hillslope).run_one_step))
    return grid, section, eroders


def build(scene: Mapping | FoldThrustBeltScene) -> list[MethodRun]:
    """Validate the scene and build one :class:`MethodRun` per ``[transport] methods`` entry."""
    spec = scene if isinstance(scene, FoldThrustBeltScene) else parse(scene)
    return [MethodRun(spec, method) for method in spec.methods]


# --------------------------------------------------------------------------- running
def run(scene: dict, out_dir: Path, *, progress: bool) -> list[Path]:
    """Run a ``fold_thrust_belt`` scene; return the paths of the files written.

    Parameters
    ----------
    scene : dict
        A loaded scene (its sections are listed in the module docstring).
    out_dir : pathlib.Path
        Where the files go (created if missing).
    progress : bool
        Show progress named after the scene.

    Returns
    -------
    list of pathlib.Path
        ``<name>.nc`` and, with ``[output] png``, ``<name>_materials.png``,
        ``<name>_layer.png`` and ``<name>_metrics.png``.
    """
    from litholab.io.fold_thrust_belt import transport_snapshot
    from litholab.io.output import RunOutput
    from litholab.scenes import progress_bar

    spec = parse(scene)
    runs = build(spec)
    times = spec.time
    stem = spec.name
    first = runs[0].section
    attrs = {**scene_attrs(spec.raw), **first.materials.to_attrs(),
             "section_kinematics": f"{spec.kinematics['kind']} at {spec.kinematics['convergence_rate']:g} m/yr",
             "transport_methods": " ".join(spec.methods), "tracked_layer": spec.layer}
    with RunOutput(Path(out_dir), stem) as files:
        nc_path = files.file(f"{stem}.nc")
        with SnapshotWriter(nc_path, attrs, title=f"litholab fold-and-thrust-belt scene {stem!r}") as writer:

            def save(n: int) -> None:
                writer.append(n * times["dt"], transport_snapshot(
                    {r.method: r.section for r in runs}, {r.method: r.metrics() for r in runs},
                    layer=spec.layer, wall_s={r.method: r.wall_s for r in runs},
                    stokes_solves={r.method: r.stokes_solves for r in runs}))

            save(0)
            with progress_bar(times["steps"], desc=stem, enabled=progress) as bar:
                for n in range(1, times["steps"] + 1):
                    for r in runs:
                        r.step(times["dt"])
                    bar.update()
                    if n % times["every"] == 0 or n == times["steps"]:
                        save(n)
        if spec.output["png"]:
            import xarray as xr

            from .fold_thrust_belt_plots import plot_layer, plot_materials, plot_metrics

            with xr.open_dataset(nc_path) as ds:
                plot_materials(ds, files.file(f"{stem}_materials.png"))
                plot_layer(ds, files.file(f"{stem}_layer.png"), layer=spec.layer)
                plot_metrics(ds, files.file(f"{stem}_metrics.png"), layer=spec.layer)
        return files.commit()


__all__ = ["DEFAULT_LAYERS", "KINEMATICS", "METHODS", "SCHEMA", "SECTIONS", "FoldThrustBeltScene", "MethodRun", "build",
           "cover_push_conditions", "parse", "run", "validate"]
