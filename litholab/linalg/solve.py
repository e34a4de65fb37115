"""The entry point of every linear solve: :func:`solve_linear`.

It checks the arguments, equilibrates the system (:mod:`litholab.linalg.scaling`),
resolves the back end (:mod:`litholab.linalg.choice`, ``"auto"`` with its
fallbacks) and runs one :class:`~litholab.linalg.attempt.SolveAttempt` per
candidate until one converges: without a workspace a fresh preconditioner and
flexible GMRES, with a :class:`~litholab.linalg.SolverWorkspace` the
workspace's reuse steps (:meth:`~litholab.linalg.SolverWorkspace.solve`).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ..validation import check_positive
from .attempt import LinearSolveInfo, SolveAttempt
from .choice import candidates
from .errors import SolverError
from .scaling import equilibrate
from .structure import SaddlePoint
from .workspace import SolverWorkspace


def resolve_backend(solver, unknowns: int | None = None):
    """Return the concrete back end for ``solver`` (``"auto"`` resolved by size).

    A :class:`SolverWorkspace` is returned unchanged (it resolves per solve),
    so that a caller may pass the result on to :func:`solve_linear`.

    Parameters
    ----------
    solver : str or SolverWorkspace
        ``"auto"``, a registered back end or a workspace.
    unknowns : int, optional
        Size of the system.

    Returns
    -------
    str or SolverWorkspace
        The back end ``"auto"`` would try first, the name given, or the workspace.

    Raises
    ------
    ValueError
        As :func:`~litholab.linalg.choice.candidates`.

    Examples
    --------
    >>> resolve_backend("auto", 10)
    'superlu'
    """
    if isinstance(solver, SolverWorkspace):
        return solver
    return candidates(solver, unknowns)[0]


def solve_linear(matrix: sp.csr_matrix, rhs: np.ndarray, *, solver="auto", rtol: float = 1e-10,
                 max_iterations: int | None = None, structure: SaddlePoint | None = None,
                 x0: np.ndarray | None = None) -> tuple[np.ndarray, LinearSolveInfo]:
    """Solve ``matrix @ x = rhs``: a preconditioner from a back end, FGMRES to ``rtol``.

    Parameters
    ----------
    matrix : scipy.sparse matrix (n, n)
        The system, in the caller's units (e.g. Pa s m^-2 for Stokes momentum rows).
    rhs : ndarray (n,)
        Right-hand side, in the units of ``matrix @ x``.
    solver : str or SolverWorkspace, optional
        ``"auto"``, a registered back end (``"superlu"``, ``"pardiso"``,
        ``"amg"``, ...) or a :class:`SolverWorkspace` that keeps
        preconditioners between calls.
    rtol : float, optional
        Required relative residual of the row-equilibrated system (dimensionless).
    max_iterations : int, optional
        Largest number of Krylov iterations with a freshly built
        preconditioner (default
        :data:`~litholab.linalg.attempt.EXACT_MAX_ITERATIONS` for direct back
        ends, :data:`~litholab.linalg.attempt.ITERATIVE_MAX_ITERATIONS` for
        approximate ones).
    structure : SaddlePoint, optional
        Block structure of a saddle-point system (needed by ``"amg"``).
    x0 : ndarray (n,), optional
        Initial guess, in the units of ``x`` (default: the workspace's last
        solution on this pattern, else zero).

    Returns
    -------
    x : ndarray (n,)
        Solution, in the caller's units (e.g. m/s and Pa for Stokes).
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
        attempt = SolveAttempt(backend, scaled, bs, d, c, rtol=rtol, max_iterations=max_iterations,
                               structure=structure)
        try:
            x = workspace.solve(attempt, x0) if workspace is not None else _solve_fresh(attempt, x0)
        except SolverError as err:
            errors.append(f"{backend} failed ({err})")
            if workspace is not None and name == "auto" and backend != "superlu":
                workspace.drop(backend, str(err))
            if k == len(chain) - 1:
                raise SolverError("; ".join(errors)) from err
            continue
        info = attempt.info()
        if errors:
            info.fallback = "; ".join(errors) + f"; solved with {backend}"
        if workspace is not None:
            info.dropped = dict(workspace.dropped)
            workspace.record(info, a, b)
        return x, info
    raise AssertionError("unreachable")


def _solve_fresh(attempt: SolveAttempt, x0: np.ndarray | None) -> np.ndarray:
    """A new preconditioner, FGMRES from ``x0``, the preconditioner freed: the solve without a workspace."""
    attempt.start_from(x0)
    factor = attempt.factorise()
    try:
        ok = attempt.iterate(factor)
    finally:
        factor.free()
    x = attempt.solution()
    if not ok:
        raise attempt.not_converged()
    return x
