"""The ``"jacobi"`` back end: the diagonal of a diagonally dominant system as its preconditioner.

An implicit heat step ``(rho c / dt - L) T = ...`` is diagonally dominant:
its matrix is the heat capacity over the step plus the conduction operator,
whose eigenvalues relative to the diagonal lie in ``[1, 1 + 4 kappa dt
(1/dx^2 + 1/dy^2)]``. Flexible GMRES preconditioned by the diagonal (Jacobi;
Saad 2003, *Iterative Methods for Sparse Linear Systems*, 2nd ed., section
10.2) converges in a few iterations when ``kappa dt`` is a few cells squared
or less, for the cost of a few sparse products, where a direct factorisation
costs the fill of a 2D nested dissection. It is an approximate inverse
(``exact = False``): ``"auto"`` never chooses it; the heat solve tries it
first and falls back on a direct back end
(:func:`litholab.thermal.conduction.solve_heat`).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ..registry import register
from .errors import SolverError


@register("linear_solver", "jacobi",
          description="diagonal (Jacobi) preconditioner: diagonally dominant systems such as an implicit heat step")
class JacobiPreconditioner:
    """The inverse of a matrix's diagonal, applied as a preconditioner.

    Parameters
    ----------
    matrix : scipy.sparse.csr_matrix (n, n)
        The system (the equilibrated system in :func:`~litholab.linalg.solve_linear`).

    Raises
    ------
    SolverError
        If a diagonal entry is zero or not finite (a row without its own unknown).

    Examples
    --------
    >>> A = sp.csr_matrix(np.array([[4.0, 1.0], [1.0, 3.0]]))
    >>> JacobiPreconditioner(A).solve(np.array([4.0, 3.0])).tolist()
    [1.0, 1.0]
    """

    name = "jacobi"
    exact = False

    def __init__(self, matrix: sp.csr_matrix):
        diagonal = matrix.diagonal()
        if not np.all(np.isfinite(diagonal)) or np.any(diagonal == 0.0):
            raise SolverError("the 'jacobi' back end needs a finite, nonzero diagonal (a diagonally dominant "
                              "system); this one has zero or non-finite diagonal entries")
        self._inverse = 1.0 / diagonal

    def refactor(self, matrix: sp.csr_matrix) -> None:
        """Take the diagonal of ``matrix`` (same size)."""
        self.__init__(matrix)

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        """Return ``diag(A)^-1 rhs``."""
        return self._inverse * rhs

    def free(self) -> None:
        """Drop the diagonal."""
        self._inverse = None
