"""The block structure of a saddle-point system, as a back end that needs it receives it.

A staggered-grid Stokes system ``[[A, G], [B, C]] [u, p] = [f, g]`` orders the
velocity unknowns first and the pressures after them (Gerya 2010,
*Introduction to Numerical Geodynamic Modelling*, ch. 7). The
block preconditioner of the ``"amg"`` back end (May & Moresi 2008) treats the
two blocks apart and needs to know where they meet; :class:`SaddlePoint`
says so, with the rigid-body modes that guide its multigrid.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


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

