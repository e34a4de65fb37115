"""Benchmarks of the 1D exhumation column (``litholab bench column``).

* ``step``: ms per step of a 251-node column (L = 125 km, 1 mm/yr, 273.15/1573.15 K,
  dt = 0.1 Myr) over 10,000 steps (quick: 2,000) for each thermal scheme,
  without markers (one rock type: the fused stepping path) and with markers
  (weak cover over basement, 40 markers per cell, 10,000 markers; quick:
  fewer steps); plus upwind-FD and interface-tracking transport with the
  implicit scheme.
* ``reference``: the Python-loop reference of ``benchmarks/`` on the same case,
  and the speed-up of litholab's implicit/centred scheme over it (unit
  ``ratio``), with the maximum temperature difference between the two after
  the same steps (equal accuracy: the same discretisation).
* ``tridiagonal``: the numba batch Thomas solver against
  ``scipy.linalg.solve_banded`` called per column, for 1,000 columns of 251
  nodes.

Timings are the minimum of repeats after a warm-up (``extra.statistic``).
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np

from litholab import SECONDS_PER_YEAR, ZERO_CELSIUS
from litholab.column import MM_PER_YR, Column
from litholab.column.thermal import solve_tridiagonal, solve_tridiagonal_banded
from litholab.materials import load_materials
from litholab.registry import names

from . import BenchRecord, time_call

GROUP = "column"
NODES = 251
DT = 0.1e6 * SECONDS_PER_YEAR


def _column(scheme: str, transport: str | None) -> Column:
    if transport is None:
        mats = load_materials(["rock"], {"rock": {"density": 3000.0, "thermal_conductivity": 2.5,
                                                  "heat_capacity": 1000.0}})
        layers, interfaces = ["rock"], []
    else:
        mats = load_materials(["weak_cover", "basement"])
        layers, interfaces = ["weak_cover", "basement"], [10e3]
    return Column(mats, thickness=125e3, nodes=NODES, layers=layers, interfaces=interfaces,
                  exhumation_rate=1.0 * MM_PER_YR, thermal=scheme, transport=transport, substep=True)


def _ms_per_step(scheme: str, transport: str | None, nsteps: int, repeats: int) -> float:
    dt = DT if scheme != "explicit" else None

    def go():
        col = _column(scheme, transport)
        col.run(dt or 0.95 * col.stability(1.0)["explicit_dt_max"], nsteps)

    return time_call(go, repeats=repeats) / nsteps * 1e3


def step_bench(quick: bool) -> list[BenchRecord]:
    """ms per step for each thermal scheme, with and without markers."""
    records = []
    plain_steps, marker_steps, repeats = (2000, 500, 2) if quick else (10000, 10000, 3)
    for scheme in names("thermal_scheme"):
        for transport, nsteps in ((None, plain_steps), ("markers", marker_steps)):
            value = _ms_per_step(scheme, transport, nsteps, repeats)
            label = "markers" if transport else "no_markers"
            records.append(BenchRecord(GROUP, f"step/{scheme}/{label}", value, "ms", NODES,
                                       {"steps": nsteps, "repeats": repeats, "statistic": "min",
                                        "markers": 40 * (NODES - 1) if transport else 0,
                                        "dt": "0.1 Myr" if scheme != "explicit" else "0.95 x stability limit"}))
    for transport in ("upwind", "interface"):
        value = _ms_per_step("implicit", transport, marker_steps, repeats)
        records.append(BenchRecord(GROUP, f"step/implicit/{transport}", value, "ms", NODES,
                                   {"steps": marker_steps, "repeats": repeats, "statistic": "min"}))
    return records


def _load_reference():
    path = Path(__file__).resolve().parents[2] / "benchmarks" / "reference_column_loop.py"
    if not path.is_file():
        raise FileNotFoundError(f"reference solver {path} is missing (it ships with the source tree)")
    spec = importlib.util.spec_from_file_location("reference_column_loop", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("reference_column_loop", module)
    spec.loader.exec_module(module)
    return module


def reference_bench(quick: bool) -> list[BenchRecord]:
    """The Python-loop reference on the same case, and litholab's speed-up over it."""
    ref = _load_reference()
    nsteps = 200 if quick else 1000
    dt_years = DT / SECONDS_PER_YEAR
    ref_s = time_call(lambda: ref.run_reference(NODES, nsteps, dt_years), repeats=2 if quick else 3) / nsteps
    ref_T, _ = ref.run_reference(NODES, nsteps, dt_years)
    col = _column("implicit", None)
    col.run(DT, nsteps)
    diff = float(np.max(np.abs(col.temperature[0] - ZERO_CELSIUS - ref_T)))   # the reference works in degC
    ours_plain = _ms_per_step("implicit", None, 2000 if quick else 10000, 2 if quick else 3) * 1e-3
    ours_markers = _ms_per_step("implicit", "markers", 500 if quick else 10000, 2 if quick else 3) * 1e-3

    def step_loop():
        c = _column("implicit", None)
        for _ in range(2000):
            c.step(DT)

    ours_step = time_call(step_loop, repeats=2 if quick else 3) / 2000
    common = {"statistic": "min", "reference": "benchmarks/reference_column_loop.py (implicit/centred)",
              "max_abs_T_difference_K": diff}
    return [
        BenchRecord(GROUP, "reference_loop/implicit", ref_s * 1e3, "ms", NODES, {**common, "steps": nsteps}),
        BenchRecord(GROUP, "speedup/implicit/run", ref_s / ours_plain, "ratio", NODES,
                    {**common, "litholab_ms": ours_plain * 1e3, "path": "Column.run (fused steps)"}),
        BenchRecord(GROUP, "speedup/implicit/step", ref_s / ours_step, "ratio", NODES,
                    {**common, "litholab_ms": ours_step * 1e3, "path": "Column.step called per step"}),
        BenchRecord(GROUP, "speedup/implicit/markers", ref_s / ours_markers, "ratio", NODES,
                    {**common, "litholab_ms": ours_markers * 1e3,
                     "note": "litholab also moves 10,000 markers; the reference has one rock type"}),
    ]


def tridiagonal_bench(quick: bool) -> list[BenchRecord]:
    """Numba batch Thomas against scipy.linalg.solve_banded per column (1,000 x 251)."""
    rng = np.random.default_rng(0)
    ncol = 200 if quick else 1000
    lower = -rng.uniform(0.5, 1.0, (ncol, NODES))
    upper = -rng.uniform(0.5, 1.0, (ncol, NODES))
    diag = 2.5 + rng.uniform(0.0, 1.0, (ncol, NODES))
    rhs = rng.normal(size=(ncol, NODES))
    x1 = solve_tridiagonal(lower, diag, upper, rhs)
    x2 = solve_tridiagonal_banded(lower, diag, upper, rhs)
    diff = float(np.max(np.abs(x1 - x2)))
    t_numba = time_call(lambda: solve_tridiagonal(lower, diag, upper, rhs), repeats=5)
    t_scipy = time_call(lambda: solve_tridiagonal_banded(lower, diag, upper, rhs), repeats=3)
    extra = {"statistic": "min", "columns": ncol, "max_abs_difference": diff}
    return [
        BenchRecord(GROUP, "tridiagonal/numba_thomas", t_numba * 1e3, "ms", [ncol, NODES], extra),
        BenchRecord(GROUP, "tridiagonal/scipy_solve_banded", t_scipy * 1e3, "ms", [ncol, NODES], extra),
        BenchRecord(GROUP, "tridiagonal/scipy_over_numba", t_scipy / t_numba, "ratio", [ncol, NODES], extra),
    ]


BENCHES = {"step": step_bench, "reference": reference_bench, "tridiagonal": tridiagonal_bench}
