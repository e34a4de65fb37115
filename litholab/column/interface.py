"""1D interface tracking: layer boundaries carried as depths, the exact alternative to markers in 1D.

Each column keeps the depths of its layer interfaces (increasing) and the
material of every layer (top to bottom). A step moves every interface up by the
column's displacement; interfaces that reach the surface are eroded away (the
layer above them is gone); interfaces pushed below the base are kept, so that
rock buried past the base comes back when exhumation resumes; the rock below
the deepest interface is the bottom layer. During deposition, a new interface
is inserted at the old surface with the sediment above it (once: a sediment
layer at the top simply thickens).

Node material fractions are the exact share of each layer in the node's control
volume ``[z_i - dz/2, z_i + dz/2]`` (clipped to the column), so an interface
is represented to within one control volume and never smears.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange


@njit(cache=True, inline="always")
def _move_column(j, depth, count, layer_material, d, top_material):
    """Move the interfaces of column ``j`` up by ``d`` (m); erode those above the surface, insert sediment."""
    n = count[j]
    for q in range(n):
        depth[j, q] -= d
    r = 0
    while r < n and depth[j, r] <= 0.0:
        r += 1
    if r:
        for q in range(n - r):
            depth[j, q] = depth[j, q + r]
        for q in range(n - r + 1):
            layer_material[j, q] = layer_material[j, q + r]
        n -= r
    if d < 0.0 and top_material[j] >= 0 and layer_material[j, 0] != top_material[j]:
        for q in range(n, 0, -1):
            depth[j, q] = depth[j, q - 1]
        for q in range(n + 1, 0, -1):
            layer_material[j, q] = layer_material[j, q - 1]
        depth[j, 0] = -d
        layer_material[j, 0] = top_material[j]
        n += 1
    count[j] = n


@njit(cache=True)
def _move(depth, count, layer_material, displacement, top_material):
    for j in range(depth.shape[0]):
        _move_column(j, depth, count, layer_material, displacement[j], top_material)


@njit(cache=True, inline="always")
def _mix_node(j, i, depth, count, layer_material, dz, thickness, values, out):
    """Properties of node ``i`` of column ``j``: ``values[p, m]`` averaged over its control volume's layers.

    The layer shares are those of :func:`_fractions`, accumulated in the same
    order, so a node inside one layer gets that layer's value exactly.
    """
    n = count[j]
    a = max(0.0, (i - 0.5) * dz)
    b = min(thickness, (i + 0.5) * dz)
    width = b - a
    q = 0
    while q < n and depth[j, q] <= a:
        q += 1
    for p in range(values.shape[0]):
        total = 0.0
        start = a
        r = q
        while r < n and depth[j, r] < b:
            total += (depth[j, r] - start) / width * values[p, layer_material[j, r]]
            start = depth[j, r]
            r += 1
        out[p, i, j] = total + (b - start) / width * values[p, layer_material[j, r]]


@njit(cache=True, parallel=True)
def mix_layers(depth, count, layer_material, dz, values, out):
    """Node properties of every column from its layers, into ``out`` (numba, parallel over columns).

    Parameters
    ----------
    depth, count, layer_material : ndarray
        The state of an :class:`InterfaceTracker`.
    dz : float
        Node spacing (m).
    values : ndarray, shape (nprop, nmat)
        Property ``p`` of material ``m`` (SI units).
    out : ndarray, shape (nprop, nlev, ncol)
        Level-major node properties, overwritten: the control-volume average
        of each property over the layers.
    """
    nlev, ncol = out.shape[1], out.shape[2]
    thickness = dz * (nlev - 1)
    for j in prange(ncol):
        for i in range(nlev):
            _mix_node(j, i, depth, count, layer_material, dz, thickness, values, out)


@njit(cache=True, inline="always")
def _remix_span(j, lo, hi, depth, count, layer_material, dz, thickness, values, out):
    """Recompute the nodes of column ``j`` whose control volumes meet ``[lo, hi]`` (m), one node wider each side."""
    nlev = out.shape[1]
    if hi < 0.0 or lo > thickness:
        return
    first = max(0, int(math.ceil(lo / dz - 0.5)) - 1)
    last = min(nlev - 1, int(math.floor(hi / dz + 0.5)) + 1)
    for i in range(first, last + 1):
        _mix_node(j, i, depth, count, layer_material, dz, thickness, values, out)


@njit(cache=True, parallel=True)
def move_and_mix(depth, count, layer_material, displacement, top_material, dz, values, out):
    """Move the interfaces (as :meth:`InterfaceTracker.step`) and update only the node properties that change.

    A node's layer shares change only where an interface swept through its
    control volume: between each interface's old and new depth, and in the
    top ``|displacement|`` (erosion of interfaces, deposition). Those nodes are
    recomputed as :func:`mix_layers` does; all others keep their values, so
    ``out`` equals a full :func:`mix_layers` afterwards. Parallel over columns.
    """
    thickness = dz * (out.shape[1] - 1)
    for j in prange(depth.shape[0]):
        _move_and_remix_column(j, depth, count, layer_material, displacement[j], top_material, dz, thickness,
                               values, out)


@njit(cache=True, inline="always")
def _move_and_remix_column(j, depth, count, layer_material, d, top_material, dz, thickness, values, out):
    """Column ``j`` of :func:`move_and_mix`."""
    if d == 0.0:
        return
    _move_column(j, depth, count, layer_material, d, top_material)
    _remix_span(j, 0.0, abs(d), depth, count, layer_material, dz, thickness, values, out)
    for q in range(count[j]):
        z = depth[j, q]
        _remix_span(j, z + min(d, 0.0), z + max(d, 0.0), depth, count, layer_material, dz, thickness, values, out)


@njit(cache=True)
def move_and_mix_serial(depth, count, layer_material, displacement, top_material, dz, values, out):
    """:func:`move_and_mix` on the calling thread only (small batches: no worker launch)."""
    thickness = dz * (out.shape[1] - 1)
    for j in range(depth.shape[0]):
        _move_and_remix_column(j, depth, count, layer_material, displacement[j], top_material, dz, thickness,
                               values, out)


@njit(cache=True)
def mix_layers_serial(depth, count, layer_material, dz, values, out):
    """:func:`mix_layers` on the calling thread only (small batches: no worker launch)."""
    nlev, ncol = out.shape[1], out.shape[2]
    thickness = dz * (nlev - 1)
    for j in range(ncol):
        for i in range(nlev):
            _mix_node(j, i, depth, count, layer_material, dz, thickness, values, out)


@njit(cache=True)
def _material_at(depth, count, layer_material, query):
    out = np.empty(depth.shape[0], dtype=np.int64)
    for j in range(depth.shape[0]):
        z = max(query[j], 0.0)
        layer = 0
        while layer < count[j] and depth[j, layer] <= z:
            layer += 1
        out[j] = layer_material[j, layer]
    return out


@njit(cache=True)
def _fractions(depth, count, layer_material, dz, nlev, nmat):
    ncol = depth.shape[0]
    thickness = dz * (nlev - 1)
    out = np.zeros((ncol, nmat, nlev))
    for j in range(ncol):
        q = 0
        n = count[j]
        for i in range(nlev):
            a = max(0.0, (i - 0.5) * dz)
            b = min(thickness, (i + 0.5) * dz)
            width = b - a
            while q < n and depth[j, q] <= a:
                q += 1
            start = a
            p = q
            while p < n and depth[j, p] < b:
                out[j, layer_material[j, p], i] += (depth[j, p] - start) / width
                start = depth[j, p]
                p += 1
            out[j, layer_material[j, p], i] += (b - start) / width
    return out


class InterfaceTracker:
    """Layer interfaces of a batch of columns, moved with the rock.

    Parameters
    ----------
    interfaces : ndarray, shape (ncol, nlayers - 1)
        Initial interface depths (m), increasing along each column.
    layer_materials : array_like of int, shape (nlayers,)
        Material id of each layer, top to bottom.
    top_material : ndarray of int, shape (ncol,)
        Material deposited at the surface when the rate is negative (-1: none).

    Examples
    --------
    >>> t = InterfaceTracker(np.array([[150.0]]), [0, 1], np.array([-1]))
    >>> t.step(np.array([100.0]))
    >>> t.depths()
    [array([50.])]
    >>> t.fractions(100.0, 3, 2)[0]    # 50 m bounds node 0's control volume [0, 50] m
    array([[1., 0., 0.],
           [0., 1., 1.]])
    """

    #: What a restart file keeps (:mod:`litholab.persist`): the interfaces and the layers between them.
    restart_fields = ("depth", "count", "layer_material")

    def __init__(self, interfaces, layer_materials, top_material, *, capacity: int | None = None):
        interfaces = np.atleast_2d(np.asarray(interfaces, dtype=float))
        ncol, nif = interfaces.shape
        cap = capacity or nif + 8
        self.depth = np.full((ncol, cap), np.inf)
        self.depth[:, :nif] = interfaces
        self.count = np.full(ncol, nif, dtype=np.int64)
        self.layer_material = np.zeros((ncol, cap + 1), dtype=np.int64)
        self.layer_material[:, : nif + 1] = np.asarray(layer_materials, dtype=np.int64)[None, :]
        self.top_material = np.asarray(top_material, dtype=np.int64)

    def _grow(self):
        ncol, cap = self.depth.shape
        depth = np.full((ncol, 2 * cap), np.inf)
        depth[:, :cap] = self.depth
        lm = np.zeros((ncol, 2 * cap + 1), dtype=np.int64)
        lm[:, : cap + 1] = self.layer_material
        self.depth, self.layer_material = depth, lm

    def _reserve(self):
        if self.count.max() + 1 >= self.depth.shape[1]:
            self._grow()

    def step(self, displacement: np.ndarray) -> None:
        """Move the interfaces up by ``displacement`` (m per column; negative: deposition)."""
        self._reserve()
        _move(self.depth, self.count, self.layer_material, np.ascontiguousarray(displacement, dtype=float),
              self.top_material)

    def step_and_mix(self, displacement: np.ndarray, dz: float, values: np.ndarray, out: np.ndarray, *,
                     parallel: bool = True) -> None:
        """:meth:`step`, updating the level-major node properties ``out`` (nprop, nlev, ncol) where they change.

        ``out`` must hold :meth:`mix` of the state before the step; ``values``
        is (nprop, nmat) in SI units (see :func:`move_and_mix`); ``parallel``
        False runs its serial version (for small batches: no thread launch).
        """
        self._reserve()
        (move_and_mix if parallel else move_and_mix_serial)(self.depth, self.count, self.layer_material,
                                                            np.ascontiguousarray(displacement, dtype=float),
                     self.top_material, float(dz), values, out)

    def mix(self, dz: float, values: np.ndarray, out: np.ndarray, *, parallel: bool = True) -> np.ndarray:
        """Node properties (control-volume averages of ``values`` (nprop, nmat)) into ``out`` (nprop, nlev, ncol)."""
        (mix_layers if parallel else mix_layers_serial)(self.depth, self.count, self.layer_material, float(dz), values,
                                                        out)
        return out

    def material_at(self, depth) -> np.ndarray:
        """Material id of the layer at ``depth`` (m below the surface, per column; clipped at 0), shape (ncol,).

        Examples
        --------
        >>> t = InterfaceTracker(np.array([[150.0]]), [0, 1], np.array([-1]))
        >>> t.material_at(np.array([100.0])), t.material_at(np.array([150.0]))
        (array([0]), array([1]))
        """
        query = np.broadcast_to(np.asarray(depth, dtype=float), self.count.shape)
        return _material_at(self.depth, self.count, self.layer_material, np.ascontiguousarray(query))

    def depths(self) -> list[np.ndarray]:
        """Current interface depths of each column (m)."""
        return [self.depth[j, : self.count[j]].copy() for j in range(self.count.size)]

    def fractions(self, dz: float, nlev: int, nmat: int) -> np.ndarray:
        """Material volume fractions of each node's control volume, shape (ncol, nmat, nlev)."""
        return _fractions(self.depth, self.count, self.layer_material, float(dz), int(nlev), int(nmat))
