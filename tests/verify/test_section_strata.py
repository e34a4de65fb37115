"""The ``deposition_age`` case: sediment deposited at a constant rate keeps the time it was deposited."""

import pytest

from litholab.verify import section_strata


def test_every_sediment_marker_is_dated_within_one_step_of_the_constant_rate():
    """A marker at elevation y was deposited at y / R; it records the start of the step that buried it:
    between 0 and 1 step earlier, never later. The recorded times form a staircase of ``steps`` treads, so
    their regression slope against elevation is 1 / R within 1 / steps."""
    info = section_strata._deposition_run(16)
    p = section_strata.STRATA
    assert info["sediment_markers"] > 100
    assert 0.0 <= info["min_lag_steps"] and info["max_age_error_steps"] <= 1.0
    assert info["slope_relative"] < 1.0 / p["steps"]


def test_records_have_the_shared_format():
    records = section_strata.deposition_age(True)
    assert [list(r.resolution) for r in records] == [[16], [36]]
    for r in records:
        assert r.group == "section" and r.metric == "max_age_error_steps" and r.reference == 1.0
        assert r.error == pytest.approx(max(0.0, r.value - 1.0)) and r.wall_s > 0
