"""Time stepping of Stokes flow with materials carried by markers.

One step (Gerya 2010, ch. 8): marker material properties -> grid (density on
the vy nodes, viscosity on the basic and pressure nodes with the named mean),
Stokes solve (optionally with the free-surface stabilisation for the coming
``dt``), markers and tracked interfaces advected with the marker core. The
marker Courant limit of the new velocity (:func:`litholab.markers.courant_dt`)
is reported for the caller to choose the next step.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..grid import StaggeredGrid
from ..markers import MEANS, MarkerSwarm, advect_on_grid, courant_dt, markers_to_grid
from ..surface import InterfaceChain
from ..validation import check_choice, check_finite, check_positive
from . import BoundaryConditions, StokesSolution, solve_stokes


@dataclass
class StepResult:
    """Outcome of :meth:`MarkerStokes.step`.

    Attributes
    ----------
    solution : StokesSolution
        The velocity used to move the markers.
    dt : float
        The step taken (s).
    courant_dt : float
        Marker Courant limit of ``solution`` at ``courant = 0.5`` (s).
    """

    solution: StokesSolution
    dt: float
    courant_dt: float


class MarkerStokes:
    """Stokes flow of marker-carried materials, advanced in time.

    Parameters
    ----------
    grid : StaggeredGrid
        The grid.
    swarm : MarkerSwarm
        Markers; ``swarm.material`` indexes ``density`` and ``viscosity``.
    density : sequence of float
        Density of each material id (kg/m^3).
    viscosity : sequence of float
        Viscosity of each material id (Pa s), > 0.
    gravity : float, optional
        Gravity (m/s^2), acting in -y.
    bc : BoundaryConditions, optional
        Velocity boundary conditions (default free slip).
    viscosity_mean : {"arithmetic", "geometric", "harmonic"}, optional
        Marker -> node averaging of viscosity (density is always arithmetic).
    fssa : float, optional
        Free-surface stabilisation ``theta`` (Kaus et al. 2010); None for off.
    interfaces : sequence of InterfaceChain, optional
        Interfaces (e.g. the rock surface) advected with the markers.
    scheme : str, optional
        Marker integrator (``"euler"``, ``"rk2"``, ``"rk4"``).
    solver : str, optional
        Linear-solver back end.
    """

    def __init__(self, grid: StaggeredGrid, swarm: MarkerSwarm, density: Sequence[float], viscosity: Sequence[float],
                 *, gravity: float = 9.81, bc: BoundaryConditions | None = None, viscosity_mean: str = "geometric",
                 fssa: float | None = None, interfaces: Sequence[InterfaceChain] = (), scheme: str = "rk4",
                 solver: str = "auto"):
        self.grid, self.swarm = grid, swarm
        self.density = check_finite("density", np.atleast_1d(density), "kg/m^3")
        self.viscosity = check_positive("viscosity", np.atleast_1d(viscosity), "Pa s")
        if self.density.shape != self.viscosity.shape:
            raise ValueError(f"density and viscosity need one value per material, got {self.density.size} "
                             f"and {self.viscosity.size}")
        if swarm.material.size and swarm.material.max() >= self.density.size:
            raise ValueError(f"marker material ids must be < {self.density.size} (materials given), got "
                             f"{int(swarm.material.max())}")
        self.gravity = float(check_positive("gravity", gravity, "m/s^2", allow_zero=True))
        self.bc = bc or BoundaryConditions()
        self.viscosity_mean = check_choice("viscosity_mean", viscosity_mean, MEANS)
        self.fssa = fssa
        self.interfaces = list(interfaces)
        self.scheme = scheme
        self.solver = solver
        self.time = 0.0

    def grid_fields(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(eta_basic, eta_pressure, density_vy)`` averaged from the markers."""
        s, g = self.swarm, self.grid
        eta = self.viscosity[s.material]
        eb = markers_to_grid(g, "basic", s.x, s.y, eta, mean=self.viscosity_mean)[0]
        ep = markers_to_grid(g, "pressure", s.x, s.y, eta, mean=self.viscosity_mean)[0]
        rho = markers_to_grid(g, "vy", s.x, s.y, self.density[s.material])[0]
        return eb, ep, rho

    def solve(self, dt: float | None = None) -> StokesSolution:
        """Solve for the velocity of the current marker configuration."""
        eb, ep, rho = self.grid_fields()
        return solve_stokes(self.grid, eb, ep, density_vy=rho, gravity=self.gravity, bc=self.bc, solver=self.solver,
                            fssa=self.fssa, dt=dt if self.fssa is not None else None)

    def step(self, dt: float) -> StepResult:
        """Advance one step of ``dt`` (s).

        Raises
        ------
        ValueError
            If ``dt`` moves markers more than one cell (the marker core's
            Courant check): shorten the step to ``courant_dt``.
        """
        check_positive("dt", dt, "s")
        sol = self.solve(dt)
        return self._move(sol, dt)

    def advance(self, duration: float, *, courant: float = 0.5, max_dt: float | None = None) -> list[StepResult]:
        """Advance by ``duration`` (s) in steps limited by the marker Courant number.

        Each step solves with the stabilisation set for the previous step's
        length (a longer ``theta dt`` only damps more), then moves the markers
        by ``dt = min(courant_dt, max_dt, time left)``, so that ``duration``
        is honoured exactly.

        Parameters
        ----------
        duration : float
            Time to advance (s), > 0.
        courant : float, optional
            Largest marker displacement per step, in cells, in (0, 1].
        max_dt : float, optional
            Upper bound of a step (s).

        Returns
        -------
        list of StepResult
        """
        check_positive("duration", duration, "s")
        if not 0.0 < float(courant) <= 1.0:
            raise ValueError(f"courant must be in (0, 1] (cells per step), got {courant!r}")
        end = self.time + duration
        guess = duration if max_dt is None else min(duration, float(check_positive("max_dt", max_dt, "s")))
        results = []
        while end - self.time > 1e-12 * duration:
            sol = self.solve(guess)
            dt = min(courant_dt(self.grid, sol.vx, sol.vy, courant=courant), end - self.time)
            if max_dt is not None:
                dt = min(dt, max_dt)
            results.append(self._move(sol, dt))
            guess = dt
        return results

    def _move(self, sol: StokesSolution, dt: float) -> StepResult:
        g = self.grid
        x, y = advect_on_grid(g, sol.vx, sol.vy, self.swarm.x, self.swarm.y, dt, scheme=self.scheme)
        self.swarm.x, self.swarm.y = x, y
        self.swarm.keep(g.contains(x, y))
        for chain in self.interfaces:
            chain.advect(g, sol.vx, sol.vy, dt, scheme=self.scheme)
        self.time += dt
        return StepResult(sol, dt, courant_dt(g, sol.vx, sol.vy, courant=0.5))
