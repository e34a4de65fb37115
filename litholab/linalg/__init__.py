"""Sparse linear solves for every equation of the package (family ``linear_solver``).

One :func:`solve_linear` serves the Stokes and the heat solves. Every back end
is a *preconditioner* ``M ~ A^-1`` built from the equilibrated matrix, and one
right-preconditioned flexible GMRES (:func:`fgmres`, Saad 1993) drives the true
residual below ``rtol``: with a fresh direct factorisation it converges in one
or two iterations (it replaces iterative refinement and repairs the perturbed
pivots of a saddle point), with kept factors of an earlier matrix or a
multigrid preconditioner it takes more.

The modules, one concern each:

* :mod:`~litholab.linalg.solve`: :func:`solve_linear`, :func:`resolve_backend`;
* :mod:`~litholab.linalg.choice`: the names accepted, ``"auto"`` and its
  fallbacks (:func:`candidates`, :func:`backends`);
* :mod:`~litholab.linalg.attempt`: one back end's solve of one system
  (:class:`~litholab.linalg.attempt.SolveAttempt`) and its record
  :class:`LinearSolveInfo`;
* :mod:`~litholab.linalg.workspace`: :class:`SolverWorkspace`, the state kept
  across solves and the reuse steps (kept preconditioner, numeric
  refactorisation, new factorisation);
* :mod:`~litholab.linalg.scaling`: row and column equilibration (LAPACK's
  ``xGEEQU``) and the changed-row count of a kept factorisation;
* :mod:`~litholab.linalg.krylov`: :func:`fgmres`;
* :mod:`~litholab.linalg.preconditioner`: :class:`KeptPreconditioner`, a back
  end's factors of the latest of a sequence of matrices (the Newton-Krylov
  iterations of :mod:`litholab.model.newton`);
* the back ends, each registering itself: :mod:`~litholab.linalg.superlu`
  (``"superlu"``, SciPy's SuperLU), :mod:`~litholab.linalg.pardiso`
  (``"pardiso"``, Intel MKL PARDISO, optional ``litholab[fast]``),
  :mod:`~litholab.linalg.amg` (``"amg"``, the block preconditioner of
  May & Moresi 2008 for saddle points) and :mod:`~litholab.linalg.jacobi`
  (``"jacobi"``, the diagonal of a diagonally dominant system: the heat step);
* :mod:`~litholab.linalg.structure` (:class:`SaddlePoint`) and
  :mod:`~litholab.linalg.errors` (:class:`SolverError`).

A user may register another back end (``register("linear_solver", name,
description=...)``): a class built from a CSR matrix, with ``solve(rhs)``
applying ``M`` and ``free()``; optionally ``refactor(matrix)`` for a numeric
refactorisation on the same sparsity pattern, a class attribute
``exact = False`` for an approximate preconditioner and
``needs_structure = True`` to receive a :class:`SaddlePoint` as
``structure=`` and the row and column scaling ``(d, c)`` as ``scaling=``.

The reported relative residual is that of the row-equilibrated system,
``||D (b - A x)|| / ||D b||``. Under ``"auto"`` a back end that fails is
dropped for the rest of a workspace's life (:attr:`SolverWorkspace.dropped`).
"""
from .amg import BlockAMGPreconditioner, amg_available
from .attempt import EXACT_MAX_ITERATIONS, ITERATIVE_MAX_ITERATIONS, LinearSolveInfo
from .choice import AUTO_PARDISO_MIN_UNKNOWNS, backends, candidates
from .errors import SolverError
from .jacobi import JacobiPreconditioner
from .krylov import RESTART, fgmres
from .pardiso import PARDISO_IPARM, PardisoFactor, pardiso_available, shared_pardiso
from .preconditioner import KeptPreconditioner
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
    "JacobiPreconditioner", "KeptPreconditioner", "LinearSolveInfo", "PardisoFactor", "SaddlePoint", "SolverError",
    "SolverWorkspace", "SuperLUFactor",
    "amg_available", "backends", "candidates", "equilibrate", "fgmres", "pardiso_available", "resolve_backend",
    "shared_pardiso", "solve_linear",
]
