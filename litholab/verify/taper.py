"""Verification case ``critical_taper`` (group ``plasticity``): a frictional wedge against Dahlen's critical taper.

A cohesionless Drucker-Prager sand layer (``phi = 30 deg``) on a flat, fixed
base with Coulomb friction ``phi_b`` is shortened by a rigid backstop moving in
from the right, in a laboratory-scale sandbox (cm, Pa) after Buiter et al.
(2006, 2016) and ASPECT's ``benchmarks/buiter_et_al_2016_jsg``. A wedge grows
against the backstop; its surface slope is compared with the critical taper of
a dry cohesionless wedge on a flat base (Dahlen 1990, beta = 0),
:func:`critical_taper_angle`.

Set-up (all in :data:`TAPER`, SI units):

* **Base.** The bottom side is a friction side
  (:mod:`litholab.stokes.friction`): the sand slides where its shear stress
  reaches ``tan(phi_b) sigma_n`` and sticks below, which is Dahlen's basal
  condition. (A finite weak layer over a no-slip base, as in ASPECT's set-up,
  spreads its shear into the sand above at any affordable resolution and
  carries ``P sin(phi_b)`` rather than ``tan(phi_b) sigma_n``, which makes the
  effective base stronger than the reference's.)
* **Backstop.** The grid is Eulerian, so the moving wall is a rigid block
  (viscosity ``max_viscosity``, no yield) that flows in through the right side
  at ``velocity`` and slides over the frictional base. New markers in the
  right column of cells take the inflow stratigraphy (block, air above it) by
  height: the library's :class:`~litholab.markers.Inflow` gives one material
  per side, and the inflow here is layered.
* **Sticky air** above the sand (``air_density``, ``air_viscosity``), with the
  free-surface stabilisation ``fssa``. Every side prescribes its normal velocity,
  so the air the wedge displaces leaves through the top at the uniform speed that
  balances the inflow (the air's shear stress on the sand is negligible against
  ``rho g h``); the left side is a free-slip wall far ahead of the toe.
* **Rheology.** The sand is a composite law: a constant creep viscosity
  ``max_viscosity`` capped by Drucker-Prager yield with cohesion
  ``cohesion_fraction * rho g h`` (0: Dahlen's wedge is cohesionless; the
  viscosity floor ``min_viscosity`` bounds the law at the surface, where the
  pressure vanishes) and no dilation; the flow's nonlinear iterations
  (``nonlinear_solver``, StokesFlow's default) to ``nonlinear_tolerance``
  within ``max_picard`` linear systems per step.

Measurement. The sand surface ``h(x)`` is the column integral of the sand
markers' fraction of each cell (sub-cell accurate, insensitive to single
markers). The wedge runs from the backstop's front (kinematic: initial front
minus the shortening) to the toe, the first column towards the foreland whose
surface is within ``toe_threshold`` sand thicknesses of the initial surface. The
slope is the least-squares line through ``h`` over the central part of the wedge,
``fit_window`` (fractions of the wedge length from the toe), which leaves out the
toe's curvature and the backstop's influence. The record's value is the slope
after the full shortening; ``extra.slope_vs_shortening`` samples it as the wedge
grows: the wedge starts as a steep pile against the backstop and approaches the
critical taper from above as it lengthens, so the shortening is several sand
thicknesses.

Reproducibility. The Stokes solves use SuperLU, whose results do not depend on
the process's history: MKL PARDISO's last bits depend on the alignment of the
arrays it is given, and the wedge's plastic iterations amplify such
differences into the slope's second decimal.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

from ..grid import StaggeredGrid
from ..markers import Inflow, MarkerSwarm, PopulationControl, Stratigraphy
from ..materials import Material, MaterialTable
from ..model import Model, StokesFlow
from ..stokes import BoundaryConditions
from ..stokes.boundary import Side
from .report import Record, timed
from .solver_cost import cost_summary, linear_solve_seconds

GROUP = "plasticity"

#: Physical and numerical set-up of ``critical_taper`` (SI units; lengths in m, stresses in Pa).
TAPER = dict(
    sand_thickness=0.02,          # m, initial sand layer
    density=1560.0,               # kg m-3, sand and block
    gravity=9.81,                 # m s-2
    friction_angle=30.0,          # degrees, sand
    cohesion_fraction=0.0,        # cohesion / (rho g sand_thickness)
    velocity=2.5e-2 / 3600.0,     # m s-1, backstop (2.5 cm per hour)
    air_density=1.0,              # kg m-3
    air_viscosity=10.0,           # Pa s
    max_viscosity=1.0e9,          # Pa s, creep viscosity of the sand, the block's viscosity
    min_viscosity=10.0,           # Pa s, floor of the plastic viscosity
    markers_per_cell=16,
    courant=1.0,                  # cells per step (the fastest markers are air's, in front of the backstop)
    viscosity_mean="geometric",   # marker -> node averaging of viscosity
    viscosity_stencil="bilinear",
    fssa=0.5,                     # free-surface stabilisation theta
    nonlinear_tolerance=1e-3,     # relative velocity change of the last update
    max_picard=20,
    nonlinear_solver="newton",    # StokesFlow's iterations (family nonlinear_solver), its default
    picard_acceleration="none",   # Picard's (family picard_acceleration), its default
    solver="superlu",             # Stokes back end: SuperLU's records are bitwise reproducible (module docstring)
    fit_window=(0.2, 0.8),        # fraction of the wedge length from the toe
    toe_threshold=0.05,           # sand thicknesses above the initial surface
)

#: Resolution (cells per sand thickness) and shortening (sand thicknesses) of the quick and full runs.
RUNS = {True: dict(cells_per_thickness=6, shortening=10.0, samples=tuple(float(k) for k in range(1, 11))),
        False: dict(cells_per_thickness=9, shortening=10.0, samples=tuple(float(k) for k in range(1, 11)))}

#: Basal friction angles (degrees) of the two records.
BASAL_FRICTION_ANGLES = (10.0, 20.0)

AIR, SAND, BLOCK = 0, 1, 2


def critical_taper_angle(phi_deg: float, phi_b_deg: float, beta_deg: float = 0.0) -> float:
    """Critical surface slope (degrees) of a dry cohesionless wedge (Dahlen 1990).

    Solves ``alpha + beta = psi_b - psi_0`` for ``alpha``, with
    ``psi_b = asin(sin phi_b / sin phi) / 2 - phi_b / 2`` and
    ``psi_0 = asin(sin alpha / sin phi) / 2 - alpha / 2`` (the compressional,
    lower branch), by Brent's method on ``(-phi, phi)``, where the residual
    increases monotonically.

    Parameters
    ----------
    phi_deg : float
        Internal friction angle of the wedge (degrees), in (0, 90).
    phi_b_deg : float
        Friction angle of the base (degrees), in [0, phi_deg].
    beta_deg : float, optional
        Dip of the base towards the backstop (degrees).

    Returns
    -------
    float
        The critical surface slope ``alpha_c`` (degrees).

    Examples
    --------
    >>> round(critical_taper_angle(30.0, 10.0), 2), round(critical_taper_angle(30.0, 20.0), 2)
    (3.44, 7.67)
    >>> critical_taper_angle(30.0, 35.0)
    Traceback (most recent call last):
    ...
    ValueError: phi_b_deg must be in [0, phi_deg=30.0] degrees, got 35.0
    """
    phi_deg, phi_b_deg, beta_deg = float(phi_deg), float(phi_b_deg), float(beta_deg)
    if not 0.0 < phi_deg < 90.0:
        raise ValueError(f"phi_deg must be in (0, 90) degrees, got {phi_deg!r}")
    if not 0.0 <= phi_b_deg <= phi_deg:
        raise ValueError(f"phi_b_deg must be in [0, phi_deg={phi_deg!r}] degrees, got {phi_b_deg!r}")
    if not math.isfinite(beta_deg):
        raise ValueError(f"beta_deg must be finite (degrees), got {beta_deg!r}")
    phi, phi_b, beta = math.radians(phi_deg), math.radians(phi_b_deg), math.radians(beta_deg)
    psi_b = 0.5 * math.asin(min(1.0, math.sin(phi_b) / math.sin(phi))) - 0.5 * phi_b

    def residual(alpha):
        psi_0 = 0.5 * math.asin(max(-1.0, min(1.0, math.sin(alpha) / math.sin(phi)))) - 0.5 * alpha
        return alpha + beta - psi_b + psi_0

    if residual(-phi) > 0.0 or residual(phi) < 0.0:
        raise ValueError(f"no critical taper in (-phi, phi) for phi={phi_deg!r}, phi_b={phi_b_deg!r}, "
                         f"beta={beta_deg!r} degrees")
    return math.degrees(brentq(residual, -phi, phi, xtol=1e-14, rtol=1e-14))


def _geometry(phi_b: float, cells: int, shortening: float, p=TAPER) -> dict:
    """Cell size and a box that holds the wedge after ``shortening`` (m).

    The box is sized from the critical wedge of the same area (length
    ``sqrt(2 S h / tan alpha_c)``) with room for a wedge twice as steep; the
    block's top is three cells below the box's top.
    """
    hs = p["sand_thickness"]
    dx = hs / cells
    # sizing only: a base with (nearly) no friction is sized as a 1-degree wedge
    tan_a = math.tan(math.radians(max(1.0, critical_taper_angle(p["friction_angle"], phi_b))))
    length = math.sqrt(2.0 * shortening * hs / tan_a)
    nx = math.ceil((shortening + 1.2 * length + 1.5 * hs) / dx) + 1
    rise = max(2.0 * length * tan_a, hs)
    ny = math.ceil((hs + rise + 0.5 * hs) / dx)
    return dict(dx=dx, nx=nx, ny=ny, width=nx * dx, height=ny * dx, block_top=(ny - 3) * dx)


def _taper_model(phi_b: float, cells: int, shortening: float, p=TAPER) -> tuple[Model, dict]:
    """The sandbox (module docstring) before shortening, and its geometry."""
    geo = _geometry(phi_b, cells, shortening, p)
    hs, dx, top = p["sand_thickness"], geo["dx"], geo["block_top"]
    grid = StaggeredGrid(geo["nx"], geo["ny"], geo["width"], geo["height"])

    sand = Stratigraphy(hs, materials=(SAND,), above=AIR)
    block = Stratigraphy(top, materials=(BLOCK,), above=AIR)   # the backstop that pushes from the right
    sw = MarkerSwarm.regular(grid, p["markers_per_cell"], seed=0)
    sw.material[:] = np.where(sw.x > grid.x1 - dx, block.materials_at(sw.y, sw.material),
                              sand.materials_at(sw.y, sw.material))
    cohesion = p["cohesion_fraction"] * p["density"] * p["gravity"] * hs
    eta = p["max_viscosity"]

    sand_law = {"law": "composite", "eta_min": p["min_viscosity"], "eta_max": eta,
            "creep": [{"law": "constant", "eta0": eta}],
            "yield": {"law": "drucker-prager", "cohesion": cohesion, "friction_angle": p["friction_angle"]}}
    mats = MaterialTable([
        Material("sticky_air", density=p["air_density"], thermal_conductivity=1.0, heat_capacity=1.0,
                 viscosity=p["air_viscosity"]),
        Material("sand", density=p["density"], thermal_conductivity=1.0, heat_capacity=1.0, viscosity=eta,
                 rheology=sand_law),
        Material("backstop", density=p["density"], thermal_conductivity=1.0, heat_capacity=1.0, viscosity=eta)])
    v, yc = p["velocity"], grid.y_centres
    right = np.where(yc < top, -v, 0.0)   # the block slides over the frictional base
    bc = BoundaryConditions(left="free_slip", right=Side("free_slip", normal_velocity=right),
                            bottom=Side("friction", friction_angle=phi_b),
                            top=Side("free_slip", normal_velocity=-right.sum() * grid.dy / grid.width),
                            pressure="point", pressure_value=0.0, pressure_cell=(-1, 0))
    stokes = StokesFlow(bc=bc, gravity=p["gravity"], solver=p["solver"], fssa=p["fssa"],
                        nonlinear_tolerance=p["nonlinear_tolerance"], max_picard=p["max_picard"],
                        viscosity_mean=p["viscosity_mean"], viscosity_stencil=p["viscosity_stencil"],
                        nonlinear_solver=p["nonlinear_solver"], picard_acceleration=p["picard_acceleration"])
    # the cells along the right side hold the block that entered within the last steps, or the air above it
    population = PopulationControl(min_per_cell=p["markers_per_cell"] // 2, per_cell=p["markers_per_cell"], seed=1,
                                   inflow=[Inflow("right", stratigraphy=block)])
    model = Model(grid, sw, mats, stokes=stokes, population=population, courant=p["courant"])
    geo.update(cohesion=cohesion, block_front=grid.x1 - dx)
    return model, geo


def surface_profile(model: Model, materials=(SAND,)) -> tuple[np.ndarray, np.ndarray]:
    """Column integral of the fraction of each cell's markers whose material is in ``materials``.

    Returns the cell-centre x (m) and the thickness (m) per column: with the
    sand, the height of the sand surface above the base.
    """
    grid, sw = model.grid, model.markers
    ix = np.clip(((sw.x - grid.x0) / grid.dx).astype(np.int64), 0, grid.nx - 1)
    iy = np.clip(((sw.y - grid.y0) / grid.dy).astype(np.int64), 0, grid.ny - 1)
    cell = iy * grid.nx + ix
    total = np.bincount(cell, minlength=grid.n_cells)
    inside = np.bincount(cell, weights=np.isin(sw.material, materials).astype(float), minlength=grid.n_cells)
    fraction = np.divide(inside, total, out=np.zeros(grid.n_cells), where=total > 0).reshape(grid.ny, grid.nx)
    return grid.x_centres.copy(), fraction.sum(axis=0) * grid.dy


def surface_slope(x, h, block_front: float, initial_surface: float, threshold: float, window=(0.2, 0.8)) -> dict:
    """Least-squares surface slope of the wedge between its toe and ``block_front`` (m).

    Parameters
    ----------
    x, h : ndarray
        Column centres and surface heights (m), from :func:`surface_profile`.
    block_front : float
        x of the backstop's face (m); the wedge lies at smaller x.
    initial_surface : float
        Height of the undeformed surface (m).
    threshold : float
        The toe is the first column, from the backstop towards the foreland,
        at most this much (m) above ``initial_surface``.
    window : tuple of float
        Fit window as fractions of the wedge length from the toe.

    Returns
    -------
    dict
        ``slope_deg`` (the surface rises towards the backstop for a positive
        slope; NaN with fewer than 3 columns in the window), ``toe_m``,
        ``wedge_length_m``, ``window_m`` (x range), ``columns`` and
        ``rms_m`` (residual of the line).
    """
    x, h = np.asarray(x, dtype=float), np.asarray(h, dtype=float)
    dx = x[1] - x[0]
    last = int(np.searchsorted(x, block_front - dx)) - 1   # last column wholly in front of the backstop
    flat = np.nonzero(h[: last + 1] <= initial_surface + threshold)[0]
    toe_index = int(flat[-1]) if flat.size else 0
    toe = x[toe_index]
    length = block_front - toe
    lo, hi = toe + window[0] * length, toe + window[1] * length
    sel = (x >= lo) & (x <= hi) & (np.arange(x.size) <= last)
    out = dict(toe_m=float(toe), wedge_length_m=float(length), window_m=[float(lo), float(hi)],
               columns=int(sel.sum()), slope_deg=float("nan"), rms_m=float("nan"))
    if sel.sum() >= 3:
        coef, res, *_ = np.polyfit(x[sel], h[sel], 1, full=True)
        out["slope_deg"] = float(np.degrees(np.arctan(coef[0])))
        out["rms_m"] = float(np.sqrt(res[0] / sel.sum())) if res.size else 0.0
    return out


def run_taper(phi_b: float, cells: int, shortening: float, samples=(), p=TAPER) -> dict:
    """Shorten the sandbox (module docstring) and measure the wedge's surface slope as it grows.

    Parameters
    ----------
    phi_b : float
        Friction angle of the base (degrees), in [0, ``friction_angle``].
    cells : int
        Cells per sand thickness (>= 2).
    shortening : float
        Backstop displacement in sand thicknesses, > 0.
    samples : sequence of float, optional
        Shortenings (sand thicknesses) at which the slope is sampled on the way
        (``shortening`` itself always is).
    p : dict, optional
        The set-up, :data:`TAPER`.

    Returns
    -------
    dict
        ``measurement`` (:func:`surface_slope` after ``shortening``), ``history``
        (per sample: shortening, slope in degrees, wedge length and highest
        surface in sand thicknesses), ``steps``, ``picard_mean_iterations``,
        ``picard_converged_fraction`` (fraction of steps whose Picard iterations
        met ``nonlinear_tolerance``), ``solves_per_step`` (linear systems of
        each step), ``flow_s`` (each step's Stokes phase and its viscosity
        transfers, s), ``linear_solve_s`` and ``linear_solve_equivalents``
        (:func:`~litholab.verify.solver_cost.linear_solve_seconds`; each step's ``flow_s`` over it),
        ``wedge_below_block_top``, ``geometry`` (m) and the ``model``.

    Time steps move the backstop at most half a cell; the model's Courant
    limit (``courant`` cells for the fastest marker, sticky air in front of the
    backstop) may shorten them.
    """
    if isinstance(cells, bool) or int(cells) != cells or cells < 2:
        raise ValueError(f"cells must be an integer >= 2 cells per sand thickness, got {cells!r}")
    if not shortening > 0:
        raise ValueError(f"shortening must be > 0 sand thicknesses, got {shortening!r}")
    cells = int(cells)
    hs, v = p["sand_thickness"], p["velocity"]
    model, geo = _taper_model(phi_b, cells, shortening * hs, p)
    max_dt = 0.5 * geo["dx"] / v  # the backstop moves at most half a cell per step
    stops = sorted({float(s) for s in samples if 0 < s < shortening} | {float(shortening)})
    iterations, converged, history, flow_s = [], [], [], []

    def measure():
        x, h = surface_profile(model)
        return surface_slope(x, h, geo["block_front"] - v * model.time, hs, p["toe_threshold"] * hs,
                             p["fit_window"]), h

    for stop in stops:
        end = stop * hs / v
        while model.time < end * (1 - 1e-12):
            report = model.step(min(max_dt, end - model.time))
            iterations.append(report.info["picard_iterations"])
            converged.append(report.info["picard_converged"])
            flow_s.append(report.timings["stokes"] + report.timings["transfers"])
        m, h = measure()
        history.append(dict(shortening_per_thickness=stop, slope_deg=m["slope_deg"],
                            wedge_length_per_thickness=m["wedge_length_m"] / hs,
                            max_height_per_thickness=float(h.max() / hs)))
    # the last stop is the full shortening: m and h are its measurement
    linear_s = linear_solve_seconds(model, max_dt)
    return dict(measurement=m, history=history, steps=len(iterations),
                picard_mean_iterations=float(np.mean(iterations)),
                picard_converged_fraction=float(np.mean(converged)),
                solves_per_step=[int(i) for i in iterations], flow_s=flow_s, linear_solve_s=linear_s,
                linear_solve_equivalents=[t / linear_s for t in flow_s],
                wedge_below_block_top=bool(h.max() < geo["block_top"] - geo["dx"]),
                geometry=geo, model=model)


def critical_taper(quick: bool) -> list[Record]:
    """Surface slope of a wedge shortened over a frictional base against Dahlen's critical taper, two bases."""
    p, run = TAPER, RUNS[bool(quick)]
    records = []
    for phi_b in BASAL_FRICTION_ANGLES:
        alpha_c = critical_taper_angle(p["friction_angle"], phi_b)
        out, wall = timed(run_taper, phi_b, run["cells_per_thickness"], run["shortening"], run["samples"], p)
        m, geo = out["measurement"], out["geometry"]
        hs = p["sand_thickness"]
        records.append(Record(
            case="critical_taper", group=GROUP, method=f"drucker-prager/phi_b={phi_b:g}",
            resolution=[geo["nx"], geo["ny"]], metric="slope_error_deg", value=m["slope_deg"], reference=alpha_c,
            error=abs(m["slope_deg"] - alpha_c), wall_s=wall, order=None, extra=dict(
                friction_angle_deg=p["friction_angle"], basal_friction_angle_deg=phi_b,
                shortening_m=run["shortening"] * hs, shortening_per_thickness=run["shortening"],
                sand_thickness_m=hs, base="friction side: tau = tan(phi_b) sigma_n where sliding",
                cells_per_thickness=run["cells_per_thickness"], cell_size_m=geo["dx"],
                cohesion_Pa=geo["cohesion"], slope_measurement=(
                    "least-squares line through the sand surface (column integral of the sand "
                    f"marker fraction) from {p['fit_window'][0]:g} to {p['fit_window'][1]:g} of the wedge length "
                    f"from the toe (first column within {p['toe_threshold']:g} sand thicknesses of the initial "
                    "surface) to the backstop"),
                fit_window_m=m["window_m"], fit_columns=m["columns"], fit_rms_m=m["rms_m"],
                wedge_length_m=m["wedge_length_m"],
                slope_vs_shortening=out["history"], steps=out["steps"],
                picard_mean_iterations=out["picard_mean_iterations"],
                picard_converged_fraction=out["picard_converged_fraction"],
                nonlinear_tolerance=p["nonlinear_tolerance"], max_picard=p["max_picard"],
                nonlinear_solver=p["nonlinear_solver"], picard_acceleration=p["picard_acceleration"],
                **cost_summary(out["solves_per_step"], out["flow_s"], out["linear_solve_s"]),
                wedge_below_block_top=out["wedge_below_block_top"])))
    return records
