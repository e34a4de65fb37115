"""Newton-Krylov iterations for a nonlinear Stokes problem: a Picard start, a line search, inexact solves.

The discrete problem of a viscosity that depends on the flow is
``F(x) = A(eta(x)) x - b(x) = 0``, with ``x`` the unknowns of the assembled
system (velocity, scaled pressure). Picard iterations solve
``A(eta(x_k)) x_(k+1) = b(x_k)``, which converges linearly and stalls where
plastic yielding makes the problem stiff (Spiegelman, May & Wilson 2016,
*G-cubed* 17, 2213-2238). Newton's method solves ``J(x_k) dx = -F(x_k)`` with
the Jacobian ``J = dF/dx`` of the discrete residual and converges
quadratically near the solution. :func:`newton_krylov` runs the
combination that Fraters et al. (2019, *GJI* 218, 873-894) and ASPECT use:

1. **Picard start**: the first update is a Picard solve, and Picard solves go
   on while ``||F(x_k)|| > switch ||F(x_1)||`` (for at most
   ``max_picard_start`` solves): far from the solution Newton's linear model is
   poor and Picard is robust.
2. **Newton steps** with a *matrix-free* Jacobian (Knoll & Keyes 2004,
   *J. Comput. Phys.* 193, 357-397): ``J v ~ (F(x + h v) - F(x)) / h``, the
   directional derivative of the very residual the model assembles. It is the
   consistent Jacobian of every registered law and of the marker-to-node
   averaging in between (power-law creep, Drucker-Prager yield with softening,
   composites, friction sides), which an analytic Jacobian of the laws at the
   nodes would not be. ``h = sqrt(eps) ||y|| / ||v||`` in the equilibrated
   unknowns ``y`` (Knoll & Keyes 2004, section 2.2; their ``1 +`` is left out
   because equilibrated Stokes unknowns are far below 1).
3. **Inexact linear solves**: flexible GMRES on ``J`` preconditioned by a
   factorisation of a Picard matrix (that of ``x_k``, or of an earlier
   iterate or step while it still converges in a few iterations), to the relative
   residual of the Eisenstat-Walker forcing term (their "choice 2",
   ``eta_k = gamma (||F_k|| / ||F_(k-1)||)^alpha`` with ``gamma = 0.9``,
   ``alpha = 2`` and its safeguards; Eisenstat & Walker 1996, *SIAM J. Sci.
   Comput.* 17, 16-32), so that the linear solves are loose far from the
   solution and tighten as Newton converges.
4. **Line search**: backtracking on ``||F||`` (Armijo condition with
   ``c = 1e-4``, step halved at most ``max_backtracks`` times); a Newton
   direction that does not decrease the residual is replaced by a Picard step.

Convergence is the criterion of the Picard iterations, the relative change of
the velocity in the last update ``||dv|| / ||v||`` at most ``tolerance``, or,
after two Newton updates in a row, the error that quadratic convergence leaves
after the last one, ``dv_k^2 / dv_(k-1)`` (the velocity's relative error: a
Picard update underestimates it by ``1 / (1 - rate)``, a Newton update does
not). The iterations stop after ``max_solves`` linear systems (Picard solves
and Newton systems); :class:`NewtonReport` counts the factorisations among them.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..linalg import equilibrate, fgmres
from ..linalg.preconditioner import KeptPreconditioner

#: Eisenstat-Walker "choice 2" constants (gamma, alpha), the first forcing term and its cap.
FORCING_GAMMA, FORCING_ALPHA, FORCING_FIRST, FORCING_MAX = 0.9, 2.0, 0.1, 0.5
#: Smallest forcing term: the round-off of a forward-difference Jacobian is about sqrt(eps) ~ 1e-8
#: relative to ``||J||``, times the condition of the equilibrated system, so a Krylov solve asked
#: for much less stalls there and only spends residual evaluations.
FORCING_MIN = 1e-4
#: Armijo constant of the backtracking line search (sufficient decrease of ||F||).
ARMIJO = 1e-4
#: Relative residual of a Picard solve inside the iterations: this fraction of the nonlinear
#: tolerance (the error it leaves in the update is then far below the change that decides
#: convergence), and not below the floor.
PICARD_RTOL_FRACTION, PICARD_RTOL_MIN = 1e-2, 1e-12
#: Krylov iterations allowed per linear system with fresh factors (fewer when the observed rate predicts more).
MAX_KRYLOV = 40
#: Krylov iterations a system may take with kept factors of an earlier matrix before it is refactorised.
REUSE_KRYLOV = 15


@dataclass
class NewtonReport:
    """What :func:`newton_krylov` did.

    Attributes
    ----------
    x : ndarray
        The last iterate (units of the unknowns).
    converged : bool
        Whether the last update's relative velocity change is at most the tolerance.
    changes : list of float
        Relative velocity change of each update.
    residuals : list of float
        ``||F(x_k)||`` of each iterate, the first included (units of ``F``).
    steps : list of str
        ``"picard"`` or ``"newton"`` for each update.
    linear_solves : int
        Linear systems solved (Picard and Newton).
    factorisations : int
        Numeric factorisations of a Picard matrix among them.
    krylov_iterations : list of int
        Krylov iterations of each linear system.
    forcing : list of float
        The relative residual asked of each Newton system.
    evaluations : int
        Residual evaluations (each a viscosity update and an assembly).
    backtracks : int
        Halvings of the step taken by the line search.
    factorise_s : float
        Wall time of the factorisations (s).
    """

    x: np.ndarray
    converged: bool = False
    changes: list = field(default_factory=list)
    residuals: list = field(default_factory=list)
    steps: list = field(default_factory=list)
    linear_solves: int = 0
    factorisations: int = 0
    krylov_iterations: list = field(default_factory=list)
    forcing: list = field(default_factory=list)
    evaluations: int = 0
    backtracks: int = 0
    factorise_s: float = 0.0


def forcing_term(previous: float, residual: float, residual_before: float, target: float) -> float:
    """The Eisenstat-Walker (1996) choice-2 forcing term of the next Newton system.

    Parameters
    ----------
    previous : float
        The last forcing term (None-like ``nan`` before the first Newton system).
    residual, residual_before : float
        ``||F_k||`` and ``||F_(k-1)||``.
    target : float
        The residual norm at which the iterations would stop: the term is kept
        above ``0.5 target / ||F_k||`` so that the last system is not solved
        beyond what convergence needs.

    Returns
    -------
    float
        In ``[FORCING_MIN, FORCING_MAX]``.

    Examples
    --------
    The residual fell tenfold: ``0.9 * 0.1^2``.

    >>> round(forcing_term(0.1, 1e-2, 1e-1, 0.0), 6)
    0.009
    """
    if not np.isfinite(previous):
        eta = FORCING_FIRST
    else:
        eta = FORCING_GAMMA * (residual / residual_before) ** FORCING_ALPHA
        safeguard = FORCING_GAMMA * previous**FORCING_ALPHA
        if safeguard > 0.1:
            eta = max(eta, safeguard)
    if residual > 0:
        eta = max(eta, 0.5 * target / residual)
    return float(min(max(eta, FORCING_MIN), FORCING_MAX))


def newton_krylov(evaluate, x0: np.ndarray, *, velocity: slice, tolerance: float, max_solves: int,
                  preconditioner: KeptPreconditioner, switch: float = 0.1, max_picard_start: int = 5,
                  max_backtracks: int = 4, x0_solved: bool = False) -> NewtonReport:
    """Solve ``F(x) = 0`` by a Picard start and Newton-Krylov steps (module docstring).

    Parameters
    ----------
    evaluate : callable
        ``x -> (F(x), A(x))``: the nonlinear residual at ``x`` (1D) and the
        Picard matrix of ``x``'s viscosity (sparse), so that a Picard step is
        ``x - A(x)^-1 F(x)``.
    x0 : ndarray
        The first iterate (the previous step's solution, or a resting state).
    velocity : slice
        The velocity unknowns, whose relative change is the convergence measure.
    tolerance : float
        Converged when an update's relative velocity change is at most this.
    max_solves : int
        Most linear systems (Picard solves and Newton systems).
    preconditioner : KeptPreconditioner
        The kept factorisation of a Picard matrix, refactorised only when a
        system does not converge with it (:class:`_Systems`); kept by the caller
        between solves, so that the factors and the symbolic analysis of one
        step serve the next.
    switch : float, optional
        Newton steps once ``||F(x_k)|| <= switch ||F(x_1)||``, ``x_1`` the first (Picard) update.
    max_picard_start : int, optional
        Picard solves at most before the first Newton step, whatever the residual.
    max_backtracks : int, optional
        Halvings of a Newton step before it is replaced by a Picard step.
    x0_solved : bool, optional
        ``x0`` is itself a Picard solve (the first solve of a run, from a
        resting state): it takes the place of ``x_1`` in the switch, and the
        first update need not be a Picard solve.

    Returns
    -------
    NewtonReport

    Examples
    --------
    A scalar ``F(x) = x^3 - 8``, whose "Picard matrix" is ``x^2`` (a fixed
    point ``x = 8 / x^2`` would diverge):

    >>> import scipy.sparse as sp
    >>> def evaluate(x):
    ...     return x**3 - 8.0, sp.csr_matrix([[x[0] ** 2]])
    >>> r = newton_krylov(evaluate, np.array([3.0]), velocity=slice(0, 1), tolerance=1e-12,
    ...                   max_solves=20, preconditioner=KeptPreconditioner("superlu"), switch=1.0,
    ...                   x0_solved=True)
    >>> r.converged, round(float(r.x[0]), 12), r.steps[0]
    (True, 2.0, 'newton')
    """
    x = np.array(x0, dtype=float)
    F, A = evaluate(x)
    report = NewtonReport(x, evaluations=1)
    report.residuals.append(float(np.linalg.norm(F)))
    start_residual = report.residuals[0]
    systems = _Systems(preconditioner, report)
    picard_rtol = max(PICARD_RTOL_FRACTION * tolerance, PICARD_RTOL_MIN)
    eta = float("nan")
    t_start = preconditioner.factorise_s
    while report.linear_solves < max_solves and start_residual > 0:
        norm_f = report.residuals[-1]
        report.linear_solves += 1
        # the first solve is a Picard solve; the switch compares with its residual (Fraters et al. 2019)
        solved = 0 if x0_solved else 1
        picard = len(report.steps) < solved or (
            report.steps.count("picard") < max_picard_start and "newton" not in report.steps
            and norm_f > switch * report.residuals[solved])
        step = None
        if not picard:
            eta = forcing_term(eta, norm_f, report.residuals[-2] if len(report.residuals) > 1 else norm_f, 0.0)
            report.forcing.append(eta)
            direction = systems.solve(A, F, eta, jacobian_at=(evaluate, x))
            step = _line_search(evaluate, x, F, norm_f, direction, max_backtracks, report)
        if step is None:
            direction = systems.solve(A, F, picard_rtol)
            x_new = x + direction
            F_new, A_new = evaluate(x_new)
            report.evaluations += 1
            report.steps.append("picard")
        else:
            x_new, F_new, A_new, direction = step
            report.steps.append("newton")
        size = np.linalg.norm(x_new[velocity])
        change = float(np.linalg.norm(direction[velocity]) / size) if size > 0 else 0.0
        x, F, A = x_new, F_new, A_new
        report.changes.append(change)
        report.residuals.append(float(np.linalg.norm(F)))
        if change <= tolerance or _quadratic_estimate(report) <= tolerance:
            report.converged = True
            break
    report.x = x
    report.factorise_s = preconditioner.factorise_s - t_start
    return report


class _Systems:
    """The linear systems of one nonlinear solve, preconditioned by one kept factorisation.

    Each system ``K dx = -F`` (``K`` the Picard matrix ``A`` or the
    matrix-free Jacobian) is solved by FGMRES in the equilibration of its own
    ``A``, first with the kept factors of an earlier Picard matrix, for at most
    :data:`REUSE_KRYLOV` iterations (fewer when the observed rate predicts more);
    only when that fails is ``A`` factorised (numerically, on the kept
    analysis) and the solve continued with the fresh factors. A residual
    evaluation costs a fraction of a factorisation, so that a few more Krylov
    iterations are the cheaper way (``benchmarks/README.md``).
    """

    def __init__(self, preconditioner: KeptPreconditioner, report: NewtonReport):
        self.pc, self.report = preconditioner, report

    def solve(self, A, F: np.ndarray, rtol: float, jacobian_at=None) -> np.ndarray:
        """``dx`` with ``K dx = -F`` to the relative residual ``rtol``; ``K = J`` with ``jacobian_at=(evaluate, x)``."""
        equilibrated = equilibrate(A)
        d, c, scaled = equilibrated
        if jacobian_at is None:
            operator = scaled.__matmul__
        else:
            jacobian = difference_jacobian(*jacobian_at, F, c, self.report)

            def operator(u):
                return d * jacobian(u)
        rhs = -F * d
        if not np.any(rhs):
            return np.zeros_like(F)

        def precond(v):
            """The kept factors of ``A_old`` as a preconditioner of ``D A C``: ``C^-1 C_old M_old D_old D^-1 v``."""
            return self.pc.apply(v / d) / c

        u, iterations = None, 0
        if self.pc.ready:
            u, history, ok = fgmres(operator, precond, rhs, rtol=rtol, maxiter=REUSE_KRYLOV, predict=True)
            iterations = len(history) - 1
            if ok:
                self.report.krylov_iterations.append(iterations)
                return u * c
        self.pc.update(A, equilibrated)
        self.report.factorisations += 1
        u, history, _ = fgmres(operator, precond, rhs, u, rtol=rtol, maxiter=MAX_KRYLOV, predict=True)
        self.report.krylov_iterations.append(iterations + len(history) - 1)
        return u * c


def _quadratic_estimate(report: NewtonReport) -> float:
    """The relative velocity error left after two Newton updates in a row, ``dv_k^2 / dv_(k-1)``.

    Where Newton converges quadratically, ``e_(k+1) ~ C e_k^2`` and the update
    ``dv_k ~ e_k``, so ``dv_k / dv_(k-1) ~ C e_(k-1)`` and the error after the
    update is about ``dv_k^2 / dv_(k-1)``. Infinite unless the last two
    updates were Newton steps and the second was the smaller.
    """
    if len(report.steps) < 2 or report.steps[-2:] != ["newton", "newton"]:
        return float("inf")
    before, last = report.changes[-2], report.changes[-1]
    return last**2 / before if 0 < last < before else float("inf")


def difference_jacobian(evaluate, x: np.ndarray, F: np.ndarray, column_scale: np.ndarray, counter=None):
    """The matrix-free Jacobian ``u -> J(x) (C u)`` of ``evaluate``'s residual by a forward difference.

    Parameters
    ----------
    evaluate : callable
        ``x -> (F(x), ...)``.
    x, F : ndarray
        The point and its residual ``F(x)``.
    column_scale : ndarray
        ``C``: the direction is ``C u`` and the step ``h = sqrt(eps) ||x / C|| / ||u||``
        (Knoll & Keyes 2004), relative in the equilibrated unknowns.
    counter : NewtonReport, optional
        Its ``evaluations`` counts the residual evaluations.

    Returns
    -------
    callable
        ``u -> (F(x + h C u) - F(x)) / h`` (units of ``F``).

    Examples
    --------
    >>> f = lambda x: (np.array([x[0] ** 2 + x[1], 3.0 * x[1]]), None)
    >>> x = np.array([2.0, 1.0]); J = difference_jacobian(f, x, f(x)[0], np.ones(2))
    >>> np.round(J(np.array([1.0, 0.0])), 6)
    array([4., 0.])
    """
    c = column_scale
    y_norm = float(np.linalg.norm(x / c)) or 1.0

    def jacobian(u):
        u_norm = float(np.linalg.norm(u))
        if u_norm == 0:
            return np.zeros_like(F)
        h = np.sqrt(np.finfo(float).eps) * y_norm / u_norm
        F_h = evaluate(x + h * (c * u))[0]
        if counter is not None:
            counter.evaluations += 1
        return (F_h - F) / h

    return jacobian


def _line_search(evaluate, x, F, norm_f: float, direction, max_backtracks: int, report: NewtonReport):
    """``(x_new, F_new, A_new, step)`` of the backtracking line search, or None when it found no decrease."""
    alpha = 1.0
    for k in range(max_backtracks + 1):
        x_new = x + alpha * direction
        F_new, A_new = evaluate(x_new)
        report.evaluations += 1
        if np.all(np.isfinite(F_new)) and np.linalg.norm(F_new) <= (1.0 - ARMIJO * alpha) * norm_f:
            return x_new, F_new, A_new, alpha * direction
        if k < max_backtracks:
            report.backtracks += 1
            alpha *= 0.5
    return None


__all__ = ["NewtonReport", "difference_jacobian", "forcing_term", "newton_krylov"]
