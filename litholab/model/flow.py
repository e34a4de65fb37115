"""Flow processes: the velocity of the coming step as a :class:`FlowSolution`.

* :class:`StokesFlow`: Stokes flow from the markers' density and viscosity
  (each material's rheology law, :mod:`litholab.materials.rheology`), with the
  optional free-surface stabilisation, or the non-dimensional Boussinesq mode.
* :class:`PrescribedFlow`: a given staggered velocity field (kinematic models).

A flow process implements ``solve(state, dt, temperature=None) -> FlowSolution``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np

from ..grid.operators import pressure_to_basic, strain_rates
from ..linalg import KeptPreconditioner, SolverWorkspace
from ..markers import grid_to_markers, markers_to_grid
from ..registry import check_name, choose, names, register
from ..stokes import BoundaryConditions, assemble_stokes, lithostatic_traction, saddle_point, solve_stokes
from ..stokes.friction import friction_drag, lithostatic_pressure, relaxed_drag
from ..thermal.coupling import boussinesq_force, thermal_density
from ..validation import check_count, check_finite, check_positive, check_shape
from .anderson import AndersonMixer
from .newton import newton_krylov
from .state import FlowSolution, ModelState
from .surface_load import surface_load_density

#: Marker -> node stencils of the viscosity averaging (family ``viscosity_stencil``).
VISCOSITY_STENCILS = names("viscosity_stencil")


def strain_rate_invariant(grid, vx, vy) -> np.ndarray:
    """Second invariant of the deviatoric strain rate on the basic nodes (1/s).

    ``eps_II = sqrt(exx^2 / 2 + eyy^2 / 2 + exy^2)``, with the normal rates
    carried from the cell centres to the basic nodes (mean of the adjacent cells).
    """
    exx, eyy, exy = strain_rates(grid, vx, vy)
    return np.sqrt(0.5 * pressure_to_basic(grid, exx) ** 2 + 0.5 * pressure_to_basic(grid, eyy) ** 2 + exy**2)


def rheology_inputs(state: ModelState, needs, temperature, fields=None) -> dict[str, np.ndarray]:
    """Per-marker arrays of the state the materials' laws ``needs``.

    Temperature is the markers' (needs a heat process); pressure and the
    strain-rate invariant are interpolated from ``fields`` (``"pressure"``,
    ``"vx"``, ``"vy"``; default the last flow solution in ``state.fields``,
    zero before the first); accumulated strain is the marker property of that name.
    """
    sw, grid = state.markers, state.grid
    f = state.fields if fields is None else fields
    out = {}
    if "temperature" in needs:
        if temperature is None:
            raise ValueError("a material's rheology law needs temperature: add a Thermal process (marker "
                             "property 'temperature', K)")
        out["temperature"] = temperature
    if "pressure" in needs:
        out["pressure"] = (grid_to_markers(grid, "pressure", f["pressure"], sw.x, sw.y) if "pressure" in f
                           else np.zeros(len(sw)))
    if "strain_rate_ii" in needs:
        out["strain_rate_ii"] = (grid_to_markers(grid, "basic", strain_rate_invariant(grid, f["vx"], f["vy"]),
                                                 sw.x, sw.y) if "vx" in f else np.zeros(len(sw)))
    if "accumulated_strain" in needs:
        if "accumulated_strain" not in sw.properties:
            raise ValueError("a material's rheology law needs accumulated strain: add the AccumulatedStrain "
                             "marker update (marker property 'accumulated_strain')")
        out["accumulated_strain"] = sw["accumulated_strain"]
    return out


@dataclass
class StokesFlow:
    """Stokes flow from the markers' density and viscosity.

    Parameters
    ----------
    bc : BoundaryConditions, optional
        Velocity boundary conditions (default free slip everywhere).
    gravity : float, optional
        Gravity (m/s^2), acting in -y. Ignored in the Boussinesq mode.
    viscosity_mean : str, optional
        Marker -> node averaging of viscosity (family ``marker_mean``:
        ``"arithmetic"``, ``"geometric"``, ``"harmonic"``).
    viscosity_stencil : {"bilinear", "local"}, optional
        Which markers a node averages: ``"bilinear"`` (default) the markers of
        the four cells around it with bilinear weights; ``"local"`` only the
        markers nearest to it (one-cell averaging), which keeps a sharp
        viscosity jump sharper on the nodes.
    rayleigh : float, optional
        Boussinesq mode: the non-dimensional buoyancy ``Ra T`` drives the flow
        (gravity 0, density unused); the temperature is the grid's.
    reference_temperature : float, optional
        ``T0`` of thermal expansion ``rho0 (1 - alpha (T - T0))`` (K).
    solver : str or SolverWorkspace, optional
        Linear-solver back end (``"auto"`` or a ``linear_solver`` member), or
        a :class:`litholab.linalg.SolverWorkspace` to share.
    reuse_solver : bool, optional
        Keep the solver state between the steps of a run (default True): a
        :class:`~litholab.linalg.SolverWorkspace` owned by this process reuses
        the symbolic analysis, the last factorisation as a preconditioner and
        the last solution as the initial guess while the pattern is unchanged;
        every solve still reaches the requested residual.
    nonlinear_tolerance : float, optional
        Picard iterations (opt-in) when a material's law needs
        ``strain_rate_ii`` or ``pressure``: the viscosity is re-evaluated on
        the markers from the current iterate's strain-rate invariant and
        pressure and Stokes re-solved until the relative change of the
        velocity, ``||v_k - v_(k-1)||_2 / ||v_k||_2`` over all vx and vy nodes,
        is at most this tolerance. The first iterate's viscosity comes from
        the previous step's solution (a resting state before the first). None
        (default): one solve per step with the previous step's state.
        The rule for choosing it: the nonlinear error the iterations leave
        should be at most a tenth of the velocity's discretisation error at
        the run's resolution (first order in the cell size where viscosity
        jumps or yields). A linearly converging iteration (Picard) stopped on
        its last change leaves an error of the order of the tolerance, a
        quadratically converging one (Newton) much less; the verification
        case ``nonlinear_tolerance`` records both errors and the largest
        tolerance within the rule for each method.
    max_picard : int, optional
        Most Stokes solves per step of the Picard iterations (>= 1).
    picard_acceleration : str, optional
        With ``nonlinear_solver="picard"``, a member of the family
        ``picard_acceleration``: ``"none"`` (default): plain Picard, each
        iterate the last solve. ``"anderson"``: Anderson mixing of the last
        ``anderson_depth`` iterates
        (:class:`~litholab.model.anderson.AndersonMixer`), whose residual is
        the velocity change; the pressure follows with the same weights. The
        converged solution is the same fixed point.
    anderson_depth : int, optional
        Previous iterates mixed by ``"anderson"`` (>= 1).
    nonlinear_solver : str, optional
        A member of the family ``nonlinear_solver``: ``"newton"`` (default):
        Newton-Krylov iterations after a Picard start
        (:mod:`litholab.model.newton`: a matrix-free Jacobian of the
        assembled residual, a kept factorisation of a Picard matrix as its
        preconditioner, Eisenstat-Walker forcing, a line search);
        ``"picard"``: the Picard iterations above. Both stop on the same
        criterion (``nonlinear_tolerance``) within ``max_picard`` linear
        systems. Newton is the default: near the solution it converges
        quadratically where Picard converges linearly, so it also converges
        the stiff shear bands on which Picard stalls (Spiegelman et al. 2016;
        Fraters et al. 2019), and its line search falls back on a Picard
        step where a Newton step does not lower the residual. The
        ``spiegelman_2016`` and ``nonlinear_methods`` verification cases and
        ``litholab bench section`` record each method's iterations and cost.
    newton_switch : float, optional
        ``"newton"``: the first Newton step once the residual ``||F||`` is at
        most this fraction of the first solve's (and after at most five
        Picard solves in any case), in (0, 1]; the first solve is the Picard
        solve with the previous step's flow (a resting state before the first step).
    picard_strict : bool, optional
        Raise a :class:`RuntimeError` when the iterations do not converge
        within ``max_picard``; by default the step goes on with the last
        iterate and its info says ``picard_converged = False`` with a warning.
    fssa : float, optional
        Free-surface stabilisation ``theta`` in (0, 1] (Kaus et al. 2010),
        needed when both the top and the base are open traction sides (it is
        what fixes the box's vertical position then),
        ``theta dt v . grad(rho) g`` added to the system for the coming step
        ``dt`` (the model passes the smaller of its caller's step and the
        previous step taken; on a stably stratified surface a longer
        ``theta dt`` only damps more). None (default): off. Not in the
        Boussinesq mode.
    surface_load : str, optional
        Density of the vy nodes at the rock surface, a member of the family
        ``surface_load`` (:mod:`litholab.model.surface_load`):
        ``"markers"`` (default) the marker mean around every node;
        ``"chain"`` the nodes the model's surface chain cuts take
        ``f rho_rock + (1 - f) rho_air`` by the chain's fraction ``f`` below
        them, the others only the markers of their own side, so that a
        surface change finer than the markers loads Stokes at once (needs the
        model's surface process; not in the Boussinesq mode).

    Viscosity comes from each material's rheology law
    (:attr:`litholab.materials.Material.law`), evaluated on the markers;
    density and viscosity at a marker come from
    :meth:`~litholab.model.ModelState.marker_values` and
    :meth:`~litholab.model.ModelState.marker_viscosity` (with a composition,
    mixtures by the fractions, the viscosity by ``viscosity_mean``).
    Open sides of ``bc`` (:mod:`litholab.stokes.boundary`): a
    ``normal_traction="lithostatic"`` side gets, at the first solve, the
    pressure of its reference column in that state's density
    (:func:`~litholab.stokes.boundary.lithostatic_traction`), kept in
    ``state.fields["normal_traction_<side>"]`` (Pa) for the rest of the run;
    a Winkler side's outward deflection is ``state.fields["winkler_deflection_<side>"]``
    (m), which the model integrates from the solution's ``rates``.

    With nonlinear iterations the solution's ``info`` holds
    ``picard_iterations`` (linear systems solved, the first included),
    ``picard_residuals`` (the relative velocity change of each update, from
    the second solve on; for Picard without acceleration from the previous
    solve), ``picard_converged`` and, when not converged,
    ``picard_warning``; ``nonlinear_solver`` names the method. With
    ``"newton"`` (whose first update is the Picard solve from the previous
    step's flow) also ``nonlinear_residuals`` (``||F||`` of each iterate from
    the first solve on, over the first solve's), ``newton_steps`` (``"picard"``
    or ``"newton"`` per update), ``krylov_iterations`` (per linear system),
    ``factorisations``, ``residual_evaluations`` and ``line_search_backtracks``;
    its ``stokes_relative_residual`` is the nonlinear residual over the force's norm.
    """

    bc: BoundaryConditions | None = None
    gravity: float = 9.81
    viscosity_mean: str = "geometric"
    viscosity_stencil: str = "bilinear"
    rayleigh: float | None = None
    reference_temperature: float = 273.0
    solver: object = "auto"
    fssa: float | None = None
    reuse_solver: bool = True
    nonlinear_tolerance: float | None = None
    max_picard: int = 25
    picard_acceleration: str = "none"
    anderson_depth: int = 5
    picard_strict: bool = False
    surface_load: str = "markers"
    nonlinear_solver: str = "newton"
    newton_switch: float = 0.1
    _workspace: object = field(default=None, init=False, repr=False, compare=False)
    _preconditioner: object = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self):
        check_name("marker_mean", self.viscosity_mean, "viscosity_mean")
        check_name("viscosity_stencil", self.viscosity_stencil, "viscosity_stencil")
        check_positive("gravity", self.gravity, "m s-2", allow_zero=True)
        if self.rayleigh is not None:
            check_positive("rayleigh", self.rayleigh)
        if self.nonlinear_tolerance is not None:
            check_positive("nonlinear_tolerance", self.nonlinear_tolerance)
        if self.bc is not None and not isinstance(self.bc, BoundaryConditions):
            raise TypeError(f"bc must be a BoundaryConditions, got {type(self.bc).__name__}")
        if self.bc is not None and self.bc.friction_sides and self.nonlinear_tolerance is None:
            raise ValueError(f"bc's friction side(s) {', '.join(map(repr, self.bc.friction_sides))} slide by a "
                             "nonlinear law: give nonlinear_tolerance (and max_picard) for its Picard iterations")
        self.max_picard = check_count("max_picard", self.max_picard, 1)
        check_name("picard_acceleration", self.picard_acceleration, "picard_acceleration")
        AndersonMixer(self.anderson_depth)  # checks the depth
        check_name("nonlinear_solver", self.nonlinear_solver, "nonlinear_solver")
        if not 0.0 < float(check_finite("newton_switch", self.newton_switch)) <= 1.0:
            raise ValueError(f"newton_switch must be in (0, 1] (a fraction of the first residual), "
                             f"got {self.newton_switch!r}")
        self._check_open_sides()
        if self.fssa is not None:
            if not 0.0 < float(check_finite("fssa", self.fssa)) <= 1.0:
                raise ValueError(f"fssa (theta) must be in (0, 1], got {self.fssa!r}")
            if self.rayleigh is not None:
                raise ValueError("fssa stabilises a free surface of marker density; it has no meaning in the "
                                 f"Boussinesq mode (rayleigh={self.rayleigh!r})")
        check_name("surface_load", self.surface_load, "surface_load")
        if self.surface_load != "markers" and self.rayleigh is not None:
            raise ValueError(f"surface_load={self.surface_load!r} sets the density of the surface load; it has no "
                             f"meaning in the Boussinesq mode (rayleigh={self.rayleigh!r}): use 'markers'")

    def _check_open_sides(self) -> None:
        """An open side needs gravity for a lithostatic traction and something that fixes the box vertically."""
        bc = self.bc
        if bc is None or not bc.open_sides:
            return
        if bc.lithostatic_sides and (self.rayleigh is not None or not self.gravity > 0):
            raise ValueError(f"bc's side(s) {', '.join(map(repr, bc.lithostatic_sides))} take a lithostatic "
                             f"traction, which needs gravity > 0 (m/s^2) outside the Boussinesq mode, got "
                             f"gravity={self.gravity!r}, rayleigh={self.rayleigh!r}")
        both_traction = all(getattr(bc, s).normal == "traction" for s in ("bottom", "top"))
        held_sideways = any(getattr(bc, s).kind != "free_slip" for s in ("left", "right"))
        if both_traction and not held_sideways and self.fssa is None:
            raise ValueError("bc opens both the top and the base with a traction over free-slip sides: nothing "
                             "fixes the box's vertical position; give fssa (the free-surface stabilisation "
                             "restores it) or make the base a winkler side")

    def _open_conditions(self, state: ModelState, density_vy) -> tuple[BoundaryConditions, dict]:
        """``bc`` with its lithostatic tractions resolved (kept in ``state.fields``), and the Winkler deflections."""
        bc = self.bc
        if bc is None or not bc.open_sides:
            return bc, {}
        grid = state.grid
        top = bc.top.normal_traction if bc.top.is_open and not isinstance(bc.top.normal_traction, str) else 0.0
        tractions = {}
        for side in bc.lithostatic_sides:
            key = f"normal_traction_{side}"
            if key not in state.fields:
                state.fields[key] = np.full(grid.nx, lithostatic_traction(
                    grid, density_vy, self.gravity, side, getattr(bc, side).reference_x, float(np.mean(top))))
            tractions[side] = state.fields[key]
        deflection = {side: np.broadcast_to(state.fields.get(f"winkler_deflection_{side}", 0.0), (grid.nx,))
                      for side in bc.open_sides if getattr(bc, side).normal == "winkler"}
        return (bc.with_tractions(tractions) if tractions else bc), deflection

    def solve(self, state: ModelState, dt: float | None = None, temperature: np.ndarray | None = None) -> FlowSolution:
        """Solve Stokes for the current markers.

        Parameters
        ----------
        state : ModelState
        dt : float, optional
            The coming step (s), used only by the stabilisation (``fssa``).
        temperature : ndarray, optional
            Marker temperature (K) when a heat process exists.
        """
        t0 = time.perf_counter()
        grid, mats = state.grid, state.materials
        needs = mats.needs()
        eta_b, eta_p = self._grid_viscosity(state, rheology_inputs(state, needs, temperature))
        bc, kwargs = self._system_inputs(state, dt, temperature)
        transfer_s = time.perf_counter() - t0
        solver = self.solver
        if isinstance(solver, str) and self.reuse_solver:
            if self._workspace is None:
                self._workspace = SolverWorkspace(solver)
            solver = self._workspace
        elif isinstance(solver, str) and self._iterates(needs):
            solver = SolverWorkspace(solver)  # shared by this step's iterations only
        if self._friction:
            kwargs["wall_drag"] = self._first_drag(state, kwargs)
        picard = {}
        iterations = choose("nonlinear_solver", self.nonlinear_solver) if self._iterates(needs) else None
        if iterations is not None:
            sol, eta_b, eta_p, picard = self._newton(state, needs, temperature, bc, kwargs, eta_b, eta_p, iterations)
        else:
            sol = solve_stokes(grid, eta_b, eta_p, bc=bc, solver=solver, **kwargs)
        if self._iterates(needs) and iterations is None:
            residuals = []
            accelerator = choose("picard_acceleration", self.picard_acceleration)
            mixer = (None if accelerator is None
                     else accelerator(self.anderson_depth, slice(0, sol.vx.size + sol.vy.size)))
            x = sol
            while len(residuals) + 1 < self.max_picard:
                t1 = time.perf_counter()
                iterate = {"vx": x.vx, "vy": x.vy, "pressure": x.pressure}
                if self._friction:
                    kwargs["wall_drag"] = relaxed_drag(
                        kwargs["wall_drag"], friction_drag(grid, self.bc, x.vx, x.vy, x.pressure, eta_p))
                eta_b, eta_p = self._grid_viscosity(state, rheology_inputs(state, needs, temperature, iterate))
                transfer_s += time.perf_counter() - t1
                new = solve_stokes(grid, eta_b, eta_p, bc=bc, solver=solver, **kwargs)
                residuals.append(_relative_change(new, x))
                sol = new
                if residuals[-1] <= self.nonlinear_tolerance:
                    break
                x = new if mixer is None else _mixed(mixer, x, new)
            converged = bool(residuals) and residuals[-1] <= self.nonlinear_tolerance
            picard = {"nonlinear_solver": "picard", "picard_iterations": len(residuals) + 1,
                      "picard_residuals": residuals, "picard_converged": converged}
            self._warn_unconverged(picard)
        return FlowSolution(
            sol.vx, sol.vy,
            fields={"pressure": sol.pressure, "viscosity_basic": eta_b, "viscosity_pressure": eta_p},
            info={"stokes_relative_residual": sol.relative_residual, "stokes_backend": sol.info["backend"],
                  **{f"stokes_{k}": sol.info[k] for k in ("setup", "iterations", "dropped") if k in sol.info},
                  **picard},
            transfer_s=transfer_s, rates=_deflection_rates(kwargs.get("winkler_deflection", {}), sol.vy))

    def _system_inputs(self, state: ModelState, dt, temperature) -> tuple[BoundaryConditions, dict]:
        """The boundary conditions (open sides resolved) and the force and side arguments of a Stokes system."""
        grid, swarm = state.grid, state.markers
        if self.rayleigh is not None:
            if temperature is None or "temperature" not in state.fields:
                raise ValueError("StokesFlow(rayleigh=...) (Boussinesq mode) needs a Thermal process")
            force = boussinesq_force(grid, state.fields["temperature"], self.rayleigh)
            kwargs = dict(body_force_y=force, gravity=0.0)
        else:
            rho0 = state.marker_values("density")
            if temperature is not None:
                rho_m = thermal_density(rho0, state.marker_values("thermal_expansion"), temperature,
                                        self.reference_temperature)
            else:
                rho_m = rho0
            if self.surface_load == "chain":  # cut vy cells from the surface chain (litholab.model.surface_load)
                rho_vy = surface_load_density(state, temperature, self.reference_temperature)
            else:
                rho_vy, _ = markers_to_grid(grid, "vy", swarm.x, swarm.y, rho_m)
            kwargs = dict(density_vy=rho_vy, gravity=self.gravity)
        bc, deflection = self._open_conditions(state, kwargs.get("density_vy"))
        if deflection:
            kwargs.update(winkler_deflection=deflection, dt=dt)
        if self.rayleigh is None:
            if self.fssa is not None:
                if dt is None:
                    raise ValueError("StokesFlow(fssa=...) needs the coming time step: give Model.step a dt "
                                     "(at least on the first step)")
                kwargs.update(fssa=self.fssa, dt=dt)
        return bc, kwargs

    def residual_map(self, state: ModelState, dt: float | None = None,
                     temperature: np.ndarray | None = None) -> SimpleNamespace:
        """The discrete nonlinear residual of this flow in ``state``: what Newton's method drives to zero.

        Parameters
        ----------
        state, dt, temperature
            As :meth:`solve`; the viscosity of the reference system comes from
            ``state.fields`` (the last flow solution, a resting state before the first).

        Returns
        -------
        SimpleNamespace
            ``evaluate(x) -> (F, A)``: the residual ``F = A(eta(x)) x - b(x)``
            (N/m^3) of the unknowns ``x`` and the Picard matrix ``A`` of their
            viscosity (and wall drag); ``system``, the
            :class:`~litholab.stokes.StokesSystem` of the state's viscosity,
            whose ``vector`` and ``unknowns`` convert between ``x`` and
            ``(vx, vy, P)`` and whose pressure scale every evaluation keeps;
            ``viscosity``, a dict whose ``"eta"`` is ``(eta_basic, eta_pressure)``
            of the last evaluation (Pa s).

        The residual of a solution is zero to round-off, whatever the laws;
        ``tests/model/test_newton.py`` checks its forward-difference Jacobian
        against power-law creep's exact scaling.
        """
        needs = state.materials.needs()
        eta_b, eta_p = self._grid_viscosity(state, rheology_inputs(state, needs, temperature))
        bc, kwargs = self._system_inputs(state, dt, temperature)
        if self._friction:
            kwargs["wall_drag"] = self._first_drag(state, kwargs)
        return self._residual_map(state, needs, temperature, bc, kwargs, eta_b, eta_p)

    def _residual_map(self, state: ModelState, needs, temperature, bc, kwargs: dict, eta_b, eta_p):
        """:meth:`residual_map` from the arguments of the step's first system."""
        grid = state.grid
        first = assemble_stokes(grid, eta_b, eta_p, bc=bc, **kwargs)
        viscosity = {"eta": (eta_b, eta_p)}

        def evaluate(x):
            """The momentum residual of the unknowns ``x`` with the viscosity (and wall drag) they imply."""
            vx, vy, p = first.unknowns(x)
            eb, ep = self._grid_viscosity(state, rheology_inputs(state, needs, temperature,
                                                                 {"vx": vx, "vy": vy, "pressure": p}))
            kw = dict(kwargs)
            if self._friction:
                kw["wall_drag"] = friction_drag(grid, self.bc, vx, vy, p, ep)
            system = assemble_stokes(grid, eb, ep, bc=bc, kcont=first.kcont, **kw)
            viscosity.update(x=x, eta=(eb, ep))  # the last evaluation's: the final iterate's
            return system.residual(x), system.matrix

        return SimpleNamespace(evaluate=evaluate, system=first, viscosity=viscosity)

    def _warn_unconverged(self, info: dict) -> None:
        """Raise (``picard_strict``) or note in ``info`` that the iterations did not converge."""
        if info["picard_converged"]:
            return
        residuals = info["picard_residuals"]
        last = f"{residuals[-1]:.3g}" if residuals else "none (a single solve)"
        message = (f"{info['nonlinear_solver'].capitalize()} iterations did not converge in "
                   f"max_picard={self.max_picard} Stokes solves: relative velocity change {last} > "
                   f"nonlinear_tolerance={self.nonlinear_tolerance:g}")
        if self.picard_strict:
            raise RuntimeError(message)
        info["picard_warning"] = message

    def _newton(self, state: ModelState, needs, temperature, bc, kwargs: dict, eta_b, eta_p, iterations):
        """Newton-Krylov ``iterations`` (:func:`~litholab.model.newton.newton_krylov`) from the previous step's flow.

        The first iterate is the last solution in ``state.fields`` (a resting
        state before the first step), so that the first update is the Picard
        solve with its viscosity. Returns the solution, its viscosity on the
        basic and pressure nodes and the info entries.
        """
        grid = state.grid
        residual = self._residual_map(state, needs, temperature, bc, kwargs, eta_b, eta_p)
        first, evaluate, viscosity = residual.system, residual.evaluate, residual.viscosity
        if self._preconditioner is None or not self.reuse_solver:
            solver = self.solver.solver if isinstance(self.solver, SolverWorkspace) else self.solver
            self._preconditioner = KeptPreconditioner(solver, saddle_point(grid, first.layout))
        f = state.fields
        shapes = {"vx": grid.shape("vx"), "vy": grid.shape("vy"), "pressure": grid.shape("pressure")}
        warm = all(k in f and np.shape(f[k]) == shape for k, shape in shapes.items())
        if warm:  # the first update is the Picard solve with the previous flow's viscosity
            x0 = first.vector(f["vx"], f["vy"], f["pressure"])
        else:  # the resting state's viscosity, as Picard's first solve (a zero vector would carry the sides' flow)
            rest = solve_stokes(grid, eta_b, eta_p, bc=bc, solver=self._preconditioner.solver, **kwargs)
            x0 = first.vector(rest.vx, rest.vy, rest.pressure)
        nv = first.layout.n_vx + first.layout.n_vy
        report = iterations(evaluate, x0, velocity=slice(0, nv), tolerance=self.nonlinear_tolerance,
                               max_solves=self.max_picard - (not warm), preconditioner=self._preconditioner,
                               switch=self.newton_switch, x0_solved=not warm)
        report.linear_solves += not warm
        vx, vy, p = first.unknowns(report.x)
        if viscosity.get("x") is not report.x:
            evaluate(report.x)
        eta_b, eta_p = viscosity["eta"]
        if not self.reuse_solver:
            self._preconditioner.free()
        solved = report.residuals[1 if warm else 0:]  # from the first solve on
        info = {"nonlinear_solver": self.nonlinear_solver, "picard_iterations": report.linear_solves,
                "picard_residuals": report.changes[1 if warm else 0:], "picard_converged": report.converged,
                "nonlinear_residuals": [r / solved[0] if solved and solved[0] > 0 else 0.0 for r in solved],
                "newton_steps": report.steps, "krylov_iterations": report.krylov_iterations,
                "factorisations": report.factorisations, "residual_evaluations": report.evaluations,
                "line_search_backtracks": report.backtracks}
        self._warn_unconverged(info)
        rhs = float(np.linalg.norm(first.rhs))
        sol = SimpleNamespace(vx=vx, vy=vy, pressure=p, relative_residual=report.residuals[-1] / rhs if rhs else 0.0,
                              info={
            "backend": self._preconditioner.backend, "setup": f"newton: {report.factorisations} factorisations",
            "iterations": int(sum(report.krylov_iterations))})
        return sol, eta_b, eta_p, info

    @property
    def _friction(self) -> bool:
        """True when a side of ``bc`` has Coulomb friction."""
        return self.bc is not None and bool(self.bc.friction_sides)

    def _iterates(self, needs) -> bool:
        """True when Picard iterations are on and a law or a friction side depends on the flow."""
        return self.nonlinear_tolerance is not None and (self._friction or bool(set(needs) & NONLINEAR_INPUTS))

    def _first_drag(self, state: ModelState, kwargs) -> dict:
        """Friction sides' drag of a step's first solve: from the previous step's flow, or lithostatic at rest."""
        f, grid = state.fields, state.grid
        if {"vx", "vy", "pressure", "viscosity_pressure"} <= set(f):
            return friction_drag(grid, self.bc, f["vx"], f["vy"], f["pressure"], f["viscosity_pressure"])
        rho = kwargs.get("density_vy")
        pressure = (np.zeros(grid.shape("pressure")) if rho is None
                    else lithostatic_pressure(grid, rho, kwargs["gravity"]))
        return friction_drag(grid, self.bc, np.zeros(grid.shape("vx")), np.zeros(grid.shape("vy")), pressure,
                             np.zeros(grid.shape("pressure")))

    def _grid_viscosity(self, state: ModelState, inputs) -> tuple[np.ndarray, np.ndarray]:
        """Marker viscosity from the laws, averaged to the basic and pressure nodes (Pa s)."""
        grid, swarm = state.grid, state.markers
        eta_m = state.marker_viscosity(inputs, self.viscosity_mean)
        local = choose("viscosity_stencil", self.viscosity_stencil)
        eta_b, _ = markers_to_grid(grid, "basic", swarm.x, swarm.y, eta_m, mean=self.viscosity_mean, local=local)
        eta_p, _ = markers_to_grid(grid, "pressure", swarm.x, swarm.y, eta_m, mean=self.viscosity_mean, local=local)
        return eta_b, eta_p


def _deflection_rates(deflection: dict, vy: np.ndarray) -> dict:
    """Outward normal velocity (m/s) of each Winkler side: the rate of its deflection."""
    return {f"winkler_deflection_{side}": (-vy[0] if side == "bottom" else vy[-1]).copy() for side in deflection}


def _mixed(mixer: AndersonMixer, x, g) -> SimpleNamespace:
    """The mixer's next iterate from the iterate ``x`` and its solve ``g`` (``vx``, ``vy``, ``pressure``)."""
    flat = mixer.update(np.concatenate([x.vx.ravel(), x.vy.ravel(), x.pressure.ravel()]),
                        np.concatenate([g.vx.ravel(), g.vy.ravel(), g.pressure.ravel()]))
    a, b = g.vx.size, g.vx.size + g.vy.size
    return SimpleNamespace(vx=flat[:a].reshape(g.vx.shape), vy=flat[a:b].reshape(g.vy.shape),
                           pressure=flat[b:].reshape(g.pressure.shape))


#: The nonlinear methods :class:`StokesFlow` offers, by the label the benchmarks and verification
#: records use: ``(nonlinear_solver, picard_acceleration)``.
NONLINEAR_METHODS = {"picard": ("picard", "none"), "anderson": ("picard", "anderson"),
                     "newton": ("newton", "none")}

#: Law inputs that come from the flow itself and make the Stokes problem nonlinear.
NONLINEAR_INPUTS = frozenset({"strain_rate_ii", "pressure"})


def _relative_change(new, old) -> float:
    """``||v_new - v_old||_2 / ||v_new||_2`` over the vx and vy nodes (0 for a resting fluid)."""
    change = np.sqrt(np.sum((new.vx - old.vx) ** 2) + np.sum((new.vy - old.vy) ** 2))
    size = np.sqrt(np.sum(new.vx**2) + np.sum(new.vy**2))
    if size > 0:
        return float(change / size)
    return 0.0 if change == 0 else float(np.inf)


@dataclass
class PrescribedFlow:
    """A given, steady staggered velocity field (m/s).

    Parameters
    ----------
    vx : ndarray
        Shape ``(ny, nx + 1)``.
    vy : ndarray
        Shape ``(ny + 1, nx)``.
    """

    vx: np.ndarray
    vy: np.ndarray

    def solve(self, state: ModelState, dt: float | None = None, temperature: np.ndarray | None = None) -> FlowSolution:
        """Return the prescribed field (``dt`` and ``temperature`` are not used)."""
        check_finite("vx", check_shape("vx", self.vx, state.grid.shape("vx")), "m s-1")
        check_finite("vy", check_shape("vy", self.vy, state.grid.shape("vy")), "m s-1")
        return FlowSolution(self.vx, self.vy)


register("nonlinear_solver", "picard", None,
         description="Picard iterations: each Stokes solve with the viscosity of the last iterate")
register("nonlinear_solver", "newton", newton_krylov,
         description="Newton-Krylov after a Picard start: matrix-free Jacobian, Picard preconditioner, "
                     "Eisenstat-Walker forcing, line search (Fraters et al. 2019)")
register("flow", "stokes", StokesFlow,
         description="Stokes flow from the markers' density and each material's rheology law")
register("flow", "kinematic", PrescribedFlow, description="a prescribed, steady velocity field (m/s)")
