"""The ``"amg"`` back end: a block preconditioner of a saddle-point (Stokes) system.

The block upper-triangular preconditioner of May & Moresi (2008, "Preconditioned
iterative methods for Stokes flow problems arising in computational
geodynamics", Phys. Earth Planet. Inter. 171, 33-47): the velocity block is
approximated by one smoothed-aggregation algebraic multigrid V-cycle (Vanek,
Mandel & Brezina 1996, Computing 56, 179-196; ``pyamg``, Bell, Olson & Schroder
2022, JOSS 7, 4142) with the rigid-body modes as near-null space, the pressure
Schur complement by the diagonal ``C - diag(B diag(A)^-1 G)``, which on the
staggered grid is the viscosity-scaled pressure mass matrix (``1/eta`` of the
cell's faces). It is an approximate inverse (``exact = False``): flexible
GMRES iterates with it to ``rtol`` rather than refining a direct solve, and
``"auto"`` never chooses it.
"""

from __future__ import annotations

import functools
import importlib.util

import numpy as np
import scipy.sparse as sp

from ..registry import register
from .errors import SolverError
from .structure import SaddlePoint


@functools.cache
def amg_available() -> bool:
    """Whether ``pyamg``, the package of the ``"amg"`` back end, can be imported (looked up once per process)."""
    return importlib.util.find_spec("pyamg") is not None


@register("linear_solver", "amg",
          description="block-triangular preconditioner of a saddle point: AMG on velocity, Schur diagonal "
                      "on pressure (May & Moresi 2008)")
class BlockAMGPreconditioner:
    """Block upper-triangular preconditioner of a saddle-point system (velocity AMG, diagonal Schur).

    For the scaled system ``[[A, G], [B, C]]`` (``A`` the ``n_velocity``
    square velocity block) one application solves ``S p = g`` with the
    diagonal Schur approximation ``S = C - diag(B diag(A)^-1 G)`` and then
    ``A u = f - G p`` with one smoothed-aggregation V-cycle (``pyamg``, two
    symmetric Gauss-Seidel sweeps before and after). The multigrid is built on
    the unscaled velocity block (``scaling`` undone), Jacobi-scaled and
    symmetrised, with rows that hold only a diagonal (prescribed velocities)
    solved exactly and taken out of it; the structure's near-null space (the
    rigid-body modes) guides the aggregation.

    Parameters
    ----------
    matrix : scipy.sparse.csr_matrix (n, n)
        The equilibrated system ``D A C`` (dimensionless).
    structure : SaddlePoint
        Where the velocity block ends, and its near-null space.
    scaling : tuple of ndarray (n,), optional
        The row and column factors ``(d, c)`` of the equilibration, undone on
        the velocity block (default none).

    Attributes
    ----------
    levels : int
        Levels of the multigrid hierarchy.

    Raises
    ------
    SolverError
        Without a structure, with a zero diagonal in the velocity block, or a
        zero entry of the Schur approximation (a pressure with no velocity).
    """

    name = "amg"
    exact = False
    needs_structure = True

    def __init__(self, matrix: sp.csr_matrix, structure: SaddlePoint | None = None, scaling=None):
        if structure is None:
            raise SolverError("the 'amg' back end needs the block structure of a saddle-point system "
                              "(structure=SaddlePoint(n_velocity)); use a direct back end for other systems")
        import pyamg

        nv = int(structure.n_velocity)
        n = matrix.shape[0]
        d, c = (np.ones(n), np.ones(n)) if scaling is None else scaling
        self._G = matrix[:nv, nv:].tocsr()
        B = matrix[nv:, :nv].tocsr()
        C = matrix[nv:, nv:].diagonal()
        A_hat = matrix[:nv, :nv].tocsr()
        d_hat = A_hat.diagonal()
        if np.any(d_hat == 0):
            raise SolverError("the velocity block has zero diagonal entries; 'amg' cannot precondition it")
        schur = C - np.asarray(B.multiply(self._G.T.tocsr().multiply(1.0 / d_hat[None, :])).sum(axis=1)).ravel()
        if np.any(schur == 0) or not np.all(np.isfinite(schur)):
            raise SolverError("the pressure Schur approximation has zero entries (a pressure with no velocity)")
        self._inv_schur = 1.0 / schur
        # the velocity block in the caller's units: D^-1 A_hat C^-1
        self._dv, self._cv = d[:nv], c[:nv]
        A = (sp.diags(1.0 / self._dv) @ A_hat @ sp.diags(1.0 / self._cv)).tocsr()
        diag = A.diagonal()
        self._fixed = np.diff(A.indptr) == 1
        self._fixed_diag = diag[self._fixed]
        interior = diag[~self._fixed]
        self._sign = -1.0 if np.count_nonzero(interior < 0) > interior.size // 2 else 1.0
        self._s = 1.0 / np.sqrt(np.abs(diag))
        As = (self._sign * (sp.diags(self._s) @ A @ sp.diags(self._s))).tocoo()
        keep = ~(self._fixed[As.row] | self._fixed[As.col])
        As = sp.csr_matrix((As.data[keep], (As.row[keep], As.col[keep])), shape=As.shape)
        sym = (0.5 * (As + As.T) + sp.diags(self._fixed.astype(float))).tocsr()
        if structure.near_nullspace is not None:
            modes = np.asarray(structure.near_nullspace, dtype=float) / self._s[:, None]
        else:
            modes = np.ones((nv, 1)) / self._s[:, None]
        modes[self._fixed] = 0.0
        smoother = ("block_gauss_seidel", {"sweep": "symmetric", "iterations": 2})
        self._ml = pyamg.smoothed_aggregation_solver(sym, B=modes, max_coarse=500, presmoother=smoother,
                                                     postsmoother=smoother)
        self._vcycle = self._ml.aspreconditioner(cycle="V")
        self._nv = nv
        self.levels = len(self._ml.levels)

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        """Apply the preconditioner to ``rhs`` (a vector of the scaled system); return ``M rhs``."""
        f, g = rhs[:self._nv], rhs[self._nv:]
        p = g * self._inv_schur
        r = (f - self._G @ p) / self._dv
        u = self._s * (self._sign * self._vcycle.matvec(self._s * r))
        u[self._fixed] = r[self._fixed] / self._fixed_diag
        return np.concatenate([u / self._cv, p])

    def free(self) -> None:
        """Drop the multigrid hierarchy."""
        self._ml = self._vcycle = None

