"""Diagnostics of a staggered velocity field."""

from __future__ import annotations

import numpy as np

from ..grid import StaggeredGrid
from ..validation import check_finite, check_shape


def vrms(grid: StaggeredGrid, vx, vy) -> float:
    """Root-mean-square velocity ``sqrt(<vx^2 + vy^2>)`` over the domain (m/s).

    Each cell takes the mean of the squares on its two vx and two vy faces
    (second order for smooth fields).

    Parameters
    ----------
    grid : StaggeredGrid
    vx : array_like (ny, nx + 1)
        x-velocity on the vx nodes (m/s).
    vy : array_like (ny + 1, nx)
        y-velocity on the vy nodes (m/s).

    Examples
    --------
    >>> g = StaggeredGrid(2, 2, width=1.0, height=1.0)
    >>> vrms(g, np.full((2, 3), 3.0), np.full((3, 2), 4.0))
    5.0
    """
    vx = check_finite("vx", check_shape("vx", vx, grid.shape("vx")), "m/s")
    vy = check_finite("vy", check_shape("vy", vy, grid.shape("vy")), "m/s")
    sq = 0.5 * (vx[:, :-1] ** 2 + vx[:, 1:] ** 2) + 0.5 * (vy[:-1, :] ** 2 + vy[1:, :] ** 2)
    return float(np.sqrt(sq.mean()))
