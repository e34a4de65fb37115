"""Anderson-accelerated Picard iterations: the same fixed point as plain Picard, in fewer solves."""

import numpy as np
import pytest

from litholab.model import StokesFlow
from litholab.model.anderson import AndersonMixer
from litholab.verify.plasticity_benchmarks import momentum_residual, spiegelman_setup


def test_mixer_solves_a_linear_fixed_point_in_dimension_plus_one_steps():
    """On an affine map, Anderson with depth >= n reaches the fixed point after n + 1 updates (round-off)."""
    rng = np.random.default_rng(0)
    n = 4
    a = 0.95 * np.linalg.qr(rng.normal(size=(n, n)))[0] @ np.diag([0.99, 0.9, 0.7, 0.3])
    b = rng.normal(size=n)
    exact = np.linalg.solve(np.eye(n) - a, b)
    mixer, x = AndersonMixer(n), np.zeros(n)
    for _ in range(n + 1):
        x = mixer.update(x, a @ x + b)
    assert np.linalg.norm(x - exact) < 1e-10 * np.linalg.norm(exact)
    # plain iteration after as many steps is far off
    y = np.zeros(n)
    for _ in range(n + 1):
        y = a @ y + b
    assert np.linalg.norm(y - exact) > 0.1 * np.linalg.norm(exact)


def test_mixer_keeps_affine_constraints():
    """The weights sum to one: entries equal in every output stay equal (prescribed boundary velocities)."""
    rng = np.random.default_rng(1)
    mixer, x = AndersonMixer(3), np.zeros(6)
    for _ in range(6):
        g = rng.normal(size=6)
        g[0] = 2.5
        x = mixer.update(x, g)
        assert x[0] == pytest.approx(2.5, rel=1e-12)


@pytest.mark.parametrize("depth", [0, -1, 2.5, True])
def test_bad_depth_is_rejected(depth):
    with pytest.raises(ValueError, match="depth must be an integer >= 1"):
        AndersonMixer(depth)
    with pytest.raises(ValueError, match="depth must be an integer >= 1"):
        StokesFlow(nonlinear_tolerance=1e-6, picard_acceleration="anderson", anderson_depth=depth)


def test_unknown_acceleration_is_rejected():
    with pytest.raises(ValueError, match="picard_acceleration must be one of 'none', 'anderson', got 'newton'"):
        StokesFlow(nonlinear_tolerance=1e-6, picard_acceleration="newton")


def test_spiegelman_case_converges_to_the_same_solution_in_fewer_solves():
    """Spiegelman et al. (2016) at 1e23 Pa s, 48 x 12 cells: both converge to 1e-8; Anderson in fewer solves."""
    first_state, first = spiegelman_setup(1e23, 2.5, 48, 12, 1)
    f = first.solve(first_state)
    r_first = momentum_residual(first_state, first, f.vx, f.vy, f.fields["pressure"])
    out = {}
    for acceleration in ("none", "anderson"):
        state, stokes = spiegelman_setup(1e23, 2.5, 48, 12, 60)
        stokes.nonlinear_tolerance, stokes.picard_acceleration = 1e-8, acceleration
        sol = stokes.solve(state)
        assert sol.info["picard_converged"]
        out[acceleration] = (sol, sol.info["picard_iterations"],
                             momentum_residual(state, stokes, sol.vx, sol.vy, sol.fields["pressure"]))
    (plain, n_plain, r_plain), (mixed, n_mixed, r_mixed) = out["none"], out["anderson"]
    assert n_mixed < n_plain
    scale = np.abs(plain.vx).max()
    np.testing.assert_allclose(mixed.vx, plain.vx, rtol=0, atol=1e-6 * scale)
    # both reduce the nonlinear momentum residual of the first solve by more than 1e7
    assert max(r_plain, r_mixed) < 1e-7 * r_first
