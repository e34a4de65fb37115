"""KeptPreconditioner: the factors of the latest matrix, refactorised on a kept pattern."""

import numpy as np
import pytest
import scipy.sparse as sp

from litholab.linalg import KeptPreconditioner, SolverError


def laplacian(n, shift):
    main = (2.0 + shift) * np.ones(n)
    return sp.diags([-np.ones(n - 1), main, -np.ones(n - 1)], [-1, 0, 1], format="csr")


def test_each_update_makes_the_factors_exact_for_that_matrix():
    m = KeptPreconditioner("superlu")
    assert not m.ready
    b = np.linspace(1.0, 2.0, 30)
    for shift in (0.1, 1.0, 10.0):
        a = laplacian(30, shift) * 1e20  # badly scaled rows: the equilibration absorbs them
        m.update(a)
        assert m.ready and m.backend == "superlu"
        np.testing.assert_allclose(a @ m.apply(b), b, rtol=1e-10)
    assert m.factorisations == 3 and m.factorise_s > 0
    # another pattern is factorised afresh
    m.update(sp.identity(30, format="csr"))
    np.testing.assert_allclose(m.apply(b), b, rtol=1e-12)
    m.free()
    assert not m.ready


def test_singular_matrix_raises_a_solver_error():
    a = sp.csr_matrix(np.array([[1.0, 1.0], [1.0, 1.0]]))
    with pytest.raises(SolverError, match="superlu failed"):
        KeptPreconditioner("superlu").update(a)
