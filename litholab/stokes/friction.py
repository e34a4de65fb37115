"""Coulomb friction on a side of the box (``Side(kind="friction")``).

A friction side is impermeable (its normal velocity prescribed) and lets the
material slide along it where the shear stress reaches the wall's strength::

    tau_w = cohesion + tan(friction_angle) sigma_n,

with ``sigma_n = P - 2 eta e_nn`` the compressive normal stress on the wall
(Pa, clipped at 0): the frictional base of a sandbox or the basal detachment
of Dahlen's critical wedge. The law is nonlinear; it enters the linear Stokes
system as a drag ``tau = beta (v_t - v_wall)`` on the tangential nodes next to
the wall, with::

    beta = tau_w / max(|v_t - v_wall|, v_min)

evaluated from an iterate (:func:`friction_drag`) and damped
(:func:`relaxed_drag`), so that Picard iterations
(:class:`litholab.model.StokesFlow`) converge to a wall that slides at the
shear stress ``tau_w`` or sticks (slips slower than ``v_min``) below it. The
slip ``v_t`` on the wall and the normal stress are extrapolated linearly to
the wall from the two rows of nodes next to it. The assembly puts the drag in
series with the half cell between the wall and the first nodes
(:mod:`litholab.stokes.assembly`), so a sticking wall is a no-slip wall.
"""

from __future__ import annotations

import math

import numpy as np

from ..grid import StaggeredGrid
from .boundary import SIDES, BoundaryConditions, _broadcast

#: Weight of the new drag in each Picard update, ``beta_k = (1 - w) beta_(k-1) + w beta(iterate_k)``: the normal
#: stress depends on the flow, and the undamped update can cycle between two states.
DRAG_RELAXATION = 0.5

#: Regularisation slip speed of a friction side without ``min_slip_velocity``, relative to the largest velocity.
RELATIVE_MIN_SLIP = 1e-4


def _side_rows(side: str, vx, vy, pressure, eta_pressure, dx, dy):
    """Tangential velocity on ``side`` and the normal stress (Pa) of the two rows of cells along it.

    Returns ``(v_t, sigma_0, sigma_1)``: ``v_t`` on the side's tangential
    nodes (``nx + 1`` or ``ny + 1``; the end values are the corner nodes'),
    extrapolated to the wall from the two rows of nodes inside it;
    ``sigma_0`` of the cells touching the side and ``sigma_1`` of the next row.
    """
    if side in ("bottom", "top"):
        e_nn = np.diff(vy, axis=0) / dy            # (ny, nx), e_yy at the cell centres
        rows = (0, 1) if side == "bottom" else (-1, -2)
        v_t = 1.5 * vx[rows[0], :] - 0.5 * vx[rows[1], :]
        s0, s1 = (pressure[r, :] - 2.0 * eta_pressure[r, :] * e_nn[r, :] for r in rows)
    else:
        e_nn = np.diff(vx, axis=1) / dx            # (ny, nx), e_xx at the cell centres
        cols = (0, 1) if side == "left" else (-1, -2)
        v_t = 1.5 * vy[:, cols[0]] - 0.5 * vy[:, cols[1]]
        s0, s1 = (pressure[:, c] - 2.0 * eta_pressure[:, c] * e_nn[:, c] for c in cols)
    return v_t, s0, s1


def wall_strength(side, sigma_n: np.ndarray) -> np.ndarray:
    """Shear strength ``cohesion + tan(friction_angle) max(sigma_n, 0)`` of a friction side (Pa).

    Parameters
    ----------
    side : Side
        A friction side.
    sigma_n : ndarray
        Compressive normal stress on the wall (Pa).

    Examples
    --------
    >>> from litholab.stokes import Side
    >>> float(wall_strength(Side("friction", friction_angle=45.0, cohesion=1.0), np.array(2.0)))
    3.0
    """
    return side.cohesion + math.tan(math.radians(side.friction_angle)) * np.maximum(sigma_n, 0.0)


def friction_drag(grid: StaggeredGrid, bc: BoundaryConditions, vx, vy, pressure, eta_pressure) -> dict:
    """Drag coefficients of ``bc``'s friction sides from a flow iterate.

    Parameters
    ----------
    grid : StaggeredGrid
    bc : BoundaryConditions
        The friction sides (:attr:`BoundaryConditions.friction_sides`) get a drag.
    vx : ndarray (ny, nx + 1)
        x-velocity of the iterate (m/s).
    vy : ndarray (ny + 1, nx)
        y-velocity of the iterate (m/s).
    pressure : ndarray (ny, nx)
        Pressure of the iterate (Pa).
    eta_pressure : ndarray (ny, nx)
        Normal viscosity at the cell centres (Pa s), for ``sigma_n = P - 2 eta e_nn``.

    Returns
    -------
    dict
        ``{side: beta}``, ``beta`` (Pa s/m) on the side's tangential nodes
        (the module docstring); the corner nodes' values are not used.

    Examples
    --------
    A resting layer with a hydrostatic pressure of 100 Pa at the base and a
    sliding speed of 2 m/s over a 45-degree wall: the drag is 100 / 2.

    >>> from litholab.stokes import Side
    >>> g = StaggeredGrid(2, 2, 2.0, 2.0)
    >>> bc = BoundaryConditions(bottom=Side("friction", friction_angle=45.0))
    >>> p = np.array([[75.0, 75.0], [25.0, 25.0]])
    >>> vx = np.full((2, 3), 2.0)
    >>> friction_drag(g, bc, vx, np.zeros((3, 2)), p, np.ones((2, 2)))["bottom"]
    array([50., 50., 50.])
    """
    out = {}
    scale = max(float(np.abs(vx).max(initial=0.0)), float(np.abs(vy).max(initial=0.0)), _boundary_speed(bc))
    for name in bc.friction_sides:
        side = getattr(bc, name)
        v_t, s0, s1 = _side_rows(name, vx, vy, pressure, eta_pressure, grid.dx, grid.dy)
        wall = 1.5 * s0 - 0.5 * s1                 # linear extrapolation from the cell centres to the wall
        sigma = np.empty(v_t.size)
        sigma[1:-1] = 0.5 * (wall[1:] + wall[:-1])
        sigma[0], sigma[-1] = wall[0], wall[-1]
        v_wall = _broadcast(f"{name}.tangential_velocity", side.tangential_velocity, v_t.size)
        v_min = side.min_slip_velocity if side.min_slip_velocity is not None else RELATIVE_MIN_SLIP * scale
        v_min = v_min if v_min > 0 else 1.0        # nothing moves or drives: any finite drag starts the iterations
        out[name] = wall_strength(side, sigma) / np.maximum(np.abs(v_t - v_wall), v_min)
    return out


def _boundary_speed(bc: BoundaryConditions) -> float:
    """Largest prescribed normal or tangential velocity on the sides of ``bc`` (m/s)."""
    return max(float(np.max(np.abs(np.asarray(v, dtype=float)), initial=0.0))
               for s in SIDES for v in (getattr(bc, s).normal_velocity, getattr(bc, s).tangential_velocity))


def relaxed_drag(previous: dict, candidate: dict, weight: float = DRAG_RELAXATION) -> dict:
    """The Picard update of the drag, ``(1 - weight) previous + weight candidate`` per side (Pa s/m).

    The fixed points are those of the undamped update; the damping stops the
    period-two cycles the undamped one falls into when the viscous normal
    stress on the wall is of the order of the lithostatic one.

    Examples
    --------
    >>> relaxed_drag({"bottom": np.array([2.0])}, {"bottom": np.array([4.0])})
    {'bottom': array([3.])}
    """
    return {s: (1.0 - weight) * previous[s] + weight * candidate[s] for s in candidate}


def lithostatic_pressure(grid: StaggeredGrid, density_vy, gravity: float) -> np.ndarray:
    """Weight of the column above each cell centre per unit area (Pa), from the density on the vy nodes.

    The first iterate's normal stress on a friction side before any flow is known.

    Examples
    --------
    >>> g = StaggeredGrid(2, 2, 1.0, 2.0)
    >>> lithostatic_pressure(g, np.full((3, 2), 1000.0), 10.0)[:, 0]
    array([15000.,  5000.])
    """
    rho = np.asarray(density_vy, dtype=float)
    cell = 0.5 * (rho[1:] + rho[:-1])             # (ny, nx)
    above = np.cumsum(cell[::-1], axis=0)[::-1] - 0.5 * cell
    return above * gravity * grid.dy


__all__ = ["DRAG_RELAXATION", "RELATIVE_MIN_SLIP", "friction_drag", "lithostatic_pressure", "relaxed_drag",
           "wall_strength"]
