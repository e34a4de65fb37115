"""Benchmarks of the Landlab coupling (``litholab bench coupled``).

``step``: on one 100 x 100 raster (500 m spacing, bottom edge open) with 100
levels per column, the time per step of :class:`LithosphereColumns` alone and
of the eroders it serves (``FlowAccumulator`` D8 + ``FastscapeEroder`` +
``LinearDiffuser``), and their ratio (lithosphere / eroders; target <= 1):
once with the columns advanced at every step (the default) and once
multi-rate (``thermal_timestep`` = 20 landscape steps, cost amortised over
all steps). Each run couples both on the same evolving landscape (eroders,
then columns, per step), so the columns see realistic, spatially varying
exhumation; each is timed separately after a warm-up step that absorbs numba
compilation. The component runs on one numba thread (its default, like the
eroders); a third run, last, gives it numba's whole pool (``threads=None``)
to show whether parallel kernels pay beside single-threaded eroders. Each
ratio uses the eroders' time of its own run. Landlab's OpenMP kernels run with
the thread count the command line sets (one unless the user chose otherwise);
this module sets nothing.
"""

from __future__ import annotations

import time

import numpy as np

from litholab.bench import BenchRecord

GROUP = "coupled"


def _coupled_model(shape, levels, **options):
    from landlab import RasterModelGrid
    from landlab.components import FastscapeEroder, FlowAccumulator, LinearDiffuser

    from litholab.components import LithosphereColumns

    grid = RasterModelGrid(shape, xy_spacing=500.0)
    z = grid.add_zeros("topographic__elevation", at="node")
    z += 10.0 * np.random.default_rng(0).random(z.size)
    grid.set_closed_boundaries_at_grid_edges(True, True, True, False)
    columns = LithosphereColumns(grid, layers=[("weak_cover", 300.0), ("basement", None)], number_of_levels=levels,
                                 rock_uplift_rate=1e-3, thermal_scheme="crank-nicolson", **options)
    flow = FlowAccumulator(grid, flow_director="D8")
    fluvial = FastscapeEroder(grid, K_sp="rock__erodibility", m_sp=0.5, n_sp=1.0)
    hillslope = LinearDiffuser(grid, linear_diffusivity=0.05)

    def erode(dt):
        flow.run_one_step()
        fluvial.run_one_step(dt)
        hillslope.run_one_step(dt)

    return grid, columns, erode


def step_times(shape=(100, 100), levels=100, *, steps=10, dt=1000.0, **options) -> dict:
    """Mean per-step wall time (s) of the columns and of the eroders over ``steps`` coupled steps.

    The mean (not the median) so that a multi-rate run (``thermal_timestep``)
    is charged its occasional column advances in full. One warm-up step (numba
    compilation, first allocation) is not timed. ``options`` go to
    :class:`LithosphereColumns`.
    """
    _, columns, erode = _coupled_model(shape, levels, **options)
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
    return {"columns": float(np.mean(t_col)), "eroders": float(np.mean(t_ero)),
            "columns_min": float(np.min(t_col)), "eroders_min": float(np.min(t_ero)),
            "ncolumns": int(columns.column_nodes.size)}


#: Thermal time step of the multi-rate variant (yr), 20 landscape steps of 1 kyr.
MULTIRATE_TIMESTEP = 20.0e3


def step(quick: bool) -> list[BenchRecord]:
    """Per-step time of the component and of the eroders on a 100 x 100 grid, 100 levels, and their ratio.

    Three configurations of the component, each in its own coupled run: the
    columns advanced at every call on one thread (the default), multi-rate
    (``thermal_timestep`` = 20 kyr, i.e. every 20th call, amortised over all
    calls), and every call on numba's whole thread pool. Each ratio divides by the
    eroders' time of its own run (``extra["eroders_ms"]``): beside the parallel
    component the eroders may run slower (busy worker threads). The eroders'
    record is that of the default run.
    """
    import numba

    shape, levels, dt = (100, 100), 100, 1000.0
    n_every, n_multi = (10, 40) if quick else (40, 100)
    pool = numba.config.NUMBA_NUM_THREADS
    base = {"statistic": "mean", "warmup": 1, "dt_yr": dt, "levels": levels, "thermal_scheme": "crank-nicolson",
            "rock_transport": "interface", "threads": 1}
    tag = f"thermal_timestep={MULTIRATE_TIMESTEP / 1e3:g}kyr"
    runs = [("", n_every, {}, {}),
            (f"/{tag}", n_multi, {"thermal_timestep": MULTIRATE_TIMESTEP}, {"thermal_timestep_yr": MULTIRATE_TIMESTEP})]
    if pool > 1:   # last: its worker threads (kept busy after each parallel step) may slow what runs after it
        runs.append((f"/threads={pool}", n_every, {"threads": None}, {"threads": pool}))
    size = list(shape)
    timed, ratios = [], []
    for suffix, steps, options, extra in runs:
        t = step_times(shape, levels, steps=steps, dt=dt, **options)
        info = {**base, **extra, "columns": t["ncolumns"], "repeats": steps, "eroders_ms": 1e3 * t["eroders"]}
        timed.append(BenchRecord(GROUP, f"step/lithosphere_columns{suffix}", 1e3 * t["columns"], "ms", size,
                                 {**info, "min_ms": 1e3 * t["columns_min"]}))
        ratios.append(BenchRecord(GROUP, f"step/lithosphere_over_eroders{suffix}", t["columns"] / t["eroders"], "ratio",
                                  size, {**info, "target": "<= 1"}))
        if not suffix:
            eroders = BenchRecord(GROUP, "step/flow+fastscape+diffuser", 1e3 * t["eroders"], "ms", size,
                                  {**info, "min_ms": 1e3 * t["eroders_min"]})
    return timed + [eroders] + ratios


BENCHES = {"step": step}
