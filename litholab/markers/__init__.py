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
population
    :class:`PopulationControl` and :class:`Inflow`.

All kernels are numba ``@njit(cache=True)``; loops over more than
:data:`~litholab.markers.locate.PARALLEL_MIN_MARKERS` markers run on numba's
threads, smaller ones on the calling thread (no worker wake-ups, which stall
for milliseconds when the other core is busy).
"""

from .advect import SCHEMES, advect, advect_on_grid, courant_dt
from .interpolate import MEANS, grid_to_markers, markers_to_grid
from .locate import cell_ids, check_positions, markers_per_cell, nearest_marker
from .population import Inflow, PopulationControl
from .swarm import MarkerSwarm, PropertySpec
from .velocity import VELOCITY_SCHEMES, marker_velocity

__all__ = [
    "MEANS", "SCHEMES", "VELOCITY_SCHEMES", "Inflow", "MarkerSwarm", "PopulationControl", "PropertySpec",
    "advect", "advect_on_grid", "cell_ids", "check_positions", "courant_dt", "grid_to_markers",
    "marker_velocity", "markers_per_cell", "markers_to_grid", "nearest_marker",
]
