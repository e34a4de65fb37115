"""Assembly, boundary conditions and back ends of the staggered Stokes solver."""

import numpy as np
import pytest

from litholab.grid import StaggeredGrid
from litholab.linalg import solve_linear
from litholab.stokes import BoundaryConditions, Side, SolverError, pardiso_available, solve_stokes

BACKENDS = ["superlu"] + (["pardiso"] if pardiso_available() else [])


def const_eta(grid, eta=1.0):
    return np.full(grid.shape("basic"), eta), np.full(grid.shape("pressure"), eta)


def divergence(grid, vx, vy):
    return np.diff(vx, axis=1) / grid.dx + np.diff(vy, axis=0) / grid.dy


@pytest.mark.parametrize("solver", BACKENDS)
def test_couette_exact(solver):
    """Moving top wall, fixed bottom, linear profile through the sides: v = U y / H."""
    g = StaggeredGrid(7, 5, width=3.0, height=2.0)
    U = 2.5
    prof = U * g.y_centres / g.height
    side = Side("free_slip", normal_velocity=prof)
    bc = BoundaryConditions(side, side, "no_slip", Side("no_slip", tangential_velocity=U))
    s = solve_stokes(g, *const_eta(g, 7.0), bc=bc, solver=solver)
    assert np.max(np.abs(s.vx - prof[:, None])) < 1e-13 * U
    assert np.max(np.abs(s.vy)) < 1e-13 * U
    assert np.max(np.abs(s.pressure)) < 1e-12
    assert s.relative_residual < 1e-12


@pytest.mark.parametrize("solver", BACKENDS)
@pytest.mark.parametrize("driver", ["body_force", "pressure_gradient"])
def test_poiseuille_exact(solver, driver):
    """Plane Poiseuille flow between no-slip walls: vx = G y (H - y) / (2 eta)."""
    g = StaggeredGrid(8, 6, width=2.0, height=1.5)
    G, eta = 3.0, 0.5
    y = g.y_centres
    prof = G / (2 * eta) * y * (g.height - y)
    side = Side("free_slip", normal_velocity=prof)
    bc = BoundaryConditions(side, side, "no_slip", "no_slip", pressure="point", pressure_cell=(0, 0))
    fx = np.full(g.shape("vx"), G) if driver == "body_force" else None
    s = solve_stokes(g, *const_eta(g, eta), body_force_x=fx, bc=bc, solver=solver)
    # exact on the grid: the error is the factorisation's round-off (below 1e-12 of the peak)
    assert np.max(np.abs(s.vx - prof[:, None])) < 1e-12 * prof.max()
    assert np.max(np.abs(s.vy)) < 1e-12 * prof.max()
    # pressure: constant with the body force, dP/dx = -G without it; zero in cell (0, 0)
    dpdx = 0.0 if driver == "body_force" else -G
    expected = dpdx * (g.x_centres - g.x_centres[0])[None, :] * np.ones((g.ny, 1))
    assert np.max(np.abs(s.pressure - expected)) < 1e-12 * G * g.width


def test_hydrostatic_pressure_and_mean_fix():
    """Uniform density at rest: v = 0 and P = rho g (y_top - y) + const, mean fixed."""
    g = StaggeredGrid(6, 8, width=1.0, height=2.0)
    rho, grav = 3000.0, 9.81
    s = solve_stokes(g, *const_eta(g, 1e21), density_vy=np.full(g.shape("vy"), rho), gravity=grav,
                     bc=BoundaryConditions(pressure="mean", pressure_value=5e6))
    assert np.max(np.abs(s.vx)) < 1e-30 and np.max(np.abs(s.vy)) < 1e-30
    dp = -np.diff(s.pressure, axis=0) / g.dy
    np.testing.assert_allclose(dp, rho * grav, rtol=1e-10)
    assert s.pressure.mean() == pytest.approx(5e6, rel=1e-12)


def _variable_eta(g, seed=0):
    rng = np.random.default_rng(seed)
    return 10 ** rng.uniform(-3, 3, g.shape("basic")), 10 ** rng.uniform(-3, 3, g.shape("pressure"))


@pytest.mark.parametrize("solver", BACKENDS)
def test_mass_balance_each_cell(solver):
    """Discrete divergence vanishes in every cell, including the pressure cell."""
    g = StaggeredGrid(12, 10, width=1.2, height=1.0)
    eb, ep = _variable_eta(g)
    X, Y = g.family("vy").meshgrid()
    rho = np.sin(3 * X) * np.cos(2 * Y)
    s = solve_stokes(g, eb, ep, density_vy=rho, gravity=1.0, solver=solver)
    vmax = max(np.abs(s.vx).max(), np.abs(s.vy).max())
    assert vmax > 0
    assert np.max(np.abs(divergence(g, s.vx, s.vy))) < 1e-10 * vmax / g.dx


def test_mass_balance_with_inflow_outflow():
    """Inflow on the left, outflow split over right and top: every cell conserves volume."""
    g = StaggeredGrid(10, 8, width=2.0, height=1.0)
    vin = 1.0
    out_top = vin * g.height / g.width  # half of the inflow leaves through the top
    bc = BoundaryConditions(Side("free_slip", normal_velocity=vin), Side("free_slip", normal_velocity=0.5 * vin),
                            "no_slip", Side("free_slip", normal_velocity=0.5 * out_top))
    s = solve_stokes(g, *const_eta(g), bc=bc)
    assert np.max(np.abs(divergence(g, s.vx, s.vy))) < 1e-11
    np.testing.assert_allclose(s.vx[:, 0], vin)
    np.testing.assert_allclose(s.vy[-1, :], 0.5 * out_top)


def test_mirror_symmetry():
    """A density field symmetric about x = W/2 gives vx antisymmetric, vy and P symmetric."""
    g = StaggeredGrid(16, 12, width=2.0, height=1.5)
    Xv, Yv = g.family("vy").meshgrid()
    rho = np.exp(-((Xv - 1.0) ** 2 + (Yv - 0.7) ** 2) / 0.05)
    Xb, _ = g.family("basic").meshgrid()
    Xp, _ = g.family("pressure").meshgrid()
    eb = 1.0 + 100.0 * (np.abs(Xb - 1.0) < 0.3)
    ep = 1.0 + 100.0 * (np.abs(Xp - 1.0) < 0.3)
    s = solve_stokes(g, eb, ep, density_vy=rho, gravity=1.0, bc=BoundaryConditions("no_slip", "no_slip"))
    scale = np.abs(s.vy).max()
    np.testing.assert_allclose(s.vx, -s.vx[:, ::-1], atol=1e-12 * scale)
    np.testing.assert_allclose(s.vy, s.vy[:, ::-1], atol=1e-12 * scale)
    np.testing.assert_allclose(s.pressure, s.pressure[:, ::-1], atol=1e-10 * np.abs(s.pressure).max())
    assert np.all(s.vy[1:-1, :][np.abs(Xv[1:-1, :] - 1.0) < 0.1] < 0)  # heavy blob sinks


def _free_slip_mode_error(n):
    """Max error against the free-slip eigenmode (eta = 1, g = 1, rho = cos(pi x) sin(pi y)):
    vx = sin(pi x) cos(pi y) / (4 pi^2), vy = -cos(pi x) sin(pi y) / (4 pi^2), P = cos cos / (2 pi)."""
    g = StaggeredGrid(n, n, width=1.0, height=1.0)
    Xv, Yv = g.family("vy").meshgrid()
    Xx, Yx = g.family("vx").meshgrid()
    Xp, Yp = g.family("pressure").meshgrid()
    s = solve_stokes(g, *const_eta(g), density_vy=np.cos(np.pi * Xv) * np.sin(np.pi * Yv), gravity=1.0,
                     bc=BoundaryConditions.free_slip())
    a = 1.0 / (4 * np.pi**2)
    ev = max(np.abs(s.vx - a * np.sin(np.pi * Xx) * np.cos(np.pi * Yx)).max(),
             np.abs(s.vy + a * np.cos(np.pi * Xv) * np.sin(np.pi * Yv)).max()) / a
    ep = np.abs(s.pressure - np.cos(np.pi * Xp) * np.cos(np.pi * Yp) / (2 * np.pi)).max() * 2 * np.pi
    return ev, ep


def test_free_slip_eigenmode_second_order():
    """Free slip on every side reproduces the analytic cellular mode at second order."""
    (v1, p1), (v2, p2) = _free_slip_mode_error(16), _free_slip_mode_error(32)
    assert v1 < 1e-2 and p1 < 2e-2
    assert np.log2(v1 / v2) == pytest.approx(2.0, abs=0.15)
    assert np.log2(p1 / p2) == pytest.approx(2.0, abs=0.3)


def _wall_ratios(n):
    g = StaggeredGrid(n, n, width=1.0, height=1.0)
    Xv, Yv = g.family("vy").meshgrid()
    rho = np.cos(np.pi * Xv) * np.sin(np.pi * Yv)
    free = solve_stokes(g, *const_eta(g), density_vy=rho, gravity=1.0, bc=BoundaryConditions.free_slip())
    noslip = solve_stokes(g, *const_eta(g), density_vy=rho, gravity=1.0, bc=BoundaryConditions.no_slip())
    for s in (free, noslip):
        assert np.all(s.vx[:, [0, -1]] == 0) and np.all(s.vy[[0, -1], :] == 0)
    assert np.abs(noslip.vy).max() < np.abs(free.vy).max()
    return (np.abs(free.vx[0]).max() / np.abs(free.vx).max(),
            np.abs(noslip.vx[0]).max() / np.abs(noslip.vx).max())


def test_no_slip_suppresses_wall_flow():
    """Same forcing with no-slip walls: the vx row dy/2 from the wall carries O(dy) of the flow."""
    (free20, ns20), (free40, ns40) = _wall_ratios(20), _wall_ratios(40)
    assert free20 > 0.95 and free40 > 0.95  # free slip: the wall row moves with the interior
    assert ns20 < 0.35 and ns40 / ns20 == pytest.approx(0.5, abs=0.05)


def test_backends_agree():
    if not pardiso_available():
        pytest.fail("pypardiso is part of this environment and must be importable")
    g = StaggeredGrid(20, 16, width=1.0, height=1.0)
    eb, ep = _variable_eta(g, seed=3)
    X, Y = g.family("vy").meshgrid()
    rho = np.sin(5 * X + Y)
    a = solve_stokes(g, eb, ep, density_vy=rho, gravity=1.0, solver="superlu")
    b = solve_stokes(g, eb, ep, density_vy=rho, gravity=1.0, solver="pardiso")
    assert a.info["backend"] == "superlu" and b.info["backend"] == "pardiso"
    np.testing.assert_allclose(a.vy, b.vy, atol=1e-9 * np.abs(a.vy).max())
    np.testing.assert_allclose(a.pressure, b.pressure, atol=1e-9 * np.abs(a.pressure).max())


def test_auto_picks_backend_by_size():
    """auto: SuperLU for small systems, pardiso (when installed) from AUTO_PARDISO_MIN_UNKNOWNS up."""
    from litholab.linalg import AUTO_PARDISO_MIN_UNKNOWNS, resolve_backend

    g = StaggeredGrid(4, 4, width=1.0, height=1.0)
    assert solve_stokes(g, *const_eta(g), solver="auto").info["backend"] == "superlu"
    big = resolve_backend("auto", AUTO_PARDISO_MIN_UNKNOWNS)
    assert big == ("pardiso" if pardiso_available() else "superlu")


@pytest.mark.parametrize("solver", BACKENDS)
@pytest.mark.parametrize("contrast", [1e10, 1e20])
def test_stiff_contrast_reaches_small_residual(solver, contrast):
    """A 1e10 or 1e20 viscosity jump through the domain still solves to a small residual."""
    g = StaggeredGrid(24, 24, width=1.0, height=1.0)
    Xb, _ = g.family("basic").meshgrid()
    Xp, _ = g.family("pressure").meshgrid()
    Xv, Yv = g.family("vy").meshgrid()
    s = solve_stokes(g, np.where(Xb > 0.5, contrast, 1.0), np.where(Xp > 0.5, contrast, 1.0),
                     density_vy=-np.sin(np.pi * Yv) * np.cos(np.pi * Xv), gravity=1.0, solver=solver)
    assert s.relative_residual < 1e-10
    assert np.all(np.isfinite(s.vx)) and np.all(np.isfinite(s.pressure))


def test_solver_error_on_inaccurate_solve():
    """A singular system raises SolverError instead of returning garbage."""
    import scipy.sparse as sp

    A = sp.csr_matrix(np.array([[1.0, 1.0], [1.0, 1.0]]))
    with pytest.raises(SolverError):
        solve_linear(A, np.array([1.0, 0.0]), solver="superlu")


# --- bad inputs -------------------------------------------------------------------------------

def test_rejects_non_positive_viscosity():
    g = StaggeredGrid(4, 4, width=1.0, height=1.0)
    eb, ep = const_eta(g)
    eb[1, 1] = -1.0
    with pytest.raises(ValueError, match="eta_basic must be > 0 Pa s"):
        solve_stokes(g, eb, ep)
    eb[1, 1] = 1.0
    ep[0, 0] = 0.0
    with pytest.raises(ValueError, match="eta_pressure must be > 0"):
        solve_stokes(g, eb, ep)


def test_rejects_nan_density_and_wrong_shape():
    g = StaggeredGrid(4, 4, width=1.0, height=1.0)
    rho = np.ones(g.shape("vy"))
    rho[2, 1] = np.nan
    with pytest.raises(ValueError, match="density_vy must be finite"):
        solve_stokes(g, *const_eta(g), density_vy=rho)
    with pytest.raises(ValueError, match=r"eta_basic must have shape \(5, 5\), got shape \(4, 4\)"):
        solve_stokes(g, np.ones((4, 4)), np.ones((4, 4)))


def test_rejects_inconsistent_inflow_outflow():
    g = StaggeredGrid(4, 4, width=1.0, height=1.0)
    bc = BoundaryConditions(left=Side("free_slip", normal_velocity=1.0))
    with pytest.raises(ValueError, match="boundary normal velocities must balance"):
        solve_stokes(g, *const_eta(g), bc=bc)


def test_rejects_grid_too_small_and_bad_options():
    with pytest.raises(ValueError, match="nx must be an integer number of cells >= 2, got 1"):
        StaggeredGrid(1, 4, width=1.0, height=1.0)
    g = StaggeredGrid(4, 4, width=1.0, height=1.0)
    with pytest.raises(ValueError, match="solver must be one of"):
        solve_stokes(g, *const_eta(g), solver="mumps")
    with pytest.raises(ValueError, match="fssa needs dt"):
        solve_stokes(g, *const_eta(g), density_vy=np.ones(g.shape("vy")), fssa=0.5)
    with pytest.raises(ValueError, match=r"fssa \(theta\) must be in \(0, 1\]"):
        solve_stokes(g, *const_eta(g), density_vy=np.ones(g.shape("vy")), fssa=2.0, dt=1.0)
    with pytest.raises(ValueError, match="tangential_velocity must be 0 on a free_slip side"):
        Side("free_slip", tangential_velocity=1.0)
    with pytest.raises(ValueError, match=r"left.normal_velocity must be a scalar or have shape \(4,\)"):
        solve_stokes(g, *const_eta(g), bc=BoundaryConditions(left=Side(normal_velocity=np.ones(3))))


@pytest.mark.parametrize("rate", [1e-15, -1e-15])
def test_pure_shear_extension_and_shortening_exact(rate):
    """Normal velocities vx = e (x - W/2), vy = -e (y - H/2) on the sides: the interior is exact."""
    g = StaggeredGrid(9, 7, width=3.0e5, height=2.0e5)
    vl, vr = -rate * g.width / 2, rate * g.width / 2
    vb, vt = rate * g.height / 2, -rate * g.height / 2
    bc = BoundaryConditions(Side("free_slip", normal_velocity=vl), Side("free_slip", normal_velocity=vr),
                            Side("free_slip", normal_velocity=vb), Side("free_slip", normal_velocity=vt))
    s = solve_stokes(g, *const_eta(g, 1e21), bc=bc)
    Xx, _ = g.family("vx").meshgrid()
    _, Yy = g.family("vy").meshgrid()
    scale = abs(rate) * g.width
    np.testing.assert_allclose(s.vx, rate * (Xx - g.width / 2), atol=1e-13 * scale)
    np.testing.assert_allclose(s.vy, -rate * (Yy - g.height / 2), atol=1e-13 * scale)
    assert np.max(np.abs(s.pressure)) < 1e-9 * 2e21 * abs(rate)  # uniform deviatoric stress, P = mean = 0


def test_rejects_pressure_cell_outside():
    g = StaggeredGrid(4, 3, width=1.0, height=1.0)
    with pytest.raises(ValueError, match=r"pressure_cell must be \(iy, ix\) inside the 3x4 cells, got \(3, 0\)"):
        solve_stokes(g, *const_eta(g), bc=BoundaryConditions(pressure="point", pressure_cell=(3, 0)))
    with pytest.raises(ValueError, match="pressure must be one of 'mean', 'point', got 'zero'"):
        BoundaryConditions(pressure="zero")


def test_smallest_grid_solves():
    """2 x 2 cells (the smallest grid) with no-slip walls: the extrapolation stencil still fits."""
    g = StaggeredGrid(2, 2, width=1.0, height=1.0)
    s = solve_stokes(g, *const_eta(g), density_vy=np.array([[0.0, 0.0], [1.0, -1.0], [0.0, 0.0]]), gravity=1.0,
                     bc=BoundaryConditions.no_slip())
    assert s.relative_residual < 1e-12
    assert s.vy[1, 0] < 0 < s.vy[1, 1]  # heavy side sinks, light side rises
    assert np.max(np.abs(divergence(g, s.vx, s.vy))) < 1e-12 * np.abs(s.vy).max() / g.dx
