"""Eulerian foil: first-order upwind (donor-cell) advection, in 2D on the staggered grid and in 1D columns.

A material field ``C`` (a volume fraction, a material indicator or any
scalar) lives on cell centres (the pressure nodes in 2D, the column nodes in
1D); the velocity on the faces between them. One explicit step of the flux form

``C_new = C - dt/dx (F_{j+1/2} - F_{j-1/2}) - dt/dy (G_{i+1/2} - G_{i-1/2})``,

with the face flux ``F = vx C_upwind``, is first order in space and time and
has the numerical diffusivity ``|u| dx / 2 (1 - C)`` (Gerya 2019, ch. 8): the
Eulerian foil of markers, which carry a sharp interface. Stable for
``dt (max|vx| / dx + max|vy| / dy) <= 1``; past it :func:`upwind_step` refuses.

The numerics are written once: :func:`donor_flux` (the flux through one face)
and :func:`donor_cell_change` (one axis of a cell's update). :func:`upwind_step`
applies them along both axes of a 2D field; :func:`donor_cell_columns` along a
batch of 1D columns with a uniform velocity per column, the kernel of the
column's ``upwind`` rock-type transport
(:func:`litholab.column.transport.upwind_fractions`).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .grid import StaggeredGrid
from .markers.locate import check_field
from .validation import check_finite, check_positive


@njit(cache=True, inline="always", error_model="numpy")
def donor_flux(velocity, minus, plus):
    """Donor-cell flux through a face: ``velocity`` times the value on its upstream side.

    ``velocity`` is positive toward increasing index; ``minus`` and ``plus``
    are the values on the face's lower- and higher-index sides (any units
    times m/s).
    """
    return velocity * minus if velocity > 0.0 else velocity * plus


@njit(cache=True, inline="always", error_model="numpy")
def donor_cell_change(centre, minus, plus, velocity_minus, velocity_plus, ratio):
    """What one axis subtracts from a cell in one step: ``ratio (F_{k+1/2} - F_{k-1/2})``.

    ``centre``, ``minus``, ``plus``: the cell's value and its neighbours' along
    the axis (or the boundary's ghost values); ``velocity_minus``,
    ``velocity_plus``: the velocities on its two faces (m/s, positive toward
    increasing index); ``ratio = dt / dx`` (s/m).
    """
    return ratio * (donor_flux(velocity_plus, centre, plus) - donor_flux(velocity_minus, minus, centre))


@njit(cache=True, error_model="numpy")
def _donor_cell_2d(c, vx, vy, ratio_x, ratio_y, ghost, has_ghost, out):
    """One donor-cell step of the cell-centred ``c`` (ny, nx) into ``out``; ghost value at inflow boundaries."""
    ny, nx = c.shape
    for i in range(ny):
        for j in range(nx):
            centre = c[i, j]
            edge = ghost if has_ghost else centre
            west = c[i, j - 1] if j > 0 else edge
            east = c[i, j + 1] if j < nx - 1 else edge
            south = c[i - 1, j] if i > 0 else edge
            north = c[i + 1, j] if i < ny - 1 else edge
            out[i, j] = (centre - donor_cell_change(centre, west, east, vx[i, j], vx[i, j + 1], ratio_x)
                         - donor_cell_change(centre, south, north, vy[i, j], vy[i + 1, j], ratio_y))


@njit(cache=True, error_model="numpy")
def donor_cell_columns(field, velocity, ratio, ghost_minus, ghost_plus):
    """One donor-cell step of a batch of 1D fields along their last axis, in place (numba).

    Parameters
    ----------
    field : ndarray, shape (ncol, nvar, n)
        ``nvar`` cell-centred fields of every column (any units), updated in place.
    velocity : ndarray, shape (ncol,)
        Velocity of each column (m/s), uniform along it, positive toward
        increasing index.
    ratio : float
        ``dt / dx`` (s/m); stable for ``|velocity| ratio <= 1`` (not checked).
    ghost_minus, ghost_plus : ndarray, shape (ncol, nvar)
        Values carried in through the face before index 0 and after index
        ``n - 1`` where the velocity points inward (ignored at an outflow).
    """
    ncol, nvar, n = field.shape
    for j in range(ncol):
        w = velocity[j]
        for m in range(nvar):
            minus = ghost_minus[j, m]   # the old value of the cell before k
            for k in range(n - 1):
                centre = field[j, m, k]
                field[j, m, k] = centre - donor_cell_change(centre, minus, field[j, m, k + 1], w, w, ratio)
                minus = centre
            centre = field[j, m, n - 1]
            field[j, m, n - 1] = centre - donor_cell_change(centre, minus, ghost_plus[j, m], w, w, ratio)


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
    out = np.empty_like(c)
    _donor_cell_2d(c, vx, vy, dt / grid.dx, dt / grid.dy, 0.0 if inflow_value is None else inflow_value,
                   inflow_value is not None, out)
    return out
