"""The coupled benchmark's records: shared format, both timings and their ratios (no wall-clock assertions)."""

import numba
import pytest

from litholab.bench import available
from litholab.bench.coupled import BENCHES, MULTIRATE_TIMESTEP


def test_step_benchmark_reports_both_timings_and_their_ratio():
    assert "coupled" in available() and set(BENCHES) == {"step"}
    records = {r.name: r for r in BENCHES["step"](quick=True)}
    tag = f"thermal_timestep={MULTIRATE_TIMESTEP / 1e3:g}kyr"
    columns, multi = records["step/lithosphere_columns"], records[f"step/lithosphere_columns/{tag}"]
    eroders = records["step/flow+fastscape+diffuser"]
    for r in (columns, multi, eroders):
        assert r.unit == "ms" and r.size == [100, 100] and r.value > 0
        assert r.extra["statistic"] == "mean" and r.extra["levels"] == 100 and r.extra["columns"] == 98 * 98
    ratio = records["step/lithosphere_over_eroders"]
    assert ratio.unit == "ratio" and ratio.value == pytest.approx(columns.value / eroders.value)
    assert records[f"step/lithosphere_over_eroders/{tag}"].value == pytest.approx(multi.value / eroders.value)
    pool = numba.config.NUMBA_NUM_THREADS
    if pool > 1:   # the same columns on numba's whole pool, and its ratio
        threaded = records[f"step/lithosphere_columns/threads={pool}"]
        assert threaded.unit == "ms" and threaded.value > 0 and threaded.extra["threads"] == pool
        assert records[f"step/lithosphere_over_eroders/threads={pool}"].value == pytest.approx(
            threaded.value / eroders.value)
    assert columns.extra["threads"] == 1
    assert all(set(r.to_json()) == {"group", "name", "value", "unit", "size", "extra"} for r in records.values())
