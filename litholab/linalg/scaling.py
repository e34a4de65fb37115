"""Row and column equilibration of a sparse system."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from numba import njit

from .errors import SolverError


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
def changed_rows(indptr, indices, data, d, c, d_old, c_old, old_data, tolerance, limit):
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

