"""Verification of surface changes finer than the markers: the Stokes load and the heat (group ``section``).

Cases (``CASES``):

* ``load_below_spacing``: the set-up of ``relaxation_with_diffusion``
  (:data:`litholab.verify.section_setups.RELAX`: a cosine topography of wavelength
  lambda on a viscous half-space under sticky air, Stokes with FSSA, Landlab's
  ``LinearDiffuser`` of diffusivity D on the map) at amplitudes of
  :data:`AMPLITUDES` times the vertical marker spacing. The amplitude decays
  at ``r = rho g lambda / (4 pi eta) + D k^2``, ``k = 2 pi / lambda``
  (Turcotte & Schubert, Geodynamics, 6-10, with the hillslope term), and at
  ``rho g lambda / (4 pi eta)`` without diffusion (``D = 0``, the pure
  relaxation, at the smallest amplitude). The section's Stokes load comes
  from the surface chain in the cells it cuts (``surface_load="chain"``,
  :mod:`litholab.model.surface_load`); the marker rule
  (``surface_load="markers"``), under which a surface change smaller than one
  marker spacing moves no marker, runs at the smallest amplitude as the foil.
  Metric ``decay_rate`` (1/yr); relative error, the tolerance (5 %), the
  amplitude in m and in marker spacings and Crameri et al. (2012)'s sticky-air
  measure ``C`` in ``extra``.
* ``heat_below_spacing``: the heat of :data:`litholab.verify.section_setups.GEOTHERM`
  (rock under a sticky air of large heat capacity, a linear geotherm) at
  rest, its surface lowered once by :data:`HEAT_DROP` marker spacings; the
  surface heat flow after :data:`HEAT_TIME_YR` against the half-space
  solution ``q = k G (1 + delta / sqrt(pi kappa t))`` (Carslaw & Jaeger: a
  linear geotherm of gradient G whose surface layer delta is removed), with
  the basic nodes' heat capacity and temperature from the chain
  (``Thermal(surface_heat="chain")``) and from the markers (the foil).
  Metric ``surface_heat_flow_W_m2``.

The vertical marker spacing is ``dy / k``: the section's markers are
:meth:`~litholab.markers.MarkerSwarm.regular`, ``k x k`` per cell with
``k = max(2, round(sqrt(markers_per_cell)))``, and ``dy`` is the section
grid's row height (depth + amplitude + air over the rows), so an amplitude of
``s`` spacings is ``A = s (depth + air) / (ny k - s)`` (the section's top is
the highest surface sample plus the air, which lies within
``A (1 - cos(pi / nx))`` of ``A``; ``amplitude_spacings`` in ``extra`` is
measured on the section's own grid).
"""

from __future__ import annotations

from functools import partial

import numpy as np

from .report import Record, fill_orders, timed
from .section_setups import GEOTHERM, RELAX, _map, _section, _warm_up, relaxation_rates

GROUP = "section"

#: Amplitudes of the cosine, in vertical marker spacings.
AMPLITUDES = (0.05, 0.30, 1.50)
#: Markers per cell of the runs (the ``relaxation_with_diffusion`` case's).
MARKERS_PER_CELL = 36
#: Relative tolerance of every decay rate of the chain rule.
TOLERANCE = 0.05

_record = partial(Record.of, GROUP)


def marker_spacing(dy: float, per_cell: int = MARKERS_PER_CELL) -> float:
    """Vertical marker spacing (m) of :meth:`~litholab.markers.MarkerSwarm.regular` in rows of height ``dy`` (m).

    Examples
    --------
    >>> marker_spacing(3000.0, 36)
    500.0
    """
    return float(dy) / max(2, int(round(np.sqrt(per_cell))))


def amplitude_for(spacings: float, ny: int, per_cell: int = MARKERS_PER_CELL) -> float:
    """The amplitude (m) that is ``spacings`` vertical marker spacings on the section grid of ``ny`` rows.

    The grid spans ``depth + amplitude + air`` (:data:`~litholab.verify.section_setups.RELAX`), so
    ``A = s (depth + air) / (ny k - s)``.

    Examples
    --------
    >>> a = amplitude_for(0.3, 40)
    >>> round(a / marker_spacing((RELAX["wavelength"] + a + RELAX["air"]) / 40), 12)
    0.3
    """
    k = max(2, int(round(np.sqrt(per_cell))))
    return float(spacings) * (RELAX["wavelength"] + RELAX["air"]) / (int(ny) * k - float(spacings))


def _decay_run(nx: int, ny: int, amplitude: float, *, diffusion: bool, surface_load: str) -> dict:
    """The ``relaxation_with_diffusion`` set-up at ``amplitude`` (m): the amplitude's decay rate (1/yr)."""
    from landlab.components import LinearDiffuser

    from litholab.stokes import BoundaryConditions
    from litholab.surface import StickyAir

    p = RELAX
    lam = p["wavelength"]
    r_relax, r_diff = relaxation_rates()
    k = 2 * np.pi / lam
    dx = lam / nx
    grid = _map(nx + 2, dx, x0=-0.5 * dx, closed=True, z=lambda x: amplitude * np.cos(k * x))
    rock = {"density": p["density"], "viscosity": p["viscosity"]}
    sec = _section(grid, x_extent=(0.0, lam), depth=lam, air_thickness=p["air"], number_of_columns=nx,
                   number_of_rows=ny, layers=(("mantle", None),), thermal=False,
                   stokes={"gravity": p["gravity"], "fssa": 0.5, "surface_load": surface_load},
                   markers_per_cell=MARKERS_PER_CELL,
                   boundary_conditions=BoundaryConditions("free_slip", "free_slip", "no_slip", "free_slip"),
                   material_overrides={"mantle": rock, "sediment": rock,
                                       "sticky_air": {"viscosity": p["air_viscosity"], "density": 1.0}})
    diffuser = LinearDiffuser(grid, linear_diffusivity=r_diff / k**2) if diffusion else None
    z = grid.at_node["topographic__elevation"]
    core = np.arange(1, grid.shape[1] - 1) + grid.shape[1]
    mode = np.cos(k * grid.x_of_node[core])

    def projected():
        return float(np.sum(z[core] * mode) / np.sum(mode**2))

    t, amp = [0.0], [projected()]
    for _ in range(p["steps"]):
        if diffuser is not None:
            diffuser.run_one_step(p["dt_yr"])
        sec.run_one_step(p["dt_yr"])
        t.append(sec.time)
        amp.append(projected())
    rate = -np.polyfit(np.array(t), np.log(np.array(amp)), 1)[0]
    spacing = marker_spacing(sec.section_grid.dy)
    return dict(rate=float(rate), reference=r_relax + (r_diff if diffusion else 0.0), relax_rate=r_relax,
                diffusion_rate=r_diff if diffusion else 0.0, amplitude_m=amplitude, marker_spacing_m=spacing,
                amplitude_spacings=amplitude / spacing, amplitude_start_m=amp[0], amplitude_end_m=amp[-1],
                h=sec.section_grid.dy, steps=p["steps"],
                dt_yr=p["dt_yr"], markers_per_cell=MARKERS_PER_CELL,
                crameri_c=StickyAir(p["air"], p["air_viscosity"]).crameri_c(lam, p["viscosity"]))


def _runs(ny: int) -> list[tuple[str, float, bool, str]]:
    """``(method, amplitude in spacings, diffusion, surface_load)`` of one resolution's records."""
    smallest = AMPLITUDES[0]
    runs = [("chain/fssa+LinearDiffuser", s, True, "chain") for s in AMPLITUDES]
    runs.append(("chain/fssa", smallest, False, "chain"))
    runs += [("markers/fssa+LinearDiffuser", smallest, True, "markers"), ("markers/fssa", smallest, False, "markers")]
    return runs


def load_below_spacing(quick: bool) -> list[Record]:
    """Decay of cosine topography below, at and above one marker spacing: chain load against the marker foil."""
    _warm_up()
    records = []
    for nx, ny in ((32, 40),) if quick else ((32, 40), (64, 80)):
        for method, spacings, diffusion, load in _runs(ny):
            info, wall = timed(_decay_run, nx, ny, amplitude_for(spacings, ny), diffusion=diffusion,
                               surface_load=load)
            rate, ref = info.pop("rate"), info.pop("reference")
            rel = abs(rate - ref) / ref
            judged = {"tolerance_rel": TOLERANCE, "within_tolerance": bool(rel <= TOLERANCE)} if load == "chain" \
                else {"note": "foil: the marker rule, under which a change below one marker spacing moves no marker"}
            records.append(_record("load_below_spacing", f"{method}/A={spacings:g}spacing", (nx, ny), "decay_rate",
                                   rate, ref, abs(rate - ref), wall, relative_error=rel, surface_load=load,
                                   **judged, **info))
    return fill_orders(records)


# --- heat of a surface lowered by less than a marker spacing ---------------------------------------

#: The drop of the surface (marker spacings), the time of the heat-flow record (yr), the steps to it.
HEAT_DROP, HEAT_TIME_YR, HEAT_STEPS = 0.3, 100e3, 20
#: Markers per cell of the heat runs.
HEAT_MARKERS_PER_CELL = 16


def _heat_run(n: int, surface_heat: str) -> dict:
    """GEOTHERM's section at rest, ``n`` rows of rock, its surface lowered once: the surface heat flow (W/m^2)."""
    from litholab import SECONDS_PER_YEAR

    p = GEOTHERM
    dy = p["depth"] / n
    nx = max(2, n // 2)
    grid = _map(nx + 1, p["width"] / nx)
    rock = {"density": p["density"], "thermal_conductivity": p["conductivity"],
            "heat_capacity": p["heat_capacity"], "heat_production": 0.0}
    sec = _section(grid, flow="kinematic", depth=p["depth"], air_thickness=2 * dy, number_of_columns=nx,
                   number_of_rows=n + 2, layers=(("basement", None),), markers_per_cell=HEAT_MARKERS_PER_CELL,
                   material_overrides={"basement": rock, "sediment": rock,
                                       "sticky_air": {"thermal_conductivity": p["air_conductivity"],
                                                      "heat_capacity": p["air_heat_capacity"]}},
                   surface_temperature=p["top_degC"], basal_temperature=p["base_degC"])
    sec.model.thermal.surface_heat = surface_heat
    drop = HEAT_DROP * marker_spacing(sec.section_grid.dy, HEAT_MARKERS_PER_CELL)
    z = grid.at_node["topographic__elevation"]
    z[grid.core_nodes] -= drop
    for _ in range(HEAT_STEPS):
        sec.run_one_step(HEAT_TIME_YR / HEAT_STEPS)
    q = float(np.mean(grid.at_node["surface__heat_flux"][grid.core_nodes]))
    kappa = p["conductivity"] / (p["density"] * p["heat_capacity"])
    gradient = (p["base_degC"] - p["top_degC"]) / p["depth"]
    reference = p["conductivity"] * gradient * (1 + drop / np.sqrt(np.pi * kappa * HEAT_TIME_YR * SECONDS_PER_YEAR))
    return dict(heat_flow=q, reference=float(reference), steady_heat_flow=p["conductivity"] * gradient,
                h=sec.section_grid.dy, drop_m=drop, drop_spacings=HEAT_DROP, time_yr=HEAT_TIME_YR, steps=HEAT_STEPS,
                air_heat_capacity=p["air_heat_capacity"], markers_per_cell=HEAT_MARKERS_PER_CELL)


def heat_below_spacing(quick: bool) -> list[Record]:
    """Surface heat flow after the surface drops by less than a marker spacing: chain against the marker foil."""
    _warm_up()
    records = []
    for n in (20,) if quick else (20, 40):
        for load in ("chain", "markers"):
            info, wall = timed(_heat_run, n, load)
            q, ref = info.pop("heat_flow"), info.pop("reference")
            records.append(_record("heat_below_spacing", f"{load}/surface_heat", (max(2, n // 2), n + 2),
                                   "surface_heat_flow_W_m2", q, ref, abs(q - ref), wall,
                                   relative_error=abs(q - ref) / ref, surface_heat=load, **info))
    return fill_orders(records)


CASES = {"load_below_spacing": load_below_spacing, "heat_below_spacing": heat_below_spacing}
