"""The 2D marker-in-cell core: swarm, transfers, velocity, advection, population.

Modules
-------
swarm
    :class:`MarkerSwarm` (struct of arrays with a property schema) and its generators.
locate
    Family geometry, cell indices, position checks, markers per cell, nearest marker.
interpolate
    :func:`grid_to_markers` (bilinear) and :func:`markers_to_grid` (weighted averaging).
velocity
    :func:`marker_velocity` from staggered vx/vy, ``"bilinear"`` or ``"conservative"``.
advect
    :func:`advect` (callable velocity), :func:`advect_on_grid`, :func:`courant_dt`.
material_change
    :class:`MaterialChange`: new materials for some markers (erosion, deposition).
population
    :class:`PopulationControl`, :class:`Inflow` and the inflow :class:`Stratigraphy`.

All kernels are numba ``@njit(cache=True)``. Whether a loop runs on numba's
threads or on the calling thread (no worker wake-ups, which stall when the
other cores are busy) is decided by a :class:`~litholab.parallel.ParallelPolicy`
that the public functions take as ``parallel=`` (None:
:data:`litholab.parallel.DEFAULT`). Integrators, marker -> grid means and
velocity interpolations are registry families (``integrator``, ``marker_mean``,
``velocity_interpolation`` of :mod:`litholab.registry`): a user registers a
member and selects it by name.
"""

from .advect import SCHEMES, advect, advect_on_grid, courant_dt
from .interpolate import MEANS, MarkerMean, grid_to_markers, markers_to_grid
from .locate import cell_ids, check_positions, markers_per_cell, nearest_marker
from .material_change import MaterialChange
from .population import Inflow, PopulationControl, Stratigraphy
from .swarm import MarkerSwarm, PropertySpec
from .velocity import VELOCITY_SCHEMES, VelocityInterpolation, marker_velocity

__all__ = [
    "MEANS", "SCHEMES", "VELOCITY_SCHEMES", "Inflow", "MarkerMean", "MarkerSwarm", "MaterialChange",
    "PopulationControl", "PropertySpec", "Stratigraphy",
    "VelocityInterpolation",
    "advect", "advect_on_grid", "cell_ids", "check_positions", "courant_dt", "grid_to_markers",
    "marker_velocity", "markers_per_cell", "markers_to_grid", "nearest_marker",
]
