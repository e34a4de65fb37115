"""Open sides of the Stokes box: traction and Winkler bases, against hydrostatic and isostatic references."""

import numpy as np
import pytest

from litholab import SECONDS_PER_YEAR
from litholab.grid import StaggeredGrid
from litholab.model import StokesFlow
from litholab.stokes import BoundaryConditions, Side, lithostatic_traction, solve_stokes

G = 9.81


def _box(nx=20, ny=30):
    g = StaggeredGrid(nx, ny, width=100e3, height=60e3, y0=-50e3)
    rho = np.where(g.family("vy").meshgrid()[1] < 0, 3300.0, 1.0)
    eta_b, eta_p = np.full(g.shape("basic"), 1e21), np.full(g.shape("pressure"), 1e21)
    return g, rho, eta_b, eta_p


def test_lithostatic_traction_is_the_discrete_column_weight():
    g, rho, _, _ = _box()
    expected = G * g.dy * rho[1:-1, 0].sum()
    assert lithostatic_traction(g, rho, G) == pytest.approx(expected, rel=1e-15)
    # the analytic column from the bottom cell centre (-49 km) to the top one (9 km): the vy nodes below 0
    # stand for mantle up to -1 km (half-way to the air node at 0), 10 km of air above
    assert lithostatic_traction(g, rho, G) == pytest.approx(G * (3300.0 * (50e3 - g.dy) + 1.0 * 10e3),
                                                            rel=1e-12)


@pytest.mark.parametrize("top", ["free_slip", "open"])
@pytest.mark.parametrize("base", ["traction", "winkler"])
def test_a_column_in_hydrostatic_balance_stays_at_rest(base, top):
    g, rho, eta_b, eta_p = _box()
    t = lithostatic_traction(g, rho, G)
    bottom = Side(normal=base, normal_traction=t, winkler_stiffness=3300.0 * G if base == "winkler" else None)
    bc = BoundaryConditions(bottom=bottom, top=Side(normal="traction") if top == "open" else "free_slip")
    s = solve_stokes(g, eta_b, eta_p, density_vy=rho, gravity=G, bc=bc, solver="superlu", fssa=1.0, dt=3e12)
    scale = 1e-2 / SECONDS_PER_YEAR          # 1 cm/yr
    assert np.abs(s.vy).max() < 1e-12 * scale and np.abs(s.vx).max() < 1e-12 * scale
    assert s.pressure[0] == pytest.approx(np.full(g.nx, t), rel=1e-12)


def test_a_winkler_base_holds_a_uniform_load_at_its_isostatic_deflection():
    """A uniformly thicker column over a Winkler base sinks by (extra weight) / k in one implicit step."""
    g, rho, eta_b, eta_p = _box()
    t0 = lithostatic_traction(g, rho, G)
    k = 3300.0 * G
    extra = 2.0e7                                  # Pa of extra load: the traction is short by it
    dt = 1e13
    bc_open = BoundaryConditions(bottom=Side(normal="winkler", normal_traction=t0 - extra, winkler_stiffness=k),
                                 top=Side(normal="traction"))
    # from w = 0 the implicit step moves the column rigidly by the isostatic deflection extra / k
    s = solve_stokes(g, eta_b, eta_p, density_vy=rho, gravity=G, bc=bc_open, solver="superlu", dt=dt)
    assert s.vy * dt == pytest.approx(np.full(g.shape("vy"), -extra / k), rel=1e-9)
    # at the isostatic deflection the base holds the column at rest
    bc_open = BoundaryConditions(bottom=Side(normal="winkler", normal_traction=t0 - extra, winkler_stiffness=k),
                                 top=Side(normal="traction"))
    s = solve_stokes(g, eta_b, eta_p, density_vy=rho, gravity=G, bc=bc_open, solver="superlu", dt=dt,
                     winkler_deflection={"bottom": np.full(g.nx, extra / k)})
    assert np.abs(s.vy).max() < 1e-12 * 1e-2 / SECONDS_PER_YEAR


@pytest.mark.parametrize("mode", [1, 3])
def test_a_plate_on_the_winkler_base_holds_a_cosine_load_at_its_flexural_deflection(mode):
    """A cosine load over a plate on the foundation: at w = q / (k + D kappa^4) the column is at rest.

    ``cos(pi m x / L)`` on the cell centres is an eigenvector of the mirrored
    five-point difference, with the discrete ``kappa^4 = (2 - 2 cos(kappa
    dx))^2 / dx^4`` (-> ``(pi m / L)^4``); a step from w = 0 moves the base
    by that deflection when the viscous resistance is small against k dt.
    """
    from litholab.stokes.boundary import flexural_rigidity

    g, rho, eta_b, eta_p = _box()
    t0 = lithostatic_traction(g, rho, G)
    k, d = 3300.0 * G, flexural_rigidity(20e3)
    kappa = np.pi * mode / g.width
    kappa4 = (2.0 - 2.0 * np.cos(kappa * g.dx)) ** 2 / g.dx**4
    assert kappa4 == pytest.approx(kappa**4, rel=0.05 * mode**2)
    q = 2.0e7 * np.cos(kappa * (g.x_centres - g.x0))
    w = q / (k + d * kappa4)
    bc = BoundaryConditions(bottom=Side(normal="winkler", normal_traction=t0 - q, winkler_stiffness=k,
                                        flexural_rigidity=d), top=Side(normal="traction"))
    s = solve_stokes(g, eta_b, eta_p, density_vy=rho, gravity=G, bc=bc, solver="superlu", dt=1e13,
                     winkler_deflection={"bottom": w})
    assert np.abs(s.vy).max() < 1e-9 * 1e-2 / SECONDS_PER_YEAR
    # the plate takes the share d kappa^4 / (k + d kappa^4) of the load, small for mode 1, most for mode 3
    s = solve_stokes(g, eta_b, eta_p, density_vy=rho, gravity=G, bc=bc, solver="superlu", dt=1e16)
    assert -s.vy[0] * 1e16 == pytest.approx(w, rel=1e-3, abs=1e-3 * np.abs(w).max())


def test_open_box_volume_budget_closes_to_round_off():
    g, rho, eta_b, eta_p = _box()
    v = 1e-9
    rock = g.y_centres < 0
    bc = BoundaryConditions(left=Side(normal_velocity=np.where(rock, v, 0.0)),
                            right=Side(normal_velocity=np.where(rock, -v, 0.0)),
                            bottom=Side(normal="traction", normal_traction=lithostatic_traction(g, rho, G)),
                            top=Side(normal="traction"))
    s = solve_stokes(g, eta_b, eta_p, density_vy=rho, gravity=G, bc=bc, solver="superlu", fssa=1.0, dt=3e12)
    fluxes = np.array([s.vx[:, 0].sum() * g.dy, -s.vx[:, -1].sum() * g.dy, s.vy[0].sum() * g.dx,
                       -s.vy[-1].sum() * g.dx])
    assert abs(fluxes.sum()) < 1e-12 * np.abs(fluxes).sum()
    assert fluxes[2] + fluxes[3] == pytest.approx(-(fluxes[0] + fluxes[1]), rel=1e-12)


def test_bad_open_sides_are_refused():
    g, rho, _, _ = _box()
    with pytest.raises(ValueError, match="winkler_stiffness must be > 0"):
        Side(normal="winkler", winkler_stiffness=0.0)
    with pytest.raises(ValueError, match="winkler_stiffness must be > 0"):
        Side(normal="winkler", winkler_stiffness=-5.0)
    with pytest.raises(ValueError, match="normal must be one of"):
        Side(normal="open")
    with pytest.raises(ValueError, match="normal_velocity must be 0 on an open side"):
        Side(normal="traction", normal_velocity=1e-9)
    with pytest.raises(ValueError, match="cannot be open"):
        BoundaryConditions(left=Side(normal="traction"))
    with pytest.raises(ValueError, match="flexural_rigidity must be >= 0"):
        Side(normal="winkler", winkler_stiffness=1.0, flexural_rigidity=-1e22)
    with pytest.raises(ValueError, match="flexural_rigidity applies to normal='winkler'"):
        Side(normal="traction", flexural_rigidity=1e22)
    with pytest.raises(ValueError, match="flexural_rigidity applies to an open side"):
        Side(flexural_rigidity=1e22)
    with pytest.raises(ValueError, match="give it to the bottom side"):
        BoundaryConditions(top=Side(normal="winkler", winkler_stiffness=1.0, flexural_rigidity=1e22))
    with pytest.raises(ValueError, match="density_vy must be > 0"):
        lithostatic_traction(g, -rho, G)
    with pytest.raises(ValueError, match="gravity must be > 0"):
        lithostatic_traction(g, rho, 0.0)
    lith = BoundaryConditions(bottom=Side(normal="traction", normal_traction="lithostatic"))
    with pytest.raises(ValueError, match="lithostatic traction, which needs gravity > 0"):
        StokesFlow(bc=lith, gravity=0.0)
    both = BoundaryConditions(bottom=Side(normal="traction", normal_traction="lithostatic"),
                              top=Side(normal="traction"))
    with pytest.raises(ValueError, match="nothing fixes the box's vertical position"):
        StokesFlow(bc=both)
    StokesFlow(bc=both, fssa=1.0)
    with pytest.raises(ValueError, match="must be resolved to numbers"):
        solve_stokes(g, np.ones(g.shape("basic")), np.ones(g.shape("pressure")), bc=lith)


def test_airy_block_over_an_open_base_rises_to_its_isostatic_elevation():
    """H (1 - rho_c / rho_m) of the verification case at its quick resolution, within 2 %."""
    from litholab.verify.section_base import _airy_run

    info = _airy_run(80, 36)
    assert info["elevation"] == pytest.approx(info["expected"], rel=0.02)
    assert abs(info["far_field_m"]) < 0.02 * info["expected"]


def test_plateau_over_a_winkler_base_floats_at_the_airy_elevation_of_its_crust():
    """h = (h + w)(1 - rho_c / rho_m) at the plateau's centre after 1 Myr (the verification case, quick size),
    within 2 %: the root w = h rho_c / (rho_m - rho_c) is the base's deflection under the spreading plateau."""
    from litholab.verify.section_base import AIRY, _winkler_run

    info = _winkler_run(80, 24)
    assert info["elevation"] == pytest.approx(info["expected"], rel=0.02)
    assert info["base_deflection_m"] > 0 and 0.3 * AIRY["plateau"] < info["crust_above_base_m"] < AIRY["plateau"]


def test_plateau_over_a_plate_deflects_its_base_as_landlabs_flexure1d():
    """The ``flexural_base`` case at its quick size: the base's deflection within 0.5 % of Landlab's Flexure1D
    under the current load, and the plate spreads the load (the centre sinks less than its local root)."""
    from litholab.verify.section_base import _flexure_run

    info = _flexure_run(80, 24)
    assert info["error"] < 5e-3
    assert info["centre_deflection_m"] < 0.97 * info["centre_local_airy_m"]
