"""Verification cases of the ``thermal`` group (2D heat, markers and convection).

* ``gaussian_diffusion``: a Gaussian anomaly diffusing in 2D (analytic),
  order 2 in space; the time error of each scheme against the exact time
  integration of the same spatial discretisation (order 1 implicit, 2 CN).
* ``halfspace_cooling``: the erf profile of a cooling half-space.
* ``marker_advection_diffusion``: a Gaussian carried by markers through a
  rigid rotation while diffusing, with and without sub-grid diffusion.
* ``blankenbach_1a`` / ``blankenbach_2a``: steady convection, Nu and vrms.
"""

from __future__ import annotations

from contextlib import contextmanager

import numpy as np
import scipy.sparse.linalg as spla
from scipy.special import erf

from litholab.grid import StaggeredGrid
from litholab.thermal.boundary import ThermalBC
from litholab.thermal.conduction import conduction_operator, solve_heat

from .report import Record, fill_orders, timed

GROUP = "thermal"


# --------------------------------------------------------------------------- gaussian
def gaussian_anomaly(x, y, t, *, amplitude=1.0, sigma=0.08, kappa=1.0, x0=0.0, y0=0.0):
    """Analytic 2D Gaussian anomaly diffusing in an infinite medium.

    ``T = A s^2 / (s^2 + 4 kappa t) exp(-r^2 / (s^2 + 4 kappa t))`` with
    ``r`` the distance to ``(x0, y0)`` (units of the inputs; K for ``A``).

    Examples
    --------
    >>> float(gaussian_anomaly(0.0, 0.0, 0.0))
    1.0
    >>> round(float(gaussian_anomaly(0.0, 0.0, 0.0016)), 12)  # s^2 + 4 kappa t = 2 s^2
    0.5
    """
    s2 = sigma**2 + 4.0 * kappa * t
    r2 = (np.asarray(x) - x0) ** 2 + (np.asarray(y) - y0) ** 2
    return amplitude * sigma**2 / s2 * np.exp(-r2 / s2)


_GAUSS = dict(sigma=0.08, kappa=1.0, t_end=0.08**2 / 4.0)  # the peak halves by t_end


def _gauss_run(n: int, steps: int, scheme: str):
    g = StaggeredGrid(n, n, 1.0, 1.0, x0=-0.5, y0=-0.5)
    X, Y = g.family("basic").meshgrid()
    T = gaussian_anomaly(X, Y, 0.0, sigma=_GAUSS["sigma"])
    bc = ThermalBC(*(("temperature", 0.0),) * 4)
    dt = _GAUSS["t_end"] / steps
    for _ in range(steps):
        T = solve_heat(g, T, dt, conductivity=_GAUSS["kappa"], rho_c=1.0, bc=bc, scheme=scheme).temperature
    return g, X, Y, T


def _semi_discrete_exact(g: StaggeredGrid, T0: np.ndarray, t: float) -> np.ndarray:
    """Exact time integration ``exp(t L) T0`` of the spatial discretisation (zero Dirichlet sides)."""
    bc = ThermalBC(*(("temperature", 0.0),) * 4)
    L, _ = conduction_operator(g, np.full(T0.shape, _GAUSS["kappa"]), bc)
    fixed, _ = bc.fixed_nodes(g)
    free = ~fixed.ravel()
    out = np.zeros(T0.size)
    out[free] = spla.expm_multiply(t * L[free][:, free], T0.ravel()[free])
    return out.reshape(T0.shape)


def gaussian_diffusion(quick: bool) -> list[Record]:
    """Gaussian diffusion: space order (CN, dt ~ h; implicit, dt ~ h^2) and time order."""
    records = []
    sizes = (16, 32, 64) if quick else (16, 32, 64, 128)
    for scheme, steps_of in (("crank-nicolson", lambda n: n // 4), ("implicit", lambda n: n * n // 64)):
        for n in sizes:
            (g, X, Y, T), wall = timed(_gauss_run, n, steps_of(n), scheme)
            ref = gaussian_anomaly(X, Y, _GAUSS["t_end"], sigma=_GAUSS["sigma"])
            records.append(Record(
                "gaussian_diffusion", GROUP, f"{scheme}/space", [n, n], "max_abs_T", float(T.max()),
                float(ref.max()), float(np.abs(T - ref).max()), wall,
                extra={"steps": steps_of(n), "dt": _GAUSS["t_end"] / steps_of(n), "h": g.dx,
                       "reference_kind": "analytic"},
            ))
    n = 48 if quick else 96
    g = StaggeredGrid(n, n, 1.0, 1.0, x0=-0.5, y0=-0.5)
    X, Y = g.family("basic").meshgrid()
    exact = _semi_discrete_exact(g, gaussian_anomaly(X, Y, 0.0, sigma=_GAUSS["sigma"]), _GAUSS["t_end"])
    for scheme in ("crank-nicolson", "implicit"):
        for steps in (4, 8, 16, 32):
            (_, _, _, T), wall = timed(_gauss_run, n, steps, scheme)
            dt = _GAUSS["t_end"] / steps
            records.append(Record(
                "gaussian_diffusion", GROUP, f"{scheme}/time", [n, n], "max_abs_T", float(T.max()),
                float(exact.max()), float(np.abs(T - exact).max()), wall,
                extra={"steps": steps, "dt": dt, "h": dt, "reference_kind": "exact time integration (expm)"},
            ))
    return fill_orders(records)


# --------------------------------------------------------------------------- half-space
#: Half-space cooling set-up: SI units (K, m, s).
HALFSPACE = dict(T_surface=273.0, T_mantle=1623.0, kappa=1.0e-6, k=3.0, domain_depth=300.0e3,
                 t_start=1.0e6 * 3.15576e7, t_end=30.0e6 * 3.15576e7)


def halfspace_temperature(depth, t, *, T_surface, T_mantle, kappa, **_) -> np.ndarray:
    """Cooling half-space: ``T = Ts + (Tm - Ts) erf(depth / (2 sqrt(kappa t)))`` (K).

    Examples
    --------
    >>> float(halfspace_temperature(0.0, 1.0, T_surface=0.0, T_mantle=1.0, kappa=1.0))
    0.0
    """
    return T_surface + (T_mantle - T_surface) * erf(np.asarray(depth) / (2.0 * np.sqrt(kappa * t)))


def _halfspace_run(ny: int, steps: int, scheme: str):
    p = HALFSPACE
    g = StaggeredGrid(4, ny, width=4 * p["domain_depth"] / ny, height=p["domain_depth"], y0=-p["domain_depth"])
    _, Y = g.family("basic").meshgrid()
    T = halfspace_temperature(-Y, p["t_start"], **p)
    rho_c = p["k"] / p["kappa"]
    bc = ThermalBC(top=("temperature", p["T_surface"]),
                   bottom=("temperature", float(halfspace_temperature(p["domain_depth"], p["t_end"], **p))))
    dt = (p["t_end"] - p["t_start"]) / steps
    for _ in range(steps):
        T = solve_heat(g, T, dt, conductivity=p["k"], rho_c=rho_c, bc=bc, scheme=scheme).temperature
    return g, -Y, T


def halfspace_cooling(quick: bool) -> list[Record]:
    """Half-space cooling from 1 to 30 Myr against the erf profile (``max |T error|``, K)."""
    records = []
    sizes = (30, 60, 120) if quick else (30, 60, 120, 240)
    for scheme, steps_of in (("crank-nicolson", lambda n: n), ("implicit", lambda n: n * n // 30)):
        for ny in sizes:
            (g, depth, T), wall = timed(_halfspace_run, ny, steps_of(ny), scheme)
            ref = halfspace_temperature(depth, HALFSPACE["t_end"], **HALFSPACE)
            records.append(Record(
                "halfspace_cooling", GROUP, scheme, [4, ny], "max_abs_T_K", None, None,
                float(np.abs(T - ref).max()), wall, extra={"steps": steps_of(ny), "h": g.dy},
            ))
    return fill_orders(records)


# --------------------------------------------------------------------------- markers
@contextmanager
def serial_numba():
    """Run numba kernels on one thread inside the block (restored after).

    The marker counts of these cases (< 1e5) gain nothing from threads, and a
    parallel region can stall for milliseconds when the cores are shared.
    """
    import numba

    before = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        yield
    finally:
        numba.set_num_threads(before)


#: Rotating Gaussian: angular velocity (rad per time unit), radius of its path, width; kappa halves the peak in t = 1.
ROTATION = dict(omega=2.0 * np.pi, radius=0.25, sigma=0.07, duration=1.0)


def _rotation_run(n: int, subgrid: float):
    from litholab.markers import MarkerSwarm, PopulationControl
    from litholab.materials import load_materials
    from litholab.model import Model, PrescribedFlow, Thermal

    p = ROTATION
    kappa = p["sigma"] ** 2 / (4.0 * p["duration"])
    g = StaggeredGrid(n, n, 1.0, 1.0)
    Xx, Yx = g.family("vx").meshgrid()
    Xy, Yy = g.family("vy").meshgrid()
    flow = PrescribedFlow(-p["omega"] * (Yx - 0.5), p["omega"] * (Xy - 0.5))
    swarm = MarkerSwarm.regular(g, 36)
    swarm.add_property("temperature", gaussian_anomaly(swarm.x, swarm.y, 0.0, sigma=p["sigma"], x0=0.5 + p["radius"],
                                                       y0=0.5), units="K", long_name="temperature", new_value="grid")
    mats = load_materials(["medium"], {"medium": dict(density=1.0, thermal_conductivity=kappa, heat_capacity=1.0)})
    model = Model(g, swarm, mats, stokes=flow, population=PopulationControl(per_cell=36),
                  thermal=Thermal(bc=ThermalBC(*(("temperature", 0.0),) * 4), subgrid=subgrid))
    reports = model.run(p["duration"])
    steps = len(reports)

    def centre(t):
        return dict(x0=0.5 + p["radius"] * np.cos(p["omega"] * t), y0=0.5 + p["radius"] * np.sin(p["omega"] * t))

    X, Y = g.family("basic").meshgrid()
    # the grid field comes from the last heat solve, before the last advection: it has diffused to
    # t = duration on the marker positions of t = duration - dt_last
    ref_grid = gaussian_anomaly(X, Y, p["duration"], sigma=p["sigma"], kappa=kappa,
                                **centre(p["duration"] - reports[-1].dt))
    ref_markers = gaussian_anomaly(swarm.x, swarm.y, p["duration"], sigma=p["sigma"], kappa=kappa,
                                   **centre(p["duration"]))
    return (float(np.abs(model.fields["temperature"] - ref_grid).max()),
            float(np.abs(swarm["temperature"] - ref_markers).max()), steps, len(swarm))


def marker_advection_diffusion(quick: bool) -> list[Record]:
    """A Gaussian carried by markers through one rigid rotation while it diffuses (peak halves)."""
    records = []
    sizes = (24, 32) if quick else (24, 32, 48, 64)
    with serial_numba():
        for subgrid, method in ((1.0, "markers/subgrid-d1"), (0.0, "markers/no-subgrid")):
            for n in sizes:
                (err_grid, err_markers, steps, count), wall = timed(_rotation_run, n, subgrid)
                extra = {"steps": steps, "markers": count, "courant": 0.5, "subgrid": subgrid, "numba_threads": 1}
                records.append(Record("marker_advection_diffusion", GROUP, method, [n, n], "max_abs_T_markers",
                                      None, None, err_markers, wall, extra=dict(extra)))
                records.append(Record("marker_advection_diffusion", GROUP, method, [n, n], "max_abs_T_grid",
                                      None, None, err_grid, wall, extra=dict(extra)))
    return fill_orders(records)


# --------------------------------------------------------------------------- Blankenbach
#: Blankenbach et al. (1989) steady-state references: (Ra, gamma of eta = exp(-gamma T), Nu, vrms).
BLANKENBACH = {
    "blankenbach_1a": dict(rayleigh=1e4, gamma=0.0, nusselt=4.884409, vrms=42.864947),
    "blankenbach_2a": dict(rayleigh=1e4, gamma=float(np.log(1000.0)), nusselt=10.066, vrms=480.4334),
}


def _blankenbach_records(case: str, method: str, n: int, nu: float, v: float, wall: float, extra: dict):
    ref = BLANKENBACH[case]
    out = []
    for metric, value, reference in (("Nu", nu, ref["nusselt"]), ("vrms", v, ref["vrms"])):
        out.append(Record(case, GROUP, method, [n, n], metric, float(value), reference,
                          float(abs(value - reference)), wall,
                          extra={"relative_error": float(abs(value - reference) / reference), **extra}))
    return out


def _blankenbach_grid(case: str, sizes, dt: float) -> list[Record]:
    from litholab.materials.rheology import FrankKamenetskii
    from litholab.verify.convection import steady_convection

    ref = BLANKENBACH[case]
    law = FrankKamenetskii(eta0=1.0, gamma=ref["gamma"], reference_temperature=0.0)
    records = []
    for n in sizes:
        state, wall = timed(steady_convection, StaggeredGrid(n, n, 1.0, 1.0), ref["rayleigh"], law, dt=dt)
        records += _blankenbach_records(case, "grid/implicit-centred", n, state.nusselt, state.vrms, wall,
                                        {"steps": state.steps, "pseudo_dt": dt, "steady_tol": 1e-5,
                                         "temperature": "eulerian"})
    return records


def _blankenbach_markers_run(case: str, n: int, duration: float, subgrid: float, start_cells: int = 16):
    from litholab.markers import MarkerSwarm, PopulationControl, grid_to_markers
    from litholab.materials import load_materials
    from litholab.materials.rheology import FrankKamenetskii
    from litholab.model import Model, StokesFlow, Thermal
    from litholab.stokes.diagnostics import vrms
    from litholab.thermal.diagnostics import nusselt
    from litholab.verify.convection import benchmark_bc, steady_convection

    ref = BLANKENBACH[case]
    law = FrankKamenetskii(eta0=1.0, gamma=ref["gamma"], reference_temperature=0.0)
    # a good initial condition: the Eulerian steady state of a start_cells x start_cells grid
    coarse = StaggeredGrid(start_cells, start_cells, 1.0, 1.0)
    start = steady_convection(coarse, ref["rayleigh"], law, tol=1e-4)
    g = StaggeredGrid(n, n, 1.0, 1.0)
    swarm = MarkerSwarm.regular(g, 36)
    swarm.add_property("temperature", grid_to_markers(coarse, "basic", start.temperature, swarm.x, swarm.y),
                       units="1", long_name="non-dimensional temperature", new_value="grid")
    fluid = load_materials(["fluid"], {"fluid": dict(density=1.0, thermal_conductivity=1.0, heat_capacity=1.0,
                                                     viscosity=1.0, rheology=law if ref["gamma"] else None)})
    model = Model(g, swarm, fluid, population=PopulationControl(per_cell=36),
                  stokes=StokesFlow(rayleigh=ref["rayleigh"], solver="superlu"),
                  thermal=Thermal(bc=benchmark_bc(), subgrid=subgrid))
    nu, nu_bottom, v = [], [], []
    while model.time < duration:
        model.step()
        # heat through the top: the grid's conduction plus the markers' exchange with the fixed top row
        exchange = model.fields["boundary_heat_flow"]
        nu.append(nusselt(g, model.fields["temperature"], boundary_heat_flow=exchange))
        nu_bottom.append(_bottom_heat_flow(g, model.fields["temperature"], exchange))
        v.append(vrms(g, model.fields["vx"], model.fields["vy"]))
    tail = slice(3 * len(nu) // 4, None)  # statistics over the last quarter of the run
    return (float(np.mean(nu[tail])), float(np.mean(v[tail])),
            {"steps": len(nu), "duration": duration, "markers": len(swarm), "subgrid": subgrid,
             "Nu_std_last_quarter": float(np.std(nu[tail])), "vrms_std_last_quarter": float(np.std(v[tail])),
             "Nu_bottom_last_quarter": float(np.mean(nu_bottom[tail])),
             "Nu_definition": "top: grid conduction + markers' exchange with the fixed top row",
             "initial_condition": f"Eulerian steady state on {start_cells}x{start_cells}", "temperature": "markers",
             "numba_threads": 1,
             "statistic": "mean over the last quarter of the steps"})


def _bottom_heat_flow(grid: StaggeredGrid, temperature, exchange) -> float:
    """Heat flow in through the bottom of the unit Blankenbach box (its Nusselt number there).

    The grid's conduction out of the fixed bottom row plus the markers'
    exchange with it (``exchange``: heat flow into the markers per basic node).
    """
    from litholab.thermal.conduction import control_volumes

    wx, _ = control_volumes(grid)
    return float(np.sum(wx * (temperature[0] - temperature[1]) / grid.dy) + np.sum(exchange[0]))


def _blankenbach_markers(case: str, sizes, duration: float, *, start_on_own_grid: bool = False) -> list[Record]:
    records = []
    with serial_numba():
        for n in sizes:
            (nu, v, extra), wall = timed(_blankenbach_markers_run, case, n, duration, 1.0,
                                         n if start_on_own_grid else 16)
            records += _blankenbach_records(case, "markers/subgrid-d1", n, nu, v, wall, extra)
    return records


def blankenbach_1a(quick: bool) -> list[Record]:
    """Blankenbach case 1a (Ra = 1e4, isoviscous): Nu and vrms at steady state.

    Two methods: Eulerian temperature on the grid (``grid/implicit-centred``,
    time-stepped to ``max|dT/dt| < 1e-5``) and the full marker-in-cell loop
    with temperature on markers (``markers/subgrid-d1``, run for a fixed time
    from a coarse steady state; Nu and vrms averaged over the last quarter).
    """
    records = _blankenbach_grid("blankenbach_1a", (32, 64) if quick else (32, 64, 128), 5e-3)
    records += _blankenbach_markers("blankenbach_1a", (24, 32) if quick else (32, 48, 64), 0.1)
    return fill_orders(records)


def blankenbach_2a(quick: bool) -> list[Record]:
    """Blankenbach case 2a (Ra = 1e4, eta = exp(-ln(1000) T)): Nu and vrms at steady state.

    Two methods, as in case 1a: the Eulerian grid method, and (full mode only)
    the marker-in-cell loop started from the Eulerian steady state of its own
    grid and run to t = 0.05. ``benchmarks/README.md`` keeps the measured
    errors of both and the history of the marker method's discrepancy.
    """
    records = _blankenbach_grid("blankenbach_2a", (32, 48) if quick else (32, 64, 128), 5e-3)
    if not quick:
        records += _blankenbach_markers("blankenbach_2a", (32, 48), 0.05, start_on_own_grid=True)
    return fill_orders(records)


CASES = {
    "gaussian_diffusion": gaussian_diffusion,
    "halfspace_cooling": halfspace_cooling,
    "marker_advection_diffusion": marker_advection_diffusion,
    "blankenbach_1a": blankenbach_1a,
    "blankenbach_2a": blankenbach_2a,
}
