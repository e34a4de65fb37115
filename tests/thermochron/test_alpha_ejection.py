"""Alpha ejection (:mod:`litholab.thermochron.alpha_ejection`): Ft of spheres and grains, corrected ages."""

import numpy as np
import pytest

from litholab.thermochron.alpha_ejection import (
    STOPPING_DISTANCE_UM,
    alpha_production,
    corrected_age,
    ft_grain,
    ft_monte_carlo,
    ft_sphere,
)
from litholab.verify import alpha


def test_the_closed_form_matches_a_monte_carlo_of_ejection_within_half_a_percent():
    records = alpha.ft_sphere_case(True)
    assert len(records) == 2 * 4 * 3
    for r in records:
        assert r.error < 0.005, (r.method, r.resolution, r.value, r.reference)
        assert abs(r.value - r.reference) < 5 * r.extra["standard_error"]


def test_limits_of_the_sphere():
    assert float(ft_sphere(50.0, 0.0)) == 1.0                        # no range: nothing leaves
    assert float(ft_sphere(10.0, 20.0)) == 0.0 and float(ft_sphere(10.0, 25.0)) == 0.0   # S >= 2R: all leave
    small = ft_sphere(1000.0, 10.0)
    assert float(small) == pytest.approx(1.0 - 0.75 * 10.0 / 1000.0, rel=1e-6)   # large grain: 1 - 3S/4R
    assert float(ft_monte_carlo(10.0, 25.0, n=10_000)) == 0.0


def test_a_grain_weighs_its_parents_by_their_alpha_production():
    r = 60.0
    th_only = float(ft_grain("apatite", r, u_ppm=0.0, th_ppm=10.0))
    assert th_only == pytest.approx(float(ft_sphere(r, STOPPING_DISTANCE_UM["apatite"]["Th232"])))
    mixed = float(ft_grain("apatite", r, u_ppm=10.0, th_ppm=10.0))
    u_only = float(ft_grain("apatite", r, u_ppm=10.0, th_ppm=0.0))
    assert th_only < mixed < u_only                                # Th's alphas travel further than U's
    a = alpha_production(10.0, 10.0)
    assert a["U238"] > a["Th232"] > a["U235"] > 0.0 and a["Sm147"] == 0.0
    assert float(ft_grain("zircon", r, u_ppm=10.0, th_ppm=10.0)) > mixed     # shorter ranges in zircon


def test_the_corrected_age_is_the_raw_age_over_ft():
    np.testing.assert_allclose(corrected_age([7.5, 3.0], [0.75, 0.6]), [10.0, 5.0])
    assert np.isnan(corrected_age(5.0, 0.0))


@pytest.mark.parametrize("call, message", [
    (lambda: ft_sphere(0.0, 10.0), r"radius must be > 0 um, got a minimum of 0.0"),
    (lambda: ft_sphere(50.0, -1.0), r"stopping_distance must be >= 0 um"),
    (lambda: ft_grain("apatite", 60.0, u_ppm=-1.0, th_ppm=5.0), r"U must be a finite concentration >= 0 ppm, got -1.0"),
    (lambda: ft_grain("apatite", 60.0, u_ppm=0.0, th_ppm=0.0), r"all 0 ppm: the grain produces no helium"),
    (lambda: ft_grain("titanite", 60.0, u_ppm=1.0, th_ppm=1.0), r"mineral must be one of \['apatite', 'zircon'\]"),
    (lambda: corrected_age(5.0, 1.5), r"ft must lie in \[0, 1\]"),
])
def test_bad_inputs_are_refused(call, message):
    with pytest.raises(ValueError, match=message):
        call()
