"""Coulomb friction sides: a layer sheared over a frictional wall slides at the wall's strength or sticks.

The reference is plane Couette flow of a layer of thickness H and viscosity
eta under a wall moving at U, over a wall of strength
``tau_w = C + tan(phi) sigma_n`` with ``sigma_n`` the weight of the layer:
it slides at ``v_s = U - tau_w H / eta`` when that is positive, and otherwise
sticks (``v_s = 0``, shear stress ``eta U / H``).
"""

import math

import numpy as np
import pytest

from litholab.grid import StaggeredGrid
from litholab.markers import MarkerSwarm
from litholab.materials import Material, MaterialTable
from litholab.model import Model, StokesFlow
from litholab.stokes import BoundaryConditions, Side, solve_stokes
from litholab.stokes.friction import friction_drag, lithostatic_pressure, relaxed_drag, wall_strength

ETA, RHO, G = 2.0, 1.5, 1.0


def _couette(U, phi, cohesion, y, H=1.0):
    """Analytic velocity at heights ``y`` and the basal shear stress."""
    tau_w = cohesion + math.tan(math.radians(phi)) * RHO * G * H
    slip = max(0.0, U - tau_w * H / ETA)
    tau = ETA * (U - slip) / H
    return slip + tau / ETA * np.asarray(y), tau


def _picard(grid, bc, solve, iterations=200, tol=1e-13):
    """Iterate the drag of bc's friction sides (damped as StokesFlow does) until the velocity stops changing."""
    drag = {s: np.full((grid.nx if s in ("bottom", "top") else grid.ny) + 1, 1e3) for s in bc.friction_sides}
    old = None
    for _ in range(iterations):
        sol = solve(drag)
        eta_p = np.full((grid.ny, grid.nx), ETA)
        drag = relaxed_drag(drag, friction_drag(grid, bc, sol.vx, sol.vy, sol.pressure, eta_p))
        if old is not None and np.abs(sol.vx - old[0]).max() + np.abs(sol.vy - old[1]).max() < tol:
            break
        old = (sol.vx, sol.vy)
    return sol


def _bottom_layer(U, phi, cohesion=0.0, nx=12, ny=8, wall_velocity=0.0):
    grid = StaggeredGrid(nx, ny, 2.0, 1.0)
    profile, tau = _couette(U - wall_velocity, phi, cohesion, grid.y_centres)
    profile = profile + wall_velocity
    side = Side("free_slip", normal_velocity=profile)
    bc = BoundaryConditions(side, side, Side("friction", friction_angle=phi, cohesion=cohesion,
                                             tangential_velocity=wall_velocity),
                            Side("no_slip", tangential_velocity=U), pressure="point",
                            pressure_value=RHO * G * grid.dy / 2, pressure_cell=(-1, 0))

    def solve(drag):
        return solve_stokes(grid, np.full((ny + 1, nx + 1), ETA), np.full((ny, nx), ETA),
                            density_vy=np.full((ny + 1, nx), RHO), gravity=G, bc=bc, solver="superlu",
                            wall_drag=drag)

    return grid, bc, solve, profile, tau


@pytest.mark.parametrize("U, phi, cohesion", [(3.0, 45.0, 0.0), (3.0, 20.0, 0.3), (6.0, 60.0, 0.0)])
def test_layer_slides_at_the_wall_strength(U, phi, cohesion):
    grid, bc, solve, profile, tau = _bottom_layer(U, phi, cohesion)
    assert profile[0] > 0.1 * U                         # the regime is sliding
    sol = _picard(grid, bc, solve)
    np.testing.assert_allclose(sol.vx, np.repeat(profile[:, None], grid.nx + 1, axis=1), rtol=0, atol=1e-9 * U)
    # the shear stress in the layer is the wall's strength, to the iteration's round-off
    tau_layer = ETA * (sol.vx[1:, grid.nx // 2] - sol.vx[:-1, grid.nx // 2]) / grid.dy
    np.testing.assert_allclose(tau_layer, tau, rtol=1e-8)
    assert tau == pytest.approx(cohesion + math.tan(math.radians(phi)) * RHO * G)


def test_layer_below_the_wall_strength_sticks():
    U = 0.5                                              # eta U / H = 1.0 < tan(45) rho g H = 1.5
    grid, bc, solve, profile, _ = _bottom_layer(U, 45.0)
    assert profile[0] == pytest.approx(0.5 * U * grid.dy)
    sol = _picard(grid, bc, solve)
    # no slip at the wall within the regularisation (1e-4 of the largest velocity)
    np.testing.assert_allclose(sol.vx, np.repeat(profile[:, None], grid.nx + 1, axis=1), rtol=0, atol=1e-3 * U)
    assert np.abs(1.5 * sol.vx[0] - 0.5 * sol.vx[1]).max() < 2e-4 * U


def test_moving_frictional_wall_drags_the_layer():
    """A conveyor base at -2 under a fixed top: the same Couette problem in the wall's frame."""
    grid, bc, solve, profile, _ = _bottom_layer(0.0, 10.0, wall_velocity=-2.0)
    sol = _picard(grid, bc, solve)
    assert profile[0] < 0.0 and abs(profile[0] + 2.0) > 0.1   # the layer slips over the belt
    np.testing.assert_allclose(sol.vx[:, 3], profile, rtol=0, atol=1e-9)


def test_left_friction_side_transposed():
    """The bottom-layer problem turned by 90 degrees: a force along -x presses the layer on the left wall."""
    nx, ny, U, phi = 8, 12, 3.0, 30.0
    grid = StaggeredGrid(nx, ny, 1.0, 2.0)
    profile, tau = _couette(U, phi, 0.0, grid.x_centres)
    side = Side("free_slip", normal_velocity=profile)
    bc = BoundaryConditions(Side("friction", friction_angle=phi), Side("no_slip", tangential_velocity=U),
                            side, side, pressure="point", pressure_value=RHO * G * grid.dx / 2, pressure_cell=(0, -1))

    def solve(drag):
        return solve_stokes(grid, np.full((ny + 1, nx + 1), ETA), np.full((ny, nx), ETA),
                            body_force_x=np.full((ny, nx + 1), -RHO * G), gravity=0.0, bc=bc, solver="superlu",
                            wall_drag=drag)

    sol = _picard(grid, bc, solve)
    np.testing.assert_allclose(sol.vy, np.repeat(profile[None, :], ny + 1, axis=0), rtol=0, atol=1e-9 * U)


def test_stokes_flow_iterates_the_friction_from_a_resting_start():
    """Through the model: the first step's drag starts lithostatic at rest and Picard makes the layer slide."""
    nx, ny, U, phi = 12, 8, 3.0, 45.0
    grid = StaggeredGrid(nx, ny, 2.0, 1.0)
    profile, _ = _couette(U, phi, 0.0, grid.y_centres)
    side = Side("free_slip", normal_velocity=profile)
    bc = BoundaryConditions(side, side, Side("friction", friction_angle=phi),
                            Side("no_slip", tangential_velocity=U), pressure="point",
                            pressure_value=RHO * G * grid.dy / 2, pressure_cell=(-1, 0))
    mats = MaterialTable([Material("layer", density=RHO, thermal_conductivity=1.0, heat_capacity=1.0,
                                   viscosity=ETA)])
    flow = StokesFlow(bc=bc, gravity=G, solver="superlu", nonlinear_tolerance=1e-10, max_picard=200)
    model = Model(grid, MarkerSwarm.regular(grid, 16, seed=0), mats, stokes=flow)
    report = model.step(1e-3)
    assert report.info["picard_converged"] and report.info["picard_iterations"] > 2
    np.testing.assert_allclose(model.state.fields["vx"][:, 4], profile, rtol=0, atol=1e-7 * U)


def test_lithostatic_pressure_and_strength():
    grid = StaggeredGrid(3, 4, 3.0, 2.0)
    p = lithostatic_pressure(grid, np.full((5, 3), 2.0), 10.0)
    np.testing.assert_allclose(p[:, 1], 2.0 * 10.0 * (2.0 - grid.y_centres))
    side = Side("friction", friction_angle=30.0, cohesion=5.0)
    np.testing.assert_allclose(wall_strength(side, np.array([-1.0, 0.0, 2.0])),
                               [5.0, 5.0, 5.0 + 2.0 * math.tan(math.radians(30.0))])


@pytest.mark.parametrize("kwargs, message", [
    (dict(kind="friction"), "friction_angle must be given"),
    (dict(kind="friction", friction_angle=90.0), "friction_angle must be given .degrees, in .0, 90..."),
    (dict(kind="friction", friction_angle=-1.0), "friction_angle must be given"),
    (dict(kind="friction", friction_angle=10.0, cohesion=-1.0), "cohesion must be >= 0 Pa"),
    (dict(kind="friction", friction_angle=10.0, min_slip_velocity=0.0), "min_slip_velocity must be > 0"),
    (dict(kind="no_slip", friction_angle=10.0), "friction_angle applies to a friction side only"),
    (dict(kind="free_slip", cohesion=1.0), "cohesion applies to a friction side only"),
])
def test_friction_side_rejects_bad_parameters(kwargs, message):
    with pytest.raises(ValueError, match=message):
        Side(**kwargs)


def test_solve_and_flow_reject_a_missing_or_wrong_drag():
    grid = StaggeredGrid(4, 4, 1.0, 1.0)
    bc = BoundaryConditions(bottom=Side("friction", friction_angle=10.0))
    eta_b, eta_p = np.ones((5, 5)), np.ones((4, 4))
    with pytest.raises(ValueError, match="friction side.*'bottom' need wall_drag"):
        solve_stokes(grid, eta_b, eta_p, bc=bc, solver="superlu")
    with pytest.raises(ValueError, match="wall_drag has 'top', which bc does not make a friction side"):
        solve_stokes(grid, eta_b, eta_p, bc=bc, solver="superlu",
                     wall_drag={"bottom": np.ones(5), "top": np.ones(5)})
    with pytest.raises(ValueError, match=r"wall_drag\['bottom'\] must have shape \(5,\)"):
        solve_stokes(grid, eta_b, eta_p, bc=bc, solver="superlu", wall_drag={"bottom": np.ones(4)})
    with pytest.raises(ValueError, match=r"wall_drag\['bottom'\] must be >= 0"):
        solve_stokes(grid, eta_b, eta_p, bc=bc, solver="superlu", wall_drag={"bottom": -np.ones(5)})
    with pytest.raises(ValueError, match="'bottom' slide by a nonlinear law: give nonlinear_tolerance"):
        StokesFlow(bc=bc)


def test_zero_drag_is_free_slip():
    """A friction side with no drag assembles the free-slip system exactly."""
    grid = StaggeredGrid(6, 5, 1.0, 1.0)
    rng = np.random.default_rng(3)
    eta_b, eta_p = rng.uniform(1, 10, (6, 7)), rng.uniform(1, 10, (5, 6))
    rho = rng.uniform(1, 2, (6, 6))
    free = solve_stokes(grid, eta_b, eta_p, density_vy=rho, bc=BoundaryConditions(), solver="superlu")
    fric = solve_stokes(grid, eta_b, eta_p, density_vy=rho, solver="superlu",
                        bc=BoundaryConditions(bottom=Side("friction", friction_angle=5.0)),
                        wall_drag={"bottom": np.zeros(7)})
    np.testing.assert_allclose(fric.vx, free.vx, rtol=0, atol=1e-12 * np.abs(free.vx).max())
    np.testing.assert_allclose(fric.vy, free.vy, rtol=0, atol=1e-12 * np.abs(free.vy).max())
