"""The published plasticity benchmarks: shear-band angles between Coulomb and Roscoe, Spiegelman's Picard behaviour."""

import numpy as np
import pytest

from litholab.grid import StaggeredGrid
from litholab.markers import MarkerSwarm
from litholab.materials import Material, MaterialTable
from litholab.model import StokesFlow
from litholab.model.state import ModelState
from litholab.stokes import BoundaryConditions
from litholab.stokes.boundary import Side
from litholab.verify import plasticity_benchmarks as pb


@pytest.mark.parametrize("dip", [30.0, 37.5, 45.0, 52.5, 60.0])  # Coulomb ... Roscoe ... extension's Coulomb
def test_band_dip_recovers_a_synthetic_band_on_both_sides(dip):
    g = StaggeredGrid(80, 20, 40e3, 10e3)
    X, Y = g.family("basic").meshgrid()
    run = Y / np.tan(np.radians(dip))  # horizontal distance from the seed at height y
    eps = 1e-15 + 1e-13 * (np.exp(-((X - 20e3 + run) / 700.0) ** 2) + np.exp(-((X - 20e3 - run) / 700.0) ** 2))
    for side, sign in (("left", -1.0), ("right", 1.0)):
        fit = pb.band_dip(g, eps, 20e3, (2e3, 8e3), side)
        assert abs(fit["dip_deg"] - dip) < 0.2
        assert abs(fit["x_at_base"] - 20e3) < 0.1 * g.dx and fit["rms"] < 0.1 * g.dx
        assert np.all(sign * (fit["x"] - 20e3) > 0) and fit["rows"] == 13


def test_band_angles_are_the_classical_ones():
    assert pb.band_angles(30.0) == {"coulomb": 30.0, "roscoe": 45.0, "arthur": 37.5}
    a = pb.band_angles(30.0, 10.0)
    assert (a["coulomb"], a["roscoe"], a["arthur"]) == (30.0, 40.0, 35.0)


def test_shear_band_angle_within_the_bracket_at_the_coarsest_quick_resolution(monkeypatch):
    nx = pb.SHEAR_BAND_RESOLUTIONS[True][0]
    monkeypatch.setitem(pb.SHEAR_BAND_RESOLUTIONS, True, (nx,))
    records = pb.shear_band_angle(True)
    assert sorted(r.method for r in records) == sorted(f"{m}/{b}" for m in ("compression", "extension")
                                                      for b in ("left", "right", "mean"))
    by = {r.method: r for r in records}
    for r in records:
        # between Coulomb (45 - phi/2) and Roscoe (45 - psi/2): the error is 0 and the record says so
        assert 30.0 <= r.value <= 45.0 and r.error == 0.0 and r.extra["in_bracket"]
        assert r.reference == 37.5 and r.wall_s > 0 and r.extra["picard_converged"]
        assert r.resolution == [nx, nx // 4] and r.extra["grid_cells"] == [nx, nx * 12 // 40]
    for mode in ("compression", "extension"):
        left, right = by[f"{mode}/left"], by[f"{mode}/right"]
        # the two conjugate bands are mirror images of a symmetric set-up; both start at the seed
        assert abs(left.value - right.value) < 1.0
        assert abs(by[f"{mode}/mean"].value - 0.5 * (left.value + right.value)) < 1e-12
        for r in (left, right):
            assert abs(r.extra["x_at_base_km"] - 20.0) < 2.0 and r.extra["fit_rms_cells"] < 0.5
    # sigma_1 horizontal in compression, vertical in extension: shallow thrusts, steep normal faults
    assert max(by["compression/left"].extra["dip_deg"], by["compression/right"].extra["dip_deg"]) < 45.0
    assert min(by["extension/left"].extra["dip_deg"], by["extension/right"].extra["dip_deg"]) > 45.0
    assert abs(by["extension/left"].extra["dip_deg"] - (90.0 - by["extension/left"].value)) < 1e-12


@pytest.mark.slow
def test_shear_band_angle_quick_case_every_angle_within_its_bracket():
    records = pb.shear_band_angle(True)
    assert len(records) == 18 and len({tuple(r.resolution) for r in records}) == 3
    assert all(r.error == 0.0 and r.extra["in_bracket"] for r in records)


def test_momentum_residual_vanishes_at_a_linear_solution():
    g = StaggeredGrid(12, 8, 30e3, 20e3)
    sw = MarkerSwarm.regular(g, 9, seed=1)
    sw = MarkerSwarm(sw.x, sw.y, ((sw.x - 15e3) ** 2 + (sw.y - 8e3) ** 2 < 4e3**2).astype(np.int32))
    mats = MaterialTable([Material("a", density=3000.0, thermal_conductivity=1.0, heat_capacity=1.0, viscosity=1e21),
                          Material("b", density=3300.0, thermal_conductivity=1.0, heat_capacity=1.0, viscosity=1e23)])
    state = ModelState(g, sw, mats)
    bc = BoundaryConditions(left=Side("free_slip", normal_velocity=1e-10),
                            right=Side("free_slip", normal_velocity=-1e-10),
                            top=Side("free_slip", normal_velocity=2e-10 * 20e3 / 30e3), pressure="point")
    stokes = StokesFlow(bc=bc, solver="superlu")
    sol = stokes.solve(state)
    at_rest = pb.momentum_residual(state, stokes, np.zeros_like(sol.vx), np.zeros_like(sol.vy),
                                   np.zeros_like(sol.fields["pressure"]))
    assert at_rest > 0
    assert pb.momentum_residual(state, stokes, sol.vx, sol.vy, sol.fields["pressure"]) < 1e-9 * at_rest


def test_spiegelman_2016_records_and_the_published_behaviour():
    records = pb.spiegelman_2016(True)
    (nx, ny), cap = pb.SPIEGELMAN_RESOLUTION[True]
    assert [r.extra["eta1"] for r in records] == [e for e in (1e23, 1e24, 5e24) for _ in range(3)]
    assert [r.method.split("/")[0] for r in records] == ["picard", "anderson", "newton"] * 3
    picard, anderson, newton = records[0::3], records[1::3], records[2::3]
    for r in records:
        assert r.resolution == [nx, ny] and r.wall_s > 0 and r.metric == "momentum_residual_rel"
        it, res = r.extra["picard_iterations"], r.extra["picard_residuals"]
        assert 2 <= it <= cap and len(res) == it - 1 and r.extra["picard_residual"] == res[-1]
        assert r.extra["published"] == pb.SPIEGELMAN_PUBLISHED[r.extra["eta1"]]
        assert 0 < r.value < 1e-3  # the nonlinear residual fell by more than three orders either way
        if r.extra["nonlinear_solver"] == "picard":
            assert r.extra["picard_converged"] == (res[-1] <= r.extra["nonlinear_tolerance"])
    weak, stiff = picard[0], picard[1:]
    # published: Picard converges for eta1 = 1e23 (linearly) and stalls for the stiffer cases
    assert weak.extra["picard_converged"] and weak.value < 1e-6
    assert weak.extra["picard_iterations"] < 0.6 * cap
    for r in stiff:
        assert not r.extra["picard_converged"] and r.extra["picard_iterations"] == cap
        assert r.value > 100 * weak.value
    # Anderson mixing: the weak case in fewer solves, and a smaller nonlinear residual in every case
    assert anderson[0].extra["picard_converged"]
    assert anderson[0].extra["picard_iterations"] < weak.extra["picard_iterations"]
    for plain, mixed in zip(stiff, anderson[1:]):
        assert mixed.value < plain.value
    # Newton (Fraters et al. 2019): all three converge to a momentum residual of 1e-8 or better, the weak
    # case in at most a third of Picard's solves, the stiff ones within the cap where Picard stalls
    for r in newton:
        assert r.extra["picard_converged"] and r.value <= 1e-8 and r.extra["picard_iterations"] < cap
        steps, history = r.extra["newton_steps"], r.extra["momentum_residual_history"]
        assert len(steps) == len(r.extra["picard_residuals"]) and steps[-1] == "newton" and history[0] == 1.0
        assert len(r.extra["krylov_iterations"]) == len(steps)  # one per linear system after the first solve
    assert 3 * newton[0].extra["picard_iterations"] <= weak.extra["picard_iterations"]


def test_setups_reject_bad_parameters():
    with pytest.raises(ValueError, match="nx must be an integer >= 8"):
        pb.shear_band_setup(4, "compression")
    with pytest.raises(ValueError, match="mode must be 'compression' or 'extension', got 'shear'"):
        pb.shear_band_setup(50, "shear")
    with pytest.raises(ValueError, match="square cells"):
        pb.spiegelman_setup(1e23, 2.5, 96, 30, 5)
    with pytest.raises(ValueError, match="eta1 must be > 0"):
        pb.spiegelman_setup(-1.0, 2.5, 96, 24, 5)
    g = StaggeredGrid(8, 4, 8.0, 4.0)
    with pytest.raises(ValueError, match="side must be 'left' or 'right'"):
        pb.band_dip(g, np.ones((5, 9)), 4.0, (0.0, 4.0), "up")
    with pytest.raises(ValueError, match="y_range must hold at least 3 rows"):
        pb.band_dip(g, np.ones((5, 9)), 4.0, (1.5, 2.5), "left")
