"""The marine domain of the coupled section (group ``section``, case ``submarine_diffusion``).

Two records, each against an independent reference:

``spreading``
    A sediment wedge under sea level on a Landlab map, spread by Landlab's
    ``SimpleSubmarineDiffuser`` (:class:`litholab.scenes.marine.MarineDiffusion`)
    with a :class:`~litholab.components.LithosphereSection` at rest under it,
    against the same component alone on an identical map: the section must
    not change what the marine process does (metric: the largest difference
    of the topography over the largest change the diffuser made).
``water_load``
    An Airy basin: the crust-only box of the ``airy_block`` Winkler case
    (a crust on a Winkler foundation of ``(rho_m - rho_c) g``, the reference
    pressure the far-field column's) with a basin ``basin_depth`` deep in
    place of the plateau, once under air and once under a sea at the far
    field's surface, whose water loads the seafloor
    (:func:`litholab.model.surface_load.chain_density`). The pressure balance
    of a column whose crust is ``dC = e + w`` thicker than the reference
    (``e`` the surface elevation, ``w`` the base's downward deflection) under
    a fill of density ``rho_f`` gives ``e = dC (rho_m - rho_c) / (rho_m -
    rho_f)``; the water-filled basin is deeper than the air-filled one of the
    same crust by the factor ``(rho_m - rho_air) / (rho_m - rho_w)``, i.e. by
    ``rho_w / (rho_m - rho_w)`` of it (Airy isostasy with a water load). The
    metric is the ratio of ``e / dC`` water over air against that factor;
    each run's ``e`` against its own Airy value is recorded beside it.
"""

from __future__ import annotations

from functools import partial

import numpy as np

from litholab import SECONDS_PER_YEAR

from .report import Record, timed
from .section_base import AIRY, _materials

GROUP = "section"
_record = partial(Record.of, GROUP)

#: The Airy basin (SI): the airy_block Winkler box with a basin, a sea at the far field's surface (0 m).
BASIN = dict(basin_depth=2.0e3, rho_w=1025.0, rho_air=1.0, duration_yr=1.0e6)
#: The submarine wedge on a 40 km map (SI, yr).
WEDGE = dict(columns=17, spacing=2500.0, top=20.0, drop=100.0, dt_yr=20e3, steps=10)


def _basin_section(nx: int, ny: int, sea: bool):
    """The crust-only Winkler box with a basin ``basin_depth`` deep over ``block_width``, a sea at 0 m or none."""
    from litholab.model.section import build_section
    from litholab.stokes import BoundaryConditions, Side

    p, b = AIRY, BASIN
    x = np.linspace(0.0, p["width"], nx + 1)
    ramp = np.clip((0.5 * p["block_width"] - np.abs(x - 0.5 * p["width"])) / p["plateau_ramp"], 0.0, 1.0)
    bottom = Side(normal="winkler", normal_traction="lithostatic",
                  winkler_stiffness=(p["rho_m"] - p["rho_c"]) * p["gravity"])
    bc = BoundaryConditions(bottom=bottom, top=Side(normal="traction"))
    sec = build_section(x, -b["basin_depth"] * ramp, depth=p["winkler_depth"], air_thickness=p["winkler_air"],
                        number_of_columns=nx, number_of_rows=ny, layers=(("lower_crust", None),),
                        materials=_materials(p, "lower_crust"), thermal=False,
                        inflow=[("bottom", "lower_crust"), ("top", "sticky_air")],
                        stokes={"gravity": p["gravity"], "fssa": 1.0, "solver": "superlu"}, boundary_conditions=bc)
    sec.surface.water_density = b["rho_w"]
    sec.surface.sea_level = 0.0 if sea else None
    return sec


def _basin_run(nx: int, ny: int, sea: bool) -> dict:
    from .section_base import _plateau_centre

    p, b = AIRY, BASIN
    sec = _basin_section(nx, ny, sea)
    steps = int(round(b["duration_yr"] / p["dt_yr"]))
    for _ in range(steps):
        sec.model.run(p["dt_yr"] * SECONDS_PER_YEAR)
    e, w = _plateau_centre(sec)
    fill = b["rho_w"] if sea else b["rho_air"]
    ratio = (p["rho_m"] - p["rho_c"]) / (p["rho_m"] - fill)
    expected = (e + w) * ratio
    return dict(elevation_m=e, base_deflection_m=w, crust_change_m=e + w, expected_m=expected,
                relative_error=abs(e - expected) / abs(expected), depth_per_crust=e / (e + w), steps=steps,
                dt_yr=p["dt_yr"], markers=len(sec.model.markers))


def _water_load(nx: int, ny: int) -> dict:
    air, water = _basin_run(nx, ny, sea=False), _basin_run(nx, ny, sea=True)
    b, p = BASIN, AIRY
    expected = (p["rho_m"] - b["rho_air"]) / (p["rho_m"] - b["rho_w"])
    ratio = water["depth_per_crust"] / air["depth_per_crust"]
    return dict(ratio=ratio, expected=expected, water_extra=ratio - 1.0,
                water_extra_expected=b["rho_w"] / (p["rho_m"] - b["rho_w"]),
                relative_error=abs(ratio - expected) / expected,
                air_basin={k: round(v, 4) if isinstance(v, float) else v for k, v in air.items()},
                water_basin={k: round(v, 4) if isinstance(v, float) else v for k, v in water.items()})


def _wedge_map():
    from litholab.scenes.section import build_map_grid

    w = WEDGE
    grid = build_map_grid({"rows": 3, "columns": w["columns"], "spacing": w["spacing"], "initial_relief": 0.0,
                           "seed": 0})
    z = grid.at_node["topographic__elevation"]
    half = 0.5 * (w["columns"] - 1) * w["spacing"]
    z[:] = w["top"] - w["drop"] * np.clip(grid.x_of_node / half, 0.0, 1.0)
    return grid


def _spreading() -> dict:
    from landlab.components import SimpleSubmarineDiffuser

    from litholab.components import LithosphereSection
    from litholab.scenes.marine import MarineDiffusion, check_sea

    w = WEDGE
    sea = check_sea({"sea": {"level": 0.0}}, w["dt_yr"], w["spacing"])
    coupled, alone, start = _wedge_map(), _wedge_map(), _wedge_map()
    sec = LithosphereSection(coupled, flow="kinematic", rock_uplift_rate=0.0, depth=5.0e3, air_thickness=1.0e3,
                             number_of_rows=10, thermal=False)
    marine = MarineDiffusion(coupled, sea, clock=lambda: sec.time)
    ssd = SimpleSubmarineDiffuser(alone, sea_level=0.0, wave_base=sea["wave_base"],
                                  shallow_water_diffusivity=sea["shallow_water_diffusivity"],
                                  tidal_range=sea["tidal_range"])
    for _ in range(w["steps"]):
        marine.run_one_step(w["dt_yr"])
        sec.run_one_step(w["dt_yr"])
        ssd.run_one_step(w["dt_yr"])
    z, ref = coupled.at_node["topographic__elevation"], alone.at_node["topographic__elevation"]
    moved = float(np.abs(ref - start.at_node["topographic__elevation"]).max())
    return dict(max_difference_m=float(np.abs(z - ref).max()), largest_change_m=moved,
                relative=float(np.abs(z - ref).max()) / moved, section_deposited_m2=float(sec.budget["deposited"]),
                section_eroded_m2=float(sec.budget["eroded"]), steps=w["steps"], dt_yr=w["dt_yr"])


def submarine_diffusion(quick: bool) -> list[Record]:
    """Landlab's submarine diffusion unchanged by the section; the water load of an Airy basin."""
    info, wall = timed(_spreading)
    records = [_record("submarine_diffusion", "spreading", (WEDGE["columns"] - 1, 10), "relative_difference",
                       info["relative"], 0.0, info["relative"], wall,
                       **{k: v for k, v in info.items() if k != "relative"})]
    for nx, ny in ((80, 24),) if quick else ((80, 24), (160, 48)):
        info, wall = timed(_water_load, nx, ny)
        records.append(_record("submarine_diffusion", "water_load", (nx, ny), "depth_ratio_water_over_air",
                               info["ratio"], info["expected"], abs(info["ratio"] - info["expected"]), wall,
                               **{k: v for k, v in info.items() if k not in ("ratio", "expected")}))
    return records


CASES = {"submarine_diffusion": submarine_diffusion}
