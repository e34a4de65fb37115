"""critical_taper: Dahlen's critical taper by root finding, the slope measurement, and a short sandbox run."""

import math

import numpy as np
import pytest

from litholab.verify.taper import (
    SAND,
    TAPER,
    critical_taper,
    critical_taper_angle,
    run_taper,
    surface_profile,
    surface_slope,
)


def _dahlen_residual(alpha, phi, phi_b, beta=0.0):
    """alpha + beta - psi_b + psi_0 (radians) written out independently of the module."""
    psi_b = 0.5 * math.asin(math.sin(phi_b) / math.sin(phi)) - 0.5 * phi_b
    psi_0 = 0.5 * math.asin(math.sin(alpha) / math.sin(phi)) - 0.5 * alpha
    return alpha + beta - psi_b + psi_0


@pytest.mark.parametrize("phi_b, expected", [(10.0, 3.44), (20.0, 7.67)])
def test_critical_taper_angle_gives_dahlens_numbers(phi_b, expected):
    alpha = critical_taper_angle(30.0, phi_b)
    assert abs(alpha - expected) < 0.005
    assert abs(_dahlen_residual(math.radians(alpha), math.radians(30.0), math.radians(phi_b))) < 1e-12


def test_critical_taper_angle_limits_and_trends():
    # a frictionless base carries no shear: the critical wedge is flat
    assert abs(critical_taper_angle(30.0, 0.0)) < 1e-12
    slopes = [critical_taper_angle(30.0, b) for b in (5.0, 10.0, 15.0, 20.0, 25.0, 30.0)]
    assert all(a < b for a, b in zip(slopes, slopes[1:])) and slopes[-1] < 30.0
    # a base dipping towards the backstop lowers the critical surface slope, and the root solves the equation
    alpha = critical_taper_angle(30.0, 20.0, beta_deg=2.0)
    assert alpha < critical_taper_angle(30.0, 20.0)
    assert abs(_dahlen_residual(math.radians(alpha), math.radians(30.0), math.radians(20.0), math.radians(2.0))) < 1e-12


@pytest.mark.parametrize("args, message", [((0.0, 0.0), "phi_deg must be in (0, 90)"),
                                           ((90.0, 10.0), "phi_deg must be in (0, 90)"),
                                           ((30.0, -1.0), "phi_b_deg must be in [0, phi_deg=30.0]"),
                                           ((30.0, 31.0), "phi_b_deg must be in [0, phi_deg=30.0]")])
def test_critical_taper_angle_rejects_bad_angles(args, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)").replace("[", r"\[")):
        critical_taper_angle(*args)


def test_surface_slope_recovers_a_synthetic_wedge():
    # a flat foreland at 1 cm, a 6 deg wedge from x = 0.10 m to the backstop at 0.30 m, columns of 2 mm
    x = np.arange(0.001, 0.40, 0.002)
    toe, front, h0 = 0.10, 0.30, 0.01
    h = np.where(x < toe, h0, h0 + (x - toe) * math.tan(math.radians(6.0)))
    h = np.where(x < front, h, 0.0)   # the backstop holds no sand
    m = surface_slope(x, h, front, h0, threshold=1e-3, window=(0.2, 0.8))
    assert abs(m["slope_deg"] - 6.0) < 1e-9 and m["rms_m"] < 1e-12
    # the toe is the last column within the threshold: 1e-3 m of rise at 6 deg is 9.5 mm from the true toe
    assert toe - 0.002 <= m["toe_m"] <= toe + 1e-3 / math.tan(math.radians(6.0)) + 0.002
    assert m["window_m"][0] > m["toe_m"] and m["window_m"][1] < front and m["columns"] > 50


@pytest.fixture(scope="module")
def short_runs():
    """Coarse sandboxes (4 cells per sand thickness) shortened by two sand thicknesses, a weak and a strong base."""
    return {phi_b: run_taper(phi_b, 4, 2.0, samples=(1.0, 2.0)) for phi_b in (5.0, 20.0)}


def test_short_sandbox_run_builds_a_wedge_and_conserves_rock(short_runs):
    p = TAPER
    hs, v = p["sand_thickness"], p["velocity"]
    for out in short_runs.values():
        model, geo, m = out["model"], out["geometry"], out["measurement"]
        x, h = surface_profile(model)
        initial = hs
        front = geo["block_front"] - v * model.time
        # the foreland far from the backstop is undisturbed, the surface at the backstop has risen
        assert abs(np.median(h[x < 0.25 * front]) - initial) < 0.05 * hs
        assert h[(x < front - geo["dx"]) & (x > front - 3 * geo["dx"])].min() > initial + 0.2 * hs
        assert 0.0 < m["slope_deg"] < p["friction_angle"] and m["wedge_length_m"] > hs
        # sand area is kept: the initial layer in front of the block
        _, sand = surface_profile(model, (SAND,))
        assert abs(sand.sum() * geo["dx"] / (initial * geo["block_front"]) - 1.0) < 0.02
        # the frictional base: the sand sticks far ahead of the toe and slides with the block at the backstop
        slip = 1.5 * model.state.fields["vx"][0] - 0.5 * model.state.fields["vx"][1]
        xv = model.grid.x_nodes
        ahead = np.abs(slip[xv < 0.25 * front])
        assert np.median(ahead) < 1e-3 * v and ahead.max() < 0.02 * v
        assert np.all(np.abs(slip[(xv > front - 2 * geo["dx"]) & (xv < front)] + v) < 0.1 * v)
        assert out["steps"] > 0 and 1.0 <= out["picard_mean_iterations"] <= p["max_picard"]
        assert 0.0 <= out["picard_converged_fraction"] <= 1.0
        assert [s["shortening_per_thickness"] for s in out["history"]] == [1.0, 2.0]


def test_weaker_base_gives_a_lower_and_longer_wedge(short_runs):
    """Critical taper theory's trend: the same shortening over a weaker base makes a flatter, longer wedge."""
    weak, strong = short_runs[5.0]["measurement"], short_runs[20.0]["measurement"]
    assert weak["slope_deg"] < strong["slope_deg"]
    assert weak["wedge_length_m"] > strong["wedge_length_m"]


@pytest.mark.slow
def test_critical_taper_quick_records():
    records = critical_taper(True)
    assert [r.method for r in records] == ["drucker-prager/phi_b=10", "drucker-prager/phi_b=20"]
    for r, expected in zip(records, (3.44, 7.67)):
        assert r.metric == "slope_error_deg" and abs(r.reference - expected) < 0.005
        assert r.error <= 1.5                               # the acceptance at the quick resolution
        assert r.error == pytest.approx(abs(r.value - r.reference)) and r.wall_s > 0
        assert r.extra["wedge_below_block_top"] and r.extra["fit_columns"] >= 5
        assert len(r.extra["slope_vs_shortening"]) == 10
        assert 0.0 < r.value < TAPER["friction_angle"]
