"""Verification cases of the staggered-grid Stokes solver (group ``stokes``).

Set-ups and reference numbers as in the project's ``VERIFICATION.md``. Each
case returns :class:`~litholab.verify.report.Record` objects: error against
the analytic or published reference and the wall time, side by side.
"""

from __future__ import annotations

import numpy as np

from ..grid import StaggeredGrid
from ..markers import MarkerSwarm, advect_on_grid, courant_dt, markers_to_grid
from ..stokes import BoundaryConditions, SolverError, pardiso_available, solve_stokes
from ..stokes.analytic import SolCx, SolKz
from ..surface import InterfaceChain, StickyAir, fraction_below
from .report import Record, fill_orders, timed

GROUP = "stokes"
SECONDS_PER_YEAR = 365.25 * 24 * 3600.0
MEANS = ("arithmetic", "geometric", "harmonic")


def _record(case, method, resolution, metric, value, reference, error, wall, **extra):
    return Record(case=case, group=GROUP, method=method, resolution=list(resolution), metric=metric,
                  value=None if value is None else float(value),
                  reference=None if reference is None else float(reference),
                  error=None if error is None else float(error), wall_s=float(wall), extra=extra)


def _l1(a, b):
    return float(np.abs(a - b).mean())


def _unit_square_errors(ref, grid, eta_basic, eta_pressure, solver="auto"):
    """Solve a unit-square reference problem; return L1 velocity/pressure errors and the solution."""
    rho = ref.density(*grid.family("vy").meshgrid())
    sol, wall = timed(solve_stokes, grid, eta_basic, eta_pressure, density_vy=rho, gravity=1.0, solver=solver)
    vx, vy, p = ref.on_grid(grid)
    ev = float((np.abs(sol.vx - vx).sum() + np.abs(sol.vy - vy).sum()) / (vx.size + vy.size))
    return ev, _l1(sol.pressure, p), sol, wall


# --- SolCx / SolKz --------------------------------------------------------------------------------

def solcx(quick: bool) -> list[Record]:
    """SolCx (1 | 1e6 jump at x = 0.5): viscosity on the nodes and from markers with each mean."""
    ref = SolCx(1.0, 1e6)
    sizes = (32, 64, 128) if quick else (32, 64, 128, 256)
    per_cell = 16
    records = []
    for n in sizes:
        g = StaggeredGrid(n, n, width=1.0, height=1.0)
        methods = {"nodal": lambda g=g: (ref.viscosity(g.family("basic").meshgrid()[0]),
                                         ref.viscosity(g.family("pressure").meshgrid()[0]))}
        swarm = MarkerSwarm.regular(g, per_cell, seed=1)
        eta_m = ref.viscosity(swarm.x)
        for mean in MEANS:
            methods[f"markers/{mean}"] = lambda mean=mean, g=g: tuple(
                markers_to_grid(g, fam, swarm.x, swarm.y, eta_m, mean=mean)[0] for fam in ("basic", "pressure"))
        for method, viscosity in methods.items():
            (eb, ep), t_avg = timed(viscosity)
            ev, ep_err, sol, wall = _unit_square_errors(ref, g, eb, ep)
            extra = dict(relative_residual=sol.relative_residual, averaging_s=t_avg, h=1.0 / n,
                         eta_a=1.0, eta_b=1e6, reference_solution="semi-analytic SolCx (exact slab propagators)")
            if method != "nodal":
                extra["markers_per_cell"] = len(swarm) / g.n_cells
            records.append(_record("solcx", method, (n, n), "L1_velocity", None, None, ev, wall + t_avg, **extra))
            records.append(_record("solcx", method, (n, n), "L1_pressure", None, None, ep_err, wall + t_avg,
                                   **extra))
    return fill_orders(records)


def solkz(quick: bool) -> list[Record]:
    """SolKz (eta = exp(2 B y), 1e6 contrast): nodal viscosity, second order expected."""
    ref = SolKz()
    sizes = (32, 64, 128) if quick else (32, 64, 128, 256)
    records = []
    for n in sizes:
        g = StaggeredGrid(n, n, width=1.0, height=1.0)
        eb = ref.viscosity(g.family("basic").meshgrid()[1])
        ep = ref.viscosity(g.family("pressure").meshgrid()[1])
        ev, ep_err, sol, wall = _unit_square_errors(ref, g, eb, ep)
        extra = dict(relative_residual=sol.relative_residual, h=1.0 / n, B=ref.B,
                     reference_solution="SolKz by collocation (scipy solve_bvp, tol 1e-10)")
        records.append(_record("solkz", "nodal", (n, n), "L1_velocity", None, None, ev, wall, **extra))
        records.append(_record("solkz", "nodal", (n, n), "L1_pressure", None, None, ep_err, wall, **extra))
    return fill_orders(records)


# --- stiffness sweep ------------------------------------------------------------------------------

def stiffness_sweep(quick: bool) -> list[Record]:
    """SolCx with contrasts 1e0..1e10, per back end and viscosity transfer: residual and error."""
    n = 64 if quick else 128
    g = StaggeredGrid(n, n, width=1.0, height=1.0)
    xb, xp = g.family("basic").meshgrid()[0], g.family("pressure").meshgrid()[0]
    swarm = MarkerSwarm.regular(g, 16, seed=2)
    backends = ["superlu"] + (["pardiso"] if pardiso_available() else [])
    records = []
    for backend in backends:
        for transfer in ("nodal", "markers/arithmetic"):
            for exponent in range(0, 11):
                contrast = 10.0**exponent
                ref = SolCx(1.0, contrast)
                if transfer == "nodal":
                    eb, ep = ref.viscosity(xb), ref.viscosity(xp)
                else:
                    eta = ref.viscosity(swarm.x)
                    eb, ep = (markers_to_grid(g, f, swarm.x, swarm.y, eta)[0] for f in ("basic", "pressure"))
                method = f"{backend}/{transfer}/contrast=1e{exponent}"
                try:
                    ev, _, sol, wall = _unit_square_errors(ref, g, eb, ep, solver=backend)
                except SolverError as err:
                    records.append(_record("stiffness_sweep", method, (n, n), "L1_velocity", None, None, None, 0.0,
                                           contrast=contrast, relative_residual=None, error_message=str(err)))
                    continue
                vmax = max(np.abs(sol.vx).max(), np.abs(sol.vy).max())
                records.append(_record("stiffness_sweep", method, (n, n), "L1_velocity", None, None, ev, wall,
                                       contrast=contrast, relative_residual=sol.relative_residual,
                                       refinements=sol.info["refinements"], relative_error=ev / vmax))
    return records


# --- sinking block --------------------------------------------------------------------------------

def _block_fields(grid, eta_medium, eta_block, x0, x1, y0, y1, rho_medium, rho_block):
    def inside(fam):
        X, Y = grid.family(fam).meshgrid()
        return (X >= x0) & (X <= x1) & (Y >= y0) & (Y <= y1)

    eb = np.where(inside("basic"), eta_block, eta_medium)
    ep = np.where(inside("pressure"), eta_block, eta_medium)
    rho = np.where(inside("vy"), rho_block, rho_medium)
    return eb, ep, rho


def sinking_block(quick: bool) -> list[Record]:
    """Gerya's sinking block: block velocity across block/medium viscosity ratios 1e-6..1e6."""
    L, eta_m, drho, g0 = 500e3, 1e21, 100.0, 9.81
    n = 50 if quick else 100
    grid = StaggeredGrid(n, n, width=L, height=L)
    ix = np.argmin(np.abs(grid.x_centres - 250e3))
    iy = np.argmin(np.abs(grid.y_nodes - 350e3))
    records = []
    for exponent in range(-6, 7):
        ratio = 10.0**exponent
        eb, ep, rho = _block_fields(grid, eta_m, eta_m * ratio, 200e3, 300e3, 300e3, 400e3, 3200.0, 3300.0)
        sol, wall = timed(solve_stokes, grid, eb, ep, density_vy=rho, gravity=g0)
        v = sol.vy[iy, ix]
        records.append(_record("sinking_block", f"nodal/eta_ratio=1e{exponent}", (n, n), "block_vy_m_per_yr", v * SECONDS_PER_YEAR, None,
                               None, wall, viscosity_ratio=ratio,
                               scaled_velocity=abs(v) * eta_m / (drho * g0 * (100e3) ** 2),
                               relative_residual=sol.relative_residual))
    v_stiff = [r.value for r in records if r.extra["viscosity_ratio"] >= 1e4]
    for r in records:
        r.extra["plateau_spread_rel_ratio_ge_1e4"] = float((max(v_stiff) - min(v_stiff)) / abs(np.mean(v_stiff)))
    return records


# --- Rayleigh-Taylor ------------------------------------------------------------------------------

RT_WIDTH, RT_GROWTH = 0.9142, 0.0109402


def _rt_growth_rate(ny):
    nx = int(round(ny * RT_WIDTH))
    g = StaggeredGrid(nx, ny, width=RT_WIDTH, height=1.0)
    amp = 0.02
    xs = np.linspace(0.0, RT_WIDTH, 4 * nx + 1)
    hs = 0.2 + amp * np.cos(np.pi * xs / RT_WIDTH)
    rho = 1.0 - fraction_below(g, "vy", xs, hs)  # light (0) below the interface, heavy (1) above
    bc = BoundaryConditions("free_slip", "free_slip", "no_slip", "no_slip")
    sol = solve_stokes(g, np.ones(g.shape("basic")), np.ones(g.shape("pressure")), density_vy=rho, gravity=1.0,
                       bc=bc)
    # vertical velocity at the interface, projected on the perturbation mode cos(pi x / W)
    h = 0.2 + amp * np.cos(np.pi * g.x_centres / RT_WIDTH)
    vy_if = np.array([np.interp(h[j], g.y_nodes, sol.vy[:, j]) for j in range(nx)])
    mode = np.cos(np.pi * g.x_centres / RT_WIDTH)
    return float((vy_if * mode).sum() / (amp * (mode**2).sum())), sol, g


def rayleigh_taylor(quick: bool) -> list[Record]:
    """van Keken et al. (1997) isoviscous RT: initial growth rate of the interface mode."""
    sizes = (32, 64, 128) if quick else (32, 64, 128, 256)
    records = []
    for ny in sizes:
        (rate, sol, g), wall = timed(_rt_growth_rate, ny)
        records.append(_record("rayleigh_taylor", "nodal/volume-fraction", (g.nx, g.ny), "growth_rate", rate,
                               RT_GROWTH, abs(rate - RT_GROWTH), wall, h=1.0 / ny,
                               relative_error=abs(rate - RT_GROWTH) / RT_GROWTH,
                               relative_residual=sol.relative_residual,
                               definition="vy at the interface projected on cos(pi x / W), over amplitude 0.02"))
    return fill_orders(records)


CASES = {
    "solcx": solcx,
    "solkz": solkz,
    "sinking_block": sinking_block,
    "rayleigh_taylor": rayleigh_taylor,
    "stiffness_sweep": stiffness_sweep,
}
