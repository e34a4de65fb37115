"""The state a run keeps across its linear solves, and the rules for reusing it.

A :class:`SolverWorkspace` keeps, per sparsity pattern, the last
preconditioner, the equilibration it was built with and the last solution.
:meth:`SolverWorkspace.solve` runs one back end's solve as three named steps,
each counting itself:

1. *try the kept preconditioner* (``"reused"``): flexible GMRES with the
   previous factors as a preconditioner of the new matrix, for a bounded
   number of iterations; skipped when too many rows changed since the factors
   were built, and after a failure for 1, 2, 4 ... (at most 16) solves;
2. *refactorise numerically on the kept analysis* (``"refactorised"``): the
   back end's ``refactor`` (same pattern, ordering and symbolic analysis);
3. *factorise afresh* (``"new"``), also after a refactorisation on a stale
   analysis that did not converge.

A kept preconditioner exact for ``A0`` solves ``A0 + E`` in at most
``rank(E) + 1`` Krylov iterations in exact arithmetic (the preconditioned
operator ``I + E A0^-1`` is the identity plus a matrix of rank at most
``rank(E)``): the changed rows bound that rank, which is why step 1 counts
them (:func:`~litholab.linalg.scaling.changed_rows`).

The factorisations are C libraries' objects (SuperLU, MKL handles): a copy or a
pickle of a workspace leaves them out (``__getstate__``), and the copy
factorises afresh at its next solve.
"""

from __future__ import annotations

import copy
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np

from .attempt import ITERATIVE_MAX_ITERATIONS, SolveAttempt
from .choice import check_solver_name
from .errors import SolverError
from .scaling import changed_rows

#: Iterations an attempt with the kept preconditioner may take; it stops earlier once its observed
#: rate of convergence predicts more. An iteration count (not wall time), so that a run's
#: results do not depend on the machine's load.
REUSE_MAX_ITERATIONS = 30
#: An attempt with a kept direct factorisation may take at most this many iterations more than
#: the solve with the fresh one took: about what a numeric refactorisation costs in triangular
#: solves on 2D staggered Stokes systems (see ``benchmarks/README.md``).
REUSE_EXTRA_ITERATIONS = 8
#: A kept direct factorisation is tried only if at most :data:`REUSE_EXTRA_ITERATIONS` rows of the
#: system, scaled as the factorisation was, changed by more than this (entries are at most 1 after
#: equilibration).
REUSE_CHANGE_TOLERANCE = 0.1
#: Longest run of solves that skip a kept preconditioner after it failed (the back-off doubles up to it).
MAX_BACKOFF = 16
#: A refactorisation whose solve needed more iterations than this and than twice the last fresh
#: factorisation's is on a stale analysis (pivot order): the next rebuild analyses afresh.
STALE_MIN_ITERATIONS = 10


@dataclass(eq=False)
class PatternEntry:
    """What a workspace keeps for one sparsity pattern and back end.

    Attributes
    ----------
    indptr, indices : ndarray
        The CSR pattern.
    backend : str
        The back end whose preconditioner is kept.
    factor : object or None
        The kept preconditioner (never copied or pickled: see ``__getstate__``).
    row, col : ndarray or None
        Equilibration factors ``d`` and ``c`` of the system ``factor`` was built on.
    scaled_data : ndarray or None
        Values of that scaled system (direct back ends only), to count changed rows.
    solution : ndarray or None
        The last solution on this pattern (the caller's units), the next initial guess.
    skip, backoff : int
        Solves still to skip the kept preconditioner, and the next skip length.
    reanalyse : bool
        Whether the next rebuild must analyse afresh rather than refactorise.
    full_iterations, fresh_iterations : int
        Iterations of the last solve with a new factorisation, and with the last
        rebuilt (new or refactorised) one.
    """

    indptr: np.ndarray
    indices: np.ndarray
    backend: str
    factor: object = None
    row: np.ndarray | None = None
    col: np.ndarray | None = None
    solution: np.ndarray | None = None
    skip: int = 0
    backoff: int = 1
    reanalyse: bool = False
    full_iterations: int = 0
    fresh_iterations: int = 0
    scaled_data: np.ndarray | None = None

    def __getstate__(self):
        """The entry without its factor (a C library's object): copies and pickles rebuild it."""
        state = self.__dict__.copy()
        state["factor"] = None
        return state

    def matches(self, matrix) -> bool:
        """Whether ``matrix`` (CSR) has this entry's sparsity pattern."""
        return (self.indptr.size == matrix.indptr.size and self.indices.size == matrix.indices.size
                and np.array_equal(self.indptr, matrix.indptr) and np.array_equal(self.indices, matrix.indices))

    def free(self) -> None:
        """Release the kept preconditioner."""
        if self.factor is not None:
            self.factor.free()
        self.factor = None

    def worth_trying(self, attempt: SolveAttempt) -> bool:
        """Whether the kept preconditioner is tried on ``attempt``'s system (counts a back-off down)."""
        if self.factor is None:
            return False
        if self.skip > 0:
            self.skip -= 1
            return False
        if attempt.exact and self.scaled_data is not None:
            s = attempt.scaled
            changed = changed_rows(s.indptr, s.indices, s.data, attempt.d, attempt.c, self.row, self.col,
                                   self.scaled_data, REUSE_CHANGE_TOLERANCE, REUSE_EXTRA_ITERATIONS)
            return changed <= REUSE_EXTRA_ITERATIONS
        return True

    def reuse_allowance(self, attempt: SolveAttempt) -> int:
        """Iterations the kept preconditioner may take on ``attempt``'s system."""
        if attempt.exact:
            return min(REUSE_MAX_ITERATIONS, self.fresh_iterations + REUSE_EXTRA_ITERATIONS)
        return min(attempt.cap, ITERATIVE_MAX_ITERATIONS)

    def reuse_succeeded(self) -> None:
        """The kept preconditioner converged: try it again at the next solve."""
        self.backoff = 1

    def reuse_failed(self) -> None:
        """The kept preconditioner did not converge: skip it for the next ``backoff`` solves, then twice as many."""
        self.skip, self.backoff = self.backoff, min(2 * self.backoff, MAX_BACKOFF)

    def can_refactor(self) -> bool:
        """Whether the kept factor can be refactorised numerically on its analysis."""
        return self.factor is not None and hasattr(self.factor, "refactor") and not self.reanalyse

    def keep(self, attempt: SolveAttempt) -> None:
        """Record the system the factor was just rebuilt on by ``attempt``, and how many iterations it took."""
        self.row, self.col = attempt.d.copy(), attempt.c.copy()
        self.scaled_data = attempt.scaled.data.copy() if attempt.exact else None
        fresh = attempt.last_iterations
        self.fresh_iterations = fresh
        if attempt.stage == "new":
            self.full_iterations = fresh
        self.reanalyse = (attempt.exact and attempt.stage == "refactorised"
                          and fresh > max(STALE_MIN_ITERATIONS, 2 * self.full_iterations))


class SolverWorkspace:
    """Linear-solver state kept across the solves of one run (pass it as ``solver=``).

    Per sparsity pattern (at most ``max_patterns``, least recently used
    dropped) it keeps the last preconditioner (factorisation or AMG
    hierarchy), the scaling it was built with and the last solution. A solve
    on a known pattern first iterates with the old preconditioner and the old
    solution as initial guess, for at most :data:`REUSE_EXTRA_ITERATIONS` more
    iterations than the solve with the fresh one took (an iteration count, so
    that results do not depend on the machine's load; it gives up earlier
    when its rate of convergence predicts more); then it refactorises
    (symbolic analysis reused where the back end can). A kept direct
    factorisation is not tried when more than :data:`REUSE_EXTRA_ITERATIONS`
    rows of the system changed by more than :data:`REUSE_CHANGE_TOLERANCE`
    since it was built (a moved viscosity jump). When the old
    preconditioner fails, the next solves rebuild at once, for 1, 2, 4 ...
    (at most 16) solves, before trying it again.

    A copy (``copy.copy``, ``copy.deepcopy``) or a pickle of a workspace holds
    no factorisation (C libraries' objects): it keeps the scaling, the last
    solutions and its own counters, and factorises afresh at its next solve.

    Parameters
    ----------
    solver : str, optional
        ``"auto"`` or a registered back end.
    max_patterns : int, optional
        Sparsity patterns remembered (e.g. 2 for a Stokes and a heat solve).
    reuse : bool, optional
        False: a fresh preconditioner every solve (the workspace then keeps
        only the last solutions, as initial guesses, and the dropped back ends).
    record_system : bool, optional
        Keep the last system solved as :attr:`last_system` (benchmarks).

    Attributes
    ----------
    dropped : dict
        Back end -> why it was dropped (``"auto"`` only: it failed once).
    counts : dict
        ``solves``, ``setups`` (new preconditioners), ``refactorisations``
        (numeric, analysis reused) and ``reused`` (solves on an old
        preconditioner).
    last_info : LinearSolveInfo or None
        What the last solve did.
    last_system : tuple or None
        ``(matrix, rhs)`` of the last solve, with ``record_system``.

    Examples
    --------
    >>> import scipy.sparse as sp
    >>> from litholab.linalg import solve_linear
    >>> A = sp.csr_matrix(np.array([[4.0, 1.0], [1.0, 3.0]]))
    >>> ws = SolverWorkspace("superlu")
    >>> x1, i1 = solve_linear(A, np.array([1.0, 2.0]), solver=ws)
    >>> x2, i2 = solve_linear(A * 1.01, np.array([1.0, 2.0]), solver=ws)
    >>> i1.setup, i2.setup, i2.relative_residual < 1e-10
    ('new', 'reused', True)
    """

    def __init__(self, solver: str = "auto", *, max_patterns: int = 2, reuse: bool = True,
                 record_system: bool = False):
        self.solver = check_solver_name(solver)
        self.record_system = bool(record_system)
        self.last_system = None
        self.last_info = None
        if not isinstance(max_patterns, (int, np.integer)) or max_patterns < 1:
            raise ValueError(f"max_patterns must be an integer >= 1, got {max_patterns!r}")
        self.max_patterns = int(max_patterns)
        self.reuse = bool(reuse)
        self.dropped: dict[str, str] = {}
        self.counts = dict(solves=0, setups=0, refactorisations=0, reused=0)
        self._entries: OrderedDict = OrderedDict()

    def __repr__(self):
        return f"SolverWorkspace({self.solver!r}, patterns={len(self._entries)}, dropped={list(self.dropped)})"

    def __getstate__(self):
        """The workspace with its own counters and entries, and no factorisation (rebuilt at the next solve)."""
        state = self.__dict__.copy()
        state["counts"] = dict(self.counts)
        state["dropped"] = dict(self.dropped)
        state["_entries"] = OrderedDict((key, copy.copy(entry)) for key, entry in self._entries.items())
        return state

    def drop(self, backend: str, reason: str) -> None:
        """Leave ``backend`` out of this workspace's ``"auto"`` choice from now on (it failed)."""
        self.dropped[backend] = reason

    def record(self, info, matrix, rhs) -> None:
        """Remember the last solve's ``info`` (and, with ``record_system``, its system)."""
        self.last_info = info
        if self.record_system:
            self.last_system = (matrix, rhs)

    def solve(self, attempt: SolveAttempt, x0: np.ndarray | None = None) -> np.ndarray:
        """Run ``attempt`` reusing what this workspace keeps for its pattern; return the solution.

        Parameters
        ----------
        attempt : SolveAttempt
            One back end's solve of an equilibrated system.
        x0 : ndarray (n,), optional
            Initial guess (the caller's units; default the last solution on
            this pattern, else zero).

        Returns
        -------
        ndarray (n,)
            The solution, in the caller's units.

        Raises
        ------
        SolverError
            If the back end fails or the residual stays above ``rtol``.
        """
        entry = self._entry(attempt.scaled, attempt.backend)
        self.counts["solves"] += 1
        attempt.start_from(x0 if x0 is not None else entry.solution)
        ok = self._try_kept(entry, attempt) or self._rebuild(entry, attempt)
        x = attempt.solution()
        if not ok:
            entry.free()
            raise attempt.not_converged()
        entry.solution = x.copy()
        return x

    def _try_kept(self, entry: PatternEntry, attempt: SolveAttempt) -> bool:
        """Step 1: iterate with the kept preconditioner, if it is worth trying."""
        if not (self.reuse and entry.worth_trying(attempt)):
            return False
        ok = attempt.iterate_kept(entry.factor, entry.row, entry.col, entry.reuse_allowance(attempt))
        if ok:
            entry.reuse_succeeded()
            self.counts["reused"] += 1
        else:
            entry.reuse_failed()
        return ok

    def _refactorise(self, entry: PatternEntry, attempt: SolveAttempt) -> bool:
        """Step 2: refactorise the kept factor numerically on its analysis, if it can be."""
        if not (self.reuse and entry.can_refactor()) or not attempt.refactorise(entry.factor):
            return False
        self.counts["refactorisations"] += 1
        return True

    def _factorise(self, entry: PatternEntry, attempt: SolveAttempt) -> None:
        """Step 3: a new preconditioner in place of the kept one."""
        entry.free()
        entry.factor = attempt.factorise()
        self.counts["setups"] += 1

    def _rebuild(self, entry: PatternEntry, attempt: SolveAttempt) -> bool:
        """Steps 2 and 3: refactorise or factorise afresh, iterate, and keep the result (without ``reuse``, free it)."""
        if not self._refactorise(entry, attempt):
            self._factorise(entry, attempt)
        try:
            ok = attempt.iterate(entry.factor)
            if not ok and attempt.stage == "refactorised":  # a stale analysis: one new factorisation
                self._factorise(entry, attempt)
                ok = attempt.iterate(entry.factor)
        except SolverError:
            entry.free()
            raise
        if self.reuse:
            entry.keep(attempt)
        else:
            entry.free()
        return ok

    def _entry(self, matrix, backend) -> PatternEntry:
        """The entry of ``matrix``'s pattern and ``backend`` (a new one, evicting the least recently used)."""
        for key, entry in self._entries.items():
            if entry.backend == backend and entry.matches(matrix):
                self._entries.move_to_end(key)
                return entry
        entry = PatternEntry(matrix.indptr.copy(), matrix.indices.copy(), backend)
        key = object()
        self._entries[key] = entry
        while len(self._entries) > self.max_patterns:
            _, old = self._entries.popitem(last=False)
            old.free()
        return entry

    def free(self) -> None:
        """Release every kept preconditioner and solution."""
        for entry in self._entries.values():
            entry.free()
        self._entries.clear()

