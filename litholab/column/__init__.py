"""The 1D exhumation column: rock and heat moving up to an eroding surface, batched over columns.

Frame and units
---------------
Depth ``z`` (m) is measured **down** from the surface; nodes ``z_i = i dz``,
``i = 0 .. nlev-1``, are fixed relative to the surface. Rock moves **up** at the
exhumation rate ``v`` (m/s inside the core; scenes give mm/yr, see
:data:`~litholab.column.exhumation.MM_PER_YR`); ``v < 0`` is deposition: the
sediment material enters at the surface at the surface temperature and rock
leaves through the base. Temperatures are in **kelvin** (K) throughout the
core, as in the 2D core; the Landlab component
:class:`~litholab.components.LithosphereColumns` and the column scene take and
give degC and convert once, by :data:`litholab.ZERO_CELSIUS` (273.15 K). Every array
has a leading column axis, shape ``(ncol, nlev)``; a single column is
``ncol = 1``; the rate may differ per column and per step.

Public API
----------
``Column(materials, *, thickness, nodes, layers, interfaces=(), ncol=1,
exhumation_rate=0.0, thermal="implicit", advection="centred", transport=None,
integrator="rk4", markers_per_cell=40, min_markers_per_cell=5,
top_temperature=273.15, base="temperature", base_value=1573.15,
heat_production=False, sediment=None, substep=False, initial_temperature=None,
threads=None, parallel=None)`` (:mod:`litholab.column.model`).

    ``step(dt, exhumation_rate=None)`` advances all columns by ``dt`` seconds
    (a per-column rate in m/s for this step overrides the model's history);
    ``run(dt, nsteps, progress=, callback=, every=)`` (fused into one numba
    call when only temperature changes); ``stability(dt)``;
    ``surface_heat_flow()`` (W/m^2, (ncol,)); ``surface_material(depth=0.0)``
    (material id of the rock at a depth below the surface: exact with
    interface tracking, the nearest marker's with markers, the dominant
    material of the nearest node with upwind transport; sediment above it);
    ``diffusivity``. State:
    ``temperature`` (ncol, nlev) K, ``time`` s, ``depth`` (nlev,) m, ``dz``,
    ``fractions`` (ncol, nmat, nlev) material volume fractions (computed on
    request with interface tracking), ``material`` (dominant id, (ncol,
    nlev)), ``properties`` dict of (ncol, nlev) arrays ``density``,
    ``thermal_conductivity``, ``heat_capacity``, ``rho_c`` and -- only with
    ``heat_production=True`` -- ``heat_production``; ``markers`` (a
    :class:`ColumnMarkers` or None), ``interfaces`` (an
    :class:`InterfaceTracker` or None), ``rock_transport`` (the
    :class:`~litholab.column.transport.Transport`). ``top_temperature`` and
    ``base_value`` are (ncol,) arrays the caller may change between steps.
    Node state is stored level-major, ``(nlev, ncol)``; ``temperature`` and
    ``properties`` are ``(ncol, nlev)`` views of it, updated in place by each
    step (copy to keep a profile).

Swappable families (:mod:`litholab.registry`), chosen by name:
    ``thermal_scheme`` (``thermal=``; :mod:`litholab.theta`), ``integrator``
    (``integrator=``; :mod:`litholab.integrators`, the rock displacement over
    a step, :func:`stage_velocity`), ``transport`` (``transport=``;
    :mod:`litholab.column.transport`: ``markers``, ``upwind``, ``interface``
    behind one :class:`~litholab.column.transport.Transport` shape).

Large batches (the Landlab component's 10^4 columns): one step is
    allocation-free -- :func:`~litholab.column.thermal.theta_update` assembles
    and solves the theta scheme level by level with the columns innermost
    (SIMD, blocks of ``BLOCK`` columns over numba threads, in place, scratch
    from ``thermal_work``), and interface tracking updates only the node
    properties an interface swept through
    (:meth:`InterfaceTracker.step_and_mix`), with no (ncol, nmat, nlev)
    fractions. Batches below ``parallel.min_nodes`` nodes
    (:class:`litholab.parallel.ParallelPolicy`), and ``threads=1``, run the
    thermal step on one thread (``theta_update_serial`` and the serial mixing
    kernels for small batches): no worker threads to wake at every step;
    ``threads=k`` caps numba's pool.
Thermal kernels (:mod:`litholab.column.thermal`):
    ``ADVECTION_SCHEMES`` (centred, upwind), ``thermal_step(...)`` (validated
    batch step), ``theta_step(...)`` (no checks, (ncol, nlev) arrays),
    ``theta_update(...)`` (the level-major in-place numba kernel behind both),
    ``theta_run`` (fixed-coefficient steps in one call),
    ``solve_tridiagonal`` (numba batch Thomas), ``explicit_dt_limit``,
    ``stability_numbers``, ``check_cell_peclet``.
Rock type: every transport yields material volume fractions (ncol, nmat, nlev):
    ``upwind_fractions(fractions, velocity, dz, dt, base_material,
    top_material)`` (upwind finite differences on the donor-cell kernel of
    :mod:`litholab.eulerian`, in place);
    ``ColumnMarkers.step(displacement) -> fractions`` (one fused pass: move,
    delete leavers, weigh; lattice injection at the inflow boundary; refill of
    cells below the minimum; weighted marker -> node averaging, Gerya 2019, ch. 8),
    ``counts_per_cell()``, ``interpolate(node_values)``, ``material_at(depth)``
    (the nearest marker's material);
    ``InterfaceTracker.step(displacement)``, ``fractions(dz, nlev, nmat)``
    (1D interface tracking, exact control-volume shares), ``mix(dz, values,
    out)`` / ``step_and_mix(displacement, dz, values, out)`` (node properties
    straight from the layers), ``material_at(depth)``;
    ``PropertyMixer(materials, heat_production)(fractions)`` -> node
    properties (``values`` (nprop, nmat), ``mix_into(fractions, out)``
    level-major, ``as_dict``); ``dominant_material(fractions)``.
Exhumation: ``ExhumationRate(rate, ncol, times=None)`` (constant, callable or
    table), ``stage_velocity(rate, t, dt, integrator)``, ``MM_PER_YR``.
Analytic references (:mod:`litholab.column.analytic`): ``steady_geotherm``,
    ``transient_exhumation``, ``interface_width``.
Output: :mod:`litholab.io.column` (``column_snapshot(column)``, an xarray
    Dataset over (column, depth) with CF attributes, only the fields that
    exist, and ``column_marker_snapshot(column)``); the scene runner is
    :mod:`litholab.scenes.column` (``build(scene)``, ``run(scene, out_dir, *,
    progress)``).
"""

from .analytic import interface_width, steady_geotherm, transient_exhumation
from .exhumation import MM_PER_YR, ExhumationRate, stage_velocity
from .interface import InterfaceTracker
from .markers import ColumnMarkers
from .model import Column
from .thermal import (
    ADVECTION_SCHEMES,
    BASE_CONDITIONS,
    check_cell_peclet,
    explicit_dt_limit,
    solve_tridiagonal,
    stability_numbers,
    thermal_step,
    thermal_work,
    theta_step,
    theta_update,
)
from .transport import ColumnLayout, PropertyMixer, Transport, dominant_material, upwind_fractions

__all__ = [
    "ADVECTION_SCHEMES", "BASE_CONDITIONS", "Column", "ColumnLayout", "ColumnMarkers", "ExhumationRate",
    "InterfaceTracker", "MM_PER_YR", "PropertyMixer", "Transport", "check_cell_peclet",
    "dominant_material", "explicit_dt_limit", "interface_width", "solve_tridiagonal", "stability_numbers",
    "stage_velocity", "steady_geotherm", "theta_step", "theta_update", "thermal_step", "thermal_work",
    "transient_exhumation", "upwind_fractions",
]
