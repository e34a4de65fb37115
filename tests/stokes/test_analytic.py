"""SolCx / SolKz references and the observed convergence of the staggered solver against them."""

import numpy as np
import pytest

from litholab.grid import StaggeredGrid
from litholab.stokes import solve_stokes
from litholab.stokes.analytic import SolCx, SolKz


def test_solcx_isoviscous_is_the_cellular_mode():
    """eta_a = eta_b: vx = -sin(pi x) cos(pi y)/(4 pi^2)... with f_y = -rho = sin(pi y) cos(pi x)."""
    X, Y = np.meshgrid(np.linspace(0, 1, 7), np.linspace(0, 1, 5))
    vx, vy, p = SolCx(3.0, 3.0).evaluate(X, Y)
    a = 1.0 / (4 * np.pi**2 * 3.0)
    np.testing.assert_allclose(vx, -a * np.sin(np.pi * X) * np.cos(np.pi * Y), atol=1e-14)
    np.testing.assert_allclose(vy, a * np.cos(np.pi * X) * np.sin(np.pi * Y), atol=1e-14)
    np.testing.assert_allclose(p, -np.cos(np.pi * X) * np.cos(np.pi * Y) / (2 * np.pi), atol=1e-13)


def test_solcx_interface_conditions():
    """Velocity and tractions are continuous across the jump; free slip at x = 0, 1."""
    s = SolCx(1.0, 1e6)
    eps = 1e-12
    (Ua, Va, dVa, Qa), (Ub, Vb, dVb, Qb) = s.state([0.5 - eps, 0.5 + eps]).T
    assert Ua == pytest.approx(Ub, abs=1e-8 * abs(Ua) + 1e-15)
    assert Va == pytest.approx(Vb, rel=1e-7)
    sxx_a, sxx_b = 1.0 * (-Qa - 2 * np.pi * Va), 1e6 * (-Qb - 2 * np.pi * Vb)
    sxy_a, sxy_b = 1.0 * (dVa - np.pi * Ua), 1e6 * (dVb - np.pi * Ub)
    assert sxx_a == pytest.approx(sxx_b, rel=1e-6)
    assert sxy_a == pytest.approx(sxy_b, rel=1e-6, abs=1e-12)
    U0, _, dV0, _ = s.state([0.0])[:, 0]
    U1, _, dV1, _ = s.state([1.0])[:, 0]
    assert max(abs(U0), abs(dV0), abs(U1), abs(dV1)) < 1e-12


def _l1_velocity(ref, n, viscosity):
    g = StaggeredGrid(n, n, width=1.0, height=1.0)
    eb = viscosity(*g.family("basic").meshgrid())
    ep = viscosity(*g.family("pressure").meshgrid())
    s = solve_stokes(g, eb, ep, density_vy=ref.density(*g.family("vy").meshgrid()), gravity=1.0)
    vx, vy, _ = ref.on_grid(g)
    return (np.abs(s.vx - vx).sum() + np.abs(s.vy - vy).sum()) / (vx.size + vy.size)


def test_solcx_first_order_with_nodal_viscosity():
    ref = SolCx(1.0, 1e6)
    e = [_l1_velocity(ref, n, lambda x, y: ref.viscosity(x)) for n in (16, 32, 64)]
    orders = np.log2(np.array(e[:-1]) / np.array(e[1:]))
    assert np.all((orders > 0.85) & (orders < 1.2)), orders  # observed 0.93, 0.97


def test_solkz_second_order():
    ref = SolKz()
    e = [_l1_velocity(ref, n, lambda x, y: ref.viscosity(y)) for n in (16, 32, 64)]
    orders = np.log2(np.array(e[:-1]) / np.array(e[1:]))
    assert np.all((orders > 1.7) & (orders < 2.2)), orders  # observed 1.82, 1.94
