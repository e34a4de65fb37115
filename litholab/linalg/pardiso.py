"""The ``"pardiso"`` back end: Intel MKL PARDISO through pypardiso's library handle.

PARDISO (Schenk & Gaertner 2004, "Solving unsymmetric sparse systems of linear
equations with PARDISO", Future Gener. Comput. Syst. 20, 475-487) in Intel
MKL, called through ``ctypes`` on the library that ``pypardiso`` (the optional
dependency ``litholab[fast]``) loads. Each factorisation keeps its own MKL
handle, so that a workspace may keep several; a numeric refactorisation
(phase 22) reuses the symbolic analysis (phase 11: ordering by nested
dissection, pivoting structure). The parameters (:data:`PARDISO_IPARM`) leave
scaling, matching and most refinement to :func:`~litholab.linalg.solve_linear`,
which equilibrates first and iterates with flexible GMRES after.
"""

from __future__ import annotations

import ctypes
import functools
import glob
import importlib.util
import os
import site
import sys

import numpy as np
import scipy.sparse as sp

from ..registry import register
from .errors import SolverError


@functools.cache
def pardiso_available() -> bool:
    """Whether ``pypardiso`` can be imported (looked up once per process).

    Returns
    -------
    bool
        True when the ``"pardiso"`` back end can be built.
    """
    return importlib.util.find_spec("pypardiso") is not None


#: PARDISO parameters (1-based iparm index: value) of the ``"pardiso"`` back end (MKL Developer
#: Reference, "pardiso iparm parameter"): 1 own parameters; 2 nested-dissection ordering (METIS);
#: 8 MKL's default refinement (at most two steps, after perturbed pivots only: the outer Krylov
#: iteration does the rest); 10 pivots perturbed at
#: 1e-6 (the saddle point's pressure block is zero; the Krylov iteration repairs the perturbation);
#: 11 and 13 no scaling and no weighted matching of MKL's own (the system arrives equilibrated,
#: :mod:`litholab.linalg.scaling`); 35 zero-based indices. ``benchmarks/README.md`` records why
#: the pivot and matching settings differ from MKL's defaults.
PARDISO_IPARM = {1: 1, 2: 2, 8: 0, 10: 6, 11: 0, 13: 0, 35: 1}

_pardiso_solver = None


@functools.cache
def _intended_threads() -> int:
    """MKL threads the process asked for (MKL_NUM_THREADS, else OMP_NUM_THREADS); 0: MKL's own choice.

    numba's parallel loops share MKL's OpenMP runtime here: ``numba.set_num_threads`` (which
    :func:`litholab.markers.locate.run_prange` calls to run a loop serially and back) resets the
    runtime's thread count to numba's default, overriding ``OMP_NUM_THREADS``; PARDISO on two
    threads is not bit-for-bit reproducible, so every call pins MKL's own count to the asked one.
    """
    for var in ("MKL_NUM_THREADS", "OMP_NUM_THREADS"):
        try:
            n = int(os.environ.get(var, "").split(",")[0])
        except ValueError:
            continue
        if n > 0:
            return n
    return 0


def shared_pardiso():
    """The process's one ``pypardiso.PyPardisoSolver`` (created on first use, then reused).

    It is pypardiso's own module-level solver: importing pypardiso creates
    it, searching the file system for MKL unless ``PYPARDISO_MKL_RT`` names
    the library (:func:`mkl_runtime`), so a second solver would search
    again. :class:`PardisoFactor` uses only its library handle and keeps its
    own MKL handle (``pt``) per factorisation, so the shared solver never
    holds a factorisation.

    Returns
    -------
    pypardiso.PyPardisoSolver
        The solver whose MKL library handle every :class:`PardisoFactor` calls.

    Examples
    --------
    >>> import scipy.sparse as sp
    >>> from litholab.linalg import solve_linear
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

        # pypardiso's own module-level solver: only its library handle is used (every factor keeps its own pt)
        solver = pypardiso.ps
        solver.set_statistical_info_off()
        _pardiso_solver = solver
    return _pardiso_solver


def mkl_runtime() -> str | None:
    """MKL's runtime library where the ``mkl`` wheel installs it, if it loads: the path, else None.

    A listing of the ``lib`` folder of the prefix or the user base (shortest
    name first), where ``pip install litholab[fast]`` puts ``libmkl_rt``.
    pypardiso finds MKL by itself, but in a virtual environment, where
    ``ctypes.util.find_library`` does not look, it searches every folder
    below the prefix, once when it is imported. The command line passes this
    path to it as ``PYPARDISO_MKL_RT`` (:func:`litholab.cli.main`); a
    library never sets the environment itself.

    Returns
    -------
    str or None
        The library's path.
    """
    found = []
    for base in (sys.prefix, site.USER_BASE):
        for lib in ("lib", "Lib", "Library/bin"):
            found += glob.glob(os.path.join(base, lib, "*mkl_rt*"))
    return next((path for path in sorted(found, key=len) if _loads(path)), None)


def _loads(path: str) -> bool:
    """Whether the shared library at ``path`` loads (pypardiso would fail on it, not search on)."""
    try:
        ctypes.CDLL(path)
    except OSError:
        return False
    return True


@register("linear_solver", "pardiso", description="Intel MKL PARDISO direct factorisation (pypardiso, optional)")
class PardisoFactor:
    """A PARDISO factorisation (real non-symmetric, ``mtype=11``) with its own MKL handle.

    The constructor runs the symbolic analysis (phase 11) and the numeric
    factorisation (22); :meth:`refactor` repeats only phase 22 for a matrix
    of the same sparsity pattern; :meth:`solve` is phase 33 and :meth:`free`
    releases MKL's memory (phase -1).

    Parameters
    ----------
    matrix : scipy.sparse.csr_matrix (n, n)
        The matrix to factorise (the equilibrated system, dimensionless), with
        sorted indices.

    Raises
    ------
    SolverError
        If MKL reports an error in the analysis or the factorisation.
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
        threads = shared_pardiso().libmkl.MKL_Set_Num_Threads_Local      # C interface: int by value
        previous = threads(ctypes.c_int(_intended_threads()))
        try:
            self._call(self._pt.ctypes.data_as(ctypes.POINTER(self._pt_ctype)), ctypes.byref(one), ctypes.byref(one),
                       ctypes.byref(ctypes.c_int32(11)), ctypes.byref(ctypes.c_int32(phase)),
                       ctypes.byref(ctypes.c_int32(self._n)), self._data.ctypes.data_as(dp),
                       self._ia.ctypes.data_as(ip), self._ja.ctypes.data_as(ip), self._perm.ctypes.data_as(ip),
                       ctypes.byref(one), self._iparm.ctypes.data_as(ip), ctypes.byref(ctypes.c_int32(0)),
                       b.ctypes.data_as(dp), x.ctypes.data_as(dp), ctypes.byref(err))
        finally:
            threads(ctypes.c_int(previous))
        if err.value != 0:
            raise SolverError(f"PARDISO phase {phase} failed with MKL error {err.value}")

    def refactor(self, matrix: sp.csr_matrix) -> None:
        """Numeric factorisation of ``matrix`` (same pattern), reusing the symbolic analysis."""
        self._data = np.ascontiguousarray(matrix.data, dtype=float)
        empty = np.zeros(1)
        self._phase(22, empty, empty.copy())

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        """Return ``A^-1 rhs`` for the factorised matrix ``A`` (phase 33)."""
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

