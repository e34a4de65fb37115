"""The ``litholab verify stokes --quick`` acceptance points (slow: about a minute)."""

import json

import numpy as np
import pytest

from litholab import verify

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def records(tmp_path_factory):
    recs = verify.run(["stokes"], quick=True, echo=None)
    path = verify.write_json(recs, tmp_path_factory.mktemp("verify") / "v.json")
    return json.loads(path.read_text())


def by_case(records, case):
    return [r for r in records if r["case"] == case]


def test_all_seven_cases(records):
    assert {r["case"] for r in records} >= {"solcx", "solkz", "sinking_block", "rayleigh_taylor",
                                            "topography_relaxation", "drunken_sailor", "stiffness_sweep"}


def test_rayleigh_taylor_first_vrms_peak(records):
    """Markers through the overturn: van Keken's first peak 3.0916e-3 at t = 208.99."""
    recs = by_case(records, "rayleigh_taylor_evolution")
    assert recs
    for r in recs:
        assert abs(r["value"] - 3.0916e-3) <= 0.03 * 3.0916e-3
        assert abs(r["extra"]["t_peak"] - 208.99) <= 0.05 * 208.99
        # a default Model's population control takes the run through the overturn, to half the peak vrms
        assert r["extra"]["population_control"] == "default" and r["extra"]["injected"] > 0
        assert r["extra"]["vrms_end"] <= 0.5 * r["value"] and r["extra"]["t_end"] > 1.4 * 208.99


def test_solcx_orders(records):
    nodal = [r for r in by_case(records, "solcx") if r["method"] == "nodal" and r["metric"] == "L1_velocity"]
    orders = [r["order"] for r in nodal if r["order"] is not None]
    assert len(nodal) >= 3 and len(orders) >= 2
    assert all(0.8 <= o <= 2.2 for o in orders)
    methods = {r["method"] for r in by_case(records, "solcx")}
    assert {"markers/arithmetic", "markers/geometric", "markers/harmonic"} <= methods


def test_solkz_second_order(records):
    orders = [r["order"] for r in by_case(records, "solkz") if r["metric"] == "L1_velocity" and r["order"]]
    assert all(1.8 <= o <= 2.2 for o in orders)


def test_rayleigh_taylor_growth_rate(records):
    for r in by_case(records, "rayleigh_taylor"):
        assert r["metric"] == "growth_rate" and r["reference"] == 0.0109402
        assert abs(r["value"] - r["reference"]) <= 0.03 * r["reference"]


def test_topography_relaxation_time(records):
    recs = by_case(records, "topography_relaxation")
    assert any(r["method"].startswith("markers/") for r in recs)
    for r in recs:
        assert r["metric"] == "relaxation_time_kyr"
        assert abs(r["value"] - 14.825) <= 0.05 * 14.825
        assert r["extra"]["C"] < 1e-2 and r["extra"]["sticky_air_thickness_km"] > 0


def test_drunken_sailor_stability(records):
    runs = {(r["method"], r["extra"]["dt_yr"]): r["extra"]["stable"] for r in by_case(records, "drunken_sailor")}
    assert runs == {("none", 10e3): False, ("fssa", 10e3): True, ("none", 2.5e3): True}


def test_stiffness_sweep_residuals(records):
    recs = by_case(records, "stiffness_sweep")
    contrasts = {r["extra"]["contrast"] for r in recs}
    assert contrasts == {10.0**e for e in range(11)}
    assert all(r["extra"]["relative_residual"] is not None and r["extra"]["relative_residual"] <= 1e-8
               for r in recs)


def test_sinking_block_plateaus_for_stiff_blocks(records):
    recs = sorted(by_case(records, "sinking_block"), key=lambda r: r["extra"]["viscosity_ratio"])
    v = np.array([abs(r["value"]) for r in recs])
    assert np.all(np.diff(v) <= 1e-12 * v.max())  # stiffer block, slower (or equal) sinking
    stiff = v[[r["extra"]["viscosity_ratio"] >= 1e4 for r in recs]]
    assert np.ptp(stiff) < 1e-3 * stiff.mean()
