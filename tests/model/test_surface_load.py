"""The surface load finer than the markers: the chain rule of the vy density (litholab.model.surface_load)."""

from types import SimpleNamespace

import numpy as np
import pytest

from litholab.grid import StaggeredGrid
from litholab.markers import MarkerSwarm, markers_to_grid
from litholab.materials import Material, MaterialTable
from litholab.model import ModelState, StokesFlow, Thermal, UpwindComposition
from litholab.model.section import SECTION_STOKES_DEFAULTS, stokes_flow
from litholab.model.surface_load import chain_density, surface_conductivity, surface_heat_content, surface_load_density
from litholab.registry import names
from litholab.surface import InterfaceChain, fraction_below
from litholab.verify import section_load

RHO_ROCK, RHO_AIR = 3000.0, 1.0


def _table(alpha_rock=0.0, air_heat_capacity=1.0):
    return MaterialTable([Material("air", density=RHO_AIR, thermal_conductivity=1.0, heat_capacity=air_heat_capacity),
                          Material("rock", density=RHO_ROCK, thermal_conductivity=1.0, heat_capacity=1.0,
                                   thermal_expansion=alpha_rock)])


def _sides(grid, chain_x, chain_h, per_cell=16, jitter=0.5):
    """Markers rock (id 1) below the chain and air (id 0) above it."""
    sw = MarkerSwarm.regular(grid, per_cell, jitter=jitter, seed=3)
    sw.material = (sw.y < np.interp(sw.x, chain_x, chain_h)).astype(np.int32)
    return sw


def _chain_rule(grid, chain_x, chain_h, sw):
    rho = np.where(sw.material == 1, RHO_ROCK, RHO_AIR)
    return chain_density(grid, chain_x, chain_h, sw.x, sw.y, rho, rho, (sw.material == 1).astype(float))


def test_flat_chain_in_a_cell_gives_the_exact_mass_per_column_and_ignores_markers_across_it():
    g = StaggeredGrid(3, 4, width=3.0, height=4.0)         # vy nodes at y = 0, 1, 2, 3, 4
    h = 1.7                                                # cuts the node at y = 2: f = (1.7 - 1.5) / 1 = 0.2
    xs, hs = [0.0, 3.0], [h, h]
    sw = _sides(g, xs, hs)
    rho = _chain_rule(g, xs, hs, sw)
    expected_rows = [RHO_ROCK, RHO_ROCK, 0.2 * RHO_ROCK + 0.8 * RHO_AIR, RHO_AIR, RHO_AIR]
    np.testing.assert_allclose(rho, np.repeat(np.array(expected_rows)[:, None], 3, axis=1), rtol=1e-14)
    # the node at y = 1 lies wholly below the chain, but its bilinear stencil (y in [0, 2]) reaches the air
    # markers above 1.7: the marker mean is lighter there, the chain rule counts that air only at y = 2
    marker_rho, _ = markers_to_grid(g, "vy", sw.x, sw.y, np.where(sw.material == 1, RHO_ROCK, RHO_AIR))
    assert np.all(marker_rho[1] < RHO_ROCK)
    # mass per unit area of each column of control intervals [y0 - dy/2, y1 + dy/2]
    exact = RHO_ROCK * (h - (g.y0 - 0.5 * g.dy)) + RHO_AIR * (g.y1 + 0.5 * g.dy - h)
    np.testing.assert_allclose(rho.sum(axis=0) * g.dy, exact, rtol=1e-14)


def test_column_load_of_a_tilted_chain_equals_the_integral_of_its_geometry():
    g = StaggeredGrid(8, 6, width=8e3, height=6e3, x0=-1e3, y0=-4e3)
    xs = np.linspace(g.x0, g.x1, 5)
    hs = -1.3e3 + 0.21 * (xs - g.x0)                        # one straight line, crossing rows across the section
    sw = _sides(g, xs, hs, per_cell=25)
    rho = _chain_rule(g, xs, hs, sw)
    # the area of rock under a straight chain over one column is dx times its height at the column's centre
    edges = g.x_nodes
    rock_area = 0.5 * (np.interp(edges[:-1], xs, hs) + np.interp(edges[1:], xs, hs)) - (g.y0 - 0.5 * g.dy)
    column = g.height + g.dy
    exact = RHO_ROCK * rock_area + RHO_AIR * (column - rock_area)
    np.testing.assert_allclose(rho.sum(axis=0) * g.dy, exact, rtol=1e-13)
    f = fraction_below(g, "vy", xs, hs)
    assert np.any((f > 0) & (f < 1))
    np.testing.assert_allclose(rho, f * RHO_ROCK + (1 - f) * RHO_AIR, rtol=1e-13)


def test_a_node_without_rock_markers_takes_the_rock_density_below_it():
    g = StaggeredGrid(2, 4, width=2.0, height=4.0)
    xs, hs = [0.0, 2.0], [2.2, 2.2]                         # cuts the node at y = 2 (f = 0.7)
    sw = _sides(g, xs, hs, jitter=0.0)
    rock_rho = np.where(sw.y < 1.0, 2000.0, RHO_ROCK)       # the rock below y = 1 is lighter
    keep = ~((sw.material == 1) & (sw.y >= 1.0))            # no rock marker reaches the nodes at y = 2 and above
    rho = chain_density(g, xs, hs, sw.x[keep], sw.y[keep], rock_rho[keep], np.full(keep.sum(), RHO_AIR),
                        (sw.material[keep] == 1).astype(float))
    below, _ = markers_to_grid(g, "vy", sw.x[keep & (sw.material == 1)], sw.y[keep & (sw.material == 1)],
                               rock_rho[keep & (sw.material == 1)], fill=np.nan)
    np.testing.assert_allclose(rho[2], 0.7 * below[1] + 0.3 * RHO_AIR)


def test_state_density_has_the_thermal_expansion_and_an_eulerian_composition_does_not_double_count_air():
    g = StaggeredGrid(4, 5, width=4e3, height=5e3)
    xs = np.linspace(0.0, 4e3, 9)
    hs = 2.6e3 + 150.0 * np.sin(xs / 700.0)
    sw = _sides(g, xs, hs)
    T = np.full(len(sw), 1273.0)
    alpha = 3e-5
    surface = SimpleNamespace(chain=InterfaceChain(xs, hs), air=0)
    hot = RHO_ROCK * (1 - alpha * (1273.0 - 273.0))
    for composition in (None, UpwindComposition()):
        state = ModelState(g, sw, _table(alpha), composition=composition, surface=surface)
        if composition is not None:    # cut cells hold both air and rock: every marker there is a mixture
            state.fields["material_fraction"] = composition.initial_fraction(g, sw.x, sw.y, sw.material, 2)
            assert np.any(np.abs(state.marker_weights()[0] - 0.5) < 0.5)
        rho = surface_load_density(state, T, 273.0)
        f = fraction_below(g, "vy", xs, hs)
        np.testing.assert_allclose(rho, f * hot + (1 - f) * RHO_AIR, rtol=1e-12)


def test_heat_content_of_a_node_below_the_surface_ignores_the_air_markers_heat_capacity():
    g = StaggeredGrid(3, 4, width=3.0, height=4.0)         # basic nodes at y = 0 .. 4
    h = 1.7                                                # cuts the node at y = 2 (f = 0.2)
    xs, hs = [0.0, 3.0], [h, h]
    sw = _sides(g, xs, hs)
    T = np.where(sw.material == 1, 400.0 + 10.0 * sw.y, 273.0)
    air_rho_c = 1e9 * RHO_AIR                              # a sticky air of large heat capacity
    state = ModelState(g, sw, _table(air_heat_capacity=1e9), surface=SimpleNamespace(chain=InterfaceChain(xs, hs),
                                                                                       air=0))
    rho_c, T_node = surface_heat_content(state, T)
    rock = sw.material == 1
    T_rock, _ = markers_to_grid(g, "basic", sw.x[rock], sw.y[rock], T[rock], fill=np.nan)
    np.testing.assert_allclose(rho_c[:2], RHO_ROCK, rtol=1e-14)          # y = 0, 1 lie wholly in the rock
    np.testing.assert_allclose(T_node[:2], T_rock[:2], rtol=1e-14)       # ... and average its markers only
    f = 0.2
    np.testing.assert_allclose(rho_c[2], f * RHO_ROCK + (1 - f) * air_rho_c, rtol=1e-14)
    np.testing.assert_allclose(T_node[2], (f * RHO_ROCK * T_rock[2] + (1 - f) * air_rho_c * 273.0) / rho_c[2],
                               rtol=1e-12)
    np.testing.assert_allclose(T_node[3:], 273.0, rtol=1e-14)


def test_conductivity_below_the_surface_is_the_rocks_and_the_cut_node_mixes_resistances():
    """A sticky air of k = 20 W/m/K over rock of 2.5: nodes below the chain take 2.5 although their stencil
    reaches air markers; the cut node (f = 0.2) is the harmonic mean 1 / (f / k_rock + (1 - f) / k_air)."""
    g = StaggeredGrid(3, 4, width=3.0, height=4.0)
    xs, hs = [0.0, 3.0], [1.7, 1.7]
    sw = _sides(g, xs, hs)
    table = MaterialTable([Material("air", density=RHO_AIR, thermal_conductivity=20.0, heat_capacity=1.0),
                           Material("rock", density=RHO_ROCK, thermal_conductivity=2.5, heat_capacity=1.0)])
    state = ModelState(g, sw, table, surface=SimpleNamespace(chain=InterfaceChain(xs, hs), air=0))
    k = surface_conductivity(state)
    marker_k, _ = markers_to_grid(g, "basic", sw.x, sw.y, np.where(sw.material == 1, 2.5, 20.0))
    assert np.all(marker_k[1] > 2.5)                       # the marker mean lets the air into the rock node at y = 1
    np.testing.assert_allclose(k[:2], 2.5, rtol=1e-14)
    np.testing.assert_allclose(k[2], 1.0 / (0.2 / 2.5 + 0.8 / 20.0), rtol=1e-14)
    np.testing.assert_allclose(k[3:], 20.0, rtol=1e-14)


def test_surface_heat_flow_rises_after_a_drop_below_one_marker_spacing():
    """Removing a warm layer steepens the surface gradient: k G < q(t) <= k G (1 + delta / sqrt(pi kappa t))."""
    info = section_load._heat_run(20, "chain")
    assert info["drop_m"] < section_load.marker_spacing(info["h"], section_load.HEAT_MARKERS_PER_CELL)
    assert info["steady_heat_flow"] < info["heat_flow"] <= info["reference"]


def test_chain_load_needs_a_surface_process_with_an_air_id():
    g = StaggeredGrid(2, 2, width=1.0, height=1.0)
    sw = MarkerSwarm.regular(g, 4)
    with pytest.raises(ValueError, match=r"surface_load='chain'\) needs the model's surface process"):
        surface_load_density(ModelState(g, sw, _table()))
    chain = InterfaceChain([0.0, 1.0], [0.5, 0.5])
    with pytest.raises(ValueError, match=r"surface process's air material id .*got None"):
        surface_load_density(ModelState(g, sw, _table(), surface=SimpleNamespace(chain=chain)))


def test_bad_inputs_are_refused_by_name():
    g = StaggeredGrid(2, 2, width=1.0, height=1.0)
    x = y = np.full(3, 0.5)
    rho = np.ones(3)
    with pytest.raises(ValueError, match=r"rock_weight must lie in \[0, 1\]"):
        chain_density(g, [0.0, 1.0], [0.5, 0.5], x, y, rho, rho, np.array([0.0, 1.5, 1.0]))
    with pytest.raises(ValueError, match=r"air_density must have one entry per marker, shape \(3,\)"):
        chain_density(g, [0.0, 1.0], [0.5, 0.5], x, y, rho, rho[:2], rho)
    with pytest.raises(ValueError, match="chain_x must be non-decreasing"):
        chain_density(g, [1.0, 0.0], [0.5, 0.5], x, y, rho, rho, rho)


def test_option_is_a_registry_family_refused_when_misspelt():
    assert names("surface_load") == ("markers", "chain")
    assert StokesFlow().surface_load == "markers"            # Stokes-only numbers stay the marker rule's
    assert SECTION_STOKES_DEFAULTS["surface_load"] == "chain"
    g = StaggeredGrid(2, 2, width=1.0, height=1.0)
    assert stokes_flow(None, None, g).surface_load == "chain"
    with pytest.raises(ValueError, match=r"surface_load must be one of 'markers', 'chain', got 'chian'"):
        StokesFlow(surface_load="chian")
    with pytest.raises(ValueError, match=r"surface_load must be one of 'markers', 'chain', got 'Chain'"):
        stokes_flow({"surface_load": "Chain"}, None, g)
    with pytest.raises(ValueError, match="no meaning in the Boussinesq mode"):
        StokesFlow(surface_load="chain", rayleigh=1e4)
    assert Thermal().surface_heat == "markers"
    with pytest.raises(ValueError, match=r"surface_heat must be one of 'markers', 'chain', got 'chains'"):
        Thermal(surface_heat="chains")


def test_pure_relaxation_below_one_marker_spacing_at_the_viscous_rate():
    """A cosine of 5 % of the marker spacing relaxes at rho g lambda / (4 pi eta) (Turcotte & Schubert 6-10)."""
    nx, ny = 32, 40
    amplitude = section_load.amplitude_for(0.05, ny)
    info = section_load._decay_run(nx, ny, amplitude, diffusion=False, surface_load="chain")
    assert info["amplitude_spacings"] == pytest.approx(0.05, rel=1e-3)
    assert info["rate"] == pytest.approx(info["reference"], rel=section_load.TOLERANCE)
    assert info["crameri_c"] < 1e-3          # the sticky air acts as a free surface (Crameri et al. 2012)


def test_a_side_of_one_value_takes_it_on_every_node_without_a_scatter(monkeypatch):
    """The air's constant rho c (or density, conductivity) is its own mean: the shortcut equals the scatter."""
    import litholab.model.surface_load as surface_load

    g = StaggeredGrid(12, 8, 12e3, 8e3)
    s = MarkerSwarm.regular(g, 9, seed=2)
    air = (s.y > 5e3).astype(float)
    value = np.full(len(s), 1.0e9)
    shortcut = surface_load._side_mean(g, "basic", s.x, s.y, value, air, prefer_below=False)
    assert np.array_equal(shortcut, np.full(g.shape("basic"), 1.0e9))
    # the scatter of the same side, with its gaps filled, gives the same value to round-off
    mean, reached = markers_to_grid(g, "basic", s.x, s.y, value, weights=air, fill=np.nan)
    np.testing.assert_allclose(mean[reached > 0], 1.0e9, rtol=1e-15)
    scatters = []
    monkeypatch.setattr(surface_load, "markers_to_grid", lambda *a, **k: scatters.append(1) or markers_to_grid(*a, **k))
    varied = surface_load._side_mean(g, "basic", s.x, s.y, value * (1.0 + 1e-3 * s.y / 8e3), air, prefer_below=False)
    assert scatters == [1] and not np.all(varied == varied.flat[0])
