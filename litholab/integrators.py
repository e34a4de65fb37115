"""Explicit Runge-Kutta integrators as Butcher tableaux (family ``integrator``).

One table of coefficients serves every integrator of the package: the 2D
markers (:func:`litholab.markers.advect_on_grid`), the 1D column's markers and
interface tracking (:mod:`litholab.column`) and the rock-surface chains. A
tableau ``(a, b, c)`` advances ``dx/dt = u(x, t)`` by

    k_i = u(x + dt sum_j a_ij k_j, t + c_i dt),   x_new = x + dt sum_i b_i k_i.

Built in: ``euler`` (order 1), ``rk2`` (explicit midpoint, order 2), ``rk4``
(classical, order 4). A user registers another explicit tableau without
editing litholab:

>>> from litholab.registry import register, get, unregister
>>> heun = register("integrator", "doctest-heun",
...                 ButcherTableau("doctest-heun", a=[[0, 0], [1, 0]], b=[0.5, 0.5], order=2),
...                 description="Heun's method, for a doctest")
>>> get("integrator", "doctest-heun").stages
2
>>> unregister("integrator", "doctest-heun")
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .registry import get, register


@dataclass(frozen=True)
class ButcherTableau:
    """An explicit Runge-Kutta method.

    Parameters
    ----------
    name : str
        Its registry name.
    a : array_like (s, s)
        Stage coefficients, strictly lower triangular (explicit method).
    b : array_like (s,)
        Weights, summing to 1 (consistency).
    order : int
        Formal order of accuracy (documentation and verification).
    c : array_like (s,), optional
        Stage times as fractions of the step; default the row sums of ``a``.
    """

    name: str
    a: tuple
    b: tuple
    order: int
    c: tuple = field(default=None)

    def __post_init__(self):
        a = np.atleast_2d(np.asarray(self.a, dtype=float))
        b = np.asarray(self.b, dtype=float).ravel()
        s = b.size
        if a.shape != (s, s):
            raise ValueError(f"integrator {self.name!r}: a must have shape ({s}, {s}) for {s} weights b, "
                             f"got {a.shape}")
        if np.any(np.triu(a) != 0.0):
            raise ValueError(f"integrator {self.name!r}: a must be strictly lower triangular (explicit), "
                             f"got {a.tolist()}")
        if not np.all(np.isfinite(a)) or not np.all(np.isfinite(b)) or abs(b.sum() - 1.0) > 1e-12:
            raise ValueError(f"integrator {self.name!r}: weights b must be finite and sum to 1, got {b.tolist()}")
        c = a.sum(axis=1) if self.c is None else np.asarray(self.c, dtype=float).ravel()
        if c.shape != (s,):
            raise ValueError(f"integrator {self.name!r}: c must have {s} entries, got {c.shape}")
        if not isinstance(self.order, (int, np.integer)) or self.order < 1:
            raise ValueError(f"integrator {self.name!r}: order must be an integer >= 1, got {self.order!r}")
        object.__setattr__(self, "a", tuple(map(tuple, a.tolist())))
        object.__setattr__(self, "b", tuple(b.tolist()))
        object.__setattr__(self, "c", tuple(c.tolist()))

    @property
    def stages(self) -> int:
        """Number of stages (velocity evaluations per step)."""
        return len(self.b)

    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(a, b, c)`` as float arrays (for numba kernels)."""
        return np.array(self.a), np.array(self.b), np.array(self.c)

    def step(self, x, y, velocity: Callable, dt: float, t: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """One step of points ``(x, y)`` (m) through ``velocity(x, y, t) -> (u, v)`` (m/s).

        Examples
        --------
        >>> x, y = get("integrator", "rk4").step(np.array([1.0]), np.array([0.0]), lambda x, y, t: (-y, x), 0.1)
        >>> bool(abs(x[0] - np.cos(0.1)) < 1e-7 and abs(y[0] - np.sin(0.1)) < 1e-7)
        True
        """
        ku, kv = [], []
        for i, (row, ci) in enumerate(zip(self.a, self.c)):
            px, py = x, y
            for j in range(i):
                if row[j] != 0.0:
                    px = px + dt * row[j] * ku[j]
                    py = py + dt * row[j] * kv[j]
            u, v = velocity(px, py, t + ci * dt)
            ku.append(np.asarray(u, dtype=float))
            kv.append(np.asarray(v, dtype=float))
        dx = sum(bi * k for bi, k in zip(self.b, ku) if bi != 0.0)
        dy = sum(bi * k for bi, k in zip(self.b, kv) if bi != 0.0)
        return x + dt * dx, y + dt * dy

    def step_1d(self, z, velocity: Callable, dt: float, t: float = 0.0):
        """One step of a 1D coordinate ``z`` through ``velocity(z, t) -> w``.

        Examples
        --------
        >>> float(get("integrator", "euler").step_1d(0.0, lambda z, t: 2.0, 0.5))
        1.0
        """
        k = []
        for i, (row, ci) in enumerate(zip(self.a, self.c)):
            pz = z
            for j in range(i):
                if row[j] != 0.0:
                    pz = pz + dt * row[j] * k[j]
            k.append(velocity(pz, t + ci * dt))
        return z + dt * sum(bi * ki for bi, ki in zip(self.b, k) if bi != 0.0)


EULER = register("integrator", "euler", ButcherTableau("euler", a=[[0.0]], b=[1.0], order=1),
                 description="forward Euler, one stage, first order")
RK2 = register("integrator", "rk2", ButcherTableau("rk2", a=[[0.0, 0.0], [0.5, 0.0]], b=[0.0, 1.0], order=2),
               description="explicit midpoint rule, two stages, second order")
RK4 = register("integrator", "rk4", ButcherTableau(
    "rk4", a=[[0.0, 0.0, 0.0, 0.0], [0.5, 0.0, 0.0, 0.0], [0.0, 0.5, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]],
    b=[1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0], order=4),
    description="classical Runge-Kutta, four stages, fourth order")


def integrator(name: str, parameter: str = "integrator") -> ButcherTableau:
    """The registered tableau ``name``; an unknown name raises naming ``parameter``."""
    from .registry import check_name

    return get("integrator", check_name("integrator", name, parameter))
