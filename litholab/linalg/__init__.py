"""Sparse linear solves for every equation of the package (family ``linear_solver``).

One :func:`solve_linear` serves the Stokes and the heat solves. Every back end
is a *preconditioner* ``M ~ A^-1`` built from the scaled matrix, and one
right-preconditioned flexible GMRES (:func:`fgmres`) drives the true residual
below ``rtol``: with a fresh direct factorisation it converges in one or two
iterations (it replaces iterative refinement and repairs the perturbed pivots
of a saddle point), with stale factors or a multigrid preconditioner it takes
more. Registered back ends (a user may register more: a class built from a CSR
matrix, with ``solve(rhs)`` applying ``M`` and ``free()``; optionally
``refactor(matrix)`` for a numeric refactorisation on the same sparsity
pattern, a class attribute ``exact = False`` for an approximate
preconditioner and ``needs_structure = True`` to receive a
:class:`SaddlePoint` as ``structure=`` and the row and column scaling
``(d, c)`` as ``scaling=``):

* ``"superlu"``: :func:`scipy.sparse.linalg.splu` (COLAMD ordering; a
  refactorisation reuses the column permutation);
* ``"pardiso"``: Intel MKL PARDISO through ``pypardiso``'s library handle
  (optional dependency ``litholab[fast]``); each factorisation has its own MKL
  handle; a refactorisation reuses the symbolic analysis (phases 22 and 33
  without phase 11);
* ``"amg"``: for saddle-point (Stokes) systems only: the block upper-triangular
  preconditioner of May & Moresi (2008) -- one smoothed-aggregation AMG V-cycle
  (``pyamg``, rigid-body modes as near-null space) on the velocity block, the
  pressure Schur complement approximated by the diagonal
  ``C - diag(B diag(A)^-1 G)``, which on the staggered grid is the
  viscosity-scaled pressure mass matrix (``1/eta`` of the cell's faces).

Scaling: rows are divided by their largest coefficient (``D``), then columns
by theirs (``C``, LAPACK's ``geequ``); the solve runs on ``D A C``, and the
reported relative residual is ``||D (b - A x)|| / ||D b||``.

Reuse across calls: pass a :class:`SolverWorkspace` as ``solver=``. It keeps,
per sparsity pattern, the last preconditioner and solution. The next solve
first runs the Krylov iteration with the old preconditioner (and the previous
solution as initial guess) while that costs less than building a new one; then
it refactorises numerically (symbolic analysis reused), and only if that fails
does a full factorisation. Under ``"auto"`` a back end that fails is dropped for
the rest of the workspace's life (:attr:`SolverWorkspace.dropped`).

``"auto"`` chooses by size (the crossovers come from ``litholab bench stokes``):
for a one-off solve SuperLU below :data:`AUTO_PARDISO_MIN_UNKNOWNS` unknowns
and pardiso (when installed) above; with a :class:`SolverWorkspace` pardiso at
every size (its refactorisation on a kept analysis beats SuperLU from the
smallest grids up). ``"auto"`` never chooses ``"amg"``: it is used when
named (``benchmarks/README.md`` compares the back ends).
"""

from .amg import BlockAMGPreconditioner, amg_available
from .attempt import EXACT_MAX_ITERATIONS, ITERATIVE_MAX_ITERATIONS, LinearSolveInfo
from .choice import AUTO_PARDISO_MIN_UNKNOWNS, backends, candidates
from .errors import SolverError
from .krylov import RESTART, fgmres
from .pardiso import PARDISO_IPARM, PardisoFactor, pardiso_available, shared_pardiso
from .scaling import equilibrate
from .solve import resolve_backend, solve_linear
from .structure import SaddlePoint
from .superlu import SuperLUFactor
from .workspace import (
    REUSE_CHANGE_TOLERANCE,
    REUSE_EXTRA_ITERATIONS,
    REUSE_MAX_ITERATIONS,
    SolverWorkspace,
)

__all__ = [
    "AUTO_PARDISO_MIN_UNKNOWNS", "EXACT_MAX_ITERATIONS", "ITERATIVE_MAX_ITERATIONS", "PARDISO_IPARM", "RESTART",
    "REUSE_CHANGE_TOLERANCE", "REUSE_EXTRA_ITERATIONS", "REUSE_MAX_ITERATIONS", "BlockAMGPreconditioner",
    "LinearSolveInfo", "PardisoFactor", "SaddlePoint", "SolverError", "SolverWorkspace", "SuperLUFactor",
    "amg_available", "backends", "candidates", "equilibrate", "fgmres", "pardiso_available", "resolve_backend",
    "shared_pardiso", "solve_linear",
]
