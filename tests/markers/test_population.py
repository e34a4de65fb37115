"""Population control: bounds, deletion, injection policies, outflow, inflow, bad input."""

import numpy as np
import pytest

from litholab.grid import StaggeredGrid
from litholab.markers import (
    Inflow,
    MarkerSwarm,
    PopulationControl,
    Stratigraphy,
    advect_on_grid,
    markers_per_cell,
    nearest_marker,
)


@pytest.fixture
def grid():
    return StaggeredGrid(8, 6, width=4.0, height=3.0)


def test_generators_fill_every_cell(grid):
    s = MarkerSwarm.regular(grid, 40)
    assert np.all(markers_per_cell(grid, s.x, s.y) == 36)  # 6 x 6 sub-grid
    s = MarkerSwarm.random(grid, 7, seed=1)
    assert np.all(markers_per_cell(grid, s.x, s.y) == 7)
    with pytest.raises(ValueError, match="per_cell must be an integer >= 4 markers per cell, got 2"):
        MarkerSwarm.regular(grid, 2)


def test_nearest_marker_matches_brute_force(grid):
    rng = np.random.default_rng(3)
    px, py = 4.0 * rng.random(300), 3.0 * rng.random(300)
    qx, qy = 4.0 * rng.random(500), 3.0 * rng.random(500)
    d = (px[None, :] - qx[:, None]) ** 2 + (py[None, :] - qy[:, None]) ** 2
    np.testing.assert_array_equal(nearest_marker(grid, px, py, qx, qy), np.argmin(d, axis=1))
    # a sparse swarm: the search has to widen over many rings
    np.testing.assert_array_equal(nearest_marker(grid, px[:2], py[:2], qx, qy), np.argmin(d[:, :2], axis=1))


def test_injection_restores_minimum_and_policies(grid):
    s = MarkerSwarm.regular(grid, 16, material=3)
    s.material[s.y > 1.5] = 4
    s.add_property("strain", s.x.copy(), units="1", long_name="accumulated strain", new_value="nearest")
    s.add_property("temperature", 300.0, units="K", long_name="temperature", new_value="grid")
    s.add_property("age", 5.0, units="s", long_name="age", new_value=0.0)
    hole = (np.abs(s.x - 2.0) < 1.0) & (np.abs(s.y - 1.5) < 0.75)  # empties 2 x 3 cells
    s.remove(hole)
    X, Y = grid.family("basic").meshgrid()
    temperature_field = 1000.0 + 10.0 * X + 20.0 * Y
    n_old = len(s)
    control = PopulationControl(min_per_cell=5, per_cell=16, sort=False)  # new markers stay at the end
    out = control.apply(grid, s, {"temperature": ("basic", temperature_field)})
    assert out["injected"] == 2 * 4 * 16 and out["deleted"] == 0 and out["outflow"] == 0
    assert markers_per_cell(grid, s.x, s.y).min() >= 5
    new = slice(n_old, None)
    # material from the nearest old marker, which is across the hole's rim
    near = nearest_marker(grid, s.x[:n_old], s.y[:n_old], s.x[new], s.y[new])
    np.testing.assert_array_equal(s.material[new], s.material[:n_old][near])
    np.testing.assert_array_equal(s["strain"][new], s["strain"][:n_old][near])
    np.testing.assert_allclose(s["temperature"][new], 1000.0 + 10.0 * s.x[new] + 20.0 * s.y[new], rtol=1e-12)
    assert np.all(s["age"][new] == 0.0) and np.all(s["age"][:n_old] == 5.0)


def test_deletion_caps_overfull_cells(grid):
    s = MarkerSwarm.regular(grid, 16)
    rng = np.random.default_rng(0)
    s.append(0.1 + 0.3 * rng.random(200), 0.1 + 0.3 * rng.random(200), 0)  # 200 extra in cell (0, 0)
    out = PopulationControl(min_per_cell=5, per_cell=16, max_per_cell=32).apply(grid, s)
    counts = markers_per_cell(grid, s.x, s.y)
    assert counts[0, 0] == 32 and out["deleted"] == 16 + 200 - 32
    assert np.all(counts.ravel()[1:] == 16)


def test_outflow_removed_and_inflow_enters_with_its_values(grid):
    s = MarkerSwarm.regular(grid, 16, material=1)
    s.add_property("temperature", 1300.0, units="K", long_name="temperature", new_value="nearest")
    vx = np.full(grid.shape("vx"), 1.0)
    vy = np.zeros(grid.shape("vy"))
    control = PopulationControl(min_per_cell=5, per_cell=16,
                                inflow=[Inflow("left", material=2, values={"temperature": 273.0})])
    dt, n = 0.1, 30  # 3 m of travel = 6 cells
    lowest = np.inf
    for _ in range(n):
        s.x, s.y = advect_on_grid(grid, vx, vy, s.x, s.y, dt)
        out = control.apply(grid, s)
        assert out["inflow"] == out["injected"]  # in uniform flow only the inflow column empties
        lowest = min(lowest, markers_per_cell(grid, s.x, s.y).min())
    assert lowest >= 5
    front = n * dt * 1.0
    assert np.all(s.material[s.x < front - grid.dx] == 2)
    assert np.all(s.material[s.x > front + grid.dx] == 1)
    np.testing.assert_array_equal(s["temperature"][s.material == 2], 273.0)
    np.testing.assert_array_equal(s["temperature"][s.material == 1], 1300.0)
    assert grid.contains(s.x, s.y).all()


def test_bad_inputs(grid):
    with pytest.raises(ValueError, match="per_cell must be >= min_per_cell=5, got 3"):
        PopulationControl(min_per_cell=5, per_cell=3)
    with pytest.raises(ValueError, match="min_per_cell must be an integer >= 1"):
        PopulationControl(min_per_cell=0)
    with pytest.raises(ValueError, match="max_per_cell must be an integer >= per_cell=40"):
        PopulationControl(max_per_cell=10)
    with pytest.raises(ValueError, match="inflow side must be one of"):
        Inflow("north", material=1)
    s = MarkerSwarm.regular(grid, 4)
    s.add_property("temperature", 300.0, units="K", long_name="temperature", new_value="grid")
    with pytest.raises(ValueError, match="policy 'grid'"):
        PopulationControl().apply(grid, s)
    with pytest.raises(ValueError, match=r"inflow values for \['strain'\]: no such marker property"):
        PopulationControl(inflow=[Inflow("top", 1, {"strain": 0.0})]).apply(grid, MarkerSwarm.regular(grid, 4))
    s = MarkerSwarm.regular(grid, 4)
    s.x[3] = np.nan
    with pytest.raises(ValueError, match="marker positions must be finite"):
        PopulationControl().apply(grid, s)
    empty = MarkerSwarm(np.zeros(0), np.zeros(0))
    with pytest.raises(ValueError, match="empty swarm"):
        PopulationControl().apply(grid, empty)


def test_a_stratigraphy_inflow_layers_every_marker_along_its_side_old_and_new():
    """Rock in the cells along the side takes the layer of its depth; air is kept; other rows are left alone."""
    grid = StaggeredGrid(4, 4, width=4.0, height=4.0)
    swarm = MarkerSwarm.regular(grid, 16, seed=3)
    swarm.material[:] = 1
    swarm.material[swarm.y > 3.0] = 0                                 # air above y = 3
    swarm.remove((swarm.x < 1.0) & (swarm.y < 1.0))                  # an empty cell to refill
    layering = Stratigraphy(3.0, materials=(1, 2), bottoms=(1.5,), keep=(0,))
    rows = [True, True, True, False]                                  # the top row is not an inflow row
    control = PopulationControl(min_per_cell=4, per_cell=16, inflow=[Inflow("left", stratigraphy=layering,
                                                                              rows=rows)])
    counts = control.apply(grid, swarm)
    assert counts["injected"] == 16
    left = swarm.x < 1.0
    inflow_rows = left & (swarm.y < 3.0)
    expected = np.where(3.0 - swarm.y > 1.5, 2, 1)
    np.testing.assert_array_equal(swarm.material[inflow_rows], expected[inflow_rows])
    assert np.all(swarm.material[left & (swarm.y > 3.0)] == 0)        # the air in the top row stays air
    assert np.all(swarm.material[~left & (swarm.y < 3.0)] == 1)        # away from the side nothing changes


def _basin_at_the_side(grid):
    """Basement, 1 m of sediment under y = 3 (a basin reaching the left side), air above; the left cell
    under the sediment emptied (the plate moved its markers inward), its row's neighbours full."""
    swarm = MarkerSwarm.regular(grid, 16, seed=3)
    swarm.material[:] = 1
    swarm.material[(swarm.y > 2.0) & (swarm.y < 3.0)] = 3
    swarm.material[swarm.y > 3.0] = 0
    swarm.remove((swarm.x < 1.0) & (swarm.y > 1.0) & (swarm.y < 2.0))
    return swarm


def test_an_inflow_from_the_interior_copies_its_own_row_never_the_basin_above():
    """A marker injected in a side cell copies the nearest marker of its cell row (the plate's layering next
    to the side: basement here), never the sediment of the basin above it, which the nearest marker anywhere
    copies down the side column; the air above the surface stays air."""
    AIR, BASEMENT, SEDIMENT = 0, 1, 3
    grid = StaggeredGrid(4, 4, width=4.0, height=4.0)
    surface = (np.array([0.0, 4.0]), np.array([3.0, 3.0]), AIR)
    nearest = PopulationControl(min_per_cell=4, per_cell=16).plan(grid, _basin_at_the_side(grid), surface=surface)
    assert np.any(nearest.material == SEDIMENT)
    control = PopulationControl(min_per_cell=4, per_cell=16, inflow=[Inflow("left", from_interior=True)])
    change = control.plan(grid, _basin_at_the_side(grid), surface=surface)
    assert change.x.size > 0 and np.all((change.x < 1.0) & (change.y > 1.0) & (change.y < 2.0))
    assert np.all(change.material == BASEMENT)
    assert change.counts["inflow"] == 0 and not change.relabel        # copies: no inflow material, no relabel
    with pytest.raises(ValueError, match="from_interior applies to the left and right sides"):
        Inflow("bottom", from_interior=True)
    with pytest.raises(ValueError, match="needs a material, a stratigraphy or from_interior"):
        Inflow("left", material=1, from_interior=True)


def test_an_inflow_needs_a_material_or_a_stratigraphy_and_rows_one_per_cell():
    with pytest.raises(ValueError, match="needs a material, a stratigraphy or from_interior"):
        Inflow("left")
    grid = StaggeredGrid(4, 4, width=4.0, height=4.0)
    inflow = Inflow("right", stratigraphy=Stratigraphy(2.0, materials=(1,)), rows=[True, False])
    with pytest.raises(ValueError, match="one flag per cell along it"):
        inflow.along(grid, np.array([3.5]), np.array([0.5]))
    with pytest.raises(ValueError, match="increasing bottom depth"):
        Stratigraphy(0.0, materials=(1, 2), bottoms=())


def test_new_markers_take_the_rock_or_air_of_their_own_side_of_the_surface(grid):
    """An emptied cell that a tilted surface cuts: with the surface, every new marker below it is rock (of the
    nearest rock marker: sediment on top of basement here) and every one above it air; by nearest marker
    alone some new markers below the surface are air (which would float and later count as deposition)."""
    AIR, BASEMENT, SEDIMENT = 0, 1, 2
    chain_x, chain_h = np.array([0.0, 4.0]), np.array([1.2, 2.0])

    def swarm():
        s = MarkerSwarm.regular(grid, 16, jitter=0.0)
        h = np.interp(s.x, chain_x, chain_h)
        s.material = np.select([s.y > h, s.y > h - 0.3], [AIR, SEDIMENT], BASEMENT).astype(np.int32)
        cut = (np.abs(s.x - 1.75) < 0.25) & (np.abs(s.y - 1.75) < 0.25)      # the cell the surface cuts at 1.55
        s.remove(cut)
        return s

    for surface, wrong_allowed in ((None, True), ((chain_x, chain_h, AIR), False)):
        s = swarm()
        n = len(s)
        PopulationControl(min_per_cell=4, per_cell=16, seed=2, sort=False).apply(grid, s, surface=surface)
        x, y, m = s.x[n:], s.y[n:], s.material[n:]
        below = y < np.interp(x, chain_x, chain_h)
        assert below.any() and (~below).any()
        wrong = (below & (m == AIR)) | (~below & (m != AIR))
        if wrong_allowed:
            assert wrong.any()
        else:
            assert not wrong.any()
            assert set(np.unique(m[below])) <= {SEDIMENT, BASEMENT}
