"""Detrital age densities of a Landlab map's catchments (:mod:`litholab.components.detrital`)."""

import numpy as np
import pytest

from litholab.components.detrital import catchment, detrital_age_pdf, outlet_nodes
from litholab.verify import detrital


def _two_valleys():
    """A 3 x 9 map draining to both ends from a divide in the middle."""
    from landlab import RasterModelGrid
    from landlab.components import FlowAccumulator

    grid = RasterModelGrid((3, 9), xy_spacing=1000.0)
    grid.add_field("topographic__elevation", 4000.0 - np.abs(grid.x_of_node - 4000.0), at="node")
    grid.set_closed_boundaries_at_grid_edges(False, True, False, True)
    FlowAccumulator(grid).run_one_step()
    return grid


def test_the_two_zones_weigh_what_each_erodes():
    """detrital_pdf: two zones of steady erosion, the modes' weights E_k N_k / sum E N (Brewer et al. 2003)."""
    info = detrital._detrital_run()
    assert info["cells_fast"] > 100 and info["cells_slow"] > 100
    assert info["age_fast_myr"] < 0.5 * info["age_slow_myr"]           # two separate modes
    assert info["integral"] == pytest.approx(1.0, abs=1e-3)
    assert info["error"] < 0.02                                      # issue 23: within 2 % in each mode's weight


def test_each_outlet_gets_its_own_catchment_and_an_uneroded_one_has_no_distribution():
    grid = _two_valleys()
    left, right = catchment(grid, "left"), catchment(grid, "right")
    core = grid.core_nodes
    assert not (left & right).any() and (left | right)[core].all()
    ages = np.where(grid.x_of_node < 4000.0, 2.0, 8.0)
    rate = np.where(grid.x_of_node < 4000.0, 1e-3, 0.0)             # the right valley does not erode
    a = np.linspace(0.0, 12.0, 1201)
    pdf, supply = detrital_age_pdf(grid, ages, {"left": "left", "right": "right"}, a, erosion_rate=rate)
    assert np.trapezoid(pdf[0], a) == pytest.approx(1.0, abs=1e-3) and a[np.argmax(pdf[0])] == pytest.approx(2.0)
    assert np.isnan(pdf[1]).all() and supply[1] == 0.0
    assert supply[0] == pytest.approx(1e-3 * 1e6 * np.sum(left[core] & (grid.x_of_node[core] < 4000.0)))


@pytest.mark.parametrize("outlet, message", [
    ("top", r"an outlet must be a node id, a list of node ids, 'left' or 'right', got 'top'"),
    ([999], r"an outlet must be node ids in \[0, 26\]"),
    ([1.5], r"an outlet must be node ids"),
])
def test_bad_outlets_are_refused(outlet, message):
    with pytest.raises(ValueError, match=message):
        outlet_nodes(_two_valleys(), outlet)


def test_detrital_ages_need_the_flow_routing_and_matching_fields():
    from landlab import RasterModelGrid

    grid = RasterModelGrid((3, 4))
    with pytest.raises(ValueError, match=r"\(flow__receiver_node\): run FlowAccumulator first"):
        catchment(grid, "left")
    routed = _two_valleys()
    with pytest.raises(ValueError, match=r"ages must have one value per node \(27\), got shape \(3,\)"):
        detrital_age_pdf(routed, np.ones(3), ["left"], [0.0, 1.0], erosion_rate=np.ones(27))
    with pytest.raises(ValueError, match="age_grid must be increasing"):
        detrital_age_pdf(routed, np.ones(27), ["left"], [1.0, 0.0], erosion_rate=np.ones(27))
