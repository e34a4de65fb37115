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
smallest grids up). The ``"amg"`` back end is chosen from
:data:`AUTO_ITERATIVE_MIN_UNKNOWNS` unknowns of a saddle-point system; that
threshold is None (never): up to 401 x 401 nodes the refactorised pardiso
solve is the faster one at every viscosity contrast of the benchmark.
"""

from __future__ import annotations

import copy
import ctypes
import functools
import importlib.util
import time
from collections import OrderedDict
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numba import njit

from .registry import get, names, register
from .validation import check_positive

#: Smallest system (unknowns) for which ``"auto"`` prefers pardiso over SuperLU.
AUTO_PARDISO_MIN_UNKNOWNS = 60_000
#: Smallest saddle-point system (unknowns) for which ``"auto"`` prefers the ``"amg"`` back end;
#: None: never (up to 401 x 401 nodes the numeric refactorisation of pardiso is faster at every
#: viscosity contrast of ``litholab bench stokes``).
AUTO_ITERATIVE_MIN_UNKNOWNS: int | None = None
#: Krylov iterations allowed after a fresh exact factorisation (more means the factors are too perturbed).
EXACT_MAX_ITERATIONS = 100
#: Direct back ends iterate to ``rtol * EXACT_MARGIN`` (accepting ``rtol``): with a fresh
#: factorisation every iteration gains about four orders, so 1 ends at 1e-12 to 1e-10 for rtol 1e-10.
EXACT_MARGIN = 1.0
#: Iterations over which a residual below the accepted one must at least halve, else it has
#: reached the system's round-off floor and :func:`fgmres` stops.
STAGNATION_WINDOW = 3
#: Krylov iterations allowed with an approximate preconditioner (``exact = False``).
ITERATIVE_MAX_ITERATIONS = 1000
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
#: Expected cost of a numeric refactorisation relative to a first factorisation (symbolic analysis reused).
REFACTOR_SHARE = 0.25
#: Restart length of :func:`fgmres` (Krylov vectors kept).
RESTART = 60


class SolverError(RuntimeError):
    """A linear solve failed or did not reach the requested residual."""


@functools.cache
def pardiso_available() -> bool:
    """Return True when ``pypardiso`` can be imported (looked up once per process)."""
    return importlib.util.find_spec("pypardiso") is not None


@functools.cache
def amg_available() -> bool:
    """Return True when ``pyamg`` can be imported (looked up once per process)."""
    return importlib.util.find_spec("pyamg") is not None


@dataclass(frozen=True, eq=False)
class SaddlePoint:
    """Block structure of a saddle-point system: ``n_velocity`` unknowns first, then the pressure.

    Parameters
    ----------
    n_velocity : int
        Number of leading (velocity) unknowns; the rest are pressures.
    near_nullspace : ndarray (n_velocity, k), optional
        Velocity fields the viscous operator barely resists (rigid-body
        translations and rotation, in m/s per unit), given to the multigrid
        of the ``"amg"`` back end so that stiff inclusions are coarsened as
        rigid bodies.

    Examples
    --------
    >>> SaddlePoint(12).n_velocity
    12
    >>> SaddlePoint(0)
    Traceback (most recent call last):
    ...
    ValueError: n_velocity must be an integer >= 1, got 0
    """

    n_velocity: int
    near_nullspace: np.ndarray | None = None

    def __post_init__(self):
        if not isinstance(self.n_velocity, (int, np.integer)) or self.n_velocity < 1:
            raise ValueError(f"n_velocity must be an integer >= 1, got {self.n_velocity!r}")
        if self.near_nullspace is not None:
            b = np.asarray(self.near_nullspace, dtype=float)
            if b.ndim != 2 or b.shape[0] != self.n_velocity:
                raise ValueError(f"near_nullspace must have shape ({self.n_velocity}, k), got shape {b.shape}")


def backends() -> tuple[str, ...]:
    """Names accepted by :func:`solve_linear`: ``"auto"`` and the registered back ends."""
    return ("auto",) + names("linear_solver")


def _check_name(solver) -> str:
    if not isinstance(solver, str) or solver not in backends():
        raise ValueError(f"solver must be one of {', '.join(repr(n) for n in backends())} or a SolverWorkspace, "
                         f"got {solver!r}")
    if solver == "pardiso" and not pardiso_available():
        raise ValueError("solver 'pardiso' needs the pypardiso package (pip install litholab[fast]), "
                         "which is not installed; use solver='superlu' or 'auto'")
    if solver == "amg" and not amg_available():
        raise ValueError("solver 'amg' needs the pyamg package, which is not installed; use solver='auto'")
    return solver


def candidates(solver: str, unknowns: int | None = None, structure: SaddlePoint | None = None,
               dropped=(), reuse: bool = False) -> list[str]:
    """Back ends to try, in order, for ``solver`` on a system of ``unknowns`` (``"auto"`` resolved).

    An explicit name gives itself; ``"auto"`` gives the preferred back end by
    size followed by its fallbacks, less those in ``dropped`` (SuperLU, the
    last resort, is always kept). With ``reuse`` (a :class:`SolverWorkspace`
    that keeps factorisations) pardiso is preferred at every size: its
    refactorisation on a kept analysis is faster than SuperLU's from the
    smallest grids up.

    Examples
    --------
    >>> candidates("superlu")
    ['superlu']
    >>> candidates("auto", 100)
    ['superlu']
    """
    _check_name(solver)
    if solver != "auto":
        return [solver]
    n = 0 if unknowns is None else int(unknowns)
    chain = []
    if (structure is not None and amg_available() and AUTO_ITERATIVE_MIN_UNKNOWNS is not None
            and n >= AUTO_ITERATIVE_MIN_UNKNOWNS):
        chain.append("amg")
    if pardiso_available() and (reuse or unknowns is None or n >= AUTO_PARDISO_MIN_UNKNOWNS):
        chain.append("pardiso")
    chain.append("superlu")
    return [c for c in chain if c not in dropped or c == "superlu"]


def resolve_backend(solver, unknowns: int | None = None, structure: SaddlePoint | None = None):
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
    return candidates(solver, unknowns, structure)[0]


# --- back ends ------------------------------------------------------------------------------------

@register("linear_solver", "superlu", description="SuperLU direct factorisation (scipy; COLAMD ordering)")
class SuperLUFactor:
    """SciPy's SuperLU factorisation of a CSR matrix (COLAMD column ordering).

    :meth:`refactor` factorises a matrix of the same sparsity pattern with the
    column permutation of the first factorisation (no new ordering).
    """

    name = "superlu"
    exact = True

    def __init__(self, matrix: sp.csr_matrix):
        self._lu = self._factor(matrix.tocsc(), "COLAMD")
        self._perm = np.argsort(self._lu.perm_c)  # A[:, perm] is A Pc: its natural order is COLAMD's
        self._permuted = False

    @staticmethod
    def _factor(csc, permc_spec):
        try:
            return spla.splu(csc, permc_spec=permc_spec)
        except RuntimeError as err:  # "Factor is exactly singular"
            raise SolverError(f"SuperLU factorisation failed: {err}") from err

    def refactor(self, matrix: sp.csr_matrix) -> None:
        """Numeric factorisation of ``matrix`` (same pattern) with the stored column permutation."""
        self._lu = None
        self._lu = self._factor(matrix.tocsc()[:, self._perm], "NATURAL")
        self._permuted = True

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        y = self._lu.solve(rhs)
        if not self._permuted:
            return y
        x = np.empty_like(y)
        x[self._perm] = y
        return x

    def free(self) -> None:
        self._lu = None


#: PARDISO parameters (1-based iparm index: value) used by the ``"pardiso"`` back end: own
#: parameters, nested dissection, pivots perturbed at 1e-6 (the saddle point has a zero pressure
#: block; MKL's 1e-13 gave factors that the Krylov iteration repairs more slowly), no scaling
#: and no weighted matching of MKL's own (:func:`solve_linear` equilibrates rows and columns
#: first; MKL's matching on top of that gave factors that needed several times more Krylov
#: iterations at high viscosity contrasts and cost a third of every numeric refactorisation),
#: no refinement inside MKL (the outer Krylov iteration does it), zero-based indices.
PARDISO_IPARM = {1: 1, 2: 2, 8: 0, 10: 6, 11: 0, 13: 0, 35: 1}

_pardiso_solver = None


def shared_pardiso():
    """The process's one ``pypardiso.PyPardisoSolver`` (created on first use, then reused).

    Creating a solver searches the file system for MKL (a fraction of a
    second); :class:`PardisoFactor` uses only its library handle and keeps its
    own MKL handle (``pt``) per factorisation, so the shared solver never holds
    a factorisation.

    Examples
    --------
    >>> import scipy.sparse as sp
    >>> if pardiso_available():
    ...     A = sp.csr_matrix(np.array([[4.0, 1.0], [1.0, 3.0]]))
    ...     x, info = solve_linear(A, np.array([1.0, 2.0]), solver="pardiso")
    ...     held = bool(shared_pardiso().pt.any())
    ...     same = shared_pardiso() is shared_pardiso()
    ... else:
    ...     held, same = False, True
    >>> held, same
    (False, True)
    """
    global _pardiso_solver
    if _pardiso_solver is None:
        import pypardiso

        solver = pypardiso.PyPardisoSolver(mtype=11)
        solver.set_statistical_info_off()
        _pardiso_solver = solver
    return _pardiso_solver


@register("linear_solver", "pardiso", description="Intel MKL PARDISO direct factorisation (pypardiso, optional)")
class PardisoFactor:
    """A PARDISO factorisation (real non-symmetric, ``mtype=11``) with its own MKL handle.

    The constructor runs the symbolic analysis (phase 11) and the numeric
    factorisation (22); :meth:`refactor` repeats only phase 22 for a matrix
    of the same sparsity pattern; :meth:`solve` is phase 33 and :meth:`free`
    releases MKL's memory (phase -1).
    """

    name = "pardiso"
    exact = True

    def __init__(self, matrix: sp.csr_matrix):
        lib = shared_pardiso()
        self._call = lib._mkl_pardiso
        self._pt_ctype = lib._pt_type[0]
        self._pt = np.zeros(64, dtype=lib._pt_type[1])
        self._iparm = np.zeros(64, dtype=np.int32)
        self._n = matrix.shape[0]
        self._ia = np.ascontiguousarray(matrix.indptr, dtype=np.int32)
        self._ja = np.ascontiguousarray(matrix.indices, dtype=np.int32)
        self._data = np.ascontiguousarray(matrix.data, dtype=float)
        self._perm = np.zeros(0, dtype=np.int32)
        self._held = True
        for key, value in PARDISO_IPARM.items():
            self._iparm[key - 1] = value
        empty = np.zeros(1)
        try:
            self._phase(11, empty, empty.copy())
            self._phase(22, empty, empty.copy())
        except SolverError:
            self.free()
            raise

    def _phase(self, phase: int, b: np.ndarray, x: np.ndarray) -> None:
        err = ctypes.c_int32(0)
        ip, dp = ctypes.POINTER(ctypes.c_int32), ctypes.POINTER(ctypes.c_double)
        one = ctypes.c_int32(1)
        self._call(self._pt.ctypes.data_as(ctypes.POINTER(self._pt_ctype)), ctypes.byref(one), ctypes.byref(one),
                   ctypes.byref(ctypes.c_int32(11)), ctypes.byref(ctypes.c_int32(phase)),
                   ctypes.byref(ctypes.c_int32(self._n)), self._data.ctypes.data_as(dp),
                   self._ia.ctypes.data_as(ip), self._ja.ctypes.data_as(ip), self._perm.ctypes.data_as(ip),
                   ctypes.byref(one), self._iparm.ctypes.data_as(ip), ctypes.byref(ctypes.c_int32(0)),
                   b.ctypes.data_as(dp), x.ctypes.data_as(dp), ctypes.byref(err))
        if err.value != 0:
            raise SolverError(f"PARDISO phase {phase} failed with MKL error {err.value}")

    def refactor(self, matrix: sp.csr_matrix) -> None:
        """Numeric factorisation of ``matrix`` (same pattern), reusing the symbolic analysis."""
        self._data = np.ascontiguousarray(matrix.data, dtype=float)
        empty = np.zeros(1)
        self._phase(22, empty, empty.copy())

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        b = np.ascontiguousarray(rhs, dtype=float)
        x = np.zeros_like(b)
        self._phase(33, b, x)
        return x

    def free(self) -> None:
        """Release MKL's memory of the factorisation (phase -1)."""
        if not getattr(self, "_held", False):
            return
        self._held = False
        try:
            empty = np.zeros(1)
            self._phase(-1, empty, empty.copy())
        except SolverError:
            pass
        finally:
            self._pt[:] = 0

    def __del__(self):
        try:
            self.free()
        except Exception:  # interpreter shutdown: MKL releases the memory with the process
            pass


@register("linear_solver", "amg",
          description="block-triangular preconditioner of a saddle point: AMG on velocity, Schur diagonal "
                      "on pressure (May & Moresi 2008)")
class BlockAMGPreconditioner:
    """Block upper-triangular preconditioner of a saddle-point system (velocity AMG, diagonal Schur).

    For the scaled system ``[[A, G], [B, C]]`` (``A`` the ``n_velocity``
    square velocity block) one application solves ``S p = g`` with the
    diagonal Schur approximation ``S = C - diag(B diag(A)^-1 G)`` and then
    ``A u = f - G p`` with one smoothed-aggregation V-cycle (``pyamg``, two
    symmetric Gauss-Seidel sweeps before and after). The multigrid is built on
    the unscaled velocity block (``scaling`` undone), Jacobi-scaled and
    symmetrised, with rows that hold only a diagonal (prescribed velocities)
    solved exactly and taken out of it; the structure's near-null space (the
    rigid-body modes) guides the aggregation.
    """

    name = "amg"
    exact = False
    needs_structure = True

    def __init__(self, matrix: sp.csr_matrix, structure: SaddlePoint | None = None, scaling=None):
        if structure is None:
            raise SolverError("the 'amg' back end needs the block structure of a saddle-point system "
                              "(structure=SaddlePoint(n_velocity)); use a direct back end for other systems")
        import pyamg

        nv = int(structure.n_velocity)
        n = matrix.shape[0]
        d, c = (np.ones(n), np.ones(n)) if scaling is None else scaling
        self._G = matrix[:nv, nv:].tocsr()
        B = matrix[nv:, :nv].tocsr()
        C = matrix[nv:, nv:].diagonal()
        A_hat = matrix[:nv, :nv].tocsr()
        d_hat = A_hat.diagonal()
        if np.any(d_hat == 0):
            raise SolverError("the velocity block has zero diagonal entries; 'amg' cannot precondition it")
        schur = C - np.asarray(B.multiply(self._G.T.tocsr().multiply(1.0 / d_hat[None, :])).sum(axis=1)).ravel()
        if np.any(schur == 0) or not np.all(np.isfinite(schur)):
            raise SolverError("the pressure Schur approximation has zero entries (a pressure with no velocity)")
        self._inv_schur = 1.0 / schur
        # the velocity block in the caller's units: D^-1 A_hat C^-1
        self._dv, self._cv = d[:nv], c[:nv]
        A = (sp.diags(1.0 / self._dv) @ A_hat @ sp.diags(1.0 / self._cv)).tocsr()
        diag = A.diagonal()
        self._fixed = np.diff(A.indptr) == 1
        self._fixed_diag = diag[self._fixed]
        interior = diag[~self._fixed]
        self._sign = -1.0 if np.count_nonzero(interior < 0) > interior.size // 2 else 1.0
        self._s = 1.0 / np.sqrt(np.abs(diag))
        As = (self._sign * (sp.diags(self._s) @ A @ sp.diags(self._s))).tocoo()
        keep = ~(self._fixed[As.row] | self._fixed[As.col])
        As = sp.csr_matrix((As.data[keep], (As.row[keep], As.col[keep])), shape=As.shape)
        sym = (0.5 * (As + As.T) + sp.diags(self._fixed.astype(float))).tocsr()
        if structure.near_nullspace is not None:
            modes = np.asarray(structure.near_nullspace, dtype=float) / self._s[:, None]
        else:
            modes = np.ones((nv, 1)) / self._s[:, None]
        modes[self._fixed] = 0.0
        smoother = ("block_gauss_seidel", {"sweep": "symmetric", "iterations": 2})
        self._ml = pyamg.smoothed_aggregation_solver(sym, B=modes, max_coarse=500, presmoother=smoother,
                                                     postsmoother=smoother)
        self._vcycle = self._ml.aspreconditioner(cycle="V")
        self._nv = nv
        self.levels = len(self._ml.levels)

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        f, g = rhs[:self._nv], rhs[self._nv:]
        p = g * self._inv_schur
        r = (f - self._G @ p) / self._dv
        u = self._s * (self._sign * self._vcycle.matvec(self._s * r))
        u[self._fixed] = r[self._fixed] / self._fixed_diag
        return np.concatenate([u / self._cv, p])

    def free(self) -> None:
        self._ml = self._vcycle = None


# --- Krylov iteration -----------------------------------------------------------------------------

def fgmres(matvec, precond, b: np.ndarray, x0: np.ndarray | None = None, *, rtol: float = 1e-10,
           maxiter: int = 100, restart: int = RESTART, budget_s: float | None = None,
           accept: float | None = None, predict: bool = False):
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
    accept : float, optional
        A looser residual that is good enough: once the residual is below it,
        iterations stop as soon as they stagnate (less than a halving over
        :data:`STAGNATION_WINDOW` iterations: the round-off floor of the
        system), instead of running on towards ``rtol``. Default ``rtol``.

    Returns
    -------
    x : ndarray (n,)
    history : list of float
        Relative residual at the start and after each iteration.
    converged : bool

    Examples
    --------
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
            stagnated = (accept is not None and history[-1] <= accept and len(history) > STAGNATION_WINDOW
                         and history[-1] > 0.5 * history[-1 - STAGNATION_WINDOW])
            if history[-1] <= rtol or hn == 0.0 or over_budget or stagnated:
                break
            V[j + 1] = w / hn
        if k == 0:
            break
        y = sla.solve_triangular(H[:k, :k], g[:k])
        x = x + y @ Z[:k]
        r = b - matvec(x)
        res = float(np.linalg.norm(r)) / bnorm
        history[-1] = res
        if accept is not None and res <= accept and len(history) > STAGNATION_WINDOW and (
                res > 0.5 * history[-1 - STAGNATION_WINDOW]):
            break
    return x, history, bool(res <= (rtol if accept is None else max(rtol, accept)))


# --- workspace ------------------------------------------------------------------------------------

@dataclass
class _Entry:
    """What a workspace keeps for one sparsity pattern and back end (internal)."""

    indptr: np.ndarray
    indices: np.ndarray
    backend: str
    factor: object = None
    row: np.ndarray | None = None
    col: np.ndarray | None = None
    setup_s: float = 0.0
    fresh_solve_s: float = 0.0
    solution: np.ndarray | None = None
    age: int = 0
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


# --- the solve ------------------------------------------------------------------------------------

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


def equilibrate(matrix: sp.csr_matrix) -> tuple[np.ndarray, np.ndarray, sp.csr_matrix]:
    """Row then column equilibration: ``D A C`` with every row's and column's largest ``|a_ij|`` 1.

    Returns ``(d, c, scaled)`` with the row factors ``d = 1 / max_j |a_ij|``
    and the column factors ``c`` of ``D A``.

    Raises
    ------
    SolverError
        If a row or column is empty (structurally singular system).

    Examples
    --------
    >>> d, c, s = equilibrate(sp.csr_matrix(np.array([[2.0, 0.0], [1.0, 4.0]])))
    >>> d.tolist(), c.tolist(), s.toarray().tolist()
    ([0.5, 0.25], [1.0, 1.0], [[1.0, 0.0], [0.25, 1.0]])
    """
    counts = np.diff(matrix.indptr)
    if np.any(counts == 0):
        raise SolverError(f"the system has {int(np.count_nonzero(counts == 0))} empty rows (singular)")
    d, c, data = _equilibrate_csr(matrix.indptr, matrix.indices, matrix.data, matrix.shape[1])
    for name, factors in (("rows", d), ("columns", c)):
        if not np.all(np.isfinite(factors)):
            raise SolverError(f"the system has {int(np.count_nonzero(~np.isfinite(factors)))} zero or non-finite "
                              f"{name} (singular)")
    scaled = sp.csr_matrix((data, matrix.indices, matrix.indptr), shape=matrix.shape, copy=False)
    scaled.has_sorted_indices = matrix.has_sorted_indices
    return d, c, scaled


@njit(cache=True, error_model="numpy")
def _changed_rows(indptr, indices, data, d, c, d_old, c_old, old_data, tolerance, limit):
    """Rows in which ``D_old A C_old`` differs from the old scaled matrix by more than ``tolerance``.

    ``data`` is the new matrix scaled by its own factors ``d`` and ``c``; the
    pattern is the old one's. Counting stops past ``limit`` (returns ``limit + 1``).
    """
    changed = 0
    for i in range(indptr.size - 1):
        ratio = d_old[i] / d[i]
        for k in range(indptr[i], indptr[i + 1]):
            j = indices[k]
            if abs(data[k] * ratio * (c_old[j] / c[j]) - old_data[k]) > tolerance:
                changed += 1
                break
        if changed > limit:
            break
    return changed


@njit(cache=True, error_model="numpy")
def _equilibrate_csr(indptr, indices, data, ncols):
    """Row then column max-norm factors of a CSR matrix and its scaled values (inf for a zero row/column)."""
    nrows = indptr.size - 1
    d = np.empty(nrows)
    for i in range(nrows):
        m = 0.0
        for k in range(indptr[i], indptr[i + 1]):
            a = abs(data[k])
            if a > m or a != a:  # NaN propagates
                m = a
        d[i] = 1.0 / m if m != 0.0 else np.inf
    colmax = np.zeros(ncols)
    for i in range(nrows):
        for k in range(indptr[i], indptr[i + 1]):
            colmax[indices[k]] = max(colmax[indices[k]], abs(data[k]) * d[i])
    c = np.empty(ncols)
    for j in range(ncols):
        c[j] = 1.0 / colmax[j] if colmax[j] > 0.0 else np.inf
    out = np.empty_like(data)
    for i in range(nrows):
        for k in range(indptr[i], indptr[i + 1]):
            out[k] = data[k] * d[i] * c[indices[k]]
    return d, c, out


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
        Block structure of a saddle-point system (needed by ``"amg"``; lets
        ``"auto"`` choose it for large systems).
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
    chain = candidates(name, a.shape[0], structure, workspace.dropped if workspace is not None else (),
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
    target = rtol * EXACT_MARGIN if exact else rtol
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
        y, hist, _ = fgmres(matvec, precond, bs, y, rtol=target, maxiter=maxiter, accept=rtol, predict=predict)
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
                entry.age += 1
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
        built_s = time.perf_counter() - t
        setup_s += built_s
        before, before_iterations = solve_s, iterations
        try:
            ok = run(factor, None, None, cap)
            if not ok and stages[-1] == "refactorised":  # stale analysis: one full factorisation
                factor.free()
                entry.factor = None
                stages.append("new")
                t = time.perf_counter()
                factor = _build(backend, scaled, structure, (d, c))
                workspace.counts["setups"] += 1
                built_s = time.perf_counter() - t
                setup_s += built_s
                before, before_iterations = solve_s, iterations
                ok = run(factor, None, None, cap)
        except SolverError:
            factor.free()
            if entry is not None:
                entry.factor = None
            raise
        if entry is not None:
            entry.factor, entry.row, entry.col = factor, d.copy(), c.copy()
            entry.scaled_data = scaled.data.copy() if exact else None
            if stages[-1] == "new" and hasattr(factor, "refactor"):
                built_s *= REFACTOR_SHARE  # the next rebuild will be a refactorisation
            entry.setup_s, entry.fresh_solve_s, entry.age = built_s, solve_s - before, 0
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
