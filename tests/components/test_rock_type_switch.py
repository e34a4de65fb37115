"""When the surface rock type of LithosphereColumns switches under steady erosion of a cover.

Reference: the cover of thickness ``h`` eroded at a steady rate ``E`` is gone
at ``t = h / E``; the surface rock type must switch at the first call at or
after that time (interface tracking, markers: to within half a marker
spacing), or, with upwind transport, within the documented lag of the smeared
upwind front (about ``dz (1 - 2 C) / 6`` of extra erosion, at most ``dz / 5``).
"""

import pytest
from landlab import RasterModelGrid

from litholab.components import LithosphereColumns

RATE = 1.0e-3          # m/yr, erosion balancing rock uplift
DT = 20.0e3            # yr
COVER = 1234.0         # m
DEPTH = 10.0e3         # m
PER_CELL = 40
RESOLUTIONS = (21, 41, 81)   # levels: dz = 500, 250, 125 m


def switch_time(transport, levels, cover=COVER, dt=DT):
    """Model time (yr) of the first call after which the surface rock is no longer the cover."""
    grid = RasterModelGrid((3, 3), xy_spacing=1000.0)
    z = grid.add_zeros("topographic__elevation", at="node")
    cols = LithosphereColumns(grid, layers=[("weak_cover", cover), ("basement", None)], rock_uplift_rate=RATE,
                              column_depth=DEPTH, number_of_levels=levels, rock_transport=transport,
                              markers_per_cell=PER_CELL)
    core = grid.core_nodes
    rock = grid.at_node["rock_type__id"]
    cover_id = cols.materials.names.index("weak_cover")
    basement_id = cols.materials.names.index("basement")
    if rock[core][0] != cover_id:
        return 0.0
    t = 0.0
    for _ in range(int(3 * cover / RATE / dt) + 10):
        z[core] -= RATE * dt          # the eroder, then the component's uplift restores the surface
        cols.run_one_step(dt)
        t += dt
        if rock[core][0] != cover_id:
            assert rock[core][0] == basement_id
            return t
    raise AssertionError(f"{transport}: the surface rock never switched")


@pytest.mark.parametrize("levels", RESOLUTIONS)
@pytest.mark.parametrize("transport", ["interface", "markers"])
def test_switch_within_one_step(transport, levels):
    exact = COVER / RATE
    slack = 0.0 if transport == "interface" else DEPTH / (levels - 1) / PER_CELL / 2 / RATE
    t = switch_time(transport, levels)
    assert exact - slack - 1e-6 * DT <= t <= exact + DT + slack


@pytest.mark.parametrize("levels", RESOLUTIONS)
def test_upwind_switch_lags_by_the_documented_bound(levels):
    dz = DEPTH / (levels - 1)
    exact = COVER / RATE
    t = switch_time("upwind", levels)
    courant = RATE * DT / dz
    lag = dz * (1.0 - 2.0 * courant) / 6.0 / RATE        # the skew of the upwind front
    assert exact <= t <= exact + dz / 5.0 / RATE + DT      # never early, within the documented bound
    assert abs(t - exact - lag) <= DT                      # and about dz (1 - 2 C) / 6 late


@pytest.mark.parametrize("levels", RESOLUTIONS)
def test_markers_show_a_cover_thinner_than_a_level(levels):
    dz = DEPTH / (levels - 1)
    cover = 0.3 * dz                      # thinner than the top node's half cell
    dt = 0.05 * dz / RATE
    t = switch_time("markers", levels, cover=cover, dt=dt)
    slack = dz / PER_CELL / 2 / RATE
    assert cover / RATE - slack <= t <= cover / RATE + dt + slack
    # upwind cannot resolve it: a cover thinner than dz / 4 is basement-dominated from the start
    assert switch_time("upwind", levels, cover=0.2 * dz, dt=dt) == 0.0


def test_markers_surface_rock_after_deposition_is_sediment():
    grid = RasterModelGrid((3, 3), xy_spacing=1000.0)
    z = grid.add_zeros("topographic__elevation", at="node")
    cols = LithosphereColumns(grid, layers=[("weak_cover", 300.0), ("basement", None)], column_depth=DEPTH,
                              number_of_levels=21, rock_transport="markers", advection="upwind",
                              thermal_scheme="implicit")
    core = grid.core_nodes
    for _ in range(3):                    # erode 400 m: basement at the surface
        z[core] -= 400.0 / 3
        cols.run_one_step(1.0e3)
    assert cols.materials.names[grid.at_node["rock_type__id"][core][0]] == "basement"
    z[core] += 10.0                       # a 10 m sediment veneer (2 % of a level, > half a marker spacing)
    cols.run_one_step(1.0e3)
    assert cols.materials.names[grid.at_node["rock_type__id"][core][0]] == "sediment"
    z[core] -= 20.0                       # erode it and 10 m of the basement again
    cols.run_one_step(1.0e3)
    assert cols.materials.names[grid.at_node["rock_type__id"][core][0]] == "basement"
