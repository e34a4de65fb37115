"""Picard iterations of StokesFlow on nonlinear (strain-rate and pressure dependent) rheology."""

import numpy as np
import pytest

from litholab.grid import StaggeredGrid
from litholab.markers import MarkerSwarm
from litholab.materials import load_materials
from litholab.model import Model, StokesFlow
from litholab.stokes import BoundaryConditions
from litholab.stokes.boundary import Side

WIDTH = HEIGHT = 100e3
EPS = 1e-15  # s-1, the pure-shear strain-rate invariant


def pure_shear_bc(eps=EPS, width=WIDTH, height=HEIGHT, pressure=0.0):
    """Shortening in x, extension in y at the invariant ``eps`` (1/s); mean pressure ``pressure`` (Pa)."""
    u, v = 0.5 * eps * width, 0.5 * eps * height
    return BoundaryConditions(left=Side("free_slip", normal_velocity=u), right=Side("free_slip", normal_velocity=-u),
                              bottom=Side("free_slip", normal_velocity=-v), top=Side("free_slip", normal_velocity=v),
                              pressure_value=pressure)


def box_model(rheology, stokes, n=8):
    g = StaggeredGrid(n, n, WIDTH, HEIGHT)
    s = MarkerSwarm.regular(g, 4, seed=1)
    mats = load_materials(["mantle"], {"mantle": {"rheology": rheology}})
    return Model(g, s, mats, stokes=stokes)


def test_power_law_pure_shear_converges_to_the_formula():
    A, n = 1e-30, 3.0
    model = box_model({"law": "power-law", "A": A, "n": n},
                      StokesFlow(bc=pure_shear_bc(), gravity=0.0, solver="superlu", nonlinear_tolerance=1e-8))
    report = model.step(1e10)
    expected = 0.5 * A ** (-1 / n) * EPS ** ((1 - n) / n)
    np.testing.assert_allclose(model.fields["viscosity_pressure"], expected, rtol=1e-8)
    np.testing.assert_allclose(model.fields["viscosity_basic"], expected, rtol=1e-8)
    # the first solve uses the resting state's viscosity; the second the exact strain rate, which it keeps
    assert report.info["picard_converged"] is True
    assert report.info["picard_iterations"] == 2
    assert len(report.info["picard_residuals"]) == 1 and report.info["picard_residuals"][0] <= 1e-8
    assert "picard_warning" not in report.info


def sinking_blob(n_exp, stokes_kwargs, n=16):
    """A dense blob in a power-law fluid under gravity: the strain rate, so the viscosity, is not uniform."""
    g = StaggeredGrid(n, n, WIDTH, HEIGHT)
    s = MarkerSwarm.regular(g, 4, seed=1)
    blob = np.hypot(s.x - 50e3, s.y - 60e3) < 15e3
    s.material[:] = np.where(blob, 1, 0)
    law = {"law": "power-law", "A": 1e-30 if n_exp == 3 else 1e-25, "n": n_exp, "eta_min": 1e18, "eta_max": 1e25}
    mats = load_materials(["mantle", "basement"], {"mantle": {"rheology": law},
                                                     "basement": {"density": 3400.0, "viscosity": 1e22}})
    stokes_kwargs = {"nonlinear_solver": "picard", **stokes_kwargs}
    return Model(g, s, mats, stokes=StokesFlow(bc=BoundaryConditions.free_slip(), solver="superlu", **stokes_kwargs))


def test_nonlinear_iterations_reduce_the_velocity_change_and_converge():
    report = sinking_blob(1.5, dict(nonlinear_tolerance=1e-6, max_picard=60)).step(1e10)
    res = report.info["picard_residuals"]
    assert report.info["picard_converged"] is True and res[-1] <= 1e-6
    assert report.info["picard_iterations"] == len(res) + 1 > 2
    assert res[-1] < res[0] * 1e-3


def test_non_convergence_is_reported_and_strict_raises():
    report = sinking_blob(3, dict(nonlinear_tolerance=1e-10, max_picard=3)).step(1e10)
    assert report.info["picard_converged"] is False
    assert report.info["picard_iterations"] == 3 and len(report.info["picard_residuals"]) == 2
    assert report.info["picard_residuals"][-1] > 1e-10
    assert "did not converge in max_picard=3" in report.info["picard_warning"]
    one = sinking_blob(3, dict(nonlinear_tolerance=1e-10, max_picard=1)).step(1e10)
    assert one.info["picard_converged"] is False and one.info["picard_iterations"] == 1
    assert "none (a single solve)" in one.info["picard_warning"]
    with pytest.raises(RuntimeError, match="did not converge"):
        sinking_blob(3, dict(nonlinear_tolerance=1e-10, max_picard=3, picard_strict=True)).step(1e10)


def test_without_tolerance_one_solve_and_no_picard_info():
    report = sinking_blob(3, {}).step(1e10)
    assert not any(k.startswith("picard") for k in report.info)


@pytest.mark.parametrize("kwargs, match", [
    (dict(nonlinear_tolerance=-1.0), "nonlinear_tolerance must be > 0"),
    (dict(max_picard=0), "max_picard must be an integer >= 1, got 0"),
    (dict(max_picard=2.5), "max_picard must be an integer >= 1"),
])
def test_bad_picard_parameters_are_refused(kwargs, match):
    with pytest.raises(ValueError, match=match):
        StokesFlow(**kwargs)


@pytest.mark.parametrize("creep_viscosity, yielding", [(1e24, True), (1e21, False)])
def test_plastic_strain_accumulates_only_at_yield(creep_viscosity, yielding):
    from litholab.model import AccumulatedStrain

    g = StaggeredGrid(8, 8, WIDTH, HEIGHT)
    s = MarkerSwarm.regular(g, 4, seed=1)
    # tau_y = 1e7 Pa; creep at eps_II = 1e-15 gives 2 eta eps = 2e9 Pa (yields) or 2e6 Pa (does not)
    mats = load_materials(["mantle"], {"mantle": {"rheology": {
        "law": "composite", "creep": [{"law": "constant", "eta0": creep_viscosity}],
        "yield": {"law": "drucker-prager", "cohesion": 1e7, "friction_angle": 0.0}}}})
    stokes = StokesFlow(bc=pure_shear_bc(), gravity=0.0, solver="superlu", nonlinear_tolerance=1e-10)
    model = Model(g, s, mats, stokes=stokes, marker_updates=[AccumulatedStrain(plastic=True)], courant=None)
    dt = 1e12
    model.step(dt)
    expected = EPS * dt if yielding else 0.0
    np.testing.assert_allclose(s["accumulated_strain"], expected, rtol=1e-8, atol=1e-12)
    if yielding:
        np.testing.assert_allclose(model.fields["viscosity_pressure"], 1e7 / (2 * EPS), rtol=1e-8)
