"""A back end's preconditioner of a changing matrix, kept across the iterations of a nonlinear solve.

:func:`~litholab.linalg.solve_linear` builds, uses and frees (or keeps in a
workspace) a preconditioner for one system. A Newton-Krylov iteration needs the
preconditioner itself: ``M ~ A_k^-1`` of the Picard matrix ``A_k`` of each
iterate, applied to the residuals of a matrix-free Jacobian.
:class:`KeptPreconditioner` equilibrates ``A_k`` (:func:`~litholab.linalg.equilibrate`),
factorises it with the first back end of ``solver`` that succeeds
(:func:`~litholab.linalg.candidates`) and refactorises numerically on the same
pattern when the next iterate's matrix comes (SuperLU keeps its column
ordering, pardiso its symbolic analysis).
"""

from __future__ import annotations

import time

import numpy as np
import scipy.sparse as sp

from ..registry import get
from .choice import candidates
from .errors import SolverError
from .scaling import equilibrate
from .structure import SaddlePoint


class KeptPreconditioner:
    """``M ~ A^-1`` of the latest matrix given, in the caller's units, rebuilt numerically for each new matrix.

    Parameters
    ----------
    solver : str
        ``"auto"`` or a registered back end (family ``linear_solver``).
    structure : SaddlePoint, optional
        Block structure, for a back end that needs it (``"amg"``).

    Attributes
    ----------
    backend : str or None
        The back end of the current factors (None before the first :meth:`update`).
    factorisations : int
        Numeric factorisations so far (new and refactorised).
    factorise_s : float
        Wall time spent in them (s).

    Examples
    --------
    >>> A = sp.csr_matrix(np.array([[4.0, 1.0], [1.0, 3.0]]))
    >>> m = KeptPreconditioner("superlu")
    >>> m.update(A)
    >>> np.allclose(A @ m.apply(np.array([1.0, 2.0])), [1.0, 2.0])
    True
    >>> m.free()
    """

    def __init__(self, solver: str = "auto", structure: SaddlePoint | None = None):
        self.solver, self.structure = solver, structure
        self.backend: str | None = None
        self.factorisations = 0
        self.factorise_s = 0.0
        self._factor = None
        self._pattern = None
        self._d = self._c = None

    def update(self, matrix: sp.csr_matrix, equilibrated=None) -> None:
        """Factorise ``matrix`` (refactorise on the kept analysis when its pattern is the last one's).

        Parameters
        ----------
        matrix : scipy.sparse matrix
            The matrix (sorted CSR indices).
        equilibrated : tuple, optional
            ``equilibrate(matrix)`` when the caller has it already.

        Raises
        ------
        SolverError
            If every back end of ``solver`` fails to factorise it.
        """
        a = sp.csr_matrix(matrix)
        if not a.has_sorted_indices:
            a.sort_indices()
        d, c, scaled = equilibrate(a) if equilibrated is None else equilibrated
        t = time.perf_counter()
        try:
            if self._factor is not None and self._same_pattern(a) and hasattr(self._factor, "refactor"):
                try:
                    self._factor.refactor(scaled)
                    self._d, self._c = d, c
                    return
                except SolverError:
                    pass  # factorised afresh below
            self.free()
            self._factorise(scaled, d, c)
            self._pattern = (a.indptr.copy(), a.indices.copy())
        finally:
            self.factorisations += 1
            self.factorise_s += time.perf_counter() - t

    def _same_pattern(self, a: sp.csr_matrix) -> bool:
        indptr, indices = self._pattern
        return np.array_equal(indptr, a.indptr) and np.array_equal(indices, a.indices)

    def _factorise(self, scaled: sp.csr_matrix, d: np.ndarray, c: np.ndarray) -> None:
        errors = []
        for backend in candidates(self.solver, scaled.shape[0], reuse=True):  # kept: "auto" prefers pardiso
            cls = get("linear_solver", backend)
            try:
                self._factor = (cls(scaled, structure=self.structure, scaling=(d, c))
                                if getattr(cls, "needs_structure", False) else cls(scaled))
            except SolverError as err:
                errors.append(f"{backend} failed ({err})")
                continue
            self.backend, self._d, self._c = backend, d, c
            return
        raise SolverError("; ".join(errors))

    @property
    def ready(self) -> bool:
        """Whether factors are kept (of the latest matrix given to :meth:`update`)."""
        return self._factor is not None

    def apply(self, r: np.ndarray) -> np.ndarray:
        """``C M D r``: the approximate solution of ``A x = r`` (units of the unknowns)."""
        return self._factor.solve(r * self._d) * self._c

    def free(self) -> None:
        """Release the factors (the next :meth:`update` factorises afresh)."""
        if self._factor is not None:
            self._factor.free()
        self._factor, self._pattern = None, None


__all__ = ["KeptPreconditioner"]
