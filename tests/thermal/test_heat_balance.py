"""Heat budget of markers in a box between fixed temperatures: in = stored + out, exchange counted."""

import numpy as np
import pytest

from litholab.grid import StaggeredGrid
from litholab.markers import MarkerSwarm
from litholab.materials import load_materials
from litholab.model import Model, Thermal
from litholab.thermal.conduction import control_volumes
from litholab.thermal.diagnostics import nusselt
from litholab.verify.convection import benchmark_bc


def noisy_box(n=8, seed=0):
    """Unit box, T = 1 bottom / 0 top, insulating sides; markers at rest, a conductive profile plus noise."""
    g = StaggeredGrid(n, n, 1.0, 1.0)
    s = MarkerSwarm.regular(g, 16, jitter=0.0)
    rng = np.random.default_rng(seed)
    s.add_property("temperature", np.clip(1.0 - s.y + rng.normal(0.0, 0.1, len(s)), 0.0, 1.0), units="1",
                   long_name="temperature")
    mats = load_materials(["fluid"], {"fluid": dict(density=1.0, thermal_conductivity=1.0, heat_capacity=1.0,
                                                    viscosity=1.0)})
    return g, s, Model(g, s, mats, thermal=Thermal(bc=benchmark_bc(), radiogenic=False))


def test_heat_in_equals_heat_stored_plus_heat_out_with_the_exchange_counted():
    g, s, model = noisy_box()
    wx, _ = control_volumes(g)
    area = g.width * g.height / len(s)  # regular markers: each stands for an equal area (rho c = 1)
    stored = heat_in = heat_out = exchange_total = 0.0
    dt = 2e-3
    for _ in range(10):
        before = float(np.sum(s["temperature"])) * area
        model.step(dt=dt)
        T, q = model.fields["temperature"], model.fields["boundary_heat_flow"]
        stored += float(np.sum(s["temperature"])) * area - before
        heat_in += dt * (float(np.sum(wx * (T[0] - T[1]) / g.dy)) + float(np.sum(q[0])))
        heat_out += dt * nusselt(g, T, boundary_heat_flow=q)  # unit box: Nu is the heat flow out of the top
        exchange_total += dt * float(np.abs(q).sum())
    assert exchange_total > 0.05 * abs(heat_in)  # the markers' direct exchange is a real part of the budget
    assert stored == pytest.approx(heat_in - heat_out, rel=1e-9, abs=1e-12)


def test_without_the_exchange_the_budget_does_not_close():
    g, s, model = noisy_box(seed=1)
    area = g.width * g.height / len(s)
    before = float(np.sum(s["temperature"])) * area
    dt = 2e-3
    model.step(dt=dt)
    T, q = model.fields["temperature"], model.fields["boundary_heat_flow"]
    stored = float(np.sum(s["temperature"])) * area - before
    wx, _ = control_volumes(g)
    grid_only = dt * (float(np.sum(wx * (T[0] - T[1]) / g.dy)) - nusselt(g, T))
    assert abs(stored - grid_only) > 0.01 * abs(stored) + 1e-6
    assert np.all(q[1:-1] == 0.0)  # the exchange lives on the fixed rows only


def test_steady_linear_profile_exchanges_nothing():
    """Markers on the exact conductive profile: no exchange, Nu = 1 at top and bottom."""
    g, s, model = noisy_box()
    s.properties["temperature"] = 1.0 - s.y
    model.step(dt=1e-3)
    T, q = model.fields["temperature"], model.fields["boundary_heat_flow"]
    np.testing.assert_allclose(q, 0.0, atol=1e-12)
    assert nusselt(g, T, boundary_heat_flow=q) == pytest.approx(1.0, rel=1e-10)


def test_nusselt_rejects_a_misshapen_exchange():
    g = StaggeredGrid(4, 4, 1.0, 1.0)
    _, Y = g.family("basic").meshgrid()
    with pytest.raises(ValueError, match="boundary_heat_flow"):
        nusselt(g, 1.0 - Y, boundary_heat_flow=np.zeros((3, 3)))
