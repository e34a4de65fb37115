"""nonlinear_methods: every nonlinear Stokes method keeps the wedges' outcome; each record carries its cost."""

from __future__ import annotations

import pytest

from litholab.model.flow import NONLINEAR_METHODS
from litholab.verify.nonlinear_methods import nonlinear_methods
from litholab.verify.plasticity import CASES


def test_case_is_registered():
    assert CASES["nonlinear_methods"] is nonlinear_methods


@pytest.mark.slow
def test_every_method_keeps_the_taper_and_the_thrust_sequence():
    records = {r.method: r for r in nonlinear_methods(True)}
    assert set(records) == {f"{case}/{m}" for case in ("critical_taper", "thrust_sequence") for m in NONLINEAR_METHODS}
    for label, (solver, acceleration) in NONLINEAR_METHODS.items():
        taper, belt = records[f"critical_taper/{label}"], records[f"thrust_sequence/{label}"]
        assert taper.error <= 1.5                          # critical_taper's acceptance at the quick resolution
        assert belt.value >= belt.reference and belt.error == 0  # thrust_sequence's: two thrusts, in sequence
        xs = belt.extra["thrust_x_m"]
        assert all(b > a for a, b in zip(xs, xs[1:]))
        for r in (taper, belt):
            e = r.extra
            assert (e["nonlinear_solver"], e["picard_acceleration"]) == (solver, acceleration)
            assert e["solves_per_step_median"] >= 1.0 and e["solves_per_step_mean"] >= 1.0
            assert e["linear_solve_ms"] > 0 and e["linear_solve_equivalents_median"] > 0
            assert 0.9 <= e["converged_fraction"] <= 1.0
