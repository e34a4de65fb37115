"""Detrital age distributions of a catchment (group ``thermochron``, case ``detrital_pdf``).

A 40 x 20 km Landlab raster tilted towards one outlet, its catchment the
whole map, in two zones of uniform, steady erosion: the upper half at
``E1``, the lower at ``E2``. Each zone's surface AHe age is that of rock
exhumed at its rate through a steady linear geotherm for long enough to be
steady (``litholab.thermochron.ages`` on the path ``T(t) = T_s + G E (t_end -
t)``), so the catchment's detrital distribution has two modes, one per zone,
whose weights are analytic: the sediment each zone supplies,
``E_k N_k / (E_1 N_1 + E_2 N_2)`` with ``N_k`` its number of cells (Brewer et
al. 2003; Pecube's detrital module). Metric: the largest error of the two
modes' weights (the density integrated on either side of the midpoint
between the modes), and the density's integral (1).
"""

from __future__ import annotations

from functools import partial

import numpy as np

from litholab import ZERO_CELSIUS

from .report import Record, timed

GROUP = "thermochron"
_record = partial(Record.of, GROUP)

#: The landscape (SI; rates m/yr, times Myr, gradient K/m).
DETRITAL = dict(rows=21, columns=41, spacing=1000.0, fast=2.0e-3, slow=0.25e-3, gradient=0.025,
                surface_c=10.0, duration_myr=40.0, steps=801, relative_error=0.05)


def _steady_age(rate: float) -> float:
    """AHe age (Myr) of rock exhumed at ``rate`` (m/yr) for ``duration_myr`` through the steady gradient."""
    from litholab.thermochron import ages

    p = DETRITAL
    t = np.linspace(0.0, p["duration_myr"], p["steps"])
    depth = rate * (p["duration_myr"] - t) * 1e6
    return float(ages("ahe", t, ZERO_CELSIUS + p["surface_c"] + p["gradient"] * depth)[0])


def _detrital_run() -> dict:
    from landlab import RasterModelGrid
    from landlab.components import FlowAccumulator

    from litholab.components.detrital import detrital_age_pdf

    p = DETRITAL
    grid = RasterModelGrid((p["rows"], p["columns"]), xy_spacing=p["spacing"])
    x, y = grid.x_of_node, grid.y_of_node
    grid.add_field("topographic__elevation", 1e-3 * x + 1e-2 * np.abs(y - y.mean()), at="node")
    grid.set_closed_boundaries_at_grid_edges(True, True, True, True)
    outlet = int(grid.nodes[p["rows"] // 2, 0])
    grid.status_at_node[outlet] = grid.BC_NODE_IS_FIXED_VALUE
    FlowAccumulator(grid, flow_director="D8").run_one_step()
    upper = y > y.mean()
    rate = np.where(upper, p["fast"], p["slow"])
    a_fast, a_slow = _steady_age(p["fast"]), _steady_age(p["slow"])
    age = np.where(upper, a_fast, a_slow)
    grid_ages = np.linspace(0.0, 2.0 * max(a_fast, a_slow), 4001)
    pdf, weight = detrital_age_pdf(grid, age, {"outlet": outlet}, grid_ages, erosion_rate=rate,
                                   relative_error=p["relative_error"])
    core = grid.core_nodes
    n_fast, n_slow = int(upper[core].sum()), int((~upper[core]).sum())
    expected_fast = p["fast"] * n_fast / (p["fast"] * n_fast + p["slow"] * n_slow)
    split = 0.5 * (a_fast + a_slow)
    mode_fast = float(np.trapezoid(np.where(grid_ages < split, pdf[0], 0.0), grid_ages))
    total = float(np.trapezoid(pdf[0], grid_ages))
    return dict(weight_fast=mode_fast, expected_fast=expected_fast, weight_slow=total - mode_fast,
                expected_slow=1.0 - expected_fast, error=max(abs(mode_fast - expected_fast),
                                                             abs(total - mode_fast - (1.0 - expected_fast))),
                integral=total, age_fast_myr=a_fast, age_slow_myr=a_slow, cells_fast=n_fast, cells_slow=n_slow,
                sediment_m3_yr=float(weight[0]), relative_error=p["relative_error"])


def detrital_pdf(quick: bool) -> list[Record]:
    """Two zones of steady erosion in one catchment: the detrital density's modes weigh what each supplies."""
    info, wall = timed(_detrital_run)
    return [_record("detrital_pdf", "erosion_weighted/ahe", (DETRITAL["rows"], DETRITAL["columns"]),
                    "mode_weight_error", info["weight_fast"], info["expected_fast"], info["error"], wall,
                    **{k: v for k, v in info.items() if k not in ("weight_fast", "expected_fast", "error")})]


CASES = {"detrital_pdf": detrital_pdf}
