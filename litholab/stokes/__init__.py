"""2D incompressible Stokes flow on the staggered grid (Gerya 2010, ch. 7-8).

The public entry point is :func:`solve_stokes`::

    sol = solve_stokes(grid, eta_basic, eta_pressure, density_vy=rho_vy, gravity=9.81,
                       bc=BoundaryConditions.free_slip(), solver="auto")
    sol.vx, sol.vy, sol.pressure, sol.relative_residual

Gravity acts in -y (``y`` is upward). Viscosity lives on two node families:
shear viscosity at the basic nodes, normal viscosity at the cell centres.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from ..grid import StaggeredGrid
from ..linalg import (
    SaddlePoint,
    SolverError,
    SolverWorkspace,
    backends,
    pardiso_available,
    resolve_backend,
    solve_linear,
)
from ..validation import check_finite, check_positive, check_shape
from .assembly import Layout, assemble, pressure_scale
from .boundary import BoundaryConditions, Side, flexural_rigidity, lithostatic_traction, resolve
from .diagnostics import vrms


@dataclass
class StokesSolution:
    """Velocity and pressure from :func:`solve_stokes`.

    Attributes
    ----------
    vx : ndarray (ny, nx + 1)
        x-velocity on the vx nodes (m/s).
    vy : ndarray (ny + 1, nx)
        y-velocity on the vy nodes (m/s), positive upward.
    pressure : ndarray (ny, nx)
        Pressure at the cell centres (Pa).
    relative_residual : float
        Relative residual of the row-equilibrated linear system.
    info : dict
        ``backend``, ``iterations`` (Krylov), ``refinements`` (iterations
        after the first), ``setup`` (``"new"``, ``"refactorised"``,
        ``"reused"``, ... see :class:`~litholab.linalg.LinearSolveInfo`),
        ``kcont`` (pressure scale, Pa s/m), ``unknowns``, ``nonzeros``,
        ``assembly_s``, ``factorise_s``, ``solve_s``, ``total_s`` (s),
        ``residual_history``, ``fallback`` and ``dropped`` (back ends a
        workspace dropped after a failure, with the reason).
    """

    vx: np.ndarray
    vy: np.ndarray
    pressure: np.ndarray
    relative_residual: float
    info: dict = field(default_factory=dict)


def saddle_point(grid: StaggeredGrid, layout: Layout) -> SaddlePoint:
    """The block structure of the Stokes system, with the rigid-body modes as near-null space.

    The three modes are the translations along x and y and the rotation about
    the box centre, sampled on the vx and vy nodes (unknown order of
    :class:`~litholab.stokes.assembly.Layout`), normalised to 1 at most.

    Examples
    --------
    >>> g = StaggeredGrid(4, 3, width=2.0, height=1.0)
    >>> sp_ = saddle_point(g, Layout(4, 3))
    >>> sp_.n_velocity, sp_.near_nullspace.shape
    (31, (31, 3))
    """
    xx, yx = grid.family("vx").meshgrid()
    xy, yy = grid.family("vy").meshgrid()
    nv = layout.n_vx + layout.n_vy
    modes = np.zeros((nv, 3))
    modes[:layout.n_vx, 0] = 1.0
    modes[layout.n_vx:, 1] = 1.0
    half = 0.5 * max(grid.width, grid.height)
    modes[:layout.n_vx, 2] = -(yx.ravel() - 0.5 * grid.height) / half
    modes[layout.n_vx:, 2] = (xy.ravel() - 0.5 * grid.width) / half
    return SaddlePoint(nv, modes)


def _field(name, value, shape, units, *, positive=False):
    arr = check_shape(name, value, shape)
    return check_positive(name, arr, units) if positive else check_finite(name, arr, units)


def _wall_drag(wall_drag, bc: BoundaryConditions, nx: int, ny: int) -> dict:
    """Check ``wall_drag`` against ``bc``'s friction sides (see :func:`solve_stokes`)."""
    wall_drag = {} if wall_drag is None else wall_drag
    if not isinstance(wall_drag, dict):
        raise TypeError(f"wall_drag must be a dict {{side: drag (Pa s/m)}}, got {type(wall_drag).__name__}")
    sides = bc.friction_sides
    extra, missing = sorted(set(wall_drag) - set(sides)), [s for s in sides if s not in wall_drag]
    if extra:
        raise ValueError(f"wall_drag has {', '.join(map(repr, extra))}, which bc does not make a friction side "
                         f"(its friction sides: {', '.join(map(repr, sides)) or 'none'})")
    if missing:
        raise ValueError(f"bc's friction side(s) {', '.join(map(repr, missing))} need wall_drag (Pa s/m, from "
                         "litholab.stokes.friction.friction_drag of an iterate); StokesFlow iterates it")
    n = {"bottom": nx + 1, "top": nx + 1, "left": ny + 1, "right": ny + 1}
    return {s: check_positive(f"wall_drag[{s!r}]", check_shape(f"wall_drag[{s!r}]", wall_drag[s], (n[s],)),
                              "Pa s/m", allow_zero=True) for s in sides}


def _forces(grid: StaggeredGrid, g: float, body_force_x, body_force_y, density_vy):
    """``(fx, fy, rho)``: the force density on the vx and vy nodes (N/m^3, gravity on ``density_vy`` included)."""
    nx, ny = grid.nx, grid.ny
    fx = np.zeros((ny, nx + 1)) if body_force_x is None else _field("body_force_x", body_force_x, (ny, nx + 1), "N/m^3")
    fy = np.zeros((ny + 1, nx)) if body_force_y is None else _field("body_force_y", body_force_y, (ny + 1, nx), "N/m^3")
    rho = None
    if density_vy is not None:
        rho = _field("density_vy", density_vy, (ny + 1, nx), "kg/m^3")
        fy = fy - rho * g
    return fx, fy, rho


def _stabilisation(grid: StaggeredGrid, fssa, dt, rho, g: float):
    """The free-surface stabilisation's ``theta dt g grad(rho)`` (Kaus et al. 2010), or ``(None, None)`` without it."""
    if fssa is None:
        if dt is not None:
            check_positive("dt", dt, "s")
        return None, None
    theta = float(check_finite("fssa", fssa))
    if not 0.0 < theta <= 1.0:
        raise ValueError(f"fssa (theta) must be in (0, 1], got {fssa!r}")
    if dt is None or rho is None:
        raise ValueError(f"fssa needs dt (s) and density_vy, got dt={dt!r} and "
                         f"density_vy={'None' if rho is None else 'array'}")
    check_positive("dt", dt, "s")
    gy, gx = np.gradient(rho, grid.dy, grid.dx)
    return theta * dt * g * gx, theta * dt * g * gy


def _check_grid(grid) -> None:
    if not isinstance(grid, StaggeredGrid):
        raise TypeError(f"grid must be a StaggeredGrid, got {type(grid).__name__}")


def _checked_conditions(bc) -> BoundaryConditions:
    """``bc``, or free slip on every side with zero mean pressure when it is None."""
    bc = BoundaryConditions() if bc is None else bc
    if not isinstance(bc, BoundaryConditions):
        raise TypeError(f"bc must be a BoundaryConditions, got {type(bc).__name__}")
    return bc


def _unknowns(layout, x, bv, bc: BoundaryConditions, kcont: float):
    """``(vx, vy, P)`` of the solution vector: velocities (m/s) with their prescribed sides, pressure (Pa) fixed."""
    vx, vy, p = layout.split(x)
    # the prescribed normal velocities are known exactly: no round-off from the factorisation
    vx[:, 0], vx[:, -1] = bv.vx_left, bv.vx_right
    if not bc.bottom.is_open:
        vy[0, :] = bv.vy_bottom
    if not bc.top.is_open:
        vy[-1, :] = bv.vy_top
    p = p * kcont
    if bc.pressure == "mean" and not bc.open_sides:
        p += bc.pressure_value - p.mean()
    return vx, vy, p


def _winkler(winkler_deflection, bc: BoundaryConditions, nx: int, dt) -> dict:
    """Check ``winkler_deflection`` against ``bc``'s Winkler sides (see :func:`solve_stokes`)."""
    sides = tuple(s for s in bc.open_sides if getattr(bc, s).normal == "winkler")
    deflection = {} if winkler_deflection is None else winkler_deflection
    if not isinstance(deflection, dict):
        raise TypeError(f"winkler_deflection must be a dict {{side: deflection (m)}}, got {type(deflection).__name__}")
    extra = sorted(set(deflection) - set(sides))
    if extra:
        raise ValueError(f"winkler_deflection has {', '.join(map(repr, extra))}, which bc does not make a winkler "
                         f"side (its winkler sides: {', '.join(map(repr, sides)) or 'none'})")
    if sides and dt is None:
        raise ValueError(f"bc's winkler side(s) {', '.join(map(repr, sides))} need dt (s): their restoring stress "
                         "is implicit in the coming step")
    return {s: check_finite(f"winkler_deflection[{s!r}]", check_shape(f"winkler_deflection[{s!r}]", w, (nx,)), "m")
            for s, w in deflection.items()}


def solve_stokes(grid: StaggeredGrid, eta_basic, eta_pressure, *, density_vy=None, gravity: float = 9.81,
                 body_force_x=None, body_force_y=None, bc: BoundaryConditions | None = None,
                 solver: str | SolverWorkspace = "auto", rtol: float = 1e-10, fssa: float | None = None,
                 dt: float | None = None, wall_drag: dict | None = None,
                 winkler_deflection: dict | None = None) -> StokesSolution:
    """Solve incompressible Stokes flow with variable viscosity.

    ``div(2 eta D(v)) - grad P + f = 0``, ``div v = 0`` with
    ``f = (body_force_x, body_force_y - density_vy * gravity)``.

    Parameters
    ----------
    grid : StaggeredGrid
        The grid (y upward).
    eta_basic : array_like (ny + 1, nx + 1)
        Shear viscosity at the basic nodes (Pa s), > 0.
    eta_pressure : array_like (ny, nx)
        Normal viscosity at the cell centres (Pa s), > 0.
    density_vy : array_like (ny + 1, nx), optional
        Density on the vy nodes (kg/m^3); gravity acts on it.
    gravity : float, optional
        Magnitude of gravity (m/s^2), acting in -y; >= 0.
    body_force_x : array_like (ny, nx + 1), optional
        Extra force density on the vx nodes (N/m^3).
    body_force_y : array_like (ny + 1, nx), optional
        Extra force density on the vy nodes (N/m^3), positive upward (e.g.
        ``Ra * T`` for non-dimensional Boussinesq convection with gravity 0).
    bc : BoundaryConditions, optional
        Boundary conditions; default free slip on all sides, zero mean pressure.
    solver : str or SolverWorkspace, optional
        Linear-solver back end (:func:`litholab.linalg.solve_linear`):
        ``"auto"`` (by size: SuperLU or pardiso), ``"superlu"``,
        ``"pardiso"``, ``"amg"`` (Krylov with a multigrid block
        preconditioner); or a :class:`~litholab.linalg.SolverWorkspace` kept
        by the caller across the steps of a run, which reuses the symbolic
        analysis, the previous factorisation (or AMG hierarchy) and solution.
    rtol : float, optional
        Required relative residual of the (row-equilibrated) linear system.
    fssa : float, optional
        Free-surface stabilisation factor ``theta`` (Kaus et al. 2010), in
        (0, 1]; needs ``density_vy`` and ``dt``. None (default) switches it off.
    dt : float, optional
        The coming step (s), > 0: for ``fssa`` and a Winkler side's implicit restoring stress.
    wall_drag : dict, optional
        ``{side: beta}`` for every friction side of ``bc`` (and no other):
        the drag coefficient (Pa s/m, >= 0) on the side's tangential nodes
        (``nx + 1`` on bottom/top, ``ny + 1`` on left/right), from
        :func:`litholab.stokes.friction.friction_drag` of an iterate; Picard
        iterations (:class:`litholab.model.StokesFlow`) make the friction hold.
    winkler_deflection : dict, optional
        ``{side: w}``: a Winkler side's outward deflection so far (m, ``nx``
        values; zero where left out); its stress is ``t0 + k (w + v_out dt)``.

    Returns
    -------
    StokesSolution

    Raises
    ------
    ValueError
        For wrong shapes, non-positive or non-finite viscosity, non-finite
        density or forces, unbalanced boundary inflow/outflow, an unknown
        solver name, or an ``fssa`` without ``dt``/``density_vy``.
    SolverError
        If the linear solve fails or stays above ``rtol``.

    Examples
    --------
    Constant viscosity, no forces, a top wall moving at 1 m/s over a fixed
    bottom, the same linear profile flowing in and out through the sides
    (Couette flow): the velocity is linear in y everywhere.

    >>> g = StaggeredGrid(4, 4, width=1.0, height=1.0)
    >>> side = Side("free_slip", normal_velocity=g.y_centres)
    >>> bc = BoundaryConditions(side, side, "no_slip", Side("no_slip", tangential_velocity=1.0))
    >>> s = solve_stokes(g, np.ones((5, 5)), np.ones((4, 4)), bc=bc, solver="superlu")
    >>> np.allclose(s.vx, g.y_centres[:, None] * np.ones((1, 5)))
    True
    """
    t0 = time.perf_counter()
    resolve_backend(solver)
    system = assemble_stokes(grid, eta_basic, eta_pressure, density_vy=density_vy, gravity=gravity,
                             body_force_x=body_force_x, body_force_y=body_force_y, bc=bc, fssa=fssa, dt=dt,
                             wall_drag=wall_drag, winkler_deflection=winkler_deflection)
    t1 = time.perf_counter()
    x, lin = solve_linear(system.matrix, system.rhs, solver=solver, rtol=rtol,
                          structure=saddle_point(grid, system.layout))
    vx, vy, p = system.unknowns(x)
    return StokesSolution(vx, vy, p, lin.relative_residual,
                          _solve_info(lin, system.kcont, system.layout, system.matrix, t1 - t0,
                                      time.perf_counter() - t0))


@dataclass
class StokesSystem:
    """The assembled Stokes system of one viscosity field, from :func:`assemble_stokes`.

    Attributes
    ----------
    matrix : scipy.sparse.csr_matrix
        The system (momentum rows in N/m^3 per unit of the unknowns, continuity rows scaled by ``kcont``).
    rhs : ndarray
        Its right-hand side (N/m^3).
    layout : Layout
        Numbering of the unknowns: vx and vy (m/s), then the scaled pressure ``P / kcont``.
    kcont : float
        Pressure scale (Pa s/m).
    bc : BoundaryConditions
        The conditions it was assembled with.
    values : BoundaryValues
        Their values on this grid.
    """

    matrix: object
    rhs: np.ndarray
    layout: Layout
    kcont: float
    bc: BoundaryConditions
    values: object

    def unknowns(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(vx, vy, P)`` of a vector of unknowns: m/s with the prescribed normal velocities set exactly, Pa."""
        vx, vy, p = _unknowns(self.layout, np.asarray(x, dtype=float).copy(), self.values, self.bc, self.kcont)
        return vx, vy, p

    def vector(self, vx: np.ndarray, vy: np.ndarray, pressure: np.ndarray) -> np.ndarray:
        """The vector of unknowns of ``(vx, vy, P)`` (m/s, m/s, Pa): the inverse of :meth:`unknowns`.

        In a closed box the pressure is shifted so that the row fixing its
        constant (``pressure_cell`` at ``pressure_value``) holds, as in the solved vector.
        """
        p = np.array(pressure, dtype=float)
        if not self.bc.open_sides:
            iy, ix = self.bc.pressure_cell
            p += self.bc.pressure_value - p[iy, ix]
        return np.concatenate([np.ravel(vx), np.ravel(vy), np.ravel(p) / self.kcont])

    def residual(self, x: np.ndarray) -> np.ndarray:
        """``matrix @ x - rhs`` (N/m^3): zero for the solution of this system."""
        return self.matrix @ x - self.rhs


def assemble_stokes(grid: StaggeredGrid, eta_basic, eta_pressure, *, density_vy=None, gravity: float = 9.81,
                    body_force_x=None, body_force_y=None, bc: BoundaryConditions | None = None,
                    fssa: float | None = None, dt: float | None = None, wall_drag: dict | None = None,
                    winkler_deflection: dict | None = None, kcont: float | None = None) -> StokesSystem:
    """Check the inputs of a Stokes solve and assemble its system (parameters as :func:`solve_stokes`).

    Parameters
    ----------
    kcont : float, optional
        Pressure scale (Pa s/m); default Gerya's ``2 eta_min / (dx + dy)``
        of this viscosity. A nonlinear solver keeps the first one, so that
        the unknowns of its iterates share one scale.

    Returns
    -------
    StokesSystem

    Examples
    --------
    >>> g = StaggeredGrid(4, 3, width=2.0, height=1.0)
    >>> s = assemble_stokes(g, np.ones((4, 5)), np.ones((3, 4)), density_vy=np.ones((4, 4)), gravity=1.0)
    >>> s.matrix.shape, round(s.kcont, 12)  # 2 eta_min / (dx + dy), dx = 1/2, dy = 1/3
    ((43, 43), 2.4)
    """
    _check_grid(grid)
    nx, ny = grid.nx, grid.ny
    eta_b = _field("eta_basic", eta_basic, (ny + 1, nx + 1), "Pa s", positive=True)
    eta_p = _field("eta_pressure", eta_pressure, (ny, nx), "Pa s", positive=True)
    g = float(check_positive("gravity", gravity, "m/s^2", allow_zero=True))
    fx, fy, rho = _forces(grid, g, body_force_x, body_force_y, density_vy)
    bc = _checked_conditions(bc)
    bv = resolve(bc, grid)
    drag, (drho_dx, drho_dy) = _wall_drag(wall_drag, bc, nx, ny), _stabilisation(grid, fssa, dt, rho, g)
    deflection = _winkler(winkler_deflection, bc, nx, dt)
    if kcont is None:
        kcont = pressure_scale(grid, float(min(eta_b.min(), eta_p.min())))
    matrix, rhs, layout = assemble(grid, eta_b, eta_p, fx, fy, bv, kcont=kcont, pressure_cell=bc.pressure_cell,
                                   pressure_value=bc.pressure_value, fssa_drho_dx=drho_dx, fssa_drho_dy=drho_dy,
                                   wall_drag=drag, winkler_deflection=deflection, dt=dt)
    return StokesSystem(matrix, rhs, layout, float(kcont), bc, bv)


def _solve_info(lin, kcont: float, layout: Layout, matrix, assembly_s: float, total_s: float) -> dict:
    """:attr:`StokesSolution.info` of one solve (the keys its docstring lists)."""
    return dict(backend=lin.backend, refinements=lin.refinements, iterations=lin.iterations, setup=lin.setup,
                kcont=kcont, unknowns=layout.size, nonzeros=int(matrix.nnz), assembly_s=assembly_s,
                factorise_s=lin.factorise_s, solve_s=lin.solve_s, total_s=total_s,
                residual_history=lin.history, fallback=lin.fallback, dropped=lin.dropped)


__all__ = [
    "backends", "BoundaryConditions", "Layout", "Side", "SolverError", "SolverWorkspace", "StokesSolution",
    "StokesSystem", "assemble_stokes", "flexural_rigidity", "lithostatic_traction", "pardiso_available",
    "saddle_point", "solve_stokes", "vrms",
]
