"""Runner of the ``landscape`` scene kind: Landlab eroders over lithosphere columns.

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
* ``[output]`` which node fields go to the NetCDF file on (time, y, x), whether
  the column temperature goes there on (time, y, x, depth), and PNG maps.

Per step: flow routing, fluvial erosion, hillslope diffusion, then the
columns (which apply the rock uplift and account exhumation).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import xarray as xr

from litholab.io import SnapshotWriter, scene_attrs
from litholab.scenes import check_keys
from litholab.validation import check_choice, check_positive

from .lithosphere_columns import LithosphereColumns

_SECTIONS = ("description", "name", "model", "grid", "time", "uplift", "flow", "fluvial", "hillslope",
             "lithosphere", "materials", "output")
_LITHOSPHERE_KEYS = ("layers", "sediment", "column_depth", "number_of_levels", "surface_temperature",
                     "basal_temperature", "basal_heat_flux", "heat_production", "thermal_scheme", "advection",
                     "rock_transport", "markers_per_cell", "temperature_depth", "thermal_timestep")
_PNG_FIELDS = {
    "topographic__elevation": ("topography", "terrain", "elevation (m)"),
    "rock_type__id": ("rock_type", None, "surface rock type"),
    "rock__cumulative_exhumation": ("exhumation", "magma", "cumulative exhumation (m)"),
}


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

    check_keys("grid", section, ["shape", "spacing", "initial_relief", "seed"])
    shape = tuple(int(n) for n in section.get("shape", (30, 40)))
    if len(shape) != 2 or min(shape) < 3:
        raise ValueError(f"[grid] shape must be [rows, columns] with each >= 3, got {section.get('shape')!r}")
    spacing = float(check_positive("[grid] spacing", section.get("spacing", 500.0), "m"))
    relief = float(check_positive("[grid] initial_relief", section.get("initial_relief", 1.0), "m",
                                  allow_zero=True))
    grid = RasterModelGrid(shape, xy_spacing=spacing)
    rng = np.random.default_rng(int(section.get("seed", 0)))
    z = grid.add_zeros("topographic__elevation", at="node", units="m")
    z += relief * rng.random(z.size) + 1e-4 * grid.y_of_node
    grid.set_closed_boundaries_at_grid_edges(True, True, True, False)
    z[grid.nodes_at_bottom_edge] = 0.0
    return grid


def uplift_rate(grid, section: dict) -> np.ndarray:
    """Rock uplift rate at every node (m/yr) from ``[uplift]``.

    ``block``: ``rate`` everywhere; ``tilted``: from ``rate_min`` at x = 0 to
    ``rate`` at the right edge, linear in x.
    """
    check_keys("uplift", section, ["kind", "rate", "rate_min"])
    kind = check_choice("[uplift] kind", section.get("kind", "block"), ["block", "tilted"])
    rate = float(check_positive("[uplift] rate", section.get("rate", 1e-3), "m/yr", allow_zero=True))
    if kind == "block":
        return np.full(grid.number_of_nodes, rate)
    low = float(check_positive("[uplift] rate_min", section.get("rate_min", 0.0), "m/yr", allow_zero=True))
    x = grid.x_of_node
    return low + (rate - low) * (x - x.min()) / (x.max() - x.min())


def build_processes(grid, scene: dict):
    """Build the Landlab processes the scene names, in the order they run.

    Returns
    -------
    list of (name, callable(dt))
        ``flow``, ``fluvial``, ``hillslope`` (those present), then
        ``lithosphere``; and the :class:`LithosphereColumns` itself.
    """
    from landlab.components import FastscapeEroder, FlowAccumulator, LinearDiffuser

    if "lithosphere" not in scene:
        raise ValueError("a landscape scene must have a [lithosphere] section (the columns under the nodes)")
    lith = dict(scene["lithosphere"])
    check_keys("lithosphere", lith, _LITHOSPHERE_KEYS)
    if "layers" in lith:
        lith["layers"] = [tuple(layer) for layer in lith["layers"]]
        lith["layers"][-1] = (lith["layers"][-1][0], None)  # the last layer extends to the base
    columns = LithosphereColumns(
        grid,
        material_overrides=scene.get("materials"),
        rock_uplift_rate=uplift_rate(grid, scene.get("uplift", {})),
        **lith,
    )
    steps = []
    if "flow" in scene:
        check_keys("flow", scene["flow"], ["flow_director"])
        flow = FlowAccumulator(grid, flow_director=scene["flow"].get("flow_director", "D8"))
        steps.append(("flow", lambda dt: flow.run_one_step()))
    if "fluvial" in scene:
        if "flow" not in scene:
            raise ValueError("scene section [fluvial] needs a [flow] section (drainage area for FastscapeEroder)")
        check_keys("fluvial", scene["fluvial"], ["m_sp", "n_sp"])
        fluvial = FastscapeEroder(grid, K_sp="rock__erodibility", **scene["fluvial"])
        steps.append(("fluvial", fluvial.run_one_step))
    if "hillslope" in scene:
        check_keys("hillslope", scene["hillslope"], ["linear_diffusivity"])
        hillslope = LinearDiffuser(grid, **scene["hillslope"])
        steps.append(("hillslope", hillslope.run_one_step))
    steps.append(("lithosphere", columns.run_one_step))
    return steps, columns


def raster_coords(grid) -> dict[str, xr.DataArray]:
    """CF coordinates ``y`` and ``x`` (m) of a raster grid's node rows and columns."""
    return {
        "y": xr.DataArray(grid.y_of_node.reshape(grid.shape)[:, 0], dims="y",
                          attrs={"units": "m", "long_name": "y (northing) of node rows", "axis": "Y"}),
        "x": xr.DataArray(grid.x_of_node.reshape(grid.shape)[0, :], dims="x",
                          attrs={"units": "m", "long_name": "x (easting) of node columns", "axis": "X"}),
    }


def snapshot(grid, columns: LithosphereColumns, fields, column_temperature: bool) -> xr.Dataset:
    """The grid's node fields (and, if asked, the column temperature) as one Dataset.

    Map fields are on (y, x) with their Landlab units; the column temperature
    is on (y, x, depth), NaN under boundary nodes, which have no column.
    """
    coords = raster_coords(grid)
    data = {}
    for name in fields:
        if name not in grid.at_node:
            raise ValueError(f"[output] maps names node field {name!r}, which the run does not make; "
                             f"node fields: {sorted(grid.at_node)}")
        units = grid.field_units(name, at="node")
        units = "1" if units in (None, "", "-", "?") else units  # "1": dimensionless in CF
        info = LithosphereColumns._info.get(name)
        attrs = {"units": units, "long_name": info["doc"] if info else name.replace("__", " ").replace("_", " ")}
        if name == "rock_type__id":  # CF flags: the file names its rock types
            attrs.update(flag_values=np.arange(len(columns.materials)),
                         flag_meanings=" ".join(columns.materials.names))
        data[name] = (("y", "x"), np.asarray(grid.at_node[name]).reshape(grid.shape), attrs)
    if column_temperature:
        coords["depth"] = xr.DataArray(columns.depth, dims="depth", attrs={
            "units": "m", "long_name": "depth below the land surface", "positive": "down"})
        temp = np.full((grid.number_of_nodes, columns.depth.size), np.nan)
        temp[columns.column_nodes] = columns.temperature
        data["column_temperature"] = (("y", "x", "depth"), temp.reshape(grid.shape + (columns.depth.size,)),
                                      {"units": "degC", "long_name": "rock temperature in the column under each node"})
    return xr.Dataset(data, coords=coords)


def write_maps(grid, columns: LithosphereColumns, out_dir: Path, stem: str) -> list[Path]:
    """Write PNG maps of topography, surface rock type and cumulative exhumation (core nodes)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import BoundaryNorm, ListedColormap

    extent = (grid.x_of_node.min() / 1e3, grid.x_of_node.max() / 1e3,
              grid.y_of_node.min() / 1e3, grid.y_of_node.max() / 1e3)
    paths = []
    for name, (suffix, cmap, label) in _PNG_FIELDS.items():
        values = np.ma.masked_array(np.asarray(grid.at_node[name], dtype=float), mask=grid.status_at_node != grid.BC_NODE_IS_CORE)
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
        fig.tight_layout()
        path = out_dir / f"{stem}_{suffix}.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        paths.append(path)
    return paths


def run(scene: dict, out_dir: Path, *, progress: bool) -> list[Path]:
    """Run a ``landscape`` scene; return the NetCDF file and the PNG maps written.

    Parameters
    ----------
    scene : dict
        The loaded scene (see the module docstring for its sections).
    out_dir : pathlib.Path
        Output folder.
    progress : bool
        Show a tqdm progress bar.
    """
    from tqdm import tqdm

    os.environ.setdefault("OMP_NUM_THREADS", "1")
    check_keys("scene", scene, _SECTIONS)
    time = dict(scene.get("time", {}))
    check_keys("time", time, ["dt", "duration", "output_interval"])
    dt = float(check_positive("[time] dt", time.get("dt", 1000.0), "yr"))
    duration = float(check_positive("[time] duration", time.get("duration", 100 * dt), "yr"))
    interval = float(check_positive("[time] output_interval", time.get("output_interval", duration / 10), "yr"))
    nsteps = int(round(duration / dt))
    every = max(1, int(round(interval / dt)))
    output = dict(scene.get("output", {}))
    check_keys("output", output, ["maps", "column_temperature", "png"])
    fields = list(output.get("maps", ["topographic__elevation", "rock_type__id", "rock__cumulative_exhumation"]))

    grid = build_grid(dict(scene.get("grid", {})))
    steps, columns = build_processes(grid, scene)
    stem = str(scene.get("name", "landscape"))
    nc_path = out_dir / f"{stem}.nc"
    column_temperature = bool(output.get("column_temperature", True))
    attrs = {**scene_attrs(scene), **columns.materials.to_attrs()}
    with SnapshotWriter(nc_path, attrs, title=f"litholab landscape scene {stem!r}") as writer:
        writer.append(0.0, snapshot(grid, columns, fields, column_temperature))
        bar = tqdm(range(1, nsteps + 1), desc=stem, unit="step", disable=not progress)
        for n in bar:
            for _, step in steps:
                step(dt)
            if n % every == 0 or n == nsteps:
                writer.append(n * dt, snapshot(grid, columns, fields, column_temperature))
    paths = [nc_path]
    if output.get("png", True):
        paths += write_maps(grid, columns, out_dir, stem)
    return paths
