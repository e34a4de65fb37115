"""Verification of the 1D exhumation column (``litholab verify column``).

Cases (``CASES``), each returning records in the shared format:

* ``steady_geotherm``: every thermal scheme x advection option, with and
  without heat production, run to steady state from a linear profile and
  compared with the analytic steady geotherm (metric ``max_abs_T_K``).
* ``transient_exhumation``: Carslaw & Jaeger's exhumed half-space, base held at
  the far-field gradient by a fixed heat flux ``k G``.
* ``interface_diffusion``: the 10-90 % width of a material interface after
  20 km of travel at several resolutions and Courant numbers, for upwind FD,
  markers and interface tracking; the exact solution is a sharp step, so the
  width is the error (``extra.interface_width_cells``).
* ``two_material_column``: temperature with properties from markers, upwind
  FD and interface tracking against a converged interface-tracking reference.
"""

from __future__ import annotations

import numpy as np

from litholab import SECONDS_PER_YEAR, ZERO_CELSIUS
from litholab.column import (
    ADVECTION_SCHEMES,
    MM_PER_YR,
    Column,
    interface_width,
    steady_geotherm,
    transient_exhumation,
)
from litholab.column.analytic import upwind_interface_width
from litholab.materials import load_materials
from litholab.registry import names

from .report import Record, timed

GROUP = "column"
MYR = 1.0e6 * SECONDS_PER_YEAR

#: The acceptance set-up (SI units; temperatures in K: 0 and 1300 degC).
STEADY = {"thickness": 125e3, "conductivity": 2.5, "density": 3000.0, "heat_capacity": 1000.0,
          "rate": 1.0 * MM_PER_YR, "top": ZERO_CELSIUS, "base": ZERO_CELSIUS + 1300.0, "heat_production": 1.0e-6}


def _rock(heat_production: float = 0.0, conductivity: float = 2.5, density: float = 3000.0,
          heat_capacity: float = 1000.0):
    return load_materials(["rock"], {"rock": {"density": density, "thermal_conductivity": conductivity,
                                              "heat_capacity": heat_capacity, "heat_production": heat_production}})


def warm_up() -> None:
    """Run every scheme and transport once on a tiny column, so no record's wall time includes JIT loading."""
    mats = load_materials(["weak_cover", "basement", "sediment"])
    for scheme in names("thermal_scheme"):
        for advection in ADVECTION_SCHEMES:
            for transport in (None, "markers", "upwind", "interface"):
                layers, interfaces = (["basement"], []) if transport is None else (["weak_cover", "basement"], [5e3])
                col = Column(mats, thickness=10e3, nodes=11, layers=layers, interfaces=interfaces,
                             exhumation_rate=MM_PER_YR, thermal=scheme, advection=advection, transport=transport,
                             sediment="sediment", heat_production=True, substep=True)
                col.run(1e3 * SECONDS_PER_YEAR, 2)
                col.step(1e3 * SECONDS_PER_YEAR, exhumation_rate=-MM_PER_YR)


def steady_run(scheme: str, advection: str, nodes: int, heat_production: float = 0.0,
               duration: float = 1500 * MYR) -> tuple[Column, float, int]:
    """Run the acceptance column to steady state; return (column, dt in s, steps)."""
    p = STEADY
    col = Column(_rock(heat_production), thickness=p["thickness"], nodes=nodes, layers=["rock"],
                 exhumation_rate=p["rate"], thermal=scheme, advection=advection, top_temperature=p["top"],
                 base_value=p["base"], heat_production=heat_production > 0)
    dt = 0.5 * MYR if scheme != "explicit" else 0.95 * col.stability(1.0)["explicit_dt_max"]
    nsteps = int(np.ceil(duration / dt))
    col.run(dt, nsteps)
    return col, dt, nsteps


def steady_error(col: Column, heat_production: float) -> float:
    """Max ``|T - T_analytic|`` (K) of a column of the acceptance set-up."""
    p = STEADY
    rho_c = p["density"] * p["heat_capacity"]
    exact = steady_geotherm(col.depth, p["thickness"], p["conductivity"] / rho_c, p["rate"], p["top"], p["base"],
                            heat_production, rho_c)
    return float(np.max(np.abs(col.temperature[0] - exact)))


def steady_geotherm_case(quick: bool) -> list[Record]:
    """Steady geotherm under constant exhumation, every scheme, with and without heat production."""
    warm_up()
    resolutions = [26, 51, 101, 251] if quick else [26, 51, 101, 251, 501]
    p = STEADY
    peclet = p["rate"] * p["thickness"] * p["density"] * p["heat_capacity"] / p["conductivity"]
    records = []
    for h in (0.0, STEADY["heat_production"]):
        for scheme in names("thermal_scheme"):
            for advection in ADVECTION_SCHEMES:
                for n in resolutions:
                    (col, dt, nsteps), wall = timed(steady_run, scheme, advection, n, h)
                    err = steady_error(col, h)
                    method = f"{scheme}/{advection}" + ("/heat_production" if h else "")
                    records.append(Record(
                        case="steady_geotherm", group=GROUP, method=method, resolution=n, metric="max_abs_T_K",
                        value=None, reference=None, error=err, wall_s=wall,
                        extra={"h": col.dz, "dt_s": dt, "steps": nsteps, "peclet": peclet, "heat_production_W_m3": h},
                    ))
    return records


#: Carslaw-Jaeger set-up: gradient, rate, conductivity, rho c, duration, column depth.
TRANSIENT = {"gradient": 0.02, "rate": 2.0 * MM_PER_YR, "conductivity": 3.0, "rho_c": 3.0e6,
             "duration": 10.0 * MYR, "thickness": 200e3}


def transient_run(scheme: str, advection: str, nodes: int) -> tuple[Column, float, float]:
    """Exhume the half-space for ``TRANSIENT['duration']``; return (column, max error in K, dt in s).

    Time steps: explicit at 0.9 of its limit (dt ~ dz^2), implicit dt ~ dz^2, Crank-Nicolson dt ~ dz.
    """
    p = TRANSIENT
    mats = _rock(0.0, p["conductivity"], p["rho_c"] / 1000.0, 1000.0)
    col = Column(mats, thickness=p["thickness"], nodes=nodes, layers=["rock"], exhumation_rate=p["rate"],
                 thermal=scheme, advection=advection, base="heat_flux",
                 base_value=p["conductivity"] * p["gradient"], top_temperature=ZERO_CELSIUS,
                 initial_temperature=ZERO_CELSIUS + p["gradient"] * np.linspace(0.0, p["thickness"], nodes))
    if scheme == "explicit":
        nsteps = int(np.ceil(p["duration"] / (0.9 * col.stability(1.0)["explicit_dt_max"])))
    elif scheme == "implicit":  # first order in time: dt ~ dz^2 keeps the spatial order visible
        nsteps = max(200, 4 * (nodes - 1) ** 2 // 100)
    else:  # crank-nicolson, second order in time: dt ~ dz
        nsteps = 4 * (nodes - 1)
    dt = p["duration"] / nsteps
    col.run(dt, nsteps)
    exact = ZERO_CELSIUS + transient_exhumation(col.depth, p["duration"], p["gradient"], p["rate"],
                                                p["conductivity"] / p["rho_c"])
    return col, float(np.max(np.abs(col.temperature[0] - exact))), dt


def transient_exhumation_case(quick: bool) -> list[Record]:
    """Carslaw & Jaeger's exhumed half-space, every scheme and advection option."""
    warm_up()
    resolutions = [51, 101, 201] if quick else [51, 101, 201, 401]
    records = []
    for scheme in names("thermal_scheme"):
        for advection in ADVECTION_SCHEMES:
            for n in resolutions:
                (col, err, dt), wall = timed(transient_run, scheme, advection, n)
                records.append(Record(
                    case="transient_exhumation", group=GROUP, method=f"{scheme}/{advection}", resolution=n,
                    metric="max_abs_T_K", value=None, reference=None, error=err, wall_s=wall,
                    extra={"h": col.dz, "time_myr": TRANSIENT["duration"] / MYR, "dt_s": dt},
                ))
    return records


def interface_run(transport: str, nodes: int, courant: float, travel: float = 20e3, thickness: float = 100e3,
                  interface: float = 50e3):
    """Carry a weak_cover/basement interface ``travel`` metres up; return (column, width m, node width m)."""
    dz = thickness / (nodes - 1)
    rate = 1.0 * MM_PER_YR
    dt = courant * dz / rate
    nsteps = int(round(travel / (rate * dt)))
    col = Column(load_materials(["weak_cover", "basement"]), thickness=thickness, nodes=nodes,
                 layers=["weak_cover", "basement"], interfaces=[interface], exhumation_rate=rate,
                 transport=transport)
    col.run(dt, nsteps)
    node_width = interface_width(col.depth, col.fractions[0, 1])
    if transport == "markers":
        m = col.markers
        order = np.argsort(m.depth)
        width = interface_width(m.depth[order], (m.material[order] == 1).astype(float))
    elif transport == "interface":
        width = 0.0  # the tracked interface is a point
    else:
        width = node_width
    return col, width, node_width


def interface_diffusion_case(quick: bool) -> list[Record]:
    """10-90 % interface width after 20 km of travel: upwind FD, markers, interface tracking."""
    warm_up()
    resolutions = [51, 101, 201] if quick else [51, 101, 201, 401]
    courants = [0.1, 0.5, 0.9]
    records = []
    for transport in ("upwind", "markers", "interface"):
        for c in courants:
            for n in resolutions:
                (col, width, node_width), wall = timed(interface_run, transport, n, c)
                records.append(Record(
                    case="interface_diffusion", group=GROUP, method=f"{transport}/C={c}", resolution=n,
                    metric="interface_width_m", value=width, reference=0.0, error=width, wall_s=wall,
                    extra={"h": col.dz, "courant": c, "travel_m": 20e3, "interface_width_cells": width / col.dz,
                           "node_width_cells": node_width / col.dz,
                           "upwind_theory_cells": upwind_interface_width(col.dz, 20e3, c) / col.dz},
                ))
    return records


#: Two-material set-up: cover thickness, column depth, duration, base temperature (K, 900 degC), rate.
TWO_MATERIAL = {"interface": 15e3, "thickness": 60e3, "duration": 10.0 * MYR, "base": ZERO_CELSIUS + 900.0,
                "rate": 1.0 * MM_PER_YR}


def two_material_run(transport: str, nodes: int, dt: float) -> Column:
    """Weak cover over basement (with heat production) exhumed for 10 Myr by Crank-Nicolson."""
    p = TWO_MATERIAL
    col = Column(load_materials(["weak_cover", "basement"]), thickness=p["thickness"], nodes=nodes,
                 layers=["weak_cover", "basement"], interfaces=[p["interface"]], exhumation_rate=p["rate"],
                 thermal="crank-nicolson", transport=transport, base_value=p["base"], heat_production=True)
    col.run(dt, int(round(p["duration"] / dt)))
    return col


def two_material_column_case(quick: bool) -> list[Record]:
    """Temperature with properties from markers, upwind FD and interface tracking, vs a converged reference."""
    warm_up()
    ref_nodes = 1601
    ref_dt = 0.001 * MYR
    ref, ref_wall = timed(two_material_run, "interface", ref_nodes, ref_dt)
    resolutions = [51, 101, 201] if quick else [51, 101, 201, 401]
    records = []
    for transport in ("markers", "upwind", "interface"):
        for n in resolutions:
            col, wall = timed(two_material_run, transport, n, 0.02 * MYR * 50 / (n - 1))  # dt ~ dz
            stride = (ref_nodes - 1) // (n - 1)
            err = float(np.max(np.abs(col.temperature[0] - ref.temperature[0, ::stride])))
            records.append(Record(
                case="two_material_column", group=GROUP, method=f"{transport}/crank-nicolson", resolution=n,
                metric="max_abs_T_K", value=None, reference=None, error=err, wall_s=wall,
                extra={"h": col.dz,
                       "reference": f"interface tracking, {ref_nodes} nodes, dt = {ref_dt / MYR * 1e3:g} kyr",
                       "reference_wall_s": ref_wall},
            ))
    return records


CASES = {
    "steady_geotherm": steady_geotherm_case,
    "transient_exhumation": transient_exhumation_case,
    "interface_diffusion": interface_diffusion_case,
    "two_material_column": two_material_column_case,
}
