"""Heat equation of the exhuming column: analytic solutions, convergence, stability, bad input."""

import math

import numpy as np
import pytest

from litholab import ZERO_CELSIUS
from litholab.column import (
    MM_PER_YR,
    Column,
    explicit_dt_limit,
    solve_tridiagonal,
    steady_geotherm,
    thermal_step,
)
from litholab.column.thermal import solve_tridiagonal_banded
from litholab.materials import load_materials
from litholab.verify.column import MYR, STEADY, steady_error, steady_run, transient_run

KAPPA = 2.5 / 3.0e6


def rock(**props):
    base = {"density": 3000.0, "thermal_conductivity": 2.5, "heat_capacity": 1000.0}
    base.update(props)
    return load_materials(["rock"], {"rock": base})


def order(e_coarse, e_fine, n_coarse, n_fine):
    return math.log(e_coarse / e_fine) / math.log((n_fine - 1) / (n_coarse - 1))


@pytest.mark.parametrize("scheme", ["implicit", "crank-nicolson"])
def test_steady_geotherm_acceptance_second_order(scheme):
    # acceptance: centred advection at 251 nodes, error < 0.02 K, order 2 +/- 0.2
    errors = {n: steady_error(steady_run(scheme, "centred", n)[0], 0.0) for n in (101, 251)}
    assert errors[251] < 0.02
    assert abs(order(errors[101], errors[251], 101, 251) - 2.0) < 0.2


def test_steady_geotherm_explicit_and_heat_production_second_order():
    # observed: 0.338 K (51) -> 0.0845 K (101), and twice that with H = 1 uW/m^3
    e51 = steady_error(steady_run("explicit", "centred", 51)[0], 0.0)
    e101 = steady_error(steady_run("explicit", "centred", 101)[0], 0.0)
    assert e101 < 0.1 and abs(order(e51, e101, 51, 101) - 2.0) < 0.1
    h = STEADY["heat_production"]
    h51 = steady_error(steady_run("implicit", "centred", 51, h)[0], h)
    h101 = steady_error(steady_run("implicit", "centred", 101, h)[0], h)
    assert h101 < 0.2 and abs(order(h51, h101, 51, 101) - 2.0) < 0.1


def test_steady_geotherm_upwind_first_order():
    # observed 20.4 K (51) -> 10.4 K (101): upwind advection is first order
    e51 = steady_error(steady_run("implicit", "upwind", 51)[0], 0.0)
    e101 = steady_error(steady_run("implicit", "upwind", 101)[0], 0.0)
    assert abs(order(e51, e101, 51, 101) - 1.0) < 0.1


def test_transient_exhumation_carslaw_jaeger_second_order():
    # observed (crank-nicolson, centred, dt ~ dz): 0.112 K (101) -> 0.0279 K (201)
    _, e101, _ = transient_run("crank-nicolson", "centred", 101)
    _, e201, _ = transient_run("crank-nicolson", "centred", 201)
    assert e201 < 0.035
    assert abs(order(e101, e201, 101, 201) - 2.0) < 0.15
    # implicit with dt ~ dz^2: observed 0.0196 K (201) -> 0.0049 K (401)
    _, i201, _ = transient_run("implicit", "centred", 201)
    _, i401, _ = transient_run("implicit", "centred", 401)
    assert i401 < 0.006 and abs(order(i201, i401, 201, 401) - 2.0) < 0.15


def test_explicit_refusal_names_dt_and_limit():
    col = Column(rock(), thickness=125e3, nodes=51, layers=["rock"], exhumation_rate=MM_PER_YR,
                 thermal="explicit")
    limit, rule = explicit_dt_limit(col.dz, col.diffusivity, col.exhumation(0.0), "centred")
    dt = 2.0 * limit
    with pytest.raises(ValueError) as err:
        col.step(dt)
    msg = str(err.value)
    assert f"dt = {dt:.6g} s" in msg and f"dt_max = {limit:.6g} s" in msg and "kappa dt/dz^2 <= 1/2" in msg
    assert col.time == 0.0  # nothing was advanced


def test_explicit_substep_honours_dt():
    kwargs = dict(thickness=125e3, nodes=51, layers=["rock"], exhumation_rate=MM_PER_YR, thermal="explicit")
    sub = Column(rock(), substep=True, **kwargs)
    limit = sub.stability(1.0)["explicit_dt_max"]
    dt = 4.5 * limit  # needs 5 sub-steps
    sub.step(dt)
    manual = Column(rock(), **kwargs)
    for _ in range(5):
        manual.step(dt / 5)
    assert sub.time == dt
    np.testing.assert_allclose(sub.temperature, manual.temperature, rtol=0, atol=1e-10)


def test_upwind_explicit_limit_includes_courant():
    limit, rule = explicit_dt_limit(1.0, 1.0, 1.0, "upwind")
    assert rule == "2 kappa dt/dz^2 + |v| dt/dz <= 1" and limit == pytest.approx(1.0 / 3.0)


def test_implicit_unconditionally_stable_and_bounded():
    # a step 1e4 times the explicit limit: backward Euler stays between the boundary values
    col = Column(rock(), thickness=125e3, nodes=51, layers=["rock"], exhumation_rate=MM_PER_YR,
                 thermal="implicit", initial_temperature=ZERO_CELSIUS + np.where(np.arange(51) % 2, 1300.0, 0.0))
    dt = 1e4 * col.stability(1.0)["explicit_dt_max"]
    for _ in range(5):
        col.step(dt)
    assert np.all(np.isfinite(col.temperature))
    assert col.temperature.min() >= ZERO_CELSIUS - 1e-9 and col.temperature.max() <= ZERO_CELSIUS + 1300.0 + 1e-9


def test_heat_flux_base_conductive_steady_state_is_linear():
    q = 0.06  # W/m^2 into the column
    col = Column(rock(), thickness=50e3, nodes=26, layers=["rock"], base="heat_flux", base_value=q,
                 initial_temperature=np.full(26, ZERO_CELSIUS))
    col.run(5 * MYR, 400)
    np.testing.assert_allclose(col.temperature[0], ZERO_CELSIUS + q / 2.5 * col.depth, atol=1e-6)
    np.testing.assert_allclose(col.surface_heat_flow(), q, rtol=1e-8)


def test_heat_flux_base_with_exhumation_matches_steady_geotherm():
    # basal flux of the analytic geotherm; its slowest mode decays over ~5 Gyr, so backward Euler
    # (L-stable) with 500 Myr steps reaches the discrete steady state. Observed 1.80 K (51), 0.449 K (101).
    v, L = MM_PER_YR, 125e3
    pe = v * L / KAPPA
    q = 2.5 * 1300.0 * (pe / L) * math.exp(-pe) / -math.expm1(-pe)  # k dT/dz at the base
    errors = []
    for n in (51, 101):
        col = Column(rock(), thickness=L, nodes=n, layers=["rock"], exhumation_rate=v, base="heat_flux",
                     base_value=q, thermal="implicit")
        col.run(500 * MYR, 200)
        exact = steady_geotherm(col.depth, L, KAPPA, v, ZERO_CELSIUS, ZERO_CELSIUS + 1300.0)
        errors.append(np.max(np.abs(col.temperature[0] - exact)))
    assert errors[1] < 0.5
    assert abs(order(errors[0], errors[1], 51, 101) - 2.0) < 0.1


def test_thomas_matches_solve_banded():
    rng = np.random.default_rng(1)
    lower, upper = -rng.uniform(0, 1, (4, 30)), -rng.uniform(0, 1, (4, 30))
    diag = 2.5 + rng.uniform(0, 1, (4, 30))
    rhs = rng.normal(size=(4, 30))
    np.testing.assert_allclose(solve_tridiagonal(lower, diag, upper, rhs),
                               solve_tridiagonal_banded(lower, diag, upper, rhs), atol=1e-12)


def test_thermal_step_bad_inputs():
    T = ZERO_CELSIUS + np.linspace(0, 100, 11)[None, :]
    k = np.full_like(T, 2.0)
    rc = np.full_like(T, 2e6)
    with pytest.raises(ValueError, match="conductivity must be > 0 W m-1 K-1"):
        thermal_step(T, -k, rc, 1e9, 100.0, 0.0)
    with pytest.raises(ValueError, match="temperature must be finite"):
        thermal_step(np.where(T > ZERO_CELSIUS + 50, np.nan, T), k, rc, 1e9, 100.0, 0.0)
    with pytest.raises(ValueError, match="scheme must be one of 'explicit', 'implicit', 'crank-nicolson', got 'rk9'"):
        thermal_step(T, k, rc, 1e9, 100.0, 0.0, scheme="rk9")
    with pytest.raises(ValueError, match="advection must be one of"):
        thermal_step(T, k, rc, 1e9, 100.0, 0.0, advection="quick")
    with pytest.raises(ValueError, match=r"rho_c must have shape \(1, 11\)"):
        thermal_step(T, k, rc[:, :5], 1e9, 100.0, 0.0)
    with pytest.raises(ValueError, match="dt must be > 0 s"):
        thermal_step(T, k, rc, -1.0, 100.0, 0.0)


def test_centred_advection_warns_on_large_cell_peclet():
    col = Column(rock(), thickness=125e3, nodes=11, layers=["rock"], exhumation_rate=1e-3 / 3.15e7 * 1e3)
    with pytest.warns(RuntimeWarning, match="cell Peclet number"):
        col.step(1e10)


@pytest.mark.parametrize("scheme", ["explicit", "implicit", "crank-nicolson"])
@pytest.mark.parametrize("base,value", [("temperature", ZERO_CELSIUS + 1300.0), ("heat_flux", 0.03)])
def test_fused_run_equals_repeated_steps(scheme, base, value):
    kwargs = dict(thickness=125e3, nodes=51, layers=["rock"], exhumation_rate=MM_PER_YR, thermal=scheme, base=base,
                  base_value=value, heat_production=True, substep=True)
    fused = Column(rock(heat_production=1e-6), **kwargs)
    stepped = Column(rock(heat_production=1e-6), **kwargs)
    dt = 0.1 * MYR if scheme != "explicit" else 0.9 * fused.stability(1.0)["explicit_dt_max"]
    fused.run(dt, 300)
    for _ in range(300):
        stepped.step(dt)
    assert fused.time == pytest.approx(stepped.time, rel=1e-14)
    np.testing.assert_allclose(fused.temperature, stepped.temperature, rtol=0, atol=1e-9)
    # one implementation: the fused steps are the batch kernel's steps, bit for bit
    np.testing.assert_array_equal(fused.temperature, stepped.temperature)
