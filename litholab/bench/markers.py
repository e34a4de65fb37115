"""Benchmark group ``markers``: throughput of the marker-in-cell kernels.

On a 200 x 200 grid with 40 random markers per cell (1.6 million markers,
sorted by cell as the generators leave them; 100 x 100 with ``quick``), in
millions of markers per second (``Mmarkers/s``), after a warm-up call that
absorbs JIT compilation, the minimum of several repeats. Each headline record
is what a user gets by default: numba's default thread count, the kernels
choosing serial or parallel by size (``extra.kernel``); ``.../1thread`` is the
same call with numba on one thread (what a busy other core leaves):

* ``grid_to_marker/<family>``: bilinear interpolation, and
  ``grid_to_marker/numpy_reference``, the same gather in plain numpy;
* ``marker_to_grid/<family>/<mean>``: weighted averaging (row bands per chunk);
* ``rk4_step/<velocity scheme>``: one RK4 step through a staggered field;
* ``population/pass``: one population-control pass that refills a hole of
  1 % of the cells (the timing includes copying the swarm, which the pass
  edits in place);
* ``parallel_crossover/<operation>/<path>``: serial against parallel kernels
  from 10^4 to 1.6 x 10^6 markers (``size`` = markers), where the parallel
  path starts to pay on the machine as loaded at the time (each path forced by
  a :class:`~litholab.parallel.ParallelPolicy` passed as ``parallel=``).
"""

from __future__ import annotations

import os

import numba
import numpy as np

from litholab.bench import BenchRecord, time_call
from litholab.grid import StaggeredGrid
from litholab.markers import (
    MarkerSwarm,
    PopulationControl,
    advect_on_grid,
    courant_dt,
    grid_to_markers,
    markers_to_grid,
)
from litholab.markers.locate import parallel_pays
from litholab.parallel import ParallelPolicy
from litholab.verify.advection import rotation_field

GROUP = "markers"
UNIT = "Mmarkers/s"

#: Policies that force the serial and the parallel path of every marker loop.
SERIAL = ParallelPolicy(min_markers=2**62)
PARALLEL = ParallelPolicy(min_markers=0)


def _setup(quick: bool):
    n = 100 if quick else 200
    grid = StaggeredGrid(n, n, width=1.0, height=1.0)
    swarm = MarkerSwarm.random(grid, 40, seed=0)
    return grid, swarm, (3 if quick else 15)


def _record(name, seconds, grid, n_markers, repeats, **extra):
    return BenchRecord(GROUP, name, n_markers / seconds / 1e6, UNIT, n_markers,
                       dict(statistic="min", repeats=repeats, seconds=seconds, grid=[grid.nx, grid.ny],
                            threads=numba.get_num_threads(), load_average_1min=os.getloadavg()[0],
                            kernel="parallel" if parallel_pays(n_markers) else "serial", **extra))


def _timed_records(name, fn, grid, n_markers, repeats, **extra) -> list[BenchRecord]:
    """Records for ``fn`` with numba's default threads and, if that is more than one, one thread.

    On a shared machine the single-thread figure shows what the kernel does
    when the other core is busy.
    """
    out = [_record(name, time_call(fn, repeats=repeats), grid, n_markers, repeats, **extra)]
    threads = numba.get_num_threads()
    if threads > 1:
        numba.set_num_threads(1)
        try:
            out.append(_record(f"{name}/1thread", time_call(fn, repeats=repeats), grid, n_markers, repeats, **extra))
        finally:
            numba.set_num_threads(threads)
    return out


def _numpy_gather(grid, field, x, y):
    """Plain-numpy bilinear gather from the basic nodes (the reference the kernels beat)."""
    t = (x - grid.x0) / grid.dx
    s = (y - grid.y0) / grid.dy
    j = np.clip(t.astype(np.intp), 0, grid.nx - 1)
    i = np.clip(s.astype(np.intp), 0, grid.ny - 1)
    fx, fy = t - j, s - i
    return ((1 - fy) * ((1 - fx) * field[i, j] + fx * field[i, j + 1])
            + fy * ((1 - fx) * field[i + 1, j] + fx * field[i + 1, j + 1]))


def bench_grid_to_marker(quick: bool) -> list[BenchRecord]:
    """Bilinear grid -> marker interpolation from the basic and vx nodes, and the numpy reference."""
    grid, s, repeats = _setup(quick)
    out = []
    for family in ("basic", "vx"):
        X, Y = grid.family(family).meshgrid()
        field = np.sin(3 * X) * np.cos(2 * Y)
        out += _timed_records(f"grid_to_marker/{family}", lambda: grid_to_markers(grid, family, field, s.x, s.y),
                              grid, len(s), repeats)
    X, Y = grid.family("basic").meshgrid()
    field = np.sin(3 * X) * np.cos(2 * Y)
    sec = time_call(lambda: _numpy_gather(grid, field, s.x, s.y), repeats=repeats)
    out.append(_record("grid_to_marker/numpy_reference", sec, grid, len(s), repeats, note="plain numpy, no checks"))
    return out


def bench_marker_to_grid(quick: bool) -> list[BenchRecord]:
    """Marker -> grid weighted averaging (four-cell and one-cell, arithmetic and harmonic)."""
    grid, s, repeats = _setup(quick)
    values = 1e19 + 1e21 * np.random.default_rng(1).random(len(s))
    out = []
    for family, mean, local in (("basic", "arithmetic", False), ("pressure", "harmonic", False),
                                ("basic", "geometric", True)):
        name = f"marker_to_grid/{family}/{mean}" + ("/local" if local else "")
        out += _timed_records(name, lambda: markers_to_grid(grid, family, s.x, s.y, values, mean=mean, local=local),
                              grid, len(s), repeats)
    return out


def bench_rk4_step(quick: bool) -> list[BenchRecord]:
    """One RK4 step through a staggered rotation field, bilinear and conservative velocity."""
    grid, s, repeats = _setup(quick)
    vx, vy = rotation_field(grid)
    inside = np.hypot(s.x - 0.5, s.y - 0.5) < 0.48  # keep every stage inside the box
    x, y = s.x[inside], s.y[inside]
    dt = courant_dt(grid, vx, vy, courant=0.5)
    out = []
    for scheme in ("bilinear", "conservative"):
        out += _timed_records(f"rk4_step/{scheme}",
                              lambda: advect_on_grid(grid, vx, vy, x, y, dt, scheme="rk4", velocity_scheme=scheme),
                              grid, int(x.size), repeats)
    return out


def bench_population(quick: bool) -> list[BenchRecord]:
    """One population-control pass refilling 1 % of the cells (swarm copy included)."""
    grid, s, repeats = _setup(quick)
    s.add_property("temperature", 273.0 + 1000.0 * s.y, units="K", long_name="temperature", new_value="nearest")
    hole = (np.abs(s.x - 0.5) < 0.05) & (np.abs(s.y - 0.5) < 0.05)
    s.remove(hole)
    control = PopulationControl(min_per_cell=5, per_cell=40)

    def one_pass():
        c = MarkerSwarm(s.x.copy(), s.y.copy(), s.material.copy())
        c.add_property("temperature", s["temperature"].copy(), units="K", long_name="temperature",
                       new_value="nearest")
        return control.apply(grid, c)

    counts = one_pass()
    sec = time_call(one_pass, repeats=repeats, warmup=0)
    return [_record("population/pass", sec, grid, len(s), repeats, injected=counts["injected"])]


def bench_parallel_crossover(quick: bool) -> list[BenchRecord]:
    """Serial against parallel grid -> marker and marker -> grid (basic nodes) over swarm sizes."""
    out = []
    for n in ((16, 64) if quick else (16, 32, 64, 128, 200)):
        grid = StaggeredGrid(n, n, width=1.0, height=1.0)
        s = MarkerSwarm.random(grid, 40, seed=0)
        X, Y = grid.family("basic").meshgrid()
        field = np.sin(3 * X) * np.cos(2 * Y)
        values = 1.0 + s.x * s.y
        repeats = 5 if quick else 15
        for path, policy in (("serial", SERIAL), ("parallel", PARALLEL)):
            for op, fn in (("grid_to_marker", lambda: grid_to_markers(grid, "basic", field, s.x, s.y, parallel=policy)),
                           ("marker_to_grid", lambda: markers_to_grid(grid, "basic", s.x, s.y, values,
                                                                      parallel=policy))):
                out.append(_record(f"parallel_crossover/{op}/{path}", time_call(fn, repeats=repeats), grid,
                                   len(s), repeats, path=path))
    return out


BENCHES = {
    "grid_to_marker": bench_grid_to_marker,
    "marker_to_grid": bench_marker_to_grid,
    "rk4_step": bench_rk4_step,
    "population": bench_population,
    "parallel_crossover": bench_parallel_crossover,
}
