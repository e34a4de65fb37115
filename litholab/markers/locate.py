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

Whether a marker loop runs on numba's threads or on the calling thread is
decided by a :class:`~litholab.parallel.ParallelPolicy`: every public marker
function takes one as ``parallel=`` (None: :data:`litholab.parallel.DEFAULT`).
"""

from __future__ import annotations

import math
from contextlib import contextmanager

import numba
import numpy as np
from numba import njit, prange

from ..grid import StaggeredGrid
from ..parallel import DEFAULT, ParallelPolicy
from ..validation import check_finite


def policy(parallel: ParallelPolicy | None) -> ParallelPolicy:
    """Return ``parallel``, or :data:`litholab.parallel.DEFAULT` for None; raise for anything else.

    Examples
    --------
    >>> policy(None) is DEFAULT
    True
    >>> policy(4)
    Traceback (most recent call last):
    ...
    ValueError: parallel must be a litholab.parallel.ParallelPolicy or None, got 4
    """
    if parallel is None:
        return DEFAULT
    if not isinstance(parallel, ParallelPolicy):
        raise ValueError(f"parallel must be a litholab.parallel.ParallelPolicy or None, got {parallel!r}")
    return parallel


def parallel_pays(n: int, parallel: ParallelPolicy | None = None) -> bool:
    """True when a loop over ``n`` markers should run on numba's thread pool.

    Waking the worker threads is cheap when the cores are idle but costs
    milliseconds when the other cores are busy (a worker waits for a time
    slice), so loops below the policy's ``min_markers``, and any loop when
    numba has one thread, run on the calling thread only (:func:`run_kernel`).

    Parameters
    ----------
    n : int
        Iterations (markers) of the loop.
    parallel : ParallelPolicy, optional
        Thresholds; :data:`litholab.parallel.DEFAULT` if None.

    Examples
    --------
    >>> parallel_pays(1000)
    False
    >>> parallel_pays(1000, ParallelPolicy(min_markers=0)) == (numba.get_num_threads() > 1)
    True
    """
    return policy(parallel).pays(n, "markers")


def run_kernel(range_kernel, chunk_kernel, n: int, *args, parallel: ParallelPolicy | None = None):
    """Run a marker loop of ``n`` iterations serially or over numba's threads.

    Every marker kernel comes as a pair compiled from separate source (numba
    caches each on disk under its own name): ``range_kernel(*args, start,
    stop)``, a plain loop over ``start .. stop - 1``, and ``chunk_kernel(*args,
    nchunk)``, a ``prange`` over ``nchunk`` chunks of about ``parallel.chunk``
    iterations that calls the range kernel for each, handed out one at a time
    (a thread slowed by other work takes fewer). Range kernels loop over
    unsigned indices (``range(np.uint64(start), np.uint64(stop))``): numba
    then emits no negative-index wraparound, which would keep the loops from
    vectorising. Below :func:`parallel_pays` the range kernel runs over
    everything on the calling thread; no worker is woken. Returns what the
    kernel returns.
    """
    parallel = policy(parallel)
    if not parallel.pays(n, "markers"):
        return range_kernel(*args, 0, n)
    with dynamic_chunks(1):
        return chunk_kernel(*args, max(1, n // parallel.chunk))


def run_prange(kernel, n: int, *args, parallel: ParallelPolicy | None = None):
    """Call ``kernel(*args)``, a ``prange`` over markers, on numba's threads or, below the threshold, on one.

    For kernels whose parallel build runs faster on one thread than a serial
    build would (numba vectorises the parfor body, whose arrays it knows not
    to alias): below the threshold numba's thread count is set to one around
    the call, so that no worker is woken.
    """
    parallel = policy(parallel)
    if parallel.pays(n, "markers"):
        with dynamic_chunks(parallel.chunk):
            return kernel(*args)
    previous = numba.get_num_threads()
    if previous == 1:
        return kernel(*args)
    numba.set_num_threads(1)
    try:
        return kernel(*args)
    finally:
        numba.set_num_threads(previous)


@contextmanager
def dynamic_chunks(size: int = DEFAULT.chunk):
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
    """Interpolation-cell index (clamped to ``[0, n - 2]``) and local coordinate of ``x``.

    Multiplies by ``1 / dx``, which the compiler hoists out of a marker loop,
    instead of dividing per marker.
    """
    t = (x - x0) * (1.0 / dx)
    i = int(math.floor(t))
    if i < 0:
        i = 0
    elif i > n - 2:
        i = n - 2
    return i, t - i


@njit(cache=True, inline="always", error_model="numpy")
def cell_index(x, x0, dx, n):
    """Index of the grid cell (``0, ..., n - 1``) that holds ``x`` (clamped)."""
    i = int(math.floor((x - x0) * (1.0 / dx)))
    if i < 0:
        return 0
    if i > n - 1:
        return n - 1
    return i


@njit(cache=True, inline="always")
def outside(x, y, x0, x1, y0, y1):
    """True unless ``(x, y)`` lies in the closed box (NaN fails every comparison, so it is outside).

    Bitwise ``&`` rather than ``and``: no branches, so that loops over markers vectorise.
    """
    return not ((x >= x0) & (x <= x1) & (y >= y0) & (y <= y1))


@njit(cache=True)
def _count_bad_range(x, y, x0, x1, y0, y1, start, stop):
    bad = 0
    for k in range(np.uint64(start), np.uint64(stop)):
        if outside(x[k], y[k], x0, x1, y0, y1):
            bad += 1
    return bad


@njit(cache=True, parallel=True)
def _count_bad_chunks(x, y, x0, x1, y0, y1, nchunk):
    m = x.size
    bad = 0
    for c in prange(nchunk):
        bad += _count_bad_range(x, y, x0, x1, y0, y1, c * m // nchunk, (c + 1) * m // nchunk)
    return bad


def as_positions(x, y, *, name: str = "marker positions") -> tuple[np.ndarray, np.ndarray]:
    """Return ``x, y`` as float64 C-contiguous 1D arrays of equal length (no domain check)."""
    x = np.ascontiguousarray(x, dtype=np.float64)
    y = np.ascontiguousarray(y, dtype=np.float64)
    if x.ndim != 1 or x.shape != y.shape:
        raise ValueError(f"{name}: x and y must be 1D arrays of equal length, got shapes {x.shape} and {y.shape}")
    return x, y


def raise_outside(grid: StaggeredGrid, x: np.ndarray, y: np.ndarray, bad: int, *, name: str = "marker positions"):
    """Raise the ValueError of :func:`check_positions` for ``bad`` points outside the domain or NaN."""
    k = int(np.flatnonzero(~grid.contains(x, y))[0])
    raise ValueError(
        f"{name} must be finite and inside the domain [{grid.x0:g}, {grid.x1:g}] x [{grid.y0:g}, {grid.y1:g}] m, "
        f"got {bad} of {x.size} outside or NaN (first: x={x[k]:g}, y={y[k]:g})"
    )


def check_positions(grid: StaggeredGrid, x, y, *, name: str = "marker positions",
                    parallel: ParallelPolicy | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Return ``x, y`` as float64 1D arrays, raising unless all lie in the domain.

    Parameters
    ----------
    grid : StaggeredGrid
        The grid whose closed domain ``[x0, x1] x [y0, y1]`` the points must lie in.
    x, y : array_like
        Coordinates (m), 1D of equal length.
    name : str, optional
        What the points are, for the message.
    parallel : ParallelPolicy, optional
        When the check runs on numba's threads (:data:`litholab.parallel.DEFAULT` if None).

    Raises
    ------
    ValueError
        On unequal shapes, NaN or points outside the domain.

    Examples
    --------
    >>> g = StaggeredGrid(2, 2, width=1.0, height=1.0)
    >>> check_positions(g, [0.5, 2.0], [0.5, 0.5])  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: marker positions must be finite and inside the domain [0, 1] x [0, 1] m, got 1 of 2 outside or NaN...
    """
    x, y = as_positions(x, y, name=name)
    bad = run_kernel(_count_bad_range, _count_bad_chunks, x.size, x, y, grid.x0, grid.x1, grid.y0, grid.y1,
                     parallel=parallel)
    if bad:
        raise_outside(grid, x, y, bad, name=name)
    return x, y


def check_field(grid: StaggeredGrid, family: str, field, name: str = "field") -> np.ndarray:
    """Return ``field`` as a float64 C-contiguous array of the family's shape, finite."""
    shape = grid.shape(family)
    arr = np.asarray(field)
    if arr.shape != shape:
        raise ValueError(f"{name} on {family} nodes must have shape {shape}, got shape {arr.shape}")
    return np.ascontiguousarray(check_finite(name, arr))


@njit(cache=True, error_model="numpy")
def _cells_range(x, y, x0, dx, nx, y0, dy, ny, out, start, stop):
    for k in range(np.uint64(start), np.uint64(stop)):
        out[k] = cell_index(y[k], y0, dy, ny) * nx + cell_index(x[k], x0, dx, nx)


@njit(cache=True, parallel=True)
def _cells_chunks(x, y, x0, dx, nx, y0, dy, ny, out, nchunk):
    m = x.size
    for c in prange(nchunk):
        _cells_range(x, y, x0, dx, nx, y0, dy, ny, out, c * m // nchunk, (c + 1) * m // nchunk)


def cell_ids(grid: StaggeredGrid, x, y, *, parallel: ParallelPolicy | None = None) -> np.ndarray:
    """Flat cell index ``iy * nx + ix`` of each point (int64; clamped to the grid).

    ``x, y`` are coordinates (m); ``parallel`` the thread policy (None: the default).

    Examples
    --------
    >>> g = StaggeredGrid(2, 2, width=1.0, height=1.0)
    >>> cell_ids(g, np.array([0.25, 0.75, 0.75]), np.array([0.25, 0.25, 0.9]))
    array([0, 1, 3])
    """
    x, y = as_positions(x, y, name="points")
    out = np.empty(x.size, dtype=np.int64)
    run_kernel(_cells_range, _cells_chunks, x.size, x, y, grid.x0, grid.dx, grid.nx, grid.y0, grid.dy, grid.ny, out,
               parallel=parallel)
    return out


@njit(cache=True)
def _bincount_chunk(cells, start, stop, out):
    for k in range(np.uint64(start), np.uint64(stop)):
        out[cells[k]] += 1


@njit(cache=True, parallel=True)
def _bincount_chunks(cells, n, nchunk):
    buf = np.zeros((nchunk, n), dtype=np.int64)
    m = cells.size
    for c in prange(nchunk):
        _bincount_chunk(cells, c * m // nchunk, (c + 1) * m // nchunk, buf[c])
    return buf.sum(axis=0)


def bincount(cells: np.ndarray, n: int, *, parallel: ParallelPolicy | None = None) -> np.ndarray:
    """Count of each value ``0, ..., n - 1`` in the int64 array ``cells`` (parallel ``np.bincount``)."""
    if not parallel_pays(cells.size, parallel):
        out = np.zeros(n, dtype=np.int64)
        _bincount_chunk(cells, 0, cells.size, out)
        return out
    return _bincount_chunks(cells, n, numba.get_num_threads())


def markers_per_cell(grid: StaggeredGrid, x, y, *, parallel: ParallelPolicy | None = None) -> np.ndarray:
    """Number of markers in each cell, an int64 array of shape ``(ny, nx)``.

    Parameters
    ----------
    grid : StaggeredGrid
    x, y : array_like
        Marker coordinates (m), inside the domain.
    parallel : ParallelPolicy, optional
        When the loops run on numba's threads (:data:`litholab.parallel.DEFAULT` if None).

    Examples
    --------
    >>> g = StaggeredGrid(2, 2, width=1.0, height=1.0)
    >>> markers_per_cell(g, [0.1, 0.2, 0.9], [0.1, 0.1, 0.9])
    array([[2, 0],
           [0, 1]])
    """
    x, y = check_positions(grid, x, y, parallel=parallel)
    counts = bincount(cell_ids(grid, x, y, parallel=parallel), grid.n_cells, parallel=parallel)
    return counts.reshape(grid.ny, grid.nx)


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


@njit(cache=True, error_model="numpy")
def _quadrant_keys(x, y, x0, dx, nx, y0, dy, ny):
    """``4 * cell + 2 * qy + qx`` of each point, ``qx, qy`` = 1 in the upper half of the cell along x, y."""
    out = np.empty(x.size, dtype=np.int64)
    for k in range(np.uint64(0), np.uint64(x.size)):
        t = (x[k] - x0) / dx
        r = (y[k] - y0) / dy
        j = cell_index(x[k], x0, dx, nx)
        i = cell_index(y[k], y0, dy, ny)
        qx = 1 if t - j >= 0.5 else 0
        qy = 1 if r - i >= 0.5 else 0
        out[k] = 4 * (i * nx + j) + 2 * qy + qx
    return out


def cell_order(grid: StaggeredGrid, x, y) -> np.ndarray:
    """Permutation that sorts points by cell (row-major) and within a cell by quadrant (counting sort, stable).

    Quadrants (lower left, lower right, upper left, upper right) follow one
    another inside each cell, so that consecutive markers share the
    interpolation cell of every node family, not only of the basic nodes:
    :func:`~litholab.markers.interpolate.markers_to_grid` sums such runs in
    registers.

    Examples
    --------
    >>> g = StaggeredGrid(2, 2, width=1.0, height=1.0)
    >>> cell_order(g, np.array([0.9, 0.1, 0.6, 0.2, 0.4]), np.array([0.9, 0.1, 0.1, 0.2, 0.1]))
    array([1, 3, 4, 2, 0])
    """
    x, y = as_positions(x, y, name="points")
    keys = _quadrant_keys(x, y, grid.x0, grid.dx, grid.nx, grid.y0, grid.dy, grid.ny)
    return _cell_sort(keys, 4 * grid.n_cells)[0]


@njit(cache=True)
def _nearest_range(qx, qy, qcell, px, py, order, start, nx, ny, dx, dy, out, q0, q1):
    nmax = max(nx, ny)
    for q in range(np.uint64(q0), np.uint64(q1)):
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


@njit(cache=True, parallel=True)
def _nearest_chunks(qx, qy, qcell, px, py, order, start, nx, ny, dx, dy, out, nchunk):
    m = qx.size
    for c in prange(nchunk):
        _nearest_range(qx, qy, qcell, px, py, order, start, nx, ny, dx, dy, out, c * m // nchunk, (c + 1) * m // nchunk)


def nearest_marker(grid: StaggeredGrid, x, y, qx, qy, *, parallel: ParallelPolicy | None = None) -> np.ndarray:
    """Index of the marker nearest to each query point (exact, cell-ring search).

    Parameters
    ----------
    grid : StaggeredGrid
    x, y : array_like
        Marker coordinates (m), at least one marker.
    qx, qy : array_like
        Query points (m), inside the domain.
    parallel : ParallelPolicy, optional
        When the search runs on numba's threads (:data:`litholab.parallel.DEFAULT` if None).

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
    x, y = check_positions(grid, x, y, parallel=parallel)
    qx, qy = check_positions(grid, qx, qy, name="query points", parallel=parallel)
    if x.size == 0:
        raise ValueError("nearest_marker needs at least one marker, got 0")
    order, start = _cell_sort(cell_ids(grid, x, y, parallel=parallel), grid.n_cells)
    out = np.empty(qx.size, dtype=np.int64)
    run_kernel(_nearest_range, _nearest_chunks, qx.size, qx, qy, cell_ids(grid, qx, qy, parallel=parallel), x, y,
               order, start, grid.nx, grid.ny, grid.dx, grid.dy, out, parallel=parallel)
    return out
