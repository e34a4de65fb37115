"""Verification group ``advection``: markers against references and against upwind FD.

Cases (``CASES``; each returns shared-format :class:`~litholab.verify.report.Record` s):

``zalesak_disk``
    Zalesak's slotted disk (unit square, centre (0.5, 0.75), radius 0.15, slot
    0.05 wide and 0.25 deep) after one revolution of rigid rotation about the
    centre of the box, sampled on the staggered grid. Markers (RK4, material
    read from the nearest marker) against donor-cell upwind FD of the cell
    volume fraction (material where the bilinear fraction exceeds 1/2). Metric
    ``misclassified_area``: area (fraction of the unit square) where the
    material differs from the exact disk, on a fine sampling lattice.
``rotation_order``
    Return-to-start error of markers after one revolution of solid-body
    rotation given analytically (isolating the integrator), for Euler, RK2 and
    RK4 at several step counts: orders 1, 2 and 4.
``clustering``
    Markers through a divergence-free *discrete* cellular flow on the staggered
    grid (a stream function of random sine modes up to wavelength 4 cells,
    differenced onto the vx and vy nodes, so the discrete divergence is zero
    to round-off) for many steps without population control; empty cells and
    min/max markers per cell, bilinear against conservative interpolation.
``inflow``
    Material entering through the left side of a box in a uniform flow for many
    cell widths, with population control and an :class:`~litholab.markers.Inflow`
    boundary: the per-cell minimum over the run, the front position against
    ``u t`` and markers of the wrong material or temperature.
"""

from __future__ import annotations

import numpy as np

from litholab.eulerian import upwind_dt_limit, upwind_step
from litholab.grid import StaggeredGrid
from litholab.markers import (
    Inflow,
    MarkerSwarm,
    PopulationControl,
    advect,
    advect_on_grid,
    courant_dt,
    grid_to_markers,
    markers_per_cell,
    nearest_marker,
)
from litholab.verify.report import Record, fill_orders, timed

GROUP = "advection"

# --------------------------------------------------------------------------- geometry


def slotted_disk(x, y) -> np.ndarray:
    """Indicator (bool) of Zalesak's slotted disk at points ``x, y`` (unit square)."""
    x = np.asarray(x)
    y = np.asarray(y)
    disk = (x - 0.5) ** 2 + (y - 0.75) ** 2 <= 0.15 ** 2
    slot = (np.abs(x - 0.5) <= 0.025) & (y <= 0.75 - 0.15 + 0.25)
    return disk & ~slot


def rotation_field(grid: StaggeredGrid, omega: float = 2 * np.pi) -> tuple[np.ndarray, np.ndarray]:
    """Rigid rotation about the box centre (rad/s), sampled on the vx and vy nodes (m/s)."""
    xc, yc = grid.x0 + 0.5 * grid.width, grid.y0 + 0.5 * grid.height
    _, Yx = grid.family("vx").meshgrid()
    Xy, _ = grid.family("vy").meshgrid()
    return -omega * (Yx - yc), omega * (Xy - xc)


def cellular_flow(grid: StaggeredGrid, *, seed: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """Divergence-free discrete flow: random sine modes of a stream function, differenced.

    ``psi = sum a_ml sin(m pi x / W) sin(l pi y / H)`` for ``m, l <= n / 2``
    (wavelengths down to 4 cells) with normal random ``a_ml / sqrt(m^2 + l^2)``,
    taken at the basic nodes; ``vx = dpsi/dy`` on the vx nodes and
    ``vy = -dpsi/dx`` on the vy nodes, so every cell's discrete divergence
    vanishes and the walls are impermeable (m/s for psi in m^2/s).
    """
    X, Y = grid.family("basic").meshgrid()
    X = (X - grid.x0) / grid.width
    Y = (Y - grid.y0) / grid.height
    rng = np.random.default_rng(seed)
    psi = np.zeros_like(X)
    for m in range(1, grid.nx // 2 + 1):
        for n in range(1, grid.ny // 2 + 1):
            psi += rng.standard_normal() / np.hypot(m, n) * np.sin(m * np.pi * X) * np.sin(n * np.pi * Y)
    return np.diff(psi, axis=0) / grid.dy, -np.diff(psi, axis=1) / grid.dx


def _sample_lattice(m: int) -> tuple[np.ndarray, np.ndarray]:
    """Centres of an ``m x m`` lattice on the unit square."""
    s = (np.arange(m) + 0.5) / m
    X, Y = np.meshgrid(s, s)
    return X.ravel(), Y.ravel()


def _steps(t_end: float, dt_max: float) -> tuple[int, float]:
    n = int(np.ceil(t_end / dt_max))
    return n, t_end / n


# --------------------------------------------------------------------------- zalesak


def _zalesak_markers(grid, vx, vy, n_steps, dt, per_cell):
    swarm = MarkerSwarm.regular(grid, per_cell, seed=3)
    swarm.material = slotted_disk(swarm.x, swarm.y).astype(np.int32)
    x, y, mat = swarm.x, swarm.y, swarm.material
    for _ in range(n_steps):
        x, y = advect_on_grid(grid, vx, vy, x, y, dt, scheme="rk4")
        inside = grid.contains(x, y)  # the corners of the box rotate out through the walls
        x, y, mat = x[inside], y[inside], mat[inside]
    return x, y, mat


def _zalesak_upwind(grid, vx, vy, n_steps, dt, sub=4):
    # initial volume fraction of each cell from sub x sub samples
    xs = grid.x0 + grid.dx * (np.arange(grid.nx * sub) + 0.5) / sub
    ys = grid.y0 + grid.dy * (np.arange(grid.ny * sub) + 0.5) / sub
    X, Y = np.meshgrid(xs, ys)
    c = slotted_disk(X, Y).reshape(grid.ny, sub, grid.nx, sub).mean(axis=(1, 3))
    for _ in range(n_steps):
        c = upwind_step(grid, c, vx, vy, dt, inflow_value=0.0)
    return c


def zalesak_disk(quick: bool) -> list[Record]:
    """Misclassified area of the slotted disk after one revolution: markers vs upwind FD."""
    sizes = (32, 64) if quick else (32, 64, 128)
    per_cell = 16 if quick else 25
    sx, sy = _sample_lattice(400 if quick else 800)
    exact = slotted_disk(sx, sy)
    records = []
    for n in sizes:
        grid = StaggeredGrid(n, n, 1.0, 1.0)
        vx, vy = rotation_field(grid)
        n_steps, dt = _steps(1.0, 0.5 * upwind_dt_limit(grid, vx, vy))
        (x, y, mat), wall_m = timed(_zalesak_markers, grid, vx, vy, n_steps, dt, per_cell)
        err_m = float(np.mean(mat[nearest_marker(grid, x, y, sx, sy)].astype(bool) != exact))
        c, wall_u = timed(_zalesak_upwind, grid, vx, vy, n_steps, dt)
        err_u = float(np.mean((grid_to_markers(grid, "pressure", c, sx, sy) > 0.5) != exact))
        common = dict(steps=n_steps, dt=dt, disk_area=float(exact.mean()), h=grid.dx)
        records.append(Record("zalesak_disk", GROUP, "markers/rk4", [n, n], "misclassified_area", err_m, 0.0, err_m,
                              wall_m, extra=dict(common, markers=int(x.size), per_cell=per_cell,
                                                 ratio_to_upwind=err_m / err_u if err_u > 0 else None)))
        records.append(Record("zalesak_disk", GROUP, "upwind", [n, n], "misclassified_area", err_u, 0.0, err_u,
                              wall_u, extra=dict(common, mass_error=float(c.sum() * grid.dx * grid.dy - exact.mean()))))
    return fill_orders(records)


# --------------------------------------------------------------------------- rotation order


def rotation_order(quick: bool) -> list[Record]:
    """Return-to-start error after one revolution of analytic rigid rotation."""
    steps = (50, 100, 200, 400) if quick else (50, 100, 200, 400, 800)
    omega = 2 * np.pi
    theta = np.linspace(0.0, 2 * np.pi, 64, endpoint=False)
    x0 = 0.5 + 0.25 * np.cos(theta)
    y0 = 0.5 + 0.25 * np.sin(theta)

    def velocity(x, y, t):
        return -omega * (y - 0.5), omega * (x - 0.5)

    def revolve(scheme, n):
        x, y, dt = x0, y0, 1.0 / n
        for k in range(n):
            x, y = advect(x, y, velocity, dt, scheme=scheme, t=k * dt)
        return x, y

    records = []
    for scheme in ("euler", "rk2", "rk4"):
        for n in steps:
            (x, y), wall = timed(revolve, scheme, n)
            err = float(np.max(np.hypot(x - x0, y - y0)))
            records.append(Record("rotation_order", GROUP, f"markers/{scheme}", n, "max_return_distance", err, 0.0,
                                  err, wall, extra=dict(h=1.0 / n, dt=1.0 / n, radius=0.25)))
    return fill_orders(records)


# --------------------------------------------------------------------------- clustering


def clustering(quick: bool) -> list[Record]:
    """Empty cells after many steps through a discrete cellular flow (no population control)."""
    sizes = (32,) if quick else (32, 64)
    n_steps = 1000
    records = []
    for n in sizes:
        grid = StaggeredGrid(n, n, 1.0, 1.0)
        vx, vy = cellular_flow(grid)
        dt = courant_dt(grid, vx, vy, courant=0.5)
        for scheme in ("bilinear", "conservative"):
            def run():
                s = MarkerSwarm.regular(grid, 16, seed=5)
                x, y, lost = s.x, s.y, 0
                for _ in range(n_steps):
                    x, y = advect_on_grid(grid, vx, vy, x, y, dt, scheme="rk4", velocity_scheme=scheme)
                    inside = grid.contains(x, y)
                    if not inside.all():
                        lost += int(np.count_nonzero(~inside))
                        x, y = x[inside], y[inside]
                return markers_per_cell(grid, x, y), lost

            (counts, lost), wall = timed(run)
            empty = int(np.count_nonzero(counts == 0))
            records.append(Record("clustering", GROUP, f"markers/rk4/{scheme}", [n, n], "empty_cells", empty, 0.0,
                                  float(empty), wall,
                                  extra=dict(empty_cells=empty, min_per_cell=int(counts.min()),
                                             max_per_cell=int(counts.max()), initial_per_cell=16,
                                             steps=n_steps, courant=0.5, markers_lost=lost),
                                  order=float("nan")))  # a count, not a convergent error: no order (null)
    return records


# --------------------------------------------------------------------------- inflow


def inflow(quick: bool) -> list[Record]:
    """Material entering through the left side of a box in uniform flow."""
    sizes = ((40, 20),) if quick else ((40, 20), (80, 40))
    records = []
    for nx, ny in sizes:
        grid = StaggeredGrid(nx, ny, 2.0, 1.0)
        speed = 1.0  # m/s to the right
        vx = np.full(grid.shape("vx"), speed)
        vy = np.zeros(grid.shape("vy"))
        travel = 0.5 * grid.width  # nx / 2 cell widths
        n_steps, dt = _steps(travel / speed, courant_dt(grid, vx, vy, courant=0.4))
        control = PopulationControl(min_per_cell=5, per_cell=16,
                                    inflow=[Inflow("left", material=2, values={"temperature": 273.0})], seed=7)

        def run():
            s = MarkerSwarm.regular(grid, 16, seed=9, material=1)
            s.add_property("temperature", 1300.0, units="K", long_name="temperature", new_value="nearest")
            lowest, highest, before = np.inf, 0, np.inf
            for _ in range(n_steps):
                s.x, s.y = advect_on_grid(grid, vx, vy, s.x, s.y, dt, scheme="rk4")
                inside = grid.contains(s.x, s.y)
                before = min(before, markers_per_cell(grid, s.x[inside], s.y[inside]).min())
                control.apply(grid, s)
                counts = markers_per_cell(grid, s.x, s.y)
                lowest, highest = min(lowest, counts.min()), max(highest, counts.max())
            return s, int(lowest), int(highest), int(before)

        (s, lowest, highest, before), wall = timed(run)
        front = speed * n_steps * dt
        # front: where the column-mean fraction of entering material crosses 1/2
        frac = _column_fraction(grid, s.x, s.y, s.material == 2)
        xc = grid.x_centres
        k = int(np.argmax(frac < 0.5))
        measured = float(np.interp(0.5, [frac[k], frac[k - 1]], [xc[k], xc[k - 1]])) if k > 0 else float(xc[0])
        far_behind = s.x < front - grid.dx
        far_ahead = s.x > front + grid.dx
        wrong = int(np.count_nonzero(far_behind & (s.material != 2)) + np.count_nonzero(far_ahead & (s.material != 1)))
        t_wrong = int(np.count_nonzero((s.material == 2) & (s["temperature"] != 273.0))
                      + np.count_nonzero((s.material == 1) & (s["temperature"] != 1300.0)))
        records.append(Record("inflow", GROUP, "markers/rk4/population", [nx, ny], "front_position_m", measured, front,
                              abs(measured - front), wall,
                              extra=dict(min_per_cell=lowest, max_per_cell=highest, required_min=control.min_per_cell,
                                         min_per_cell_before_population=before,
                                         travel_cells=front / grid.dx, wrong_material_beyond_one_cell=wrong,
                                         wrong_temperature=t_wrong, markers=len(s), h=grid.dx)))
    return records


def _column_fraction(grid, x, y, flag):
    ix = np.clip(((x - grid.x0) / grid.dx).astype(int), 0, grid.nx - 1)
    total = np.bincount(ix, minlength=grid.nx)
    hit = np.bincount(ix, weights=flag.astype(float), minlength=grid.nx)
    return hit / np.maximum(total, 1)


CASES = {
    "zalesak_disk": zalesak_disk,
    "rotation_order": rotation_order,
    "clustering": clustering,
    "inflow": inflow,
}
