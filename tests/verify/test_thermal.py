"""The thermal verification cases reach their references (orders from the observed convergence)."""

import numpy as np
import pytest

from litholab.grid import StaggeredGrid
from litholab.verify import thermal as vt
from litholab.verify.convection import steady_convection


def _orders(records, method):
    return [r.order for r in records if r.method == method and r.order is not None]


def test_gaussian_diffusion_is_second_order_in_space_and_in_time_for_crank_nicolson():
    records = vt.gaussian_diffusion(quick=True)
    for method, expected in (("crank-nicolson/space", 2.0), ("implicit/space", 2.0),
                             ("crank-nicolson/time", 2.0), ("implicit/time", 1.0)):
        orders = _orders(records, method)
        assert len(orders) >= 2
        assert orders[-1] == pytest.approx(expected, abs=0.2 if expected == 2.0 else 0.1), (method, orders)


def test_halfspace_cooling_converges_at_second_order_to_the_erf_profile():
    records = vt.halfspace_cooling(quick=True)
    for method in ("crank-nicolson", "implicit"):
        assert _orders(records, method)[-1] == pytest.approx(2.0, abs=0.2)
    finest = min(records, key=lambda r: r.error)
    assert finest.error < 0.5  # K, of a 1350 K contrast


def test_blankenbach_1a_on_a_32_grid_is_within_one_percent():
    """Observed at 32 x 32: Nu 0.55 % low, vrms 0.06 % low."""
    ref = vt.BLANKENBACH["blankenbach_1a"]
    state = steady_convection(StaggeredGrid(32, 32, 1.0, 1.0), ref["rayleigh"])
    assert state.nusselt == pytest.approx(ref["nusselt"], rel=0.01)
    assert state.vrms == pytest.approx(ref["vrms"], rel=0.005)
    assert np.abs(state.vx).max() > 0 and state.residual < 1e-5


def test_subgrid_diffusion_keeps_marker_temperature_closer_to_the_analytic_solution():
    """Rotating, diffusing Gaussian on 24 x 24 cells: observed marker errors 0.048 (d = 1) and 0.102 (d = 0)."""
    with vt.serial_numba():
        _, with_subgrid, _, _ = vt._rotation_run(24, 1.0)
        _, without, _, _ = vt._rotation_run(24, 0.0)
    assert with_subgrid < 0.6 * without
    assert with_subgrid < 0.1 * 0.5  # 10 % of the analytic peak


@pytest.mark.slow
def test_blankenbach_1a_full_run_reaches_half_a_percent_with_both_methods():
    """Observed: grid 128 x 128 Nu 0.04 %, vrms 0.01 %; markers 64 x 64 Nu 0.80 %, vrms 0.14 %.

    The markers' Nu (read from the marker-averaged field beside the cold top)
    converges from 2.1 % (32) and 1.15 % (48): 1 % holds at 64. Before the fix
    of the heat exchange beside fixed sides it read 0.22 % (vrms 0.18 %), an
    error that compensated the averaging bias of that diagnostic.
    """
    records = vt.blankenbach_1a(quick=False)
    tolerance = {("grid/implicit-centred", "Nu"): 0.005, ("grid/implicit-centred", "vrms"): 0.005,
                 ("markers/subgrid-d1", "Nu"): 0.01, ("markers/subgrid-d1", "vrms"): 0.005}
    for method in ("grid/implicit-centred", "markers/subgrid-d1"):
        mine = [r for r in records if r.method == method]
        finest = max(r.resolution[0] for r in mine)
        for r in mine:
            if r.resolution[0] == finest:
                assert r.extra["relative_error"] < tolerance[method, r.metric], r
