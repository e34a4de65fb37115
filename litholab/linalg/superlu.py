"""The ``"superlu"`` back end: SciPy's SuperLU factorisation."""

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
        y = self._lu.solve(rhs)
        if not self._permuted:
            return y
        x = np.empty_like(y)
        x[self._perm] = y
        return x

    def free(self) -> None:
        self._lu = None

