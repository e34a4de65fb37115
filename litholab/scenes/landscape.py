"""The ``landscape`` scene kind: Landlab eroders over lithosphere columns.

The scene (see ``litholab/scenes/landscape.toml``) names the processes it uses;
only those are built:

* ``[grid]`` a raster (rows x columns, spacing, random initial relief); the
  bottom edge is the open outlet, the other edges are closed;
* ``[uplift]`` ``block`` (uniform) or ``tilted`` (rate growing linearly with x);
* ``[flow]`` ``FlowAccumulator``; ``[fluvial]`` ``FastscapeEroder`` reading its
  erodibility from the surface rock type (``K_sp="rock__erodibility"``);
  ``[hillslope]`` ``LinearDiffuser``;
* ``[lithosphere]`` the :class:`~litholab.components.LithosphereColumns`
  under every core node, with ``[materials.<name>]`` overrides;
* ``[thermochron]`` surface ages from the columns: ``systems`` (names of the
  ``thermochronometer`` registry family, e.g. ``["ahe", "zhe"]``),
  ``interval`` (yr between temperature records, default 1e5) and ``spinup``
  (yr of assumed steady exhumation through the initial geotherm before the
  run, default 0) and ``grains`` (``{ahe = {radius_um, u_ppm, th_ppm,
  sm_ppm}, ...}``: a (U-Th)/He grain's radius and chemistry, which add its
  predicted raw age, Ft times the age, ``apatite_he__raw_age``); the age fields
  (``apatite_he__age``, ..., Myr) go to the NetCDF file with the other maps
  and to ``<name>_ages.png``;
* ``[output]`` which node fields go to the NetCDF file on (time, y, x), whether
  the column temperature goes there on (time, y, x, depth), and PNG maps.

Every value is checked against :data:`SCHEMA` by :func:`validate` (booleans
are ``true``/``false``, numbers are numbers, counts are integers); material
overrides hold material properties only (further named properties in
``[materials.<name>.extra]``); ``duration`` and ``output_interval`` must be
whole numbers of steps ``dt``; the Landlab components' parameters are checked
before Landlab sees them (``flow_director`` a FlowAccumulator director,
route-to-one with ``[fluvial]``; finite ``m_sp >= 0``, ``n_sp > 0``;
``linear_diffusivity >= 0``); a step that LinearDiffuser or the columns would
split into more than :data:`~litholab.scenes.schema.MAX_SUBSTEPS` sub-steps is
refused.

Per step: flow routing, fluvial erosion, hillslope diffusion, then the
columns (which apply the rock uplift and account exhumation). The snapshots
are built by :mod:`litholab.io.landscape` and written by
:class:`~litholab.io.SnapshotWriter`.
"""

from __future__ import annotations

import numbers
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from litholab import SECONDS_PER_YEAR
from litholab.components import LithosphereColumns
from litholab.components.fields import GridFields
from litholab.io import SnapshotWriter, scene_attrs
from litholab.io.figures import pyplot, save_png
from litholab.io.landscape import landscape_snapshot
from litholab.persist import capture, restore
from litholab.registry import choose, register
from litholab.scenes import schema as checks
from litholab.scenes.eroders import map_eroders
from litholab.scenes.kinds import run_name
from litholab.scenes.schema import Boolean, Integer, Key, Names, Number, String
from litholab.scenes.summary import map_summary
from litholab.thermochron.tracking import check_systems

_SECTIONS = ("description", "name", "model", "grid", "time", "uplift", "flow", "fluvial", "hillslope",
             "lithosphere", "materials", "thermochron", "output")
#: The keys of the sections of a landscape scene checked here, with types, defaults, units and ranges
#: (``[flow]``, ``[fluvial]``, ``[hillslope]``: :func:`litholab.scenes.schema.landlab_processes`).
SCHEMA: dict[str, dict[str, Key]] = {
    "model": {"kind": String("landscape", choices=("landscape",))},
    "grid": {"shape": Key("any", [30, 40]), "spacing": Number(500.0, "m", gt=0),
             "initial_relief": Number(1.0, "m", ge=0), "seed": Integer(0, ge=0)},
    "time": {"dt": Number(1000.0, "yr", gt=0), "duration": Number(None, "yr", gt=0),
             "output_interval": Number(None, "yr", gt=0)},
    "uplift": {"kind": String("block", family="landscape_uplift"), "rate": Number(1e-3, "m/yr", ge=0),
               "rate_min": Number(0.0, "m/yr", ge=0)},
    "lithosphere": {
        "layers": Key("any"), "sediment": String(None), "column_depth": Number(30.0e3, "m", gt=0),
        "number_of_levels": Integer(61, ge=3), "surface_temperature": Number(0.0, "degC", gt=-273.15),
        "basal_temperature": Number(None, "degC", gt=-273.15), "basal_heat_flux": Number(None, "W/m^2"),
        "heat_production": Boolean(False), "thermal_scheme": String("crank-nicolson", family="thermal_scheme"),
        "advection": String("centred", family="column_heat_advection"),
        "rock_transport": String("interface", family="transport"), "markers_per_cell": Integer(40, ge=1),
        "temperature_depth": Number(1000.0, "m", ge=0), "thermal_timestep": Number(None, "yr", gt=0)},
    "thermochron": {"systems": Names([]), "interval": Number(1.0e5, "yr", gt=0),
                    "spinup": Number(0.0, "yr", ge=0), "grains": Key("any", None)},
    "output": {"maps": Names(None), "column_temperature": Boolean(True), "png": Boolean(True)},
}
_LITHOSPHERE_KEYS = tuple(SCHEMA["lithosphere"])
_PNG_FIELDS = {
    "topographic__elevation": ("topography", "terrain", "elevation (m)"),
    "rock_type__id": ("rock_type", None, "surface rock type"),
    "rock__cumulative_exhumation": ("exhumation", "magma", "cumulative exhumation (m)"),
}


def _grid_spec(section: Mapping) -> dict:
    g = checks.check_table("grid", section, SCHEMA["grid"])
    shape = g["shape"]
    if (not isinstance(shape, (list, tuple)) or len(shape) != 2
            or not all(isinstance(n, numbers.Integral) and not isinstance(n, bool) for n in shape) or min(shape) < 3):
        raise ValueError(f"scene [grid] shape must be [rows, columns], two integers each >= 3, got {shape!r}")
    g["shape"] = (int(shape[0]), int(shape[1]))
    return g


def validate(scene: Mapping) -> dict:
    """Check every section and value of a landscape scene; return the checked values (nothing is built).

    Returns
    -------
    dict
        ``{section: {key: value}}`` with defaults filled in (``lithosphere``
        holds only the keys the scene gives, ``layers`` as ``(name, depth)``
        pairs), ``materials`` (checked overrides or None), ``flow``,
        ``fluvial``, ``hillslope`` (keyword arguments or None), ``steps`` and
        ``every`` (output interval in steps).

    Raises
    ------
    ValueError, TypeError
        Unknown sections or keys (listing the valid ones), a value of the
        wrong type (``png = "false"`` is not a boolean) or out of range
        (``m_sp = nan``, a negative ``linear_diffusivity``), a ``duration``
        or ``output_interval`` that is not a whole number of steps ``dt``,
        or a step that LinearDiffuser would split into more than
        :data:`~litholab.scenes.schema.MAX_SUBSTEPS` sub-steps. Messages
        name the key as the scene writes it, the value and its unit.
    """
    checks.check_scene_sections(scene, _SECTIONS)
    if "lithosphere" not in scene:
        raise ValueError("a landscape scene must have a [lithosphere] section (the columns under the nodes)")
    spec = {name: checks.check_table(name, checks.section_table(scene, name), schema) for name, schema in SCHEMA.items()
            if name != "grid"}
    spec["grid"] = _grid_spec(checks.section_table(scene, "grid"))
    raw_lith = checks.section_table(scene, "lithosphere")
    lith = {k: v for k, v in spec["lithosphere"].items() if k in raw_lith}
    depth = spec["lithosphere"]["column_depth"]
    if "layers" in lith:
        lith["layers"] = checks.layer_stack("lithosphere", "layers", lith["layers"], base=depth,
                                            base_key="column_depth")
    if lith.get("basal_temperature") is not None and lith.get("basal_heat_flux") is not None:
        raise ValueError(f"scene [lithosphere] gives basal_temperature = {lith['basal_temperature']!r} degC and "
                         f"basal_heat_flux = {lith['basal_heat_flux']!r} W/m^2; give one of them")
    if not spec["lithosphere"]["temperature_depth"] <= depth:
        raise ValueError(f"scene [lithosphere] temperature_depth = {spec['lithosphere']['temperature_depth']:g} m "
                         f"must lie in [0, column_depth = {depth:g}] m")
    spec["lithosphere"] = lith
    spec["materials"] = checks.check_materials(scene.get("materials"))
    spec["thermochron"]["systems"] = check_systems(spec["thermochron"]["systems"], "scene [thermochron] systems")
    spec["thermochron"]["grains"] = checks.grain_options(spec["thermochron"]["grains"],
                                                         spec["thermochron"]["systems"])
    spec["flow"], spec["fluvial"], spec["hillslope"] = checks.landlab_processes(scene)

    t = spec["time"]
    dt = t["dt"]
    duration = 100 * dt if t["duration"] is None else t["duration"]
    spec["steps"] = checks.time_steps("time", "dt", dt, "duration", duration, "yr")
    spec["every"] = max(1, round(spec["steps"] / 10))
    if t["output_interval"] is not None:
        spec["every"] = checks.output_every("time", "dt", dt, "output_interval", t["output_interval"], "yr")
    checks.check_hillslope_step(spec["hillslope"], dt, spec["grid"]["spacing"])
    return spec


def build_grid(section: dict):
    """Build the raster grid of ``[grid]`` with its ``topographic__elevation`` field.

    Returns
    -------
    landlab.RasterModelGrid
        Bottom edge open (fixed value), other edges closed; the surface is
        random relief of amplitude ``initial_relief`` (m) plus a gentle slope
        toward the outlet that breaks ties.
    """
    from landlab import RasterModelGrid

    g = _grid_spec(section)
    grid = RasterModelGrid(g["shape"], xy_spacing=g["spacing"])
    rng = np.random.default_rng(g["seed"])
    z = grid.add_zeros("topographic__elevation", at="node", units="m")
    z += g["initial_relief"] * rng.random(z.size) + 1e-4 * grid.y_of_node
    grid.set_closed_boundaries_at_grid_edges(True, True, True, False)
    z[grid.nodes_at_bottom_edge] = 0.0
    return grid


def uplift_rate(grid, uplift: dict) -> np.ndarray:
    """Rock uplift rate at every node (m/yr) from the checked ``[uplift]``: its ``kind`` (family ``landscape_uplift``).

    Examples
    --------
    >>> from landlab import RasterModelGrid
    >>> uplift_rate(RasterModelGrid((3, 3)), {"kind": "block", "rate": 1e-3}).tolist()[:2]
    [0.001, 0.001]
    """
    return choose("landscape_uplift", uplift["kind"], "[uplift] kind")(grid, uplift)


def _block_uplift(grid, u: Mapping) -> np.ndarray:
    """``rate`` everywhere (m/yr)."""
    return np.full(grid.number_of_nodes, u["rate"])


def _tilted_uplift(grid, u: Mapping) -> np.ndarray:
    """From ``rate_min`` at the left edge to ``rate`` at the right edge, linear in x (m/yr)."""
    low, rate = u["rate_min"], u["rate"]
    x = grid.x_of_node
    return low + (rate - low) * (x - x.min()) / (x.max() - x.min())


register("landscape_uplift", "block", _block_uplift, description="the same rock uplift rate at every node")
register("landscape_uplift", "tilted", _tilted_uplift,
         description="a rate growing linearly with x from rate_min at the left edge to rate at the right")


def thermochron_options(thermochron: dict) -> dict:
    """Keyword arguments of :class:`LithosphereColumns` from the checked ``[thermochron]`` (empty without systems).

    Examples
    --------
    >>> thermochron_options({"systems": ("ahe",), "interval": 2e5, "spinup": 0.0})
    {'thermochronometers': ('ahe',), 'age_interval': 200000.0, 'age_spinup': 0.0}
    >>> thermochron_options({"systems": (), "interval": 2e5, "spinup": 0.0})
    {}

    ``grains`` (checked ``age_options``, :func:`litholab.scenes.schema.grain_options`) become ``age_options``.
    """
    if not thermochron["systems"]:
        return {}
    out = {"thermochronometers": tuple(thermochron["systems"]), "age_interval": thermochron["interval"],
           "age_spinup": thermochron["spinup"]}
    if thermochron.get("grains"):
        out["age_options"] = thermochron["grains"]
    return out


def _check_column_substeps(columns: LithosphereColumns, spec: Mapping, rate: np.ndarray) -> None:
    """Refuse a step that the columns would split into more than MAX_SUBSTEPS sub-steps."""
    column = columns.column
    dt = spec["time"]["dt"]
    interval = max(dt, spec["lithosphere"].get("thermal_timestep") or 0.0)   # the columns' advance (yr)
    speed = float(np.max(np.abs(rate))) / SECONDS_PER_YEAR                   # rock uplift ~ exhumation (m/s)
    nsub = column.substeps_needed(interval * SECONDS_PER_YEAR, speed)
    checks.check_substeps(nsub, f"[time] dt = {dt:g} yr with [lithosphere] thermal_scheme = "
                         f"{column.thermal!r} and rock_transport = {column.transport!r} at "
                         f"{speed * SECONDS_PER_YEAR:g} m/yr of rock uplift")


def build_processes(grid, spec: dict):
    """Build the Landlab processes the checked scene ``spec`` (:func:`validate`) names, in the order they run.

    Returns
    -------
    list of (name, step)
        ``flow``, ``fluvial``, ``hillslope`` (those present,
        :mod:`litholab.scenes.eroders`), then ``lithosphere``, each with
        ``run_one_step(dt)`` (yr); and the
        :class:`~litholab.components.LithosphereColumns` itself.

    Raises
    ------
    ValueError
        For a step ``[time] dt`` that the columns would split into more than
        :data:`~litholab.scenes.schema.MAX_SUBSTEPS` sub-steps.
    """
    rate = uplift_rate(grid, spec["uplift"])
    columns = LithosphereColumns(
        grid,
        material_overrides=spec["materials"],
        rock_uplift_rate=rate,
        **spec["lithosphere"],
        **thermochron_options(spec["thermochron"]),
    )
    _check_column_substeps(columns, spec, rate)
    steps = [*map_eroders(grid, spec["flow"], spec["fluvial"], spec["hillslope"]), ("lithosphere", columns)]
    return steps, columns


def write_maps(grid, columns: LithosphereColumns, out_dir: Path, stem: str, *, file=None) -> list[Path]:
    """Write PNG maps of topography, surface rock type and cumulative exhumation (core nodes).

    Parameters
    ----------
    grid : landlab.RasterModelGrid
        The raster at the end of the run.
    columns : LithosphereColumns
        Its columns (the rock-type names label the rock-type map).
    out_dir : pathlib.Path
        Output folder.
    stem : str
        File names are ``<stem>_topography.png``, ``<stem>_rock_type.png`` and
        ``<stem>_exhumation.png``.
    file : callable, optional
        ``file(filename) -> path`` where to write each file (default
        ``out_dir / filename``; a run passes :meth:`litholab.io.output.RunOutput.file`).

    Returns
    -------
    list of pathlib.Path
        The PNG files written.
    """
    plt = pyplot()
    from matplotlib.colors import BoundaryNorm, ListedColormap

    extent = (grid.x_of_node.min() / 1e3, grid.x_of_node.max() / 1e3,
              grid.y_of_node.min() / 1e3, grid.y_of_node.max() / 1e3)
    paths = []
    for name, (suffix, cmap, label) in _PNG_FIELDS.items():
        values = np.ma.masked_array(np.asarray(grid.at_node[name], dtype=float),
                                    mask=grid.status_at_node != grid.BC_NODE_IS_CORE)
        values = values.reshape(grid.shape)  # boundary nodes carry no column: left blank
        fig, ax = plt.subplots(figsize=(6.5, 4.5))
        kwargs = {"cmap": cmap}
        if name == "rock_type__id":
            names = columns.materials.names
            kwargs = {"cmap": ListedColormap(plt.cm.tab10.colors[: len(names)]),
                      "norm": BoundaryNorm(np.arange(len(names) + 1) - 0.5, len(names))}
        im = ax.imshow(values, origin="lower", extent=extent, **kwargs)
        bar = fig.colorbar(im, ax=ax, label=label)
        if name == "rock_type__id":
            bar.set_ticks(range(len(columns.materials)), labels=columns.materials.names)
        ax.set_xlabel("x (km)")
        ax.set_ylabel("y (km)")
        ax.set_title(f"{label} at the end of the run")
        filename = f"{stem}_{suffix}.png"
        paths.append(save_png(fig, out_dir / filename if file is None else file(filename)))
    return paths


def write_age_maps(grid, columns: LithosphereColumns, out_dir: Path, stem: str, *, file=None) -> Path | None:
    """Write ``<stem>_ages.png``: one map per thermochronometer age field (core nodes); None without ages.

    ``file(filename) -> path`` chooses where to write (default ``out_dir / filename``), as in :func:`write_maps`.
    """
    ages = [(name, spec) for name, spec in columns.age_fields.items() if spec[1] == "Myr"]
    if not ages:
        return None
    plt = pyplot()
    extent = (grid.x_of_node.min() / 1e3, grid.x_of_node.max() / 1e3,
              grid.y_of_node.min() / 1e3, grid.y_of_node.max() / 1e3)
    fig, axes = plt.subplots(1, len(ages), figsize=(5.2 * len(ages), 4.2), squeeze=False)
    core = grid.status_at_node == grid.BC_NODE_IS_CORE
    for ax, (name, (_, units, long_name)) in zip(axes[0], ages):
        values = np.ma.masked_invalid(np.where(core, grid.at_node[name], np.nan)).reshape(grid.shape)
        im = ax.imshow(values, origin="lower", extent=extent, cmap="viridis_r")
        fig.colorbar(im, ax=ax, label=f"{name} ({units})", shrink=0.85)
        ax.set_xlabel("x (km)")
        ax.set_ylabel("y (km)")
        ax.set_title(long_name.split(" age")[0] + " age", fontsize=10)
    when = columns.ages_time
    fig.suptitle("surface ages" + (f" at t = {when / 1e6:.3g} Myr" if when is not None else ""), fontsize=11)
    return save_png(fig, out_dir / f"{stem}_ages.png" if file is None else file(f"{stem}_ages.png"))


def run(scene: dict, out_dir: Path, *, progress: bool) -> list[Path]:
    """Run a ``landscape`` scene; return the NetCDF file and the PNG maps written.

    At every snapshot the run writes its checkpoint (the grid's fields and
    the columns; the eroders keep nothing else); inside a
    :class:`~litholab.io.output.RunOutput` entered with ``resume=True`` it
    continues from there (:mod:`litholab.io.restart`).

    Parameters
    ----------
    scene : dict
        The loaded scene (see the module docstring for its sections).
    out_dir : pathlib.Path
        Output folder.
    progress : bool
        Show progress named after the scene (:func:`litholab.scenes.progress_bar`).
    """
    from litholab.io.output import RunOutput
    from litholab.io.restart import Checkpointer, start_or_resume
    from litholab.scenes import progress_bar

    spec = validate(scene)
    dt, nsteps, every = spec["time"]["dt"], spec["steps"], spec["every"]
    output = spec["output"]
    fields = list(output["maps"] or ["topographic__elevation", "rock_type__id", "rock__cumulative_exhumation"])
    grid = build_grid(checks.section_table(scene, "grid"))
    steps, columns = build_processes(grid, spec)
    fields += [name for name in columns.age_fields if name not in fields]
    stem = run_name(scene, "landscape")
    m_sp = spec["fluvial"]["m_sp"] if spec["fluvial"] is not None else None
    attrs = {**scene_attrs(scene), **columns.materials.to_attrs()}
    with RunOutput(out_dir, stem) as out:
        checkpoints = Checkpointer(out, scene)
        restored = checkpoints.load()
        if restored is not None:   # the map's fields and the columns (the eroders keep nothing else)
            restore(GridFields(grid), restored.state["grid"])
            restore(columns, restored.state["columns"])
        with SnapshotWriter(out.file(f"{stem}.nc"), attrs, title=f"litholab landscape scene {stem!r}") as writer:

            def save(n: int):
                writer.append(n * dt, landscape_snapshot(grid, columns, fields, output["column_temperature"],
                                                         m_sp=m_sp))
                state = {"grid": capture(GridFields(grid)), "columns": capture(columns)}
                checkpoints.save(n, state, time=n * dt, grid=writer)

            start = start_or_resume(restored, save, grid=writer)
            with progress_bar(nsteps, desc=stem, enabled=progress, initial=start) as bar:
                for n in range(start + 1, nsteps + 1):
                    for _, step in steps:
                        step.run_one_step(dt)
                    bar.update()
                    if n % every == 0 or n == nsteps:
                        save(n)
        if output["png"]:
            write_maps(grid, columns, out_dir, stem, file=out.file)
            write_age_maps(grid, columns, out_dir, stem, file=out.file)
        return out.commit()


summary = map_summary  # the per-run summary of a sweep (litholab.scenes.summary.map_summary)
