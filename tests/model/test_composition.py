"""The Eulerian foil of rock-type transport: UpwindComposition in the 2D model."""

import numpy as np
import pytest

from litholab.grid import StaggeredGrid
from litholab.io.model import model_dataset
from litholab.markers import MarkerSwarm
from litholab.materials import load_materials
from litholab.model import (
    PHASES,
    MaterialChange,
    Model,
    PrescribedFlow,
    StokesFlow,
    UpwindComposition,
    cell_fraction_from_markers,
    layer_metrics,
)
from litholab.model.composition import transfer_fractions
from litholab.surface import InterfaceChain
from litholab.verify.weak_layer import vortex_flow


def _layered(n=16, per_cell=9, base=4, top=7, side=1.0):
    """A box with a layer (material 1) on whole cell rows [base, top) of an n x n grid."""
    g = StaggeredGrid(n, n, side, side)
    s = MarkerSwarm.regular(g, per_cell, seed=1)
    s.material = ((s.y >= base * g.dy) & (s.y < top * g.dy)).astype(np.int32)
    return g, s


def _vortex_model(composition, n=16):
    g, s = _layered(n)
    vx, vy = vortex_flow(g, 1.0)
    return Model(g, s, load_materials(["basement", "evaporite"]), stokes=PrescribedFlow(vx, vy),
                 composition=composition)


def test_initial_fractions_are_marker_shares_and_the_layer_on_whole_cells_is_pure():
    m = _vortex_model(UpwindComposition())
    f = m.fields["material_fraction"]
    assert f.shape == (2, 16, 16)
    np.testing.assert_array_equal(f.sum(axis=0), 1.0)
    expected = np.zeros((16, 16))
    expected[4:7] = 1.0
    np.testing.assert_array_equal(f[1], expected)
    np.testing.assert_array_equal(cell_fraction_from_markers(m.grid, m.markers, 1), expected)


def test_fractions_sum_to_one_stay_in_unit_interval_and_conserve_area_in_a_closed_box():
    m = _vortex_model(UpwindComposition(courant=0.5))
    area0 = m.fields["material_fraction"].sum(axis=(1, 2))
    reports = m.run(0.4)
    f = m.fields["material_fraction"]
    assert all(r.info["composition_substeps"] >= 1 for r in reports)
    assert all("composition" in r.timings for r in reports)
    assert list(reports[0].timings) == [p for p in PHASES if p in reports[0].timings]
    np.testing.assert_allclose(f.sum(axis=0), 1.0, rtol=0, atol=1e-13)
    assert f.min() >= 0.0 and f.max() <= 1.0
    # flux form, divergence-free flow, no flow through the walls: each material's area to round-off
    np.testing.assert_allclose(f.sum(axis=(1, 2)), area0, rtol=1e-12)
    assert 0.0 < f[1].max() < 1.0    # ... but the layer is smeared
    # the markers' material is the material of largest weight (their own cell's fractions)
    iy, ix = m.grid.cell_of(m.markers.x, m.markers.y)
    np.testing.assert_array_equal(m.markers.material, np.argmax(f[:, iy, ix], axis=0))


def test_layer_metrics_of_the_two_methods_after_a_fold():
    metrics = {}
    for name, comp in (("markers", None), ("upwind", UpwindComposition())):
        m = _vortex_model(comp, n=24)
        grid = m.grid
        frac = (lambda: m.fields["material_fraction"][1]) if comp else (
            lambda: cell_fraction_from_markers(grid, m.markers, 1))
        area0 = frac().sum() * grid.dx * grid.dy
        assert layer_metrics(grid, frac(), area0) == {"area": area0, "area_error": 0.0, "smeared_fraction": 0.0}
        m.run(0.3)
        metrics[name] = layer_metrics(grid, frac(), area0)
    assert abs(metrics["markers"]["area_error"]) < 0.02
    assert abs(metrics["upwind"]["area_error"]) < 1e-12
    assert metrics["upwind"]["smeared_fraction"] > 2 * metrics["markers"]["smeared_fraction"]


def _translation_model(courant, u=2.0, n=100, model_courant=0.5):
    g = StaggeredGrid(n, 2, 100.0, 2.0)
    s = MarkerSwarm.regular(g, 4, seed=0)
    s.material = ((s.x >= 20.0) & (s.x < 30.0)).astype(np.int32)
    flow = PrescribedFlow(np.full(g.shape("vx"), u), np.zeros(g.shape("vy")))
    return Model(g, s, load_materials(["basement", "evaporite"]), stokes=flow, courant=model_courant,
                 composition=UpwindComposition(courant=courant, inflow_fraction=[1.0, 0.0]))


@pytest.mark.parametrize("model_courant, courant", [(0.5, 0.25), (0.5, 1.0), (1.0, 1.0)])
def test_uniform_translation_moves_the_centroid_by_u_t_and_spreads_it_by_the_donor_cell_diffusivity(
        model_courant, courant):
    # sub-step Courant numbers C = 0.25, 0.5 and 1 (steps of model_courant cells, sub-steps of courant x the limit)
    u = 2.0
    m = _translation_model(courant, u, model_courant=model_courant)
    g = m.grid
    x = g.x_centres

    def moments():
        p = m.fields["material_fraction"][1][0]
        mean = (p * x).sum() / p.sum()
        return p.sum(), mean, (p * (x - mean) ** 2).sum() / p.sum()

    mass0, mean0, var0 = moments()
    variance_growth = 0.0
    for r in m.run(10.0):
        k = r.info["composition_substeps"]
        c = u * (r.dt / k) / g.dx                    # the Courant number of each sub-step
        variance_growth += k * c * (1.0 - c) * g.dx**2   # 2 D dt, D = |u| dx (1 - C) / 2
    mass, mean, var = moments()
    assert mass == pytest.approx(mass0, rel=1e-12)
    assert mean - mean0 == pytest.approx(u * 10.0, rel=1e-10)
    assert var - var0 == pytest.approx(variance_growth, rel=1e-9, abs=1e-9)
    if model_courant == 1.0:
        assert var == pytest.approx(var0, abs=1e-9)      # C = 1 is an exact shift
    else:
        assert var - var0 > 1.0
    # markers: the block moved by u t, sharp
    layer = m.markers.material == 1
    assert m.markers.x[layer].min() == pytest.approx(40.0, abs=g.dx)
    assert m.markers.x[layer].max() == pytest.approx(50.0, abs=g.dx)


def _two_layer_stokes(composition, interpolation_rows=8):
    g = StaggeredGrid(12, 12, 120e3, 120e3)
    s = MarkerSwarm.regular(g, 9, seed=2)
    s.material = (s.y < interpolation_rows * g.dy).astype(np.int32)
    s.add_property("temperature", 800.0 + 0.005 * (120e3 - s.y), units="K", long_name="temperature")
    mats = load_materials(["weak_cover", "mantle"], {"mantle": {"rheology": {
        "law": "frank-kamenetskii", "gamma": 0.01, "reference_temperature": 1300.0}}})
    from litholab.model import Thermal

    return Model(g, s, mats, stokes=StokesFlow(solver="superlu"), thermal=Thermal(), composition=composition)


def test_pure_fractions_give_exactly_the_marker_models_properties_and_flow():
    plain, foil = _two_layer_stokes(None), _two_layer_stokes(UpwindComposition())
    for prop in ("density", "thermal_conductivity", "heat_production"):
        np.testing.assert_array_equal(foil.state.marker_values(prop), plain.state.marker_values(prop))
    inputs = {"temperature": plain.markers["temperature"]}
    np.testing.assert_array_equal(foil.state.marker_viscosity(inputs), plain.state.marker_viscosity(inputs))
    r_plain, r_foil = plain.step(1e11), foil.step(1e11)
    for name in ("viscosity_basic", "viscosity_pressure", "rho_c", "conductivity", "vx", "vy"):
        np.testing.assert_array_equal(foil.fields[name], plain.fields[name])
    assert "composition_substeps" in r_foil.info and "composition_substeps" not in r_plain.info


def test_bilinear_weights_mix_by_the_viscosity_mean_and_match_pure_cells_away_from_the_interface():
    m = _two_layer_stokes(UpwindComposition(interpolation="bilinear"))
    plain = _two_layer_stokes(None)
    g, sw, mats = m.grid, m.markers, m.materials
    w = m.state.marker_weights()
    np.testing.assert_allclose(w.sum(axis=0), 1.0, rtol=1e-14)
    assert w.min() >= 0.0 and w.max() <= 1.0
    inputs = {"temperature": sw["temperature"]}
    far = np.abs(sw.y - 8 * g.dy) > g.dy
    # weights of 1 up to round-off there: the mixture equals the marker value to round-off
    np.testing.assert_allclose(m.state.marker_viscosity(inputs)[far], plain.state.marker_viscosity(inputs)[far],
                               rtol=1e-13)
    # mixture against its formula, one law per material evaluated at every marker
    laws = [mats[k].law.viscosity(inputs, size=len(sw)) for k in range(2)]
    for mean, expected in (("geometric", np.exp(w[0] * np.log(laws[0]) + w[1] * np.log(laws[1]))),
                           ("arithmetic", w[0] * laws[0] + w[1] * laws[1]),
                           ("harmonic", 1.0 / (w[0] / laws[0] + w[1] / laws[1]))):
        np.testing.assert_allclose(m.state.marker_viscosity(inputs, mean), expected, rtol=1e-12)
    rho = mats.values("density")
    np.testing.assert_allclose(m.state.marker_values("density"), rho @ w, rtol=1e-15)


class _Erode:
    """Surface process stub: at the first step, every second marker above ``y_cut`` becomes material 0."""

    def __init__(self, y_cut):
        self.chain = InterfaceChain(np.linspace(0.0, 1.0, 5), np.full(5, y_cut))
        self.y_cut, self.done = y_cut, False

    def material_changes(self, state):
        if self.done:
            return None
        self.done = True
        idx = np.flatnonzero(state.markers.y > self.y_cut)[::2]
        return MaterialChange(idx, np.zeros(idx.size, dtype=np.int32))


def test_material_change_moves_fraction_by_the_share_of_changed_markers():
    g = StaggeredGrid(4, 4, 1.0, 1.0)
    s = MarkerSwarm.regular(g, 16, seed=0)
    s.material[:] = 1
    rest = PrescribedFlow(np.zeros(g.shape("vx")), np.zeros(g.shape("vy")))
    m = Model(g, s, load_materials(["sticky_air", "sediment"]), stokes=rest, surface=_Erode(0.75),
              composition=UpwindComposition())
    counts = np.zeros((4, 4))
    changed = np.zeros((4, 4))
    iy, ix = g.cell_of(s.x, s.y)
    np.add.at(counts, (iy, ix), 1)
    np.add.at(changed, (iy[np.flatnonzero(s.y > 0.75)[::2]], ix[np.flatnonzero(s.y > 0.75)[::2]]), 1)
    r = m.step(1.0)
    f = m.fields["material_fraction"]
    assert r.info["material_changes"] == int(changed.sum()) > 0 and r.info["composition_substeps"] == 0
    np.testing.assert_allclose(f[0], changed / counts, rtol=1e-15)
    np.testing.assert_allclose(f.sum(axis=0), 1.0, rtol=1e-15)


def test_transfer_is_limited_by_the_fraction_there_is():
    g = StaggeredGrid(2, 2, 1.0, 1.0)
    x = np.array([0.25, 0.25, 0.75, 0.25, 0.75])
    y = np.array([0.25, 0.25, 0.25, 0.75, 0.75])
    f = np.zeros((2, 2, 2))
    f[0] = [[0.9, 1.0], [1.0, 1.0]]
    f[1] = 1.0 - f[0]
    # both markers of cell (0, 0) go 1 -> 0, but only 0.1 of material 1 is there
    out = transfer_fractions(g, f, x, y, np.array([0, 1]), np.array([1, 1]), np.array([0, 0]))
    np.testing.assert_allclose(out[:, 0, 0], [1.0, 0.0])
    np.testing.assert_array_equal(out[:, 1, 1], f[:, 1, 1])


def test_model_dataset_holds_the_fractions_by_material_name():
    m = _vortex_model(UpwindComposition(), n=8)
    m.step(0.01)
    ds = model_dataset(m.state)
    assert ds["material_fraction"].dims == ("material", "y_pressure", "x_pressure")
    assert list(ds["material"].values) == ["basement", "evaporite"]
    assert ds["material_fraction"].attrs["units"] == "1"


def test_model_without_composition_builds_and_reports_none_of_it():
    m = _vortex_model(None)
    before = m.markers.material.copy()
    r = m.step(0.01)
    assert "material_fraction" not in m.fields and m.composition is None and m.state.marker_weights() is None
    assert "composition" not in r.timings and "composition_substeps" not in r.info
    np.testing.assert_array_equal(m.markers.material, before)


@pytest.mark.parametrize("kwargs, match", [
    (dict(courant=0.0), r"courant must be in \(0, 1\]"),
    (dict(courant=1.5), r"courant must be in \(0, 1\].*got 1.5"),
    (dict(courant="fast"), r"courant must be in \(0, 1\].*'fast'"),
    (dict(courant=True), r"courant must be in \(0, 1\]"),
    (dict(inflow_fraction=[[1.0, 0.0]]), r"inflow_fraction must be a 1D sequence"),
    (dict(inflow_fraction=[0.5, 0.6]), r"inflow_fraction must sum to 1"),
    (dict(inflow_fraction=[1.5, -0.5]), r"inflow_fraction must be >= 0"),
    (dict(inflow_fraction=[np.nan, 1.0]), r"inflow_fraction"),
    (dict(interpolation="nearest"), r"interpolation must be one of 'cell', 'bilinear', got 'nearest'"),
])
def test_bad_parameters_are_refused(kwargs, match):
    with pytest.raises(ValueError, match=match):
        UpwindComposition(**kwargs)


def test_bad_model_inputs_are_refused():
    g, s = _layered(8)
    mats = load_materials(["basement", "evaporite"])
    with pytest.raises(ValueError, match=r"inflow_fraction must have one entry per material \(2\), got 3"):
        Model(g, s, mats, composition=UpwindComposition(inflow_fraction=[1.0, 0.0, 0.0]))
    with pytest.raises(TypeError, match="composition must be an UpwindComposition or None, got str"):
        Model(g, s, mats, composition="upwind")
    sparse = MarkerSwarm(np.array([0.1, 0.9]), np.array([0.1, 0.9]))
    with pytest.raises(ValueError, match=r"markers: 62 of 64 cells hold no marker"):
        Model(g, sparse, mats, composition=UpwindComposition())
    comp = UpwindComposition()
    f = comp.initial_fraction(g, s.x, s.y, s.material, 2)
    f[1, 3, 3] = np.nan
    vx, vy = vortex_flow(g, 1.0)
    with pytest.raises(ValueError, match="material_fraction must be finite, got 1 NaN"):
        comp.advance(g, f, vx, vy, 0.01)
    with pytest.raises(ValueError, match=r"material_fraction must have shape \(n_materials, 8, 8\)"):
        comp.advance(g, f[:, :4], vx, vy, 0.01)
    with pytest.raises(ValueError, match=r"fraction must have shape \(8, 8\)"):
        layer_metrics(g, f, 1.0)
    with pytest.raises(ValueError, match=r"initial_area must be > 0 m\^2, got 0.0"):
        layer_metrics(g, np.zeros((8, 8)), 0.0)


@pytest.mark.parametrize("interpolation", ["cell", "bilinear"])
def test_marker_material_is_the_largest_weight(interpolation):
    comp = UpwindComposition(interpolation=interpolation)
    g, s = _layered(8)
    rng = np.random.default_rng(3)
    f = rng.random((3, 8, 8))
    f /= f.sum(axis=0)
    np.testing.assert_array_equal(comp.marker_material(g, f, s.x, s.y),
                                  np.argmax(comp.at_markers(g, f, s.x, s.y), axis=0))


def test_plastic_fraction_of_a_mixture_is_the_weighted_mean_of_the_laws():
    rheology = {"law": "composite", "creep": [{"law": "constant", "eta0": 1e24}],
                "yield": {"law": "drucker-prager", "cohesion": 1e7, "friction_angle": 30.0}}
    mats = load_materials(["basement", "evaporite"], {"basement": {"rheology": rheology}})
    inputs = {"pressure": np.array([1e8, 1e8, 1e8]), "strain_rate_ii": np.array([1e-14, 1e-14, 1e-14])}
    plastic = mats.plastic_fraction(np.array([0, 0, 0]), inputs)
    assert np.all(plastic > 0.0)                       # above yield
    w = np.array([[1.0, 0.25, 0.0], [0.0, 0.75, 1.0]])
    np.testing.assert_allclose(mats.mixture_plastic_fraction(w, inputs), [plastic[0], 0.25 * plastic[1], 0.0],
                               rtol=1e-15)
    g, s = _layered(8)
    m = Model(g, s, mats, composition=UpwindComposition())
    plain = Model(g, s, mats)
    n = len(s)
    inputs = {k: np.full(n, v[0]) for k, v in inputs.items()}
    np.testing.assert_array_equal(m.state.marker_plastic_fraction(inputs), plain.state.marker_plastic_fraction(inputs))
