"""Verification cases of the staggered-grid Stokes solver (group ``stokes``).

Set-ups and reference numbers as in the project's ``VERIFICATION.md``. Each
case returns :class:`~litholab.verify.report.Record` objects: error against
the analytic or published reference and the wall time, side by side.
"""

from __future__ import annotations

from functools import partial

import numpy as np

from ..grid import StaggeredGrid
from ..linalg import amg_available
from ..markers import MEANS, MarkerSwarm, markers_to_grid
from ..materials import Material, MaterialTable
from ..model import Model, StokesFlow
from ..stokes import BoundaryConditions, SolverError, pardiso_available, solve_stokes
from ..stokes.analytic import SolCx, SolKz
from ..surface import InterfaceChain, StickyAir, fraction_below
from .report import Record, fill_orders, timed

GROUP = "stokes"
SECONDS_PER_YEAR = 365.25 * 24 * 3600.0


_record = partial(Record.of, GROUP)


#: Density (kg/m^3) standing in for a density of 0 (sticky air, the light fluid of a non-dimensional
#: Rayleigh-Taylor set-up): a :class:`~litholab.materials.Material` needs density > 0. Its buoyancy is
#: below 1e-12 of the other materials' in every case here.
DENSITY_FLOOR = 1e-12


def flow_materials(density, viscosity) -> MaterialTable:
    """A table of purely mechanical materials, id ``i`` with ``density[i]`` (kg/m^3) and ``viscosity[i]`` (Pa s).

    Densities of 0 become :data:`DENSITY_FLOOR`; the thermal properties are
    placeholders (1 in SI units), unused without a thermal process.

    Examples
    --------
    >>> flow_materials([0.0, 3300.0], [1e18, 1e21]).values("density")
    array([1.0e-12, 3.3e+03])
    """
    return MaterialTable([Material(f"material_{i}", density=max(float(d), DENSITY_FLOOR), thermal_conductivity=1.0,
                                   heat_capacity=1.0, viscosity=float(v))
                          for i, (d, v) in enumerate(zip(density, viscosity, strict=True))])


def _l1(a, b):
    return float(np.abs(a - b).mean())


def _unit_square_errors(ref, grid, eta_basic, eta_pressure, solver="auto", rtol=1e-10):
    """Solve a unit-square reference problem; return L1 velocity/pressure errors and the solution."""
    rho = ref.density(*grid.family("vy").meshgrid())
    sol, wall = timed(solve_stokes, grid, eta_basic, eta_pressure, density_vy=rho, gravity=1.0, solver=solver,
                      rtol=rtol)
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
            if method == "nodal" and amg_available():
                records += _iterative_records("solcx", "nodal/amg", (n, n), ref, g, eb, ep, ev, ep_err)
    return fill_orders(records)


#: Relative residual of the ``"amg"`` verification solves: the pressure of a 1e6 jump needs two
#: more digits of residual than the velocity to agree with the direct solve to 1e-6.
ITERATIVE_RTOL = 1e-12


def _iterative_records(case, method, resolution, ref, g, eb, ep, ev_direct, ep_direct):
    """The same unit-square problem with the ``"amg"`` back end: its errors and their difference from the direct.

    The iterative solve is taken to ``ITERATIVE_RTOL``, so that its
    errors match the direct solver's to 1e-6 relative.
    """
    try:
        ev, ep_err, sol, wall = _unit_square_errors(ref, g, eb, ep, solver="amg", rtol=ITERATIVE_RTOL)
    except SolverError as err:
        return [_record(case, method, resolution, "L1_velocity", None, None, None, 0.0, relative_residual=None,
                        error_message=str(err))]
    extra = dict(relative_residual=sol.relative_residual, iterations=sol.info["iterations"],
                 velocity_error_rel_diff_from_direct=abs(ev - ev_direct) / ev_direct,
                 pressure_error_rel_diff_from_direct=abs(ep_err - ep_direct) / ep_direct)
    return [_record(case, method, resolution, "L1_velocity", None, None, ev, wall, **extra),
            _record(case, method, resolution, "L1_pressure", None, None, ep_err, wall, **extra)]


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
    """SolCx with contrasts 1e0..1e10, per back end and viscosity transfer: residual and error.

    The direct back ends on 64 x 64 cells (128 x 128 in the full run) with
    nodal and marker viscosity; the ``"amg"`` back end with nodal viscosity;
    the full run adds every back end on 200 x 200 cells (nodal). A back end
    that cannot reach the residual is recorded as refused, with its message.
    """
    n = 64 if quick else 128
    direct = ["superlu"] + (["pardiso"] if pardiso_available() else [])
    records = _sweep(n, direct, ("nodal", "markers/arithmetic"))
    if amg_available():
        records += _sweep(n, ["amg"], ("nodal",))
    if not quick:
        records += _sweep(200, direct + (["amg"] if amg_available() else []), ("nodal",))
    return records


def _sweep(n, backends, transfers):
    g = StaggeredGrid(n, n, width=1.0, height=1.0)
    xb, xp = g.family("basic").meshgrid()[0], g.family("pressure").meshgrid()[0]
    swarm = MarkerSwarm.regular(g, 16, seed=2)
    records = []
    for backend in backends:
        for transfer in transfers:
            for exponent in range(11):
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
                                       refinements=sol.info["refinements"], iterations=sol.info["iterations"],
                                       relative_error=ev / vmax))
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
    """Gerya's sinking block: block velocity across block/medium viscosity ratios 1e-6..1e6.

    With ``pyamg`` installed, the same solves with the ``"amg"`` back end follow as case
    ``sinking_block_iterative`` (velocity and its relative difference from the direct solve).
    """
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
        records.append(_record("sinking_block", f"nodal/eta_ratio=1e{exponent}", (n, n), "block_vy_m_per_yr",
                               v * SECONDS_PER_YEAR, None, None, wall, viscosity_ratio=ratio,
                               scaled_velocity=abs(v) * eta_m / (drho * g0 * (100e3) ** 2),
                               relative_residual=sol.relative_residual))
    v_stiff = [r.value for r in records if r.extra["viscosity_ratio"] >= 1e4]
    for r in records:
        r.extra["plateau_spread_rel_ratio_ge_1e4"] = float((max(v_stiff) - min(v_stiff)) / abs(np.mean(v_stiff)))
    if amg_available():
        direct = {r.extra["viscosity_ratio"]: r.value for r in records}
        for exponent in range(-6, 7):
            ratio = 10.0**exponent
            eb, ep, rho = _block_fields(grid, eta_m, eta_m * ratio, 200e3, 300e3, 300e3, 400e3, 3200.0, 3300.0)
            method = f"nodal/amg/eta_ratio=1e{exponent}"
            try:
                sol, wall = timed(solve_stokes, grid, eb, ep, density_vy=rho, gravity=g0, solver="amg",
                                  rtol=ITERATIVE_RTOL)
            except SolverError as err:
                records.append(_record("sinking_block_iterative", method, (n, n), "block_vy_m_per_yr", None, None,
                                       None, 0.0, viscosity_ratio=ratio, relative_residual=None,
                                       error_message=str(err)))
                continue
            v = sol.vy[iy, ix] * SECONDS_PER_YEAR
            records.append(_record("sinking_block_iterative", method, (n, n), "block_vy_m_per_yr", v, None, None,
                                   wall, viscosity_ratio=ratio, relative_residual=sol.relative_residual,
                                   iterations=sol.info["iterations"],
                                   rel_diff_from_direct=abs(v - direct[ratio]) / abs(direct[ratio])))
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


RT_VRMS_PEAK, RT_T_PEAK = 3.0916e-3, 208.99


RT_MARKERS_PER_CELL, RT_MIN_MARKERS_PER_CELL = 16, 6


def _rt_evolution(ny, max_dt, courant, population=True):
    """Markers (rk4) through the first overturn; the first vrms peak by a parabola through the maximum.

    With ``population`` (default) the :class:`~litholab.model.Model`'s default population control
    (:func:`~litholab.model.default_population`: for 16 markers per cell it refills cells that
    fall below ``RT_MIN_MARKERS_PER_CELL`` markers, new markers taking the nearest marker's
    material, and thins cells above twice ``RT_MARKERS_PER_CELL``): the flow along the walls and
    the rising diapir otherwise empty cells and leave nodes without markers. ``False`` turns it
    off (``population=None``).
    """
    from ..stokes.diagnostics import vrms

    g = StaggeredGrid(int(round(ny * RT_WIDTH)), ny, width=RT_WIDTH, height=1.0)
    swarm = MarkerSwarm.regular(g, RT_MARKERS_PER_CELL, seed=0)
    swarm.material = (swarm.y > 0.2 + 0.02 * np.cos(np.pi * swarm.x / RT_WIDTH)).astype(np.int32)
    flow = StokesFlow(bc=BoundaryConditions("free_slip", "free_slip", "no_slip", "no_slip"), gravity=1.0,
                      viscosity_mean="arithmetic")
    materials = flow_materials([0.0, 1.0], [1.0, 1.0])
    if population:
        model = Model(g, swarm, materials, stokes=flow, courant=courant)    # the default population control
    else:
        model = Model(g, swarm, materials, stokes=flow, courant=courant, population=None)
    t, v = [], []
    injected = 0
    # through the first overturn: on until vrms has fallen to half its peak (the diapir has risen)
    while model.time < 600.0 and not (len(v) > 3 and max(v) > 0.5 * RT_VRMS_PEAK and v[-1] < 0.5 * max(v)):
        r = model.step(max_dt)
        t.append(r.time - r.dt)  # the velocity is that of the step's start
        v.append(vrms(g, model.fields["vx"], model.fields["vy"]))
        injected += r.info["population"].get("injected", 0)
    k = int(np.argmax(v))
    a, b, c = np.polyfit(t[k - 1:k + 2], v[k - 1:k + 2], 2)
    t_peak = -b / (2 * a)
    end = {"t_end": float(model.time), "vrms_end": float(v[-1]), "injected": int(injected)}
    return g, float(np.polyval([a, b, c], t_peak)), float(t_peak), len(v), end


def rayleigh_taylor_evolution(quick: bool) -> list[Record]:
    """van Keken et al. (1997) isoviscous RT with markers: the first vrms peak and its time.

    Markers through a default :class:`~litholab.model.Model` (its default population control)
    run through the first overturn (until vrms has fallen to half its peak); the records'
    ``t_end``, ``vrms_end`` and ``injected`` say how far and how many markers the population
    control added.
    """
    records = []
    for ny in (32,) if quick else (32, 64, 100):   # 100: van Keken's 91 x 100 cells
        max_dt, courant = 1.0, 0.25
        (g, peak, t_peak, steps, end), wall = timed(_rt_evolution, ny, max_dt, courant)
        records.append(_record("rayleigh_taylor_evolution", "markers/rk4", (g.nx, g.ny), "vrms_peak", peak,
                               RT_VRMS_PEAK, abs(peak - RT_VRMS_PEAK), wall, h=1.0 / ny,
                               relative_error=abs(peak - RT_VRMS_PEAK) / RT_VRMS_PEAK, t_peak=t_peak,
                               t_peak_reference=RT_T_PEAK, t_peak_relative_error=abs(t_peak - RT_T_PEAK) / RT_T_PEAK,
                               steps=steps, max_dt=max_dt, courant=courant, markers_per_cell=RT_MARKERS_PER_CELL,
                               min_markers_per_cell=RT_MIN_MARKERS_PER_CELL, population_control="default",
                               density_mean="arithmetic", **end))
    return fill_orders(records)


# --- topography relaxation (Crameri et al. 2012, case 1) ------------------------------------------

CRAMERI = dict(width=2800e3, depth=700e3, lid=100e3, eta_lid=1e23, eta_mantle=1e21, density=3300.0, gravity=10.0,
               amplitude=7e3, tau_kyr=14.825)
RELAX_AIR = StickyAir(thickness=50e3, viscosity=1e16, density=0.0)
RELAX_BC = BoundaryConditions("free_slip", "free_slip", "no_slip", "free_slip")


def _crameri_grid(nx, ny):
    return StaggeredGrid(nx, ny, width=CRAMERI["width"], height=CRAMERI["depth"] + RELAX_AIR.thickness)


def _crameri_surface(x):
    return CRAMERI["depth"] + CRAMERI["amplitude"] * np.cos(2 * np.pi * np.asarray(x) / CRAMERI["width"])


def _relaxation_extra(**more):
    c = RELAX_AIR.crameri_c(CRAMERI["width"], CRAMERI["eta_lid"])
    return dict(sticky_air_thickness_km=RELAX_AIR.thickness / 1e3, sticky_air_viscosity=RELAX_AIR.viscosity,
                sticky_air_density=RELAX_AIR.density, C=c, eta_lid=CRAMERI["eta_lid"], **more)


def _relaxation_markers(nx, ny, dt_yr, steps, mean):
    """Markers + tracked surface, FSSA steps; tau from a log-linear fit of the amplitude."""
    g = _crameri_grid(nx, ny)
    swarm = MarkerSwarm.regular(g, 36, seed=0)
    lid_base = CRAMERI["depth"] - CRAMERI["lid"]
    swarm.material = np.where(swarm.y > _crameri_surface(swarm.x), 0, np.where(swarm.y > lid_base, 1, 2)).astype(
        np.int32)
    xs = np.linspace(0.0, g.width, 4 * nx + 1)
    surface = InterfaceChain(xs, _crameri_surface(xs))
    mats = flow_materials([RELAX_AIR.density, CRAMERI["density"], CRAMERI["density"]],
                          [RELAX_AIR.viscosity, CRAMERI["eta_lid"], CRAMERI["eta_mantle"]])
    flow = StokesFlow(bc=RELAX_BC, gravity=CRAMERI["gravity"], viscosity_mean=mean, fssa=0.5)
    model = Model(g, swarm, mats, stokes=flow, courant=None, interfaces=[surface], population=None)

    def amplitude():
        return 0.5 * (surface.height_at(0.0) - surface.height_at(0.5 * g.width))

    t, amp = [0.0], [amplitude()]
    residual = 0.0
    for _ in range(steps):
        r = model.step(dt_yr * SECONDS_PER_YEAR)
        residual = max(residual, r.info["stokes_relative_residual"])
        t.append(model.time / SECONDS_PER_YEAR / 1e3)
        amp.append(amplitude())
    slope = np.polyfit(np.array(t), np.log(np.array(amp)), 1)[0]
    return -1.0 / slope, dict(amplitude_end_m=amp[-1], fit_window_kyr=[0.0, t[-1]], relative_residual=residual)


def _relaxation_instantaneous(nx, ny):
    """One solve with the topography as sub-cell volume fractions: tau = A / v_surface of the mode."""
    g = _crameri_grid(nx, ny)
    xs = np.linspace(0.0, g.width, 20 * nx + 1)
    hs = _crameri_surface(xs)
    lid_base = CRAMERI["depth"] - CRAMERI["lid"]

    def eta(fam):
        rock_fraction = fraction_below(g, fam, xs, hs)
        rock = np.where(g.family(fam).meshgrid()[1] > lid_base, CRAMERI["eta_lid"], CRAMERI["eta_mantle"])
        return np.exp(rock_fraction * np.log(rock) + (1 - rock_fraction) * np.log(RELAX_AIR.viscosity))

    rho = RELAX_AIR.density + (CRAMERI["density"] - RELAX_AIR.density) * fraction_below(g, "vy", xs, hs)
    sol = solve_stokes(g, eta("basic"), eta("pressure"), density_vy=rho, gravity=CRAMERI["gravity"], bc=RELAX_BC)
    h = _crameri_surface(g.x_centres)
    v_surface = np.array([np.interp(h[j], g.y_nodes, sol.vy[:, j]) for j in range(g.nx)])
    mode = np.cos(2 * np.pi * g.x_centres / g.width)
    v = (v_surface * mode).sum() / (mode**2).sum()
    return -CRAMERI["amplitude"] / v / SECONDS_PER_YEAR / 1e3, dict(relative_residual=sol.relative_residual)


def topography_relaxation(quick: bool) -> list[Record]:
    """Crameri et al. (2012) case 1: decay time of 7 km cosine topography under sticky air."""
    ref = CRAMERI["tau_kyr"]
    records = []
    # 20 steps of 1 kyr (~1.3 tau): later the amplitude falls below a tenth of a cell at 40 x 75 and
    # the marker representation of the load, not the flow, dominates the error
    dt_yr, steps = 1000.0, 20
    meshes = [(40, 75)] if quick else [(40, 75), (80, 150)]
    mean = "geometric"
    for nx, ny in meshes:
        (tau, info), wall = timed(_relaxation_markers, nx, ny, dt_yr, steps, mean)
        records.append(_record("topography_relaxation", f"markers/{mean}/fssa", (nx, ny), "relaxation_time_kyr",
                               tau, ref, abs(tau - ref), wall,
                               **_relaxation_extra(dt_yr=dt_yr, steps=steps, fssa_theta=0.5,
                                                   relative_error=abs(tau - ref) / ref, **info)))
    for nx, ny in ((40, 75), (80, 150)) if quick else ((40, 75), (80, 150), (160, 300)):
        (tau, info), wall = timed(_relaxation_instantaneous, nx, ny)
        records.append(_record("topography_relaxation", "instantaneous/volume-fraction", (nx, ny),
                               "relaxation_time_kyr", tau, ref, abs(tau - ref), wall,
                               **_relaxation_extra(relative_error=abs(tau - ref) / ref, **info)))
    return fill_orders(records)


# --- drunken sailor (Kaus et al. 2010) ------------------------------------------------------------

SAILOR_AIR = StickyAir(thickness=50e3, viscosity=1e18, density=0.0)


def _drunken_sailor_run(n, dt_yr, fssa, t_end_yr):
    L = 500e3
    g = StaggeredGrid(n, int(round(n * (L + SAILOR_AIR.thickness) / L)), width=L, height=L + SAILOR_AIR.thickness)
    swarm = MarkerSwarm.regular(g, 16, seed=0)
    interface = 400e3 + 5e3 * np.cos(2 * np.pi * swarm.x / L)
    swarm.material = np.where(swarm.y > L, 0, np.where(swarm.y > interface, 1, 2)).astype(np.int32)
    xs = np.linspace(0.0, L, 4 * n + 1)
    surface = InterfaceChain(xs, np.full(xs.size, L))
    flow = StokesFlow(bc=BoundaryConditions("free_slip", "free_slip", "no_slip", "free_slip"), gravity=9.81,
                      fssa=fssa)
    model = Model(g, swarm, flow_materials([SAILOR_AIR.density, 3300.0, 3200.0], [SAILOR_AIR.viscosity, 1e21, 1e20]),
                  stokes=flow, courant=None, interfaces=[surface], population=None)
    vmax, topo, stopped = [], [], None
    dt = dt_yr * SECONDS_PER_YEAR
    while model.time < t_end_yr * SECONDS_PER_YEAR * (1 - 1e-9):
        try:
            model.step(dt)
        except ValueError as err:  # the marker Courant check refuses a runaway velocity
            stopped = str(err)
            break
        vx, vy = model.fields["vx"], model.fields["vy"]
        vmax.append(max(np.abs(vx).max(), np.abs(vy).max()) * SECONDS_PER_YEAR * 100)
        topo.append(float(np.ptp(surface.y)))
    stable = stopped is None and max(vmax) <= 2.0 * vmax[0]
    return g, dict(stable=bool(stable), dt_yr=dt_yr, steps=len(vmax), t_end_kyr=model.time / SECONDS_PER_YEAR / 1e3,
                   vmax_first_cm_yr=vmax[0], vmax_cm_yr=max(vmax), vmax_last_cm_yr=vmax[-1],
                   surface_relief_m=topo[-1] if topo else None, stopped=stopped,
                   criterion="completed and max|v| never above 2x its first value",
                   sticky_air_thickness_km=SAILOR_AIR.thickness / 1e3, sticky_air_viscosity=SAILOR_AIR.viscosity,
                   fssa_theta=fssa)


def drunken_sailor(quick: bool) -> list[Record]:
    """Kaus et al. (2010): 10 kyr steps unstable without FSSA, stable with it; 2.5 kyr stable without."""
    n = 50
    t_end = 100e3 if quick else 500e3
    records = []
    for dt_yr, fssa in ((10e3, None), (10e3, 0.5), (2.5e3, None)):
        (g, info), wall = timed(_drunken_sailor_run, n, dt_yr, fssa, t_end)
        method = "none" if fssa is None else "fssa"
        records.append(_record("drunken_sailor", method, (g.nx, g.ny), "stable", float(info["stable"]), None, None,
                               wall, **info))
    return records


CASES = {
    "solcx": solcx,
    "solkz": solkz,
    "sinking_block": sinking_block,
    "rayleigh_taylor": rayleigh_taylor,
    "rayleigh_taylor_evolution": rayleigh_taylor_evolution,
    "topography_relaxation": topography_relaxation,
    "drunken_sailor": drunken_sailor,
    "stiffness_sweep": stiffness_sweep,
}
