"""``litholab bench section`` on a tiny section: the records have the benchmark format (no timing asserted)."""

from __future__ import annotations

from litholab.bench import GROUPS, section


def test_section_group_is_registered():
    assert GROUPS["section"] == "litholab.bench.section"
    assert "step" in section.BENCHES


def test_step_times_on_a_tiny_section():
    t = section.step_times(16, 8, steps=2, dt=20.0e3)
    assert len(t["eroders"]) == len(t["section"]) == 2
    assert set(section.PHASES) <= set(t)
    # the split is part of the section's time
    for i in range(2):
        assert sum(t[p][i] for p in section.PHASES) <= t["section"][i] * (1 + 1e-9)
    assert t["markers"] > 0


def test_records_have_the_benchmark_format(monkeypatch):
    real = section.step_times
    monkeypatch.setattr(section, "step_times", lambda columns, rows, **kw: real(16, 8, steps=2, dt=20.0e3))
    records = section.step(quick=True)
    names = [r.name for r in records]
    assert names[:2] == ["step/eroders", "step/section"]
    assert [f"step/section/{p}" for p in section.PHASES] == names[2:-1]
    ratio = records[-1]
    assert ratio.unit == "ratio" and ratio.name == "step/section_over_eroders"
    assert abs(ratio.value - ratio.extra["section_ms"] / ratio.extra["eroders_ms"]) < 1e-9 * ratio.value
    for r in records:
        assert r.group == "section" and r.extra["statistic"] == "median" and r.extra["warmup"] == 1
        assert set(r.to_json()) == {"group", "name", "value", "unit", "size", "extra"}
