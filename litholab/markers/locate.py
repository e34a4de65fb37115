"""Where markers are: family geometry, cell indices, position checks and counts.

A node family of :class:`~litholab.grid.StaggeredGrid` is a uniform tensor
grid; the kernels only need its first coordinate, spacing and number of nodes
per direction, which :func:`family_geometry` returns as a tuple
``(x0, dx, ncols, y0, dy, nrows)``. Markers are located in the family's
*interpolation cell*: the lower-left node ``(iy, ix)`` with
``0 <= ix <= ncols - 2`` and the local coordinates ``fx = (x - x[ix]) / dx``,
``fy = (y - y[iy]) / dy``. Near the domain edge, where a family (pressure, vx in
y, vy in x) has no node on the boundary, the index is clamped, so ``fx`` or
``fy`` leaves ``[0, 1]`` by up to one half.
"""

from __future__ import annotations

import math
from contextlib import contextmanager

import numba
import numpy as np
from numba import njit, prange

from ..grid import StaggeredGrid
from ..validation import check_finite

#: Markers per dynamically scheduled chunk of a parallel marker loop; dynamic
#: chunks keep both cores busy when one of them is shared with other work.
PARALLEL_CHUNK = 4096


@contextmanager
def dynamic_chunks(size: int = PARALLEL_CHUNK):
    """Run the numba parallel loops called inside with dynamic chunks of ``size`` iterations."""
    previous = numba.set_parallel_chunksize(size)
    try:
        yield
    finally:
        numba.set_parallel_chunksize(previous)


def family_geometry(grid: StaggeredGrid, family: str) -> tuple[float, float, int, float, float, int]:
    """Return ``(x0, dx, ncols, y0, dy, nrows)`` of node family ``family``.

    ``x0, y0`` are the first node's coordinates (m), ``dx, dy`` the spacing (m).

    Examples
    --------
    >>> g = StaggeredGrid(4, 2, width=4.0, height=1.0)
    >>> family_geometry(g, "vx")
    (0.0, 1.0, 5, 0.25, 0.5, 2)
    """
    fam = grid.family(family)
    return (float(fam.x[0]), grid.dx, int(fam.x.size), float(fam.y[0]), grid.dy, int(fam.y.size))


@njit(cache=True, inline="always", error_model="numpy")
def cell_coordinate(x, x0, dx, n):
    """Interpolation-cell index (clamped to ``[0, n - 2]``) and local coordinate of ``x``."""
    t = (x - x0) / dx
    i = int(math.floor(t))
    if i < 0:
        i = 0
    elif i > n - 2:
        i = n - 2
    return i, t - i


@njit(cache=True, inline="always", error_model="numpy")
def cell_index(x, x0, dx, n):
    """Index of the grid cell (``0 .. n - 1``) that holds ``x`` (clamped)."""
    i = int(math.floor((x - x0) / dx))
    if i < 0:
        return 0
    if i > n - 1:
        return n - 1
    return i


@njit(cache=True, parallel=True)
def _count_bad(x, y, x0, x1, y0, y1):
    n = x.size
    bad = 0
    for k in prange(n):
        # NaN fails every comparison, so it counts as outside
        if not (x[k] >= x0 and x[k] <= x1 and y[k] >= y0 and y[k] <= y1):
            bad += 1
    return bad


def check_positions(grid: StaggeredGrid, x, y, *, name: str = "marker positions") -> tuple[np.ndarray, np.ndarray]:
    """Return ``x, y`` as float64 1D arrays, raising unless all lie in the domain.

    Parameters
    ----------
    grid : StaggeredGrid
        The grid whose closed domain ``[x0, x1] x [y0, y1]`` the points must lie in.
    x, y : array_like
        Coordinates (m), 1D of equal length.
    name : str, optional
        What the points are, for the message.

    Raises
    ------
    ValueError
        On unequal shapes, NaN or points outside the domain.

    Examples
    --------
    >>> g = StaggeredGrid(2, 2, width=1.0, height=1.0)
    >>> check_positions(g, [0.5, 2.0], [0.5, 0.5])
    Traceback (most recent call last):
    ...
    ValueError: marker positions must be finite and inside the domain [0, 1] x [0, 1] m, got 1 of 2 outside or NaN (first: x=2, y=0.5)
    """
    x = np.ascontiguousarray(x, dtype=np.float64)
    y = np.ascontiguousarray(y, dtype=np.float64)
    if x.ndim != 1 or x.shape != y.shape:
        raise ValueError(f"{name}: x and y must be 1D arrays of equal length, got shapes {x.shape} and {y.shape}")
    bad = _count_bad(x, y, grid.x0, grid.x1, grid.y0, grid.y1)
    if bad:
        k = int(np.flatnonzero(~grid.contains(x, y))[0])
        raise ValueError(
            f"{name} must be finite and inside the domain [{grid.x0:g}, {grid.x1:g}] x [{grid.y0:g}, {grid.y1:g}] m, "
            f"got {bad} of {x.size} outside or NaN (first: x={x[k]:g}, y={y[k]:g})"
        )
    return x, y


def check_field(grid: StaggeredGrid, family: str, field, name: str = "field") -> np.ndarray:
    """Return ``field`` as a float64 C-contiguous array of the family's shape, finite."""
    shape = grid.shape(family)
    arr = np.asarray(field)
    if arr.shape != shape:
        raise ValueError(f"{name} on {family} nodes must have shape {shape}, got shape {arr.shape}")
    return np.ascontiguousarray(check_finite(name, arr))


@njit(cache=True, parallel=True, error_model="numpy")
def _cells(x, y, x0, dx, nx, y0, dy, ny):
    out = np.empty(x.size, dtype=np.int64)
    for k in prange(x.size):
        out[k] = cell_index(y[k], y0, dy, ny) * nx + cell_index(x[k], x0, dx, nx)
    return out


def cell_ids(grid: StaggeredGrid, x, y) -> np.ndarray:
    """Flat cell index ``iy * nx + ix`` of each point (int64; clamped to the grid).

    Examples
    --------
    >>> g = StaggeredGrid(2, 2, width=1.0, height=1.0)
    >>> cell_ids(g, np.array([0.25, 0.75, 0.75]), np.array([0.25, 0.25, 0.9]))
    array([0, 1, 3])
    """
    x = np.ascontiguousarray(x, dtype=np.float64)
    y = np.ascontiguousarray(y, dtype=np.float64)
    with dynamic_chunks():
        return _cells(x, y, grid.x0, grid.dx, grid.nx, grid.y0, grid.dy, grid.ny)


@njit(cache=True)
def _bincount_chunk(cells, start, stop, out):
    for k in range(start, stop):
        out[cells[k]] += 1


@njit(cache=True, parallel=True)
def _bincount_chunks(cells, n, nchunk):
    buf = np.zeros((nchunk, n), dtype=np.int64)
    m = cells.size
    for c in prange(nchunk):
        _bincount_chunk(cells, c * m // nchunk, (c + 1) * m // nchunk, buf[c])
    return buf.sum(axis=0)


def bincount(cells: np.ndarray, n: int) -> np.ndarray:
    """Count of each value ``0 .. n - 1`` in the int64 array ``cells`` (parallel ``np.bincount``)."""
    return _bincount_chunks(cells, n, numba.get_num_threads())


def markers_per_cell(grid: StaggeredGrid, x, y) -> np.ndarray:
    """Number of markers in each cell, an int64 array of shape ``(ny, nx)``.

    Parameters
    ----------
    grid : StaggeredGrid
    x, y : array_like
        Marker coordinates (m), inside the domain.

    Examples
    --------
    >>> g = StaggeredGrid(2, 2, width=1.0, height=1.0)
    >>> markers_per_cell(g, [0.1, 0.2, 0.9], [0.1, 0.1, 0.9])
    array([[2, 0],
           [0, 1]])
    """
    x, y = check_positions(grid, x, y)
    return bincount(cell_ids(grid, x, y), grid.n_cells).reshape(grid.ny, grid.nx)


@njit(cache=True)
def _cell_sort(cells, ncells):
    """Counting sort by cell: ``(order, start)`` with cell c's markers at order[start[c]:start[c+1]]."""
    start = np.zeros(ncells + 1, dtype=np.int64)
    for k in range(cells.size):
        start[cells[k] + 1] += 1
    for c in range(ncells):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    order = np.empty(cells.size, dtype=np.int64)
    for k in range(cells.size):
        c = cells[k]
        order[fill[c]] = k
        fill[c] += 1
    return order, start


def cell_order(grid: StaggeredGrid, x, y) -> np.ndarray:
    """Permutation that sorts points by cell (row-major), stable within a cell (counting sort).

    Examples
    --------
    >>> g = StaggeredGrid(2, 2, width=1.0, height=1.0)
    >>> cell_order(g, np.array([0.9, 0.1, 0.6, 0.2]), np.array([0.9, 0.1, 0.1, 0.2]))
    array([1, 3, 2, 0])
    """
    return _cell_sort(cell_ids(grid, x, y), grid.n_cells)[0]


@njit(cache=True, parallel=True)
def _nearest(qx, qy, qcell, px, py, order, start, nx, ny, dx, dy):
    out = np.empty(qx.size, dtype=np.int64)
    nmax = max(nx, ny)
    for q in prange(qx.size):
        cx = qcell[q] % nx
        cy = qcell[q] // nx
        best = -1
        bestd = np.inf
        r = 0
        while r <= nmax:
            # ring r of cells around (cx, cy)
            for jy in range(cy - r, cy + r + 1):
                if jy < 0 or jy >= ny:
                    continue
                edge_y = jy == cy - r or jy == cy + r
                for jx in range(cx - r, cx + r + 1):
                    if jx < 0 or jx >= nx:
                        continue
                    if not edge_y and jx != cx - r and jx != cx + r:
                        continue
                    c = jy * nx + jx
                    for s in range(start[c], start[c + 1]):
                        k = order[s]
                        d = (px[k] - qx[q]) ** 2 + (py[k] - qy[q]) ** 2
                        if d < bestd:
                            bestd = d
                            best = k
            # every marker beyond ring r is at least r cell widths away
            if best >= 0:
                reach = r * min(dx, dy)
                if bestd <= reach * reach:
                    break
            r += 1
        out[q] = best
    return out


def nearest_marker(grid: StaggeredGrid, x, y, qx, qy) -> np.ndarray:
    """Index of the marker nearest to each query point (exact, cell-ring search).

    Parameters
    ----------
    grid : StaggeredGrid
    x, y : array_like
        Marker coordinates (m), at least one marker.
    qx, qy : array_like
        Query points (m), inside the domain.

    Returns
    -------
    ndarray of int64
        For each query point, the index into ``x, y`` of the nearest marker.

    Examples
    --------
    >>> g = StaggeredGrid(4, 4, width=1.0, height=1.0)
    >>> nearest_marker(g, [0.1, 0.9], [0.1, 0.9], [0.8, 0.3, 0.05], [0.7, 0.2, 0.95])
    array([1, 0, 0])
    """
    x, y = check_positions(grid, x, y)
    qx, qy = check_positions(grid, qx, qy, name="query points")
    if x.size == 0:
        raise ValueError("nearest_marker needs at least one marker, got 0")
    order, start = _cell_sort(cell_ids(grid, x, y), grid.n_cells)
    return _nearest(qx, qy, cell_ids(grid, qx, qy), x, y, order, start, grid.nx, grid.ny, grid.dx, grid.dy)
