"""The ``radiogenic_geotherm`` verification case (litholab.verify.section_geotherm) at its quick size."""

import numpy as np
import pytest

from litholab.verify import section_geotherm


def test_the_case_is_named():
    assert set(section_geotherm.CASES) == {"radiogenic_geotherm"}


def test_held_geotherm_converges_and_its_surface_heat_flow_is_within_1_percent():
    runs = [section_geotherm._hold_run(rows) for rows in (24, 48, 96)]
    coarse, fine, finest = runs
    assert fine["h"] == 2500.0
    # first order: the face conductivities of the heat solver at the conductivity jumps (module notes);
    # the markers sample those jumps, so one pair of resolutions is noisy: the least-squares order of three
    h = np.log([r["h"] for r in runs])
    for key in ("error", "steady_error"):
        assert np.polyfit(h, np.log([r[key] for r in runs]), 1)[0] > 0.8, [r[key] for r in runs]
        assert finest[key] < fine[key] < coarse[key]
    assert fine["q3_rel"] < 0.01                               # the second-order surface heat flow at dy = 2.5 km
    # the one-row difference it replaced is off by about H dy / 2 (2.5 mW/m^2 of 73.8 at 2 uW/m^3)
    assert fine["q2_rel"] == pytest.approx(2e-6 * fine["h"] / 2 / fine["qs"], rel=0.5)
    again = section_geotherm._hold_run(24)
    assert again == coarse                                      # seeded markers, direct solves: reproducible


def test_kink_drift_below_the_lithosphere_matches_the_heat_kernel():
    info = section_geotherm._drift_run()
    assert info["time_myr"] == 10.0
    assert info["reference"] > 50.0                             # K: the kink at L cools markedly in 10 Myr
    assert info["error"] < 0.05 * info["reference"]
    assert info["lithosphere_drift_K"] < 0.05 * info["reference"]
    assert info["drift"] == pytest.approx(info["reference"], rel=0.05)


def test_kink_drift_at_the_kink_and_far_from_it():
    t, kappa = 3.15e14, 1e-6
    change = section_geotherm.kink_drift([120e3, 0.0, 400e3], t, 120e3, 9e-3, 0.4e-3, kappa)
    assert change[0] == pytest.approx(-(9e-3 - 0.4e-3) * np.sqrt(kappa * t / np.pi), rel=1e-12)
    # far from the kink the change vanishes within the Gaussian tail |E|a + X| - |a|| <= s sqrt(2/pi) exp(-a^2/2s^2)
    s = np.sqrt(2 * kappa * t)
    for z, c in ((0.0, change[1]), (400e3, change[2])):
        a = z - 120e3
        assert abs(c) <= (9e-3 - 0.4e-3) / 2 * s * np.sqrt(2 / np.pi) * np.exp(-a**2 / (2 * s**2))
