"""The ``coupled_budget`` case: a running orogen's erosion, cover and deposition against the markers."""

import pytest

from litholab.verify import section_budget


@pytest.fixture(scope="module")
def records():
    return section_budget.coupled_budget(True)


def _pick(records, name, per_cell, time_yr):
    (r,) = [r for r in records if r.method.endswith(f"/{name}") and r.resolution == [per_cell]
            and r.extra["time_yr"] == time_yr]
    return r


def test_the_erosion_of_a_running_orogen_is_the_markers_rock_to_air(records):
    """Issue 22: within 1 % at 16 markers per cell after 2 Myr and closer at 36. After 0.25 Myr the range
    has lost less than a marker spacing (~490 m) in most columns, so fewer markers converted than rock
    eroded (issue 22 asks 5 %; open): the shortfall falls with more markers."""
    end = section_budget.BUDGET["quick_yr"]
    early = section_budget.BUDGET["early_yr"]
    r16, r36 = _pick(records, "erosion", 16, end), _pick(records, "erosion", 36, end)
    assert r16.reference > 5.0e7                        # tens of km^2 eroded: the range is running
    assert r16.error < 0.01 and r36.error < r16.error
    e16, e36 = _pick(records, "erosion", 16, early), _pick(records, "erosion", 36, early)
    assert e16.value < e16.reference and e36.error < e16.error


def test_the_cover_and_the_deposit_are_recorded_against_the_sediment_markers(records):
    """The cover is tens of metres on the flanks, less than one marker spacing: recorded, and a cover
    and a deposit exist; how close the markers come is benchmarks/README's open number (issue 22)."""
    end = section_budget.BUDGET["quick_yr"]
    for per_cell in (16, 36):
        cover, deposit = _pick(records, "cover", per_cell, end), _pick(records, "deposition", per_cell, end)
        assert cover.reference > 1.0e6 and deposit.reference > 1.0e6       # > 1 km^2 of sediment
        assert cover.value > 0.0 and deposit.value > 0.0
        assert cover.extra["rock_to_sediment"] > 0.0                         # bedrock eroded under the cover
