"""Eulerian foil: first-order upwind (donor-cell) advection on the staggered grid.

A material field ``C`` (a volume fraction, a material indicator or any
scalar) lives on the pressure nodes (cell centres); the velocity on the vx and
vy faces. One explicit step of the flux form

``C_new = C - dt/dx (F_{j+1/2} - F_{j-1/2}) - dt/dy (G_{i+1/2} - G_{i-1/2})``,

with the face flux ``F = vx C_upwind``, is first order in space and time and
has the numerical diffusivity ``|u| dx / 2 (1 - C)``: the lecture's foil for
markers, which carry a sharp interface. Stable for
``dt (max|vx| / dx + max|vy| / dy) <= 1``; past it :func:`upwind_step` refuses.
"""

from __future__ import annotations

import numpy as np

from .grid import StaggeredGrid
from .markers.locate import check_field
from .validation import check_finite, check_positive


def upwind_dt_limit(grid: StaggeredGrid, vx, vy) -> float:
    """Largest stable time step of :func:`upwind_step` (s); inf for zero velocity.

    Examples
    --------
    >>> g = StaggeredGrid(4, 4, width=1.0, height=1.0)
    >>> upwind_dt_limit(g, np.full((4, 5), 1.0), np.full((5, 4), 1.0))
    0.125
    """
    vx = check_field(grid, "vx", vx, "vx")
    vy = check_field(grid, "vy", vy, "vy")
    rate = np.max(np.abs(vx)) / grid.dx + np.max(np.abs(vy)) / grid.dy
    return float(1.0 / rate) if rate > 0 else float("inf")


def upwind_step(grid: StaggeredGrid, field, vx, vy, dt: float, *, inflow_value: float | None = None) -> np.ndarray:
    """Advance a cell-centred field one donor-cell upwind step.

    Parameters
    ----------
    grid : StaggeredGrid
    field : ndarray
        Values on the pressure nodes, shape ``(ny, nx)`` (any units).
    vx, vy : ndarray
        Staggered velocities (m/s), shapes ``(ny, nx + 1)`` and ``(ny + 1, nx)``.
    dt : float
        Time step (s), > 0 and within :func:`upwind_dt_limit`.
    inflow_value : float, optional
        Value carried in where the boundary velocity points inward; default
        None takes the adjacent cell's value (zero gradient).

    Returns
    -------
    ndarray
        The field after the step, shape ``(ny, nx)``.

    Examples
    --------
    A step moves one cell per step at Courant number 1, exactly:

    >>> g = StaggeredGrid(4, 2, width=4.0, height=2.0)
    >>> c = np.array([[1.0, 0, 0, 0], [1.0, 0, 0, 0]])
    >>> upwind_step(g, c, np.ones((2, 5)), np.zeros((3, 4)), 1.0, inflow_value=0.0)
    array([[0., 1., 0., 0.],
           [0., 1., 0., 0.]])
    """
    c = check_field(grid, "pressure", field, "field")
    vx = check_field(grid, "vx", vx, "vx")
    vy = check_field(grid, "vy", vy, "vy")
    dt = float(check_positive("dt", dt, "s"))
    limit = upwind_dt_limit(grid, vx, vy)
    if dt > limit * (1.0 + 1e-12):
        raise ValueError(f"dt must be <= {limit:.6g} s for stable upwind advection "
                         f"(dt (max|vx|/dx + max|vy|/dy) <= 1), got {dt!r}")
    if inflow_value is not None:
        inflow_value = float(check_finite("inflow_value", inflow_value))
    # upwind values on the faces, boundary faces from the ghost (inflow) value
    left = np.concatenate([c[:, :1] if inflow_value is None else np.full((grid.ny, 1), inflow_value), c], axis=1)
    right = np.concatenate([c, c[:, -1:] if inflow_value is None else np.full((grid.ny, 1), inflow_value)], axis=1)
    below = np.concatenate([c[:1, :] if inflow_value is None else np.full((1, grid.nx), inflow_value), c], axis=0)
    above = np.concatenate([c, c[-1:, :] if inflow_value is None else np.full((1, grid.nx), inflow_value)], axis=0)
    fx = np.where(vx > 0, vx * left, vx * right)
    fy = np.where(vy > 0, vy * below, vy * above)
    return c - dt / grid.dx * (fx[:, 1:] - fx[:, :-1]) - dt / grid.dy * (fy[1:, :] - fy[:-1, :])
