"""2D heat on the grid and on markers, and its coupling to Stokes flow.

Modules
-------
boundary
    :class:`ThermalBC` / :class:`SideBC`: fixed temperature, fixed heat flux or
    insulating, per side.
conduction
    :func:`solve_heat`: implicit (backward Euler), Crank-Nicolson or explicit
    conduction on the basic nodes, variable ``k`` and ``rho c``, sources,
    optional centred advection; finite volumes, exact energy balance.
sources
    :func:`shear_heating`, :func:`adiabatic_heating` (W/m^3).
transfer
    :func:`temperature_to_grid` (rho c weighted) and
    :func:`temperature_change_to_markers` (with sub-grid diffusion).
coupling
    :func:`thermal_density`, :func:`boussinesq_force`, time-step limits.
diagnostics
    :func:`nusselt` (the root-mean-square velocity is :func:`litholab.stokes.diagnostics.vrms`).

The velocity and strain rates on the basic nodes, which heat advection and the
heat sources take, are operators of the staggered grid
(:mod:`litholab.grid.operators`); the Eulerian convection solver of the
verification cases is :mod:`litholab.verify.convection`.
"""

from .boundary import SIDES, SideBC, ThermalBC
from .conduction import HeatSolution, solve_heat, stable_dt
from .coupling import boussinesq_force, combined_dt, thermal_density, thermal_dt
from .diagnostics import nusselt
from .sources import adiabatic_heating, shear_heating
from .transfer import temperature_change_to_markers, temperature_to_grid

__all__ = [
    "SIDES", "HeatSolution", "SideBC", "ThermalBC",
    "adiabatic_heating", "boussinesq_force", "combined_dt", "nusselt", "shear_heating", "solve_heat",
    "stable_dt", "temperature_change_to_markers", "temperature_to_grid", "thermal_density", "thermal_dt",
]
