"""Operators between the node families of the staggered grid (:class:`~litholab.grid.StaggeredGrid`).

The Stokes solution lives on the vx and vy nodes, pressure and normal
viscosity on the pressure nodes (cell centres), temperature and shear
viscosity on the basic nodes (cell corners). These operators carry fields
between the families where the processes exchange them:

* :func:`velocity_on_basic`: the velocity on the basic nodes (Eulerian
  advection of temperature, adiabatic heating);
* :func:`strain_rates`: the deviatoric strain rates of the velocity field
  (shear heating, strain-rate-dependent rheology);
* :func:`pressure_to_basic`: a cell-centre field averaged to the basic nodes;
  :func:`basic_to_pressure` the other way.

The root-mean-square velocity of the convection benchmarks is
:func:`litholab.stokes.diagnostics.vrms`.
"""

from __future__ import annotations

import numpy as np

from litholab.grid import StaggeredGrid
from litholab.validation import check_finite, check_shape


def _to_nodes(a: np.ndarray, axis: int) -> np.ndarray:
    """Average staggered values to the nodes between them along ``axis``; extrapolate linearly at the ends."""
    a = np.moveaxis(a, axis, 0)
    out = np.empty((a.shape[0] + 1,) + a.shape[1:])
    out[1:-1] = 0.5 * (a[:-1] + a[1:])
    out[0] = 1.5 * a[0] - 0.5 * a[1]
    out[-1] = 1.5 * a[-1] - 0.5 * a[-2]
    return np.moveaxis(out, 0, axis)


def _velocity(grid: StaggeredGrid, vx, vy) -> tuple[np.ndarray, np.ndarray]:
    vx = check_finite("vx", check_shape("vx", vx, grid.shape("vx")), "m s-1")
    vy = check_finite("vy", check_shape("vy", vy, grid.shape("vy")), "m s-1")
    return vx, vy


def velocity_on_basic(grid: StaggeredGrid, vx, vy) -> tuple[np.ndarray, np.ndarray]:
    """Velocity ``(vx, vy)`` on the basic nodes (m/s), second order.

    ``vx`` (shape ``(ny, nx + 1)``) is averaged in y, ``vy`` (shape
    ``(ny + 1, nx)``) in x; the outermost rows and columns are extrapolated
    linearly from the two nearest staggered values.

    Examples
    --------
    >>> g = StaggeredGrid(2, 2, 1.0, 1.0)
    >>> X, Y = g.family("vx").meshgrid()
    >>> ub, _ = velocity_on_basic(g, Y, np.zeros(g.shape("vy")))
    >>> ub[:, 0]
    array([0. , 0.5, 1. ])
    """
    vx, vy = _velocity(grid, vx, vy)
    return _to_nodes(vx, 0), _to_nodes(vy, 1)


def strain_rates(grid: StaggeredGrid, vx, vy) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Deviatoric strain rates of the staggered velocity field (1/s).

    Returns
    -------
    exx, eyy : ndarray
        Normal strain rates on the pressure nodes, shape ``(ny, nx)``
        (``exx = dvx/dx``, ``eyy = dvy/dy``; deviatoric for incompressible flow).
    exy : ndarray
        Shear strain rate ``(dvx/dy + dvy/dx) / 2`` on the basic nodes,
        shape ``(ny + 1, nx + 1)``; the outermost rows and columns take the
        value of the nearest interior node.
    """
    vx, vy = _velocity(grid, vx, vy)
    exx = np.diff(vx, axis=1) / grid.dx
    eyy = np.diff(vy, axis=0) / grid.dy
    exy = np.empty(grid.shape("basic"))
    exy[1:-1, 1:-1] = 0.5 * (np.diff(vx, axis=0)[:, 1:-1] / grid.dy + np.diff(vy, axis=1)[1:-1, :] / grid.dx)
    exy[0, :], exy[-1, :] = exy[1, :], exy[-2, :]
    exy[:, 0], exy[:, -1] = exy[:, 1], exy[:, -2]
    return exx, eyy, exy


def basic_to_pressure(field: np.ndarray) -> np.ndarray:
    """Carry a basic-node field to the cell centres: mean of each cell's four corners.

    ``field`` has shape ``(..., ny + 1, nx + 1)``; the result ``(..., ny, nx)``.

    Examples
    --------
    >>> basic_to_pressure(np.array([[0.0, 2.0], [4.0, 6.0]])).tolist()
    [[3.0]]
    """
    f = np.asarray(field, dtype=float)
    return 0.25 * (f[..., :-1, :-1] + f[..., 1:, :-1] + f[..., :-1, 1:] + f[..., 1:, 1:])


def pressure_to_basic(grid: StaggeredGrid, field: np.ndarray) -> np.ndarray:
    """Carry a cell-centre field to the basic nodes: mean of the (up to four) adjacent cells.

    ``field`` has shape ``(..., ny, nx)``; leading axes (e.g. one per
    material) are carried along, the result has shape ``(..., ny + 1, nx + 1)``.
    """
    field = np.asarray(field, dtype=float)
    padded = np.pad(field, [(0, 0)] * (field.ndim - 2) + [(1, 1), (1, 1)], mode="edge")
    return 0.25 * (padded[..., :-1, :-1] + padded[..., 1:, :-1] + padded[..., :-1, 1:] + padded[..., 1:, 1:])
