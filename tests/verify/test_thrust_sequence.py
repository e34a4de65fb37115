"""The ``thrust_sequence`` case: thrusts found as localised strain-rate bands, their sequence and the wedge slope.

The fast tests check the measuring functions on synthetic fields whose
answer is known (two dipping bands of known position and dip over a uniform
background); the slow one runs the fold-and-thrust belt itself.
"""

from __future__ import annotations

import numpy as np
import pytest

from litholab.verify import select
from litholab.verify.thrust_sequence import (
    THRUST_SEQUENCE,
    find_thrusts,
    frontal_thrust,
    thrust_sequence,
    thrust_sequence_case,
    wedge_slope,
)

X = np.arange(0.0, 60.0e3 + 1.0, 250.0)
DEPTH = np.arange(-2.0e3, 6.0e3 + 1.0, 125.0)


def band_field(bands, background=1e-16, peak=1e-13, half_width=300.0):
    """Strain rate (1/s) on (DEPTH, X) of straight bands ``[(x at depth 0 m, dip deg), ...]`` over a background.

    A band dipping ``dip`` towards x = 0 passes x0 at depth 0 and x0 - z / tan(dip) at depth z.
    """
    Xg, Zg = np.meshgrid(X, DEPTH)
    eps = np.full(Xg.shape, background)
    for x0, dip in bands:
        centre = x0 - Zg / np.tan(np.radians(dip))
        eps = eps + peak * np.exp(-(((Xg - centre) * np.sin(np.radians(dip))) / half_width) ** 2)
    return eps


def test_two_known_bands_are_found_with_their_position_and_dip():
    eps = band_field([(20.0e3, 30.0), (40.0e3, 45.0)])
    line = 3.0e3
    found = find_thrusts(X, DEPTH, eps, line_depth=line)
    assert len(found) == 2
    expected_x = [20.0e3 - line / np.tan(np.radians(30.0)), 40.0e3 - line / np.tan(np.radians(45.0))]
    np.testing.assert_allclose([t["x"] for t in found], expected_x, atol=X[1] - X[0])     # within one node
    # the dip from the sub-node peaks on the lines 0.5 km above and below
    np.testing.assert_allclose([t["dip"] for t in found], [30.0, 45.0], atol=1.5)
    assert all(t["width"] < 3.0e3 for t in found)
    assert frontal_thrust(found) == max(t["x"] for t in found)


def test_a_backthrust_has_negative_dip_and_a_line_following_the_surface_works():
    Xg, Zg = np.meshgrid(X, DEPTH)
    eps = 1e-16 + 1e-13 * np.exp(-(((Xg - (30.0e3 + Zg / np.tan(np.radians(40.0)))) * np.sin(np.radians(40.0)))
                                   / 300.0) ** 2)
    line = np.full(X.size, 2.0e3) + 1.0e-2 * X          # a line deepening towards the foreland
    (t,) = find_thrusts(X, DEPTH, eps, line_depth=line)
    assert t["dip"] == pytest.approx(-40.0, abs=1.5)


def test_distributed_shortening_and_flats_are_not_thrusts():
    """A broad zone of high strain rate (wider than max_width) is not a thrust; nor is a uniform field."""
    Xg, _ = np.meshgrid(X, DEPTH)
    broad = 1e-16 + 1e-14 * np.exp(-((Xg - 30.0e3) / 15.0e3) ** 2)
    assert find_thrusts(X, DEPTH, broad, line_depth=2.0e3, max_width=6.0e3) == []
    assert find_thrusts(X, DEPTH, np.full(Xg.shape, 1e-15), line_depth=2.0e3) == []
    # a peak of only a few times the median is not localised
    weak = band_field([(30.0e3, 30.0)], peak=3e-16)
    assert find_thrusts(X, DEPTH, weak, line_depth=2.0e3) == []


def test_a_new_thrust_is_a_forward_jump_of_the_front():
    seq = thrust_sequence([15e3, 16e3, np.nan, 28e3, 27e3, 40e3], [2.5e3, 5e3, 7.5e3, 10e3, 12.5e3, 15e3],
                          min_separation=2.0e3)
    assert [t["x"] for t in seq] == [15e3, 28e3, 40e3]
    assert [t["shortening"] for t in seq] == [2.5e3, 10e3, 15e3]
    # a front that stays (or steps back towards the wall) makes no new thrust
    assert len(thrust_sequence([30e3, 29e3, 31e3], [1e3, 2e3, 3e3], min_separation=2.0e3)) == 1


def test_wedge_slope_of_a_linear_taper():
    x = np.linspace(0.0, 100.0e3, 201)
    h = np.where(x < 50.0e3, 50.0e3 * np.tan(np.radians(3.0)) - x * np.tan(np.radians(3.0)), 0.0)
    assert wedge_slope(x, h, 50.0e3) == pytest.approx(3.0, rel=1e-6)
    assert np.isnan(wedge_slope(x, h, np.nan))


@pytest.mark.parametrize("kwargs, match", [
    (dict(line_depth=2.0e3, peak_factor=1.0), r"peak_factor must be > 1"),
    (dict(line_depth=2.0e3, max_width=0.0), r"max_width must be > 0 m"),
    (dict(line_depth=2.0e3, dip_offset=-1.0), r"dip_offset must be > 0 m"),
    (dict(line_depth=9.0e3), r"line_depth must lie within the section's depths"),
])
def test_bad_input_is_refused_naming_the_parameter(kwargs, match):
    eps = band_field([(20.0e3, 30.0)])
    with pytest.raises(ValueError, match=match):
        find_thrusts(X, DEPTH, eps, **kwargs)
    with pytest.raises(ValueError, match=r"strain_rate must have shape"):
        find_thrusts(X, DEPTH, eps[:, :-1], line_depth=2.0e3)
    with pytest.raises(ValueError, match=r"min_separation must be > 0 m"):
        thrust_sequence([1.0], [1.0], min_separation=0.0)


def test_the_case_is_registered_in_the_plasticity_group():
    chosen = select(["thrust_sequence"])
    assert [(g, c) for g, c, _ in chosen] == [("plasticity", "thrust_sequence")]
    assert THRUST_SEQUENCE["quick"]["duration"] < THRUST_SEQUENCE["full"]["duration"]


@pytest.mark.slow
def test_the_belt_grows_by_thrusts_in_sequence_towards_the_foreland():
    records = thrust_sequence_case(quick=True)
    main = next(r for r in records if r.metric == "thrusts_in_sequence")
    assert main.value >= 2 and main.error == 0
    xs = main.extra["thrust_x_m"]
    assert np.all(np.diff(xs) > 0)                          # each thrust further from the wall than the last
    assert np.all(np.diff(main.extra["formed_at_shortening_m"]) > 0)
    slopes = [r.value for r in records if r.metric == "surface_slope_deg"]
    assert slopes and all(0.5 < s < 15.0 for s in slopes)    # a tapered wedge, falling towards the foreland
    assert all(r.wall_s > 0 for r in records)
