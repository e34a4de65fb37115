"""The heat process: temperature on markers, conduction on the grid.

:class:`Thermal` works in two calls of one step:

1. :meth:`Thermal.to_grid` -- marker temperature (weighted by ``rho c``) and
   thermal properties onto the basic nodes, returned as a :class:`ThermalGrid`;
2. :meth:`Thermal.step` -- the grid solve over the step, returned as a
   :class:`~litholab.model.state.HeatChange` (the grid change and the marker
   change derived from it with sub-grid diffusion).

The model stores the grid fields and applies both changes.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from ..grid.operators import velocity_on_basic
from ..linalg import SolverWorkspace
from ..markers import markers_to_grid
from ..registry import check_name
from ..thermal.boundary import ThermalBC
from ..thermal.conduction import node_volumes, solve_heat, stable_dt
from ..thermal.coupling import thermal_dt
from ..thermal.sources import adiabatic_heating, shear_heating
from ..thermal.transfer import temperature_change_to_markers, temperature_to_grid
from ..validation import check_positive
from .state import FlowSolution, HeatChange, ModelState
from .surface_load import surface_conductivity, surface_heat_content


@dataclass
class ThermalGrid:
    """Markers -> grid of the heat process: what :meth:`Thermal.step` starts from.

    Attributes
    ----------
    fields : dict
        ``"temperature"`` (K), ``"rho_c"`` (J/m^3/K), ``"conductivity"`` (W/m/K)
        and, when radiogenic heating is on, ``"heat_production"`` (W/m^3), on the basic nodes.
    marker_rho_c, marker_conductivity : ndarray
        The markers' ``rho c`` and conductivity (for the change back to markers).
    """

    fields: dict
    marker_rho_c: np.ndarray
    marker_conductivity: np.ndarray


@dataclass
class Thermal:
    """Heat on markers and the grid.

    Parameters
    ----------
    bc : ThermalBC, optional
        Thermal boundary conditions (default insulating).
    scheme : str, optional
        Theta scheme (family ``thermal_scheme``): ``"implicit"`` (default),
        ``"crank-nicolson"`` or ``"explicit"``.
    subgrid : float, optional
        Sub-grid diffusion relaxation coefficient ``d`` (default 1; 0 = off).
    radiogenic : bool, optional
        Include the materials' ``heat_production`` (default True).
    shear_heating, adiabatic_heating : bool, optional
        Include viscous dissipation / adiabatic heating (need a Stokes flow).
    max_dt_fraction : float, optional
        Thermal step limit ``fraction * min(dx, dy)^2 / kappa_max``; None = no limit
        (the explicit scheme always keeps its stability limit).
    gravity : float, optional
        Gravity (m/s^2) of the adiabatic term.
    solver : str or SolverWorkspace, optional
        Linear-solver back end of the heat solve (``"auto"`` or a ``linear_solver`` member),
        or a :class:`~litholab.linalg.SolverWorkspace` to share. ``"auto"``
        solves a diagonally dominant step by FGMRES on its diagonal first
        (:func:`~litholab.thermal.conduction.solve_heat`), directly otherwise.
    reuse_solver : bool, optional
        Keep the heat solve's direct-solver state between the steps of a run
        (default True): a :class:`~litholab.linalg.SolverWorkspace` owned by
        this process iterates first with the last factorisation as the
        preconditioner and the last temperature as the initial guess, then
        refactorises on the kept symbolic analysis; every solve still reaches
        the heat solve's residual.
    surface_heat : str, optional
        A member of the family ``surface_load`` (:mod:`litholab.model.surface_load`):
        ``"markers"`` (default) the basic nodes' ``rho c`` and temperature
        are the markers' means around them; ``"chain"`` the nodes the model's
        surface chain cuts mix the rock and the air markers' ``rho c``, heat
        content and conductivity by the chain's fraction below them, the
        others take only the markers of their own side (needs the model's
        surface process).
    """

    bc: ThermalBC = field(default_factory=ThermalBC)
    scheme: str = "implicit"
    subgrid: float = 1.0
    radiogenic: bool = True
    shear_heating: bool = False
    adiabatic_heating: bool = False
    max_dt_fraction: float | None = None
    gravity: float = 9.81
    solver: object = "auto"
    surface_heat: str = "markers"
    reuse_solver: bool = True
    _workspace: object = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self):
        check_name("thermal_scheme", self.scheme, "thermal scheme")
        check_name("surface_load", self.surface_heat, "surface_heat")
        check_positive("subgrid", self.subgrid, allow_zero=True)
        if self.max_dt_fraction is not None:
            check_positive("max_dt_fraction", self.max_dt_fraction)

    def to_grid(self, state: ModelState) -> ThermalGrid:
        """Markers -> basic nodes: temperature (weighted by rho c) and the thermal properties.

        The markers' ``rho c``, conductivity and heat production are
        :meth:`~litholab.model.ModelState.marker_values` (with a composition,
        arithmetic means by the fractions).
        """
        grid, swarm, mats = state.grid, state.markers, state.materials
        rho_c = state.marker_values(mats.values("density") * mats.values("heat_capacity"))
        k = state.marker_values("thermal_conductivity")
        if self.surface_heat == "chain":  # the cells the surface chain cuts (litholab.model.surface_load)
            node_rho_c, T0 = surface_heat_content(state, swarm["temperature"])
        else:
            T0 = temperature_to_grid(grid, swarm.x, swarm.y, swarm["temperature"], rho_c)
            node_rho_c, _ = markers_to_grid(grid, "basic", swarm.x, swarm.y, rho_c)
        if self.subgrid > 0:  # markers relax towards imposed boundary temperatures (litholab.thermal.transfer)
            fixed, values = self.bc.fixed_nodes(grid)
            T0 = np.where(fixed, values, T0)
        fields = {"temperature": T0}
        fields["rho_c"] = node_rho_c
        if self.surface_heat == "chain":
            fields["conductivity"] = surface_conductivity(state)
        else:
            fields["conductivity"], _ = markers_to_grid(grid, "basic", swarm.x, swarm.y, k)
        if self.radiogenic:
            fields["heat_production"], _ = markers_to_grid(grid, "basic", swarm.x, swarm.y,
                                                           state.marker_values("heat_production"))
        return ThermalGrid(fields, rho_c, k)

    def limit(self, state: ModelState, start: ThermalGrid) -> float:
        """The thermal time-step limit (s); inf when none applies."""
        f = start.fields
        limits = [np.inf]
        if self.scheme == "explicit":
            limits.append(stable_dt(state.grid, f["conductivity"], f["rho_c"]))
        if self.max_dt_fraction is not None:
            kappa = float(np.max(f["conductivity"] / f["rho_c"]))
            limits.append(thermal_dt(state.grid, kappa, fraction=self.max_dt_fraction))
        return float(min(limits))

    def sources(self, state: ModelState, start: ThermalGrid, flow: FlowSolution | None) -> np.ndarray | float:
        """Sum of the heat sources on the basic nodes (W/m^3)."""
        grid, f = state.grid, start.fields
        H = f["heat_production"].copy() if self.radiogenic else 0.0
        if self.shear_heating or self.adiabatic_heating:
            if flow is None or "viscosity_basic" not in flow.fields:
                raise ValueError("shear_heating and adiabatic_heating need a Stokes flow (viscosity and velocity)")
        if self.shear_heating:
            H = H + shear_heating(grid, flow.vx, flow.vy, flow.fields["viscosity_basic"],
                                  flow.fields["viscosity_pressure"])
        if self.adiabatic_heating:
            swarm = state.markers
            rho, _ = markers_to_grid(grid, "basic", swarm.x, swarm.y, state.marker_values("density"))
            alpha, _ = markers_to_grid(grid, "basic", swarm.x, swarm.y, state.marker_values("thermal_expansion"))
            _, vy_b = velocity_on_basic(grid, flow.vx, flow.vy)
            H = H + adiabatic_heating(f["temperature"], alpha, rho, vy_b, self.gravity)
        return H

    def step(self, state: ModelState, start: ThermalGrid, flow: FlowSolution | None, dt: float) -> HeatChange:
        """Solve on the grid over ``dt`` (s); return the grid and marker temperature changes (K).

        The grid change is ``T1 - T0`` on the basic nodes; the marker change
        is the one :func:`~litholab.thermal.transfer.temperature_change_to_markers`
        derives from it (with sub-grid diffusion); ``boundary_heat_flow`` is
        the markers' direct exchange with the fixed-temperature nodes, the
        nodal exchange times the node's ``rho c`` and control volume over ``dt``.
        """
        grid, swarm, f = state.grid, state.markers, start.fields
        T0 = f["temperature"]
        t0 = time.perf_counter()
        solver = self.solver
        if isinstance(solver, str) and self.reuse_solver:
            if self._workspace is None:
                self._workspace = SolverWorkspace(solver)
            solver = self._workspace
        heat = solve_heat(grid, T0, dt, conductivity=f["conductivity"], rho_c=f["rho_c"],
                          heat_production=self.sources(state, start, flow), bc=self.bc, scheme=self.scheme,
                          solver=solver)
        solve_s = time.perf_counter() - t0
        fixed = self.bc.fixed_nodes(grid)[0]
        dT_m, taken = temperature_change_to_markers(
            grid, swarm.x, swarm.y, swarm["temperature"], start.marker_rho_c,
            start.marker_conductivity / start.marker_rho_c, grid_before=T0, grid_change=heat.change, dt=dt,
            subgrid=self.subgrid, fixed=fixed, exchange=True)
        boundary_flow = f["rho_c"] * node_volumes(grid) * taken / dt if fixed.any() else None
        return HeatChange(heat.change, dT_m, solve_s, boundary_heat_flow=boundary_flow)
