"""One back end's solve of one equilibrated system, and the record of what it did.

A :class:`SolveAttempt` holds what the steps of a solve share: the scaled
system ``D A C y = D b``, the iterate ``y``, the residual history, the
iteration count and the wall times of building preconditioners and of the
Krylov iterations. Its steps build a preconditioner afresh
(:meth:`SolveAttempt.factorise`), refactorise a kept one numerically
(:meth:`SolveAttempt.refactorise`) and run flexible GMRES with a fresh or a
kept preconditioner (:meth:`SolveAttempt.iterate`,
:meth:`SolveAttempt.iterate_kept`); :func:`litholab.linalg.solve_linear` and
:class:`litholab.linalg.SolverWorkspace` decide which steps run.
:class:`LinearSolveInfo` is what the caller gets back.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from ..registry import get
from .errors import SolverError
from .krylov import fgmres
from .structure import SaddlePoint

#: Krylov iterations allowed after a fresh exact factorisation (more means the factors are too perturbed).
EXACT_MAX_ITERATIONS = 100
#: Krylov iterations allowed with an approximate preconditioner (``exact = False``).
ITERATIVE_MAX_ITERATIONS = 1000


@dataclass
class LinearSolveInfo:
    """What :func:`~litholab.linalg.solve_linear` did.

    Attributes
    ----------
    backend : str
        The back end used.
    relative_residual : float
        ``||D (b - A x)||_2 / ||D b||_2`` with the row equilibration ``D``
        (dimensionless).
    iterations : int
        Krylov iterations (preconditioner applications) taken.
    factorise_s, solve_s : float
        Wall time of building preconditioners (factorisations, AMG set-up)
        and of the Krylov iterations (s).
    history : list of float
        Relative residual at the start and after each iteration.
    fallback : str or None
        With ``solver="auto"``: why the preferred back end was replaced.
    setup : str
        ``"new"`` (a new preconditioner), ``"refactorised"`` (numeric
        refactorisation on a kept symbolic analysis), ``"reused"`` (the kept
        preconditioner sufficed) or ``"reused+new"`` / ``"reused+refactorised"``
        (it was tried first, then rebuilt); ``"refactorised+new"`` when a
        refactorisation on a stale analysis did not converge.
    dropped : dict
        The workspace's dropped back ends (empty without a workspace).
    """

    backend: str
    relative_residual: float
    iterations: int
    factorise_s: float
    solve_s: float
    history: list = field(default_factory=list)
    fallback: str | None = None
    setup: str = "new"
    dropped: dict = field(default_factory=dict)

    @property
    def refinements(self) -> int:
        """Iterations after the first (the refinement steps of a direct solve)."""
        return max(self.iterations - 1, 0)


class SolveAttempt:
    """The solve of one equilibrated system ``D A C y = D b`` with one back end.

    Parameters
    ----------
    backend : str
        Registered back end (family ``linear_solver``).
    scaled : scipy.sparse.csr_matrix (n, n)
        The equilibrated matrix ``D A C`` (dimensionless, entries at most 1).
    bs : ndarray (n,)
        The scaled right-hand side ``D b``.
    d, c : ndarray (n,)
        Row and column factors of the equilibration (:func:`~litholab.linalg.equilibrate`).
    rtol : float
        Relative residual to reach (dimensionless).
    max_iterations : int or None
        Iterations allowed with a freshly built preconditioner (default
        :data:`EXACT_MAX_ITERATIONS` or, for an approximate back end,
        :data:`ITERATIVE_MAX_ITERATIONS`).
    structure : SaddlePoint or None
        Block structure, given to a back end that declares ``needs_structure``.

    Attributes
    ----------
    exact : bool
        Whether the back end's preconditioner is an exact inverse (a direct factorisation).
    cap : int
        Iterations allowed with a fresh preconditioner.
    stages : list of str
        The preconditioners used, in order: ``"reused"``, ``"refactorised"``, ``"new"``.
    last_iterations : int
        Iterations of the last Krylov run.
    """

    def __init__(self, backend: str, scaled: sp.csr_matrix, bs: np.ndarray, d: np.ndarray, c: np.ndarray, *,
                 rtol: float, max_iterations: int | None, structure: SaddlePoint | None):
        self.backend = backend
        self.scaled, self.bs, self.d, self.c = scaled, bs, d, c
        self.rtol = rtol
        self.structure = structure
        self._cls = get("linear_solver", backend)
        self.exact = bool(getattr(self._cls, "exact", True))
        self.cap = max_iterations or (EXACT_MAX_ITERATIONS if self.exact else ITERATIVE_MAX_ITERATIONS)
        self.stages: list[str] = []
        self.last_iterations = 0
        self._y = None
        self._history: list = []
        self._iterations = 0
        self._factorise_s = 0.0
        self._solve_s = 0.0

    @property
    def stage(self) -> str | None:
        """The last preconditioner used (None before any)."""
        return self.stages[-1] if self.stages else None

    def start_from(self, x0: np.ndarray | None) -> None:
        """Take ``x0`` (unknowns in the caller's units) as the initial guess; None keeps zero."""
        if x0 is not None:
            self._y = np.asarray(x0, dtype=float) / self.c

    def factorise(self):
        """Build a new preconditioner of the scaled system (timed; stage ``"new"``).

        Raises
        ------
        SolverError
            If the back end cannot build it (a singular factorisation, a missing structure).
        """
        self.stages.append("new")
        t = time.perf_counter()
        try:
            if getattr(self._cls, "needs_structure", False):
                return self._cls(self.scaled, structure=self.structure, scaling=(self.d, self.c))
            return self._cls(self.scaled)
        finally:
            self._factorise_s += time.perf_counter() - t

    def refactorise(self, factor) -> bool:
        """Numeric refactorisation of ``factor`` on the scaled system (timed; stage ``"refactorised"``).

        Returns False, leaving ``factor`` to be freed, if the back end raises
        :class:`SolverError`.
        """
        t = time.perf_counter()
        try:
            factor.refactor(self.scaled)
        except SolverError:
            return False
        finally:
            self._factorise_s += time.perf_counter() - t
        self.stages.append("refactorised")
        return True

    def iterate(self, factor) -> bool:
        """FGMRES with ``factor`` built on this system, from the current iterate, up to :attr:`cap` iterations.

        Returns True if ``rtol`` is reached.

        Raises
        ------
        SolverError
            If the preconditioned iteration produces non-finite values.
        """
        return self._run(factor.solve, self.cap, predict=False)

    def iterate_kept(self, factor, row: np.ndarray, col: np.ndarray, maxiter: int) -> bool:
        """FGMRES with a kept ``factor`` built on another system scaled by ``row`` and ``col`` (stage ``"reused"``).

        The kept factors approximate ``(D_old A_old C_old)^-1``, so that the
        preconditioner of ``D A C`` is ``C^-1 C_old M_old D_old D^-1``. The
        iteration gives up early when its rate of convergence predicts more
        than ``maxiter`` iterations. Non-finite values count as a failure
        (False) and the next run starts from zero.
        """
        self.stages.append("reused")
        rr, cc = row / self.d, col / self.c

        def precond(v):
            """``C^-1 C_old M_old D_old D^-1 v``."""
            return factor.solve(v * rr) * cc
        try:
            return self._run(precond, maxiter, predict=True)
        except SolverError:
            self._y = None
            return False

    def _run(self, precond, maxiter: int, predict: bool) -> bool:
        t = time.perf_counter()
        self._y, hist, converged = fgmres(self.scaled.__matmul__, precond, self.bs, self._y, rtol=self.rtol,
                                          maxiter=maxiter, predict=predict)
        self._solve_s += time.perf_counter() - t
        self.last_iterations = len(hist) - 1
        self._iterations += self.last_iterations
        self._history.extend(hist if not self._history else hist[1:])
        return converged

    def solution(self) -> np.ndarray:
        """The unknowns ``x = C y`` in the caller's units.

        Raises
        ------
        SolverError
            If they are not finite.
        """
        x = self._y * self.c
        if not np.all(np.isfinite(x)):
            raise SolverError(f"{self.backend} returned a non-finite solution (singular or overflowing system)")
        return x

    def not_converged(self) -> SolverError:
        """The error that reports a residual left above ``rtol``."""
        return SolverError(
            f"{self.backend} reached a relative residual of {self._history[-1]:.3e} after {self._iterations} "
            f"iterations, above rtol={self.rtol:g}; the system is too ill-conditioned (reduce the viscosity "
            "contrast or refine the grid)"
        )

    def info(self) -> LinearSolveInfo:
        """What the attempt did."""
        return LinearSolveInfo(self.backend, self._history[-1], self._iterations, self._factorise_s, self._solve_s,
                               self._history, setup="+".join(self.stages) if self.stages else "new")
