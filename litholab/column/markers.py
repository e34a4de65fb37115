"""Lagrangian markers in a batch of exhuming columns.

Markers carry the rock type (material id) of the rock they sit in. All columns
share flat, capacity-managed arrays (``depth``, ``column``, ``material``); the
numba kernels loop over markers, never Python.

Per step (:meth:`ColumnMarkers.step`):

1. advection: every marker of column ``j`` moves up by the column's
   displacement (the caller integrates it with a tableau of the registry
   family ``integrator``, see :func:`litholab.column.exhumation.stage_velocity`); markers that leave
   through the surface (exhumation) or the base (burial) are deleted;
2. injection at the inflow boundary (the base while rock moves up, the surface
   during deposition): new markers continue the regular lattice of spacing
   ``dz / per_cell`` from the outermost marker to the boundary, with the base
   material or the sediment;
3. a safeguard fills any cell that still holds fewer than ``min_per_cell``
   markers (e.g. after a step longer than a cell) with ``per_cell`` evenly
   spaced markers of the material dominant there;
4. marker -> node: weighted averaging (Gerya 2019, ch. 8),
   weight ``1 - |z_m - z_i| / dz`` for the two nodes bounding the marker's cell,
   accumulated per material into node volume fractions.

The rock at a depth (:meth:`ColumnMarkers.material_at`, the surface rock type)
is that of the nearest marker, not a node average.

Marker temperature is not carried: it is interpolated from the nodes
(:meth:`ColumnMarkers.interpolate`) when written.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, inline="always")
def _flush_run(j, m, c, a0, a1, count, lo, hi, weights, counts, zmin, zmax):
    """Add a run of markers of column ``j``, material ``m`` in cell ``c`` (weights ``a0, a1``, extremes ``lo, hi``)."""
    weights[j, m, c] += a0
    weights[j, m, c + 1] += a1
    counts[j, c] += count
    zmin[j] = min(zmin[j], lo)
    zmax[j] = max(zmax[j], hi)


@njit(cache=True)
def _move_and_weigh(depth, column, material, n, displacement, thickness, dz, nmat, nlev, exit_depth,
                    exit_material):
    """One pass over the markers: move, delete leavers (compacting in place), and accumulate.

    Returns the new count, per-column depth extremes, the averaging weights per
    material at the nodes (``1 - |z_m - z_i| / dz`` for the two nodes of the
    marker's cell) and the markers per cell. Markers are mostly stored in depth
    order (lattice order; injection appends at the inflow end), so consecutive
    markers share a (column, material, cell) run, summed in registers.
    ``exit_depth`` / ``exit_material`` (per column, updated in place) keep the
    marker that left through the surface nearest to it (depth < 0), so that
    the rock at the surface is known between the last marker out and the
    next one.
    """
    ncol = displacement.size
    zmin = np.full(ncol, np.inf)
    zmax = np.full(ncol, -np.inf)
    weights = np.zeros((ncol, nmat, nlev))
    counts = np.zeros((ncol, nlev - 1), dtype=np.int64)
    inv_dz = 1.0 / dz
    pj, pm, pc = -1, -1, -1
    a0, a1, cnt = 0.0, 0.0, 0
    lo, hi = np.inf, -np.inf  # extremes of the current run, flushed with it (no store-load chain per marker)
    w = 0
    for k in range(n):
        j = column[k]
        z = depth[k] - displacement[j]
        if not (0.0 <= z <= thickness):
            if z < 0.0 and z > exit_depth[j]:
                exit_depth[j] = z
                exit_material[j] = material[k]
            continue
        m = material[k]
        depth[w] = z
        if w != k:
            column[w] = j
            material[w] = m
        w += 1
        x = z * inv_dz
        c = min(int(x), nlev - 2)
        f = x - c
        if j != pj or m != pm or c != pc:
            if pj >= 0:
                _flush_run(pj, pm, pc, a0, a1, cnt, lo, hi, weights, counts, zmin, zmax)
            pj, pm, pc = j, m, c
            a0, a1, cnt = 0.0, 0.0, 0
            lo, hi = np.inf, -np.inf
        a0 += 1.0 - f
        a1 += f
        cnt += 1
        lo = min(lo, z)
        hi = max(hi, z)
    if pj >= 0:
        _flush_run(pj, pm, pc, a0, a1, cnt, lo, hi, weights, counts, zmin, zmax)
    return w, zmin, zmax, weights, counts


@njit(cache=True)
def _inject_plan(zmin, zmax, direction, spacing, thickness):
    """Per column: first new position and count of lattice markers to add."""
    ncol = zmin.size
    start = np.zeros(ncol)
    count = np.zeros(ncol, dtype=np.int64)
    for j in range(ncol):
        if direction[j] > 0:  # inflow at the base
            last = zmax[j] if zmax[j] > -np.inf else -0.5 * spacing
            start[j] = last + spacing
            count[j] = max(0, int(np.floor((thickness - last) / spacing + 1e-9)))
        elif direction[j] < 0:  # inflow at the surface
            first = zmin[j] if zmin[j] < np.inf else thickness + 0.5 * spacing
            start[j] = first - spacing
            count[j] = max(0, int(np.floor(first / spacing + 1e-9)))
    return start, count


@njit(cache=True)
def _inject_fill(depth, column, material, n, start, count, direction, spacing, thickness,
                 base_material, top_material, dz, weights, counts):
    """Append the planned lattice markers and add them to ``weights`` and ``counts``."""
    nlev = weights.shape[2]
    k = n
    for j in range(start.size):
        step = spacing if direction[j] > 0 else -spacing
        mat = base_material[j] if direction[j] > 0 else top_material[j]
        for q in range(count[j]):
            z = min(max(start[j] + q * step, 0.0), thickness)
            depth[k] = z
            column[k] = j
            material[k] = mat
            k += 1
            x = z / dz
            c = min(int(x), nlev - 2)
            f = x - c
            weights[j, mat, c] += 1.0 - f
            weights[j, mat, c + 1] += f
            counts[j, c] += 1
    return k


@njit(cache=True)
def _normalise(weights, counts):
    """Fractions from weights (in place) and the smallest cell count."""
    ncol, nmat, n = weights.shape
    for j in range(ncol):
        for i in range(n):
            total = 0.0
            for m in range(nmat):
                total += weights[j, m, i]
            if total > 0.0:
                for m in range(nmat):
                    weights[j, m, i] /= total
    return counts.min()


@njit(cache=True)
def _nearest_material(depth, column, material, n, query, exit_depth, exit_material):
    """Material of the marker nearest to ``query[j]`` in each column, -1 if none.

    The marker just above the surface (``exit_depth``, ``exit_material``; the
    last leaver under erosion, the next sediment lattice position under
    deposition) counts too.
    """
    ncol = query.size
    best = np.full(ncol, np.inf)
    out = np.full(ncol, -1, dtype=np.int64)
    for j in range(ncol):
        if exit_material[j] >= 0:
            best[j] = abs(exit_depth[j] - query[j])
            out[j] = exit_material[j]
    for k in range(n):
        j = column[k]
        d = abs(depth[k] - query[j])
        if d < best[j]:
            best[j] = d
            out[j] = material[k]
    return out


@njit(cache=True)
def _interpolate(depth, column, n, values, dz):
    nlev = values.shape[1]
    out = np.empty(n)
    for k in range(n):
        x = depth[k] / dz
        c = min(int(x), nlev - 2)
        f = x - c
        out[k] = (1.0 - f) * values[column[k], c] + f * values[column[k], c + 1]
    return out


class ColumnMarkers:
    """Markers of a batch of columns with a regular node spacing.

    Parameters
    ----------
    ncol : int
        Number of columns.
    nlev : int
        Nodes per column (cells = ``nlev - 1``).
    dz : float
        Node spacing (m).
    layer_materials : array_like of int, shape (nlayers,)
        Material id of each layer, top to bottom.
    interfaces : ndarray, shape (ncol, nlayers - 1)
        Depths of the layer interfaces in each column (m), increasing.
    nmat : int
        Number of materials in the table.
    base_material, top_material : ndarray of int, shape (ncol,)
        Material entering at the base while rock moves up, and at the surface
        during deposition (-1: none).
    per_cell : int
        Initial and injected markers per cell (default 40).
    min_per_cell : int
        No cell is left with fewer markers after a step (default 5).

    Examples
    --------
    >>> m = ColumnMarkers(1, 11, 100.0, [0, 1], np.array([[450.0]]), 2,
    ...                   np.array([1]), np.array([-1]), per_cell=4, min_per_cell=2)
    >>> m.size, int(m.counts_per_cell().min())
    (40, 4)
    >>> f = m.step(np.array([30.0]))     # 30 m up: markers leave at the top, enter at the base
    >>> m.size, int(m.counts_per_cell().min()) >= 2
    (40, True)
    """

    #: What a restart file keeps (:mod:`litholab.persist`): the markers (with spare capacity) and the last exits.
    restart_fields = ("_depth", "_column", "_material", "size", "_fractions", "_exit_depth", "_exit_material")

    def __init__(self, ncol, nlev, dz, layer_materials, interfaces, nmat, base_material, top_material,
                 *, per_cell: int = 40, min_per_cell: int = 5):
        self.ncol, self.nlev, self.dz, self.nmat = int(ncol), int(nlev), float(dz), int(nmat)
        self.thickness = self.dz * (self.nlev - 1)
        self.per_cell, self.min_per_cell = int(per_cell), int(min_per_cell)
        self.spacing = self.dz / self.per_cell
        self.base_material = np.asarray(base_material, dtype=np.int32)
        self.top_material = np.asarray(top_material, dtype=np.int32)
        ncell = self.nlev - 1
        per_col = ncell * self.per_cell
        z0 = (np.arange(per_col) + 0.5) * self.spacing
        depth = np.tile(z0, self.ncol)
        column = np.repeat(np.arange(self.ncol, dtype=np.int32), per_col)
        layer = np.sum(depth[:, None] > np.asarray(interfaces, dtype=float)[column], axis=1)
        material = np.asarray(layer_materials, dtype=np.int32)[layer]
        self._allocate(int(depth.size * 1.25) + 64)
        self.size = depth.size
        self._depth[: self.size] = depth
        self._column[: self.size] = column
        self._material[: self.size] = material
        self._fractions = None
        # the marker that left through the surface last (depth < 0, moving with the rock); material -1: none
        self._exit_depth = np.full(self.ncol, -np.inf)
        self._exit_material = np.full(self.ncol, -1, dtype=np.int32)

    def _allocate(self, capacity: int):
        old = getattr(self, "_depth", None)
        n = getattr(self, "size", 0)
        depth = np.empty(capacity)
        column = np.empty(capacity, dtype=np.int32)
        material = np.empty(capacity, dtype=np.int32)
        if old is not None:
            depth[:n], column[:n], material[:n] = self._depth[:n], self._column[:n], self._material[:n]
        self._depth, self._column, self._material = depth, column, material

    @property
    def depth(self) -> np.ndarray:
        """Marker depths below the surface (m), shape (nmarkers,) (a view)."""
        return self._depth[: self.size]

    @property
    def column(self) -> np.ndarray:
        """Column index of each marker (a view)."""
        return self._column[: self.size]

    @property
    def material(self) -> np.ndarray:
        """Material id of each marker (a view)."""
        return self._material[: self.size]

    def _ensure(self, extra: int):
        if self.size + extra > self._depth.size:
            self._allocate(int((self.size + extra) * 1.5) + 64)

    def step(self, displacement: np.ndarray) -> np.ndarray:
        """Move markers up by ``displacement``, delete leavers, inject at the inflow; return node fractions.

        Parameters
        ----------
        displacement : ndarray, shape (ncol,)
            Upward rock displacement of each column over the step (m); negative
            during deposition.

        Returns
        -------
        ndarray, shape (ncol, nmat, nlev)
            Material volume fractions at the nodes (see :meth:`fractions`).
        """
        displacement = np.ascontiguousarray(displacement, dtype=float)
        self._exit_depth -= displacement
        self._exit_material[self._exit_depth >= 0.0] = -1   # buried by deposition: the markers hold the surface
        self.size, zmin, zmax, weights, counts = _move_and_weigh(
            self._depth, self._column, self._material, self.size, displacement, self.thickness, self.dz,
            self.nmat, self.nlev, self._exit_depth, self._exit_material)
        direction = np.sign(displacement)
        start, count = _inject_plan(zmin, zmax, direction, self.spacing, self.thickness)
        total = int(count.sum())
        if total:
            self._ensure(total)
            self.size = _inject_fill(self._depth, self._column, self._material, self.size, start, count, direction,
                                     self.spacing, self.thickness, self.base_material, self.top_material, self.dz,
                                     weights, counts)
        deposit = (direction < 0) & (self.top_material >= 0)
        if deposit.any():
            # above the shallowest marker lies the sediment of the next lattice position (not injected: above 0)
            shallowest = np.where(count > 0, start - (count - 1) * self.spacing, zmin)
            self._exit_depth[deposit] = shallowest[deposit] - self.spacing
            self._exit_material[deposit] = self.top_material[deposit]
        return self._finish(weights, counts)

    def _weigh(self):
        return _move_and_weigh(self._depth, self._column, self._material, self.size, np.zeros(self.ncol),
                               self.thickness, self.dz, self.nmat, self.nlev, self._exit_depth,
                               self._exit_material)[3:]

    def _finish(self, weights, counts) -> np.ndarray:
        if _normalise(weights, counts) < self.min_per_cell:
            self._refill(counts)
            weights, counts = self._weigh()
            _normalise(weights, counts)
        self._fractions = weights
        return weights

    def counts_per_cell(self) -> np.ndarray:
        """Markers in each cell, shape (ncol, nlev - 1)."""
        return self._weigh()[1]

    def fractions(self) -> np.ndarray:
        """Material volume fractions at the nodes by weighted averaging (Gerya 2019, ch. 8), (ncol, nmat, nlev).

        Recomputed from the markers; refills cells below ``min_per_cell`` first
        (see the module notes).
        """
        return self._finish(*self._weigh())

    def _refill(self, counts: np.ndarray) -> None:
        cols, cells = np.nonzero(counts < self.min_per_cell)
        if self._fractions is not None:
            dominant = np.argmax(self._fractions, axis=1)
            mats = dominant[cols, cells]
        else:
            mats = self.base_material[cols]
        add = self.per_cell
        self._ensure(add * cols.size)
        offsets = (np.arange(add) + 0.5) / add
        depth = ((cells[:, None] + offsets[None, :]) * self.dz).ravel()
        n0, n1 = self.size, self.size + depth.size
        self._depth[n0:n1] = depth
        self._column[n0:n1] = np.repeat(cols, add)
        self._material[n0:n1] = np.repeat(mats, add)
        self.size = n1

    def material_at(self, depth) -> np.ndarray:
        """Material id of the marker nearest to ``depth`` (m below the surface) in every column, shape (ncol,).

        Near the surface a marker just above it takes part too: the last one
        to leave through it under erosion, the next lattice position of the
        sediment under deposition (above the shallowest injected marker). So
        the surface rock changes when a rock boundary passes the surface, to
        within half a marker spacing (``dz / per_cell / 2``), and a cover or
        sediment veneer thinner than a cell shows.

        Parameters
        ----------
        depth : float or array_like (ncol,)
            Depth below the surface (m), >= 0.

        Examples
        --------
        >>> m = ColumnMarkers(1, 11, 100.0, [0, 1], np.array([[30.0]]), 2,
        ...                   np.array([1]), np.array([-1]), per_cell=10)
        >>> m.material_at(0.0), m.material_at(35.0)
        (array([0]), array([1]))
        >>> _ = m.step(np.array([29.0]))     # 1 m of the 30 m cover left
        >>> m.material_at(0.0)
        array([0])
        >>> _ = m.step(np.array([2.0]))      # the cover is gone
        >>> m.material_at(0.0)
        array([1])
        """
        query = np.ascontiguousarray(np.broadcast_to(np.asarray(depth, dtype=float), (self.ncol,)))
        return _nearest_material(self._depth, self._column, self._material, self.size, query, self._exit_depth,
                                 self._exit_material)

    def interpolate(self, node_values: np.ndarray) -> np.ndarray:
        """Linear interpolation of a node field (ncol, nlev) to the markers, shape (nmarkers,)."""
        return _interpolate(self._depth, self._column, self.size, np.ascontiguousarray(node_values, dtype=float),
                            self.dz)
