"""Grid <-> marker transfers: exactness, weight conservation, means, bad input."""

import numpy as np
import pytest

from litholab.grid import StaggeredGrid
from litholab.markers import MarkerSwarm, grid_to_markers, markers_to_grid
from litholab.markers.interpolate import MarkerMean
from litholab.registry import register, unregister

FAMILIES = ("basic", "pressure", "vx", "vy")


@pytest.fixture
def grid():
    return StaggeredGrid(7, 5, width=3.5, height=2.0, x0=-1.0, y0=10.0)


def linear(x, y):
    return 3.0 * x - 2.0 * y + 7.0


@pytest.mark.parametrize("family", FAMILIES)
def test_grid_to_markers_exact_for_bilinear_fields(grid, family):
    rng = np.random.default_rng(0)
    x = grid.x0 + grid.width * rng.random(5000)
    y = grid.y0 + grid.height * rng.random(5000)
    # include the domain corners and edges, where some families extrapolate
    x = np.r_[x, grid.x0, grid.x1, grid.x0, grid.x1]
    y = np.r_[y, grid.y0, grid.y0, grid.y1, grid.y1]
    X, Y = grid.family(family).meshgrid()
    f = lambda x, y: 3.0 * x - 2.0 * y + 0.25 * x * y + 7.0  # bilinear: reproduced exactly
    np.testing.assert_allclose(grid_to_markers(grid, family, f(X, Y), x, y), f(x, y), rtol=0, atol=1e-11)


@pytest.mark.parametrize("family", FAMILIES)
@pytest.mark.parametrize("local", [False, True])
def test_sum_of_weights_is_number_of_markers(grid, family, local):
    s = MarkerSwarm.random(grid, 9, seed=1)
    w = np.random.default_rng(2).random(len(s))
    _, den = markers_to_grid(grid, family, s.x, s.y, np.ones(len(s)), local=local, fill=0.0)
    if local:
        # one-cell weights: each marker gives (1 - |t - j|)(1 - |s - i|) to its nearest node only
        fam = grid.family(family)
        t = (s.x - fam.x[0]) / grid.dx
        r = (s.y - fam.y[0]) / grid.dy
        j = np.clip(np.floor(t + 0.5), 0, fam.x.size - 1)
        i = np.clip(np.floor(r + 0.5), 0, fam.y.size - 1)
        expected = np.sum((1 - np.abs(t - j)) * (1 - np.abs(r - i)))
        assert den.sum() == pytest.approx(expected, rel=1e-12)
    else:
        assert den.sum() == pytest.approx(len(s), rel=1e-12)
        _, den_w = markers_to_grid(grid, family, s.x, s.y, np.ones(len(s)), weights=w, fill=0.0)
        assert den_w.sum() == pytest.approx(w.sum(), rel=1e-12)


@pytest.mark.parametrize("mean", ["arithmetic", "geometric", "harmonic"])
@pytest.mark.parametrize("local", [False, True])
def test_constant_is_reproduced(grid, mean, local):
    s = MarkerSwarm.regular(grid, 16, seed=3)
    f, _ = markers_to_grid(grid, "basic", s.x, s.y, np.full(len(s), 2.5e21), mean=mean, local=local)
    np.testing.assert_allclose(f, 2.5e21, rtol=1e-12)


@pytest.mark.parametrize("family", ["basic", "pressure"])
def test_linear_field_exact_at_interior_nodes_for_symmetric_markers(grid, family):
    s = MarkerSwarm.regular(grid, 16, jitter=0.0)
    f, _ = markers_to_grid(grid, family, s.x, s.y, linear(s.x, s.y))
    X, Y = grid.family(family).meshgrid()
    inner = (slice(1, -1), slice(1, -1))
    np.testing.assert_allclose(f[inner], linear(X, Y)[inner], rtol=1e-12)


def test_checkerboard_means_at_basic_nodes():
    g = StaggeredGrid(6, 6, width=6.0, height=6.0)
    s = MarkerSwarm.regular(g, 16, jitter=0.0)
    ix = np.floor(s.x).astype(int)
    iy = np.floor(s.y).astype(int)
    eta = np.where((ix + iy) % 2 == 0, 1.0, 1e3)
    inner = (slice(1, -1), slice(1, -1))
    f, _ = markers_to_grid(g, "basic", s.x, s.y, eta, mean="harmonic")
    np.testing.assert_allclose(f[inner], 2.0 / (1.0 + 1e-3), rtol=1e-12)
    f, _ = markers_to_grid(g, "basic", s.x, s.y, eta, mean="geometric")
    np.testing.assert_allclose(f[inner], np.sqrt(1e3), rtol=1e-12)
    f, _ = markers_to_grid(g, "basic", s.x, s.y, eta, mean="arithmetic")
    np.testing.assert_allclose(f[inner], 500.5, rtol=1e-12)
    # pressure nodes sit inside one cell: each gets its own material exactly
    f, _ = markers_to_grid(g, "pressure", s.x, s.y, eta, mean="harmonic", local=True)
    Xc, Yc = g.family("pressure").meshgrid()
    np.testing.assert_allclose(f, np.where((np.floor(Xc) + np.floor(Yc)) % 2 == 0, 1.0, 1e3), rtol=1e-12)


def test_weighted_average_by_heat_content():
    g = StaggeredGrid(2, 2, width=1.0, height=1.0)
    x = np.array([0.5, 0.5])
    y = np.array([0.5, 0.5])
    temperature = np.array([300.0, 600.0])
    rho_c = np.array([1.0e6, 3.0e6])  # J/(m^3 K)
    f, den = markers_to_grid(g, "basic", x, y, temperature, weights=rho_c, fill=np.nan)
    assert f[1, 1] == pytest.approx((300 * 1 + 600 * 3) / 4)
    assert den[1, 1] == pytest.approx(4.0e6)
    assert np.isnan(f[0, 0])  # the markers sit on node [1, 1]: no other node is reached


def test_local_variant_reaches_only_nearest_node():
    g = StaggeredGrid(4, 4, width=4.0, height=4.0)
    f, den = markers_to_grid(g, "basic", [1.3], [2.2], [5.0], local=True, fill=-1.0)
    assert den[2, 1] == pytest.approx(0.7 * 0.8)
    assert np.count_nonzero(den) == 1
    assert f[2, 1] == 5.0 and np.all(f[den == 0] == -1.0)


def test_unreached_nodes_raise_or_fill():
    g = StaggeredGrid(4, 4, width=4.0, height=4.0)
    with pytest.raises(ValueError, match="no marker within reach"):
        markers_to_grid(g, "basic", [0.5], [0.5], [1.0])
    f, den = markers_to_grid(g, "basic", [0.5], [0.5], [1.0], fill=np.nan)
    assert np.isnan(f[3, 3]) and f[0, 0] == 1.0


def test_bad_inputs(grid):
    X, _ = grid.family("vx").meshgrid()
    with pytest.raises(ValueError, match=r"field on vx nodes must have shape \(5, 8\)"):
        grid_to_markers(grid, "vx", X.T, [0.0], [11.0])
    with pytest.raises(ValueError, match="inside the domain"):
        grid_to_markers(grid, "vx", X, [5.0], [11.0])
    with pytest.raises(ValueError, match="outside or NaN"):
        grid_to_markers(grid, "vx", X, [np.nan], [11.0])
    with pytest.raises(ValueError, match="node family"):
        grid_to_markers(grid, "corner", X, [0.0], [11.0])
    s = MarkerSwarm.regular(grid, 4)
    with pytest.raises(ValueError, match="values must be > 0"):
        markers_to_grid(grid, "basic", s.x, s.y, -np.ones(len(s)), mean="harmonic")
    with pytest.raises(ValueError, match="mean must be one of 'arithmetic', 'geometric', 'harmonic', got 'median'"):
        markers_to_grid(grid, "basic", s.x, s.y, np.ones(len(s)), mean="median")
    with pytest.raises(ValueError, match="forward and inverse must be given together"):
        MarkerMean("half", forward=np.log)
    with pytest.raises(ValueError, match="inverse must be a callable"):
        MarkerMean("bad", forward=np.log, inverse=2.0)
    with pytest.raises(ValueError, match="weights must be >= 0"):
        markers_to_grid(grid, "basic", s.x, s.y, np.ones(len(s)), weights=-np.ones(len(s)))
    with pytest.raises(ValueError, match="one entry per marker"):
        markers_to_grid(grid, "basic", s.x, s.y, np.ones(3))


def test_user_registered_power_mean():
    # a quasi-arithmetic mean registered by the user: the cube-root (p = 1/3) power mean
    g = StaggeredGrid(6, 6, width=6.0, height=6.0)
    s = MarkerSwarm.regular(g, 16, jitter=0.0)
    eta = np.where((np.floor(s.x).astype(int) + np.floor(s.y).astype(int)) % 2 == 0, 1.0, 1e3)
    register("marker_mean", "test-cube-root", MarkerMean("test-cube-root", np.cbrt, lambda m: m ** 3, positive=True),
             description="a test member")
    try:
        f, den = markers_to_grid(g, "basic", s.x, s.y, eta, mean="test-cube-root", fill=np.nan)
        with pytest.raises(ValueError, match=r"values must be > 0 \(for the test-cube-root mean\)"):
            markers_to_grid(g, "basic", s.x, s.y, -eta, mean="test-cube-root")
        # an unreached node keeps the fill value, the reached ones the mean
        fl, _ = markers_to_grid(g, "basic", [0.5], [0.5], [8.0], mean="test-cube-root", fill=-1.0)
    finally:
        unregister("marker_mean", "test-cube-root")
    inner = (slice(1, -1), slice(1, -1))
    # interior basic nodes see the two materials with equal weight: ((1 + 10) / 2)^3
    np.testing.assert_allclose(f[inner], ((1.0 + 10.0) / 2.0) ** 3, rtol=1e-12)
    assert fl[0, 0] == pytest.approx(8.0, rel=1e-12) and fl[3, 3] == -1.0
