"""Where a 2D section lies under a Landlab raster: the map profile, its support nodes and the surface samples.

A :class:`MapProfile` is the geometry of the exchange between a raster map and
a section in the map's x direction, independent of what the section computes:

* the *profile*: the elevation along x, one row of the map (``"row"``) or the
  mean of its core rows (``"mean"``) -- the registry family
  ``surface_profile``;
* its *support*: the profile's nodes inside the section's x extent that are
  not closed (Landlab's :class:`~landlab.grid.nodestatus.NodeStatus`), of
  which the core ones are eroded by Landlab and the others (fixed-value
  boundaries such as base level) set the surface;
* the *samples* (:attr:`MapProfile.x`): the support nodes' x plus the
  extent's two ends, where the section's rock surface is kept;
* the transfers: map -> samples linear between support nodes (constant
  beyond the outermost), samples -> map columns linear between samples, map
  columns -> nodes extruded along y, and the nearest sample of each node for
  values that must not be interpolated (a rock type).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from landlab import RasterModelGrid
from landlab.grid.nodestatus import NodeStatus

from litholab.registry import choose, register
from litholab.validation import check_finite


def _row_profile(rows: np.ndarray, row: int) -> np.ndarray:
    """The profile is one map row."""
    return rows[row].astype(float, copy=True)


def _mean_profile(rows: np.ndarray, row: int) -> np.ndarray:
    """The profile is the mean of the core rows (all but the first and last)."""
    return rows[1:-1].mean(axis=0)


register("surface_profile", "row", _row_profile, description="one row of the map (profile_row)")
register("surface_profile", "mean", _mean_profile, description="the mean of the map's core rows across the section")


class MapProfile:
    """The profile of a raster map that a section lies under, and the transfers between them.

    Parameters
    ----------
    grid : RasterModelGrid
        The map, at least 3 rows of nodes.
    profile_row : int or None, optional
        Map row of the profile with ``surface="row"``; default the middle row.
    surface : str, optional
        Member of the family ``surface_profile``: ``"row"`` (default) or ``"mean"``.
    x_extent : (float, float) or None, optional
        The section's x range (m), inside the map's; default the map's.

    Raises
    ------
    TypeError, ValueError
        For a grid that is not a raster of at least 3 rows, an unknown
        ``surface``, a ``profile_row`` outside the map, an ``x_extent`` not
        inside the map or holding no open node of the profile row.

    Examples
    --------
    >>> grid = RasterModelGrid((3, 5), xy_spacing=100.0)
    >>> grid.status_at_node[[5, 9]] = NodeStatus.FIXED_VALUE       # base level at both ends of row 1
    >>> p = MapProfile(grid)
    >>> p.x.tolist(), p.support_core.tolist()
    ([0.0, 100.0, 200.0, 300.0, 400.0], [False, True, True, True, False])
    >>> p.to_nodes(p.to_columns(np.arange(5.0))).reshape(3, 5)[2].tolist()
    [0.0, 1.0, 2.0, 3.0, 4.0]
    """

    def __init__(self, grid, *, profile_row: int | None = None, surface: str = "row",
                 x_extent: Sequence[float] | None = None):
        if not isinstance(grid, RasterModelGrid):
            raise TypeError(f"grid must be a landlab RasterModelGrid (the section lies under one of its rows), "
                            f"got {type(grid).__name__}")
        nrows, ncols = grid.shape
        if nrows < 3:
            raise ValueError(f"grid must have at least 3 rows of nodes (core nodes between two boundary rows), "
                             f"got {nrows}")
        self._reduce = choose("surface_profile", surface, "surface")
        self.surface = surface
        if profile_row is None:
            profile_row = nrows // 2
        if isinstance(profile_row, bool) or int(profile_row) != profile_row or not 0 <= profile_row < nrows:
            raise ValueError(f"profile_row must be a row index in [0, {nrows - 1}], got {profile_row!r}")
        self.row, self.ncols = int(profile_row), ncols
        self.column_x = np.asarray(grid.x_of_node[:ncols], dtype=float)
        self.x0, self.x1 = self._extent(x_extent)
        status = np.asarray(grid.status_at_node).reshape(nrows, ncols)[self.row]
        tol = 1e-9 * (self.x1 - self.x0)
        inside = (self.column_x >= self.x0 - tol) & (self.column_x <= self.x1 + tol)
        self.support = np.flatnonzero(inside & (status != NodeStatus.CLOSED))
        if self.support.size == 0:
            raise ValueError(f"x_extent [{self.x0:g}, {self.x1:g}] m holds no open node of profile row {self.row}")
        self.support_core = status[self.support] == NodeStatus.CORE
        self.x_support = self.column_x[self.support]
        self.x = np.unique(np.concatenate([[self.x0], self.x_support, [self.x1]]))
        self.column_sample = np.searchsorted(0.5 * (self.x[1:] + self.x[:-1]), self.column_x)
        self.node_column = np.arange(grid.number_of_nodes) % ncols
        self._links = (grid.number_of_links, np.asarray(grid.horizontal_links),
                       self.node_column[grid.node_at_link_tail[grid.horizontal_links]],
                       self.node_column[grid.node_at_link_head[grid.horizontal_links]])

    def _extent(self, x_extent) -> tuple[float, float]:
        """The section's x range, checked against the map's."""
        gx0, gx1 = float(self.column_x[0]), float(self.column_x[-1])
        if x_extent is None:
            return gx0, gx1
        ext = check_finite("x_extent", x_extent, "m")
        if ext.shape != (2,) or not ext[0] < ext[1]:
            raise ValueError(f"x_extent must be (x_min, x_max) with x_min < x_max, got {x_extent!r}")
        tol = 1e-9 * (gx1 - gx0)
        if ext[0] < gx0 - tol or ext[1] > gx1 + tol:
            raise ValueError(f"x_extent {x_extent!r} is wider than the grid: the section must lie within the "
                             f"grid's x range [{gx0:g}, {gx1:g}] m")
        return max(float(ext[0]), gx0), min(float(ext[1]), gx1)

    def elevation(self, z) -> np.ndarray:
        """The profile of node values ``z`` (the elevation) at every map column."""
        return self._reduce(np.asarray(z).reshape(-1, self.ncols), self.row)

    def at_samples(self, columns) -> np.ndarray:
        """Map-column values (a profile) at the samples, linear between support nodes."""
        return np.interp(self.x, self.x_support, np.asarray(columns)[self.support])

    def surface_change(self, elevation, reference, surface) -> np.ndarray:
        """The rock surface's change at the samples from the profile ``elevation`` (m, at every map column).

        At core support nodes the profile's change since ``reference`` (what
        the section last wrote: "pure erosion" differencing), at the other
        support nodes the difference from the section's ``surface`` (m, at
        the samples): the surface is set to Landlab's elevation there;
        linear between support nodes.
        """
        elevation, s = np.asarray(elevation), self.support
        increment = np.where(self.support_core, elevation[s] - np.asarray(reference)[s],
                             elevation[s] - np.interp(self.x_support, self.x, surface))
        return np.interp(self.x, self.x_support, increment)

    def to_columns(self, samples) -> np.ndarray:
        """Sample values at every map column, linear between samples."""
        return np.interp(self.column_x, self.x, samples)

    def to_nodes(self, columns) -> np.ndarray:
        """Map-column values at every node (extruded along y)."""
        return np.asarray(columns)[self.node_column]

    def to_horizontal_links(self, columns) -> np.ndarray:
        """Map-column values at every link: the mean of its two nodes' on horizontal links, 0 on vertical ones."""
        n, horizontal, tail, head = self._links
        out = np.zeros(n)
        out[horizontal] = 0.5 * (np.asarray(columns)[tail] + np.asarray(columns)[head])
        return out

    def nearest_to_nodes(self, samples) -> np.ndarray:
        """Sample values at every node from the nearest sample (for values not to interpolate)."""
        return np.asarray(samples)[self.column_sample][self.node_column]


__all__ = ["MapProfile"]
