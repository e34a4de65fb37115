"""The solve: a preconditioner from a back end, flexible GMRES to the requested residual."""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from ..registry import get
from ..validation import check_positive
from .choice import candidates
from .errors import SolverError
from .krylov import fgmres
from .scaling import _changed_rows, equilibrate
from .structure import SaddlePoint
from .workspace import (
    REUSE_CHANGE_TOLERANCE,
    REUSE_EXTRA_ITERATIONS,
    REUSE_MAX_ITERATIONS,
    SolverWorkspace,
)

#: Krylov iterations allowed after a fresh exact factorisation (more means the factors are too perturbed).
EXACT_MAX_ITERATIONS = 100
#: Krylov iterations allowed with an approximate preconditioner (``exact = False``).
ITERATIVE_MAX_ITERATIONS = 1000


def resolve_backend(solver, unknowns: int | None = None):
    """Return the concrete back end for ``solver`` (``"auto"`` resolved by size).

    A :class:`SolverWorkspace` is returned unchanged (it resolves per solve),
    so that a caller may pass the result on to :func:`solve_linear`.

    Raises
    ------
    ValueError
        For an unknown name, or a back end whose package is not installed.

    Examples
    --------
    >>> resolve_backend("auto", 10)
    'superlu'
    """
    if isinstance(solver, SolverWorkspace):
        return solver
    return candidates(solver, unknowns)[0]



@dataclass
class LinearSolveInfo:
    """What :func:`solve_linear` did.

    Attributes
    ----------
    backend : str
        The back end used.
    relative_residual : float
        ``||D (b - A x)||_2 / ||D b||_2`` with the row equilibration ``D``.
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
        (it was tried first, then rebuilt).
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



def solve_linear(matrix: sp.csr_matrix, rhs: np.ndarray, *, solver="auto", rtol: float = 1e-10,
                 max_iterations: int | None = None, structure: SaddlePoint | None = None,
                 x0: np.ndarray | None = None) -> tuple[np.ndarray, LinearSolveInfo]:
    """Solve ``matrix @ x = rhs``: a preconditioner from a back end, FGMRES to ``rtol``.

    Parameters
    ----------
    matrix : scipy.sparse matrix (n, n)
        The system.
    rhs : ndarray (n,)
        Right-hand side.
    solver : str or SolverWorkspace, optional
        ``"auto"``, a registered back end (``"superlu"``, ``"pardiso"``,
        ``"amg"``, ...) or a :class:`SolverWorkspace` that keeps
        preconditioners between calls.
    rtol : float, optional
        Required relative residual of the row-equilibrated system.
    max_iterations : int, optional
        Largest number of Krylov iterations with a freshly built
        preconditioner (default :data:`EXACT_MAX_ITERATIONS` for direct back
        ends, :data:`ITERATIVE_MAX_ITERATIONS` for approximate ones).
    structure : SaddlePoint, optional
        Block structure of a saddle-point system (needed by ``"amg"``).
    x0 : ndarray (n,), optional
        Initial guess (default: the workspace's last solution on this
        pattern, else zero).

    Returns
    -------
    x : ndarray (n,)
        Solution.
    info : LinearSolveInfo
        Residual, iterations and timings.

    Raises
    ------
    SolverError
        If every back end tried fails or stays above ``rtol`` (with
        ``"auto"``, the fallbacks are tried first).
    ValueError
        For an unknown back end or a non-positive ``rtol``.

    Examples
    --------
    >>> A = sp.csr_matrix(np.array([[4.0, 1.0], [1.0, 3.0]]))
    >>> x, info = solve_linear(A, np.array([1.0, 2.0]), solver="superlu")
    >>> np.allclose(A @ x, [1.0, 2.0]), info.relative_residual < 1e-14
    (True, True)
    """
    workspace = solver if isinstance(solver, SolverWorkspace) else None
    name = workspace.solver if workspace is not None else solver
    check_positive("rtol", rtol)
    if max_iterations is not None and (not isinstance(max_iterations, (int, np.integer)) or max_iterations < 1):
        raise ValueError(f"max_iterations must be an integer >= 1, got {max_iterations!r}")
    a = sp.csr_matrix(matrix)
    if not a.has_sorted_indices:
        a.sort_indices()
    chain = candidates(name, a.shape[0], dropped=workspace.dropped if workspace is not None else (),
                       reuse=workspace is not None and workspace.reuse)
    b = np.asarray(rhs, dtype=float)
    d, c, scaled = equilibrate(a)
    bs = b * d
    if np.linalg.norm(bs) == 0.0:
        return np.zeros(b.size), LinearSolveInfo(chain[0], 0.0, 0, 0.0, 0.0, [0.0])
    errors = []
    for k, backend in enumerate(chain):
        try:
            x, info = _solve_with(backend, scaled, bs, d, c, rtol, max_iterations, structure, x0, workspace)
        except SolverError as err:
            errors.append(f"{backend} failed ({err})")
            if workspace is not None and name == "auto" and backend != "superlu":
                workspace.dropped[backend] = str(err)
            if k == len(chain) - 1:
                raise SolverError("; ".join(errors)) from err
            continue
        if errors:
            info.fallback = "; ".join(errors) + f"; solved with {backend}"
        if workspace is not None:
            info.dropped = dict(workspace.dropped)
            workspace.last_info = info
            if workspace.record_system:
                workspace.last_system = (a, b)
        return x, info
    raise AssertionError("unreachable")


def _build(backend, scaled, structure, scaling):
    cls = get("linear_solver", backend)
    if getattr(cls, "needs_structure", False):
        return cls(scaled, structure=structure, scaling=scaling)
    return cls(scaled)


def _solve_with(backend, scaled, bs, d, c, rtol, max_iterations, structure, x0, workspace):
    cls = get("linear_solver", backend)
    exact = getattr(cls, "exact", True)
    cap = max_iterations or (EXACT_MAX_ITERATIONS if exact else ITERATIVE_MAX_ITERATIONS)
    entry = workspace._entry(scaled, backend) if workspace is not None else None
    if workspace is not None:
        workspace.counts["solves"] += 1
    matvec = scaled.__matmul__
    if x0 is not None:
        y = np.asarray(x0, dtype=float) / c
    elif entry is not None and entry.solution is not None:
        y = entry.solution / c
    else:
        y = None
    history: list = []
    setup_s = solve_s = 0.0
    iterations = 0
    stages = []

    def run(factor, row, col, maxiter, predict=False):
        nonlocal y, solve_s, iterations
        if row is None:
            precond = factor.solve
        else:
            rr, cc = row / d, col / c

            def precond(v):
                return factor.solve(v * rr) * cc
        t = time.perf_counter()
        y, hist, _ = fgmres(matvec, precond, bs, y, rtol=rtol, maxiter=maxiter, predict=predict)
        solve_s += time.perf_counter() - t
        iterations += len(hist) - 1
        history.extend(hist if not history else hist[1:])
        return hist[-1] <= rtol

    ok = False
    if entry is not None and entry.factor is not None and workspace.reuse:
        if entry.skip > 0:
            entry.skip -= 1
        elif exact and entry.scaled_data is not None and _changed_rows(
                scaled.indptr, scaled.indices, scaled.data, d, c, entry.row, entry.col, entry.scaled_data,
                REUSE_CHANGE_TOLERANCE, REUSE_EXTRA_ITERATIONS) > REUSE_EXTRA_ITERATIONS:
            pass  # the factors are of a matrix too different to precondition this one in a few iterations
        else:
            stages.append("reused")
            allowed = (min(REUSE_MAX_ITERATIONS, entry.fresh_iterations + REUSE_EXTRA_ITERATIONS) if exact
                       else min(cap, ITERATIVE_MAX_ITERATIONS))
            try:
                ok = run(entry.factor, entry.row, entry.col, allowed, predict=True)
            except SolverError:
                ok, y = False, None
            if ok:
                entry.backoff = 1
                workspace.counts["reused"] += 1
            else:
                entry.skip, entry.backoff = entry.backoff, min(2 * entry.backoff, 16)
    if not ok:
        t = time.perf_counter()
        factor = None
        if (entry is not None and entry.factor is not None and hasattr(entry.factor, "refactor")
                and not entry.reanalyse and workspace.reuse):
            try:
                entry.factor.refactor(scaled)
                factor = entry.factor
                stages.append("refactorised")
                workspace.counts["refactorisations"] += 1
            except SolverError:
                factor = None
        if factor is None:
            if entry is not None:
                entry.free()
            stages.append("new")
            factor = _build(backend, scaled, structure, (d, c))
            if workspace is not None:
                workspace.counts["setups"] += 1
        setup_s += time.perf_counter() - t
        before_iterations = iterations
        try:
            ok = run(factor, None, None, cap)
            if not ok and stages[-1] == "refactorised":  # stale analysis: one full factorisation
                factor.free()
                entry.factor = None
                stages.append("new")
                t = time.perf_counter()
                factor = _build(backend, scaled, structure, (d, c))
                workspace.counts["setups"] += 1
                setup_s += time.perf_counter() - t
                before_iterations = iterations
                ok = run(factor, None, None, cap)
        except SolverError:
            factor.free()
            if entry is not None:
                entry.factor = None
            raise
        if entry is not None:
            entry.factor, entry.row, entry.col = factor, d.copy(), c.copy()
            entry.scaled_data = scaled.data.copy() if exact else None
            # a refactorisation on a stale analysis (pivot order, matching) that needed many
            # iterations: analyse afresh next time
            fresh_iterations = iterations - before_iterations
            entry.fresh_iterations = fresh_iterations
            if stages[-1] == "new":
                entry.full_iterations = fresh_iterations
            entry.reanalyse = (exact and stages[-1] == "refactorised"
                               and fresh_iterations > max(10, 2 * entry.full_iterations))
        else:
            factor.free()
    x = y * c
    if not np.all(np.isfinite(x)):
        raise SolverError(f"{backend} returned a non-finite solution (singular or overflowing system)")
    if not ok:
        if entry is not None:
            entry.free()
        raise SolverError(
            f"{backend} reached a relative residual of {history[-1]:.3e} after {iterations} iterations, "
            f"above rtol={rtol:g}; the system is too ill-conditioned (reduce the viscosity contrast or "
            "refine the grid)"
        )
    if entry is not None:
        entry.solution = x.copy()
    setup = "+".join(stages) if stages else "new"
    return x, LinearSolveInfo(backend, history[-1], iterations, setup_s, solve_s, history, setup=setup)
