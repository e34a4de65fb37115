"""Scene runner for ``[model] kind = "column"`` (``litholab run column``).

A column scene has these sections (units in the key names; see
``litholab/scenes/column.toml``):

``[grid]`` ``thickness_m``, ``nodes``;
``[[layers]]`` ``material`` and, for all but the last, ``bottom_m``;
``[materials.<name>]`` property overrides (SI units; further named
properties in ``[materials.<name>.extra]``; any other key is an error);
``[exhumation]`` ``rate_mm_per_yr`` (a number, or a list with ``times_myr``; within
+-100 mm/yr unless ``allow_extreme = true``);
``[thermal]`` ``scheme``, ``advection``, ``top_temperature_c`` (degC),
``base``, ``base_value`` (degC with ``base = "temperature"``, W/m^2 with
``base = "heat_flux"``), ``heat_production``, ``substep``;
``[transport]`` ``method`` (markers, upwind, interface; omit for one layer),
``integrator``, ``markers_per_cell``, ``min_markers_per_cell``, ``sediment``;
``[time]`` ``dt_kyr``, ``end_myr``, ``snapshot_every_myr``;
``[output]`` ``markers`` (write the marker file), ``plot``.

Every value is checked against :data:`SCHEMA` by :func:`validate` (booleans
are ``true``/``false``, numbers are numbers, counts are integers); ``end_myr``
and ``snapshot_every_myr`` must be whole numbers of steps ``dt_kyr``; a step
that needs sub-steps (explicit heat, transport Courant limit) is refused
without ``substep = true`` and beyond
:data:`~litholab.scenes.schema.MAX_SUBSTEPS` sub-steps with it.

Temperatures in the scene are in degC and converted once to the column core's
kelvin (+273.15 K) by :func:`build`.

It writes ``<name>.nc`` (time x depth; temperature in K, as the core holds
it), ``<name>_markers.nc`` when markers are on and asked for, and
``<name>.png`` (temperature in degC and rock type against depth at a few
times).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from litholab import SECONDS_PER_YEAR, ZERO_CELSIUS
from litholab.column import MM_PER_YR, Column, ExhumationRate
from litholab.io import MarkerWriter, SnapshotWriter, scene_attrs
from litholab.io.column import MARKER_VARIABLES, column_marker_snapshot, column_snapshot
from litholab.io.figures import pyplot, save_png
from litholab.materials import load_materials
from litholab.persist import capture, restore
from litholab.registry import names
from litholab.scenes.kinds import run_name
from litholab.scenes.schema import (
    REQUIRED,
    Boolean,
    Integer,
    Key,
    Number,
    Numbers,
    String,
    check_materials,
    check_scene_sections,
    check_substeps,
    check_table,
    output_every,
    section_table,
    time_steps,
)
from litholab.scenes.summary import column_summary
from litholab.validation import check_plausible

#: The keys of each section of a column scene, with their types, defaults, units and ranges.
SCHEMA: dict[str, dict[str, Key]] = {
    "model": {"kind": String("column", choices=("column",))},
    "grid": {"thickness_m": Number(REQUIRED, "m", gt=0), "nodes": Integer(REQUIRED, ge=3)},
    "exhumation": {"rate_mm_per_yr": Numbers(0.0, "mm/yr", scalar=True), "times_myr": Numbers(None, "Myr"),
                   "allow_extreme": Boolean(False)},
    "thermal": {"scheme": String("implicit", family="thermal_scheme"),
                "advection": String("centred", family="column_heat_advection"),
                "top_temperature_c": Number(0.0, "degC", gt=-ZERO_CELSIUS),
                "base": String("temperature", family="column_base"),
                "base_value": Number(1300.0, "degC with base = 'temperature', W/m^2 with base = 'heat_flux'"),
                "heat_production": Boolean(False), "substep": Boolean(False)},
    "transport": {"method": String(None, family="transport"), "integrator": String("rk4", family="integrator"),
                  "markers_per_cell": Integer(40, ge=1), "min_markers_per_cell": Integer(5, ge=0),
                  "sediment": String(None)},
    "time": {"dt_kyr": Number(REQUIRED, "kyr", gt=0), "end_myr": Number(REQUIRED, "Myr", gt=0),
             "snapshot_every_myr": Number(None, "Myr", gt=0)},
    "output": {"markers": Boolean(None), "plot": Boolean(True)},
}
#: Sections of a column scene and their keys (None: free-form or checked on its own).
SECTIONS = {"description": None, "name": None, "layers": None, "materials": None,
            **{name: list(keys) for name, keys in SCHEMA.items()}}
MYR = 1.0e6 * SECONDS_PER_YEAR
KYR = 1.0e3 * SECONDS_PER_YEAR


def _require(section: str, table: dict, key: str):
    if key not in table:
        raise ValueError(f"scene section [{section}] must give {key!r}; got keys {sorted(table)}")
    return table[key]


def _layers(scene: Mapping, thickness: float) -> tuple[list[str], list[float]]:
    layers = scene.get("layers")
    if layers is None:
        raise ValueError(f"scene section [scene] must give 'layers' ([[layers]] tables); got keys {sorted(scene)}")
    if not isinstance(layers, list) or not layers or not all(isinstance(layer, Mapping) for layer in layers):
        raise TypeError(f"scene [[layers]] must be a non-empty list of tables, got {layers!r}")
    names, bottoms = [], []
    for i, layer in enumerate(layers):
        last = i == len(layers) - 1
        if last and "bottom_m" in layer:
            raise ValueError(f"scene [[layers]] layers[{i}] bottom_m = {layer['bottom_m']!r} m: the last layer "
                             f"reaches the column base ([grid] thickness_m = {thickness:g} m); remove bottom_m")
        values = check_table(f"layers[{i}]", layer, {"material": String(REQUIRED),
                                                     "bottom_m": Number(None if last else REQUIRED, "m", gt=0)})
        names.append(values["material"])
        if not last:
            depth = values["bottom_m"]
            if not depth < thickness or (bottoms and depth <= bottoms[-1]):
                raise ValueError(f"scene [[layers]] layers[{i}] bottom_m = {depth:g} m must lie below the layer "
                                 f"above ({bottoms[-1] if bottoms else 0.0:g} m) and above the column base "
                                 f"([grid] thickness_m = {thickness:g} m)")
            bottoms.append(depth)
    return names, bottoms


def validate(scene: Mapping) -> dict:
    """Check every section and value of a column scene; return the checked values (nothing is built).

    Parameters
    ----------
    scene : mapping
        The loaded TOML scene.

    Returns
    -------
    dict
        ``{section: {key: value}}`` for every section of :data:`SCHEMA` with
        the defaults filled in, plus ``layers`` (names), ``bottoms`` (m),
        ``materials`` (the checked overrides or None), ``steps`` and
        ``every`` (snapshot interval in steps, None for the default).

    Raises
    ------
    ValueError, TypeError
        Unknown sections or keys (listing the valid ones), missing keys, a
        value of the wrong type (``heat_production = "false"`` is not a
        boolean) or out of range, rate and time tables that do not match, or
        an ``end_myr`` or ``snapshot_every_myr`` that is not a whole number of
        steps ``dt_kyr``. Messages name the key as the scene writes it, the
        value and its unit.
    """
    check_scene_sections(scene, SECTIONS)
    spec = {name: check_table(name, section_table(scene, name), schema) for name, schema in SCHEMA.items()}
    grid = section_table(scene, "grid")
    if not grid:
        raise ValueError(f"scene section [scene] must give 'grid' ([grid] thickness_m, nodes); got keys "
                         f"{sorted(scene)}")
    if "time" not in scene:
        raise ValueError(f"scene section [scene] must give 'time' ([time] dt_kyr, end_myr); got keys "
                         f"{sorted(scene)}")
    spec["layers"], spec["bottoms"] = _layers(scene, spec["grid"]["thickness_m"])
    spec["materials"] = check_materials(scene.get("materials"))

    exh = spec["exhumation"]
    rates, times = exh["rate_mm_per_yr"], exh["times_myr"]
    if isinstance(rates, list) and times is None:
        raise ValueError(f"scene [exhumation] rate_mm_per_yr = {rates!r} mm/yr is a table, which needs "
                         f"[exhumation] times_myr (Myr) of the same length")
    if times is not None:
        if not isinstance(rates, list) or len(rates) != len(times):
            raise ValueError(f"scene [exhumation] rate_mm_per_yr = {rates!r} mm/yr must be a list as long as "
                             f"[exhumation] times_myr = {times!r} Myr")
        if any(b <= a for a, b in zip(times, times[1:])):
            raise ValueError(f"scene [exhumation] times_myr must be strictly increasing (Myr), got {times!r}")
    check_plausible("scene [exhumation] rate_mm_per_yr (in m/yr)", np.asarray(rates, dtype=float) / 1000.0,
                    "rock_uplift_rate", allow_extreme=exh["allow_extreme"])

    th = spec["thermal"]
    if th["base"] == "temperature" and not th["base_value"] > -ZERO_CELSIUS:
        raise ValueError(f"scene [thermal] base_value must be a temperature > -273.15 degC with base = "
                         f"'temperature', got {th['base_value']!r}")

    tr = spec["transport"]
    if tr["min_markers_per_cell"] > tr["markers_per_cell"]:
        raise ValueError(f"scene [transport] min_markers_per_cell = {tr['min_markers_per_cell']} must be at most "
                         f"[transport] markers_per_cell = {tr['markers_per_cell']}")
    if len(spec["layers"]) > 1 and tr["method"] is None:
        methods = ", ".join(map(repr, names("transport")))
        raise ValueError(f"scene [transport] method must name how rock type moves ({methods}) with "
                         f"{len(spec['layers'])} layers")

    t = spec["time"]
    spec["steps"] = time_steps("time", "dt_kyr", t["dt_kyr"], "end_myr", t["end_myr"], "kyr", "Myr", 1.0e3)
    spec["every"] = None
    if t["snapshot_every_myr"] is not None:
        spec["every"] = output_every("time", "dt_kyr", t["dt_kyr"], "snapshot_every_myr", t["snapshot_every_myr"],
                                     "kyr", "Myr", 1.0e3)
    if spec["output"]["markers"] and tr["method"] != "markers":
        raise ValueError(
            f"scene [output] markers = true needs [transport] method = 'markers', got {tr['method']!r}"
        )
    return spec


def _check_column_substeps(column: Column, spec: Mapping) -> None:
    """Refuse a ``[time] dt_kyr`` whose steps the column would split beyond its limits (or at all without substep)."""
    dt_kyr = spec["time"]["dt_kyr"]
    dt = dt_kyr * KYR
    speed = float(np.max(np.abs(spec["exhumation"]["rate_mm_per_yr"]))) * MM_PER_YR
    substep = column.substep
    nsub = column.substeps_needed(dt, speed)  # counted here, refused with the scene's keys below
    what = (f"[time] dt_kyr = {dt_kyr:g} kyr with [thermal] scheme = {spec['thermal']['scheme']!r} and "
            f"[transport] method = {spec['transport']['method']!r} at {speed / MM_PER_YR:g} mm/yr")
    if nsub > 1 and not substep:
        raise ValueError(f"scene {what} exceeds the stability or Courant limit of a step (it would need {nsub} "
                         f"sub-steps); use a dt_kyr of at most {dt_kyr / nsub:.4g} kyr or [thermal] substep = true")
    check_substeps(nsub, what, dt_key="[time] dt_kyr")


def build(scene: Mapping) -> Column:
    """Validate a column scene and build its :class:`Column` (nothing the scene does not name).

    Raises
    ------
    ValueError, TypeError
        Anything :func:`validate` refuses, and a ``[time] dt_kyr`` that would
        need sub-steps without ``[thermal] substep = true``, or more than
        :data:`~litholab.scenes.schema.MAX_SUBSTEPS` with it.
    """
    spec = validate(scene)
    thermal, transport = spec["thermal"], spec["transport"]
    names_ = spec["layers"]
    sediment = transport["sediment"]
    table_names = list(dict.fromkeys(names_ + ([sediment] if sediment else [])))
    materials = load_materials(table_names, spec["materials"])

    base_value = thermal["base_value"]
    if thermal["base"] == "temperature":   # degC in the scene, K in the core
        base_value = ZERO_CELSIUS + base_value
    top_temperature = ZERO_CELSIUS + thermal["top_temperature_c"]

    exh = spec["exhumation"]
    rates = np.asarray(exh["rate_mm_per_yr"], dtype=float) * MM_PER_YR
    if exh["times_myr"] is not None:
        rate = ExhumationRate(rates, times=np.asarray(exh["times_myr"], dtype=float) * MYR)
    else:
        rate = ExhumationRate(rates)
    column = Column(
        materials,
        thickness=spec["grid"]["thickness_m"],
        nodes=spec["grid"]["nodes"],
        layers=names_,
        interfaces=spec["bottoms"],
        exhumation_rate=rate,
        thermal=thermal["scheme"],
        advection=thermal["advection"],
        transport=transport["method"],
        integrator=transport["integrator"],
        markers_per_cell=transport["markers_per_cell"],
        min_markers_per_cell=transport["min_markers_per_cell"],
        top_temperature=top_temperature,
        base=thermal["base"],
        base_value=base_value,
        heat_production=thermal["heat_production"],
        sediment=sediment,
        substep=thermal["substep"],
    )
    _check_column_substeps(column, spec)
    return column


def run(scene: dict, out_dir: Path, *, progress: bool = True) -> list[Path]:
    """Run a column scene; return the files written (NetCDF, markers NetCDF, PNG).

    At every snapshot the run writes its checkpoint (the column, with its
    markers and interface chains, and the profiles for the PNG); inside a
    :class:`~litholab.io.output.RunOutput` entered with ``resume=True`` it
    continues from there (:mod:`litholab.io.restart`).

    Parameters
    ----------
    scene : dict
        The loaded scene (see the module notes).
    out_dir : Path
        Output folder (created if needed).
    progress : bool
        Show progress named after the scene (:func:`litholab.scenes.progress_bar`).
    """
    from litholab.io.output import RunOutput
    from litholab.io.restart import Checkpointer, start_or_resume
    from litholab.scenes import progress_bar

    column = build(scene)
    timing = dict(scene.get("time", {}))
    output = dict(scene.get("output", {}))
    dt = float(_require("time", timing, "dt_kyr")) * 1e3 * SECONDS_PER_YEAR
    end = float(_require("time", timing, "end_myr")) * MYR
    if not (dt > 0 and end > 0):
        raise ValueError(f"scene [time] dt_kyr and end_myr must be > 0, got {timing}")
    nsteps = int(math.ceil(end / dt - 1e-9))
    every = max(1, int(round(float(timing.get("snapshot_every_myr", end / MYR / 10)) * MYR / dt)))
    want_markers = bool(output.get("markers", column.markers is not None))
    if want_markers and column.markers is None:
        raise ValueError(
            f"scene [output] markers = true needs [transport] method = 'markers', got {column.transport!r}"
        )
    name = run_name(scene, "column")
    out_dir = Path(out_dir)
    attrs = scene_attrs(scene)
    attrs.update(column.materials.to_attrs())
    with RunOutput(out_dir, name) as out:
        checkpoints = Checkpointer(out, scene)
        restored = checkpoints.load()
        if restored is not None:
            restore(column, restored.state["column"])
        nc_path = out.file(f"{name}.nc")
        markers_path = out.file(f"{name}_markers.nc") if want_markers else None
        with SnapshotWriter(nc_path, attrs, title=f"litholab column scene {name}", time_units="yr") as writer, \
                MarkerWriter.optional(markers_path, MARKER_VARIABLES, attrs,
                                      title=f"litholab column markers {name}", time_units="yr") as mwriter:

            def save(step: int):
                t_myr = column.time / MYR
                t_yr = column.time / SECONDS_PER_YEAR
                writer.append(t_yr, column_snapshot(column, 0))
                if mwriter is not None:
                    mwriter.append(t_yr, column_marker_snapshot(column))
                checkpoints.save(step, {"column": capture(column)}, time=t_myr, grid=writer, markers=mwriter)

            done = start_or_resume(restored, save, grid=writer, markers=mwriter)
            # Steps go in chunks that end at fixed step numbers (every snapshot and every hundredth of the
            # run), the same for a resumed run as for an uninterrupted one, so that the model time, summed
            # per chunk by Column.run, is the same bit for bit.
            chunk = max(1, nsteps // 100)
            with progress_bar(nsteps, desc=name, enabled=progress, initial=done) as bar:
                while done < nsteps:
                    stop = min(nsteps, (done // chunk + 1) * chunk, (done // every + 1) * every)
                    column.run(dt, stop - done)
                    bar.update(stop - done)
                    done = stop
                    if done % every == 0 or done == nsteps:
                        save(done)
        if output.get("plot", True):
            plot_profiles(nc_path, column, out.file(f"{name}.png"), name)
        return out.commit()


def plot_profiles(snapshots: Path, column: Column, path: Path, title: str) -> Path:
    """Plot temperature (degC) and rock type against depth at up to five snapshot times; return the PNG path.

    ``snapshots`` is the run's ``<name>.nc`` (:func:`~litholab.io.column.column_snapshot`
    of column 0 at every snapshot, time in yr).
    """
    import xarray as xr

    with xr.open_dataset(snapshots) as ds:
        times_myr = ds["time"].values / 1.0e6
        temperature, material = ds["temperature"].values, ds["material"].values
    plt = pyplot()
    pick = np.unique(np.linspace(0, len(times_myr) - 1, min(5, len(times_myr))).round().astype(int))
    fig, (ax_t, ax_m) = plt.subplots(1, 2, figsize=(8, 5), sharey=True)
    depth_km = column.depth / 1e3
    for i in pick:
        t, temp, mat = times_myr[i], temperature[i], material[i]
        ax_t.plot(temp - ZERO_CELSIUS, depth_km, label=f"{t:.3g} Myr")
        ax_m.step(mat, depth_km, where="mid", label=f"{t:.3g} Myr")
    ax_t.set_xlabel("temperature (degC)")
    ax_t.set_ylabel("depth (km)")
    ax_t.invert_yaxis()
    ax_m.set_xlabel("rock type")
    ax_m.set_xticks(range(len(column.materials)), column.materials.names, rotation=30)
    ax_t.legend(fontsize=8)
    ax_t.set_title("temperature")
    ax_m.set_title("rock type")
    fig.suptitle(title)
    return save_png(fig, path)


summary = column_summary  # the per-run summary of a sweep (litholab.scenes.summary.column_summary)
