"""Exhumation-rate histories ``v(t)`` and the rock displacement over a step.

The exhumation rate is the speed (m/s) at which rock moves **up** toward the
surface in a frame fixed to the surface; it is negative during deposition
(burial). It may differ per column and vary in time: constant, a function of
time, or a table of times and rates (linearly interpolated, held constant
outside the table).

Rock displacement over a step ``[t, t + dt]`` is integrated with Euler, RK2
(midpoint) or RK4; the velocity is uniform along a column, so the stages only
sample ``v`` in time and RK2/RK4 are exact for linear/cubic ``v(t)``.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from litholab import SECONDS_PER_YEAR
from litholab.validation import check_choice, check_finite, check_increasing

#: Time integrators of the rock displacement.
INTEGRATORS = ("euler", "rk2", "rk4")

#: m/s per mm/yr.
MM_PER_YR = 1.0e-3 / SECONDS_PER_YEAR


class ExhumationRate:
    """Exhumation rate of ``ncol`` columns as a function of time (m/s, positive up).

    Parameters
    ----------
    rate : float, array_like (ncol,), callable or array_like (ntimes,) / (ntimes, ncol)
        A constant rate (m/s), one per column, a function ``rate(t) -> (ncol,)``
        of time ``t`` in seconds, or (with ``times``) a table of rates.
    ncol : int
        Number of columns.
    times : array_like (ntimes,), optional
        Strictly increasing times (s) of a rate table.

    Examples
    --------
    >>> v = ExhumationRate(1.0 * MM_PER_YR, ncol=2)
    >>> v(0.0) / MM_PER_YR
    array([1., 1.])
    >>> table = ExhumationRate([0.0, 2.0], times=[0.0, 10.0])
    >>> table(5.0), table(20.0)
    (array([1.]), array([2.]))
    """

    def __init__(self, rate, ncol: int = 1, *, times=None):
        if int(ncol) != ncol or ncol < 1:
            raise ValueError(f"ncol must be a positive integer, got {ncol!r}")
        self.ncol = int(ncol)
        self._fn: Callable | None = None
        self._times = None
        if callable(rate):
            self._fn = rate
            check_finite("exhumation rate", self(0.0), "m s-1")
        elif times is not None:
            self._times = check_increasing("exhumation times", times, "s")
            table = check_finite("exhumation rates", rate, "m s-1")
            if table.ndim == 1:
                table = table[:, None]
            if table.shape[0] != self._times.size or table.shape[1] not in (1, self.ncol):
                raise ValueError(
                    f"exhumation rates must have shape ({self._times.size},) or ({self._times.size}, {self.ncol}) "
                    f"to match times, got shape {np.shape(rate)}"
                )
            self._table = np.broadcast_to(table, (self._times.size, self.ncol)).copy()
        else:
            const = check_finite("exhumation rate", rate, "m s-1")
            if const.ndim > 1 or const.size not in (1, self.ncol):
                raise ValueError(f"exhumation rate must be a scalar or have shape ({self.ncol},), got shape {const.shape}")
            self._const = np.broadcast_to(const.ravel(), (self.ncol,)).copy()

    @property
    def is_constant(self) -> bool:
        """True when the rate does not change in time."""
        return self._fn is None and self._times is None

    def __call__(self, t: float) -> np.ndarray:
        """Rate of every column at time ``t`` (s), shape (ncol,), m/s."""
        if self._fn is not None:
            return np.broadcast_to(np.asarray(self._fn(t), dtype=float), (self.ncol,))
        if self._times is not None:
            times = self._times
            if t <= times[0]:
                return self._table[0]
            if t >= times[-1]:
                return self._table[-1]
            i = int(np.searchsorted(times, t)) - 1
            w = (t - times[i]) / (times[i + 1] - times[i])
            return (1.0 - w) * self._table[i] + w * self._table[i + 1]
        return self._const


def stage_velocity(rate: ExhumationRate, t: float, dt: float, integrator: str) -> np.ndarray:
    """Mean rock velocity over ``[t, t + dt]`` estimated by ``integrator`` (m/s, shape (ncol,)).

    The displacement over the step is ``dt`` times this.

    Examples
    --------
    >>> v = ExhumationRate(lambda t: np.array([t]))
    >>> [float(stage_velocity(v, 0.0, 2.0, m)[0]) for m in INTEGRATORS]
    [0.0, 1.0, 1.0]
    """
    if integrator == "euler":
        return np.asarray(rate(t), dtype=float)
    if integrator == "rk2":
        return np.asarray(rate(t + 0.5 * dt), dtype=float)
    if integrator == "rk4":
        return (np.asarray(rate(t)) + 4.0 * np.asarray(rate(t + 0.5 * dt)) + np.asarray(rate(t + dt))) / 6.0
    check_choice("integrator", integrator, INTEGRATORS)
    raise AssertionError("unreachable")
