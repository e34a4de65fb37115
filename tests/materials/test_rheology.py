"""Rheology per material: each material's law, registered families, bad parameters."""

from dataclasses import dataclass

import numpy as np
import pytest

from litholab.grid import StaggeredGrid
from litholab.markers import MarkerSwarm
from litholab.materials import load_materials
from litholab.materials.rheology import Arrhenius, FrankKamenetskii, RheologyLaw, make_law
from litholab.model import Model, StokesFlow, Thermal
from litholab.registry import names, register, unregister
from litholab.stokes import BoundaryConditions
from litholab.thermal.boundary import ThermalBC

GAS = 8.314462618


def test_builtin_laws_are_registered():
    assert {"constant", "arrhenius", "frank-kamenetskii"} <= set(names("rheology"))


def test_sticky_air_stays_constant_while_rock_follows_its_own_law():
    t = load_materials(["sticky_air", "mantle"], {"mantle": {"rheology": {
        "law": "arrhenius", "activation_energy": 3e5, "reference_temperature": 1600.0}}})
    T = np.array([300.0, 1500.0, 300.0, 1700.0])
    ids = np.array([0, 1, 0, 1])
    eta = t.viscosity(ids, {"temperature": T})
    eta_air, eta_mantle = t["sticky_air"].viscosity, t["mantle"].viscosity
    assert eta[0] == eta[2] == eta_air                      # the temperature does not matter for air
    np.testing.assert_allclose(eta[[1, 3]], eta_mantle * np.exp(3e5 / GAS * (1 / T[[1, 3]] - 1 / 1600.0)),
                               rtol=1e-12)
    assert t.needs() == {"temperature"}


def test_law_parameters_from_the_rock_type_file_and_overrides(tmp_path):
    toml = tmp_path / "rocks.toml"
    toml.write_text('[salt]\ndensity = 2200.0\nthermal_conductivity = 5.0\nheat_capacity = 900.0\n'
                    'viscosity = 1e18\nrheology = { law = "frank-kamenetskii", gamma = 0.02, '
                    'reference_temperature = 400.0 }\n')
    t = load_materials(["salt"], path=toml)
    law = t["salt"].law
    assert isinstance(law, FrankKamenetskii) and law.eta0 == 1e18 and law.gamma == 0.02
    # a viscosity override moves the law's eta0 with it (eta0 defaults to the material's viscosity)
    t2 = load_materials(["salt"], {"salt": {"viscosity": 1e19}}, path=toml)
    assert t2["salt"].law.eta0 == 1e19
    assert "rheology=frank-kamenetskii" in t2.to_attrs()["material_0"]


@pytest.mark.parametrize("spec, match", [
    ({"law": "power"}, "rheology law must be one of 'constant', 'arrhenius', 'frank-kamenetskii'"),
    ({"law": "arrhenius", "activaton_energy": 1.0}, "has no parameter 'activaton_energy'"),
    ({"law": "arrhenius", "activation_energy": -1.0}, "activation_energy must be >= 0"),
    ({"law": "constant", "eta_min": 5.0, "eta_max": 1.0}, "eta_min and eta_max must satisfy"),
    ({"law": "frank-kamenetskii", "gamma": float("nan")}, "gamma must not be NaN"),
    ({"law": "constant", "eta0": "1e21"}, "eta0 must be a number"),
])
def test_bad_rheology_is_refused_naming_the_parameter(spec, match):
    with pytest.raises(ValueError, match=match):
        make_law(spec)
    with pytest.raises(ValueError, match=r"material 'basement'"):
        load_materials(["basement"], {"basement": {"rheology": spec}})


@dataclass(frozen=True)
class ExponentialInDepth(RheologyLaw):
    """A test law registered from this module: viscosity falls exponentially with temperature."""

    eta0: float = 1e21
    scale: float = 100.0
    needs = ("temperature",)

    def evaluate(self, inputs):
        return self.eta0 * np.exp(-inputs["temperature"] / self.scale)


def test_user_registered_law_runs_in_a_2d_model():
    register("rheology", "test-exponential", ExponentialInDepth, description="a test member")
    try:
        g = StaggeredGrid(8, 8, 80e3, 80e3)
        s = MarkerSwarm.regular(g, 16, seed=3)
        hot = np.hypot(s.x - 40e3, s.y - 30e3) < 12e3
        s.add_property("temperature", np.where(hot, 1500.0, 1000.0), units="K", long_name="temperature")
        mats = load_materials(["mantle"], {"mantle": {"rheology": {"law": "test-exponential", "scale": 200.0}}})
        model = Model(g, s, mats, stokes=StokesFlow(bc=BoundaryConditions.free_slip(), solver="superlu"),
                      thermal=Thermal(bc=ThermalBC(), radiogenic=False))
        model.step(1e10)
        eta = model.fields["viscosity_basic"]
        # the hot blob is exp(500 / 200) = 12x weaker than the surroundings, away from its edge
        assert eta[3, 4] < eta[-1, 0] / 5.0
        assert eta[-1, 0] == pytest.approx(mats["mantle"].viscosity * np.exp(-1000.0 / 200.0), rel=1e-6)
    finally:
        unregister("rheology", "test-exponential")


def test_arrhenius_pressure_term_needs_pressure():
    law = Arrhenius(eta0=1e21, reference_temperature=1600.0, activation_energy=3e5, activation_volume=1e-5)
    assert law.needs == ("temperature", "pressure")
    eta = law.viscosity({"temperature": np.array([1600.0]), "pressure": np.array([1e9])})
    assert eta[0] == pytest.approx(1e21 * np.exp(1e9 * 1e-5 / (GAS * 1600.0)))
    with pytest.raises(ValueError, match=r"needs \['pressure'\]"):
        law.viscosity({"temperature": np.array([1600.0])})


# --- nonlinear laws: power-law and diffusion creep, Drucker-Prager, composite ------------------------

from litholab.materials.rheology import Composite, Constant, DiffusionCreep, DruckerPrager, PowerLaw  # noqa: E402


def test_nonlinear_laws_are_registered():
    assert {"power-law", "diffusion-creep", "drucker-prager", "composite"} <= set(names("rheology"))


def test_power_law_against_its_formula_and_flow_law():
    A, n, Q, V = 2.4e-16, 3.5, 5.4e5, 1.5e-5
    law = PowerLaw(A=A, n=n, activation_energy=Q, activation_volume=V)
    assert set(law.needs) == {"strain_rate_ii", "temperature", "pressure"}
    eps = np.array([1e-16, 1e-15, 1e-13])
    T = np.array([1400.0, 1600.0, 1800.0])
    P = np.array([1e9, 3e9, 0.0])
    eta = law.viscosity({"strain_rate_ii": eps, "temperature": T, "pressure": P})
    np.testing.assert_allclose(eta, 0.5 * A ** (-1 / n) * eps ** ((1 - n) / n) * np.exp((Q + P * V) / (n * GAS * T)),
                               rtol=1e-12)
    # the flow law it inverts: eps_II = A tau_II^n exp(-(Q + P V) / (R T)) with tau_II = 2 eta eps_II
    np.testing.assert_allclose(A * (2 * eta * eps) ** n * np.exp(-(Q + P * V) / (GAS * T)), eps, rtol=1e-10)
    # without activation the law needs only the strain rate; n = 1 is linear
    assert PowerLaw(A=1e-21, n=1.0).needs == ("strain_rate_ii",)
    np.testing.assert_allclose(PowerLaw(A=1e-21, n=1.0).viscosity({"strain_rate_ii": eps}), 5e20, rtol=1e-12)


def test_power_law_strain_rate_floor_keeps_a_resting_fluid_finite():
    law = PowerLaw(A=1e-30, n=3.0, strain_rate_floor=1e-20)
    eta = law.viscosity({"strain_rate_ii": np.array([0.0, 1e-21, 1e-20])})
    np.testing.assert_allclose(eta, 0.5 * 1e10 * 1e-20 ** (-2 / 3), rtol=1e-12)


def test_diffusion_creep_with_and_without_grain_size():
    T = np.array([1300.0, 1600.0])
    law = DiffusionCreep(A=1e-9, grain_size=1e-3, grain_size_exponent=3.0, activation_energy=3e5)
    assert law.needs == ("temperature",)
    np.testing.assert_allclose(law.viscosity({"temperature": T}), 0.5 / 1e-9 * 1e-9 * np.exp(3e5 / (GAS * T)),
                               rtol=1e-12)
    assert DiffusionCreep(A=1e-21).is_constant


def test_drucker_prager_yield_stress_and_clipped_pressure():
    law = DruckerPrager(cohesion=2e7, friction_angle=30.0)
    eps = np.array([1e-15, 1e-14, 1e-15])
    P = np.array([1e8, 1e8, -5e7])  # tension: the pressure is clipped at 0
    eta = law.viscosity({"strain_rate_ii": eps, "pressure": P})
    tau_y = 2e7 * np.cos(np.pi / 6) + np.maximum(P, 0) * 0.5
    np.testing.assert_allclose(2 * eta * eps, tau_y, rtol=1e-12)
    assert DruckerPrager(cohesion=1e7, friction_angle=0.0).needs == ("strain_rate_ii",)  # von Mises
    damped = DruckerPrager(cohesion=2e7, friction_angle=30.0, damper_viscosity=1e20)
    np.testing.assert_allclose(damped.viscosity({"strain_rate_ii": eps, "pressure": P}), eta + 1e20, rtol=1e-12)


def test_strain_softening_is_linear_between_its_limits():
    law = DruckerPrager(cohesion=4e7, friction_angle=30.0, cohesion_softened=1e7, friction_angle_softened=10.0,
                        softening_start=0.5, softening_end=1.5)
    assert "accumulated_strain" in law.needs
    a = np.array([0.0, 0.5, 1.0, 1.5, 10.0])
    c, phi = law.softened(a)
    np.testing.assert_allclose(c, [4e7, 4e7, 2.5e7, 1e7, 1e7])
    np.testing.assert_allclose(phi, [30.0, 30.0, 20.0, 10.0, 10.0])
    P = np.full(5, 1e8)
    eta = law.viscosity({"strain_rate_ii": np.full(5, 1e-15), "pressure": P, "accumulated_strain": a})
    np.testing.assert_allclose(2 * eta * 1e-15, c * np.cos(np.radians(phi)) + P * np.sin(np.radians(phi)),
                               rtol=1e-12)
    assert DruckerPrager().needs == ("strain_rate_ii", "pressure")  # no softening without softened values


def test_composite_caps_creep_by_yield_and_blends_on_request():
    creep = (PowerLaw(A=1e-30, n=3.0), Constant(eta0=1e23))
    plastic = DruckerPrager(cohesion=1e7, friction_angle=30.0)
    eps = np.array([1e-18, 1e-15, 1e-12])
    P = np.full(3, 5e7)
    inputs = {"strain_rate_ii": eps, "pressure": P}
    eta_c = 1 / (1 / (0.5 * 1e10 * eps ** (-2 / 3)) + 1 / 1e23)
    eta_p = (1e7 * np.cos(np.pi / 6) + 5e7 * 0.5) / (2 * eps)
    law = Composite(creep=creep, plastic=plastic, eta_min=1e19, eta_max=1e25)
    assert set(law.needs) == {"strain_rate_ii", "pressure"}
    np.testing.assert_allclose(law.viscosity(inputs), np.clip(np.minimum(eta_c, eta_p), 1e19, 1e25), rtol=1e-12)
    assert law.viscosity(inputs)[-1] == 1e19                  # the lower limit clamps the yielded fast point
    blend = Composite(creep=creep, plastic=plastic, harmonic=True)
    np.testing.assert_allclose(blend.viscosity(inputs), 1 / (1 / eta_c + 1 / eta_p), rtol=1e-12)
    np.testing.assert_allclose(Composite(creep=creep).viscosity(inputs), eta_c, rtol=1e-12)


def test_composite_from_a_scene_table_and_the_materials_attributes():
    t = load_materials(["basement"], {"basement": {"viscosity": 1e23, "rheology": {
        "law": "composite", "eta_min": 1e18, "eta_max": 1e25,
        "creep": [{"law": "power-law", "A": 1e-30, "n": 3}, "constant"],
        "yield": {"law": "drucker-prager", "cohesion": 2e7, "friction_angle": 30}}}})
    law = t["basement"].law
    assert isinstance(law, Composite) and isinstance(law.plastic, DruckerPrager)
    assert law.creep[1].eta0 == 1e23                          # a member's eta0 is the material's viscosity
    assert law.plastic.friction_angle == 30.0 and law.eta_max == 1e25
    assert "rheology=composite(" in t.to_attrs()["material_0"]


@pytest.mark.parametrize("spec, match", [
    ({"law": "power-law", "n": 0.0}, "n must be > 0"),
    ({"law": "power-law", "A": -1.0}, "A must be > 0"),
    ({"law": "drucker-prager", "friction_angle": 90.0}, r"friction_angle must be in \[0, 90\) degrees, got 90.0"),
    ({"law": "drucker-prager", "friction_angle": -5.0}, r"friction_angle must be in \[0, 90\)"),
    ({"law": "drucker-prager", "friction_angle_softened": 95.0}, r"friction_angle_softened must be in \[0, 90\)"),
    ({"law": "drucker-prager", "cohesion": -1.0}, "cohesion must be >= 0"),
    ({"law": "drucker-prager", "softening_start": 1.0, "softening_end": 0.5},
     "softening_end must be > softening_start"),
    ({"law": "composite"}, "creep is missing"),
    ({"law": "composite", "creep": [{"law": "power-law", "n": -3.0}]}, "n must be > 0"),
    ({"law": "composite", "creep": ["constant"], "harmonic": "yes"}, "harmonic must be true or false"),
])
def test_bad_nonlinear_parameters_are_refused(spec, match):
    with pytest.raises(ValueError, match=match):
        make_law(spec)
