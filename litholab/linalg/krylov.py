"""Flexible GMRES."""

from __future__ import annotations

import time

import numpy as np
import scipy.linalg as sla

from .errors import SolverError

#: Restart length of :func:`fgmres` (Krylov vectors kept).
RESTART = 60


def fgmres(matvec, precond, b: np.ndarray, x0: np.ndarray | None = None, *, rtol: float = 1e-10,
           maxiter: int = 100, restart: int = RESTART, budget_s: float | None = None,
           predict: bool = False):
    """Right-preconditioned flexible GMRES (Saad 1993) with restarts.

    The residual is that of the true system, ``||b - A x|| / ||b||``:
    estimated by the Givens recurrence inside a cycle and recomputed at the
    end of every cycle.

    Parameters
    ----------
    matvec, precond : callable
        ``v -> A v`` and ``v -> M v`` (``M ~ A^-1``; may change between calls).
    b : ndarray (n,)
        Right-hand side, not zero.
    x0 : ndarray (n,), optional
        Initial guess (default zero).
    rtol : float, optional
        Relative residual to reach.
    maxiter : int, optional
        Largest number of iterations (preconditioner applications).
    restart : int, optional
        Krylov vectors kept before a restart.
    budget_s : float, optional
        Stop once this wall time (s) is spent.
    predict : bool, optional
        Stop as soon as (after 3 iterations) the observed rate of convergence
        predicts that ``rtol`` needs more than ``maxiter`` iterations (a
        deterministic give-up, unlike ``budget_s``).

    Returns
    -------
    x : ndarray (n,)
    history : list of float
        Relative residual at the start and after each iteration.
    converged : bool

    Examples
    --------
    >>> import scipy.sparse as sp
    >>> A = sp.csr_matrix(np.array([[4.0, 1.0, 0.0], [1.0, 3.0, 1.0], [0.0, 1.0, 2.0]]))
    >>> x, hist, ok = fgmres(lambda v: A @ v, lambda v: v / A.diagonal(), np.ones(3), rtol=1e-12)
    >>> ok, np.allclose(A @ x, 1.0), len(hist) <= 4
    (True, True, True)
    """
    t0 = time.perf_counter()
    bnorm = float(np.linalg.norm(b))
    x = np.zeros_like(b) if x0 is None else np.array(x0, dtype=float)
    r = b - matvec(x) if x0 is not None else b.copy()
    res = float(np.linalg.norm(r)) / bnorm
    if x0 is not None and not res < 1.0:  # a useless initial guess: start from zero
        x, r, res = np.zeros_like(b), b.copy(), 1.0
    history = [res]
    it = 0
    m_max = max(1, min(restart, maxiter))
    V = np.empty((m_max + 1, b.size))
    Z = np.empty((m_max, b.size))
    over_budget = False
    while res > rtol and it < maxiter and not over_budget:
        m = min(m_max, maxiter - it)
        H = np.zeros((m + 1, m))
        cs, sn, g = np.zeros(m), np.zeros(m), np.zeros(m + 1)
        beta = float(np.linalg.norm(r))
        V[0] = r / beta
        g[0] = beta
        k = 0
        for j in range(m):
            Z[j] = precond(V[j])
            w = matvec(Z[j])
            if not np.all(np.isfinite(w)):
                raise SolverError("the preconditioner returned non-finite values (singular or overflowing system)")
            h = V[:j + 1] @ w  # classical Gram-Schmidt, twice
            w -= h @ V[:j + 1]
            h2 = V[:j + 1] @ w
            w -= h2 @ V[:j + 1]
            h += h2
            hn = float(np.linalg.norm(w))
            col = np.concatenate([h, [hn]])
            for i in range(j):
                col[i], col[i + 1] = cs[i] * col[i] + sn[i] * col[i + 1], -sn[i] * col[i] + cs[i] * col[i + 1]
            denom = float(np.hypot(col[j], col[j + 1]))
            if denom == 0.0:
                break
            cs[j], sn[j] = col[j] / denom, col[j + 1] / denom
            col[j], col[j + 1] = denom, 0.0
            H[:j + 2, j] = col
            g[j + 1], g[j] = -sn[j] * g[j], cs[j] * g[j]
            k, it = j + 1, it + 1
            history.append(abs(g[j + 1]) / bnorm)
            if predict and it >= 3 and history[-1] > rtol:
                rate = (history[-1] / history[0]) ** (1.0 / it)
                needed = np.log(rtol / history[-1]) / np.log(rate) if rate < 1.0 else np.inf
                over_budget = it + needed > maxiter
            if budget_s is not None:
                spent = time.perf_counter() - t0
                over_budget = spent > budget_s
                if it >= 3 and not over_budget and history[-1] > rtol:
                    # the time the observed rate of convergence needs to reach rtol
                    rate = (history[-1] / history[0]) ** (1.0 / it)
                    needed = np.log(rtol / history[-1]) / np.log(rate) if rate < 1.0 else np.inf
                    over_budget = spent * (1.0 + needed / it) > budget_s
            if history[-1] <= rtol or hn == 0.0 or over_budget:
                break
            V[j + 1] = w / hn
        if k == 0:
            break
        y = sla.solve_triangular(H[:k, :k], g[:k])
        x = x + y @ Z[:k]
        r = b - matvec(x)
        res = float(np.linalg.norm(r)) / bnorm
        history[-1] = res
    return x, history, bool(res <= rtol)

