"""The two coupled verification cases at small size (litholab.verify.coupled)."""

import math

import pytest

from litholab.verify.coupled import exhumation_bookkeeping, run_bookkeeping, run_steady_uplift


@pytest.fixture(scope="module")
def steady():
    return {levels: run_steady_uplift(levels) for levels in (16, 31)}


def test_steady_uplift_geotherm_matches_the_1d_column_and_the_analytic_profile(steady):
    for r in steady.values():
        assert r["peclet"] == pytest.approx(1.28, abs=0.01)
        # the landscape is in steady state: erosion = uplift at every core node
        assert r["erosion_misfit"] < 1e-9
        # coupling costs no accuracy: within a factor of two of the 1D column (observed ratio 1.000)
        assert r["coupled_error"] <= 2.0 * r["column_error"]
        assert r["coupled_error"] >= 0.5 * r["column_error"]
    # and the error is the scheme's discretisation error: second order in dz (observed 0.045 K -> 0.011 K)
    order = math.log(steady[16]["coupled_error"] / steady[31]["coupled_error"]) / math.log(2.0)
    assert order == pytest.approx(2.0, abs=0.2)
    assert steady[31]["coupled_error"] < 0.02


@pytest.mark.parametrize("transport", ["interface", "markers"])
def test_exhumation_bookkeeping_is_exact_to_round_off_with_erosion_and_deposition(transport):
    r = run_bookkeeping(transport)
    assert r["deposited_nodes"] > 0 and r["eroded_nodes"] > 0 and r["sediment_at_surface"] > 0
    assert r["max_exhumation"] > 200.0       # the 200 m cover is stripped somewhere
    assert r["error"] < 1e-9
    if transport == "interface":
        assert r["interface_depth_error"] < 1e-9


def test_bookkeeping_case_reports_in_the_shared_format():
    (rec,) = exhumation_bookkeeping(quick=True)
    d = rec.to_json()
    assert d["case"] == "exhumation_bookkeeping" and d["group"] == "coupled"
    assert d["error"] < 1e-9 and d["extra"]["interface_depth_error_m"] < 1e-9
    assert d["wall_s"] > 0
