"""Anderson acceleration of a fixed-point iteration ``x <- g(x)`` (Anderson 1965; Walker & Ni 2011).

The Picard iterations of :class:`litholab.model.StokesFlow` are the fixed-point
map ``g(x) = S(eta(x))``: a Stokes solve ``S`` with the viscosity of the iterate
``x`` (velocity and pressure). Plain Picard takes ``x_(k+1) = g(x_k)``; Anderson
mixing takes the affine combination of the last ``depth + 1`` outputs whose
residuals ``f_i = g(x_i) - x_i`` combine to the smallest norm,

    x_(k+1) = g_k - dG gamma,   gamma = argmin || f_k - dF gamma ||_2,

with ``dF`` and ``dG`` the differences of consecutive residuals and outputs.
The weights of an affine combination sum to one, so every linear constraint
the outputs share (the prescribed boundary velocities) holds for the mixture.
"""

from __future__ import annotations

import numpy as np

from ..registry import register
from ..validation import check_count


class AndersonMixer:
    """The Anderson update of a fixed-point iteration, kept between the iterations of one solve.

    Parameters
    ----------
    depth : int
        Number of previous residual differences mixed (>= 1).
    fit : slice, optional
        The entries of the vectors whose residual norm is minimised (default
        all); the others follow with the same weights. StokesFlow fits the
        velocity, whose change is its convergence measure, and carries the
        pressure along.

    Examples
    --------
    A linear map converges in a few mixed steps where plain iteration
    contracts by 0.9 a step:

    >>> a = np.diag([0.9, 0.5]); b = np.array([1.0, 1.0])
    >>> mixer, x = AndersonMixer(2), np.zeros(2)
    >>> for _ in range(4):
    ...     x = mixer.update(x, a @ x + b)
    >>> np.allclose(x, np.linalg.solve(np.eye(2) - a, b))
    True
    """

    def __init__(self, depth: int, fit: slice = slice(None)):
        self.depth, self.fit = check_count("depth", depth, 1), fit
        self._outputs: list[np.ndarray] = []
        self._residuals: list[np.ndarray] = []

    def update(self, x: np.ndarray, g: np.ndarray) -> np.ndarray:
        """The next iterate from the iterate ``x`` and its image ``g = g(x)`` (same shape, 1D)."""
        x, g = np.asarray(x, dtype=float), np.asarray(g, dtype=float)
        self._outputs.append(g)
        self._residuals.append(g - x)
        del self._outputs[:-(self.depth + 1)], self._residuals[:-(self.depth + 1)]
        if len(self._residuals) < 2:
            return g
        d_f = np.diff(np.array(self._residuals)[:, self.fit], axis=0).T
        d_g = np.diff(np.array(self._outputs), axis=0).T
        gamma = np.linalg.lstsq(d_f, self._residuals[-1][self.fit], rcond=None)[0]
        return g - d_g @ gamma


__all__ = ["AndersonMixer"]


register("picard_acceleration", "none", None, description="plain Picard: each iterate is the last Stokes solve")
register("picard_acceleration", "anderson", AndersonMixer,
         description="Anderson mixing of the last anderson_depth iterates (Walker & Ni 2011)")
