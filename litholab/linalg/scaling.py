"""Row and column equilibration of a sparse system, and the change measure of a kept factorisation.

:func:`equilibrate` scales ``A`` to ``D A C``: the rows by their largest
magnitude, then the columns of ``D A`` by theirs, so that every row and column
of the result has largest entry 1 (the max-norm equilibration of LAPACK's
``xGEEQU``; Anderson et al. 1999, *LAPACK Users' Guide*, 3rd ed., section 2.4.4,
without its rounding to powers of the radix). The rows of a Stokes system
scale with the local viscosity (Pa s m^-2), which may vary by six orders of
magnitude; equilibrated, the back ends factorise, and the Krylov iteration
measures its residual on, a system whose entries are all at most one.

:func:`changed_rows` counts the rows of a new system that differ from those of
the system a kept factorisation was built on, both scaled as that
factorisation was: a preconditioner exact for ``A0`` solves ``A0 + E`` in at
most ``rank(E) + 1`` Krylov iterations, and the changed rows bound that rank.
Both kernels are compiled with numba.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from numba import njit

from .errors import SolverError


def equilibrate(matrix: sp.csr_matrix) -> tuple[np.ndarray, np.ndarray, sp.csr_matrix]:
    """Row then column equilibration: ``D A C`` with every row's and column's largest ``|a_ij|`` 1.

    Parameters
    ----------
    matrix : scipy.sparse.csr_matrix (n, m)
        The system, in any units.

    Returns
    -------
    d : ndarray (n,)
        Row factors ``1 / max_j |a_ij|`` (inverse units of the rows).
    c : ndarray (m,)
        Column factors ``1 / max_i |d_i a_ij|`` (units of the unknowns).
    scaled : scipy.sparse.csr_matrix (n, m)
        ``D A C``, dimensionless, on the pattern of ``matrix``.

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
def changed_rows(indptr, indices, data, d, c, d_old, c_old, old_data, tolerance, limit):
    """Rows in which ``D_old A C_old`` differs from the old scaled matrix by more than ``tolerance``.

    Parameters
    ----------
    indptr, indices : ndarray of int
        The CSR pattern, shared by the old and the new matrix.
    data : ndarray of float
        The new matrix ``A`` scaled by its own factors: ``D A C``.
    d, c : ndarray of float
        The new matrix's row and column factors.
    d_old, c_old : ndarray of float
        The factors the kept factorisation was built with.
    old_data : ndarray of float
        The values of that scaled system, ``D_old A_old C_old``.
    tolerance : float
        Largest change of an entry (dimensionless: entries are at most 1) that
        leaves its row unchanged.
    limit : int
        Counting stops past it.

    Returns
    -------
    int
        The number of changed rows, or ``limit + 1`` if there are more than ``limit``.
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

