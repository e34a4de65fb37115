"""The ``coupled_budget`` case: a running orogen's erosion, cover and deposition against the markers."""

import pytest

from litholab.verify import section_budget


@pytest.fixture(scope="module")
def records():
    return section_budget.coupled_budget(True)


def _pick(records, name, per_cell, time_yr, seed=0):
    (r,) = [r for r in records if r.method.endswith(f"/{name}") and r.resolution == [per_cell]
            and r.extra["time_yr"] == time_yr and r.extra.get("seed", seed) == seed]
    return r


def test_the_erosion_of_a_running_orogen_is_the_markers_rock_to_air(records):
    """Over three marker seeds the markers' rock -> air after 2 Myr matches Landlab's erosion without a bias
    beyond the seeds' scatter (the mean within two standard errors of zero) at 16 and 36 markers per cell;
    issue 22's 1 % per run is not met (the per-seed scatter is in benchmarks/README.md). After 0.25 Myr the
    range has lost less than a marker spacing in most columns, so fewer markers converted than rock eroded
    in every seed (issue 22 asks 5 %; open)."""
    end = section_budget.BUDGET["quick_yr"]
    early = section_budget.BUDGET["early_yr"]
    for per_cell in (16, 36):
        assert _pick(records, "erosion", per_cell, end).reference > 5.0e7   # tens of km^2 eroded: a running range
        mean = _pick(records, "erosion/mean_over_seeds", per_cell, end)
        assert len(mean.extra["per_seed"]) == 3
        assert abs(mean.value) <= 2.0 * mean.extra["standard_error"]
    for seed in section_budget.BUDGET["seeds"]:
        e16, e36 = _pick(records, "erosion", 16, early, seed), _pick(records, "erosion", 36, early, seed)
        assert e16.value < e16.reference and e36.value < e36.reference
    for per_cell in (16, 36):
        assert _pick(records, "erosion/mean_over_seeds", per_cell, early).value < 0.0


def test_the_cover_and_the_deposit_are_recorded_against_the_sediment_markers(records):
    """The cover is tens of metres on the flanks, less than one marker spacing: recorded, and a cover
    and a deposit exist; how close the markers come is benchmarks/README's open number (issue 22)."""
    end = section_budget.BUDGET["quick_yr"]
    for per_cell, seed in ((16, 0), (36, 0), (16, 2)):
        cover, deposit = _pick(records, "cover", per_cell, end, seed), _pick(records, "deposition", per_cell, end, seed)
        assert cover.reference > 1.0e6 and deposit.reference > 1.0e6       # > 1 km^2 of sediment
        assert cover.value > 0.0 and deposit.value > 0.0
        assert cover.extra["rock_to_sediment"] > 0.0                         # bedrock eroded under the cover
