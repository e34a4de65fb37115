"""The composed model: coupling signs, composition, time-step control, bad input."""

import numpy as np
import pytest

from litholab.grid import StaggeredGrid
from litholab.io.model import model_dataset
from litholab.markers import MarkerSwarm, PopulationControl
from litholab.materials import load_materials
from litholab.materials.rheology import Arrhenius, Constant, FrankKamenetskii
from litholab.model import Model, PrescribedFlow, StokesFlow, Thermal
from litholab.stokes import BoundaryConditions
from litholab.thermal.boundary import ThermalBC
from litholab.thermal.conduction import stable_dt
from litholab.thermal.coupling import boussinesq_force, combined_dt, thermal_density, thermal_dt

YEAR = 3.15576e7


def hot_blob_model(*, rayleigh=None, n=16, rheology=None):
    g = StaggeredGrid(n, n, 500e3, 500e3)
    s = MarkerSwarm.regular(g, 16, seed=1)
    r = np.hypot(s.x - 250e3, s.y - 200e3)
    T = np.where(r < 60e3, 1900.0, 1600.0) if rayleigh is None else np.where(r < 60e3, 1.0, 0.0)
    s.add_property("temperature", T, units="K", long_name="temperature", new_value="grid")
    if rayleigh is None:
        mats = load_materials(["mantle"], {"mantle": {"rheology": rheology}} if rheology else None)
    else:
        mats = load_materials(["fluid"], {"fluid": dict(density=1.0, thermal_conductivity=1.0, heat_capacity=1.0,
                                                        viscosity=1.0)})
        g = StaggeredGrid(n, n, 1.0, 1.0)
        s.x, s.y = s.x / 500e3, s.y / 500e3
    model = Model(g, s, mats, stokes=StokesFlow(rayleigh=rayleigh, solver="superlu"),
                  thermal=Thermal(bc=ThermalBC(top=("temperature", 1600.0 if rayleigh is None else 0.0))),
                  population=PopulationControl(per_cell=16))
    return model, r < 60e3


@pytest.mark.parametrize("rayleigh", [None, 1e5])
def test_hot_material_rises(rayleigh):
    model, hot = hot_blob_model(rayleigh=rayleigh)
    y_before = model.markers.y[hot].mean()
    report = model.step()
    g = model.grid
    vy = model.fields["vy"]
    iy = int(round(200e3 / 500e3 * g.ny)) if rayleigh is None else int(round(0.4 * g.ny))
    centre = vy[iy, g.nx // 2 - 1: g.nx // 2 + 1]
    assert np.all(centre > 0), centre
    assert vy.max() == pytest.approx(centre.max())  # the blob is where the flow rises fastest
    assert model.markers.y[hot].mean() > y_before
    assert report.dt > 0 and set(report.timings) == {"transfers", "stokes", "heat", "advection", "population"}


def test_thermal_expansion_and_boussinesq_force_signs():
    assert thermal_density(3300.0, 3e-5, 1273.0, 273.0) < 3300.0
    g = StaggeredGrid(2, 2, 1.0, 1.0)
    assert np.all(boussinesq_force(g, np.ones((3, 3)), 1e4) > 0)
    with pytest.raises(ValueError, match="density non-positive"):
        thermal_density(3300.0, 1e-3, 2000.0, 0.0)


def test_viscosity_laws_decrease_with_temperature():
    arr = Arrhenius(eta0=1e21, reference_temperature=1600.0, activation_energy=3e5)
    eta = arr.viscosity({"temperature": np.array([1400.0, 1600.0, 1800.0])})
    assert eta[0] > eta[1] > eta[2]
    assert eta[1] == pytest.approx(1e21)
    assert eta[0] / 1e21 == pytest.approx(np.exp(3e5 / 8.314462618 * (1 / 1400 - 1 / 1600)))
    fk = FrankKamenetskii(eta0=1.0, gamma=np.log(1e3), eta_min=2e-3)
    assert fk.viscosity({"temperature": np.array([1.0])})[0] == pytest.approx(2e-3)  # the cut-off
    with pytest.raises(ValueError, match="reference_temperature must be > 0 K"):
        Arrhenius(eta0=1e21, reference_temperature=0.0, activation_energy=3e5)
    with pytest.raises(ValueError, match="temperature must be > 0 K"):
        arr.viscosity({"temperature": np.array([-5.0])})
    with pytest.raises(ValueError, match="eta0 must be > 0 Pa s"):
        Constant(eta0=-1.0)


def test_absent_processes_are_neither_computed_nor_written():
    g = StaggeredGrid(6, 6, 60e3, 60e3)
    s = MarkerSwarm.regular(g, 16)
    mats = load_materials(["basement"])
    flow_only = Model(g, s, mats, stokes=StokesFlow(solver="superlu"))
    flow_only.step()
    assert "temperature" not in flow_only.fields and "temperature" not in model_dataset(flow_only.state)
    assert model_dataset(flow_only.state)["vx"].attrs["units"] == "m s-1"
    s.add_property("temperature", 600.0, units="K", long_name="temperature")
    heat_only = Model(g, s, mats, thermal=Thermal(radiogenic=False))
    report = heat_only.step(1e3 * YEAR)
    assert {"vx", "vy", "pressure", "heat_production"}.isdisjoint(heat_only.fields)
    assert "stokes" not in report.timings and "advection" not in report.timings  # not computed
    with pytest.raises(ValueError, match="dt must be given"):
        heat_only.step()


def test_combined_time_step_respects_the_courant_and_thermal_limits():
    g = StaggeredGrid(8, 8, 1.0, 1.0)
    s = MarkerSwarm.regular(g, 16)
    s.add_property("temperature", 0.5, units="K", long_name="temperature")
    mats = load_materials(["m"], {"m": dict(density=1.0, thermal_conductivity=1e-3, heat_capacity=1.0)})
    vx = np.full(g.shape("vx"), 0.0)
    vy = np.zeros(g.shape("vy"))
    vx[:, 1:-1] = 1.0  # interior flow; walls impermeable
    explicit = Model(g, s, mats, stokes=PrescribedFlow(vx, vy), thermal=Thermal(scheme="explicit"), courant=0.5)
    assert explicit.step(10.0).dt == pytest.approx(min(0.5 * g.dx / 1.0, stable_dt(g, 1e-3, 1.0)))
    limited = Model(g, s, mats, stokes=PrescribedFlow(vx * 1e-3, vy), thermal=Thermal(max_dt_fraction=0.25))
    assert limited.step(1e9).dt == pytest.approx(thermal_dt(g, 1e-3, fraction=0.25))
    assert combined_dt(3.0, 2.0) == 2.0
    with pytest.raises(ValueError, match="dt must be > 0 s"):
        combined_dt(3.0, 2.0, requested=-1.0)


def test_conduction_through_markers_reaches_the_linear_steady_state():
    g = StaggeredGrid(6, 8, 60e3, 80e3)
    s = MarkerSwarm.regular(g, 16, seed=2)
    s.add_property("temperature", 900.0, units="K", long_name="temperature")
    bc = ThermalBC(bottom=("temperature", 1600.0), top=("temperature", 273.0))
    model = Model(g, s, load_materials(["mantle"]), thermal=Thermal(bc=bc))
    errors = []
    expected = 1600.0 + (273.0 - 1600.0) * s.y / 80e3
    for _ in range(25):
        model.step(1e16 * YEAR)  # far beyond the diffusion time (~200 Myr): each grid solve is steady
        errors.append(np.abs(s["temperature"] - expected).max())
    np.testing.assert_allclose(model.fields["temperature"][:, 3], np.linspace(1600.0, 273.0, 9), rtol=1e-9)
    # markers converge to the linear profile within 1 % of the 166 K step across a cell (observed 1.34 K
    # after 25 steps, from 111 K after the first: the markers beside the fixed sides follow the interior
    # nodes' changes)
    assert errors[-1] < 0.01 * 1327.0 / 8 and errors[-1] < 0.02 * errors[0]
    assert abs(errors[-1] - errors[-2]) < 0.01  # converged, not drifting


@pytest.mark.parametrize("make, match", [
    (lambda g, s, m: Model(g, s, m, thermal=Thermal()), "needs a marker property 'temperature'"),
    (lambda g, s, m: Model(g, s, m, courant=2.0), r"courant must be in \(0, 1\]"),
    (lambda g, s, m: Model(g, s, m, advection="rk3"), "advection must be one of"),
    (lambda g, s, m: Thermal(scheme="upwind"), "thermal scheme must be one of"),
    (lambda g, s, m: StokesFlow(viscosity_mean="median"), "viscosity_mean must be one of"),
    (lambda g, s, m: Model(g, s, load_materials(["basement"], {"basement": {"rheology": {
        "law": "arrhenius", "activation_energy": 3e5}}}),
                           stokes=StokesFlow()), "needs temperature: add a Thermal process"),
    (lambda g, s, m: Model(g, s, m, stokes=PrescribedFlow(np.zeros((2, 2)), np.zeros((2, 2)))).step(),
     r"vx must have shape \(4, 5\)"),
])
def test_bad_model_input_is_refused(make, match):
    g = StaggeredGrid(4, 4, 40e3, 40e3)
    s = MarkerSwarm.regular(g, 16)
    with pytest.raises(ValueError, match=match):
        make(g, s, load_materials(["basement"]))


def test_nan_marker_temperature_is_refused():
    g = StaggeredGrid(4, 4, 40e3, 40e3)
    s = MarkerSwarm.regular(g, 16)
    s.add_property("temperature", 500.0, units="K", long_name="temperature")
    s.properties["temperature"][3] = np.nan
    with pytest.raises(ValueError, match="marker temperature must be finite"):
        Model(g, s, load_materials(["basement"]), thermal=Thermal())


def test_temperature_dependent_viscosity_is_lower_in_the_hot_blob():
    model, _ = hot_blob_model(rheology={"law": "arrhenius", "eta0": 1e21, "reference_temperature": 1600.0,
                                        "activation_energy": 3e5})
    model.step()
    eta = model.fields["viscosity_basic"]
    g = model.grid
    blob = eta[int(200e3 / g.dy), g.nx // 2]
    assert blob < 0.1 * eta[-1, 0]
    assert eta[-1, 0] == pytest.approx(1e21, rel=1e-6)


def test_shear_heating_only_heats_and_adiabatic_heating_cools_rising_material():
    def run(**thermal):
        model, hot = hot_blob_model()
        model.thermal = Thermal(bc=ThermalBC(), radiogenic=False, **thermal)
        model.stokes = StokesFlow(solver="superlu", bc=BoundaryConditions.free_slip())
        T0 = model.markers["temperature"].copy()
        model.step()
        return model.markers["temperature"] - T0, hot

    base, hot = run()
    shear, _ = run(shear_heating=True)
    adiabatic, _ = run(adiabatic_heating=True)
    assert np.all(shear - base >= -1e-9) and (shear - base).max() > 0
    assert np.mean((adiabatic - base)[hot]) < 0  # the blob rises and cools adiabatically
    with pytest.raises(ValueError, match="need a Stokes flow"):
        g = StaggeredGrid(4, 4, 1.0, 1.0)
        s = MarkerSwarm.regular(g, 16)
        s.add_property("temperature", 1.0, units="K", long_name="temperature")
        Model(g, s, load_materials(["mantle"]), thermal=Thermal(shear_heating=True),
              stokes=PrescribedFlow(np.zeros(g.shape("vx")), np.zeros(g.shape("vy")))).step(1.0)


def test_model_dataset_is_cf_and_writes_only_what_was_computed(tmp_path):
    import xarray as xr

    from litholab.io.netcdf import SnapshotWriter

    model, _ = hot_blob_model()
    model.step()
    with SnapshotWriter(tmp_path / "out.nc") as writer:
        writer.append(0.0, model_dataset(model.state))
    ds = xr.open_dataset(tmp_path / "out.nc")
    assert ds["temperature"].attrs["units"] == "K" and ds["vy"].attrs["long_name"]
    assert ds["temperature"].shape == (1, model.grid.ny + 1, model.grid.nx + 1)
    np.testing.assert_allclose(ds["temperature"][0], model.fields["temperature"])
    ds.close()


def test_markers_beside_a_fixed_hot_side_take_up_the_heat_the_grid_conducts():
    """Cold box over a hot fixed bottom: the heat the markers take up matches the grid conduction solve.

    With the sub-grid relaxation subtracted at the fixed nodes as well (the
    old defect) the model's heat content fell 13 % short of the grid solve's
    after t = 0.02 (0.144 against 0.166); now it is within 1.1 %.
    """
    from litholab.thermal.conduction import solve_heat

    g = StaggeredGrid(8, 8, 1.0, 1.0)
    s = MarkerSwarm.regular(g, 16, seed=0)
    s.add_property("temperature", 0.0, units="K", long_name="temperature")
    mats = load_materials(["m"], {"m": dict(density=1.0, thermal_conductivity=1.0, heat_capacity=1.0)})
    bc = ThermalBC(bottom=("temperature", 1.0), top=("temperature", 0.0))
    model = Model(g, s, mats, thermal=Thermal(bc=bc, radiogenic=False))
    T = np.zeros(g.shape("basic"))
    T[0] = 1.0
    for _ in range(10):
        model.step(2e-3)
        T = solve_heat(g, T, 2e-3, conductivity=1.0, rho_c=1.0, bc=bc).temperature

    def heat(field):
        return np.trapezoid(np.trapezoid(field, dx=g.dx, axis=1), dx=g.dy)

    assert heat(model.fields["temperature"]) == pytest.approx(heat(T), rel=0.02)


def test_heat_solves_reuse_the_kept_factorisation_and_agree_with_fresh_ones():
    """Thermal(reuse_solver=True) iterates on the kept factorisation; the temperatures match fresh solves."""
    from litholab.thermal.conduction import HEAT_RTOL

    runs = {}
    for reuse in (True, False):
        model, _ = hot_blob_model(n=24)
        # a direct back end by name: "auto" would take the diagonal preconditioner first
        model.thermal = Thermal(bc=model.thermal.bc, reuse_solver=reuse, solver="superlu")
        for _ in range(4):
            model.step()
        runs[reuse] = model
    kept, fresh = runs[True], runs[False]
    counts = kept.thermal._workspace.counts
    assert counts["solves"] == 4 and counts["setups"] == 1 and counts["reused"] + counts["refactorisations"] == 3
    assert fresh.thermal._workspace is None
    T_kept, T_fresh = kept.fields["temperature"], fresh.fields["temperature"]
    # four steps, each solved to HEAT_RTOL (relative residual of the equilibrated system)
    assert np.max(np.abs(T_kept - T_fresh)) <= 100 * HEAT_RTOL * np.max(np.abs(T_fresh))
