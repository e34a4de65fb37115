"""The coupled benchmark's records: shared format, both timings and their ratios (no wall-clock assertions)."""

import numba
import pytest

from litholab.bench import available
from litholab.bench.coupled import BENCHES, MULTIRATE_TIMESTEP


def test_step_benchmark_reports_both_timings_and_their_ratio():
    assert "coupled" in available() and set(BENCHES) == {"step"}
    records = {r.name: r for r in BENCHES["step"](quick=True)}
    tag = f"thermal_timestep={MULTIRATE_TIMESTEP / 1e3:g}kyr"
    pool = numba.config.NUMBA_NUM_THREADS
    variants = ["", f"/{tag}"] + ([f"/threads={pool}"] if pool > 1 else [])   # each in its own coupled run
    columns = records["step/lithosphere_columns"]
    eroders = records["step/flow+fastscape+diffuser"]
    assert eroders.value == pytest.approx(columns.extra["eroders_ms"])   # the default run's eroders
    for r in [eroders] + [records[f"step/lithosphere_columns{v}"] for v in variants]:
        assert r.unit == "ms" and r.size == [100, 100] and r.value > 0
        assert r.extra["statistic"] == "mean" and r.extra["levels"] == 100 and r.extra["columns"] == 98 * 98
    for v in variants:   # every ratio against the eroders of its own run
        timed, ratio = records[f"step/lithosphere_columns{v}"], records[f"step/lithosphere_over_eroders{v}"]
        assert ratio.unit == "ratio" and ratio.value == pytest.approx(timed.value / timed.extra["eroders_ms"])
    assert columns.extra["threads"] == 1
    if pool > 1:
        assert records[f"step/lithosphere_columns/threads={pool}"].extra["threads"] == pool
    assert all(set(r.to_json()) == {"group", "name", "value", "unit", "size", "extra"} for r in records.values())
