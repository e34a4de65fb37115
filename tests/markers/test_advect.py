"""Integrators: orders in a time-varying flow, grid kernel, Courant limit, bad input."""

import numpy as np
import pytest

from litholab.grid import StaggeredGrid
from litholab.integrators import ButcherTableau
from litholab.markers import MarkerSwarm, advect, advect_on_grid, courant_dt
from litholab.registry import register, unregister
from litholab.verify.advection import rotation_field
from litholab.verify.report import observed_order

# explicit tableaux a user registers without editing litholab
USER_TABLEAUX = {
    "test-heun": ButcherTableau("test-heun", a=[[0, 0], [1, 0]], b=[0.5, 0.5], order=2),
    "test-ssprk3": ButcherTableau("test-ssprk3", a=[[0, 0, 0], [1, 0, 0], [0.25, 0.25, 0]],
                                  b=[1 / 6, 1 / 6, 2 / 3], order=3),
    # Kutta-Merson: five stages, more than the fused kernel takes (run stage by stage)
    "test-merson": ButcherTableau("test-merson", a=[[0, 0, 0, 0, 0], [1 / 3, 0, 0, 0, 0], [1 / 6, 1 / 6, 0, 0, 0],
                                                    [1 / 8, 0, 3 / 8, 0, 0], [1 / 2, 0, -3 / 2, 2, 0]],
                                  b=[1 / 6, 0, 0, 2 / 3, 1 / 6], order=4),
}


@pytest.fixture(scope="module")
def user_tableaux():
    for name, tableau in USER_TABLEAUX.items():
        register("integrator", name, tableau, description="a test member")
    yield USER_TABLEAUX
    for name in USER_TABLEAUX:
        unregister("integrator", name)


def omega(t):
    return 1.0 + 0.5 * np.sin(t)  # rad/s, time-varying rotation rate


def velocity(x, y, t):
    w = omega(t)
    return -w * y, w * x


def exact(x, y, t):
    angle = t + 0.5 * (1.0 - np.cos(t))  # integral of omega from 0 to t
    c, s = np.cos(angle), np.sin(angle)
    return c * x - s * y, s * x + c * y


@pytest.mark.parametrize("scheme,order", [("euler", 1), ("rk2", 2), ("rk4", 4), ("test-heun", 2),
                                          ("test-ssprk3", 3), ("test-merson", 4)])
def test_order_in_time_varying_rotation(scheme, order, user_tableaux):
    t_end = 2.0
    x0, y0 = np.array([1.0, 0.3]), np.array([0.0, -0.5])
    xe, ye = exact(x0, y0, t_end)
    errors, hs = [], []
    for n in (80, 160, 320):
        dt = t_end / n
        x, y = x0, y0
        for k in range(n):
            x, y = advect(x, y, velocity, dt, scheme=scheme, t=k * dt)
        errors.append(np.max(np.hypot(x - xe, y - ye)))
        hs.append(dt)
    for i in range(2):
        assert observed_order(errors[i], errors[i + 1], hs[i], hs[i + 1]) == pytest.approx(order, abs=0.15)


@pytest.mark.parametrize("scheme", ["euler", "rk2", "rk4"])
@pytest.mark.parametrize("velocity_scheme", ["bilinear", "conservative"])
def test_grid_kernel_matches_callable_for_linear_flow(scheme, velocity_scheme):
    g = StaggeredGrid(10, 10, width=2.0, height=2.0, x0=-1.0, y0=-1.0)
    Xx, Yx = g.family("vx").meshgrid()
    Xy, Yy = g.family("vy").meshgrid()
    vx, vy = -Yx, Xy
    s = MarkerSwarm.random(g, 5, seed=2)
    keep = np.hypot(s.x, s.y) < 0.9  # stay inside through the step
    x, y = s.x[keep], s.y[keep]
    dt = 0.5 * courant_dt(g, vx, vy)
    xg, yg = advect_on_grid(g, vx, vy, x, y, dt, scheme=scheme, velocity_scheme=velocity_scheme)
    xc, yc = advect(x, y, lambda x, y, t: (-y, x), dt, scheme=scheme)
    np.testing.assert_allclose(xg, xc, atol=1e-13)
    np.testing.assert_allclose(yg, yc, atol=1e-13)


def revolution_error(scheme, n, velocity_scheme="bilinear"):
    """Largest distance from the start after one revolution of rigid rotation sampled on a staggered grid.

    The rotation is linear in x and y, so every velocity interpolation is
    exact and the error is the integrator's alone.
    """
    g = StaggeredGrid(16, 16, width=1.0, height=1.0)
    vx, vy = rotation_field(g)  # 2 pi rad/s about the centre: one revolution in 1 s
    theta = np.linspace(0.0, 2 * np.pi, 24, endpoint=False)
    x0, y0 = 0.5 + 0.3 * np.cos(theta), 0.5 + 0.3 * np.sin(theta)
    x, y = x0, y0
    for _ in range(n):
        x, y = advect_on_grid(g, vx, vy, x, y, 1.0 / n, scheme=scheme, velocity_scheme=velocity_scheme)
    return float(np.max(np.hypot(x - x0, y - y0)))


@pytest.mark.parametrize("scheme,order", [("euler", 1), ("rk2", 2), ("rk4", 4), ("test-heun", 2),
                                          ("test-ssprk3", 3), ("test-merson", 4)])
def test_order_of_registered_tableaux_on_grid(scheme, order, user_tableaux):
    steps = (64, 128, 256)  # dt within the Courant limit of the 16 x 16 grid
    errors = [revolution_error(scheme, n) for n in steps]
    for i in range(2):
        assert observed_order(errors[i], errors[i + 1], 1.0 / steps[i], 1.0 / steps[i + 1]) == pytest.approx(
            order, abs=0.2)


def test_courant_limit():
    g = StaggeredGrid(10, 5, width=10.0, height=1.0)  # dx = 1, dy = 0.2
    vx = np.full(g.shape("vx"), 2.0)
    vy = np.full(g.shape("vy"), -0.5)
    assert courant_dt(g, vx, vy, courant=0.5) == pytest.approx(0.5 * min(1.0 / 2.0, 0.2 / 0.5))
    assert courant_dt(g, 0 * vx, 0 * vy) == np.inf
    with pytest.raises(ValueError, match=r"dt must be <= 0\.4 s"):
        advect_on_grid(g, vx, vy, [5.0], [0.5], 0.41)
    with pytest.raises(ValueError, match=r"courant must be in \(0, 1\]"):
        courant_dt(g, vx, vy, courant=1.5)


def test_bad_inputs():
    g = StaggeredGrid(4, 4, width=1.0, height=1.0)
    vx, vy = np.zeros(g.shape("vx")), np.zeros(g.shape("vy"))
    with pytest.raises(ValueError, match="scheme must be one of 'euler', 'rk2', 'rk4'(, '[a-z0-9-]+')*, got 'rk3'"):
        advect([0.0], [0.0], velocity, 0.1, scheme="rk3")
    with pytest.raises(ValueError, match="scheme must be one of 'euler', 'rk2', 'rk4'(, '[a-z0-9-]+')*, got 'rk3'"):
        advect_on_grid(g, vx, vy, [0.5], [0.5], 0.1, scheme="rk3")
    with pytest.raises(ValueError, match="velocity_scheme must be one of 'bilinear', 'conservative', got 'spline'"):
        advect_on_grid(g, vx, vy, [0.5], [0.5], 0.1, velocity_scheme="spline")
    with pytest.raises(ValueError, match="dt must be > 0 s"):
        advect([0.0], [0.0], velocity, -0.1)
    with pytest.raises(ValueError, match="x must be finite"):
        advect([np.nan, 0.0], [0.0, 0.0], velocity, 0.1)
    with pytest.raises(ValueError, match="velocity must be a callable"):
        advect([0.0], [0.0], np.zeros(2), 0.1)
    with pytest.raises(ValueError, match="outside or NaN"):
        advect_on_grid(g, vx, vy, [0.5, np.nan], [0.5, 0.5], 0.1)


@pytest.mark.parametrize("scheme", ["euler", "rk2", "rk4", "test-ssprk3", "test-merson"])
def test_grid_kernel_in_time_varying_field_matches_callable(scheme, user_tableaux):
    # omega(t) linear in time: the start/end blend reproduces the field at every stage
    g = StaggeredGrid(10, 10, width=2.0, height=2.0, x0=-1.0, y0=-1.0)
    _, Yx = g.family("vx").meshgrid()
    Xy, _ = g.family("vy").meshgrid()
    w = lambda t: 1.0 + 3.0 * t
    t0, dt = 0.2, 0.05
    s = MarkerSwarm.random(g, 5, seed=2)
    keep = np.hypot(s.x, s.y) < 0.8
    x, y = s.x[keep], s.y[keep]
    xg, yg = advect_on_grid(g, -w(t0) * Yx, w(t0) * Xy, x, y, dt, scheme=scheme,
                            vx_end=-w(t0 + dt) * Yx, vy_end=w(t0 + dt) * Xy)
    xc, yc = advect(x, y, lambda x, y, t: (-w(t) * y, w(t) * x), dt, scheme=scheme, t=t0)
    np.testing.assert_allclose(xg, xc, atol=1e-13)
    np.testing.assert_allclose(yg, yc, atol=1e-13)
    with pytest.raises(ValueError, match="vx_end and vy_end must be given together"):
        advect_on_grid(g, -w(t0) * Yx, w(t0) * Xy, x, y, dt, vx_end=-w(t0 + dt) * Yx)
