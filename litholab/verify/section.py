"""Verification of the coupled 2D section :class:`~litholab.components.LithosphereSection` (group ``section``).

Cases (``CASES``), each driving the component under a Landlab raster as a
user would, and returning records in the shared format:

* ``kinematic_geotherm``: uniform rock uplift U with the surface held steady
  by erosion; the section's temperature in every column against the analytic
  steady geotherm (Pe = U L / kappa) at three resolutions (metric
  ``max_abs_T_K``, observed order), and the exhumed markers' start depth
  against U t (metric ``max_abs_depth_m``).
* ``relaxation_with_diffusion``: a cosine topography on a viscous half-space
  relaxes (Stokes, sticky air, FSSA) while Landlab's ``LinearDiffuser`` erodes
  the peaks and fills the troughs with sediment of the rock's density; the
  amplitude decays at ``rho g lambda / (4 pi eta) + D (2 pi / lambda)^2``
  (metric ``decay_rate`` in 1/yr, relative error in ``extra``).
* ``t_model``: eroders off, prescribed ``v_y = U x / L`` (ASPECT's Landlab
  cookbook check); Landlab's topography against the section's surface after
  10 steps (metric ``max_difference`` m), with the component and with the
  driver applying the uplift.
* ``mass_balance``: ``LinearDiffuser`` erodes and deposits on a static
  section; the volumes from Landlab's elevation change against the marker
  area converted (rock -> air, air -> sediment), per unit width, at several
  markers per cell (metric ``relative_error``).
* ``rock_type_switch``: uniform erosion E of a cover of thickness h on rock
  uplifted at E: the surface rock type switches at t = h / E (metric
  ``switch_error_steps``).

The cases of the other section modules join them: the base conditions
(:mod:`~litholab.verify.section_base`), loads (``section_load``), edges,
geotherm, flow laws, the orogen (``section_orogen``), ``deposition_age``
(:mod:`~litholab.verify.section_strata`) and ``submarine_diffusion``
(:mod:`~litholab.verify.section_marine`: Landlab's marine diffusion under a
section at rest, and the water load of an Airy basin) and ``coupled_budget``
(:mod:`~litholab.verify.section_budget`: erosion, cover and deposition of a
running orogen against the markers' conversions).
"""

from __future__ import annotations

from functools import partial

import numpy as np

from litholab import SECONDS_PER_YEAR
from litholab.column.analytic import steady_geotherm

from .report import Record, fill_orders, timed
from .section_setups import GEOTHERM, RELAX, _map, _section, _warm_up, relaxation_rates

GROUP = "section"
KELVIN = 273.15


_record = partial(Record.of, GROUP)


# --- kinematic steady geotherm ---------------------------------------------------------------------

def _geotherm_run(n: int) -> tuple[dict, object]:
    p = GEOTHERM
    dy = p["depth"] / n
    nx = max(2, n // 2)
    grid = _map(nx + 1, p["width"] / nx)
    rock = {"density": p["density"], "thermal_conductivity": p["conductivity"], "heat_capacity": p["heat_capacity"],
            "heat_production": 0.0}
    sec = _section(grid, flow="kinematic", rock_uplift_rate=p["rate_m_yr"], depth=p["depth"], air_thickness=2 * dy,
                   number_of_columns=nx, number_of_rows=n + 2, layers=(("basement", None),),
                   material_overrides={"basement": rock, "sediment": rock,
                                       "sticky_air": {"thermal_conductivity": p["air_conductivity"],
                                                      "heat_capacity": p["air_heat_capacity"]}},
                   surface_temperature=p["top_degC"], basal_temperature=p["base_degC"])
    sw = sec.markers
    sw.add_property("start_y", sw.y.copy(), units="m", long_name="marker y at t = 0", new_value=1e30)
    z = grid.at_node["topographic__elevation"]
    dt = 0.25 * dy / p["rate_m_yr"]
    steps = int(round(p["duration_yr"] / dt))
    track = None
    for _ in range(steps):
        z[:] = 0.0                     # erosion holds the surface at 0, the driver the base-level nodes
        sec.run_one_step(dt)
        if track is None and sec.time >= p["track_time_yr"] * (1 - 1e-9):
            track = _exhumed_depths(sec, p["rate_m_yr"] * sec.time)
    kappa = p["conductivity"] / (p["density"] * p["heat_capacity"])
    g = sec.section_grid
    T = sec.section_fields()["temperature"][0] - KELVIN
    rows = g.y_nodes <= 1e-9 * g.dy
    exact = steady_geotherm(-g.y_nodes[rows], p["depth"], kappa, p["rate_m_yr"] / SECONDS_PER_YEAR, p["top_degC"],
                            p["base_degC"])
    err = float(np.max(np.abs(T[rows] - exact[:, None])))
    pe = p["rate_m_yr"] / SECONDS_PER_YEAR * p["depth"] / kappa
    return dict(error=err, h=dy, dt_yr=dt, steps=steps, peclet=pe, markers=len(sec.markers), **track), sec


def _exhumed_depths(sec, uplift: float) -> dict:
    """Start depth of the topmost rock marker near every surface sample against the uplift U t (m)."""
    sw, proc = sec.markers, sec.surface_process
    tracked = sw["start_y"] < 1e29
    moved = float(np.max(np.abs((sw.y[tracked] - sw["start_y"][tracked]) - uplift)))
    h = np.interp(sw.x, proc.x, proc.height)
    depth = h - sw.y
    rock = (sw.material != sec.surface_process.air) & (depth >= 0) & tracked
    mid = 0.5 * (proc.x[1:] + proc.x[:-1])
    bins = np.searchsorted(mid, sw.x[rock])
    idx = np.flatnonzero(rock)
    order = np.lexsort((depth[rock], bins))
    first = np.flatnonzero(np.r_[True, bins[order][1:] != bins[order][:-1]])
    top = idx[order[first]]
    start_depth = -sw["start_y"][top]               # below the initial surface at 0
    return dict(track_time_yr=sec.time, uplift_m=uplift, exhumed_start_depth_m=float(np.mean(start_depth)),
                exhumed_depth_error_m=float(np.max(np.abs(start_depth - uplift))),
                exhumed_depth_bound_m=float(np.max(depth[top]) + np.max(h[top])),
                marker_displacement_error_m=moved)


def kinematic_geotherm(quick: bool) -> list[Record]:
    """Uniform uplift, steady surface: temperature against the analytic steady geotherm, markers against U t."""
    _warm_up()
    records = []
    for n in (10, 20, 40) if quick else (10, 20, 40, 80):
        (info, sec), wall = timed(_geotherm_run, n)
        g = sec.section_grid
        records.append(_record("kinematic_geotherm", "kinematic/markers", (g.nx, g.ny), "max_abs_T_K", None, None,
                               info["error"], wall, **{k: v for k, v in info.items() if k != "error"}))
    records = fill_orders(records)
    last = records[-1].extra
    records.append(_record("kinematic_geotherm", "exhumed_markers", records[-1].resolution, "max_abs_depth_m",
                           last["exhumed_start_depth_m"], last["uplift_m"], last["exhumed_depth_error_m"],
                           records[-1].wall_s, marker_displacement_error_m=last["marker_displacement_error_m"],
                           track_time_yr=last["track_time_yr"], bound_m=last["exhumed_depth_bound_m"],
                           note="start depth of the topmost rock marker per surface sample vs U t; bound: the "
                                "largest depth of those markers below the surface plus the surface height (the "
                                "step's uplift not yet eroded)"))
    return records


# --- relaxation with diffusion ---------------------------------------------------------------------

def _relaxation_run(nx: int, ny: int, per_cell: int) -> dict:
    from landlab.components import LinearDiffuser

    from litholab.stokes import BoundaryConditions

    p = RELAX
    lam = p["wavelength"]
    r_relax, r_diff = relaxation_rates()
    k = 2 * np.pi / lam
    D = r_diff / k**2
    dx = lam / nx
    grid = _map(nx + 2, dx, x0=-0.5 * dx, closed=True, z=lambda x: p["amplitude"] * np.cos(k * x))
    rock = {"density": p["density"], "viscosity": p["viscosity"]}
    sec = _section(grid, x_extent=(0.0, lam), depth=lam, air_thickness=p["air"], number_of_columns=nx,
                   number_of_rows=ny, layers=(("mantle", None),), thermal=False,
                   stokes={"gravity": p["gravity"], "fssa": 0.5},
                   markers_per_cell=per_cell,
                   boundary_conditions=BoundaryConditions("free_slip", "free_slip", "no_slip", "free_slip"),
                   material_overrides={"mantle": rock, "sediment": rock,
                                       "sticky_air": {"viscosity": p["air_viscosity"], "density": 1.0}})
    diffuser = LinearDiffuser(grid, linear_diffusivity=D)
    z = grid.at_node["topographic__elevation"]
    row = np.arange(grid.shape[1]) + grid.shape[1]
    core = row[1:-1]
    mode = np.cos(k * grid.x_of_node[core])

    def amplitude():
        return float(np.sum(z[core] * mode) / np.sum(mode**2))

    t, amp, up_sign = [0.0], [amplitude()], []
    for _ in range(p["steps"]):
        diffuser.run_one_step(p["dt_yr"])
        sec.run_one_step(p["dt_yr"])
        t.append(sec.time)
        amp.append(amplitude())
        up_sign.append(np.sign(grid.at_node["rock__uplift_rate"][core[0]]))
    rate = -np.polyfit(np.array(t), np.log(np.array(amp)), 1)[0]
    from litholab.surface import StickyAir

    c = StickyAir(p["air"], p["air_viscosity"]).crameri_c(lam, p["viscosity"])
    return dict(rate=rate, relax_rate=r_relax, diffusion_rate=r_diff, diffusivity_m2_yr=D, crameri_c=c,
                amplitude_end_m=amp[-1], amplitude_start_m=amp[0], steps=p["steps"], dt_yr=p["dt_yr"],
                peak_uplift_sign_flips=int(np.sum(np.diff(up_sign) != 0)), markers_per_cell=per_cell)


def relaxation_with_diffusion(quick: bool) -> list[Record]:
    """Viscous relaxation plus hillslope diffusion of a cosine topography: the amplitude's decay rate."""
    records = []
    r_relax, r_diff = relaxation_rates()
    ref = r_relax + r_diff
    for nx, ny in ((32, 40),) if quick else ((32, 40), (64, 80)):
        info, wall = timed(_relaxation_run, nx, ny, 36)
        rate = info.pop("rate")
        records.append(_record("relaxation_with_diffusion", "stokes/fssa+LinearDiffuser", (nx, ny), "decay_rate",
                               rate, ref, abs(rate - ref), wall, relative_error=abs(rate - ref) / ref, **info))
    return records


# --- T-model -------------------------------------------------------------------------------------------

TMODEL = dict(length=100e3, rate_m_yr=1e-3, steps=10, dt_yr=10e3, nodes=51)


def _t_model_run(apply_tectonics: bool) -> dict:
    p = TMODEL
    L, U = p["length"], p["rate_m_yr"]
    grid = _map(p["nodes"], L / (p["nodes"] - 1))
    sec = _section(grid, flow="kinematic", kinematic_velocity=lambda x, y: (np.zeros_like(x), U * x / L),
                   depth=30e3, air_thickness=5e3, number_of_columns=40, number_of_rows=14, thermal=False,
                   apply_tectonics=apply_tectonics)
    z = grid.at_node["topographic__elevation"]
    for _ in range(p["steps"]):
        if not apply_tectonics:
            z[grid.core_nodes] += grid.at_node["rock__uplift_rate"][grid.core_nodes] * p["dt_yr"]
        sec.run_one_step(p["dt_yr"])
    if not apply_tectonics:   # the driver's last uplift
        z[grid.core_nodes] += grid.at_node["rock__uplift_rate"][grid.core_nodes] * p["dt_yr"]
    nrows, ncols = grid.shape
    core_cols = np.arange(1, ncols - 1)
    x = grid.x_of_node[core_cols]
    h = np.interp(x, sec.profile_x, sec.surface_elevation)
    zz = z.reshape(nrows, ncols)
    diff = float(np.max(np.abs(zz[1, core_cols] - h)))
    relief = float(np.ptp(zz[1, core_cols]))
    exact = U * x / L * p["steps"] * p["dt_yr"]
    return dict(max_difference=diff, relief_m=relief, relative_difference=diff / relief,
                max_error_vs_exact_m=float(np.max(np.abs(h - exact))), steps=p["steps"], dt_yr=p["dt_yr"],
                uplift_applied_by="component" if apply_tectonics else "driver")


def t_model(quick: bool) -> list[Record]:
    """Eroders off, v_y = U x / L: Landlab's and the section's topographies stay equal."""
    records = []
    for apply in (True, False):
        info, wall = timed(_t_model_run, apply)
        records.append(_record("t_model", "component_uplift" if apply else "driver_uplift",
                               (40, 14), "max_difference", info["max_difference"], 0.0, info["max_difference"],
                               wall, **info))
    return records


# --- mass balance ------------------------------------------------------------------------------------

MASS = dict(width=20e3, depth=10e3, amplitude=4e3, air=3e3, steps=20, map_dx=500.0, decay=np.log(4.0), cell=500.0,
            seeds=8)


def _mass_balance_run(per_cell: int, seed: int = 0) -> dict:
    from landlab.components import LinearDiffuser

    p = MASS
    W = p["width"]
    k = 2 * np.pi / W
    duration = 1e6
    D = p["decay"] / (k**2 * duration)
    ncols = int(round(W / p["map_dx"])) + 1
    grid = _map(ncols, p["map_dx"], closed=True, z=lambda x: p["amplitude"] * np.cos(k * x))
    height = p["depth"] + p["amplitude"] + p["air"]
    half = 0.5 * p["map_dx"]     # the section spans the core nodes' cells
    sec = _section(grid, flow="kinematic", depth=p["depth"], air_thickness=p["air"],
                   number_of_columns=int(round((W - 2 * half) / p["cell"])), x_extent=(half, W - half),
                   number_of_rows=int(round(height / p["cell"])), thermal=False, markers_per_cell=per_cell, seed=seed)
    diffuser = LinearDiffuser(grid, linear_diffusivity=D)
    dt = duration / p["steps"]
    for _ in range(p["steps"]):
        diffuser.run_one_step(dt)
        sec.run_one_step(dt)
    sec.run_one_step(dt)   # the last erosion reaches the markers
    b = sec.budget
    e_ero = abs(b["rock_to_air"] - b["eroded"]) / b["eroded"]
    e_dep = abs(b["air_to_sediment"] - b["deposited"]) / b["deposited"]
    return dict(relative_error=max(e_ero, e_dep), eroded_m2=b["eroded"], deposited_m2=b["deposited"],
                rock_to_air_m2=b["rock_to_air"], air_to_sediment_m2=b["air_to_sediment"],
                eroded_relative_error=e_ero, deposited_relative_error=e_dep, markers_per_cell=per_cell,
                steps=p["steps"] + 1, diffusivity_m2_yr=D)


def _mass_balance_seeds(per_cell: int) -> dict:
    runs = [_mass_balance_run(per_cell, seed) for seed in range(MASS["seeds"])]
    err = np.array([r["relative_error"] for r in runs])
    out = dict(runs[0])
    out.update(relative_error=float(np.sqrt(np.mean(err**2))), max_relative_error=float(err.max()),
               seeds=MASS["seeds"], first_seed_relative_error=runs[0]["relative_error"])
    return out


def mass_balance(quick: bool) -> list[Record]:
    """Eroded/deposited volume from Landlab against converted marker area, per unit width.

    The marker count in the band between two surfaces is a sample: the
    error (the larger of the eroded and deposited ones) is the RMS over
    ``MASS["seeds"]`` marker layouts, its maximum in ``extra``.
    """
    records = []
    for per_cell in (16, 36) if quick else (16, 36, 64):
        info, wall = timed(_mass_balance_seeds, per_cell)
        records.append(_record("mass_balance", "LinearDiffuser/static", (per_cell,), "relative_error",
                               info["relative_error"], 0.0, info["relative_error"], wall, **info))
    return records


# --- rock-type switch --------------------------------------------------------------------------------

SWITCH = dict(cover=520.0, rate_m_yr=1e-3, dt_yr=50e3, steps=16)


def _switch_run() -> dict:
    p = SWITCH
    grid = _map(21, 500.0)
    sec = _section(grid, flow="kinematic", rock_uplift_rate=p["rate_m_yr"], depth=3e3, air_thickness=500.0,
                   number_of_columns=20, number_of_rows=14, thermal=False,
                   layers=(("weak_cover", p["cover"]), ("basement", None)))
    z = grid.at_node["topographic__elevation"]
    basement = sec.materials.id("basement")
    core = grid.core_nodes
    switched = None
    for k in range(1, p["steps"] + 1):
        z[core] -= p["rate_m_yr"] * p["dt_yr"]     # uniform erosion E = U
        sec.run_one_step(p["dt_yr"])
        if switched is None and np.all(grid.at_node["rock_type__id"][core] == basement):
            switched = k
    expected = p["cover"] / (p["rate_m_yr"] * p["dt_yr"])
    K = grid.at_node["rock__erodibility"][core]
    return dict(switch_step=switched, expected_step=expected, cover_m=p["cover"],
                erosion_per_step_m=p["rate_m_yr"] * p["dt_yr"],
                erodibility_after=float(K.max()), basement_erodibility=float(sec.materials["basement"].erodibility))


def rock_type_switch(quick: bool) -> list[Record]:
    """Uniform erosion E of a cover of thickness h: the surface rock type switches at t = h / E."""
    info, wall = timed(_switch_run)
    err = None if info["switch_step"] is None else abs(info["switch_step"] - info["expected_step"])
    return [_record("rock_type_switch", "kinematic/markers", (20, 14), "switch_error_steps", info["switch_step"],
                    info["expected_step"], err, wall, **info)]


CASES = {
    "kinematic_geotherm": kinematic_geotherm,
    "relaxation_with_diffusion": relaxation_with_diffusion,
    "t_model": t_model,
    "mass_balance": mass_balance,
    "rock_type_switch": rock_type_switch,
}
#: The cases of the compensated orogen, each in its own module (imported here: one group, ``section``).
from .flow_laws import CASES as _FLOW_LAWS  # noqa: E402
from .section_base import CASES as _BASE  # noqa: E402
from .section_budget import CASES as _BUDGET  # noqa: E402
from .section_edges import CASES as _EDGES  # noqa: E402
from .section_geotherm import CASES as _GEOTHERM  # noqa: E402
from .section_load import CASES as _LOAD  # noqa: E402
from .section_marine import CASES as _MARINE  # noqa: E402
from .section_orogen import CASES as _OROGEN  # noqa: E402
from .section_strata import CASES as _STRATA  # noqa: E402

CASES.update({**_BASE, **_LOAD, **_EDGES, **_GEOTHERM, **_FLOW_LAWS, **_OROGEN, **_STRATA, **_MARINE,
              **_BUDGET})
