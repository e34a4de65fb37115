"""Transfers between node families and markers (Gerya 2010, ch. 8).

* :func:`grid_to_markers`: bilinear interpolation from the four nodes of a
  family around each marker. In the half cell along the domain edge where a
  family has no boundary node (pressure nodes, vx in y, vy in x) the nearest
  interpolation cell is extended, i.e. the field is extrapolated linearly, so
  the transfer is exact for any linear field everywhere.
* :func:`markers_to_grid`: the lecture's weighted averaging. A marker
  contributes to the four nodes around it with bilinear weights
  ``w = (1 - |x - x_n| / dx) (1 - |y - y_n| / dy)`` (its local coordinates
  clipped to the cell, so weights stay in ``[0, 1]``), optionally times a
  per-marker weight (``rho * c`` for temperature); the node value is the
  arithmetic, geometric or harmonic mean of the marker values with those
  weights. ``local=True`` is the one-cell variant: a marker contributes only to
  its nearest node, with the same bilinear weight.

The kernels are numba ``@njit(cache=True, parallel=True)``. The scatter-add of
:func:`markers_to_grid` accumulates into a few buffers per thread, handed out
dynamically; on basic nodes, runs of consecutive markers in one cell are
summed in registers first, which pays for a swarm kept sorted by cell
(:meth:`~litholab.markers.swarm.MarkerSwarm.sort_by_cell`; the generators and
population control leave it so).
"""

from __future__ import annotations

import numba
import numpy as np
from numba import njit, prange

from ..grid import StaggeredGrid
from ..validation import check_choice, check_finite, check_positive
from .locate import cell_coordinate, check_field, check_positions, dynamic_chunks, family_geometry

#: Names of the marker -> grid means.
MEANS = ("arithmetic", "geometric", "harmonic")
_MEAN_CODE = {name: i for i, name in enumerate(MEANS)}

#: Scatter-add buffers per numba thread (see :func:`_scatter_add`).
SCATTER_CHUNKS_PER_THREAD = 4


@njit(cache=True, inline="always", error_model="numpy")
def bilinear_at(field, x0, dx, nc, y0, dy, nr, x, y):
    """Bilinear value of ``field`` (one family, shape ``(nr, nc)``) at ``(x, y)``."""
    j, fx = cell_coordinate(x, x0, dx, nc)
    i, fy = cell_coordinate(y, y0, dy, nr)
    return ((1.0 - fy) * ((1.0 - fx) * field[i, j] + fx * field[i, j + 1])
            + fy * ((1.0 - fx) * field[i + 1, j] + fx * field[i + 1, j + 1]))


@njit(cache=True, parallel=True, error_model="numpy")
def _gather(field, x0, dx, nc, y0, dy, nr, x, y):
    out = np.empty(x.size)
    for k in prange(x.size):
        out[k] = bilinear_at(field, x0, dx, nc, y0, dy, nr, x[k], y[k])
    return out


def grid_to_markers(grid: StaggeredGrid, family: str, field: np.ndarray, x, y) -> np.ndarray:
    """Interpolate a nodal field bilinearly to markers.

    Parameters
    ----------
    grid : StaggeredGrid
        The staggered grid.
    family : {"basic", "pressure", "vx", "vy"}
        Node family ``field`` lives on.
    field : ndarray
        Values on the family's nodes, shape ``grid.shape(family)``, any units.
    x, y : array_like
        Marker coordinates (m), inside the domain.

    Returns
    -------
    ndarray
        The field at the markers (same units), float64, one per marker.

    Examples
    --------
    >>> g = StaggeredGrid(4, 3, width=2.0, height=1.5)
    >>> X, Y = g.family("pressure").meshgrid()
    >>> grid_to_markers(g, "pressure", 2 * X - Y + 1, [0.0, 1.3], [0.1, 1.5])
    array([0.9, 2.1])
    """
    field = check_field(grid, family, field)
    x, y = check_positions(grid, x, y)
    with dynamic_chunks():
        return _gather(field, *family_geometry(grid, family), x, y)


@njit(cache=True, inline="always")
def _marker_value(v, k, mean):
    val = v[k]
    if mean == 1:
        return np.log(val)
    if mean == 2:
        return 1.0 / val
    return val


@njit(cache=True, error_model="numpy")
def _scatter_chunk(x, y, v, w, use_w, mean, local, runs, start, stop, x0, dx, nc, y0, dy, nr, acc):
    # acc[i, j, 0] sums w * value, acc[i, j, 1] sums w: interleaved so a node's pair shares a cache line
    if local:
        for k in range(start, stop):
            wk = w[k] if use_w else 1.0
            t = (x[k] - x0) / dx
            s = (y[k] - y0) / dy
            j = min(max(int(np.floor(t + 0.5)), 0), nc - 1)
            i = min(max(int(np.floor(s + 0.5)), 0), nr - 1)
            wt = max(0.0, 1.0 - abs(t - j)) * max(0.0, 1.0 - abs(s - i)) * wk
            acc[i, j, 0] += wt * _marker_value(v, k, mean)
            acc[i, j, 1] += wt
        return
    if not runs:
        for k in range(start, stop):
            wk = w[k] if use_w else 1.0
            val = _marker_value(v, k, mean)
            j, fx = cell_coordinate(x[k], x0, dx, nc)
            i, fy = cell_coordinate(y[k], y0, dy, nr)
            fx = min(max(fx, 0.0), 1.0)
            fy = min(max(fy, 0.0), 1.0)
            _flush(acc, i, j, (1.0 - fx) * (1.0 - fy) * wk * val, fx * (1.0 - fy) * wk * val,
                   (1.0 - fx) * fy * wk * val, fx * fy * wk * val, (1.0 - fx) * (1.0 - fy) * wk,
                   fx * (1.0 - fy) * wk, (1.0 - fx) * fy * wk, fx * fy * wk)
        return
    # basic nodes: the interpolation cell is the grid cell, so runs of markers in
    # one cell (a swarm sorted by cell, as the generators and population control
    # leave it) are summed in registers and added to the nodes once per run
    ci, cj = -1, -1
    s00 = s01 = s10 = s11 = 0.0
    d00 = d01 = d10 = d11 = 0.0
    for k in range(start, stop):
        wk = w[k] if use_w else 1.0
        val = _marker_value(v, k, mean)
        j, fx = cell_coordinate(x[k], x0, dx, nc)
        i, fy = cell_coordinate(y[k], y0, dy, nr)
        if i != ci or j != cj:
            if ci >= 0:
                _flush(acc, ci, cj, s00, s01, s10, s11, d00, d01, d10, d11)
            ci, cj = i, j
            s00 = s01 = s10 = s11 = 0.0
            d00 = d01 = d10 = d11 = 0.0
        fx = min(max(fx, 0.0), 1.0)
        fy = min(max(fy, 0.0), 1.0)
        w00 = (1.0 - fx) * (1.0 - fy) * wk
        w01 = fx * (1.0 - fy) * wk
        w10 = (1.0 - fx) * fy * wk
        w11 = fx * fy * wk
        s00 += w00 * val
        s01 += w01 * val
        s10 += w10 * val
        s11 += w11 * val
        d00 += w00
        d01 += w01
        d10 += w10
        d11 += w11
    if ci >= 0:
        _flush(acc, ci, cj, s00, s01, s10, s11, d00, d01, d10, d11)


@njit(cache=True, inline="always")
def _flush(acc, i, j, s00, s01, s10, s11, d00, d01, d10, d11):
    acc[i, j, 0] += s00
    acc[i, j, 1] += d00
    acc[i, j + 1, 0] += s01
    acc[i, j + 1, 1] += d01
    acc[i + 1, j, 0] += s10
    acc[i + 1, j, 1] += d10
    acc[i + 1, j + 1, 0] += s11
    acc[i + 1, j + 1, 1] += d11


@njit(cache=True, parallel=True)
def _scatter(x, y, v, w, use_w, mean, local, runs, x0, dx, nc, y0, dy, nr, acc):
    nchunk = acc.shape[0]
    m = x.size
    for c in prange(nchunk):
        _scatter_chunk(x, y, v, w, use_w, mean, local, runs, c * m // nchunk, (c + 1) * m // nchunk,
                       x0, dx, nc, y0, dy, nr, acc[c])


def _scatter_add(x, y, v, w, use_w, mean, local, runs, geom) -> tuple[np.ndarray, np.ndarray]:
    """Weighted sums ``(sum w v, sum w)`` on the family's nodes.

    The markers are split into ``SCATTER_CHUNKS_PER_THREAD`` chunks per thread,
    each accumulating into its own buffer, handed out dynamically (one chunk at
    a time) so that a thread slowed by other work does not hold up the rest.
    """
    nchunk = SCATTER_CHUNKS_PER_THREAD * numba.get_num_threads()
    acc = np.zeros((nchunk, geom[5], geom[2], 2))
    with dynamic_chunks(1):
        _scatter(x, y, v, w, use_w, mean, local, runs, *geom, acc)
    total = acc.sum(axis=0)
    return np.ascontiguousarray(total[:, :, 0]), np.ascontiguousarray(total[:, :, 1])


@njit(cache=True, parallel=True, error_model="numpy")
def _finish(num, den, mean, fill):
    out = np.empty_like(num)
    flat_n = num.ravel()
    flat_d = den.ravel()
    flat_o = out.ravel()
    for k in prange(flat_n.size):
        d = flat_d[k]
        if d > 0.0:
            q = flat_n[k] / d
            if mean == 1:
                q = np.exp(q)
            elif mean == 2:
                q = 1.0 / q
            flat_o[k] = q
        else:
            flat_o[k] = fill
    return out


def markers_to_grid(grid: StaggeredGrid, family: str, x, y, values, *, mean: str = "arithmetic",
                    weights=None, local: bool = False, fill: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Average marker values onto a node family with bilinear weights.

    Parameters
    ----------
    grid : StaggeredGrid
        The staggered grid.
    family : {"basic", "pressure", "vx", "vy"}
        Target node family.
    x, y : array_like
        Marker coordinates (m), inside the domain.
    values : array_like
        One value per marker (any units; > 0 for the geometric and harmonic means).
    mean : {"arithmetic", "geometric", "harmonic"}, optional
        How values are averaged: ``sum(w v) / sum(w)``,
        ``exp(sum(w log v) / sum(w))`` or ``sum(w) / sum(w / v)``.
    weights : array_like, optional
        Extra per-marker weight (>= 0), multiplied into the bilinear one; e.g.
        ``rho * c`` (J/(m^3 K)) to average temperature by heat content.
    local : bool, optional
        If True, each marker contributes only to its nearest node (one-cell
        averaging); default False (four surrounding nodes).
    fill : float, optional
        Value for nodes that no marker reaches. If None (default), such nodes
        raise a ValueError; pass ``np.nan`` to mark them explicitly.

    Returns
    -------
    field : ndarray
        The averaged field, shape ``grid.shape(family)``, units of ``values``.
    weight_sum : ndarray
        Sum of the (bilinear x extra) weights at each node (dimensionless, or
        the units of ``weights``); zero where no marker contributes.

    Examples
    --------
    >>> g = StaggeredGrid(2, 2, width=1.0, height=1.0)
    >>> x = np.array([0.25, 0.75, 0.25, 0.75]); y = np.array([0.25, 0.25, 0.75, 0.75])
    >>> f, w = markers_to_grid(g, "basic", x, y, np.array([1.0, 3.0, 1.0, 3.0]))
    >>> f[1]
    array([1., 2., 3.])
    >>> float(w.sum())
    4.0
    """
    code = _MEAN_CODE[check_choice("mean", mean, MEANS)]
    x, y = check_positions(grid, x, y)
    if np.shape(values) != x.shape:
        raise ValueError(f"values must have one entry per marker, shape {x.shape}, got shape {np.shape(values)}")
    values = np.ascontiguousarray(check_finite("values", values))
    if code != 0:
        check_positive("values", values, f"(for the {mean} mean)")
    if weights is None:
        w = values  # unused placeholder of the right type
        use_w = False
    else:
        if np.shape(weights) != x.shape:
            raise ValueError(f"weights must have one entry per marker, shape {x.shape}, got shape {np.shape(weights)}")
        w = np.ascontiguousarray(check_positive("weights", weights, allow_zero=True))
        use_w = True
    geom = family_geometry(grid, family)
    num, den = _scatter_add(x, y, values, w, use_w, code, bool(local), family == "basic", geom)
    empty = int(np.count_nonzero(den <= 0.0))
    if empty and fill is None:
        raise ValueError(
            f"markers_to_grid: {empty} of {den.size} {family} nodes have no marker within reach "
            f"(local={bool(local)}); add markers (population control) or pass fill=<value> (np.nan to mark them)"
        )
    out = _finish(num, den, code, np.nan if fill is None else float(fill))
    return out, den
