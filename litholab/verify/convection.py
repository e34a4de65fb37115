"""Steady Boussinesq convection in a box with Eulerian temperature: a reference solver of verification.

The ``blankenbach_*`` cases of :mod:`litholab.verify.thermal` measure it against
Blankenbach et al. (1989) and start the marker-in-cell model from its steady
state; nothing outside verification uses it.

Non-dimensional Rayleigh-Benard convection (Blankenbach et al. 1989): unit
diffusivity, unit height, viscosity from a rheology law
(:mod:`litholab.materials.rheology`, ``eta0 = 1``), buoyancy ``Ra T`` upward. Each pseudo-time step solves Stokes
for the current temperature, then one implicit advection-diffusion step
(centred, :func:`~litholab.thermal.conduction.solve_heat` with ``velocity``)
with that velocity, until ``max|dT/dt| < tol``. The marker-in-cell loop of
:class:`litholab.model.Model` reaches the same steady state with temperature
carried by markers; this solver is its grid-only foil and is cheaper for
steady states.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from litholab.grid import StaggeredGrid
from litholab.grid.operators import basic_to_pressure, velocity_on_basic
from litholab.materials.rheology import Constant, RheologyLaw, grid_viscosity
from litholab.stokes import solve_stokes
from litholab.stokes.diagnostics import vrms
from litholab.thermal.boundary import ThermalBC
from litholab.thermal.conduction import solve_heat
from litholab.thermal.coupling import boussinesq_force
from litholab.thermal.diagnostics import nusselt
from litholab.validation import check_positive


def benchmark_bc() -> ThermalBC:
    """Blankenbach's thermal boundary conditions: T = 1 bottom, 0 top, insulating sides."""
    return ThermalBC(bottom=("temperature", 1.0), top=("temperature", 0.0))


def initial_temperature(grid: StaggeredGrid, amplitude: float = 0.1) -> np.ndarray:
    """Conductive profile with a single-cell perturbation: ``1 - y + A cos(pi x) sin(pi y)``."""
    X, Y = grid.family("basic").meshgrid()
    return 1.0 - Y + amplitude * np.cos(np.pi * X / grid.width) * np.sin(np.pi * Y)


@dataclass
class ConvectionState:
    """Steady state of :func:`steady_convection`.

    Attributes
    ----------
    temperature : ndarray
        On the basic nodes (non-dimensional).
    vx, vy : ndarray
        Staggered velocity (non-dimensional, units of kappa / height).
    nusselt, vrms : float
        Nusselt number and root-mean-square velocity.
    steps : int
        Pseudo-time steps taken.
    residual : float
        Final ``max|dT/dt|``.
    info : dict
        Anything else (last Stokes residual, ...).
    """

    temperature: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    nusselt: float
    vrms: float
    steps: int
    residual: float
    info: dict = field(default_factory=dict)


def steady_convection(grid: StaggeredGrid, rayleigh: float, viscosity: RheologyLaw | None = None, *,
                      dt: float = 5e-3, tol: float = 1e-5, max_steps: int = 2000,
                      temperature: np.ndarray | None = None, solver: str = "superlu") -> ConvectionState:
    """Time-step Boussinesq convection with Eulerian temperature to steady state.

    Parameters
    ----------
    grid : StaggeredGrid
        The box (non-dimensional; unit height for the benchmarks).
    rayleigh : float
        Rayleigh number, > 0.
    viscosity : RheologyLaw, optional
        Viscosity of temperature (default constant 1); evaluated on the basic
        nodes and, from the mean of each cell's four corners, at the cell centres.
    dt : float, optional
        Pseudo-time step (implicit, so it may exceed the Courant limit), > 0.
    tol : float, optional
        Stop when ``max|dT/dt|`` falls below it, > 0.
    max_steps : int, optional
        Raise if not converged within this many steps.
    temperature : ndarray, optional
        Initial temperature (default :func:`initial_temperature`).
    solver : str, optional
        Stokes back end.

    Returns
    -------
    ConvectionState
    """
    check_positive("dt", dt)
    check_positive("tol", tol)
    law = viscosity or Constant(eta0=1.0)
    bc = benchmark_bc()
    T = initial_temperature(grid) if temperature is None else np.array(temperature, dtype=float)
    for step in range(1, int(max_steps) + 1):
        centre = basic_to_pressure(T)
        eta_b, eta_p = grid_viscosity(law, T), grid_viscosity(law, centre)
        flow = solve_stokes(grid, eta_b, eta_p, body_force_y=boussinesq_force(grid, T, rayleigh), gravity=0.0,
                            solver=solver)
        heat = solve_heat(grid, T, dt, conductivity=1.0, rho_c=1.0, bc=bc,
                          velocity=velocity_on_basic(grid, flow.vx, flow.vy))
        T = heat.temperature
        residual = float(np.abs(heat.change).max() / dt)
        if residual < tol:
            return ConvectionState(T, flow.vx, flow.vy, nusselt(grid, T), vrms(grid, flow.vx, flow.vy), step,
                                   residual, {"stokes_relative_residual": flow.relative_residual})
    raise RuntimeError(f"steady_convection did not reach max|dT/dt| < {tol:g} in {max_steps} steps "
                       f"(last {residual:.3g}); raise max_steps or lower dt")
