"""Sediment deposition ages in the coupled section (group ``section``, case ``deposition_age``).

A section at rest (kinematic flow without uplift, no heat) under a Landlab
map whose core nodes the driver raises by ``R dt`` every step: sediment
deposited at a constant rate ``R``. The rock surface after step ``k`` stands
at ``h0 + k R dt``; the air markers between two surfaces become sediment at
the start of the model step that follows, so a marker at elevation ``y``
has the analytic deposition time ``(y - h0) / R`` and records the start of
its step, at most one step ``dt`` earlier. Metrics: ``max_age_error_steps``,
the largest difference in units of ``dt`` (<= 1), and ``slope_relative``,
the least-squares deposition time against elevation against ``1 / R``.
Markers in the edge columns, which the edge rule keeps off the driver's
deposit, are left out. Markers are seeded: the numbers repeat from run to
run.
"""

from __future__ import annotations

from functools import partial

import numpy as np

from litholab import SECONDS_PER_YEAR

from .report import Record, timed
from .section_setups import _map, _section, _warm_up

GROUP = "section"
_record = partial(Record.of, GROUP)

#: The deposit (SI, times yr): rate, step, steps, the section's size.
STRATA = dict(rate_m_yr=2e-3, dt_yr=25e3, steps=16, depth=3e3, air=1.5e3, width=10e3, columns=20, rows=18)


def _deposition_run(per_cell: int) -> dict:
    p = STRATA
    grid = _map(p["columns"] + 1, p["width"] / p["columns"])
    sec = _section(grid, flow="kinematic", rock_uplift_rate=0.0, depth=p["depth"], air_thickness=p["air"],
                   number_of_columns=p["columns"], number_of_rows=p["rows"], thermal=False,
                   markers_per_cell=per_cell, seed=5)
    z = grid.at_node["topographic__elevation"]
    core = grid.core_nodes
    step_m = p["rate_m_yr"] * p["dt_yr"]
    for _ in range(p["steps"]):
        z[core] += step_m
        sec.run_one_step(p["dt_yr"])
    sw = sec.markers
    sediment = sw.material == sec.materials.id("sediment")
    sg = sec.section_grid
    inner = (sw.x > sg.x0 + sg.dx) & (sw.x < sg.x1 - sg.dx)
    chosen = sediment & inner
    y = sw.y[chosen]
    recorded = sw["deposition_time"][chosen] / SECONDS_PER_YEAR
    analytic = y / p["rate_m_yr"]                      # the initial surface is at 0
    lag = (analytic - recorded) / p["dt_yr"]           # in steps: in [0, 1] when the start of the step is kept
    slope = np.polyfit(y, recorded, 1)[0]
    return dict(max_age_error_steps=float(np.max(np.abs(lag))), min_lag_steps=float(lag.min()),
                slope_relative=abs(slope * p["rate_m_yr"] - 1.0), sediment_markers=int(chosen.sum()),
                deposit_m=step_m * p["steps"], sediment_area_m2=float(sec.budget["air_to_sediment"]),
                deposited_m2=float(sec.budget["deposited"]), per_cell=per_cell, dt_yr=p["dt_yr"],
                rate_m_yr=p["rate_m_yr"])


def deposition_age(quick: bool) -> list[Record]:
    """Deposition time of the sediment markers against the analytic time of a constant deposition rate."""
    _warm_up()
    records = []
    for per_cell in (16, 36):
        info, wall = timed(_deposition_run, per_cell)
        records.append(_record("deposition_age", "constant_rate/markers", (per_cell,), "max_age_error_steps",
                               info["max_age_error_steps"], 1.0, max(0.0, info["max_age_error_steps"] - 1.0), wall,
                               **{k: v for k, v in info.items() if k != "max_age_error_steps"}))
    return records


CASES = {"deposition_age": deposition_age}
