"""Transfers between node families and markers (Gerya 2010, ch. 8).

* :func:`grid_to_markers`: bilinear interpolation from the four nodes of a
  family around each marker. In the half cell along the domain edge where a
  family has no boundary node (pressure nodes, vx in y, vy in x) the nearest
  interpolation cell is extended, i.e. the field is extrapolated linearly, so
  the transfer is exact for any linear field everywhere.
* :func:`markers_to_grid`: weighted averaging (Gerya 2019, ch. 8). A marker
  contributes to the four nodes around it with bilinear weights
  ``w = (1 - |x - x_n| / dx) (1 - |y - y_n| / dy)`` (its local coordinates
  clipped to the cell, so weights stay in ``[0, 1]``), optionally times a
  per-marker weight (``rho * c`` for temperature); the node value is the
  arithmetic, geometric or harmonic mean of the marker values with those
  weights. ``local=True`` is the one-cell variant: a marker contributes only to
  its nearest node, with the same bilinear weight.

Both check the marker positions inside their one pass (NaN or outside the
domain raises). Each kernel is a serial range kernel plus a parallel chunk
driver (:func:`~litholab.markers.locate.run_kernel`); below the
``min_markers`` of the :class:`~litholab.parallel.ParallelPolicy` given as
``parallel=`` they run on the calling thread. The scatter-add of :func:`markers_to_grid` sums runs of
consecutive markers with the same interpolation cell (or nearest node) in
registers, which pays for a swarm kept sorted by cell and quadrant
(:meth:`~litholab.markers.swarm.MarkerSwarm.sort_by_cell`; the generators and
population control leave it so: runs of about ten markers for every family).
In parallel, each of ``SCATTER_CHUNKS_PER_THREAD`` chunks per thread sums
into its own band of rows; an unsorted swarm falls back to full-grid buffers
per chunk.

The means (family ``marker_mean`` of :mod:`litholab.registry`) are
quasi-arithmetic means, a :class:`MarkerMean` each: ``inverse(sum w
forward(v) / sum w)``. The geometric mean transforms with ``log`` and ``exp``,
the harmonic with the reciprocal both ways; the transforms run vectorised in
numpy, once per marker and once per node, around the one weighted arithmetic
scatter. A user registers another transform pair without editing litholab:

>>> from litholab.registry import register, unregister
>>> rms = register("marker_mean", "doctest-rms", MarkerMean("doctest-rms", np.square, np.sqrt),
...                description="root mean square, for a doctest")
>>> g = StaggeredGrid(2, 2, width=1.0, height=1.0)
>>> f, _ = markers_to_grid(g, "pressure", [0.25, 0.25], [0.25, 0.25], [3.0, 4.0], mean="doctest-rms", fill=0.0)
>>> round(float(f[0, 0] ** 2), 12)  # (3^2 + 4^2) / 2
12.5
>>> unregister("marker_mean", "doctest-rms")
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numba
import numpy as np
from numba import njit, prange

from ..grid import StaggeredGrid
from ..parallel import ParallelPolicy
from ..registry import check_name, get, names, register
from ..validation import check_finite, check_positive
from .locate import (
    as_positions,
    cell_coordinate,
    check_field,
    dynamic_chunks,
    family_geometry,
    outside,
    parallel_pays,
    raise_outside,
    run_kernel,
)


@dataclass(frozen=True)
class MarkerMean:
    """A quasi-arithmetic marker -> grid mean: ``inverse(sum w forward(v) / sum w)``.

    The arithmetic mean of the transformed values, transformed back; the
    transforms run in numpy, the weighted sums in the scatter kernel.

    Parameters
    ----------
    name : str
        What ``mean=`` of :func:`markers_to_grid` calls it.
    forward, inverse : callable, optional
        Vectorised functions ``ndarray -> ndarray`` (numpy ufuncs or the like),
        ``inverse`` undoing ``forward``; None (both) is the arithmetic mean.
    positive : bool, optional
        The values must be > 0 (the domain of ``forward``, e.g. ``log``).
    """

    name: str
    forward: Callable | None = None
    inverse: Callable | None = None
    positive: bool = False

    def __post_init__(self):
        if (self.forward is None) != (self.inverse is None):
            raise ValueError(f"marker mean {self.name!r}: forward and inverse must be given together, "
                             f"got forward={self.forward!r}, inverse={self.inverse!r}")
        for label in ("forward", "inverse"):
            fn = getattr(self, label)
            if fn is not None and not callable(fn):
                raise ValueError(f"marker mean {self.name!r}: {label} must be a callable ndarray -> ndarray, "
                                 f"got {fn!r}")


register("marker_mean", "arithmetic", MarkerMean("arithmetic"),
         description="weighted arithmetic mean (density, heat capacity; an upper bound of a mixture's viscosity)")
register("marker_mean", "geometric", MarkerMean("geometric", np.log, np.exp, positive=True),
         description="weighted geometric mean, of the logarithms (viscosity between the two bounds)")
register("marker_mean", "harmonic", MarkerMean("harmonic", np.reciprocal, np.reciprocal, positive=True),
         description="weighted harmonic mean (layers in series; a lower bound of a mixture's viscosity)")
register("viscosity_stencil", "bilinear", False,
         description="the markers of the four cells around a node, with bilinear weights")
register("viscosity_stencil", "local", True,
         description="only the markers nearest to the node (one-cell averaging): a viscosity jump stays sharper")

#: The built-in mean names (:func:`litholab.registry.names` lists the registered ones).
MEANS = names("marker_mean")


def marker_mean(name: str, parameter: str = "mean") -> MarkerMean:
    """The registered marker -> grid mean ``name``; an unknown name raises naming ``parameter``."""
    return get("marker_mean", check_name("marker_mean", name, parameter))


#: Chunks of markers per numba thread in the parallel scatter, each with its band of rows (see :func:`_scatter_add`).
SCATTER_CHUNKS_PER_THREAD = 16


@njit(cache=True, inline="always", error_model="numpy")
def bilinear_at(field, x0, dx, nc, y0, dy, nr, x, y):
    """Bilinear value of ``field`` (one family, shape ``(nr, nc)``) at ``(x, y)``."""
    j, fx = cell_coordinate(x, x0, dx, nc)
    i, fy = cell_coordinate(y, y0, dy, nr)
    return ((1.0 - fy) * ((1.0 - fx) * field[i, j] + fx * field[i, j + 1])
            + fy * ((1.0 - fx) * field[i + 1, j] + fx * field[i + 1, j + 1]))


@njit(cache=True, error_model="numpy")
def _gather_range(field, x0, dx, nc, y0, dy, nr, x, y, bx0, bx1, by0, by1, out, start, stop):
    # the position check is fused: points outside the box ``b*`` (or NaN) are counted, and
    # their (clamped, hence in-bounds) values discarded by the caller, which raises
    bad = 0
    for k in range(np.uint64(start), np.uint64(stop)):
        if outside(x[k], y[k], bx0, bx1, by0, by1):
            bad += 1
        out[k] = bilinear_at(field, x0, dx, nc, y0, dy, nr, x[k], y[k])
    return bad


@njit(cache=True, parallel=True)
def _gather_chunks(field, x0, dx, nc, y0, dy, nr, x, y, bx0, bx1, by0, by1, out, nchunk):
    m = x.size
    bad = 0
    for c in prange(nchunk):
        bad += _gather_range(field, x0, dx, nc, y0, dy, nr, x, y, bx0, bx1, by0, by1, out,
                             c * m // nchunk, (c + 1) * m // nchunk)
    return bad


def grid_to_markers(grid: StaggeredGrid, family: str, field: np.ndarray, x, y, *,
                    parallel: ParallelPolicy | None = None) -> np.ndarray:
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
    parallel : ParallelPolicy, optional
        Thread policy of the gather; None is :data:`litholab.parallel.DEFAULT`.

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
    x, y = as_positions(x, y)
    out = np.empty(x.size)
    bad = run_kernel(_gather_range, _gather_chunks, x.size, field, *family_geometry(grid, family), x, y,
                     grid.x0, grid.x1, grid.y0, grid.y1, out, parallel=parallel)
    if bad:
        raise_outside(grid, x, y, bad)
    return out


@njit(cache=True, error_model="numpy")
def _scatter_range(x, y, v, w, use_w, local, start, stop, x0, dx, nc, y0, dy, nr, bx0, bx1, by0, by1,
                   acc, row0):
    """Weighted sums of markers ``start .. stop - 1`` into ``acc``, which holds family rows ``row0 ..``.

    Runs of consecutive markers with the same interpolation cell (four-cell
    averaging) or the same nearest node (``local``) are summed in registers
    and added to the nodes once per run: a swarm sorted by cell and quadrant
    (:meth:`~litholab.markers.swarm.MarkerSwarm.sort_by_cell`) has runs of
    about ten markers for every family. Returns ``(bad, stray)``: markers
    outside the box ``b*`` or NaN, and markers whose nodes lie outside
    ``acc``'s rows; both are skipped (the callers raise, or redo the range
    with a full-grid ``acc``).
    """
    rows = acc.shape[0]
    idx = 1.0 / dx
    idy = 1.0 / dy
    ci = -1
    cj = -1
    s00 = s01 = s10 = s11 = 0.0
    d00 = d01 = d10 = d11 = 0.0
    bad = 0
    stray = 0
    for k in range(np.uint64(start), np.uint64(stop)):
        if outside(x[k], y[k], bx0, bx1, by0, by1):
            bad += 1
            continue
        wk = w[k] if use_w else 1.0
        val = v[k]
        if local:
            # the nearest node (t + 1/2 >= 0 for every family inside the domain: int() is floor)
            t = (x[k] - x0) * idx
            r = (y[k] - y0) * idy
            j = min(int(t + 0.5), nc - 1)
            i = min(int(r + 0.5), nr - 1)
            if i < row0 or i >= row0 + rows:
                stray += 1
                continue
            if i != ci or j != cj:
                if ci >= 0:
                    acc[ci - row0, cj, 0] += s00
                    acc[ci - row0, cj, 1] += d00
                ci, cj = i, j
                s00 = d00 = 0.0
            wt = max(0.0, 1.0 - abs(t - j)) * max(0.0, 1.0 - abs(r - i)) * wk
            s00 += wt * val
            d00 += wt
            continue
        j, fx = cell_coordinate(x[k], x0, dx, nc)
        i, fy = cell_coordinate(y[k], y0, dy, nr)
        if i < row0 or i + 1 >= row0 + rows:
            stray += 1
            continue
        if i != ci or j != cj:
            if ci >= 0:
                _flush(acc, ci - row0, cj, s00, s01, s10, s11, d00, d01, d10, d11)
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
        if local:
            acc[ci - row0, cj, 0] += s00
            acc[ci - row0, cj, 1] += d00
        else:
            _flush(acc, ci - row0, cj, s00, s01, s10, s11, d00, d01, d10, d11)
    return bad, stray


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


@njit(cache=True)
def _bands(y, y0, dy, nr, nc, nchunk):
    """First family row and buffer offsets of each chunk's band of rows (a swarm sorted by cell).

    A chunk's band spans the interpolation rows of its first and last marker,
    one row more on each side (round-off at a cell edge), and the row above.
    """
    m = y.size
    row0 = np.zeros(nchunk, dtype=np.int64)
    offset = np.zeros(nchunk + 1, dtype=np.int64)
    for c in range(nchunk):
        k0 = c * m // nchunk
        k1 = (c + 1) * m // nchunk
        if k1 > k0:
            r0 = min(max(int(np.floor((y[k0] - y0) / dy)), 0), nr - 2) if np.isfinite(y[k0]) else 0
            r1 = min(max(int(np.floor((y[k1 - 1] - y0) / dy)), 0), nr - 2) if np.isfinite(y[k1 - 1]) else 0
            row0[c] = max(min(r0, r1) - 1, 0)
            offset[c + 1] = (min(max(r0, r1) + 2, nr - 1) - row0[c] + 1) * nc * 2
        offset[c + 1] += offset[c]
    return row0, offset


@njit(cache=True)
def _add_bands(buf, row0, offset, nr, nc):
    out = np.zeros((nr, nc, 2))
    for c in range(row0.size):
        rows = (offset[c + 1] - offset[c]) // (nc * 2)
        out[row0[c]:row0[c] + rows] += buf[offset[c]:offset[c + 1]].reshape((rows, nc, 2))
    return out


@njit(cache=True, parallel=True)
def _scatter_bands(x, y, v, w, use_w, local, x0, dx, nc, y0, dy, nr, bx0, bx1, by0, by1,
                   buf, row0, offset, counts):
    """Parallel scatter of a swarm sorted by cell: chunk ``c`` sums into its own band of rows of ``buf``.

    ``counts[c]`` receives ``(bad, stray)`` of the chunk; ``stray > 0``
    (markers outside their chunk's band: the swarm is not sorted) makes the
    caller use :func:`_scatter_buffers` instead.
    """
    m = x.size
    nchunk = row0.size
    for c in prange(nchunk):
        rows = (offset[c + 1] - offset[c]) // (nc * 2)
        band = buf[offset[c]:offset[c + 1]].reshape((rows, nc, 2))
        counts[c, 0], counts[c, 1] = _scatter_range(x, y, v, w, use_w, local, c * m // nchunk,
                                                    (c + 1) * m // nchunk, x0, dx, nc, y0, dy, nr,
                                                    bx0, bx1, by0, by1, band, row0[c])


@njit(cache=True, parallel=True)
def _scatter_buffers(x, y, v, w, use_w, local, x0, dx, nc, y0, dy, nr, bx0, bx1, by0, by1, acc, counts):
    """Parallel scatter of any swarm: chunk ``c`` sums into its own full-grid buffer ``acc[c]``."""
    m = x.size
    nchunk = acc.shape[0]
    for c in prange(nchunk):
        counts[c, 0], counts[c, 1] = _scatter_range(x, y, v, w, use_w, local, c * m // nchunk,
                                                    (c + 1) * m // nchunk, x0, dx, nc, y0, dy, nr,
                                                    bx0, bx1, by0, by1, acc[c], 0)


def _scatter_add(grid, family, x, y, v, w, use_w, local, parallel) -> tuple[np.ndarray, np.ndarray, int]:
    """Weighted sums ``(sum w v, sum w)`` on the family's nodes and the number of markers outside.

    One thread (small swarms, or numba on one thread): one pass straight into
    the field. In parallel, the markers are split into
    ``SCATTER_CHUNKS_PER_THREAD`` chunks per thread, handed out dynamically (a
    thread slowed by other work does not hold up the rest); each sums into a
    band of rows (:func:`_scatter_bands`) or, when the swarm is not sorted by
    cell, its own full-grid buffer (:func:`_scatter_buffers`).
    """
    x0, dx, nc, y0, dy, nr = family_geometry(grid, family)
    args = (x, y, v, w, use_w, local, x0, dx, nc, y0, dy, nr, grid.x0, grid.x1, grid.y0, grid.y1)
    if not parallel_pays(x.size, parallel):
        acc = np.zeros((nr, nc, 2))
        bad, _ = _scatter_range(*args[:6], 0, x.size, *args[6:], acc, 0)
        return acc[:, :, 0].copy(), acc[:, :, 1].copy(), int(bad)
    nchunk = SCATTER_CHUNKS_PER_THREAD * numba.get_num_threads()
    counts = np.zeros((nchunk, 2), dtype=np.int64)
    row0, offset = _bands(y, y0, dy, nr, nc, nchunk)
    buf = np.zeros(offset[-1])
    with dynamic_chunks(1):
        _scatter_bands(*args, buf, row0, offset, counts)
    if counts[:, 1].any():
        acc = np.zeros((nchunk, nr, nc, 2))
        with dynamic_chunks(1):
            _scatter_buffers(*args, acc, counts)
        acc = acc.sum(axis=0)
    else:
        acc = _add_bands(buf, row0, offset, nr, nc)
    bad = int(counts[:, 0].sum())
    return acc[:, :, 0].copy(), acc[:, :, 1].copy(), bad


def markers_to_grid(grid: StaggeredGrid, family: str, x, y, values, *, mean: str = "arithmetic",
                    weights=None, local: bool = False, fill: float | None = None,
                    parallel: ParallelPolicy | None = None) -> tuple[np.ndarray, np.ndarray]:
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
    mean : str, optional
        A registered :class:`MarkerMean`, how values are averaged:
        ``"arithmetic"`` (default) ``sum(w v) / sum(w)``, ``"geometric"``
        ``exp(sum(w log v) / sum(w))``, ``"harmonic"`` ``sum(w) / sum(w / v)``,
        or a user's.
    weights : array_like, optional
        Extra per-marker weight (>= 0), multiplied into the bilinear one; e.g.
        ``rho * c`` (J/(m^3 K)) to average temperature by heat content.
    local : bool, optional
        If True, each marker contributes only to its nearest node (one-cell
        averaging); default False (four surrounding nodes).
    fill : float, optional
        Value for nodes that no marker reaches. If None (default), such nodes
        raise a ValueError; pass ``np.nan`` to mark them explicitly.
    parallel : ParallelPolicy, optional
        When the scatter runs on numba's threads (:data:`litholab.parallel.DEFAULT` if None).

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
    spec = marker_mean(mean)
    grid.family(family)  # validates the name
    x, y = as_positions(x, y)
    if np.shape(values) != x.shape:
        raise ValueError(f"values must have one entry per marker, shape {x.shape}, got shape {np.shape(values)}")
    values = np.ascontiguousarray(check_finite("values", values))
    if spec.positive:
        check_positive("values", values, f"(for the {mean} mean)")
    if weights is None:
        w = values  # unused placeholder of the right type
        use_w = False
    else:
        if np.shape(weights) != x.shape:
            raise ValueError(f"weights must have one entry per marker, shape {x.shape}, got shape {np.shape(weights)}")
        w = np.ascontiguousarray(check_positive("weights", weights, allow_zero=True))
        use_w = True
    # the transforms run vectorised in numpy, outside the scatter kernel
    transformed = values if spec.forward is None else _transform(spec, "forward", values)
    num, den, bad = _scatter_add(grid, family, x, y, transformed, w, use_w, bool(local), parallel)
    if bad:
        raise_outside(grid, x, y, bad)
    reached = den > 0.0
    empty = den.size - int(np.count_nonzero(reached))
    if empty and fill is None:
        raise ValueError(
            f"markers_to_grid: {empty} of {den.size} {family} nodes have no marker within reach "
            f"(local={bool(local)}); add markers: population control (a Model has it unless population=None; "
            f"PopulationControl(min_per_cell=...)), or, calling markers_to_grid directly, fill=<value> (np.nan to "
            f"mark them)"
        )
    if not empty:
        out = num / den
        return (out if spec.inverse is None else _transform(spec, "inverse", out)), den
    out = np.full_like(num, float(fill))
    if spec.inverse is None:
        out[reached] = num[reached] / den[reached]
    else:
        out[reached] = _transform(spec, "inverse", num[reached] / den[reached])
    return out, den


def _transform(spec: MarkerMean, which: str, values: np.ndarray) -> np.ndarray:
    """``spec.forward(values)`` or ``spec.inverse(values)`` as a float64 array of the same shape."""
    out = np.ascontiguousarray(getattr(spec, which)(values), dtype=np.float64)
    if out.shape != values.shape:
        raise ValueError(f"marker mean {spec.name!r}: {which} must return an array of the shape of its input "
                         f"{values.shape}, got shape {out.shape}")
    return out
