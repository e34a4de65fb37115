"""The composed 2D marker-in-cell model: one time step along the data path.

A :class:`Model` is built from the processes a caller names; a process that is
absent (``None``) is neither built, nor computed, nor written:

``stokes``
    :class:`StokesFlow` (Stokes solve from marker density and viscosity,
    optionally with the free-surface stabilisation, or the non-dimensional
    Boussinesq mode with a Rayleigh number) or :class:`PrescribedFlow` (a
    given staggered velocity field).
``thermal``
    :class:`Thermal`: temperature on the markers, conduction on the grid, the
    change back to the markers with sub-grid diffusion.
``population``
    :class:`litholab.markers.PopulationControl`.
``interfaces``
    :class:`litholab.surface.InterfaceChain` lines (e.g. the rock surface),
    advected with the markers' velocity and integrator.

One :meth:`Model.step` (DESIGN.md, "one time step of the 2D coupled model"):

1. *transfers*: marker temperature and properties onto the nodes each equation needs;
2. *stokes*: velocity and pressure;
3. the time step: the smallest of the caller's step, the marker Courant limit
   and the thermal limit (:func:`litholab.thermal.coupling.combined_dt`); with
   ``courant=None`` the caller's step as given;
4. *heat*: the grid solve, then (*transfers*) the temperature change back to the markers;
5. *advection*: markers and interfaces move with the chosen integrator;
6. *population*: outflow removal, injection and deletion.

Each phase's wall time is kept in :attr:`StepReport.timings` (s).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import xarray as xr

from litholab.grid import StaggeredGrid
from litholab.markers import MarkerSwarm, PopulationControl, advect_on_grid, courant_dt, markers_to_grid
from litholab.markers.advect import SCHEMES as ADVECTION_SCHEMES
from litholab.markers.interpolate import MEANS
from litholab.markers.velocity import VELOCITY_SCHEMES
from litholab.materials import MaterialTable
from litholab.stokes import BoundaryConditions, solve_stokes
from litholab.surface import InterfaceChain
from litholab.thermal.boundary import ThermalBC
from litholab.thermal.conduction import SCHEMES as THERMAL_SCHEMES
from litholab.thermal.conduction import solve_heat, stable_dt
from litholab.thermal.coupling import ViscosityLaw, boussinesq_force, combined_dt, thermal_density, thermal_dt
from litholab.thermal.kinematics import velocity_on_basic
from litholab.thermal.sources import adiabatic_heating, shear_heating
from litholab.thermal.transfer import temperature_change_to_markers, temperature_to_grid
from litholab.validation import check_choice, check_finite, check_positive, check_shape

#: Phases of a step, in order, as keys of :attr:`StepReport.timings`.
PHASES = ("transfers", "stokes", "heat", "advection", "population")


# --------------------------------------------------------------------------- flow processes
@dataclass
class StokesFlow:
    """Stokes flow from the markers' density and viscosity.

    Parameters
    ----------
    bc : BoundaryConditions, optional
        Velocity boundary conditions (default free slip everywhere).
    gravity : float, optional
        Gravity (m/s^2), acting in -y. Ignored in the Boussinesq mode.
    viscosity : ViscosityLaw, optional
        Temperature-dependent viscosity of the marker temperature (needs
        :class:`Thermal`); default: each material's ``viscosity``.
    viscosity_mean : str, optional
        Marker -> node averaging of viscosity (``"arithmetic"``,
        ``"geometric"``, ``"harmonic"``).
    rayleigh : float, optional
        Boussinesq mode: the non-dimensional buoyancy ``Ra T`` drives the flow
        (gravity 0, density unused); the temperature is the grid's.
    reference_temperature : float, optional
        ``T0`` of thermal expansion ``rho0 (1 - alpha (T - T0))`` (K).
    solver : str, optional
        Stokes back end (``"auto"``, ``"superlu"``, ``"pardiso"``).
    fssa : float, optional
        Free-surface stabilisation ``theta`` in (0, 1] (Kaus et al. 2010),
        ``theta dt v . grad(rho) g`` added to the system for the coming step
        ``dt`` (:meth:`Model.step` passes the smaller of its caller's step and
        the previous step taken; on a stably stratified surface a longer
        ``theta dt`` only damps more). None (default): off. Not in the
        Boussinesq mode.
    """

    bc: BoundaryConditions | None = None
    gravity: float = 9.81
    viscosity: ViscosityLaw | None = None
    viscosity_mean: str = "geometric"
    rayleigh: float | None = None
    reference_temperature: float = 273.0
    solver: str = "auto"
    fssa: float | None = None

    def __post_init__(self):
        check_choice("viscosity_mean", self.viscosity_mean, MEANS)
        check_positive("gravity", self.gravity, "m s-2", allow_zero=True)
        if self.rayleigh is not None:
            check_positive("rayleigh", self.rayleigh)
        if self.fssa is not None:
            if not 0.0 < float(check_finite("fssa", self.fssa)) <= 1.0:
                raise ValueError(f"fssa (theta) must be in (0, 1], got {self.fssa!r}")
            if self.rayleigh is not None:
                raise ValueError("fssa stabilises a free surface of marker density; it has no meaning in the "
                                 f"Boussinesq mode (rayleigh={self.rayleigh!r})")

    def velocity(self, model: "Model", dt: float | None = None) -> tuple[np.ndarray, np.ndarray, dict]:
        """Solve Stokes for the model's current markers; return ``(vx, vy, info)``.

        ``dt`` (s) is the coming step, used only by the stabilisation (``fssa``).
        """
        grid, swarm, mats = model.grid, model.markers, model.materials
        T_m = swarm["temperature"] if model.thermal is not None else None
        if self.viscosity is not None:
            if T_m is None:
                raise ValueError("StokesFlow(viscosity=ViscosityLaw(...)) needs a Thermal process (marker temperature)")
            eta_m = self.viscosity(T_m)
        else:
            eta_m = mats.values("viscosity")[swarm.material]
        eta_b, _ = markers_to_grid(grid, "basic", swarm.x, swarm.y, eta_m, mean=self.viscosity_mean)
        eta_p, _ = markers_to_grid(grid, "pressure", swarm.x, swarm.y, eta_m, mean=self.viscosity_mean)
        if self.rayleigh is not None:
            if model.thermal is None:
                raise ValueError("StokesFlow(rayleigh=...) (Boussinesq mode) needs a Thermal process")
            force = boussinesq_force(grid, model.fields["temperature"], self.rayleigh)
            kwargs = dict(body_force_y=force, gravity=0.0)
        else:
            rho0 = mats.values("density")[swarm.material]
            if T_m is not None:
                rho_m = thermal_density(rho0, mats.values("thermal_expansion")[swarm.material], T_m,
                                        self.reference_temperature)
            else:
                rho_m = rho0
            rho_vy, _ = markers_to_grid(grid, "vy", swarm.x, swarm.y, rho_m)
            kwargs = dict(density_vy=rho_vy, gravity=self.gravity)
            if self.fssa is not None:
                if dt is None:
                    raise ValueError("StokesFlow(fssa=...) needs the coming time step: give Model.step a dt "
                                     "(at least on the first step)")
                kwargs.update(fssa=self.fssa, dt=dt)
        model.tick("transfers")
        sol = solve_stokes(grid, eta_b, eta_p, bc=self.bc, solver=self.solver, **kwargs)
        model.fields["pressure"] = sol.pressure
        model.fields["viscosity_basic"], model.fields["viscosity_pressure"] = eta_b, eta_p
        return sol.vx, sol.vy, {"stokes_relative_residual": sol.relative_residual, "stokes_backend": sol.info["backend"]}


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

    def velocity(self, model: "Model", dt: float | None = None) -> tuple[np.ndarray, np.ndarray, dict]:
        """Return the prescribed ``(vx, vy, {})`` (``dt`` is not used)."""
        check_finite("vx", check_shape("vx", self.vx, model.grid.shape("vx")), "m s-1")
        check_finite("vy", check_shape("vy", self.vy, model.grid.shape("vy")), "m s-1")
        return self.vx, self.vy, {}


# --------------------------------------------------------------------------- thermal process
@dataclass
class Thermal:
    """Heat on markers and the grid.

    Parameters
    ----------
    bc : ThermalBC, optional
        Thermal boundary conditions (default insulating).
    scheme : str, optional
        ``"implicit"`` (default), ``"crank-nicolson"`` or ``"explicit"``.
    subgrid : float, optional
        Sub-grid diffusion relaxation coefficient ``d`` (default 1; 0 = off).
    radiogenic : bool, optional
        Include the materials' ``heat_production`` (default True).
    shear_heating, adiabatic_heating : bool, optional
        Include viscous dissipation / adiabatic heating (need :class:`StokesFlow`).
    max_dt_fraction : float, optional
        Thermal step limit ``fraction * min(dx, dy)^2 / kappa_max``; None = no limit
        (the explicit scheme always keeps its stability limit).
    gravity : float, optional
        Gravity (m/s^2) of the adiabatic term.
    solver : str, optional
        Sparse back end of the heat solve (``"auto"``, ``"superlu"``, ``"pardiso"``).
    """

    bc: ThermalBC = field(default_factory=ThermalBC)
    scheme: str = "implicit"
    subgrid: float = 1.0
    radiogenic: bool = True
    shear_heating: bool = False
    adiabatic_heating: bool = False
    max_dt_fraction: float | None = None
    gravity: float = 9.81
    solver: str = "auto"

    def __post_init__(self):
        check_choice("thermal scheme", self.scheme, THERMAL_SCHEMES)
        check_positive("subgrid", self.subgrid, allow_zero=True)
        if self.max_dt_fraction is not None:
            check_positive("max_dt_fraction", self.max_dt_fraction)

    def properties(self, model: "Model") -> dict[str, np.ndarray]:
        """Per-marker ``rho_c`` (J/m^3/K), ``conductivity`` (W/m/K), ``heat_production`` (W/m^3)."""
        mats, ids = model.materials, model.markers.material
        rho_c = (mats.values("density") * mats.values("heat_capacity"))[ids]
        k = mats.values("thermal_conductivity")[ids]
        return {"rho_c": rho_c, "conductivity": k, "heat_production": mats.values("heat_production")[ids]}

    def to_grid(self, model: "Model") -> None:
        """Markers -> basic nodes: temperature (weighted by rho c) and the thermal properties."""
        grid, swarm = model.grid, model.markers
        p = self.properties(model)
        model._thermal_markers = p
        T0 = temperature_to_grid(grid, swarm.x, swarm.y, swarm["temperature"], p["rho_c"])
        if self.subgrid > 0:  # markers relax towards imposed boundary temperatures (litholab.thermal.transfer)
            fixed, values = self.bc.fixed_nodes(grid)
            T0 = np.where(fixed, values, T0)
        model.fields["temperature"] = T0
        model.fields["rho_c"], _ = markers_to_grid(grid, "basic", swarm.x, swarm.y, p["rho_c"])
        model.fields["conductivity"], _ = markers_to_grid(grid, "basic", swarm.x, swarm.y, p["conductivity"])
        if self.radiogenic:
            model.fields["heat_production"], _ = markers_to_grid(grid, "basic", swarm.x, swarm.y, p["heat_production"])

    def limit(self, model: "Model") -> float:
        """The thermal time-step limit (s); inf when none applies."""
        f = model.fields
        limits = [np.inf]
        if self.scheme == "explicit":
            limits.append(stable_dt(model.grid, f["conductivity"], f["rho_c"]))
        if self.max_dt_fraction is not None:
            kappa = float(np.max(f["conductivity"] / f["rho_c"]))
            limits.append(thermal_dt(model.grid, kappa, fraction=self.max_dt_fraction))
        return float(min(limits))

    def sources(self, model: "Model") -> np.ndarray | float:
        """Sum of the heat sources on the basic nodes (W/m^3)."""
        f, grid = model.fields, model.grid
        H = f["heat_production"].copy() if self.radiogenic else 0.0
        if self.shear_heating or self.adiabatic_heating:
            if not isinstance(model.stokes, StokesFlow):
                raise ValueError("shear_heating and adiabatic_heating need a StokesFlow process")
        if self.shear_heating:
            H = H + shear_heating(grid, f["vx"], f["vy"], f["viscosity_basic"], f["viscosity_pressure"])
        if self.adiabatic_heating:
            swarm = model.markers
            mats = model.materials
            rho, _ = markers_to_grid(grid, "basic", swarm.x, swarm.y, mats.values("density")[swarm.material])
            alpha, _ = markers_to_grid(grid, "basic", swarm.x, swarm.y,
                                       mats.values("thermal_expansion")[swarm.material])
            _, vy_b = velocity_on_basic(grid, f["vx"], f["vy"])
            H = H + adiabatic_heating(f["temperature"], alpha, rho, vy_b, self.gravity)
        return H

    def step(self, model: "Model", dt: float) -> tuple[np.ndarray, np.ndarray]:
        """Solve on the grid; return the increments ``(grid change, marker change)`` (K).

        The grid change is ``T1 - T0`` on the basic nodes; the marker change
        is the one :func:`~litholab.thermal.transfer.temperature_change_to_markers`
        derives from it (with sub-grid diffusion). The model applies both.
        """
        grid, swarm, f = model.grid, model.markers, model.fields
        T0 = f["temperature"]
        heat = solve_heat(grid, T0, dt, conductivity=f["conductivity"], rho_c=f["rho_c"],
                          heat_production=self.sources(model), bc=self.bc, scheme=self.scheme,
                          solver=self.solver)
        model.tick("heat")
        p = model._thermal_markers
        dT_m = temperature_change_to_markers(
            grid, swarm.x, swarm.y, swarm["temperature"], p["rho_c"], p["conductivity"] / p["rho_c"],
            grid_before=T0, grid_change=heat.change, dt=dt, subgrid=self.subgrid,
            fixed=self.bc.fixed_nodes(grid)[0])
        return heat.change, dT_m


# --------------------------------------------------------------------------- the model
@dataclass
class StepReport:
    """What one :meth:`Model.step` did.

    Attributes
    ----------
    dt : float
        The step taken (s).
    time : float
        Model time after the step (s).
    timings : dict
        Wall time per phase (s), keys from :data:`PHASES`.
    info : dict
        Solver residuals, population counts, ...
    """

    dt: float
    time: float
    timings: dict
    info: dict = field(default_factory=dict)


class Model:
    """A 2D marker-in-cell model composed of the processes the caller names.

    Parameters
    ----------
    grid : StaggeredGrid
    markers : MarkerSwarm
        The markers; with ``thermal`` they must carry a ``temperature`` property (K).
    materials : MaterialTable
        Rock types by the markers' material id.
    stokes : StokesFlow or PrescribedFlow, optional
        The flow; None: markers do not move.
    thermal : Thermal, optional
        Heat; None: no temperature is computed.
    population : PopulationControl, optional
        Population control after advection; None: only markers that left the
        domain are removed.
    advection : str, optional
        Marker integrator (``"euler"``, ``"rk2"``, ``"rk4"``).
    velocity_scheme : str, optional
        Velocity interpolation at markers (``"bilinear"``, ``"conservative"``).
    courant : float or None, optional
        Marker Courant number: markers move at most this fraction of a cell per
        step. None: the caller's ``dt`` is taken as given, and a step that would
        move a marker more than one cell raises a ValueError (the marker core's
        check) rather than being shortened.
    interfaces : sequence of InterfaceChain, optional
        Lines advected with the markers' velocity and integrator (the
        interpolation of the chain is bilinear).

    Examples
    --------
    Conduction only (no flow): an insulated box of basement heats uniformly by
    ``H dt / (rho c)`` = 2e-6 * 1e12 / 2.7e6 K.

    >>> from litholab.materials import load_materials
    >>> g = StaggeredGrid(4, 4, 4e3, 4e3)
    >>> s = MarkerSwarm.regular(g, 16)
    >>> s.add_property("temperature", 500.0, units="K", long_name="temperature")
    >>> m = Model(g, s, load_materials(["basement"]), thermal=Thermal())
    >>> r = m.step(1e12)
    >>> sorted(m.fields)
    ['conductivity', 'heat_production', 'rho_c', 'temperature']
    >>> round(float(s["temperature"].min() - 500.0), 6), round(float(s["temperature"].max() - 500.0), 6)
    (0.740741, 0.740741)
    """

    def __init__(self, grid: StaggeredGrid, markers: MarkerSwarm, materials: MaterialTable, *,
                 stokes: StokesFlow | PrescribedFlow | None = None, thermal: Thermal | None = None,
                 population: PopulationControl | None = None, advection: str = "rk4",
                 velocity_scheme: str = "bilinear", courant: float | None = 0.5,
                 interfaces: Sequence[InterfaceChain] = ()):
        if not isinstance(grid, StaggeredGrid):
            raise TypeError(f"grid must be a StaggeredGrid, got {type(grid).__name__}")
        check_choice("advection", advection, ADVECTION_SCHEMES)
        check_choice("velocity_scheme", velocity_scheme, VELOCITY_SCHEMES)
        if courant is not None:
            courant = float(check_positive("courant", courant))
            if courant > 1.0:
                raise ValueError(f"courant must be in (0, 1] cells per step, got {courant!r}")
        interfaces = list(interfaces)
        for chain in interfaces:
            if not isinstance(chain, InterfaceChain):
                raise TypeError(f"interfaces must be InterfaceChain objects, got {type(chain).__name__}")
        markers.check_inside(grid)
        if markers.material.size and markers.material.max() >= len(materials):
            raise ValueError(f"marker material ids must be < {len(materials)} (the table {materials.names}), "
                             f"got max {int(markers.material.max())}")
        if thermal is not None:
            if "temperature" not in markers.properties:
                raise ValueError("a Thermal process needs a marker property 'temperature' (K); "
                                 "add it with markers.add_property('temperature', ...)")
            check_finite("marker temperature", markers["temperature"], "K")
        self.grid, self.markers, self.materials = grid, markers, materials
        self.stokes, self.thermal, self.population = stokes, thermal, population
        self.advection, self.velocity_scheme, self.courant = advection, velocity_scheme, courant
        self.interfaces = interfaces
        self.time = 0.0
        self.previous_dt: float | None = None
        self.fields: dict[str, np.ndarray] = {}
        self.timings = dict.fromkeys(PHASES, 0.0)
        self._clock = 0.0
        self._thermal_markers: dict[str, np.ndarray] = {}

    def tick(self, phase: str) -> None:
        """Charge the wall time since the last tick to ``phase`` (a key of :data:`PHASES`)."""
        now = time.perf_counter()
        self.timings[phase] += now - self._clock
        self._clock = now

    def step(self, dt: float | None = None) -> StepReport:
        """Advance one step of at most ``dt`` (s); return what was done.

        The step taken is the smallest of ``dt``, the marker Courant limit
        (unless ``courant`` is None) and the thermal limit. Raises a ValueError
        if no limit applies (no flow, no thermal limit and no ``dt``).
        """
        if dt is not None:
            dt = float(check_positive("dt", dt, "s"))
        self.timings = dict.fromkeys(PHASES, 0.0)
        info: dict = {}
        self._clock = time.perf_counter()
        # 1. markers -> grid
        if self.thermal is not None:
            self.thermal.to_grid(self)
        self.tick("transfers")
        # 2. flow
        vx = vy = None
        if self.stokes is not None:
            vx, vy, flow_info = self.stokes.velocity(self, self._coming_dt(dt))
            info.update(flow_info)
            self.fields["vx"], self.fields["vy"] = vx, vy
            self.tick("stokes")
        # 3. time step
        advection_limit = np.inf
        if vx is not None and self.courant is not None:
            advection_limit = courant_dt(self.grid, vx, vy, courant=self.courant)
        thermal_limit = self.thermal.limit(self) if self.thermal is not None else np.inf
        if dt is None and not np.isfinite(min(advection_limit, thermal_limit)):
            raise ValueError("dt must be given when neither a flow nor a thermal limit bounds the step")
        dt = combined_dt(advection_limit, thermal_limit, dt)
        self._clock = time.perf_counter()
        # 4. heat on the grid, change back to markers
        if self.thermal is not None:
            dT_grid, dT_markers = self.thermal.step(self, dt)
            self.fields["temperature"] = self.fields["temperature"] + dT_grid
            self.markers.properties["temperature"] = self.markers["temperature"] + dT_markers
            self.tick("transfers")
        # 5. advection
        if vx is not None:
            sw = self.markers
            sw.x, sw.y = advect_on_grid(self.grid, vx, vy, sw.x, sw.y, dt, scheme=self.advection,
                                        velocity_scheme=self.velocity_scheme)
            for chain in self.interfaces:
                chain.advect(self.grid, vx, vy, dt, scheme=self.advection)
            self.tick("advection")
            # 6. population
            if self.population is not None:
                fields = {}
                if self.thermal is not None and sw.schema["temperature"].new_value == "grid":
                    fields["temperature"] = ("basic", self.fields["temperature"])
                info["population"] = self.population.apply(self.grid, sw, fields)
            else:
                outside = ~self.grid.contains(sw.x, sw.y)
                if outside.any():
                    sw.remove(outside)
                info["population"] = {"outflow": int(outside.sum())}
            self.tick("population")
        self.time += dt
        self.previous_dt = dt
        return StepReport(dt, self.time, dict(self.timings), info)

    def _coming_dt(self, requested: float | None) -> float | None:
        """Best estimate of the step about to be taken, before the flow is known (s).

        The smaller of the caller's step and the previous step taken (the
        Courant limit of the new flow is not known yet); None if neither exists.
        """
        known = [d for d in (requested, self.previous_dt) if d is not None]
        return min(known) if known else None

    def run(self, duration: float, *, max_steps: int = 100000, progress: bool = False) -> list[StepReport]:
        """Step until ``duration`` (s) has passed; the last step is shortened to land on it."""
        duration = float(check_positive("duration", duration, "s"))
        end = self.time + duration
        reports = []
        bar = None
        if progress:
            from tqdm import tqdm

            bar = tqdm(total=duration, unit="s", leave=False)
        for _ in range(int(max_steps)):
            if self.time >= end * (1 - 1e-12):
                break
            r = self.step(end - self.time)
            reports.append(r)
            if bar is not None:
                bar.update(r.dt)
        else:
            raise RuntimeError(f"Model.run reached max_steps={max_steps} at time {self.time:.6g} s of {end:.6g} s")
        if bar is not None:
            bar.close()
        return reports

    #: CF metadata of the grid fields a model may hold.
    FIELD_ATTRS = {
        "temperature": ("basic", "K", "temperature"),
        "conductivity": ("basic", "W m-1 K-1", "thermal conductivity"),
        "rho_c": ("basic", "J m-3 K-1", "volumetric heat capacity"),
        "heat_production": ("basic", "W m-3", "radiogenic heat production"),
        "viscosity_basic": ("basic", "Pa s", "shear viscosity"),
        "viscosity_pressure": ("pressure", "Pa s", "normal viscosity"),
        "pressure": ("pressure", "Pa", "pressure"),
        "vx": ("vx", "m s-1", "x velocity"),
        "vy": ("vy", "m s-1", "y velocity (upward)"),
    }

    def snapshot(self) -> xr.Dataset:
        """The grid fields the model's processes computed, as a CF-style Dataset.

        Only fields of processes that exist are present (a model without
        ``thermal`` has no temperature).
        """
        coords, data = {}, {}
        for name, arr in self.fields.items():
            family, units, long_name = self.FIELD_ATTRS[name]
            fam = self.grid.family(family)
            xd, yd = f"x_{family}", f"y_{family}"
            coords[xd] = xr.DataArray(fam.x, dims=xd, attrs={"units": "m", "long_name": f"x of {family} nodes"})
            coords[yd] = xr.DataArray(fam.y, dims=yd, attrs={"units": "m", "long_name": f"y of {family} nodes"})
            data[name] = xr.DataArray(arr, dims=(yd, xd), attrs={"units": units, "long_name": long_name})
        return xr.Dataset(data, coords=coords)
