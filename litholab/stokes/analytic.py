"""Reference solutions for Stokes verification: SolCx and SolKz.

Both are unit-square problems with free slip on every side, a density that is
a product of sines and cosines and a viscosity that varies in one direction
only, so that the flow separates into a Fourier mode times a function of one
coordinate (Zhong 1996; Duretz et al. 2011). That function solves a linear
ordinary differential system which is solved here to round-off (SolCx: exact
exponential propagators of the constant-viscosity slabs, matched at the
viscosity jump) or to ``1e-10`` (SolKz: collocation with
:func:`scipy.integrate.solve_bvp`), rather than transcribing Zhong's lengthy
closed forms.

Sign convention (pinned by ``tests/stokes/test_analytic.py``): y is upward,
gravity is ``(0, -g)`` with ``g = 1``, so the body force is ``f_y = -rho``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from scipy.integrate import solve_bvp
from scipy.linalg import expm, solve

from ..grid import StaggeredGrid
from ..validation import check_positive


class _OnStaggeredGrid:
    """Sampling of an analytic solution's ``evaluate(x, y) -> (vx, vy, p)`` on a grid."""

    def on_grid(self, grid: StaggeredGrid) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(vx, vy, pressure)`` on the staggered nodes of ``grid``."""
        vx = self.evaluate(*grid.family("vx").meshgrid())[0]
        vy = self.evaluate(*grid.family("vy").meshgrid())[1]
        p = self.evaluate(*grid.family("pressure").meshgrid())[2]
        return vx, vy, p


@dataclass(frozen=True)
class SolCx(_OnStaggeredGrid):
    """SolCx: viscosity jump at ``x = xc``, ``rho = -sin(pi y) cos(pi x)``.

    Parameters
    ----------
    eta_a : float
        Viscosity for ``x <= xc`` (Pa s, non-dimensional 1).
    eta_b : float
        Viscosity for ``x > xc``.
    xc : float
        Position of the jump, in (0, 1).

    Notes
    -----
    With ``vx = U(x) cos(pi y)``, ``vy = V(x) sin(pi y)``,
    ``P = eta Q(x) cos(pi y)`` the state ``s = (U, V, V', Q)`` obeys, in each
    slab of constant viscosity, ``s' = M s + g cos(pi x)`` with ``M``
    independent of the viscosity. Free slip gives ``U = V' = 0`` at ``x = 0, 1``;
    at ``xc`` the velocity and the tractions ``sigma_xx = eta (-Q - 2 pi V)``
    and ``sigma_xy = eta (V' - pi U)`` are continuous.

    Examples
    --------
    >>> s = SolCx(1.0, 1.0)
    >>> x = np.array([0.3]); y = np.array([0.2])
    >>> vx, vy, p = s.evaluate(x, y)
    >>> bool(np.isclose(vy[0], np.cos(np.pi * 0.3) * np.sin(np.pi * 0.2) / (4 * np.pi**2)))
    True
    """

    eta_a: float = 1.0
    eta_b: float = 1e6
    xc: float = 0.5

    def __post_init__(self):
        check_positive("eta_a", self.eta_a)
        check_positive("eta_b", self.eta_b)
        if not 0.0 < self.xc < 1.0:
            raise ValueError(f"xc must be in (0, 1), got {self.xc!r}")

    def density(self, x, y):
        """Density ``-sin(pi y) cos(pi x)`` (non-dimensional)."""
        return -np.sin(np.pi * np.asarray(y)) * np.cos(np.pi * np.asarray(x))

    def viscosity(self, x):
        """Viscosity at ``x``: ``eta_a`` for ``x <= xc``, else ``eta_b``."""
        return np.where(np.asarray(x) <= self.xc, self.eta_a, self.eta_b)

    @cached_property
    def _system(self):
        pi = np.pi
        M = np.array([[0.0, -pi, 0.0, 0.0],
                      [0.0, 0.0, 1.0, 0.0],
                      [0.0, pi**2, 0.0, -pi],
                      [-pi**2, 0.0, -pi, 0.0]])
        # body force f_y = -rho = sin(pi y) cos(pi x): V'' = pi^2 V - pi Q - f/eta
        parts = []
        for eta in (self.eta_a, self.eta_b):
            g = np.array([0.0, 0.0, -1.0 / eta, 0.0])
            B = solve(pi**2 * np.eye(4) + M @ M, pi * g)  # s_p = A cos + B sin
            A = -M @ B / pi
            parts.append((A, B))
        starts = (0.0, self.xc)

        def homogeneous(k, x):
            return expm(M * (x - starts[k]))

        def particular(k, x):
            A, B = parts[k]
            return A * np.cos(pi * x) + B * np.sin(pi * x)

        # unknowns c = (c_a, c_b): s_k(x) = E_k(x) c_k + s_p,k(x)
        rows, rhs = [], []
        for k, x in ((0, 0.0), (1, 1.0)):
            E, sp_ = homogeneous(k, x), particular(k, x)
            for comp in (0, 2):  # U = 0, V' = 0
                row = np.zeros(8)
                row[4 * k:4 * k + 4] = E[comp]
                rows.append(row)
                rhs.append(-sp_[comp])
        Ea, Eb = homogeneous(0, self.xc), homogeneous(1, self.xc)
        pa, pb = particular(0, self.xc), particular(1, self.xc)
        ea, eb = self.eta_a, self.eta_b
        scale = max(ea, eb)
        for wa, wb in ((np.array([1, 0, 0, 0.0]),) * 2, (np.array([0, 1, 0, 0.0]),) * 2,
                       (ea / scale * np.array([0, -2 * pi, 0, -1.0]), eb / scale * np.array([0, -2 * pi, 0, -1.0])),
                       (ea / scale * np.array([-pi, 0, 1, 0.0]), eb / scale * np.array([-pi, 0, 1, 0.0]))):
            row = np.concatenate([wa @ Ea, -(wb @ Eb)])
            rows.append(row)
            rhs.append(wb @ pb - wa @ pa)
        c = solve(np.array(rows), np.array(rhs))
        return homogeneous, particular, (c[:4], c[4:])

    def state(self, x) -> np.ndarray:
        """``(U, V, V', Q)`` at the points ``x``, shape ``(4, n)``."""
        homogeneous, particular, coefs = self._system
        x = np.atleast_1d(np.asarray(x, dtype=float))
        out = np.empty((4, x.size))
        for i, xi in enumerate(x):  # one 4x4 matrix exponential per distinct column coordinate
            k = 0 if xi <= self.xc else 1
            out[:, i] = homogeneous(k, xi) @ coefs[k] + particular(k, xi)
        return out

    def evaluate(self, x, y):
        """Velocity and pressure at points ``(x, y)`` (broadcast arrays)."""
        x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        ux, inv = np.unique(x, return_inverse=True)
        U, V, _, Q = self.state(ux)[:, inv.ravel()].reshape(4, *x.shape)
        vx = U * np.cos(np.pi * y)
        vy = V * np.sin(np.pi * y)
        p = self.viscosity(x) * Q * np.cos(np.pi * y)
        return vx, vy, p


@dataclass(frozen=True)
class SolKz(_OnStaggeredGrid):
    """SolKz: ``eta = exp(2 B y)``, ``rho = -sin(km y) cos(kn x)``, free slip.

    Defaults are the usual ones: ``B = ln(1e6) / 2`` (a 1e6 contrast from
    bottom to top), ``km = 2``, ``kn = 3 pi``.

    Notes
    -----
    With ``vx = U(y) sin(kn x)``, ``vy = V(y) cos(kn x)``,
    ``sigma_xy = S(y) sin(kn x)``, ``sigma_yy = T(y) cos(kn x)`` and
    ``P = (2 eta V' - T) cos(kn x)`` the state obeys
    ``U' = S/eta + kn V``, ``V' = -kn U``, ``S' = 4 eta kn^2 U + kn T``,
    ``T' = -kn S - sin(km y)``, with ``V = S = 0`` at ``y = 0, 1``.

    Examples
    --------
    >>> vx, vy, p = SolKz().evaluate(np.array([0.25]), np.array([0.5]))
    >>> bool(abs(vx[0]) > 0)
    True
    """

    B: float = 0.5 * np.log(1e6)
    km: float = 2.0
    kn: float = 3.0 * np.pi
    tol: float = field(default=1e-10)

    def density(self, x, y):
        """Density ``-sin(km y) cos(kn x)`` (non-dimensional)."""
        return -np.sin(self.km * np.asarray(y)) * np.cos(self.kn * np.asarray(x))

    def viscosity(self, y):
        """Viscosity ``exp(2 B y)``."""
        return np.exp(2.0 * self.B * np.asarray(y))

    @cached_property
    def _solution(self):
        k, km = self.kn, self.km

        def rhs(y, s):
            U, V, S, T = s
            eta = self.viscosity(y)
            return np.vstack([S / eta + k * V, -k * U, 4 * eta * k**2 * U + k * T, -k * S - np.sin(km * y)])

        def bc(sa, sb):
            return np.array([sa[1], sa[2], sb[1], sb[2]])

        y = np.linspace(0.0, 1.0, 401)
        sol = solve_bvp(rhs, bc, y, np.zeros((4, y.size)), tol=self.tol, max_nodes=200000)
        if not sol.success:
            raise RuntimeError(f"SolKz reference did not converge: {sol.message}")
        return sol

    def evaluate(self, x, y):
        """Velocity and pressure at points ``(x, y)`` (broadcast arrays)."""
        x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        uy, inv = np.unique(y, return_inverse=True)
        U, V, S, T = self._solution.sol(uy)[:, inv.ravel()].reshape(4, *y.shape)
        k = self.kn
        vx = U * np.sin(k * x)
        vy = V * np.cos(k * x)
        p = (2 * self.viscosity(y) * (-k * U) - T) * np.cos(k * x)
        return vx, vy, p

