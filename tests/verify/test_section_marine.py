"""The ``submarine_diffusion`` case: Landlab's marine diffusion left as it is, and the water load of an Airy basin."""

import pytest

from litholab.verify import section_marine


@pytest.fixture(scope="module")
def records():
    return {r.method: r for r in section_marine.submarine_diffusion(True)}


def test_the_section_does_not_change_the_submarine_diffusion(records):
    r = records["spreading"]
    assert r.extra["largest_change_m"] > 1.0                  # the wedge spread
    assert r.value < 1e-9                                     # as SimpleSubmarineDiffuser alone spreads it


def test_the_water_loads_an_airy_basin_by_rho_w_over_rho_m_minus_rho_w(records):
    """Issue 22: the water-filled basin is deeper than the air-filled one of the same crust by
    rho_w / (rho_m - rho_w) of it, within 2 %; each basin stands at its own Airy depth."""
    r = records["water_load"]
    assert r.extra["water_extra_expected"] == pytest.approx(1025.0 / (3300.0 - 1025.0))
    assert abs(r.extra["water_extra"] / r.extra["water_extra_expected"] - 1.0) < 0.02
    assert r.extra["relative_error"] < 0.02
    for basin in ("air_basin", "water_basin"):
        assert r.extra[basin]["relative_error"] < 0.02
        assert r.extra[basin]["elevation_m"] < 0.0             # still a basin
