"""Tests of the 2D conduction solver: exact steady states, energy balance, BCs, bad input."""

import numpy as np
import pytest

from litholab.grid import StaggeredGrid
from litholab.grid.operators import velocity_on_basic
from litholab.linalg import pardiso_available
from litholab.stokes.diagnostics import vrms
from litholab.thermal.boundary import SideBC, ThermalBC
from litholab.thermal.conduction import node_volumes, solve_heat, stable_dt
from litholab.thermal.sources import adiabatic_heating, shear_heating

GRID = StaggeredGrid(8, 6, width=80e3, height=60e3)
SHAPE = GRID.shape("basic")
YEAR = 3.15576e7


def random_field(lo, hi, seed=0):
    return np.random.default_rng(seed).uniform(lo, hi, SHAPE)


@pytest.mark.parametrize("scheme", ["implicit", "crank-nicolson"])
def test_steady_linear_profile_is_exact(scheme):
    bc = ThermalBC(bottom=("temperature", 1600.0), top=("temperature", 273.0))
    T = np.full(SHAPE, 900.0)
    if scheme == "implicit":
        T = solve_heat(GRID, T, np.inf, conductivity=2.5, rho_c=3e6, bc=bc).temperature
    else:  # a linear profile is a fixed point of the time stepper
        _, Y = GRID.family("basic").meshgrid()
        T = 1600.0 + (273.0 - 1600.0) * Y / GRID.height
        T = solve_heat(GRID, T, 1e6 * YEAR, conductivity=2.5, rho_c=3e6, bc=bc, scheme=scheme).temperature
    expected = np.linspace(1600.0, 273.0, GRID.ny + 1)[:, None] * np.ones((1, GRID.nx + 1))
    np.testing.assert_allclose(T, expected, rtol=0, atol=1e-9)


def test_fixed_flux_with_variable_conductivity_carries_the_flux_exactly():
    """Steady state with a basal flux: every horizontal face carries exactly that flux."""
    q = 0.06  # W/m^2 into the domain through the bottom
    k = np.repeat(np.random.default_rng(1).uniform(1.0, 5.0, (GRID.ny + 1, 1)), GRID.nx + 1, axis=1)
    bc = ThermalBC(bottom=("flux", q), top=("temperature", 273.0))
    T = solve_heat(GRID, np.full(SHAPE, 500.0), np.inf, conductivity=k, rho_c=3e6, bc=bc).temperature
    k_face = 0.5 * (k[:-1] + k[1:])
    upward_flux = -k_face * np.diff(T, axis=0) / GRID.dy
    np.testing.assert_allclose(upward_flux, q, rtol=1e-10)
    np.testing.assert_allclose(T[-1], 273.0)


@pytest.mark.parametrize("scheme", ["implicit", "crank-nicolson", "explicit"])
def test_energy_balance_with_sources_and_fluxes(scheme):
    """sum(V rho c dT) = dt (sum(V H) + heat entering through the sides), to round-off."""
    k, rho_c, H = random_field(1.0, 4.0, 2), random_field(2e6, 4e6, 3), random_field(0.0, 3e-6, 4)
    bc = ThermalBC(left=("flux", 0.02), right="insulating", bottom=("flux", 0.05), top=("flux", -0.03))
    T0 = random_field(300.0, 1500.0, 5)
    dt = 0.9 * stable_dt(GRID, k, rho_c) if scheme == "explicit" else 1e5 * YEAR
    T1 = solve_heat(GRID, T0, dt, conductivity=k, rho_c=rho_c, heat_production=H, bc=bc, scheme=scheme).temperature
    V = node_volumes(GRID)
    stored = np.sum(V * rho_c * (T1 - T0))
    boundary = 0.02 * GRID.height + 0.05 * GRID.width - 0.03 * GRID.width
    assert stored == pytest.approx(dt * (np.sum(V * H) + boundary), rel=1e-10)


def test_insulating_box_conserves_heat_and_relaxes_to_the_mean():
    rho_c = random_field(2e6, 4e6, 6)
    T0 = random_field(300.0, 1500.0, 7)
    T1 = solve_heat(GRID, T0, 1e13 * YEAR, conductivity=random_field(1.0, 4.0, 8), rho_c=rho_c).temperature
    V = node_volumes(GRID)
    assert np.sum(V * rho_c * T1) == pytest.approx(np.sum(V * rho_c * T0), rel=1e-9)  # dt is huge: conditioning
    mean = np.sum(V * rho_c * T0) / np.sum(V * rho_c)
    np.testing.assert_allclose(T1, mean, rtol=1e-6)  # the slowest mode decays by 1/(1 + lambda dt) ~ 1e-7


def test_fixed_temperature_sides_are_imposed_and_corners_take_the_mean():
    left = np.linspace(100.0, 200.0, GRID.ny + 1)
    bc = ThermalBC(left=("temperature", left), right=("temperature", 50.0), top=("temperature", 0.0))
    T = solve_heat(GRID, np.full(SHAPE, 400.0), 1e4 * YEAR, conductivity=3.0, rho_c=3e6, bc=bc).temperature
    np.testing.assert_allclose(T[:-1, 0], left[:-1])
    np.testing.assert_allclose(T[:-1, -1], 50.0)
    np.testing.assert_allclose(T[-1, 1:-1], 0.0)
    assert T[-1, 0] == pytest.approx(0.5 * (200.0 + 0.0))
    assert T[-1, -1] == pytest.approx(0.5 * (50.0 + 0.0))


def test_uniform_advection_of_a_linear_profile_is_exact():
    """rho c v dT/dy with dT/dy uniform: the steady state balances advection and a heat source."""
    g = StaggeredGrid(6, 6, 1.0, 1.0)
    _, Y = g.family("basic").meshgrid()
    v = 2.0
    # T = y is steady when rho c v dT/dy = H, i.e. H = v for rho c = 1
    bc = ThermalBC(bottom=("temperature", 0.0), top=("temperature", 1.0),
                   left="insulating", right="insulating")
    T = solve_heat(g, np.zeros(g.shape("basic")), np.inf, conductivity=1.0, rho_c=1.0, heat_production=v,
                   bc=bc, velocity=(np.zeros(g.shape("basic")), np.full(g.shape("basic"), v))).temperature
    np.testing.assert_allclose(T, Y, atol=1e-12)


def test_superlu_and_pardiso_back_ends_agree():
    k, rho_c = random_field(1.0, 4.0, 9), random_field(2e6, 4e6, 10)
    bc = ThermalBC(top=("temperature", 273.0), bottom=("flux", 0.05))
    T0 = random_field(300.0, 1500.0, 11)
    a = solve_heat(GRID, T0, 1e5 * YEAR, conductivity=k, rho_c=rho_c, bc=bc, solver="superlu").temperature
    if pardiso_available():
        b = solve_heat(GRID, T0, 1e5 * YEAR, conductivity=k, rho_c=rho_c, bc=bc, solver="pardiso").temperature
        np.testing.assert_allclose(a, b, rtol=1e-12)
    else:  # the optional back end is refused by name when it is missing
        with pytest.raises(ValueError, match="needs the pypardiso package"):
            solve_heat(GRID, T0, 1e5 * YEAR, conductivity=k, rho_c=rho_c, bc=bc, solver="pardiso")
    with pytest.raises(ValueError, match="solver must be one of"):
        solve_heat(GRID, T0, 1.0, conductivity=k, rho_c=rho_c, solver="cholmod")


def test_explicit_refuses_a_step_past_its_stability_limit():
    limit = stable_dt(GRID, 3.0, 3e6)
    assert limit == pytest.approx(3e6 / (2 * 3.0 * (1 / GRID.dx**2 + 1 / GRID.dy**2)))
    with pytest.raises(ValueError, match=r"dt must be <= .* for the explicit scheme"):
        solve_heat(GRID, np.full(SHAPE, 300.0), 1.5 * limit, conductivity=3.0, rho_c=3e6, scheme="explicit")


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(conductivity=-1.0), r"conductivity must be > 0 W m-1 K-1, got"),
        (dict(rho_c=0.0), r"rho_c must be > 0"),
        (dict(temperature=np.where(np.eye(*SHAPE) > 0, np.nan, 300.0)), r"temperature must be finite \(K\)"),
        (dict(temperature=np.zeros((3, 3))), r"temperature must have shape \(7, 9\), got shape \(3, 3\)"),
        (dict(scheme="leapfrog"), r"scheme must be one of 'explicit', 'implicit', 'crank-nicolson', got 'leapfrog'"),
        (dict(dt=-1.0), r"dt must be > 0 s, got -1.0"),
        (dict(dt=np.inf, scheme="crank-nicolson"), r"dt = inf \(steady state\) needs scheme 'implicit'"),
        (dict(heat_production=np.full(SHAPE, np.inf)), r"heat_production must be finite"),
    ],
)
def test_bad_input_is_refused_with_a_clear_message(kwargs, match):
    args = dict(temperature=np.full(SHAPE, 300.0), dt=1e3 * YEAR, conductivity=3.0, rho_c=3e6)
    args.update(kwargs)
    T = args.pop("temperature")
    dt = args.pop("dt")
    with pytest.raises(ValueError, match=match):
        solve_heat(GRID, T, dt, **args)


def test_boundary_condition_input_is_checked():
    with pytest.raises(ValueError, match="thermal boundary kind must be one of"):
        ThermalBC(top=("fixed", 0.0))
    with pytest.raises(ValueError, match=r"unknown \['up'\]"):
        ThermalBC.from_dict({"up": ("temperature", 0.0)})
    with pytest.raises(ValueError, match=r"side 'top' must be a scalar or have shape \(9,\)"):
        solve_heat(GRID, np.full(SHAPE, 300.0), 1e3 * YEAR, conductivity=3.0, rho_c=3e6,
                   bc=ThermalBC(top=SideBC("temperature", np.zeros(4))))


def test_shear_and_adiabatic_heating_signs_and_magnitudes():
    g = StaggeredGrid(5, 5, 1.0, 1.0)
    X, _ = g.family("vy").meshgrid()
    # pure shear vx = e x, vy = -e y: H = 2 eta (e^2 + e^2) = 4 eta e^2
    Xx, _ = g.family("vx").meshgrid()
    _, Yy = g.family("vy").meshgrid()
    H = shear_heating(g, 0.5 * Xx, -0.5 * Yy, np.full(g.shape("basic"), 2.0), np.full(g.shape("pressure"), 2.0))
    np.testing.assert_allclose(H, 4 * 2.0 * 0.25)
    rising = adiabatic_heating(np.full(3, 1500.0), 3e-5, 3300.0, np.full(3, 1e-9))
    assert np.all(rising < 0)
    with pytest.raises(ValueError, match="viscosity_basic must be > 0 Pa s"):
        shear_heating(g, 0.5 * Xx, -0.5 * Yy, np.full(g.shape("basic"), -2.0), np.full(g.shape("pressure"), 2.0))


def test_velocity_on_basic_is_exact_for_linear_fields_and_vrms():
    g = StaggeredGrid(4, 3, 2.0, 1.0)
    Xx, Yx = g.family("vx").meshgrid()
    Xy, Yy = g.family("vy").meshgrid()
    ub, vb = velocity_on_basic(g, 1 + 2 * Xx + 3 * Yx, 4 - Xy + 5 * Yy)
    Xb, Yb = g.family("basic").meshgrid()
    np.testing.assert_allclose(ub, 1 + 2 * Xb + 3 * Yb)
    np.testing.assert_allclose(vb, 4 - Xb + 5 * Yb)
    assert vrms(g, np.full(g.shape("vx"), 1.0), np.zeros(g.shape("vy"))) == pytest.approx(1.0)


def _backends_used(monkeypatch):
    """Spy on the back ends the heat solve asks solve_linear for."""
    import litholab.thermal.conduction as conduction

    used = []
    real = conduction.solve_linear

    def spy(matrix, rhs, *, solver="auto", **kwargs):
        used.append(solver if isinstance(solver, str) else solver.solver)
        return real(matrix, rhs, solver=solver, **kwargs)
    monkeypatch.setattr(conduction, "solve_linear", spy)
    return used


def test_auto_takes_the_diagonal_preconditioner_on_a_transient_step_and_agrees_with_superlu(monkeypatch):
    """A diagonally dominant step (kappa dt about a cell squared) is solved by Jacobi-FGMRES, to round-off."""
    from litholab.thermal.conduction import JACOBI_MAX_COUPLING, _coupling, conduction_operator

    k, rho_c, H = random_field(1.0, 4.0, 2), random_field(2e6, 4e6, 3), random_field(0.0, 3e-6, 4)
    bc = ThermalBC(bottom=("temperature", 1600.0), top=("temperature", 273.0))
    T0 = random_field(300.0, 1500.0, 5)
    dt = 1e5 * YEAR   # kappa dt / dx^2 = 1e-6 * 3e12 / 1e8: about 0.03
    used = _backends_used(monkeypatch)
    auto = solve_heat(GRID, T0, dt, conductivity=k, rho_c=rho_c, heat_production=H, bc=bc).temperature
    assert used == ["jacobi"]
    direct = solve_heat(GRID, T0, dt, conductivity=k, rho_c=rho_c, heat_production=H, bc=bc,
                        solver="superlu").temperature
    assert used == ["jacobi", "superlu"]
    np.testing.assert_allclose(auto, direct, rtol=1e-12)
    L, _ = conduction_operator(GRID, k, bc, rho_c=rho_c)
    assert _coupling(-L) >= 1.0 - 1e-12 > JACOBI_MAX_COUPLING   # the steady-state operator alone is not dominant


def test_auto_solves_the_steady_state_and_a_stiff_step_directly(monkeypatch):
    bc = ThermalBC(bottom=("temperature", 1600.0), top=("temperature", 273.0))
    used = _backends_used(monkeypatch)
    solve_heat(GRID, np.full(SHAPE, 900.0), np.inf, conductivity=2.5, rho_c=3e6, bc=bc)
    solve_heat(GRID, np.full(SHAPE, 900.0), 1e9 * YEAR, conductivity=2.5, rho_c=3e6, bc=bc)  # kappa dt / dx^2 about 260
    assert "jacobi" not in used and len(used) == 2


def test_a_diagonal_attempt_that_does_not_converge_falls_back_on_the_direct_solve(monkeypatch):
    import litholab.thermal.conduction as conduction

    monkeypatch.setattr(conduction, "JACOBI_MAX_ITERATIONS", 1)
    k, rho_c = random_field(1.0, 4.0, 2), random_field(2e6, 4e6, 3)
    bc = ThermalBC(bottom=("temperature", 1600.0), top=("temperature", 273.0))
    T0 = random_field(300.0, 1500.0, 5)
    used = _backends_used(monkeypatch)
    fallback = solve_heat(GRID, T0, 1e5 * YEAR, conductivity=k, rho_c=rho_c, bc=bc).temperature
    assert used[0] == "jacobi" and len(used) == 2 and used[1] != "jacobi"
    direct = solve_heat(GRID, T0, 1e5 * YEAR, conductivity=k, rho_c=rho_c, bc=bc, solver="superlu").temperature
    np.testing.assert_allclose(fallback, direct, rtol=1e-12)


def test_jacobi_back_end_refuses_a_zero_diagonal():
    import scipy.sparse as sp

    from litholab.linalg import JacobiPreconditioner, SolverError

    with pytest.raises(SolverError, match="nonzero diagonal"):
        JacobiPreconditioner(sp.csr_matrix(np.array([[0.0, 1.0], [1.0, 2.0]])))
