"""Newton-Krylov iterations of StokesFlow: the consistent Jacobian, quadratic convergence, the same solution."""

import numpy as np
import pytest
import scipy.sparse as sp

from litholab.grid import StaggeredGrid
from litholab.linalg import KeptPreconditioner
from litholab.markers import MarkerSwarm
from litholab.materials import load_materials
from litholab.model import ModelState, StokesFlow
from litholab.model.newton import FORCING_MAX, FORCING_MIN, difference_jacobian, forcing_term, newton_krylov
from litholab.stokes import BoundaryConditions

N_EXP = 3.0


def power_law_blob(eta_limits=False, n=16):
    """A dense blob sinking in a lighter fluid, both power-law creep of one stress exponent, free slip."""
    g = StaggeredGrid(n, n, 100e3, 100e3)
    s = MarkerSwarm.regular(g, 4, seed=1)
    s.material[:] = np.where(np.hypot(s.x - 50e3, s.y - 60e3) < 15e3, 1, 0)
    limits = {"eta_min": 1e18, "eta_max": 1e25} if eta_limits else {}
    mats = load_materials(["mantle", "basement"], {
        "mantle": {"rheology": {"law": "power-law", "A": 1e-30, "n": N_EXP, **limits}},
        "basement": {"density": 3400.0, "rheology": {"law": "power-law", "A": 1e-32, "n": N_EXP, **limits}}})
    return ModelState(g, s, mats)


def flow(method, tolerance=1e-8, **kw):
    return StokesFlow(bc=BoundaryConditions.free_slip(), solver="superlu", nonlinear_tolerance=tolerance,
                      max_picard=60, nonlinear_solver=method, **kw)


def test_difference_jacobian_is_the_consistent_jacobian_of_power_law_creep():
    """For power-law creep ``eta ~ eps^(1/n - 1)`` (every node, any marker mean), scaling the velocity by s and
    the pressure by s^(1/n) scales ``A x`` by s^(1/n): ``J (v, P/n) = A(x) x / n`` exactly, at any ``x``."""
    state = power_law_blob()
    stokes = flow("picard", tolerance=1e-3)
    sol = stokes.solve(state)
    r = stokes.residual_map(state)
    rng = np.random.default_rng(3)
    # a point off the solution: the velocity distorted, the pressure shifted
    vx = sol.vx * (1.0 + 0.3 * rng.random(sol.vx.shape))
    vy = sol.vy * (1.0 + 0.3 * rng.random(sol.vy.shape))
    x = r.system.vector(vx, vy, 1.2 * sol.fields["pressure"])
    F, A = r.evaluate(x)
    assert np.linalg.norm(F) > 1e-3 * np.linalg.norm(r.system.rhs)
    nv = r.system.layout.n_vx + r.system.layout.n_vy
    momentum = slice(0, nv)
    J = difference_jacobian(r.evaluate, x, F, np.ones_like(x))

    def error(got, expected):
        return np.linalg.norm((got - expected)[momentum]) / np.linalg.norm(expected[momentum])

    direction = x.copy()
    direction[nv:] /= N_EXP
    assert error(J(direction), (A @ x) / N_EXP) < 1e-5
    # along the velocity alone, J v = K v / n: the Picard matrix, missing the viscosity's dependence on the
    # flow, is n times too stiff in that direction
    velocity = x.copy()
    velocity[nv:] = 0.0
    assert error(J(velocity), (A @ velocity) / N_EXP) < 1e-5
    assert error(A @ velocity, (A @ velocity) / N_EXP) == pytest.approx(N_EXP - 1.0)


def test_newton_converges_quadratically_to_picards_solution_in_fewer_solves():
    picard = flow("picard", tolerance=1e-10).solve(power_law_blob(True))
    newton = flow("newton", tolerance=1e-10).solve(power_law_blob(True))
    info = newton.info
    assert info["nonlinear_solver"] == "newton" and info["picard_converged"]
    assert info["picard_iterations"] < picard.info["picard_iterations"]
    steps, changes = info["newton_steps"], info["picard_residuals"]
    assert steps[0] == "picard" and steps[-1] == "newton" and len(changes) == len(steps)
    assert info["picard_iterations"] == len(steps) + 1
    # quadratic: after the first Newton updates the change falls like its square (bounded C in e_k+1 <= C e_k^2)
    k = steps.index("newton")
    newton_changes = np.array(changes[k:])
    assert len(newton_changes) >= 2
    assert np.all(newton_changes[1:] <= 1e3 * newton_changes[:-1] ** 2 + 1e-12)
    assert info["nonlinear_residuals"][0] == 1.0 and info["nonlinear_residuals"][-1] < 1e-8
    scale = np.linalg.norm(picard.vy)
    assert np.linalg.norm(newton.vy - picard.vy) < 1e-8 * scale
    assert np.linalg.norm(newton.vx - picard.vx) < 1e-8 * scale
    np.testing.assert_allclose(newton.fields["viscosity_pressure"], picard.fields["viscosity_pressure"], rtol=1e-6)


def test_scalar_problem_where_picard_diverges():
    """``x^3 = 8`` with the "Picard matrix" ``x^2``: the fixed point ``8 / x^2`` oscillates away; Newton's
    line search and matrix-free Jacobian reach 2 from 3 in a few quadratic steps."""
    def evaluate(x):
        return x**3 - 8.0, sp.csr_matrix([[x[0] ** 2]])
    report = newton_krylov(evaluate, np.array([3.0]), velocity=slice(0, 1), tolerance=1e-12, max_solves=20,
                           preconditioner=KeptPreconditioner("superlu"), switch=1.0, x0_solved=True)
    assert report.converged and report.x[0] == pytest.approx(2.0, abs=1e-12)
    assert set(report.steps) == {"newton"} and report.linear_solves <= 7
    assert len(report.krylov_iterations) == report.linear_solves
    errors = np.abs(np.array(report.changes))
    assert errors[-2] < 1e-3 and errors[-1] <= 10 * errors[-2] ** 2


def test_forcing_term_follows_eisenstat_walker_choice_2():
    assert forcing_term(float("nan"), 1.0, 1.0, 0.0) == 0.1
    # gamma (ratio)^2, with the safeguard gamma eta_prev^2 when that is above 0.1
    assert forcing_term(0.1, 0.01, 0.1, 0.0) == pytest.approx(0.9 * 0.01)
    assert forcing_term(0.5, 0.01, 0.1, 0.0) == pytest.approx(0.9 * 0.25)
    # never beyond what convergence needs, never below the difference Jacobian's accuracy, never above the cap
    assert forcing_term(0.1, 1e-6, 1.0, 1e-6) == pytest.approx(0.5)
    assert forcing_term(0.01, 1e-9, 1.0, 0.0) == FORCING_MIN
    assert forcing_term(0.9, 1.0, 1.0, 0.0) == FORCING_MAX


def test_bad_nonlinear_solver_options_are_named():
    with pytest.raises(ValueError, match="nonlinear_solver must be one of 'picard', 'newton', got 'broyden'"):
        StokesFlow(nonlinear_tolerance=1e-6, nonlinear_solver="broyden")
    for bad in (0.0, 1.5, float("nan")):
        with pytest.raises(ValueError, match="newton_switch"):
            StokesFlow(nonlinear_tolerance=1e-6, nonlinear_solver="newton", newton_switch=bad)
