"""Rock-type transport: interface sharpness, marker population, deposition, integrators, batches."""

import numpy as np
import pytest

from litholab import ZERO_CELSIUS
from litholab.column import MM_PER_YR, Column, ExhumationRate, stage_velocity
from litholab.column.analytic import upwind_interface_width
from litholab.materials import load_materials
from litholab.verify.column import MYR, interface_run

MATS = load_materials(["weak_cover", "basement", "sediment"])
COVER, BASEMENT, SEDIMENT = 0, 1, 2


def two_layer(transport, **kw):
    args = dict(thickness=60e3, nodes=61, layers=["weak_cover", "basement"], interfaces=[10e3],
                exhumation_rate=MM_PER_YR, transport=transport, sediment="sediment")
    args.update(kw)
    return Column(MATS, **args)


@pytest.mark.parametrize("courant", [0.1, 0.5, 0.9])
def test_interface_width_markers_sharp_upwind_smeared(courant):
    # acceptance: 20 km of travel on a 1 km grid
    col, width, _ = interface_run("markers", 101, courant)
    assert width / col.dz <= 1.0
    col, width, node_width = interface_run("upwind", 101, courant)
    cells = width / col.dz
    assert cells >= 3.0
    # numerical diffusivity |u| dz / 2 (1 - C): observed within 8 % of the erf width
    assert cells == pytest.approx(upwind_interface_width(col.dz, 20e3, courant) / col.dz, rel=0.1)


def test_interface_tracking_node_field_within_one_control_volume():
    col, width, node_width = interface_run("interface", 101, 0.5)
    assert width == 0.0
    f = col.fractions[0, 1]
    mixed = np.count_nonzero((f > 1e-12) & (f < 1 - 1e-12))
    assert mixed <= 1  # the interface shares at most one control volume


def test_marker_counts_never_below_minimum_with_varying_rate():
    # rate changes sign: exhumation, burial, exhumation (sin of period 2 Myr, amplitude 5 mm/yr)
    rate = ExhumationRate(lambda t: np.array([5.0 * MM_PER_YR * np.sin(2 * np.pi * t / (2 * MYR))]))
    col = two_layer("markers", exhumation_rate=rate, markers_per_cell=40, min_markers_per_cell=5)
    for _ in range(100):
        col.step(0.05 * MYR)  # 0.25 km/step at most: under a cell
        counts = col.markers.counts_per_cell()
        assert counts.min() >= 5
        assert counts.max() <= 41
    assert np.all(np.isfinite(col.temperature))


def test_marker_refill_guard_after_a_step_longer_than_a_cell():
    col = two_layer("markers", min_markers_per_cell=5)
    col.step(3.5e3 / MM_PER_YR)  # 3.5 km in one step, 3.5 cells
    assert col.markers.counts_per_cell().min() >= 5
    assert col.material[0, -1] == BASEMENT


def test_marker_refill_guard_fills_an_emptied_cell():
    col = two_layer("markers", min_markers_per_cell=5)
    m = col.markers
    cell = 20  # basement cell between 20 and 21 km
    inside = (m.depth >= 20e3) & (m.depth < 21e3)
    m.depth[inside] += 1e3  # push its markers into the next cell
    f = m.fractions()
    counts = m.counts_per_cell()
    assert counts[0, cell] == 40 and counts.min() >= 5
    np.testing.assert_allclose(f[0, BASEMENT, 18:24], 1.0)


@pytest.mark.parametrize("transport", ["markers", "upwind", "interface"])
def test_deposition_brings_top_material_in(transport):
    col = two_layer(transport, exhumation_rate=-1.0 * MM_PER_YR)
    col.run(0.1 * MYR, 50)  # 5 km of burial
    mat = col.material[0]
    assert np.all(mat[:4] == SEDIMENT)          # nodes at 0..3 km
    assert mat[8] == COVER and mat[20] == BASEMENT  # cover pushed down to 5..15 km
    assert col.temperature[0, 0] == ZERO_CELSIUS
    if transport == "markers":
        shallow = col.markers.depth < 4.5e3
        assert np.all(col.markers.material[shallow] == SEDIMENT)
    if transport == "interface":
        np.testing.assert_allclose(col.interfaces.depths()[0], [5e3, 15e3], rtol=1e-9)


def test_deposition_then_erosion_removes_sediment_interface_tracking():
    col = two_layer("interface", exhumation_rate=-1.0 * MM_PER_YR)
    col.run(0.1 * MYR, 20)  # 2 km of sediment
    assert col.interfaces.count[0] == 2
    col.step(3 * MYR, exhumation_rate=1.0 * MM_PER_YR)  # 3 km of erosion: sediment gone, 1 km of cover gone
    np.testing.assert_allclose(col.interfaces.depths()[0], [9e3], rtol=1e-9)
    assert col.material[0, 0] == COVER


def test_deposition_without_sediment_is_refused():
    col = Column(MATS, thickness=60e3, nodes=61, layers=["weak_cover", "basement"], interfaces=[10e3],
                 exhumation_rate=-MM_PER_YR, transport="markers")
    with pytest.raises(ValueError, match="deposition.*no sediment material"):
        col.step(0.1 * MYR)


def test_integrators_in_time_varying_rate():
    a = 1e-30  # v = a t^3 (m/s): rk4 is exact for cubics, rk2 for linears
    cubic = ExhumationRate(lambda t: np.array([a * t**3]))
    t, dt = 2e13, 1e13
    exact = a * ((t + dt) ** 4 - t**4) / 4 / dt
    assert stage_velocity(cubic, t, dt, "rk4")[0] == pytest.approx(exact, rel=1e-12)
    linear = ExhumationRate(lambda t: np.array([1e-24 * t]))
    assert stage_velocity(linear, t, dt, "rk2")[0] == pytest.approx(1e-24 * (t + dt / 2), rel=1e-12)
    assert stage_velocity(linear, t, dt, "euler")[0] == pytest.approx(1e-24 * t, rel=1e-12)


@pytest.mark.parametrize("integrator,lag", [("euler", 1.0 / 20), ("rk2", 0.0), ("rk4", 0.0)])
def test_interface_follows_integrated_displacement(integrator, lag):
    # v(t) = v0 t / T: after T the rock moved v0 T / 2 = 5 km; forward Euler in 20 steps lags by 1/20
    v0, T = 10 * MM_PER_YR, 1 * MYR
    rate = ExhumationRate(lambda t: np.array([v0 * t / T]))
    col = two_layer("interface", exhumation_rate=rate, integrator=integrator)
    col.run(T / 20, 20)
    moved = 10e3 - col.interfaces.depths()[0][0]
    assert moved == pytest.approx(v0 * T / 2 * (1.0 - lag), rel=1e-9)


def test_unknown_integrator_refused():
    with pytest.raises(ValueError, match="integrator must be one of 'euler', 'rk2', 'rk4', got 'rk3'"):
        two_layer("markers", integrator="rk3")


@pytest.mark.parametrize("transport", ["markers", "upwind", "interface"])
def test_batch_equals_independent_columns(transport):
    rates = np.array([2.0, -1.0, 0.5]) * MM_PER_YR
    interfaces = np.array([[10e3], [20e3], [5e3]])
    batch = two_layer(transport, ncol=3, exhumation_rate=rates, interfaces=interfaces,
                      thermal="crank-nicolson", heat_production=True)
    batch.run(0.1 * MYR, 30)
    for j in range(3):
        single = two_layer(transport, exhumation_rate=rates[j], interfaces=interfaces[j],
                           thermal="crank-nicolson", heat_production=True)
        single.run(0.1 * MYR, 30)
        np.testing.assert_allclose(batch.temperature[j], single.temperature[0], rtol=0, atol=1e-10)
        np.testing.assert_allclose(batch.fractions[j], single.fractions[0], rtol=0, atol=1e-12)
        np.testing.assert_array_equal(batch.material[j], single.material[0])


def test_fractions_partition_unity_and_properties_mix():
    for transport in ("markers", "upwind", "interface"):
        col = two_layer(transport)
        col.run(0.2 * MYR, 20)
        np.testing.assert_allclose(col.fractions.sum(axis=1), 1.0, atol=1e-12)
        rho = col.properties["density"]
        assert rho.min() >= 2400.0 - 1e-9 and rho.max() <= 2700.0 + 1e-9


# -- the registry families: user-registered members work in the column, unknown names list the registered ones --

def test_user_registered_heun_integrator_is_second_order_in_the_column():
    from litholab.integrators import ButcherTableau
    from litholab.registry import register, unregister

    register("integrator", "test-heun", ButcherTableau("test-heun", a=[[0.0, 0.0], [1.0, 0.0]], b=[0.5, 0.5],
                                                       order=2), description="a test member")
    try:
        # linear rate v0 t / T: Heun (trapezoid in time) is exact, like rk2
        v0, T = 10 * MM_PER_YR, 1 * MYR
        moved = {}
        for name in ("test-heun", "rk2"):
            col = two_layer("interface", exhumation_rate=ExhumationRate(lambda t: np.array([v0 * t / T])),
                            integrator=name)
            col.run(T / 20, 20)
            moved[name] = 10e3 - col.interfaces.depths()[0][0]
        assert moved["test-heun"] == pytest.approx(v0 * T / 2, rel=1e-9)
        assert moved["test-heun"] == pytest.approx(moved["rk2"], rel=1e-12)
        # quadratic rate a t^2 (5 km in all): the trapezoid's error a T^3 / (6 N^2) falls by 4 when the steps double
        a = 1.5 * v0 / T**2
        errors = []
        for n in (10, 20):
            col = two_layer("interface", exhumation_rate=ExhumationRate(lambda t: np.array([a * t * t])),
                            integrator="test-heun")
            col.run(T / n, n)
            errors.append(abs(10e3 - col.interfaces.depths()[0][0] - a * T**3 / 3))
            assert errors[-1] == pytest.approx(a * T**3 / (6 * n * n), rel=1e-6)
        assert errors[0] / errors[1] == pytest.approx(4.0, rel=1e-6)
    finally:
        unregister("integrator", "test-heun")


def test_user_registered_transport_is_built_stepped_and_limited_by_its_courant_number():
    from litholab.column.transport import Transport, UpwindTransport
    from litholab.registry import register, unregister

    class CautiousUpwind(UpwindTransport):
        courant_limit = 0.5

    register("transport", "test-cautious", CautiousUpwind, description="a test member")
    try:
        col = two_layer("test-cautious")
        assert isinstance(col.rock_transport, CautiousUpwind) and isinstance(col.rock_transport, Transport)
        assert col.markers is None and col.interfaces is None
        with pytest.raises(ValueError, match=r"test-cautious transport: .* exceeds its Courant limit .*<= 0.5"):
            col.step(0.6 * col.dz / MM_PER_YR)
        col.step(0.49 * col.dz / MM_PER_YR)
        ref = two_layer("upwind")
        ref.step(0.49 * col.dz / MM_PER_YR)
        np.testing.assert_array_equal(col.fractions, ref.fractions)
        assert col.surface_material().tolist() == [COVER]
    finally:
        unregister("transport", "test-cautious")


@pytest.mark.parametrize("parameter,family", [("transport", "transport"), ("integrator", "integrator"),
                                              ("thermal", "thermal_scheme")])
def test_unknown_member_names_list_the_registered_ones(parameter, family):
    from litholab.registry import names

    kwargs = {"transport": "interface", parameter: "no-such-member"}
    with pytest.raises(ValueError) as err:
        two_layer(kwargs.pop("transport"), **kwargs)
    listed = ", ".join(repr(n) for n in names(family))
    assert str(err.value) == f"{parameter} must be one of {listed}, got 'no-such-member'"
