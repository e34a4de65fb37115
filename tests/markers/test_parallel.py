"""Serial and parallel marker kernels agree, sorted or not, and match a plain numpy reference."""

import numba
import numpy as np
import pytest

from litholab.grid import StaggeredGrid
from litholab.markers import (
    MarkerSwarm,
    advect_on_grid,
    cell_ids,
    grid_to_markers,
    locate,
    marker_velocity,
    markers_per_cell,
    markers_to_grid,
    nearest_marker,
)
from litholab.parallel import DEFAULT, ParallelPolicy

FAMILIES = ("basic", "pressure", "vx", "vy")


@pytest.fixture
def grid():
    return StaggeredGrid(9, 6, width=4.5, height=2.0, x0=-1.0, y0=3.0)


@pytest.fixture
def swarm(grid):
    s = MarkerSwarm.random(grid, 12, seed=4)
    # markers exactly on the domain edges and corners, where the centred families fold weights
    s.append([grid.x0, grid.x1, grid.x0, grid.x1, 0.3], [grid.y0, grid.y1, grid.y1, grid.y0, grid.y1], 0)
    return s


SERIAL = ParallelPolicy(min_markers=2**62)
PARALLEL = ParallelPolicy(min_markers=0)


def both(fn):
    """``fn(policy)`` on the serial path and on the parallel one (every loop size pays)."""
    return fn(SERIAL), fn(PARALLEL)


def reference_scatter(grid, family, x, y, v, local):
    """Gerya's (2019, ch. 8) averaging weights in numpy: interpolation cell clamped, local coordinates clipped."""
    fam = grid.family(family)
    nr, nc = fam.y.size, fam.x.size
    t = (x - fam.x[0]) / grid.dx
    s = (y - fam.y[0]) / grid.dy
    num = np.zeros((nr, nc))
    den = np.zeros((nr, nc))
    if local:
        j = np.clip(np.floor(t + 0.5), 0, nc - 1).astype(int)
        i = np.clip(np.floor(s + 0.5), 0, nr - 1).astype(int)
        w = np.maximum(0, 1 - np.abs(t - j)) * np.maximum(0, 1 - np.abs(s - i))
        np.add.at(num, (i, j), w * v)
        np.add.at(den, (i, j), w)
        return num, den
    j = np.clip(np.floor(t), 0, nc - 2).astype(int)
    i = np.clip(np.floor(s), 0, nr - 2).astype(int)
    fx = np.clip(t - j, 0, 1)
    fy = np.clip(s - i, 0, 1)
    for di, dj, w in ((0, 0, (1 - fx) * (1 - fy)), (0, 1, fx * (1 - fy)), (1, 0, (1 - fx) * fy), (1, 1, fx * fy)):
        np.add.at(num, (i + di, j + dj), w * v)
        np.add.at(den, (i + di, j + dj), w)
    return num, den


@pytest.mark.parametrize("family", FAMILIES)
@pytest.mark.parametrize("local", [False, True])
@pytest.mark.parametrize("order", ["sorted", "shuffled"])
def test_markers_to_grid_serial_parallel_and_reference(grid, swarm, family, local, order):
    x, y = swarm.x, swarm.y
    if order == "shuffled":  # the parallel path falls back from row bands to full-grid buffers
        perm = np.random.default_rng(5).permutation(x.size)
        x, y = x[perm], y[perm]
    v = 1.0 + np.sin(3 * x) * np.cos(y) ** 2
    num, den = reference_scatter(grid, family, x, y, v, local)
    expected_den = den
    expected = np.where(den > 0, num / np.where(den > 0, den, 1), -7.0)
    for f, w in both(lambda p: markers_to_grid(grid, family, x, y, v, local=local, fill=-7.0, parallel=p)):
        np.testing.assert_allclose(w, expected_den, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(f, expected, rtol=1e-12)
    # harmonic and geometric means, with per-marker weights, agree between the paths
    wts = 0.5 + np.cos(x) ** 2
    for mean in ("harmonic", "geometric"):
        (fs, ws), (fp, wp) = both(lambda p: markers_to_grid(grid, family, x, y, v, mean=mean, weights=wts,
                                                            local=local, fill=np.nan, parallel=p))
        np.testing.assert_allclose(fp, fs, rtol=1e-12)
        np.testing.assert_allclose(wp, ws, rtol=1e-12, atol=1e-13)


@pytest.mark.parametrize("family", FAMILIES)
def test_grid_to_markers_serial_equals_parallel(grid, swarm, family):
    X, Y = grid.family(family).meshgrid()
    f = np.sin(X) * np.exp(-Y)
    serial, parallel = both(lambda p: grid_to_markers(grid, family, f, swarm.x, swarm.y, parallel=p))
    np.testing.assert_array_equal(serial, parallel)


@pytest.mark.parametrize("scheme", ["euler", "rk2", "rk4"])
@pytest.mark.parametrize("velocity_scheme", ["bilinear", "conservative"])
def test_advection_and_velocity_serial_equal_parallel(grid, swarm, scheme, velocity_scheme):
    Xx, Yx = grid.family("vx").meshgrid()
    Xy, Yy = grid.family("vy").meshgrid()
    vx, vy = np.sin(Yx - 3.0), np.cos(Xx[:-1, :-1].mean() + Xy)
    inner = grid.contains(swarm.x, swarm.y)
    x, y = swarm.x[inner], swarm.y[inner]
    step = lambda p: advect_on_grid(grid, vx, vy, x, y, 0.01, scheme=scheme, velocity_scheme=velocity_scheme,
                                    parallel=p)
    (xs, ys), (xp, yp) = both(step)
    np.testing.assert_array_equal(xs, xp)
    np.testing.assert_array_equal(ys, yp)
    vel = lambda p: marker_velocity(grid, vx, vy, x, y, scheme=velocity_scheme, parallel=p)
    (us, ws), (up, wp) = both(vel)
    np.testing.assert_array_equal(us, up)
    np.testing.assert_array_equal(ws, wp)


def test_locate_serial_equals_parallel(grid, swarm):
    rng = np.random.default_rng(6)
    qx = grid.x0 + grid.width * rng.random(300)
    qy = grid.y0 + grid.height * rng.random(300)
    for fn in (lambda p: cell_ids(grid, swarm.x, swarm.y, parallel=p),
               lambda p: markers_per_cell(grid, swarm.x, swarm.y, parallel=p),
               lambda p: nearest_marker(grid, swarm.x, swarm.y, qx, qy, parallel=p),
               lambda p: locate.bincount(cell_ids(grid, swarm.x, swarm.y), grid.n_cells, parallel=p)):
        serial, parallel = both(fn)
        np.testing.assert_array_equal(serial, parallel)
    # nearest_marker against brute force
    brute = np.argmin((swarm.x[None, :] - qx[:, None]) ** 2 + (swarm.y[None, :] - qy[:, None]) ** 2, axis=1)
    np.testing.assert_array_equal(nearest_marker(grid, swarm.x, swarm.y, qx, qy), brute)


@pytest.mark.parametrize("path", ["serial", "parallel"])
def test_fused_position_checks_raise(grid, swarm, path):
    policy = PARALLEL if path == "parallel" else SERIAL
    assert locate.parallel_pays(10, policy) == (path == "parallel" and numba.get_num_threads() > 1)
    x = swarm.x.copy()
    x[len(x) // 2] = np.nan
    y = swarm.y.copy()
    y[3] = grid.y1 + 1e-9
    X, _ = grid.family("basic").meshgrid()
    with pytest.raises(ValueError, match=r"marker positions must be finite and inside the domain .* got 2 of"):
        grid_to_markers(grid, "basic", X, x, y, parallel=policy)
    with pytest.raises(ValueError, match=r"marker positions must be finite and inside the domain .* got 2 of"):
        markers_to_grid(grid, "pressure", x, y, np.ones(x.size), parallel=policy)
    with pytest.raises(ValueError, match=r"marker positions must be finite .* got 2 of"):
        advect_on_grid(grid, np.zeros(grid.shape("vx")), np.zeros(grid.shape("vy")), x, y, 0.1, parallel=policy)


def test_policy_threshold_follows_numba_threads_and_default():
    policy = ParallelPolicy(min_markers=100)
    assert not locate.parallel_pays(99, policy)
    assert locate.parallel_pays(100, policy) == (numba.get_num_threads() > 1)
    assert not locate.parallel_pays(10**6)  # the default threshold: 2 million markers
    assert locate.policy(None) is DEFAULT


def test_parallel_argument_is_checked(grid, swarm):
    with pytest.raises(ValueError, match="parallel must be a litholab.parallel.ParallelPolicy or None, got 0"):
        grid_to_markers(grid, "basic", np.zeros(grid.shape("basic")), swarm.x, swarm.y, parallel=0)
