"""The map's processes of the scenes (:mod:`litholab.scenes.eroders`): SPACE on its sediment cover."""

import numpy as np

from litholab.scenes.eroders import SettleCover, SpaceEroder, map_eroders, settle_cover

FLOW = {"flow_director": "D8", "depression_finder": "DepressionFinderAndRouter"}
SPACE = {"eroder": "SpaceLargeScaleEroder", "m_sp": 0.5, "n_sp": 1.0, "v_s": 1.0, "F_f": 0.0, "phi": 0.0,
         "H_star": 0.1, "K_sed": None}


def _range(seed=1):
    """A 400 km map draining to both ends, with a range uplifted at up to 2 mm/yr in its middle."""
    from landlab import RasterModelGrid

    grid = RasterModelGrid((5, 161), xy_spacing=2500.0)
    z = grid.add_zeros("topographic__elevation", at="node")
    z[grid.core_nodes] = 5.0 * np.random.default_rng(seed).random(grid.core_nodes.size)
    grid.set_closed_boundaries_at_grid_edges(right_is_closed=False, top_is_closed=True, left_is_closed=False,
                                             bottom_is_closed=True)
    grid.add_full("rock__erodibility", 4e-6, at="node")
    return grid, 2e-3 * np.exp(-((grid.x_of_node - 200e3) / 30e3) ** 2)


def test_space_sub_steps_and_routes_so_that_no_river_cuts_below_base_level():
    """Landlab's SPACE has no adaptive step; at 50 kyr its knickpoints would cross 7 links a step. Sub-steps
    under the Courant number with the flow routed again keep every node above base level (0 m) while a
    4 km range rises, and the cover stays tens to hundreds of metres, not kilometres."""
    grid, uplift = _range()
    steps = map_eroders(grid, FLOW, SPACE, {"linear_diffusivity": 0.5})
    assert [name for name, _ in steps] == ["flow", "fluvial", "hillslope", "cover"]
    space = dict(steps)["fluvial"]
    assert isinstance(space, SpaceEroder) and space.router is dict(steps)["flow"].component
    f, core = grid.at_node, grid.core_nodes
    for _ in range(60):
        for _, step in steps:
            step.run_one_step(50e3)
        f["topographic__elevation"][core] += uplift[core] * 50e3
        f["bedrock__elevation"][core] += uplift[core] * 50e3
    assert space.substeps(50e3) > 1
    assert f["topographic__elevation"].max() > 3000.0
    assert f["topographic__elevation"][core].min() >= 0.0
    assert 1.0 < f["soil__depth"].max() < 1000.0
    np.testing.assert_allclose(f["bedrock__elevation"] + f["soil__depth"], f["topographic__elevation"], atol=1e-9)


def test_settle_cover_puts_a_rise_into_the_cover_and_a_fall_into_the_cover_first():
    from landlab import RasterModelGrid

    grid = RasterModelGrid((3, 4))
    z = grid.add_full("topographic__elevation", 10.0, at="node")
    soil = grid.add_full("soil__depth", 2.0, at="node")
    rock = grid.add_full("bedrock__elevation", 8.0, at="node")
    core = grid.core_nodes
    z[core] = [13.0, 7.0]                       # +3 m deposited; -3 m: the 2 m of cover and 1 m of bedrock
    SettleCover(grid).run_one_step(1.0)
    assert soil[core].tolist() == [5.0, 0.0] and rock[core].tolist() == [8.0, 7.0]
    settle_cover(grid)                          # idempotent once z = bedrock + soil
    assert soil[core].tolist() == [5.0, 0.0]
