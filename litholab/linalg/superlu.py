"""The ``"superlu"`` back end: SciPy's SuperLU factorisation.

SuperLU (Li 2005, "An overview of SuperLU: algorithms, implementation, and user
interface", ACM Trans. Math. Softw. 31, 302-325) through
:func:`scipy.sparse.linalg.splu`, with the COLAMD column ordering (Davis,
Gilbert, Larimore & Ng 2004, ACM Trans. Math. Softw. 30, 353-376). Always
available; the last resort of ``"auto"``. A numeric refactorisation on the same
pattern keeps the first factorisation's column permutation and skips the
ordering.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..registry import register
from .errors import SolverError


@register("linear_solver", "superlu", description="SuperLU direct factorisation (scipy; COLAMD ordering)")
class SuperLUFactor:
    """SciPy's SuperLU factorisation of a CSR matrix (COLAMD column ordering).

    :meth:`refactor` factorises a matrix of the same sparsity pattern with the
    column permutation of the first factorisation (no new ordering).

    Parameters
    ----------
    matrix : scipy.sparse.csr_matrix (n, n)
        The matrix to factorise (the equilibrated system, dimensionless).

    Raises
    ------
    SolverError
        If the matrix is exactly singular.
    """

    name = "superlu"
    exact = True

    def __init__(self, matrix: sp.csr_matrix):
        self._lu = self._factor(matrix.tocsc(), "COLAMD")
        self._perm = np.argsort(self._lu.perm_c)  # A[:, perm] is A Pc: its natural order is COLAMD's
        self._permuted = False

    @staticmethod
    def _factor(csc, permc_spec):
        try:
            return spla.splu(csc, permc_spec=permc_spec)
        except RuntimeError as err:  # "Factor is exactly singular"
            raise SolverError(f"SuperLU factorisation failed: {err}") from err

    def refactor(self, matrix: sp.csr_matrix) -> None:
        """Numeric factorisation of ``matrix`` (same pattern) with the stored column permutation."""
        self._lu = None
        self._lu = self._factor(matrix.tocsc()[:, self._perm], "NATURAL")
        self._permuted = True

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        """Return ``A^-1 rhs`` for the factorised matrix ``A``."""
        y = self._lu.solve(rhs)
        if not self._permuted:
            return y
        x = np.empty_like(y)
        x[self._perm] = y
        return x

    def free(self) -> None:
        """Drop the factors."""
        self._lu = None

