"""The cost of nonlinear Stokes steps in linear solves (litholab.verify.solver_cost): counts, units, no side effects."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from litholab.registry import names
from litholab.verify.solver_cost import NONLINEAR_METHODS, cost_summary, linear_solve_seconds, step_cost
from litholab.verify.taper import _taper_model


def test_every_registered_method_is_compared():
    solvers = {solver for solver, _ in NONLINEAR_METHODS.values()}
    accelerations = {acceleration for _, acceleration in NONLINEAR_METHODS.values()}
    assert solvers == set(names("nonlinear_solver"))
    assert accelerations == set(names("picard_acceleration"))


def test_step_cost_sums_the_model_steps_and_cost_summary_divides_by_the_linear_solve():
    reports = [SimpleNamespace(info={"picard_iterations": 3, "picard_converged": True},
                               timings={"stokes": 0.2, "transfers": 0.05, "advection": 9.0}),
               SimpleNamespace(info={"picard_iterations": 2, "picard_converged": False},
                               timings={"stokes": 0.1, "transfers": 0.05})]
    solves, seconds, converged = step_cost(reports)
    assert solves == 5 and seconds == pytest.approx(0.4) and converged is False
    summary = cost_summary([5, 1, 3], [0.4, 0.1, 0.2], 0.1)
    assert summary["solves_per_step_median"] == 3.0 and summary["solves_per_step_mean"] == 3.0
    assert summary["linear_solve_equivalents_median"] == pytest.approx(2.0)
    assert summary["linear_solve_equivalents_mean"] == pytest.approx(7.0 / 3.0)
    assert summary["linear_solve_ms"] == pytest.approx(100.0)


def test_linear_solve_seconds_leaves_the_model_as_it_was():
    model, geo = _taper_model(10.0, 2, 1.0)
    dt = 0.5 * geo["dx"] / 2.5e-2 * 3600.0
    model.step(dt)
    before = {k: np.array(v, copy=True) for k, v in model.state.fields.items() if isinstance(v, np.ndarray)}
    counts = dict(model.stokes._workspace.counts)
    seconds = linear_solve_seconds(model, dt)
    assert seconds > 0
    assert model.stokes._workspace.counts == counts  # the timed solves have their own solver state
    for k, v in before.items():
        np.testing.assert_array_equal(model.state.fields[k], v, err_msg=k)
