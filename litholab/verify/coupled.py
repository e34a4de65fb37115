"""Verification of the Landlab coupling (``litholab verify coupled``).

``steady_uplift_geotherm``
    A raster landscape under uniform rock uplift ``U`` (FlowAccumulator +
    FastscapeEroder + LinearDiffuser) over :class:`LithosphereColumns`, run
    until the landscape is in steady state (erosion = U everywhere) and the
    geotherms have relaxed. Every column's geotherm is compared with the
    analytic steady geotherm for ``Pe = U L / kappa``
    (:func:`litholab.column.steady_geotherm`); the maximum error over all
    nodes is reported next to the error of one stand-alone 1D
    :class:`litholab.column.Column` exhumed at ``U`` with the same scheme,
    resolution, time step and duration. Coupling must not cost accuracy: the
    ratio of the two (``extra.ratio_to_column``) should be within a factor of
    two.
``exhumation_bookkeeping``
    A tilted block (uplift on one side, subsidence on the other) so that
    eroders cut the uplifted side while diffusion fills the subsiding one:
    ``rock__cumulative_exhumation`` against the driver's own sum of rock uplift
    minus the surface elevation change (error in m; should be round-off), and
    the depth of the buried cover/basement interface of every column against
    its initial depth minus the cumulative exhumation
    (``extra.interface_depth_error_m``).
"""

from __future__ import annotations

import numpy as np

from litholab import SECONDS_PER_YEAR
from litholab.verify.report import Record, timed

GROUP = "coupled"

#: Set-up of ``steady_uplift_geotherm`` (SI units unless stated).
STEADY = {
    "material": "basement",
    "column_depth": 15.0e3,        # m
    "uplift_rate": 3.0e-3,         # m/yr
    "surface_temperature": 0.0,    # degC
    "basal_temperature": 500.0,    # degC
    "dt": 10.0e3,                  # yr
    "duration": 8.0e6,             # yr: > 12 thermal relaxation times
    "grid_shape": (5, 7),
    "spacing": 1000.0,             # m
    "K_sp": 2.0e-4,                # 1/yr (m_sp = 0.5)
    "diffusivity": 0.01,           # m^2/yr (hillslope)
}


def _landscape(shape, spacing, seed=1):
    from landlab import RasterModelGrid

    grid = RasterModelGrid(shape, xy_spacing=spacing)
    z = grid.add_zeros("topographic__elevation", at="node")
    z += np.random.default_rng(seed).random(z.size) + 1e-4 * grid.y_of_node
    grid.set_closed_boundaries_at_grid_edges(True, True, True, False)
    z[grid.nodes_at_bottom_edge] = 0.0
    return grid


def _eroders(grid, K_sp, diffusivity):
    from landlab.components import FastscapeEroder, FlowAccumulator, LinearDiffuser

    flow = FlowAccumulator(grid, flow_director="D8")
    fluvial = FastscapeEroder(grid, K_sp=K_sp, m_sp=0.5, n_sp=1.0)
    hillslope = LinearDiffuser(grid, linear_diffusivity=diffusivity)

    def step(dt):
        flow.run_one_step()
        fluvial.run_one_step(dt)
        hillslope.run_one_step(dt)

    return step


def run_steady_uplift(levels: int, *, thermal_scheme: str = "crank-nicolson", advection: str = "centred",
                      thermal_timestep: float | None = None, setup: dict | None = None) -> dict:
    """Run the coupled landscape and the stand-alone column of ``steady_uplift_geotherm``.

    Parameters
    ----------
    levels : int
        Nodes per column.
    thermal_scheme, advection : str
        The column's schemes (both runs use the same).
    thermal_timestep : float, optional
        Multi-rate coupling (yr, a multiple of the landscape step): the
        columns advance at this interval; the 1D column then takes steps of
        this length.
    setup : dict, optional
        Overrides of :data:`STEADY`.

    Returns
    -------
    dict
        ``coupled_error`` and ``column_error`` (``max |T - T_analytic|``, K),
        ``coupled_wall_s``, ``column_wall_s``, ``peclet``, and
        ``erosion_misfit`` (``max |erosion rate - U|`` over the core nodes in the
        last step, m/yr).
    """
    from litholab import ZERO_CELSIUS
    from litholab.column import Column, steady_geotherm
    from litholab.components import LithosphereColumns
    from litholab.materials import load_materials

    s = {**STEADY, **(setup or {})}
    table = load_materials([s["material"]])
    kappa = table[0].diffusivity
    u_si = s["uplift_rate"] / SECONDS_PER_YEAR
    nsteps = int(round(s["duration"] / s["dt"]))
    thermal = dict(column_depth=s["column_depth"], number_of_levels=levels,
                   surface_temperature=s["surface_temperature"], basal_temperature=s["basal_temperature"])

    def coupled():
        grid = _landscape(s["grid_shape"], s["spacing"])
        erode = _eroders(grid, s["K_sp"], s["diffusivity"])
        cols = LithosphereColumns(grid, materials=table, layers=[(s["material"], None)], sediment=None,
                                  thermal_scheme=thermal_scheme, advection=advection,
                                  rock_uplift_rate=s["uplift_rate"], thermal_timestep=thermal_timestep, **thermal)
        z = grid.at_node["topographic__elevation"]
        for _ in range(nsteps):
            z_before = z[grid.core_nodes].copy()
            erode(s["dt"])
            erosion = (z_before - z[grid.core_nodes]) / s["dt"]
            cols.run_one_step(s["dt"])
        return cols, float(np.max(np.abs(erosion - s["uplift_rate"])))

    (cols, misfit), coupled_wall = timed(coupled)

    def column():
        col = Column(table, thickness=s["column_depth"], nodes=levels, layers=[s["material"]],
                     thermal=thermal_scheme, advection=advection, exhumation_rate=u_si,
                     top_temperature=ZERO_CELSIUS + s["surface_temperature"],
                     base_value=ZERO_CELSIUS + s["basal_temperature"])   # the 1D core is in K
        column_dt = thermal_timestep or s["dt"]
        col.run(column_dt * SECONDS_PER_YEAR, int(round(s["duration"] / column_dt)))
        return col

    col, column_wall = timed(column)
    exact = steady_geotherm(col.depth, s["column_depth"], kappa, u_si, s["surface_temperature"],
                            s["basal_temperature"])   # degC, as the component's temperature
    return {
        "coupled_error": float(np.max(np.abs(cols.temperature - exact[None, :]))),
        "column_error": float(np.max(np.abs(col.temperature - (ZERO_CELSIUS + exact[None, :])))),
        "coupled_wall_s": coupled_wall,
        "column_wall_s": column_wall,
        "peclet": u_si * s["column_depth"] / kappa,
        "erosion_misfit": misfit,
        "columns": int(cols.column_nodes.size),
        "h": s["column_depth"] / (levels - 1),
    }


def steady_uplift_geotherm(quick: bool) -> list[Record]:
    """Case ``steady_uplift_geotherm``: coupled and 1D errors at each vertical resolution.

    Methods: the 1D column, the coupled columns advanced at every landscape
    step, and multi-rate coupled columns (``thermal_timestep`` = 5 landscape
    steps, compared with the 1D column stepping at that interval).
    """
    records = []
    runs = [(levels, None) for levels in ((16, 31) if quick else (16, 31, 61, 121))]
    runs += [(levels, 5 * STEADY["dt"]) for levels in ((31,) if quick else (16, 31, 61))]
    for levels, thermal_timestep in runs:
        r = run_steady_uplift(levels, thermal_timestep=thermal_timestep)
        common = dict(case="steady_uplift_geotherm", group=GROUP, resolution=levels, metric="max_abs_T_K",
                      value=None, reference=None)
        extra = {"h": r["h"], "peclet": r["peclet"]}
        tag = "" if thermal_timestep is None else f"/thermal_timestep={thermal_timestep / 1e3:g}kyr"
        records.append(Record(method=f"column/crank-nicolson/centred{tag}", error=r["column_error"],
                              wall_s=r["column_wall_s"], extra=dict(extra), **common))
        records.append(Record(
            method=f"coupled/crank-nicolson/centred{tag}", error=r["coupled_error"], wall_s=r["coupled_wall_s"],
            extra={**extra, "ratio_to_column": r["coupled_error"] / r["column_error"], "columns": r["columns"],
                   "max_erosion_minus_uplift_m_per_yr": r["erosion_misfit"]},
            **common))
    return records


#: Set-up of ``exhumation_bookkeeping``.
BOOKKEEPING = {
    "grid_shape": (12, 16),
    "spacing": 500.0,               # m
    "uplift_min": -2.0e-3,          # m/yr at x = 0 (subsidence)
    "uplift_max": 1.5e-3,           # m/yr at the right edge
    "cover": 200.0,                 # m, weak cover over basement
    "dt": 2000.0,                   # yr
    "duration": 300.0e3,            # yr
    "K_sp": 5.0e-5,                 # 1/yr
    "diffusivity": 2.0,             # m^2/yr
}


def run_bookkeeping(rock_transport: str = "interface", *, setup: dict | None = None) -> dict:
    """Run the tilted block of ``exhumation_bookkeeping``.

    Returns
    -------
    dict
        ``error`` (``max |rock__cumulative_exhumation - (sum of U dt - (z - z0))|``,
        m), ``interface_depth_error`` (m, interface transport only, else None),
        ``deposited_nodes`` and ``eroded_nodes`` (counts of core nodes with net
        deposition / erosion), ``sediment_at_surface`` (nodes), ``max_deposition``
        (m) and ``max_exhumation`` (m).
    """
    from litholab.components import LithosphereColumns

    s = {**BOOKKEEPING, **(setup or {})}
    grid = _landscape(s["grid_shape"], s["spacing"], seed=3)
    x = grid.x_of_node
    rate = s["uplift_min"] + (s["uplift_max"] - s["uplift_min"]) * (x - x.min()) / (x.max() - x.min())
    erode = _eroders(grid, s["K_sp"], s["diffusivity"])
    cols = LithosphereColumns(grid, layers=[("weak_cover", s["cover"]), ("basement", None)],
                              rock_transport=rock_transport, rock_uplift_rate=rate, column_depth=10e3,
                              number_of_levels=41, basal_temperature=300.0, markers_per_cell=10,
                              thermal_scheme="crank-nicolson")
    z = grid.at_node["topographic__elevation"]
    z0 = z.copy()
    core = grid.core_nodes
    uplift_sum = np.zeros(grid.number_of_nodes)
    for _ in range(int(round(s["duration"] / s["dt"]))):
        erode(s["dt"])
        cols.run_one_step(s["dt"])
        uplift_sum[core] += rate[core] * s["dt"]
    expected = uplift_sum - (z - z0)
    exhumed = grid.at_node["rock__cumulative_exhumation"]
    interface_error = None
    if rock_transport == "interface":
        tracker = cols.column.interfaces
        deepest = tracker.depth[np.arange(core.size), tracker.count - 1]
        buried = s["cover"] - exhumed[core] > 0.0   # cover still present: its base is the deepest interface
        interface_error = float(np.max(np.abs(deepest[buried] - (s["cover"] - exhumed[core][buried]))))
    sediment = cols.materials.id("sediment")
    return {
        "error": float(np.max(np.abs(exhumed[core] - expected[core]))),
        "interface_depth_error": interface_error,
        "deposited_nodes": int(np.count_nonzero(exhumed[core] < 0.0)),
        "eroded_nodes": int(np.count_nonzero(exhumed[core] > 0.0)),
        "sediment_at_surface": int(np.count_nonzero(grid.at_node["rock_type__id"][core] == sediment)),
        "max_deposition": float(max(0.0, -exhumed[core].min())),
        "max_exhumation": float(exhumed[core].max()),
        "nodes": list(s["grid_shape"]),
    }


def exhumation_bookkeeping(quick: bool) -> list[Record]:
    """Case ``exhumation_bookkeeping``: cumulative exhumation against uplift minus surface change."""
    records = []
    for transport in (("interface",) if quick else ("interface", "markers", "upwind")):
        r, wall = timed(run_bookkeeping, transport)
        extra = {k: r[k] for k in ("interface_depth_error", "deposited_nodes", "eroded_nodes",
                                   "sediment_at_surface", "max_deposition", "max_exhumation")}
        extra = {("interface_depth_error_m" if k == "interface_depth_error" else k): v for k, v in extra.items()}
        records.append(Record(case="exhumation_bookkeeping", group=GROUP, method=f"rock_transport/{transport}",
                              resolution=r["nodes"], metric="max_abs_exhumation_m", value=None, reference=0.0,
                              error=r["error"], wall_s=wall, extra=extra))
    return records


CASES = {
    "steady_uplift_geotherm": steady_uplift_geotherm,
    "exhumation_bookkeeping": exhumation_bookkeeping,
}
