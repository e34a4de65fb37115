"""The error of a failed linear solve, shared by the back ends, the Krylov iteration and the solve."""


class SolverError(RuntimeError):
    """A linear solve failed or did not reach the requested residual.

    Raised by a back end that cannot factorise (a singular matrix, an MKL
    error), by the Krylov iteration on non-finite values, and by
    :func:`~litholab.linalg.solve_linear` when every back end tried fails or
    stays above ``rtol``; the message names the back end and the residual.
    """
