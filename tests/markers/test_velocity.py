"""Velocity at markers: exactness for linear flows, walls, divergence of the interpolant."""

import numpy as np
import pytest

from litholab.grid import StaggeredGrid
from litholab.markers import MarkerSwarm, marker_velocity
from litholab.markers.velocity import BLEND_WEIGHT, VelocityInterpolation
from litholab.registry import register, unregister
from litholab.verify.advection import cellular_flow


def sample(grid, u, v):
    Xx, Yx = grid.family("vx").meshgrid()
    Xy, Yy = grid.family("vy").meshgrid()
    return u(Xx, Yx), v(Xy, Yy)


@pytest.mark.parametrize("scheme", ["bilinear", "conservative"])
def test_exact_for_linear_flow(scheme):
    g = StaggeredGrid(8, 6, width=2.0, height=1.5)
    u = lambda x, y: 0.3 - 1.2 * y + 0.4 * x
    v = lambda x, y: 0.9 * x - 0.4 * y - 0.1
    vx, vy = sample(g, u, v)
    s = MarkerSwarm.random(g, 20, seed=4)
    um, vm = marker_velocity(g, vx, vy, s.x, s.y, scheme=scheme)
    # bilinear extrapolates to the walls exactly; the conservative ghosts use the wall faces
    np.testing.assert_allclose(um, u(s.x, s.y), atol=1e-12)
    np.testing.assert_allclose(vm, v(s.x, s.y), atol=1e-12)


@pytest.mark.parametrize("scheme", ["bilinear", "conservative"])
def test_walls_are_impermeable(scheme):
    g = StaggeredGrid(16, 16, width=1.0, height=1.0)
    vx, vy = cellular_flow(g)
    t = np.linspace(0.0, 1.0, 101)
    u, _ = marker_velocity(g, vx, vy, np.r_[np.zeros_like(t), np.ones_like(t)], np.r_[t, t], scheme=scheme)
    _, v = marker_velocity(g, vx, vy, np.r_[t, t], np.r_[np.zeros_like(t), np.ones_like(t)], scheme=scheme)
    assert np.max(np.abs(u)) < 1e-12 and np.max(np.abs(v)) < 1e-12


def divergence_rms(g, vx, vy, scheme, m=4):
    """RMS divergence of the interpolated field, by central differences on a fine lattice."""
    h = 1e-6
    s = (np.arange(g.nx * m) + 0.5) / (g.nx * m)
    X, Y = np.meshgrid(s, s)
    x, y = X.ravel(), Y.ravel()
    ux1, _ = marker_velocity(g, vx, vy, x + h, y, scheme=scheme)
    ux0, _ = marker_velocity(g, vx, vy, x - h, y, scheme=scheme)
    _, vy1 = marker_velocity(g, vx, vy, x, y + h, scheme=scheme)
    _, vy0 = marker_velocity(g, vx, vy, x, y - h, scheme=scheme)
    return np.sqrt(np.mean(((ux1 - ux0) + (vy1 - vy0)) ** 2)) / (2 * h)


def test_conservative_scheme_reduces_divergence_of_a_discrete_solenoidal_flow():
    g = StaggeredGrid(32, 32, width=1.0, height=1.0)
    vx, vy = cellular_flow(g)
    # the discrete field itself is divergence-free to round-off
    div = np.diff(vx, axis=1) / g.dx + np.diff(vy, axis=0) / g.dy
    assert np.max(np.abs(div)) < 1e-9 * np.max(np.abs(vx)) / g.dx
    d_bil = divergence_rms(g, vx, vy, "bilinear")
    d_con = divergence_rms(g, vx, vy, "conservative")
    assert d_con < 0.7 * d_bil  # observed ratio 0.57 on this field


def test_bad_inputs():
    g = StaggeredGrid(4, 4, width=1.0, height=1.0)
    vx, vy = np.zeros(g.shape("vx")), np.zeros(g.shape("vy"))
    with pytest.raises(ValueError, match="scheme must be one of 'bilinear', 'conservative', got 'spline'"):
        marker_velocity(g, vx, vy, [0.5], [0.5], scheme="spline")
    with pytest.raises(ValueError, match=r"staggered_weight must be a number in \[0, 1\], got 1.5"):
        VelocityInterpolation("too-much", 1.5)
    with pytest.raises(ValueError, match=r"vx on vx nodes must have shape \(4, 5\)"):
        marker_velocity(g, vy, vy, [0.5], [0.5])
    with pytest.raises(ValueError, match="vx must be finite"):
        marker_velocity(g, np.where(np.arange(20).reshape(4, 5) == 7, np.nan, 0.0), vy, [0.5], [0.5])
    with pytest.raises(ValueError, match="inside the domain"):
        marker_velocity(g, vx, vy, [1.5], [0.5])


def test_user_registered_blend_weight():
    # v = A v_staggered + (1 - A) v_centres: from the two built-ins, the centre interpolation is
    # (v_conservative - A_c v_bilinear) / (1 - A_c), and a user's A = 1/4 blends the two
    g = StaggeredGrid(12, 12, width=1.0, height=1.0)
    vx, vy = cellular_flow(g)
    s = MarkerSwarm.random(g, 6, seed=7)
    register("velocity_interpolation", "test-quarter", VelocityInterpolation("test-quarter", 0.25),
             description="a test member")
    try:
        uq, vq = marker_velocity(g, vx, vy, s.x, s.y, scheme="test-quarter")
    finally:
        unregister("velocity_interpolation", "test-quarter")
    ub, vb = marker_velocity(g, vx, vy, s.x, s.y, scheme="bilinear")
    uc, vc = marker_velocity(g, vx, vy, s.x, s.y, scheme="conservative")
    up, vp = (uc - BLEND_WEIGHT * ub) / (1 - BLEND_WEIGHT), (vc - BLEND_WEIGHT * vb) / (1 - BLEND_WEIGHT)
    np.testing.assert_allclose(uq, 0.25 * ub + 0.75 * up, atol=1e-12 * np.abs(ub).max())
    np.testing.assert_allclose(vq, 0.25 * vb + 0.75 * vp, atol=1e-12 * np.abs(vb).max())
    assert np.abs(uq - ub).max() > 1e-3 * np.abs(ub).max()  # the blend is not the bilinear field
