"""The ``load_below_spacing`` and ``heat_below_spacing`` cases: records in the shared format, the tolerances met."""

import pytest

from litholab.verify import section_load
from litholab.verify.section_setups import RELAX


def test_cases_are_the_two_below_spacing_cases():
    assert set(section_load.CASES) == {"load_below_spacing", "heat_below_spacing"}


def test_amplitude_is_the_stated_fraction_of_the_marker_spacing():
    for ny in (40, 80):
        for s in section_load.AMPLITUDES:
            a = section_load.amplitude_for(s, ny)
            height = RELAX["wavelength"] + a + RELAX["air"]
            assert a / section_load.marker_spacing(height / ny) == pytest.approx(s, rel=1e-12)


def test_quick_load_records_meet_the_tolerance_and_report_error_with_wall_time():
    records = section_load.load_below_spacing(True)
    chain = [r for r in records if r.extra["surface_load"] == "chain"]
    measured = sorted({round(r.extra["amplitude_spacings"], 3) for r in chain})   # on the section's own grid
    assert measured == sorted(section_load.AMPLITUDES)
    assert any(r.extra["diffusion_rate"] == 0.0 for r in chain)          # the pure relaxation
    for r in records:
        assert r.group == "section" and r.metric == "decay_rate" and r.wall_s > 0
        assert r.error == pytest.approx(abs(r.value - r.reference), rel=1e-12)
    for r in chain:
        assert r.extra["relative_error"] <= section_load.TOLERANCE, r.method
        assert r.extra["within_tolerance"]


def test_quick_heat_records_have_the_shared_format():
    records = section_load.heat_below_spacing(True)
    assert {r.extra["surface_heat"] for r in records} == {"chain", "markers"}
    for r in records:
        assert r.group == "section" and r.metric == "surface_heat_flow_W_m2" and r.wall_s > 0
        assert r.error == pytest.approx(abs(r.value - r.reference), rel=1e-12)
