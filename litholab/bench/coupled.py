"""Benchmarks of the Landlab coupling (``litholab bench coupled``).

``step``: on one 100 x 100 raster (500 m spacing, bottom edge open) with 100
levels per column, the time per step of :class:`LithosphereColumns` alone and
of the eroders it serves (``FlowAccumulator`` D8 + ``FastscapeEroder`` +
``LinearDiffuser``), and their ratio (lithosphere / eroders; target <= 1).
Both run on the same evolving landscape (eroders, then columns, per step), so
the columns see realistic, spatially varying exhumation; each is timed
separately after a warm-up step that absorbs numba compilation.
"""

from __future__ import annotations

import os
import time

import numpy as np

from litholab.bench import BenchRecord

os.environ.setdefault("OMP_NUM_THREADS", "1")

GROUP = "coupled"


def _coupled_model(shape, levels, thermal_scheme="crank-nicolson", rock_transport="interface"):
    from landlab import RasterModelGrid
    from landlab.components import FastscapeEroder, FlowAccumulator, LinearDiffuser

    from litholab.components import LithosphereColumns

    grid = RasterModelGrid(shape, xy_spacing=500.0)
    z = grid.add_zeros("topographic__elevation", at="node")
    z += 10.0 * np.random.default_rng(0).random(z.size)
    grid.set_closed_boundaries_at_grid_edges(True, True, True, False)
    columns = LithosphereColumns(grid, layers=[("weak_cover", 300.0), ("basement", None)],
                                 number_of_levels=levels, rock_uplift_rate=1e-3, thermal_scheme=thermal_scheme,
                                 rock_transport=rock_transport)
    flow = FlowAccumulator(grid, flow_director="D8")
    fluvial = FastscapeEroder(grid, K_sp="rock__erodibility", m_sp=0.5, n_sp=1.0)
    hillslope = LinearDiffuser(grid, linear_diffusivity=0.05)

    def erode(dt):
        flow.run_one_step()
        fluvial.run_one_step(dt)
        hillslope.run_one_step(dt)

    return grid, columns, erode


def step_times(shape=(100, 100), levels=100, *, steps=10, dt=1000.0, **kwargs) -> dict:
    """Median per-step wall time (s) of the columns and of the eroders over ``steps`` coupled steps.

    One warm-up step (numba compilation, first allocation) is not timed.
    """
    _, columns, erode = _coupled_model(shape, levels, **kwargs)
    erode(dt)
    columns.run_one_step(dt)
    t_col, t_ero = [], []
    for _ in range(steps):
        t0 = time.perf_counter()
        erode(dt)
        t1 = time.perf_counter()
        columns.run_one_step(dt)
        t2 = time.perf_counter()
        t_ero.append(t1 - t0)
        t_col.append(t2 - t1)
    return {"columns": float(np.median(t_col)), "eroders": float(np.median(t_ero)),
            "columns_min": float(np.min(t_col)), "eroders_min": float(np.min(t_ero)),
            "ncolumns": int(columns.column_nodes.size)}


def step(quick: bool) -> list[BenchRecord]:
    """Per-step time of the component and of the eroders on a 100 x 100 grid, 100 levels, and their ratio."""
    shape, levels = (100, 100), 100
    steps = 10 if quick else 40
    t = step_times(shape, levels, steps=steps)
    extra = {"statistic": "median", "repeats": steps, "warmup": 1, "dt_yr": 1000.0,
             "levels": levels, "columns": t["ncolumns"], "thermal_scheme": "crank-nicolson",
             "rock_transport": "interface"}
    size = list(shape)
    return [
        BenchRecord(GROUP, "step/lithosphere_columns", 1e3 * t["columns"], "ms", size,
                    {**extra, "min_ms": 1e3 * t["columns_min"]}),
        BenchRecord(GROUP, "step/flow+fastscape+diffuser", 1e3 * t["eroders"], "ms", size,
                    {**extra, "min_ms": 1e3 * t["eroders_min"]}),
        BenchRecord(GROUP, "step/lithosphere_over_eroders", t["columns"] / t["eroders"], "ratio", size,
                    {**extra, "target": "<= 1"}),
    ]


BENCHES = {"step": step}
