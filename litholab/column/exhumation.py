"""Exhumation-rate histories ``v(t)`` and the rock displacement over a step.

The exhumation rate is the speed (m/s) at which rock moves **up** toward the
surface in a frame fixed to the surface; it is negative during deposition
(burial). It may differ per column and vary in time: constant, a function of
time, or a table of times and rates (linearly interpolated, held constant
outside the table).

Rock displacement over a step ``[t, t + dt]`` is integrated with an explicit
Runge-Kutta tableau of the registry family ``integrator``
(:mod:`litholab.integrators`: ``euler``, ``rk2``, ``rk4`` and any tableau a
user registers). The velocity is uniform along a column, so the stages only
sample ``v`` in time (see :func:`stage_velocity`), and a method of order
``p`` is exact for rates that are polynomials of degree ``p - 1`` in time
(RK2 for linear, RK4 for cubic ``v(t)``).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from litholab import SECONDS_PER_YEAR
from litholab.integrators import ButcherTableau
from litholab.integrators import integrator as tableau_named
from litholab.validation import check_finite, check_increasing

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
                raise ValueError(f"exhumation rate must be a scalar or have shape ({self.ncol},), "
                                 f"got shape {const.shape}")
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


def stage_velocity(rate: ExhumationRate, t: float, dt: float, integrator: str | ButcherTableau) -> np.ndarray:
    """Mean rock velocity over ``[t, t + dt]`` by an explicit Runge-Kutta tableau (m/s, shape (ncol,)).

    For ``dz/dt = v(t)``, a rate that depends on time only, every stage of a
    tableau ``(a, b, c)`` is ``k_i = v(t + c_i dt)`` whatever ``a`` is, so
    one step moves the rock by ``dt sum_i b_i v(t + c_i dt)``: the mean
    velocity returned here. Stages that share a time are evaluated once.

    Parameters
    ----------
    rate : ExhumationRate
        The rate history (m/s).
    t, dt : float
        Start and length of the step (s).
    integrator : str or ButcherTableau
        A member of the registry family ``integrator`` (``"euler"``,
        ``"rk2"``, ``"rk4"``, or one a user registered), or a tableau.

    Examples
    --------
    >>> v = ExhumationRate(lambda t: np.array([t]))
    >>> [float(stage_velocity(v, 0.0, 2.0, m)[0]) for m in ("euler", "rk2", "rk4")]
    [0.0, 1.0, 1.0]
    """
    tableau = integrator if isinstance(integrator, ButcherTableau) else tableau_named(integrator, "integrator")
    return mean_stage_velocity(rate, t, dt, stage_weights(tableau))


def stage_weights(tableau: ButcherTableau) -> tuple[tuple[float, float], ...]:
    """``((c, weight), ...)``: the tableau's distinct stage times (fractions of a step) and their summed weights b.

    Examples
    --------
    >>> from litholab.integrators import RK4
    >>> [(c, round(w, 12)) for c, w in stage_weights(RK4)]
    [(0.0, 0.166666666667), (0.5, 0.666666666667), (1.0, 0.166666666667)]
    """
    weights: dict[float, float] = {}
    for c, b in zip(tableau.c, tableau.b):
        if b != 0.0:
            weights[c] = weights.get(c, 0.0) + b
    return tuple(weights.items())


def mean_stage_velocity(rate: ExhumationRate, t: float, dt: float, weights) -> np.ndarray:
    """``sum_c w_c rate(t + c dt)`` over :func:`stage_weights` ``weights`` (m/s, shape (ncol,))."""
    (c0, w0), *rest = weights
    v = np.asarray(rate(t + c0 * dt), dtype=float)
    if not rest and w0 == 1.0:
        return v
    total = w0 * v
    for c, w in rest:
        total = total + w * np.asarray(rate(t + c * dt), dtype=float)
    return total
