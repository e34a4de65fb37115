"""Verification of the open base conditions of the 2D section (group ``section``).

* ``airy_block``: a stiff crustal block of thickness ``H`` and density
  ``rho_c`` in a mantle of ``rho_m`` over an open base (lithostatic traction,
  open top): its top rises from 0 to the Airy elevation ``H (1 - rho_c /
  rho_m)`` above the reference column's surface (metric ``elevation_m``, the
  relative error and the approach over time in ``extra``). The same with a
  Winkler base: a crust-only box on a foundation of stiffness ``(rho_m -
  rho_c) g`` carries a plateau 200 km wide (25 km ramps); the foundation is
  local, so the plateau's centre floats at the Airy elevation of its crust,
  ``h = H (1 - rho_c / rho_m)`` with ``H = h + w`` its height above the
  reference base (surface ``h`` plus the root, the base's deflection
  ``w``). The plateau spreads meanwhile (a crust of 1e21 Pa s), so ``H`` is
  the current one: the record is the compensation, not a fixed height. A
  rigid block with vertical sides on the same base rocks from step to step
  (a rigid body in weak air and crust, its cliffs sampled by the surface
  chain as one column): the case avoids both.
* ``flexural_base``: the plateau of ``airy_block`` over a Winkler base
  that carries an elastic plate (``T_e`` 15 km, ``D = 2.1e22`` N m): the
  base's deflection against Landlab's ``Flexure1D`` (the analytic
  infinite-plate solution summed over point loads) under the current
  surface's load ``rho_c g h`` with the foundation's ``(rho_m - rho_c) g``,
  the loads mirrored about the box's sides as the plate's ends are (metric
  the largest difference over the largest deflection). The crust spreads,
  so the load is the current one; the record is the plate's response.
* ``open_base_mass``: the box's volume budget with inflow through the sides
  and an open base (the net flux through all sides per step against the
  total, round-off of the linear solve), and a block model under a closed
  top over an open base, whose mean surface elevation cannot change (the
  air's volume is fixed): its drift against the block's rise.

The sections are built with :func:`litholab.model.section.build_section`
(no Landlab: the base condition alone is tested), markers seeded, the
direct solver: the numbers repeat from run to run.
"""

from __future__ import annotations

from functools import partial

import numpy as np

from litholab import SECONDS_PER_YEAR

from .report import Record, timed

GROUP = "section"
_record = partial(Record.of, GROUP)

#: The block models (SI). ``block_viscosity`` keeps the block rigid against the medium, so that it
#: floats rather than spreads; the step is a few percent of the relaxation time of the box.
AIRY = dict(width=400e3, depth=150e3, air=30e3, block_width=200e3, thickness=30e3, rho_c=2800.0, rho_m=3300.0,
            medium_viscosity=1e20, block_viscosity=1e24, air_viscosity=1e18, gravity=9.81, dt_yr=10e3,
            duration_yr=1.0e6, winkler_duration_yr=1.0e6, winkler_medium_viscosity=1e21, winkler_depth=30e3,
            winkler_air=20e3, plateau=10e3, plateau_ramp=25e3)


def _materials(p, medium: str):
    """The medium (mantle, or crust for the Winkler box), the rigid block (``"basement"``), air, sediment."""
    from litholab.materials import load_materials

    rho_medium = p["rho_c"] if medium == "lower_crust" else p["rho_m"]
    names = ["mantle", "lower_crust", "basement", "sticky_air", "sediment"]
    return load_materials(names, {
        "mantle": {"density": p["rho_m"], "viscosity": p["medium_viscosity"]},
        "lower_crust": {"density": rho_medium, "viscosity": p["winkler_medium_viscosity"]},
        "basement": {"density": p["rho_c"], "viscosity": p["block_viscosity"]},
        "sticky_air": {"density": 1.0, "viscosity": p["air_viscosity"]},
        "sediment": {"density": p["rho_c"]}})


def _block_section(base: str, nx: int, ny: int, top: str = "open", rigidity: float | None = None):
    """The block model on ``base`` (``"traction"`` or ``"winkler"``) under an ``"open"`` or ``"closed"`` top.

    Traction: a rigid block ``thickness`` thick with its top at 0 in a mantle box.
    Winkler: a crust-only box (the crust ``winkler_depth`` thick, its base
    on the foundation) with a plateau ``plateau`` high over ``block_width``,
    its sides ramps ``plateau_ramp`` wide: it sinks by ``rho_c plateau / rho_m``;
    ``rigidity`` (N m) puts an elastic plate on the foundation.
    """
    from litholab.model.section import build_section
    from litholab.stokes import BoundaryConditions, Side

    p = AIRY
    x = np.linspace(0.0, p["width"], nx + 1)
    if base == "winkler":
        medium, depth, air = "lower_crust", p["winkler_depth"], p["winkler_air"]
        ramp = np.clip((0.5 * p["block_width"] - np.abs(x - 0.5 * p["width"])) / p["plateau_ramp"], 0.0, 1.0)
        surface, bottom_of_block = p["plateau"] * ramp, None
        bottom = Side(normal="winkler", normal_traction="lithostatic",
                      winkler_stiffness=(p["rho_m"] - p["rho_c"]) * p["gravity"], flexural_rigidity=rigidity)
    else:
        medium, depth, air = "mantle", p["depth"], p["air"]
        surface, bottom_of_block = np.zeros_like(x), -p["thickness"]
        bottom = Side(normal="traction", normal_traction="lithostatic")
    table = _materials(p, medium)
    bc = BoundaryConditions(bottom=bottom, top=Side(normal="traction") if top == "open" else "free_slip")
    inflow = [("bottom", medium)] + ([("top", "sticky_air")] if top == "open" else [])
    # theta = 1: with an open top and base only the stabilisation fixes the box's vertical position, and
    # the implicit surface load (Kaus et al. 2010 with theta = 1) does so without the theta = 0.5 sloshing
    sec = build_section(x, surface, depth=depth, air_thickness=air, number_of_columns=nx, number_of_rows=ny,
                        layers=((medium, None),), materials=table, thermal=False, inflow=inflow,
                        stokes={"gravity": p["gravity"], "fssa": 1.0, "solver": "superlu"}, boundary_conditions=bc)
    if bottom_of_block is not None:
        sw = sec.model.markers
        block = (np.abs(sw.x - 0.5 * p["width"]) < 0.5 * p["block_width"]) & (sw.y < np.interp(sw.x, x, surface)) \
            & (sw.y > bottom_of_block)
        sw.material[block] = table.id("basement")
    return sec


def _elevations(sec) -> tuple[float, float]:
    """Mean surface height over the block and far from it (m)."""
    p = AIRY
    xs, hs = sec.surface.x, sec.surface.height
    block = np.abs(xs - 0.5 * p["width"]) < 0.5 * p["block_width"]
    far = np.abs(xs - 0.5 * p["width"]) > 0.5 * p["block_width"] + 0.25 * (p["width"] - p["block_width"])
    return float(hs[block].mean()), float(hs[far].mean())


def _airy_run(nx: int, ny: int) -> dict:
    """The rigid block over the traction base: its rise relative to the far field against the Airy elevation."""
    p = AIRY
    sec = _block_section("traction", nx, ny)
    expected = p["thickness"] * (1.0 - p["rho_c"] / p["rho_m"])
    times, heights = [0.0], [_elevations(sec)]
    steps = int(round(p["duration_yr"] / p["dt_yr"]))
    for _ in range(steps):
        sec.model.run(p["dt_yr"] * SECONDS_PER_YEAR)
        times.append(sec.model.time / SECONDS_PER_YEAR)
        heights.append(_elevations(sec))
    relative = np.array([c - f for c, f in heights])
    every = max(1, steps // 10)
    approach = {f"{t / 1e3:g}kyr": round(float(r), 1) for t, r in zip(times[::every], relative[::every])}
    return dict(elevation=float(relative[-1]), expected=expected, far_field_m=heights[-1][1],
                relative_error=abs(relative[-1] - expected) / expected, approach_m=approach,
                steps=steps, dt_yr=p["dt_yr"], markers=len(sec.model.markers))


def _plateau_centre(sec) -> tuple[float, float]:
    """Surface height ``h`` and Winkler deflection ``w`` (m) at the plateau's centre (means over 50 km)."""
    p = AIRY
    centre = 0.5 * p["width"]
    h = sec.surface.height[np.abs(sec.surface.x - centre) < 25e3].mean()
    w = sec.model.fields.get("winkler_deflection_bottom", np.zeros(sec.grid.nx))
    return float(h), float(np.broadcast_to(w, (sec.grid.nx,))[np.abs(sec.grid.x_centres - centre) < 25e3].mean())


def _winkler_run(nx: int, ny: int) -> dict:
    """The plateau over the Winkler base: its centre's elevation against the Airy one of its crust ``h + w``."""
    p = AIRY
    sec = _block_section("winkler", nx, ny)
    ratio = 1.0 - p["rho_c"] / p["rho_m"]
    steps = int(round(p["winkler_duration_yr"] / p["dt_yr"]))
    every = max(1, steps // 10)
    approach = {}
    for k in range(1, steps + 1):
        sec.model.run(p["dt_yr"] * SECONDS_PER_YEAR)
        h, w = _plateau_centre(sec)
        if k % every == 0:
            approach[f"{sec.model.time / SECONDS_PER_YEAR / 1e3:g}kyr"] = round(100 * (h / ((h + w) * ratio) - 1), 2)
    far = np.abs(sec.surface.x - 0.5 * p["width"]) > 0.5 * p["block_width"] + 0.25 * (p["width"] - p["block_width"])
    expected = (h + w) * ratio
    return dict(elevation=h, expected=expected, relative_error=abs(h - expected) / expected, base_deflection_m=w,
                crust_above_base_m=h + w, initial_crust_above_base_m=p["plateau"],
                far_field_m=float(sec.surface.height[far].mean()), approach_error_percent=approach, steps=steps,
                dt_yr=p["dt_yr"], markers=len(sec.model.markers))


def airy_block(quick: bool) -> list[Record]:
    """A floating block reaches its Airy elevation over an open (traction) base; a plateau over a Winkler base."""
    records = []
    for base in ("traction", "winkler"):
        for nx, ny in ((80, 36),) if quick else ((80, 36), (160, 72)):
            if base == "winkler":
                ny = ny * 2 // 3
            info, wall = timed(_winkler_run if base == "winkler" else _airy_run, nx, ny)
            records.append(_record("airy_block", f"open_base/{base}", (nx, ny), "elevation_m", info["elevation"],
                                   info["expected"], abs(info["elevation"] - info["expected"]), wall,
                                   **{k: v for k, v in info.items() if k not in ("elevation", "expected")}))
    return records


# --- flexural base ---------------------------------------------------------------------------------

#: The plate of the flexural case: T_e 15 km with Landlab's E = 7e10 Pa and nu = 0.25.
FLEXURE = dict(elastic_thickness=15e3, duration_yr=1.0e6)


def flexure_reference(x: np.ndarray, surface: np.ndarray, density: float, stiffness: float, rigidity: float,
                      gravity: float, width: float) -> np.ndarray:
    """Landlab ``Flexure1D``'s deflection (m) at ``x`` under the load ``density g surface`` (Pa).

    The loads of the cells ``x`` (their spacing ``dx``, line loads ``q dx``)
    and their images mirrored about ``x = 0`` and ``x = width`` (twice on
    each side) load an infinite plate of ``rigidity`` (N m) on a foundation
    of ``stiffness`` (Pa/m): the mirrored plate of a box's base.
    """
    from landlab.components.flexure.flexure_1d import Flexure1D

    dx = float(x[1] - x[0])
    q = density * gravity * np.asarray(surface, dtype=float) * dx
    xs = np.concatenate([x, -x[::-1], 2 * width - x[::-1], x - 2 * width, x + 2 * width])
    qs = np.concatenate([q, q[::-1], q[::-1], q, q])
    out = np.zeros((1, xs.size))
    Flexure1D.calc_flexure(xs, qs[None, :].copy(), (4.0 * rigidity / stiffness) ** 0.25, rigidity, out=out)
    return out[0, :x.size]


def _flexure_run(nx: int, ny: int) -> dict:
    """The plateau over the plate on its foundation: the base's deflection against ``Flexure1D``."""
    from litholab.stokes.boundary import flexural_rigidity

    p = AIRY
    rigidity = flexural_rigidity(FLEXURE["elastic_thickness"])
    sec = _block_section("winkler", nx, ny, rigidity=rigidity)
    stiffness = (p["rho_m"] - p["rho_c"]) * p["gravity"]
    steps = int(round(FLEXURE["duration_yr"] / p["dt_yr"]))
    every = max(1, steps // 5)
    xc = sec.grid.x_centres
    approach = {}
    for k in range(1, steps + 1):
        sec.model.run(p["dt_yr"] * SECONDS_PER_YEAR)
        if k % every and k != steps:
            continue
        h = np.interp(xc, sec.surface.x, sec.surface.height)
        ref = flexure_reference(xc - sec.grid.x0, h, p["rho_c"], stiffness, rigidity, p["gravity"], p["width"])
        w = np.broadcast_to(sec.model.fields["winkler_deflection_bottom"], (sec.grid.nx,))
        error = float(np.abs(w - ref).max() / np.abs(ref).max())
        approach[f"{sec.model.time / SECONDS_PER_YEAR / 1e3:g}kyr"] = round(100 * error, 3)
    local = p["rho_c"] * h / (p["rho_m"] - p["rho_c"])
    centre = np.abs(xc - 0.5 * p["width"]) < 25e3
    return dict(error=error, deflection_max_m=float(w.max()), reference_max_m=float(ref.max()),
                rms_over_max=float(np.sqrt(np.mean((w - ref) ** 2)) / ref.max()),
                centre_deflection_m=float(w[centre].mean()), centre_local_airy_m=float(local[centre].mean()),
                flexural_parameter_km=(4.0 * rigidity / stiffness) ** 0.25 / 1e3, rigidity_N_m=rigidity,
                approach_error_percent=approach, steps=steps, dt_yr=p["dt_yr"], markers=len(sec.model.markers))


def flexural_base(quick: bool) -> list[Record]:
    """A plateau over an elastic plate on a Winkler base: the base's deflection against Landlab's Flexure1D."""
    records = []
    for nx, ny in ((80, 24),) if quick else ((80, 24), (160, 48)):
        info, wall = timed(_flexure_run, nx, ny)
        records.append(_record("flexural_base", f"plateau/Te={FLEXURE['elastic_thickness'] / 1e3:g}km", (nx, ny),
                               "max_deflection_error_over_max", info["error"], 0.0, info["error"], wall,
                               **{k: v for k, v in info.items() if k != "error"}))
    return records


# --- volume budget -------------------------------------------------------------------------------------

MASS = dict(width=200e3, depth=60e3, air=20e3, rate_m_yr=0.02, crust=30e3, dt_yr=20e3, steps=20)


def _side_inflow_run(nx: int, ny: int) -> dict:
    """Crust enters through both sides at ``rate / 2``, the open base lets the volume out, the top is open."""
    from litholab.materials import load_materials
    from litholab.model.section import build_section, section_grid
    from litholab.stokes import BoundaryConditions, Side

    p = MASS
    x = np.linspace(0.0, p["width"], nx + 1)
    table = load_materials(["basement", "mantle", "sticky_air", "sediment"],
                           {"sticky_air": {"density": 1.0, "viscosity": 1e18}})
    g = section_grid(x, np.zeros_like(x), depth=p["depth"], air_thickness=p["air"], number_of_columns=nx,
                     number_of_rows=ny)
    v = 0.5 * p["rate_m_yr"] / SECONDS_PER_YEAR
    rock = g.y_centres < 0.0
    bc = BoundaryConditions(left=Side(normal_velocity=np.where(rock, v, 0.0)),
                            right=Side(normal_velocity=np.where(rock, -v, 0.0)),
                            bottom=Side(normal="traction", normal_traction="lithostatic"), top=Side(normal="traction"))
    sec = build_section(x, np.zeros_like(x), depth=p["depth"], air_thickness=p["air"], number_of_columns=nx,
                        number_of_rows=ny, layers=(("basement", p["crust"]), ("mantle", None)), materials=table,
                        thermal=False, stokes={"fssa": 0.5, "solver": "superlu"}, boundary_conditions=bc,
                        inflow=[("left", "basement"), ("right", "basement"), ("bottom", "mantle"),
                                ("top", "sticky_air")])
    worst, inflow = 0.0, []
    for _ in range(p["steps"]):
        sec.model.run(p["dt_yr"] * SECONDS_PER_YEAR)
        vx, vy = sec.model.fields["vx"], sec.model.fields["vy"]
        fluxes = np.array([vx[:, 0].sum() * g.dy, -vx[:, -1].sum() * g.dy, vy[0].sum() * g.dx, -vy[-1].sum() * g.dx])
        worst = max(worst, abs(fluxes.sum()) / np.abs(fluxes).sum())
        inflow.append(fluxes)
    mean = np.mean(inflow, axis=0) * SECONDS_PER_YEAR
    return dict(net_over_total=worst, inflow_m2_yr=dict(zip(("left", "right", "bottom", "top"),
                                                            [round(float(f), 3) for f in mean])))


def _closed_top_run(nx: int, ny: int) -> dict:
    p = AIRY
    sec = _block_section("traction", nx, ny, top="closed")
    xs = sec.surface.x

    def mean_height():
        return float(np.trapezoid(sec.surface.height, xs) / (xs[-1] - xs[0]))

    start, rise0 = mean_height(), _elevations(sec)
    steps = int(round(0.5 * p["duration_yr"] / p["dt_yr"]))
    for _ in range(steps):
        sec.model.run(p["dt_yr"] * SECONDS_PER_YEAR)
    block, far = _elevations(sec)
    rise = (block - far) - (rise0[0] - rise0[1])
    drift = mean_height() - start
    return dict(mean_elevation_drift_m=drift, block_rise_m=rise, relative_drift=abs(drift) / abs(rise), steps=steps)


def open_base_mass(quick: bool) -> list[Record]:
    """The volume budget of an open base: net boundary flux per step, and the mean elevation under a closed top."""
    info, wall = timed(_side_inflow_run, 40, 16)
    records = [_record("open_base_mass", "side_inflow/open_base+open_top", (40, 16), "net_flux_over_total",
                       info["net_over_total"], 0.0, info["net_over_total"], wall, **info)]
    for nx, ny in ((80, 36),) if quick else ((80, 36), (160, 72)):
        info, wall = timed(_closed_top_run, nx, ny)
        records.append(_record("open_base_mass", "block/open_base+closed_top", (nx, ny), "relative_drift",
                               info["relative_drift"], 0.0, info["relative_drift"], wall, **info))
    return records


CASES = {"airy_block": airy_block, "flexural_base": flexural_base, "open_base_mass": open_base_mass}
