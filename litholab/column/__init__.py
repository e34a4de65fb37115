"""The 1D exhumation column (the lecture's erosion example), batched over columns.

Frame and units
---------------
Depth ``z`` (m) is measured **down** from the surface; nodes ``z_i = i dz``,
``i = 0 .. nlev-1``, are fixed relative to the surface. Rock moves **up** at the
exhumation rate ``v`` (m/s inside the core; scenes give mm/yr, see
:data:`~litholab.column.exhumation.MM_PER_YR`); ``v < 0`` is deposition: the
sediment material enters at the surface at the surface temperature and rock
leaves through the base. Temperatures are in degC. Every array has a leading
column axis, shape ``(ncol, nlev)``; a single column is ``ncol = 1``; the rate
may differ per column and per step.

Public API (what the Landlab component of issue 3 builds on)
-------------------------------------------------------------
``Column(materials, *, thickness, nodes, layers, interfaces=(), ncol=1,
exhumation_rate=0.0, thermal="implicit", advection="centred", transport=None,
integrator="rk4", markers_per_cell=40, min_markers_per_cell=5,
top_temperature=0.0, base="temperature", base_value=1300.0,
heat_production=False, sediment=None, substep=False, initial_temperature=None,
threads=None)`` (:mod:`litholab.column.model`). ``step(dt, exhumation_rate=None)``
    advances all columns by ``dt`` seconds (a per-column rate in m/s for this
    step overrides the model's history); ``run(dt, nsteps, progress=,
    callback=, every=)`` (fused into one numba call when only temperature
    changes); ``stability(dt)``; ``surface_heat_flow()`` (W/m^2, (ncol,));
    ``surface_material(depth=0.0)`` (material id of the rock at a depth below
    the surface, exact with interface tracking; sediment above it);
    ``diffusivity``. State: ``temperature`` (ncol, nlev) degC, ``time`` s,
    ``depth`` (nlev,) m, ``dz``, ``fractions`` (ncol, nmat, nlev) material
    volume fractions (computed on request with interface tracking),
    ``material`` (dominant id, (ncol, nlev)), ``properties`` dict of
    (ncol, nlev) arrays ``density``, ``thermal_conductivity``,
    ``heat_capacity``, ``rho_c`` and -- only with ``heat_production=True`` --
    ``heat_production``; ``markers`` (a :class:`ColumnMarkers` or None),
    ``interfaces`` (an :class:`InterfaceTracker` or None). ``top_temperature``
    and ``base_value`` are (ncol,) arrays the caller may change between steps.
    Node state is stored level-major, ``(nlev, ncol)``; ``temperature`` and
    ``properties`` are ``(ncol, nlev)`` views of it, updated in place by each
    step (copy to keep a profile).

Large batches (the Landlab component's 10^4 columns): one step is
    allocation-free -- :func:`~litholab.column.thermal.theta_update` assembles
    and solves the theta scheme level by level with the columns innermost
    (SIMD, blocks of ``BLOCK`` columns over numba threads, in place, scratch
    from ``thermal_work``), and interface tracking updates only the node
    properties an interface swept through
    (:meth:`InterfaceTracker.step_and_mix`), with no (ncol, nmat, nlev)
    fractions. Batches below ``PARALLEL_MIN_NODES`` nodes, and ``threads=1``,
    run on one thread (``theta_update_serial`` and the serial mixing
    kernels): no worker threads to wake at every step; ``threads=k`` caps
    numba's pool.
``TRANSPORTS = ("markers", "upwind", "interface")``; ``None`` for one layer.
Thermal kernels (:mod:`litholab.column.thermal`):
    ``THERMAL_SCHEMES`` (explicit / implicit / crank-nicolson -> theta),
    ``ADVECTION_SCHEMES`` (centred, upwind), ``thermal_step(...)`` (validated
    batch step), ``theta_step(...)`` (no checks, (ncol, nlev) arrays),
    ``theta_update(...)`` (the level-major in-place numba kernel behind both),
    ``solve_tridiagonal`` (numba batch Thomas), ``explicit_dt_limit``,
    ``stability_numbers``, ``check_cell_peclet``.
Rock type: every method yields material volume fractions (ncol, nmat, nlev):
    ``upwind_fractions(fractions, velocity, dz, dt, base_material,
    top_material)`` (lecture's upwind FD, numba, in place);
    ``ColumnMarkers.step(displacement) -> fractions`` (one fused pass: move,
    delete leavers, weigh; lattice injection at the inflow boundary; refill of
    cells below the minimum; lecture's weighted marker -> node averaging),
    ``counts_per_cell()``, ``interpolate(node_values)``;
    ``InterfaceTracker.step(displacement)``, ``fractions(dz, nlev, nmat)``
    (1D interface tracking, exact control-volume shares), ``mix(dz, values,
    out)`` / ``step_and_mix(displacement, dz, values, out)`` (node properties
    straight from the layers), ``material_at(depth)``;
    ``PropertyMixer(materials, heat_production)(fractions)`` -> node
    properties (``values`` (nprop, nmat), ``mix_into(fractions, out)``
    level-major, ``as_dict``); ``dominant_material(fractions)``.
Exhumation: ``ExhumationRate(rate, ncol, times=None)`` (constant, callable or
    table), ``stage_velocity(rate, t, dt, integrator)`` with ``INTEGRATORS =
    ("euler", "rk2", "rk4")``, ``MM_PER_YR``.
Analytic references (:mod:`litholab.column.analytic`): ``steady_geotherm``,
    ``transient_exhumation``, ``interface_width``.
Output (:mod:`litholab.column.output`): ``column_snapshot(column)`` (an
    xarray Dataset over (column, depth) with CF attributes, only the fields
    that exist) and ``marker_snapshot(column)``; the scene runner is
    :mod:`litholab.column.scene` (``run(scene, out_dir, *, progress)``).
"""

from .analytic import interface_width, steady_geotherm, transient_exhumation
from .exhumation import INTEGRATORS, MM_PER_YR, ExhumationRate, stage_velocity
from .interface import InterfaceTracker
from .markers import ColumnMarkers
from .model import TRANSPORTS, Column
from .thermal import (
    ADVECTION_SCHEMES, BASE_CONDITIONS, PARALLEL_MIN_NODES, THERMAL_SCHEMES, check_cell_peclet,
    explicit_dt_limit, solve_tridiagonal, stability_numbers, theta_step, theta_update, thermal_step, thermal_work,
)
from .transport import PropertyMixer, dominant_material, upwind_fractions

__all__ = [
    "ADVECTION_SCHEMES", "BASE_CONDITIONS", "Column", "ColumnMarkers", "ExhumationRate", "INTEGRATORS",
    "InterfaceTracker", "MM_PER_YR", "PARALLEL_MIN_NODES", "PropertyMixer", "THERMAL_SCHEMES", "TRANSPORTS",
    "check_cell_peclet", "dominant_material", "explicit_dt_limit", "interface_width", "solve_tridiagonal",
    "stability_numbers", "stage_velocity", "steady_geotherm", "theta_step", "theta_update", "thermal_step",
    "thermal_work", "transient_exhumation", "upwind_fractions",
]
