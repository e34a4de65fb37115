"""Flexible GMRES: the Krylov iteration that every linear solve of the package runs.

:func:`fgmres` is the right-preconditioned flexible GMRES of Saad (1993, "A
flexible inner-outer preconditioned GMRES algorithm", SIAM J. Sci. Comput. 14,
461-469): it keeps the preconditioned directions ``z_j = M v_j`` as well as the
Arnoldi basis ``v_j``, so that the preconditioner may change from one
application to the next (a multigrid cycle, a factorisation of a neighbouring
matrix). Each new direction is orthogonalised by classical Gram-Schmidt applied
twice ("twice is enough", Giraud, Langou & Rozloznik 2005); the Hessenberg
matrix is kept upper triangular by Givens rotations, whose last component is
the residual norm of the least-squares problem (Saad 2003, *Iterative Methods
for Sparse Linear Systems*, 2nd ed., section 6.5.3). The true residual is
recomputed at the end of every restart cycle.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla

from .errors import SolverError

#: Restart length of :func:`fgmres` (Krylov vectors kept).
RESTART = 60
#: Iterations after which the observed rate of convergence is trusted to predict the rest.
_RATE_AFTER = 3


def fgmres(matvec, precond, b: np.ndarray, x0: np.ndarray | None = None, *, rtol: float = 1e-10,
           maxiter: int = 100, restart: int = RESTART, predict: bool = False):
    """Right-preconditioned flexible GMRES (Saad 1993) with restarts.

    The residual is that of the true system, ``||b - A x|| / ||b||``:
    estimated by the Givens recurrence inside a cycle and recomputed at the
    end of every cycle.

    Parameters
    ----------
    matvec, precond : callable
        ``v -> A v`` and ``v -> M v`` (``M ~ A^-1``; may change between calls).
    b : ndarray (n,)
        Right-hand side, not zero (units of ``A x``).
    x0 : ndarray (n,), optional
        Initial guess (units of ``x``; default zero). One whose residual is
        not below ``||b||`` is replaced by zero.
    rtol : float, optional
        Relative residual to reach (dimensionless).
    maxiter : int, optional
        Largest number of iterations (preconditioner applications).
    restart : int, optional
        Krylov vectors kept before a restart.
    predict : bool, optional
        Stop as soon as (after 3 iterations) the observed rate of convergence
        predicts that ``rtol`` needs more than ``maxiter`` iterations.

    Returns
    -------
    x : ndarray (n,)
        The last iterate (units of ``x``).
    history : list of float
        Relative residual at the start and after each iteration.
    converged : bool
        Whether the last relative residual is at most ``rtol``.

    Raises
    ------
    SolverError
        If ``matvec`` of a preconditioned direction is not finite.

    Examples
    --------
    >>> import scipy.sparse as sp
    >>> A = sp.csr_matrix(np.array([[4.0, 1.0, 0.0], [1.0, 3.0, 1.0], [0.0, 1.0, 2.0]]))
    >>> x, hist, ok = fgmres(lambda v: A @ v, lambda v: v / A.diagonal(), np.ones(3), rtol=1e-12)
    >>> ok, np.allclose(A @ x, 1.0), len(hist) <= 4
    (True, True, True)
    """
    stop = _GiveUp(rtol, maxiter, predict)
    bnorm = float(np.linalg.norm(b))
    x, r, res = _start(matvec, b, x0, bnorm)
    history = [res]
    m_max = max(1, min(restart, maxiter))
    V = np.empty((m_max + 1, b.size))
    Z = np.empty((m_max, b.size))
    while res > rtol and len(history) - 1 < maxiter and not stop.gave_up:
        cycle = _cycle(matvec, precond, r, min(m_max, maxiter - (len(history) - 1)), V, Z, history, bnorm, stop)
        if cycle.k == 0:
            break
        x = x + cycle.correction(Z)
        r = b - matvec(x)
        res = float(np.linalg.norm(r)) / bnorm
        history[-1] = res
    return x, history, bool(res <= rtol)


def _start(matvec, b, x0, bnorm):
    """The initial iterate, its residual and relative residual (zero when ``x0`` does not reduce it)."""
    x = np.zeros_like(b) if x0 is None else np.array(x0, dtype=float)
    r = b - matvec(x) if x0 is not None else b.copy()
    res = float(np.linalg.norm(r)) / bnorm
    if x0 is not None and not res < 1.0:
        x, r, res = np.zeros_like(b), b.copy(), 1.0
    return x, r, res


def _cycle(matvec, precond, r, m, V, Z, history, bnorm, stop) -> _Hessenberg:
    """One restart cycle of at most ``m`` iterations from the residual ``r``.

    Fills the Arnoldi basis ``V`` and the preconditioned directions ``Z`` row
    by row, appends each iteration's estimated relative residual to
    ``history`` and returns the cycle's triangularised Hessenberg matrix.
    """
    beta = float(np.linalg.norm(r))
    hessenberg = _Hessenberg(m, beta)
    V[0] = r / beta
    for j in range(m):
        Z[j] = precond(V[j])
        w, h = _orthogonalise(matvec(Z[j]), V[:j + 1])
        hn = float(np.linalg.norm(w))
        if not hessenberg.add_column(j, h, hn):
            break
        history.append(hessenberg.residual() / bnorm)
        gave_up = stop.check(history)
        if history[-1] <= stop.rtol or hn == 0.0 or gave_up:
            break
        V[j + 1] = w / hn
    return hessenberg


def _orthogonalise(w, basis):
    """``w`` less its components along the orthonormal rows of ``basis`` (CGS2), and those components."""
    if not np.all(np.isfinite(w)):
        raise SolverError("the preconditioner returned non-finite values (singular or overflowing system)")
    h = basis @ w
    w -= h @ basis
    h2 = basis @ w
    w -= h2 @ basis
    h += h2
    return w, h


@dataclass(eq=False)
class _Hessenberg:
    """The Hessenberg matrix of one cycle, kept upper triangular by Givens rotations.

    ``g`` is ``beta e_1`` with every rotation applied; ``|g[k]|`` is the
    residual norm of the cycle's least-squares problem after ``k`` columns.
    """

    m: int
    beta: float
    k: int = 0
    H: np.ndarray = field(init=False)
    cs: np.ndarray = field(init=False)
    sn: np.ndarray = field(init=False)
    g: np.ndarray = field(init=False)

    def __post_init__(self):
        self.H = np.zeros((self.m + 1, self.m))
        self.cs, self.sn, self.g = np.zeros(self.m), np.zeros(self.m), np.zeros(self.m + 1)
        self.g[0] = self.beta

    def add_column(self, j: int, h: np.ndarray, hn: float) -> bool:
        """Rotate and store column ``j`` (``h`` and the new direction's norm ``hn``); False on a breakdown."""
        cs, sn, g = self.cs, self.sn, self.g
        col = np.concatenate([h, [hn]])
        for i in range(j):
            col[i], col[i + 1] = cs[i] * col[i] + sn[i] * col[i + 1], -sn[i] * col[i] + cs[i] * col[i + 1]
        denom = float(np.hypot(col[j], col[j + 1]))
        if denom == 0.0:
            return False
        cs[j], sn[j] = col[j] / denom, col[j + 1] / denom
        col[j], col[j + 1] = denom, 0.0
        self.H[:j + 2, j] = col
        g[j + 1], g[j] = -sn[j] * g[j], cs[j] * g[j]
        self.k = j + 1
        return True

    def residual(self) -> float:
        """Residual norm of the least-squares problem after the columns added so far."""
        return abs(self.g[self.k])

    def correction(self, Z: np.ndarray) -> np.ndarray:
        """The cycle's update of the iterate: ``Z_k^T y`` with ``H_k y = g_k``."""
        y = sla.solve_triangular(self.H[:self.k, :self.k], self.g[:self.k])
        return y @ Z[:self.k]


@dataclass
class _GiveUp:
    """When :func:`fgmres` stops short of ``rtol``: with ``predict``, once the rate predicts more than ``maxiter``."""

    rtol: float
    maxiter: int
    predict: bool
    gave_up: bool = False

    def check(self, history: list) -> bool:
        """Whether to give up after the iterations in ``history`` (remembered in :attr:`gave_up`)."""
        it = len(history) - 1
        self.gave_up = (self.predict and it >= _RATE_AFTER and history[-1] > self.rtol
                        and it + _iterations_needed(history, self.rtol) > self.maxiter)
        return self.gave_up


def _iterations_needed(history: list, rtol: float) -> float:
    """Further iterations to reach ``rtol`` at the mean rate of ``history`` (inf if it does not decrease)."""
    rate = (history[-1] / history[0]) ** (1.0 / (len(history) - 1))
    return np.log(rtol / history[-1]) / np.log(rate) if rate < 1.0 else np.inf
