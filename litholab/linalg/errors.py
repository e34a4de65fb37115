"""The error of a failed linear solve."""


class SolverError(RuntimeError):
    """A linear solve failed or did not reach the requested residual."""

