"""Marker <-> grid temperature transfers and sub-grid diffusion."""

import numpy as np
import pytest

from litholab.grid import StaggeredGrid
from litholab.markers import MarkerSwarm
from litholab.thermal.transfer import temperature_change_to_markers, temperature_to_grid

GRID = StaggeredGrid(8, 6, 8.0, 6.0)


def test_temperature_to_grid_is_exact_for_a_linear_field_on_regular_markers():
    s = MarkerSwarm.regular(GRID, 16, jitter=0.0)
    T = 300.0 + 5.0 * s.x - 2.0 * s.y
    Tn = temperature_to_grid(GRID, s.x, s.y, T, np.full(len(s), 3e6))
    X, Y = GRID.family("basic").meshgrid()
    np.testing.assert_allclose(Tn[1:-1, 1:-1], (300.0 + 5.0 * X - 2.0 * Y)[1:-1, 1:-1], rtol=1e-12)


def test_temperature_to_grid_weights_by_heat_content():
    s = MarkerSwarm.regular(GRID, 16, jitter=0.0)
    left = s.x < 4.0
    T = np.where(left, 100.0, 200.0)
    rho_c = np.where(left, 1e6, 3e6)
    Tn = temperature_to_grid(GRID, s.x, s.y, T, rho_c)
    # the node on the material boundary sees equal bilinear weight on both sides
    assert Tn[3, 4] == pytest.approx((1e6 * 100.0 + 3e6 * 200.0) / 4e6)


def test_linear_grid_change_reaches_markers_exactly_without_subgrid():
    rng = np.random.default_rng(0)
    s = MarkerSwarm.random(GRID, 10, seed=1)
    X, Y = GRID.family("basic").meshgrid()
    dT = 1.0 + 0.5 * X - 0.25 * Y
    out = temperature_change_to_markers(GRID, s.x, s.y, rng.uniform(300, 400, len(s)), np.ones(len(s)), 1.0,
                                        grid_before=np.full(X.shape, 350.0), grid_change=dT, dt=1.0, subgrid=0.0)
    np.testing.assert_allclose(out, 1.0 + 0.5 * s.x - 0.25 * s.y, rtol=1e-12)


def test_subgrid_diffusion_damps_subgrid_noise_and_keeps_the_mean():
    """Markers scattered about a uniform grid temperature relax towards it; nothing is created."""
    s = MarkerSwarm.regular(GRID, 36, jitter=0.5, seed=3)
    rng = np.random.default_rng(4)
    T = 1000.0 + rng.normal(0.0, 10.0, len(s))
    rho_c = np.full(len(s), 3e6)
    kappa = 1e-6
    T0 = temperature_to_grid(GRID, s.x, s.y, T, rho_c)
    dt = 0.5 / (kappa * (2 / GRID.dx**2 + 2 / GRID.dy**2))  # relax = 1 - exp(-0.5)
    out = temperature_change_to_markers(GRID, s.x, s.y, T, rho_c, kappa, grid_before=T0,
                                        grid_change=np.zeros_like(T0), dt=dt, subgrid=1.0)
    new = T + out
    assert np.std(new) < 0.7 * np.std(T)
    assert np.mean(new) == pytest.approx(np.mean(T), abs=0.05)
    # the nodal (heat-content weighted) temperature hardly moves: the grid change was zero
    T1 = temperature_to_grid(GRID, s.x, s.y, new, rho_c)
    assert np.abs(T1 - T0).max() < 0.1 * np.abs(T0 - 1000.0).max() + 0.5


@pytest.mark.parametrize("kwargs, match", [
    (dict(rho_c=-1.0), "rho_c must be > 0"),
    (dict(temperature=np.nan), "temperature must be finite"),
    (dict(subgrid=-0.5), "subgrid must be >= 0"),
    (dict(diffusivity=0.0), "diffusivity must be > 0"),
])
def test_transfer_bad_input(kwargs, match):
    s = MarkerSwarm.regular(GRID, 16)
    n = len(s)
    args = dict(temperature=np.full(n, 300.0), rho_c=np.full(n, 3e6), diffusivity=1e-6, subgrid=1.0)
    for k, v in kwargs.items():
        if k in ("temperature", "rho_c"):
            args[k] = args[k].copy()
            args[k][0] = v  # one bad marker is enough
        else:
            args[k] = v
    with pytest.raises(ValueError, match=match):
        if "rho_c" in kwargs:
            temperature_to_grid(GRID, s.x, s.y, args["temperature"], args["rho_c"])
        else:
            temperature_change_to_markers(GRID, s.x, s.y, args["temperature"], args["rho_c"], args["diffusivity"],
                                          grid_before=np.zeros(GRID.shape("basic")),
                                          grid_change=np.zeros(GRID.shape("basic")), dt=1.0,
                                          subgrid=args["subgrid"])
