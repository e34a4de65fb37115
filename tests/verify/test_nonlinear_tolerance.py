"""nonlinear_tolerance: the discretisation error falls with the cell size; the tolerance bounds the nonlinear error."""

from __future__ import annotations

import pytest

from litholab.model.flow import NONLINEAR_METHODS
from litholab.verify.nonlinear_tolerance import RULE_FRACTION, TOLERANCES, nonlinear_tolerance
from litholab.verify.plasticity import CASES


def test_case_is_registered():
    assert CASES["nonlinear_tolerance"] is nonlinear_tolerance


@pytest.mark.slow
def test_rule_on_spiegelmans_first_case():
    records = nonlinear_tolerance(True)
    ladder = [r for r in records if r.method == "discretisation"]
    errors = [r.value for r in ladder]
    assert [r.resolution[0] for r in ladder] == [48, 96, 192]
    assert errors[0] > errors[1] > errors[2] > 0                  # converges under refinement
    by = {r.method: r for r in records}
    for method in NONLINEAR_METHODS:
        errors_at = [by[f"{method}/tolerance={t:g}"].value for t in TOLERANCES]
        # a tighter tolerance never leaves a larger error, and the velocity-change criterion bounds it
        assert all(b <= a * (1 + 1e-9) for a, b in zip(errors_at, errors_at[1:]))
        assert all(e <= t for e, t in zip(errors_at, TOLERANCES))
        rule = by[f"{method}/rule"]
        allowed = RULE_FRACTION * rule.extra["discretisation_error"]
        assert rule.value is not None and by[f"{method}/tolerance={rule.value:g}"].value <= allowed
        assert by[f"{method}/tolerance={TOLERANCES[0]:g}"].extra["within_rule"] is False
    # Newton's error at a tolerance is far below Picard's (quadratic convergence)
    assert by["newton/tolerance=0.001"].value < 1e-2 * by["picard/tolerance=0.001"].value
