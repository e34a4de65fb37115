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


def test_viscoplastic_records_each_method_beside_the_linear_step(monkeypatch):
    """The visco-plastic bench: the orogen's laws iterate (more than one solve a step), the linear run does not."""
    from litholab.model.flow import NONLINEAR_METHODS

    real = section.SectionRun
    monkeypatch.setattr(section, "SectionRun", lambda columns, rows, dt, **kw: real(24, 10, 20.0e3, **kw))
    records = {r.name: r for r in section.viscoplastic(quick=True)}
    methods = list(NONLINEAR_METHODS)
    for kind in ("linear", *(f"viscoplastic/{m}" for m in methods)):
        for phase in ("section", "section/transfers", "section/stokes", "section/heat"):
            assert records[f"{kind}/{phase}"].unit == "ms" and records[f"{kind}/{phase}"].value > 0
        ratio = records[f"{kind}/heat_over_stokes"]
        assert ratio.value == records[f"{kind}/section/heat"].value / records[f"{kind}/section/stokes"].value
    linear = records["linear/section"]
    # one Stokes solve per model step without nonlinear laws
    assert linear.extra["solves_per_step"] == linear.extra["substeps_per_step"]
    for m in methods:
        run = records[f"viscoplastic/{m}/section"]
        assert sum(run.extra["solves_per_step"]) > sum(linear.extra["solves_per_step"])
        r = records[f"viscoplastic/{m}/nonlinear_over_linear"]
        assert r.unit == "ratio" and abs(r.value - r.extra["viscoplastic_ms"] / r.extra["linear_ms"]) < 1e-9 * r.value
        assert r.extra["layers"] == ["upper_crust", "mafic_lower_crust"]
