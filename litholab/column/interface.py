"""1D interface tracking: the lecture's simple alternative to markers.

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

import numpy as np
from numba import njit


@njit(cache=True)
def _move(depth, count, layer_material, displacement, top_material):
    ncol = depth.shape[0]
    for j in range(ncol):
        d = displacement[j]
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

    def step(self, displacement: np.ndarray) -> None:
        """Move the interfaces up by ``displacement`` (m per column; negative: deposition)."""
        if self.count.max() + 1 >= self.depth.shape[1]:
            self._grow()
        _move(self.depth, self.count, self.layer_material, np.ascontiguousarray(displacement, dtype=float),
              self.top_material)

    def depths(self) -> list[np.ndarray]:
        """Current interface depths of each column (m)."""
        return [self.depth[j, : self.count[j]].copy() for j in range(self.count.size)]

    def fractions(self, dz: float, nlev: int, nmat: int) -> np.ndarray:
        """Material volume fractions of each node's control volume, shape (ncol, nmat, nlev)."""
        return _fractions(self.depth, self.count, self.layer_material, float(dz), int(nlev), int(nmat))
