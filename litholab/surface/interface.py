"""Material interfaces given as heights ``h(x)``: fractions on the grid, tracking.

An interface (the rock surface under sticky air, or a layer boundary) is a
polyline of points ``(x, h)`` ordered in x. :func:`fraction_below` gives, for
each node of a family, the fraction of the node's vertical control interval
``[y - dy/2, y + dy/2]`` that lies below the interface at the node's x, so
that a density or viscosity jump is represented to sub-cell accuracy on nodal
fields. :class:`InterfaceChain` moves such a polyline with the Stokes velocity
through the marker core's advection (its points are tracers) and reports the
height on any x.
"""

from __future__ import annotations

import numpy as np

from ..grid import StaggeredGrid
from ..validation import check_finite, check_increasing


def fraction_below(grid: StaggeredGrid, family: str, x_interface, h_interface) -> np.ndarray:
    """Fraction (0..1) of each node's vertical interval below the interface.

    Parameters
    ----------
    grid : StaggeredGrid
        The grid.
    family : {"basic", "pressure", "vx", "vy"}
        Node family.
    x_interface : array_like (m)
        Strictly increasing x of the interface points, spanning the domain.
    h_interface : array_like (m)
        Interface height at those points.

    Returns
    -------
    ndarray
        Shape ``grid.shape(family)``; 1 well below, 0 well above.

    Examples
    --------
    >>> g = StaggeredGrid(2, 2, width=2.0, height=2.0)
    >>> fraction_below(g, "pressure", [0.0, 2.0], [0.75, 0.75])
    array([[0.75, 0.75],
           [0.  , 0.  ]])
    """
    xs = check_increasing("x_interface", x_interface, "m")
    hs = check_finite("h_interface", h_interface, "m")
    if hs.shape != xs.shape:
        raise ValueError(f"h_interface must have the shape of x_interface {xs.shape}, got {hs.shape}")
    return _fraction(grid, family, xs, hs)


def _fraction(grid, family, xs, hs):
    fam = grid.family(family)
    h = np.interp(fam.x, xs, hs)[None, :]
    y = fam.y[:, None]
    return np.clip((h - (y - 0.5 * grid.dy)) / grid.dy, 0.0, 1.0)


class InterfaceChain:
    """A polyline interface ``(x, y)`` advected with the flow as tracers.

    Parameters
    ----------
    x, y : array_like (m)
        Initial points, x strictly increasing, inside the grid.

    Examples
    --------
    >>> g = StaggeredGrid(4, 4, width=1.0, height=1.0)
    >>> c = InterfaceChain(np.linspace(0, 1, 5), np.full(5, 0.5))
    >>> c.advect(g, np.zeros((4, 5)), np.full((5, 4), 0.1), 1.0)
    >>> float(c.height_at(0.3))
    0.6
    """

    #: What a restart file keeps (:mod:`litholab.persist`).
    restart_fields = ("x", "y")

    def __init__(self, x, y):
        self.x = check_increasing("x", x, "m").copy()
        self.y = check_finite("y", y, "m").copy()
        if self.y.shape != self.x.shape:
            raise ValueError(f"y must have the shape of x {self.x.shape}, got {self.y.shape}")

    def advect(self, grid: StaggeredGrid, vx, vy, dt: float, *, scheme: str = "rk4") -> None:
        """Move the points one step ``dt`` (s) through the staggered velocity (m/s).

        Points are kept in the domain (a point on a side wall slides along it);
        the chain is re-sorted in x should points cross.
        """
        from ..markers import advect_on_grid

        x = np.clip(self.x, grid.x0, grid.x1)
        y = np.clip(self.y, grid.y0, grid.y1)
        x, y = advect_on_grid(grid, vx, vy, x, y, dt, scheme=scheme)
        x = np.clip(x, grid.x0, grid.x1)
        order = np.argsort(x, kind="stable")
        self.x, self.y = x[order], np.clip(y[order], grid.y0, grid.y1)

    def height_at(self, x) -> np.ndarray:
        """Interface height at ``x`` (m), linear between points."""
        return np.interp(x, self.x, self.y)

    def fraction_below(self, grid: StaggeredGrid, family: str) -> np.ndarray:
        """:func:`fraction_below` of this chain on ``family``."""
        return _fraction(grid, family, self.x, self.y)
