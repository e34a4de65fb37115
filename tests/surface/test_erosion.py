"""The section's surface process: erosion/deposition -> marker material changes, budget, resampling."""

import numpy as np
import pytest

from litholab.grid import StaggeredGrid
from litholab.markers import MarkerSwarm, MaterialChange
from litholab.model.state import ModelState
from litholab.surface.erosion import SurfaceErosion, positive_part_integral

ROCK, AIR, SED = 0, 1, 2


def _setup(surface=300.0, per_cell=16, jitter=0.0):
    g = StaggeredGrid(4, 4, width=400.0, height=400.0)
    sw = MarkerSwarm.regular(g, per_cell, jitter=jitter)
    sw.material[sw.y > surface] = AIR
    sw.add_property("temperature", 500.0, units="K", long_name="temperature")
    sw.add_property("deposition_time", -1.0, units="s", long_name="deposition time")
    x = np.linspace(0.0, 400.0, 9)
    surf = SurfaceErosion(x, np.full(x.size, surface), air=AIR, sediment=SED, air_temperature=273.0,
                          deposition_time="deposition_time")
    return g, sw, surf


def test_positive_part_integral_is_exact_for_piecewise_linear():
    x = np.array([0.0, 1.0, 3.0])
    assert positive_part_integral(x, [2.0, 2.0, 2.0]) == pytest.approx(6.0)
    assert positive_part_integral(x, [-1.0, -1.0, -3.0]) == 0.0
    # a line from 1 to -1 over [1, 3] is positive on [1, 2]: area 0.5; plus 1 on [0, 1]
    assert positive_part_integral(x, [1.0, 1.0, -1.0]) == pytest.approx(1.5)


def test_erosion_turns_rock_above_the_new_surface_into_air_and_counts_it():
    g, sw, surf = _setup()
    surf.set_surface(np.full(surf.x.size, 250.0))
    change = surf.material_changes(ModelState(g, sw, None, time=5.0))
    assert isinstance(change, MaterialChange)
    change.apply_to(sw, 3)
    assert not np.any((sw.material == ROCK) & (sw.y > 250.0))
    assert np.all(sw.material[sw.y < 250.0] == ROCK)
    assert surf.budget["eroded"] == pytest.approx(50.0 * 400.0)
    assert surf.budget["rock_to_air"] == pytest.approx(50.0 * 400.0)   # 2 marker rows of 25 m, exact here
    assert np.all(sw["temperature"][sw.material == AIR] == 273.0)       # air at the surface temperature
    assert surf.budget["deposited"] == 0.0


def test_deposition_turns_air_below_into_sediment_with_its_time():
    g, sw, surf = _setup()
    surf.set_surface(np.full(surf.x.size, 350.0))
    surf.material_changes(ModelState(g, sw, None, time=7.0)).apply_to(sw, 3)
    sed = sw.material == SED
    assert np.all((sw.y[sed] > 300.0) & (sw.y[sed] < 350.0)) and sed.sum() == 32
    assert np.all(sw["deposition_time"][sed] == 7.0)
    assert np.all(sw["deposition_time"][~sed] == -1.0)
    assert surf.budget["deposited"] == pytest.approx(surf.budget["air_to_sediment"]) == pytest.approx(20000.0)


def test_markers_the_advection_left_on_the_wrong_side_are_reconciled_not_eroded_or_deposited():
    """Air below both the old and the new surface takes its nearest rock marker's material and temperature
    (never sediment); rock above both becomes air; both count as reconciled, not as erosion or deposition."""
    g, sw, surf = _setup()
    T = np.where(sw.material == ROCK, 400.0 + (300.0 - sw.y), 273.0)
    sw.properties["temperature"] = T
    stray_air = np.flatnonzero((sw.material == ROCK) & (np.abs(sw.y - 187.5) < 1.0) & (sw.x < 100.0))
    stray_rock = np.flatnonzero((sw.material == AIR) & (np.abs(sw.y - 362.5) < 1.0) & (sw.x > 300.0))
    sw.material[stray_air], sw.material[stray_rock] = AIR, ROCK
    surf.set_surface(np.full(surf.x.size, 325.0))         # a deposition of 25 m everywhere
    area = 400.0 * 400.0 / len(sw)
    surf.material_changes(ModelState(g, sw, None, time=7.0)).apply_to(sw, 3)
    assert np.all(sw.material[stray_air] == ROCK) and not np.any(sw.material[sw.y < 300.0] == SED)
    assert np.all(np.isin(sw["temperature"][stray_air], [400.0 + 87.5, 400.0 + 137.5]))   # the rock row above/below
    assert np.all(sw.material[stray_rock] == AIR)
    assert np.all(sw.material[(sw.y > 300.0) & (sw.y < 325.0)] == SED)
    assert surf.budget["air_to_sediment"] == pytest.approx(surf.budget["deposited"]) == pytest.approx(25.0 * 400.0)
    assert surf.budget["reconciled_air_to_rock"] == pytest.approx(stray_air.size * area)
    assert surf.budget["reconciled_rock_to_air"] == pytest.approx(stray_rock.size * area)
    assert surf.budget["rock_to_air"] == 0.0


def test_changes_are_applied_once_and_only_air_is_reset_afterwards():
    g, sw, surf = _setup()
    surf.set_surface(np.full(surf.x.size, 250.0))
    surf.material_changes(ModelState(g, sw, None)).apply_to(sw, 3)
    again = surf.material_changes(ModelState(g, sw, None))
    assert np.all(sw.material[again.index] == AIR) and np.all(again.material == AIR)
    assert surf.budget["rock_to_air"] == pytest.approx(20000.0)
    surf.air_temperature = None
    assert surf.material_changes(ModelState(g, sw, None)) is None


def test_deposition_without_sediment_is_an_error():
    g, sw, surf = _setup()
    surf.sediment = None
    surf.set_surface(np.full(surf.x.size, 350.0))
    with pytest.raises(ValueError, match="sediment=None"):
        surf.material_changes(ModelState(g, sw, None))


def test_mass_balance_error_falls_with_markers_per_cell():
    """A sloping surface lowered in steps: converted marker area against the exact volume."""
    errors = []
    for per_cell in (16, 64):
        g = StaggeredGrid(8, 8, width=800.0, height=800.0)
        sw = MarkerSwarm.regular(g, per_cell, seed=3)
        x = np.linspace(0.0, 800.0, 33)
        h0 = 500.0 + 0.1 * x
        sw.material[sw.y > np.interp(sw.x, x, h0)] = AIR
        surf = SurfaceErosion(x, h0, air=AIR, sediment=SED)
        for k in range(1, 11):
            surf.set_surface(h0 - 30.0 * k * (1 + 0.5 * np.sin(x / 100.0)))
            surf.material_changes(ModelState(g, sw, None)).apply_to(sw, 3)
        errors.append(abs(surf.budget["rock_to_air"] - surf.budget["eroded"]) / surf.budget["eroded"])
    assert errors[1] < errors[0] < 0.02


def test_resample_returns_the_eulerian_change_of_the_advected_chain():
    g = StaggeredGrid(4, 4, width=4.0, height=4.0)
    x = np.linspace(0.0, 4.0, 9)
    surf = SurfaceErosion(x, 2.0 + 0.25 * x, air=AIR)
    surf.chain.advect(g, np.full((4, 5), 0.5), np.full((5, 4), 0.1), 1.0)   # right by 0.5, up by 0.1
    change = surf.resample(g)
    inner = (x >= 0.5) & (x <= 3.5)   # the wall clips the points that would leave at x = 4
    assert np.allclose(change[inner], 0.1 - 0.25 * 0.5)       # uplift minus slope times the shift
    assert np.allclose(surf.chain.x, x)


def test_surface_material_is_the_topmost_rock_marker():
    g, sw, surf = _setup(surface=300.0, per_cell=16, jitter=0.5)
    sw.material[(sw.y > 200.0) & (sw.y < 300.0)] = 3
    assert np.all(surf.surface_material(g, sw) == 3)
    sw.material[(sw.x < 200.0) & (sw.material == 3)] = AIR
    surf.set_surface(np.where(surf.x < 200.0, 200.0, 300.0))
    rock = surf.surface_material(g, sw)
    assert np.all(rock[surf.x < 150.0] == ROCK) and np.all(rock[surf.x > 250.0] == 3)


def test_bad_input():
    with pytest.raises(ValueError, match="x"):
        SurfaceErosion([0.0, 0.0, 1.0], [1.0, 1.0, 1.0], air=1)
    with pytest.raises(ValueError, match="height"):
        SurfaceErosion([0.0, 1.0], [1.0, np.nan], air=1)
    surf = SurfaceErosion([0.0, 1.0], [1.0, 1.0], air=1)
    with pytest.raises(ValueError, match="height must have the shape"):
        surf.set_surface([1.0, 2.0, 3.0])
