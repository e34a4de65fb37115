"""The state a run keeps across its linear solves."""

from __future__ import annotations

import copy
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np

from .choice import _check_name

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
#: equilibration): a preconditioner exact for ``A0`` solves ``A0 + E`` in about ``rank(E) + 1``
#: Krylov iterations, and the changed rows bound that rank.
REUSE_CHANGE_TOLERANCE = 0.1


@dataclass
class _Entry:
    """What a workspace keeps for one sparsity pattern and back end (internal)."""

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
        return (self.indptr.size == matrix.indptr.size and self.indices.size == matrix.indices.size
                and np.array_equal(self.indptr, matrix.indptr) and np.array_equal(self.indices, matrix.indices))

    def free(self):
        if self.factor is not None:
            self.factor.free()
        self.factor = None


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
        False: a fresh preconditioner every solve (the workspace then only
        records dropped back ends).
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
        self.solver = _check_name(solver)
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

    def __getstate__(self):
        """The workspace with its own counters and entries, and no factorisation (rebuilt at the next solve)."""
        state = self.__dict__.copy()
        state["counts"] = dict(self.counts)
        state["dropped"] = dict(self.dropped)
        state["_entries"] = OrderedDict((key, copy.copy(entry)) for key, entry in self._entries.items())
        return state

    def __repr__(self):
        return f"SolverWorkspace({self.solver!r}, patterns={len(self._entries)}, dropped={list(self.dropped)})"

    def _entry(self, matrix, backend) -> _Entry:
        for key, entry in self._entries.items():
            if entry.backend == backend and entry.matches(matrix):
                self._entries.move_to_end(key)
                return entry
        entry = _Entry(matrix.indptr.copy(), matrix.indices.copy(), backend)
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

