"""Marker advection: explicit Euler, midpoint RK2 and classical RK4.

:func:`advect` integrates ``dx/dt = u(x, y, t)`` for any velocity given as a
callable (time-varying allowed); :func:`advect_on_grid` is the fused numba
kernel for a staggered-grid velocity, constant over the step or linear in time
between its start and end fields. The error after a fixed time is of order 1, 2 and 4 in
``dt`` (verified by ``litholab verify advection`` case ``rotation_order``).
:func:`courant_dt` gives the marker time-step limit: markers move at most
``courant`` cells per step.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numba import njit, prange

from ..grid import StaggeredGrid
from ..validation import check_choice, check_finite, check_positive
from .locate import check_field, check_positions, run_prange
from .velocity import VELOCITY_SCHEMES, VelocityField, velocities, velocity_at

#: Names of the integrators and their number of stages.
SCHEMES = {"euler": 1, "rk2": 2, "rk4": 4}


def _check_step(dt, t) -> tuple[float, float]:
    dt = float(check_positive("dt", dt, "s"))
    t = float(check_finite("t", t, "s"))
    return dt, t


def advect(x, y, velocity: Callable, dt: float, *, scheme: str = "rk4", t: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Move points one step through a (possibly time-varying) velocity field.

    Parameters
    ----------
    x, y : array_like
        Positions (m), 1D of equal length, finite.
    velocity : callable
        ``velocity(x, y, t) -> (u, v)`` in m/s, vectorised over arrays.
    dt : float
        Time step (s), > 0.
    scheme : {"euler", "rk2", "rk4"}, optional
        Integrator: explicit Euler, explicit midpoint or classical Runge-Kutta.
    t : float, optional
        Time at the start of the step (s).

    Returns
    -------
    x, y : ndarray
        Positions after the step (m).

    Examples
    --------
    >>> rot = lambda x, y, t: (-y, x)
    >>> x, y = advect([1.0], [0.0], rot, 0.1, scheme="rk4")
    >>> bool(abs(x[0] - np.cos(0.1)) < 1e-7 and abs(y[0] - np.sin(0.1)) < 1e-7)
    True
    """
    check_choice("scheme", scheme, SCHEMES)
    dt, t = _check_step(dt, t)
    x = check_finite("x", x, "m")
    y = check_finite("y", y, "m")
    if x.shape != y.shape:
        raise ValueError(f"x and y must have equal shapes, got {x.shape} and {y.shape}")
    if not callable(velocity):
        raise ValueError(f"velocity must be a callable (x, y, t) -> (u, v), got {type(velocity).__name__}")

    def vel(px, py, pt):
        u, v = velocity(px, py, pt)
        return np.asarray(u, dtype=float), np.asarray(v, dtype=float)

    return _integrate(x, y, vel, dt, scheme, t)


def _integrate(x, y, vel, dt, scheme, t):
    """One step of ``scheme``; ``vel(x, y, t) -> (u, v)`` is evaluated at t, t + dt/2 and t + dt."""
    u1, v1 = vel(x, y, t)
    if scheme == "euler":
        return x + dt * u1, y + dt * v1
    h = 0.5 * dt
    u2, v2 = vel(x + h * u1, y + h * v1, t + h)
    if scheme == "rk2":
        return x + dt * u2, y + dt * v2
    u3, v3 = vel(x + h * u2, y + h * v2, t + h)
    u4, v4 = vel(x + dt * u3, y + dt * v3, t + dt)
    s = dt / 6.0
    return x + s * (u1 + 2 * u2 + 2 * u3 + u4), y + s * (v1 + 2 * v2 + 2 * v3 + v4)


# One kernel per integrator: a run-time stage count inside the parallel loop
# made every scheme several times slower than its velocity evaluations. They
# stay parallel builds (prange over markers) also for small swarms, run on one
# numba thread there (:func:`~litholab.markers.locate.run_prange`): a serial
# build of the RK4 loop measured 80-95 ms for 1.16 million markers, the
# parallel build on one thread 33 ms. Moving the geometry unpacking and the
# velocity call into a shared @njit helper cost 6x (RK4 37 -> 5.9 Mmarkers/s),
# so each kernel keeps its own closure.
@njit(cache=True, parallel=True, error_model="numpy")
def _euler_on_grid(vx, vy, vxp, vyp, a, gx, gy, gp, x, y, dt):
    ax0, adx, anc, ay0, ady, anr = gx
    bx0, bdx, bnc, by0, bdy, bnr = gy
    cx0, cdx, cnc, cy0, cdy, cnr = gp

    def vel(px, py):
        return velocity_at(vx, vy, vxp, vyp, a, ax0, adx, anc, ay0, ady, anr, bx0, bdx, bnc, by0, bdy, bnr,
                           cx0, cdx, cnc, cy0, cdy, cnr, px, py)

    out_x = np.empty(x.size)
    out_y = np.empty(x.size)
    for k in prange(x.size):
        u1, v1 = vel(x[k], y[k])
        out_x[k] = x[k] + dt * u1
        out_y[k] = y[k] + dt * v1
    return out_x, out_y


@njit(cache=True, parallel=True, error_model="numpy")
def _rk2_on_grid(vx, vy, vxp, vyp, a, gx, gy, gp, x, y, dt):
    ax0, adx, anc, ay0, ady, anr = gx
    bx0, bdx, bnc, by0, bdy, bnr = gy
    cx0, cdx, cnc, cy0, cdy, cnr = gp

    def vel(px, py):
        return velocity_at(vx, vy, vxp, vyp, a, ax0, adx, anc, ay0, ady, anr, bx0, bdx, bnc, by0, bdy, bnr,
                           cx0, cdx, cnc, cy0, cdy, cnr, px, py)

    h = 0.5 * dt
    out_x = np.empty(x.size)
    out_y = np.empty(x.size)
    for k in prange(x.size):
        u1, v1 = vel(x[k], y[k])
        u2, v2 = vel(x[k] + h * u1, y[k] + h * v1)
        out_x[k] = x[k] + dt * u2
        out_y[k] = y[k] + dt * v2
    return out_x, out_y


@njit(cache=True, parallel=True, error_model="numpy")
def _rk4_on_grid(vx, vy, vxp, vyp, a, gx, gy, gp, x, y, dt):
    ax0, adx, anc, ay0, ady, anr = gx
    bx0, bdx, bnc, by0, bdy, bnr = gy
    cx0, cdx, cnc, cy0, cdy, cnr = gp

    def vel(px, py):
        return velocity_at(vx, vy, vxp, vyp, a, ax0, adx, anc, ay0, ady, anr, bx0, bdx, bnc, by0, bdy, bnr,
                           cx0, cdx, cnc, cy0, cdy, cnr, px, py)

    h = 0.5 * dt
    out_x = np.empty(x.size)
    out_y = np.empty(x.size)
    for k in prange(x.size):
        px = x[k]
        py = y[k]
        u1, v1 = vel(px, py)
        u2, v2 = vel(px + h * u1, py + h * v1)
        u3, v3 = vel(px + h * u2, py + h * v2)
        u4, v4 = vel(px + dt * u3, py + dt * v3)
        out_x[k] = px + dt / 6.0 * (u1 + 2.0 * u2 + 2.0 * u3 + u4)
        out_y[k] = py + dt / 6.0 * (v1 + 2.0 * v2 + 2.0 * v3 + v4)
    return out_x, out_y


_KERNELS = {"euler": _euler_on_grid, "rk2": _rk2_on_grid, "rk4": _rk4_on_grid}


def _step_on_grid(field: VelocityField, x, y, dt, scheme):
    """One ``scheme`` step of checked positions through a constant field (one thread or all)."""
    return run_prange(_KERNELS[scheme], x.size, *field.args, x, y, dt)


def courant_dt(grid: StaggeredGrid, vx, vy, *, courant: float = 0.5) -> float:
    """Marker time-step limit: markers move at most ``courant`` cells per step.

    ``dt = courant * min(dx / max|vx|, dy / max|vy|)``.

    Parameters
    ----------
    grid : StaggeredGrid
    vx, vy : ndarray
        Staggered velocities (m/s), shapes ``(ny, nx + 1)`` and ``(ny + 1, nx)``.
    courant : float, optional
        Fraction of a cell, in ``(0, 1]`` (default 0.5).

    Returns
    -------
    float
        The time step (s); ``inf`` for a velocity that is zero everywhere.

    Examples
    --------
    >>> g = StaggeredGrid(4, 4, width=1.0, height=1.0)
    >>> courant_dt(g, np.full((4, 5), 2.0), np.zeros((5, 4)), courant=0.5)
    0.0625
    """
    courant = float(check_positive("courant", courant))
    if courant > 1.0:
        raise ValueError(f"courant must be in (0, 1] (cells per step), got {courant!r}")
    vx = check_field(grid, "vx", vx, "vx")
    vy = check_field(grid, "vy", vy, "vy")
    rate = max(np.max(np.abs(vx)) / grid.dx, np.max(np.abs(vy)) / grid.dy)
    return float(courant / rate) if rate > 0 else float("inf")


def advect_on_grid(grid: StaggeredGrid, vx, vy, x, y, dt: float, *, scheme: str = "rk4",
                   velocity_scheme: str = "bilinear", max_courant: float = 1.0,
                   vx_end=None, vy_end=None) -> tuple[np.ndarray, np.ndarray]:
    """Move markers one step through a staggered velocity field.

    The field is ``vx, vy`` over the whole step, or, given ``vx_end, vy_end``
    (the field at the end of the step), linear in time between the two, so
    that the Runge-Kutta stages see the velocity of their own time.

    Parameters
    ----------
    grid : StaggeredGrid
    vx, vy : ndarray
        Staggered velocities (m/s), shapes ``(ny, nx + 1)`` and ``(ny + 1, nx)``.
    x, y : array_like
        Marker coordinates (m), inside the domain.
    dt : float
        Time step (s), > 0 and at most ``max_courant`` cells of displacement.
    scheme : {"euler", "rk2", "rk4"}, optional
        Integrator.
    velocity_scheme : {"bilinear", "conservative"}, optional
        Velocity interpolation (:mod:`litholab.markers.velocity`).
    max_courant : float, optional
        Largest allowed displacement per step, in cells (default 1).
    vx_end, vy_end : ndarray, optional
        Staggered velocities at the end of the step (m/s), both or neither.

    Returns
    -------
    x, y : ndarray
        New positions (m). Markers that left the domain keep their outside
        positions; population control removes them.

    Examples
    --------
    >>> g = StaggeredGrid(4, 4, width=1.0, height=1.0)
    >>> x, y = advect_on_grid(g, np.full((4, 5), 1.0), np.zeros((5, 4)), [0.2], [0.5], 0.1)
    >>> round(float(x[0]), 12), float(y[0])
    (0.3, 0.5)
    """
    check_choice("scheme", scheme, SCHEMES)
    check_choice("velocity_scheme", velocity_scheme, VELOCITY_SCHEMES)
    dt, _ = _check_step(dt, 0.0)
    field = VelocityField(grid, vx, vy, velocity_scheme)
    if (vx_end is None) != (vy_end is None):
        raise ValueError("vx_end and vy_end must be given together (the velocity at the end of the step)")
    end = field if vx_end is None else VelocityField(grid, vx_end, vy_end, velocity_scheme)
    max_cells = float(check_positive("max_courant", max_courant))
    limit = min(courant_dt(grid, f.vx, f.vy, courant=1.0) for f in (field, end)) * max_cells
    if dt > limit:
        raise ValueError(f"dt must be <= {limit:.6g} s (max_courant={max_courant:g} cells per step), got {dt!r}")
    x, y = check_positions(grid, x, y)
    if end is field:
        return _step_on_grid(field, x, y, dt, scheme)
    # Interpolation is linear in the nodal values, so the field at the half step
    # is the average of the start and end fields: evaluate stage by stage.
    half = VelocityField(grid, 0.5 * (field.vx + end.vx), 0.5 * (field.vy + end.vy), velocity_scheme)
    at_time = {0.0: field, 0.5 * dt: half, dt: end}

    def vel(px, py, pt):
        return velocities(at_time[pt], px, py)

    return _integrate(x, y, vel, dt, scheme, 0.0)
