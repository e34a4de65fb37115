"""The analytic steady radiogenic geotherm (litholab.thermal.geotherm) and the section's initial geotherm family.

References: an independent fine finite-volume solve of ``-d/dz (k dT/dz) = H``
(scipy), the textbook formulas of Turcotte & Schubert (ch. 4) for uniform and
exponential heat production, and the linear profile of a column without heat
production.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.sparse.linalg import spsolve

from litholab.thermal.geotherm import ExponentialHeatProduction, SteadyGeotherm

T0, TA = 273.15, 1603.15          # 0 and 1330 degC (K)
L = 120e3                          # m
#: The layered crust of the section's verification case: 20 km of 2 uW/m^3, 15 km of 0.4 uW/m^3, mantle.
CRUST = dict(layer_bottoms=[20e3, 35e3], conductivity=[3.0, 2.5, 3.0], heat_production=[2e-6, 0.4e-6, 0.0])


def _geotherm(**kwargs) -> SteadyGeotherm:
    args = dict(CRUST, lithosphere_thickness=L, surface_temperature=T0, asthenosphere_temperature=TA)
    args.update(kwargs)
    return SteadyGeotherm(**args)


def _finite_volume(n: int, conductivity, heat_production) -> tuple[np.ndarray, np.ndarray]:
    """Steady ``-d/dz (k dT/dz) = H`` on ``n`` cells over ``[0, L]``, T0 and TA at the ends (second order).

    ``conductivity(z)`` and ``heat_production(z)`` are sampled at the faces
    (cell edges between nodes) and integrated over each node's control
    volume by the midpoint rule of its two halves.
    """
    z = np.linspace(0.0, L, n + 1)
    dz = L / n
    faces = 0.5 * (z[1:] + z[:-1])
    g = conductivity(faces) / dz
    source = np.zeros(n + 1)
    quarter = 0.25 * dz
    source[1:-1] = 0.5 * dz * (heat_production(z[1:-1] - quarter) + heat_production(z[1:-1] + quarter))
    diag = np.zeros(n + 1)
    diag[:-1] += g
    diag[1:] += g
    A = sp.diags([diag, -g, -g], [0, 1, -1], format="lil")
    A[0, :] = 0.0
    A[-1, :] = 0.0
    A[0, 0] = A[-1, -1] = 1.0
    source[0], source[-1] = T0, TA
    return z, spsolve(A.tocsr(), source)


def _layered(values, bottoms):
    return lambda z: np.asarray(values)[np.searchsorted(bottoms, z, side="right")]


@pytest.mark.parametrize("exponential", [None, ExponentialHeatProduction(3e-6, 10e3, 35e3)])
def test_analytic_against_a_fine_finite_volume_solve(exponential):
    """The closed form against scipy's sparse solve of the conservative discretisation, at second order."""
    geo = _geotherm(exponential=exponential)
    k = _layered(CRUST["conductivity"], CRUST["layer_bottoms"])
    H = _layered(CRUST["heat_production"], CRUST["layer_bottoms"])
    if exponential is not None:
        layered_H = H
        H = lambda z: np.where(z < 35e3, 3e-6 * np.exp(-z / 10e3), layered_H(z))
    errors = []
    for n in (1200, 2400):       # 100 and 50 m: the interfaces at 20 and 35 km lie on nodes
        z, T = _finite_volume(n, k, H)
        errors.append(float(np.max(np.abs(T - geo.temperature(z)))))
    if exponential is None:
        # piecewise-constant k and H with the interfaces on nodes: the scheme is exact for piecewise quadratics
        assert errors[1] < 1e-7 * TA
    else:
        # the midpoint rule of exp(-z / h_r): error ~ dz^2 H0 L^2 / (24 k h_r^2) < 0.1 K at 100 m, order 2
        assert errors[0] < 0.1
        assert np.log2(errors[0] / errors[1]) == pytest.approx(2.0, abs=0.1)


def test_temperature_and_heat_flow_are_continuous_at_the_interfaces():
    geo = _geotherm(exponential=ExponentialHeatProduction(2.5e-6, 8e3, 15e3))
    k = np.array(CRUST["conductivity"])
    for z_i, k_above, k_below in ((15e3, 3.0, 3.0), (20e3, k[0], k[1]), (35e3, k[1], k[2])):
        dz = 0.01
        t = geo.temperature([z_i - 2 * dz, z_i - dz, z_i, z_i + dz, z_i + 2 * dz])
        assert t[2] == pytest.approx(geo.temperature([z_i - 1e-9])[0], abs=1e-6)
        # second-order one-sided gradients on each side, times the side's conductivity
        q_above = k_above * (3 * t[2] - 4 * t[1] + t[0]) / (2 * dz)
        q_below = k_below * (-3 * t[2] + 4 * t[3] - t[4]) / (2 * dz)
        assert q_above == pytest.approx(q_below, rel=1e-6)
        assert q_below == pytest.approx(geo.heat_flow([z_i])[0], rel=1e-6)
    assert geo.heat_flow([0.0])[0] == pytest.approx(geo.surface_heat_flow)
    assert geo.heat_flow([L])[0] == pytest.approx(geo.mantle_heat_flow)


def test_heat_flow_balance_is_the_column_heat_production():
    """q_s - q_m is the heat produced in the column, layer by layer (energy conservation)."""
    geo = _geotherm()
    produced = 2e-6 * 20e3 + 0.4e-6 * 15e3
    assert geo.surface_heat_flow - geo.mantle_heat_flow == pytest.approx(produced, rel=1e-12)


def test_exponential_heat_production_against_the_textbook_formula():
    """Turcotte & Schubert: T = T0 + q_m z / k + H0 h_r^2 (1 - exp(-z/h_r)) / k with q_m = q_s - H0 h_r."""
    k, h0, hr = 2.5, 3e-6, 10e3
    geo = SteadyGeotherm([], [k], [0.0], L, T0, TA, exponential=ExponentialHeatProduction(h0, hr, L))
    # T(L) = TA fixes q_s: k (TA - T0) = (q_s - H0 h_r) L + H0 h_r^2 (1 - exp(-L/h_r))
    qs = (k * (TA - T0) - h0 * hr**2 * (1 - np.exp(-L / hr))) / L + h0 * hr
    assert geo.surface_heat_flow == pytest.approx(qs, rel=1e-12)
    z = np.linspace(0.0, L, 241)
    textbook = T0 + (qs - h0 * hr) * z / k + h0 * hr**2 * (1 - np.exp(-z / hr)) / k
    np.testing.assert_allclose(geo.temperature(z), textbook, rtol=1e-12)
    # the exponential region ending at the bottom of a layer: below it the layer's own production
    cut = SteadyGeotherm([35e3], [k, k], [1e-6, 0.0], L, T0, TA, exponential=ExponentialHeatProduction(h0, hr, 35e3))
    assert cut.heat_production_at([0.0, 34.999e3, 35e3])[0] == pytest.approx(h0)
    assert cut.heat_production_at([35e3])[0] == 0.0
    assert cut.surface_heat_flow - cut.mantle_heat_flow == pytest.approx(h0 * hr * (1 - np.exp(-3.5)), rel=1e-12)


def test_without_heat_production_the_geotherm_is_linear():
    uniform = SteadyGeotherm([20e3, 35e3], [3.0] * 3, [0.0] * 3, L, T0, TA)
    z = np.linspace(0.0, L, 97)
    np.testing.assert_allclose(uniform.temperature(z), T0 + (TA - T0) * z / L, rtol=1e-13)
    assert uniform.surface_heat_flow == pytest.approx(3.0 * (TA - T0) / L, rel=1e-13)
    # layers of different conductivity: piecewise linear, the heat flow over the summed resistance
    layered = SteadyGeotherm([20e3, 35e3], [3.0, 2.5, 3.0], [0.0] * 3, L, T0, TA)
    q = (TA - T0) / (20e3 / 3.0 + 15e3 / 2.5 + 85e3 / 3.0)
    assert layered.surface_heat_flow == pytest.approx(q, rel=1e-13)
    assert layered.temperature([20e3])[0] == pytest.approx(T0 + q * 20e3 / 3.0, rel=1e-13)


def test_below_the_lithosphere_the_adiabat():
    geo = _geotherm(adiabatic_gradient=0.5e-3)
    np.testing.assert_allclose(geo.temperature([L, L + 80e3]), [TA, TA + 40.0], rtol=1e-13)


def test_textbook_two_layer_surface_heat_flow():
    """A radiogenic layer of thickness h over a mantle of the same k (the T&S 4-31 form of VERIFICATION.md).

    T(z) = T0 + (q_m + A h) z / k - A z^2 / (2 k) for z <= h, linear below,
    and T(L) = T_a: q_m = (k (T_a - T0) - A h^2 / 2) / L
    = (3 * 1330 - 2e-6 * 20e3^2 / 2) / 120e3 = 3590 / 120e3 W/m^2, q_s = q_m + A h = q_m + 0.04 W/m^2.
    """
    geo = SteadyGeotherm([20e3], [3.0, 3.0], [2e-6, 0.0], L, T0, TA)
    assert geo.mantle_heat_flow == pytest.approx(3590.0 / 120e3, rel=1e-13)
    assert geo.surface_heat_flow == pytest.approx(3590.0 / 120e3 + 0.04, rel=1e-13)
    t_h = T0 + (3590.0 / 120e3 + 0.04) * 20e3 / 3.0 - 2e-6 * 20e3**2 / 6.0
    assert geo.temperature([20e3])[0] == pytest.approx(t_h, rel=1e-13)


def test_orogen_surface_heat_flow():
    """The section's crust: q_s = (T_a - T0 + int_0^L P/k dz) / int_0^L dz/k, worked by hand (mW/m^2)."""
    # int P/k: 2e-6 * 20e3^2 / 2 / 3 + (0.04 * 15e3 + 0.4e-6 * 15e3^2 / 2) / 2.5 + 0.046 * 85e3 / 3
    resistance = 20e3 / 3.0 + 15e3 / 2.5 + 85e3 / 3.0
    by_hand = (1330.0 + 400.0 / 3.0 + 645.0 / 2.5 + 3910.0 / 3.0) / resistance
    geo = _geotherm()
    assert geo.surface_heat_flow == pytest.approx(by_hand, rel=1e-13)
    assert 0.055 < geo.surface_heat_flow < 0.075      # an orogen's surface heat flow


@pytest.mark.parametrize("kwargs, message", [
    ({"layer_bottoms": [-5e3, 35e3]}, r"layer_bottoms must be > 0 m"),
    ({"layer_bottoms": [35e3, 20e3]}, r"layer_bottoms must be strictly increasing"),
    ({"conductivity": [3.0, 2.5]}, r"conductivity must have one value per layer \(3"),
    ({"conductivity": [3.0, 0.0, 3.0]}, r"conductivity must be > 0 W/m/K"),
    ({"heat_production": [2e-6, -1e-7, 0.0]}, r"heat_production must be >= 0 W/m\^3"),
    ({"lithosphere_thickness": -120e3}, r"lithosphere_thickness must be > 0 m, got -120000.0"),
    ({"asthenosphere_temperature": 200.0}, r"asthenosphere_temperature must be above surface_temperature"),
    ({"surface_temperature": float("nan")}, r"surface_temperature must be finite"),
    ({"adiabatic_gradient": -1e-4}, r"adiabatic_gradient must be >= 0 K/m"),
    ({"heat_production": [50e-6, 0.4e-6, 0.0]}, r"mantle heat flow would be .* < 0"),
    ({"exponential": (3e-6, 10e3, 35e3)}, r"exponential must be an ExponentialHeatProduction"),
])
def test_bad_input_is_refused(kwargs, message):
    with pytest.raises((ValueError, TypeError), match=message):
        _geotherm(**kwargs)


def test_bad_depths_and_exponential_are_refused():
    geo = _geotherm()
    with pytest.raises(ValueError, match=r"depth must be >= 0 m"):
        geo.temperature([-1.0])
    with pytest.raises(ValueError, match=r"depth must be <= lithosphere_thickness"):
        geo.heat_flow([L + 1.0])
    with pytest.raises(ValueError, match=r"exponential heat production length_scale must be > 0 m"):
        ExponentialHeatProduction(3e-6, 0.0, 35e3)


# --- the section's initial geotherm (family initial_geotherm) -------------------------------------------------

SECTION_LAYERS = (("basement", 20e3), ("lower_crust", 35e3), ("mantle", None))
RADIOGENIC = {"kind": "steady_radiogenic", "lithosphere_thickness": L, "asthenosphere_temperature": TA}


def _table():
    from litholab.materials import load_materials

    return load_materials(["basement", "lower_crust", "mantle", "sediment", "sticky_air"])


def _build(surface=(0.0, 0.0), **kwargs):
    from litholab.model.section import build_section

    args = dict(depth=L, air_thickness=10e3, number_of_columns=4, number_of_rows=26, layers=SECTION_LAYERS,
                materials=_table(), flow="kinematic", markers_per_cell=4)
    args.update(kwargs)
    return build_section([0.0, 20e3], list(surface), **args)


def _rock(sec):
    sw = sec.model.markers
    rock = sw.material != sec.air
    below = np.interp(sw.x, sec.surface.x, sec.surface.height) - sw.y
    return sw, rock, below


def test_the_default_geotherm_is_the_linear_one_of_before():
    from litholab.model.section import linear_geotherm

    sec = _build()
    sw, rock, below = _rock(sec)
    surface = np.interp(sw.x, sec.surface.x, sec.surface.height)
    expected = linear_geotherm(below, surface, L, 273.15, 1573.15)
    np.testing.assert_array_equal(sw["temperature"][rock], expected[rock])
    assert np.all(sw["temperature"][~rock] == 273.15)
    assert sec.model.thermal.bc.bottom.value == 1573.15
    named = _build(geotherm="linear")
    np.testing.assert_array_equal(named.model.markers["temperature"], sw["temperature"])


def test_steady_radiogenic_markers_and_base_follow_the_analytic_column():
    """Rock markers at depth z below a sloping surface take T(z); the base takes T(h + depth) at each node."""
    depth = 130e3
    sec = _build(surface=(0.0, 2e3), depth=depth, geotherm=RADIOGENIC)
    profile = sec.geotherm.profile
    assert profile.surface_heat_flow == pytest.approx(_geotherm().surface_heat_flow, rel=1e-13)
    sw, rock, below = _rock(sec)
    np.testing.assert_allclose(sw["temperature"][rock], profile.temperature(below[rock]), rtol=1e-13)
    assert np.all(sw["temperature"][~rock] == T0)
    g = sec.grid
    base = sec.model.thermal.bc.bottom.value
    h = np.interp(g.x_nodes, [0.0, 20e3], [0.0, 2e3])
    np.testing.assert_allclose(base, TA + 0.4e-3 * (h + depth - L), rtol=1e-13)   # the adiabat below L
    assert base[-1] - base[0] == pytest.approx(0.4e-3 * 2e3)


def test_the_basal_temperature_rule():
    """None takes the geotherm's base; a given value must agree with it; a disagreeing one is refused."""
    assert _build(geotherm=RADIOGENIC).model.thermal.bc.bottom.value == pytest.approx(TA)
    assert _build(geotherm=RADIOGENIC, basal_temperature=TA).model.thermal.bc.bottom.value == pytest.approx(TA)
    with pytest.raises(ValueError, match=r"basal_temperature = 1573.15 K \(1300 degC\) disagrees with the "
                                         r"steady_radiogenic geotherm at the box base \(1603.15 K\)"):
        _build(geotherm=RADIOGENIC, basal_temperature=1573.15)
    # with initial_temperature the base is basal_temperature, as before (1573.15 K when None)
    sec = _build(initial_temperature=lambda x, y: np.full_like(x, 500.0))
    assert sec.model.thermal.bc.bottom.value == 1573.15


def test_exponential_heat_production_through_the_options():
    options = dict(RADIOGENIC, surface_heat_production=3e-6, heat_production_length_scale=10e3,
                   heat_production_bottom=35e3)
    sec = _build(geotherm=options)
    direct = _geotherm(exponential=ExponentialHeatProduction(3e-6, 10e3, 35e3))
    assert sec.geotherm.profile.surface_heat_flow == pytest.approx(direct.surface_heat_flow, rel=1e-13)


def test_a_crust_only_box_with_the_rock_below_given_is_the_full_column():
    """35 km of crust over ``conductivity_below`` / ``heat_production_below``: the same profile as a box holding
    the mantle layer down to L (the rock below the box base is the column's last layer)."""
    table = _table()
    mantle = table[table.id("mantle")]
    full = _build(geotherm=RADIOGENIC).geotherm.profile
    below = dict(RADIOGENIC, conductivity_below=mantle.thermal_conductivity,
                 heat_production_below=mantle.heat_production)
    crust = _build(depth=35e3, layers=SECTION_LAYERS[:2], geotherm=below, number_of_rows=8).geotherm.profile
    z = np.linspace(0.0, 130e3, 27)
    np.testing.assert_allclose(crust.temperature(z), full.temperature(z), rtol=1e-13)
    assert crust.surface_heat_flow == pytest.approx(full.surface_heat_flow, rel=1e-13)
    # a uniform H below the box, with both end temperatures fixed, raises q_s by (H d^2 / 2 k) / sum(d_i / k_i)
    # (Turcotte & Schubert, ch. 4: the layer's own parabola over the column's thermal resistance)
    hot = dict(below, heat_production_below=1e-7)
    hotter = _build(depth=35e3, layers=SECTION_LAYERS[:2], geotherm=hot, number_of_rows=8).geotherm.profile
    k = [table[table.id(name)].thermal_conductivity for name in ("basement", "lower_crust", "mantle")]
    d = np.array([20e3, 15e3, L - 35e3])
    rise = 1e-7 * d[-1] ** 2 / (2 * k[-1]) / np.sum(d / np.array(k))
    assert hotter.surface_heat_flow - crust.surface_heat_flow == pytest.approx(rise, rel=1e-10)


@pytest.mark.parametrize("geotherm, message", [
    (dict(RADIOGENIC, heat_production_below=1e-6), r"geotherm\['heat_production_below'\] .* give "
                                                   r"conductivity_below with it"),
    (dict(RADIOGENIC, conductivity_below=-3.0), r"geotherm\['conductivity_below'\] must be > 0 W/m/K, got -3.0"),
    (dict(RADIOGENIC, conductivity_below=3.0, heat_production_below=-1e-6),
     r"geotherm\['heat_production_below'\] must be >= 0 W/m\^3"),
    (dict(RADIOGENIC, conductivity_below=3.0, lithosphere_thickness=30e3),
     r"lithosphere_thickness = 30000.0 m must lie below the box base \(35000 m"),
])
def test_bad_rock_below_the_box_is_refused(geotherm, message):
    with pytest.raises(ValueError, match=message):
        _build(depth=35e3, layers=SECTION_LAYERS[:2], geotherm=geotherm, number_of_rows=8)


@pytest.mark.parametrize("kwargs, error, message", [
    ({"geotherm": dict(RADIOGENIC, lithosphere_thickness=-1.0)}, ValueError,
     r"geotherm\['lithosphere_thickness'\] must be > 0 m, got -1.0"),
    ({"geotherm": dict(RADIOGENIC, lithosphere_thickness=150e3)}, ValueError,
     r"geotherm\['lithosphere_thickness'\] = 150000.0 m is deeper than the box"),
    ({"geotherm": dict(RADIOGENIC, asthenosphere_temperature=200.0)}, ValueError,
     r"geotherm\['asthenosphere_temperature'\] must be above surface_temperature \(273.15 K\), got 200.0 K"),
    ({"geotherm": dict(RADIOGENIC, adiabatic_gradient=-1e-4)}, ValueError,
     r"geotherm\['adiabatic_gradient'\] must be >= 0 K/m"),
    ({"geotherm": dict(RADIOGENIC, lithosphere_thicknes=120e3)}, ValueError,
     r"geotherm: unknown key\(s\) \['lithosphere_thicknes'\] for kind 'steady_radiogenic'"),
    ({"geotherm": {"kind": "linear", "lithosphere_thickness": 120e3}}, ValueError,
     r"unknown key\(s\) \['lithosphere_thickness'\] for kind 'linear'; it takes kind$"),
    ({"geotherm": {"lithosphere_thickness": 120e3}}, ValueError, r"geotherm must name its kind"),
    ({"geotherm": "radiogenic"}, ValueError,
     r"geotherm kind must be one of 'linear', 'steady_radiogenic', got 'radiogenic'"),
    ({"geotherm": 3}, TypeError, r"geotherm must be a name of the family initial_geotherm"),
    ({"geotherm": dict(RADIOGENIC, surface_heat_production=3e-6)}, ValueError,
     r"exponential heat production needs .* together; .* missing \['heat_production_length_scale', "
     r"'heat_production_bottom'\]"),
    ({"geotherm": dict(RADIOGENIC, surface_heat_production=3e-6, heat_production_length_scale=0.0,
                       heat_production_bottom=35e3)}, ValueError,
     r"geotherm\['heat_production_length_scale'\] must be > 0 m"),
    ({"geotherm": "steady_radiogenic", "initial_temperature": lambda x, y: x}, ValueError,
     r"give geotherm or initial_temperature, not both"),
    ({"geotherm": "steady_radiogenic", "thermal": False}, ValueError, r"with thermal=False give geotherm=None"),
    ({"geotherm": dict(RADIOGENIC, lithosphere_thickness="120 km")}, TypeError,
     r"geotherm\['lithosphere_thickness'\] must be a number, got '120 km'"),
])
def test_bad_geotherm_options_are_refused(kwargs, error, message):
    with pytest.raises(error, match=message):
        _build(**kwargs)


def test_the_family_lists_both_members():
    from litholab.registry import describe

    members = describe("initial_geotherm")
    assert list(members)[:2] == ["linear", "steady_radiogenic"] and all(members.values())


# --- the surface heat flow of a section -------------------------------------------------------------------------

@pytest.mark.parametrize("height", [0.0, 1.7e3])
def test_surface_heat_flow_is_exact_for_a_quadratic_geotherm(height):
    """k dT/dz at the surface of T = T0 + a z - b z^2 (z below the surface), on or between node rows.

    The one-row difference it replaced is off by k b dy (= H dy / 2 for b = H / (2 k)).
    """
    sec = _build(surface=(height, height))
    g = sec.grid
    k, H = 3.0, 2e-6                    # the basement at the surface
    a, b = 0.025, H / (2 * k)
    z = height - g.y_nodes[:, None] + 0.0 * g.x_nodes[None, :]
    T = T0 + a * z - b * z**2
    rock = sec.surface_rock()
    assert np.all(rock == sec.materials.id("basement"))
    np.testing.assert_allclose(sec.surface_heat_flow(rock, T), k * a, rtol=1e-10)
    from litholab.markers import grid_to_markers

    t0, t1 = (grid_to_markers(g, "basic", T, sec.surface.x, sec.surface.height - j * g.dy) for j in (0, 1))
    np.testing.assert_allclose(k * a - k * (t1 - t0) / g.dy, H * g.dy / 2, rtol=1e-9)


def test_marker_surface_heat_flow_is_exact_for_quadratic_marker_temperatures_under_a_sloping_surface():
    """The rock markers' T = T0 + a d - b d^2 (d below the surface): k a at every sample, on a surface that
    crosses node rows; the grid stencil on the markers' transfer of the same field reads the cut nodes' kink."""
    from litholab.model.section import build_section

    x = np.linspace(0.0, 20e3, 9)
    sec = build_section(x, 1.7e3 * x / 20e3, depth=L, air_thickness=10e3, number_of_columns=8, number_of_rows=26,
                        layers=SECTION_LAYERS, materials=_table(), flow="kinematic", markers_per_cell=16)
    k, H = 3.0, 2e-6
    a, b = 0.025, H / (2 * k)
    sw, rock, below = _rock(sec)
    sw.properties["temperature"] = np.where(rock, T0 + a * below - b * below**2, T0)
    surface_rock = sec.surface_rock()
    np.testing.assert_allclose(sec.marker_surface_heat_flow(surface_rock), k * a, rtol=1e-9)
    grid_read = sec.surface_heat_flow(surface_rock, sec.grid_temperature())
    assert np.all(grid_read < 0.9 * k * a)
    # a band too thin for eight markers at some samples: those take the nearest full sample's value
    thin = 0.45
    d = (np.interp(sw.x, sec.surface.x, sec.surface.height) - sw.y) / sec.grid.dy
    counts = np.bincount(np.searchsorted(0.5 * (sec.surface.x[1:] + sec.surface.x[:-1]), sw.x[rock & (d < thin)]),
                         minlength=sec.surface.x.size)
    assert (counts < 8).any() and (counts >= 8).any()
    np.testing.assert_allclose(sec.marker_surface_heat_flow(surface_rock, band=thin), k * a, rtol=1e-6)


# --- the component's pass-through (degC) ------------------------------------------------------------------------

def _component(**kwargs):
    from landlab import RasterModelGrid

    from litholab.components import LithosphereSection

    grid = RasterModelGrid((3, 5), xy_spacing=5e3)
    grid.add_zeros("topographic__elevation", at="node")
    args = dict(flow="kinematic", depth=L, air_thickness=10e3, number_of_rows=26, layers=list(SECTION_LAYERS),
                markers_per_cell=4)
    args.update(kwargs)
    return LithosphereSection(grid, **args)


def test_component_takes_the_asthenosphere_temperature_in_degc():
    sec = _component(geotherm={"kind": "steady_radiogenic", "lithosphere_thickness": L,
                               "asthenosphere_temperature": 1330.0})
    profile = sec.section.geotherm.profile
    assert profile.asthenosphere_temperature == pytest.approx(TA)
    assert profile.surface_temperature == pytest.approx(T0)
    assert sec.model.thermal.bc.bottom.value == pytest.approx(TA)
    # the default basal temperature of the linear geotherm is 1300 degC, as before
    assert _component().model.thermal.bc.bottom.value == pytest.approx(1573.15)


@pytest.mark.parametrize("kwargs, message", [
    ({"geotherm": {"kind": "steady_radiogenic", "asthenosphere_temperature": -5.0}},
     r"geotherm\['asthenosphere_temperature'\] must be above surface_temperature \(0.0 degC\), got -5.0 degC"),
    ({"geotherm": {"kind": "steady_radiogenic", "asthenosphere_temperature": -300.0}},
     r"geotherm\['asthenosphere_temperature'\] must be > -273.15 degC"),
    ({"geotherm": {"kind": "steady_radiogenic", "lithosphere_thickness": L}, "basal_temperature": 1300.0},
     r"basal_temperature = 1573.15 K \(1300 degC\) disagrees"),
    ({"geotherm": {"kind": "steady_radiogenic", "asthenosphere_temperature": "hot"}},
     r"geotherm\['asthenosphere_temperature'\] must be a number \(degC\), got 'hot'"),
])
def test_component_refuses_bad_geotherms(kwargs, message):
    with pytest.raises((ValueError, TypeError), match=message):
        _component(**kwargs)
