"""The 2D staggered grid (uniform spacing): its geometry here, its operators in :mod:`litholab.grid.operators`.

Conventions, written once for the whole package
-----------------------------------------------
* ``x`` to the right, ``y`` **upward** (elevation; gravity is ``(0, -g)``), the
  origin at the lower-left corner ``(x0, y0)``; Landlab's raster convention.
* The domain is ``nx`` by ``ny`` cells of size ``dx`` by ``dy``.
* Arrays are indexed ``[iy, ix]`` (row = y index, row 0 at the bottom) and
  flattened row-major, as Landlab orders raster nodes.
* Node families (Gerya 2010, ch. 7), each a tensor product of 1D coordinates:

  ========  =================  ==================  ==================================
  family    x                  y                   shape ``(rows, cols)``
  ========  =================  ==================  ==================================
  basic     cell corners       cell corners        ``(ny + 1, nx + 1)``; shear viscosity
  pressure  cell centres       cell centres        ``(ny, nx)``; P, normal viscosity
  vx        cell corners       cell centres        ``(ny, nx + 1)``; x-velocity
  vy        cell centres       cell corners        ``(ny + 1, nx)``; y-velocity
  ========  =================  ==================  ==================================

No ghost nodes are stored; boundary conditions live in the solvers.

Modules
-------
operators
    :func:`~litholab.grid.operators.velocity_on_basic`,
    :func:`~litholab.grid.operators.strain_rates`,
    :func:`~litholab.grid.operators.pressure_to_basic` and
    :func:`~litholab.grid.operators.basic_to_pressure`: fields carried between
    the node families.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..validation import check_finite, check_positive

FAMILIES = ("basic", "pressure", "vx", "vy")
#: The four sides of the box, in the order every boundary condition of the package lists them.
SIDES = ("left", "right", "bottom", "top")


@dataclass(frozen=True)
class NodeFamily:
    """One family of staggered-grid nodes: 1D coordinates and shape.

    Attributes
    ----------
    name : str
        ``"basic"``, ``"pressure"``, ``"vx"`` or ``"vy"``.
    x : ndarray
        x coordinates of the columns (m), increasing.
    y : ndarray
        y coordinates of the rows (m), increasing.
    """

    name: str
    x: np.ndarray
    y: np.ndarray

    @property
    def shape(self) -> tuple[int, int]:
        """``(rows, cols) = (len(y), len(x))``."""
        return (self.y.size, self.x.size)

    @property
    def size(self) -> int:
        """Number of nodes."""
        return self.y.size * self.x.size

    def meshgrid(self) -> tuple[np.ndarray, np.ndarray]:
        """Return ``(X, Y)`` arrays of shape :attr:`shape` (m)."""
        return np.meshgrid(self.x, self.y)

    def index(self, iy, ix) -> np.ndarray:
        """Flat (row-major) index of node ``[iy, ix]``."""
        return np.asarray(iy) * self.x.size + np.asarray(ix)

    def boundary_mask(self) -> np.ndarray:
        """Boolean array, True on the outermost rows and columns."""
        m = np.zeros(self.shape, dtype=bool)
        m[0, :] = m[-1, :] = True
        m[:, 0] = m[:, -1] = True
        return m


class StaggeredGrid:
    """A uniform 2D staggered grid of ``nx`` by ``ny`` cells.

    Parameters
    ----------
    nx, ny : int
        Number of cells in x and y (>= 2 each).
    width, height : float
        Domain size (m), > 0.
    x0, y0 : float, optional
        Coordinates of the lower-left corner (m).

    Examples
    --------
    >>> g = StaggeredGrid(4, 2, width=4.0, height=1.0)
    >>> g.dx, g.dy
    (1.0, 0.5)
    >>> g.shape("vx"), g.shape("vy"), g.shape("pressure"), g.shape("basic")
    ((2, 5), (3, 4), (2, 4), (3, 5))
    >>> g.family("pressure").x
    array([0.5, 1.5, 2.5, 3.5])
    """

    def __init__(self, nx: int, ny: int, width: float, height: float, x0: float = 0.0, y0: float = 0.0):
        for name, n in (("nx", nx), ("ny", ny)):
            if int(n) != n or n < 2:
                raise ValueError(f"{name} must be an integer number of cells >= 2, got {n!r}")
        check_positive("width", width, "m")
        check_positive("height", height, "m")
        check_finite("x0", x0, "m")
        check_finite("y0", y0, "m")
        self.nx, self.ny = int(nx), int(ny)
        self.width, self.height = float(width), float(height)
        self.x0, self.y0 = float(x0), float(y0)
        self.dx = self.width / self.nx
        self.dy = self.height / self.ny

    def __repr__(self) -> str:
        return (f"StaggeredGrid(nx={self.nx}, ny={self.ny}, width={self.width!r}, height={self.height!r}, "
                f"x0={self.x0!r}, y0={self.y0!r})")

    @cached_property
    def x_nodes(self) -> np.ndarray:
        """x of cell corners, ``nx + 1`` values (m)."""
        return self.x0 + self.dx * np.arange(self.nx + 1)

    @cached_property
    def y_nodes(self) -> np.ndarray:
        """y of cell corners, ``ny + 1`` values (m)."""
        return self.y0 + self.dy * np.arange(self.ny + 1)

    @cached_property
    def x_centres(self) -> np.ndarray:
        """x of cell centres, ``nx`` values (m)."""
        return self.x0 + self.dx * (np.arange(self.nx) + 0.5)

    @cached_property
    def y_centres(self) -> np.ndarray:
        """y of cell centres, ``ny`` values (m)."""
        return self.y0 + self.dy * (np.arange(self.ny) + 0.5)

    @property
    def x1(self) -> float:
        """x of the right edge (m)."""
        return self.x0 + self.width

    @property
    def y1(self) -> float:
        """y of the top edge (m)."""
        return self.y0 + self.height

    @property
    def n_cells(self) -> int:
        """Number of cells, ``nx * ny``."""
        return self.nx * self.ny

    def family(self, name: str) -> NodeFamily:
        """Return node family ``name`` (``basic``, ``pressure``, ``vx`` or ``vy``)."""
        try:
            xs, ys = {
                "basic": (self.x_nodes, self.y_nodes),
                "pressure": (self.x_centres, self.y_centres),
                "vx": (self.x_nodes, self.y_centres),
                "vy": (self.x_centres, self.y_nodes),
            }[name]
        except KeyError:
            raise ValueError(f"node family must be one of {FAMILIES}, got {name!r}") from None
        return NodeFamily(name, xs, ys)

    def shape(self, name: str) -> tuple[int, int]:
        """Array shape ``(rows, cols)`` of node family ``name``."""
        return self.family(name).shape

    def contains(self, x, y) -> np.ndarray:
        """Boolean mask of points inside the closed domain."""
        x = np.asarray(x)
        y = np.asarray(y)
        return (x >= self.x0) & (x <= self.x1) & (y >= self.y0) & (y <= self.y1)

    def cell_of(self, x, y) -> tuple[np.ndarray, np.ndarray]:
        """Cell indices ``(iy, ix)`` of points (clipped to the domain)."""
        ix = np.clip(((np.asarray(x) - self.x0) / self.dx).astype(np.intp), 0, self.nx - 1)
        iy = np.clip(((np.asarray(y) - self.y0) / self.dy).astype(np.intp), 0, self.ny - 1)
        return iy, ix
