"""The Landlab processes a scene runs on its map, each with ``run_one_step(dt)`` (dt in years).

The scenes build the ones their ``[flow]``, ``[fluvial]`` and ``[hillslope]``
sections name, in that order, with :func:`map_eroders`:

* ``FlowAccumulator`` (flow directions, drainage area) through
  :class:`RouteFlow`, since it takes no time step;
* ``FastscapeEroder`` with ``K_sp`` the surface rock's ``rock__erodibility``
  field, which the litholab components keep up to date;
* ``LinearDiffuser``.

These Landlab components keep no state of their own between steps besides the
grid's fields (a restart restores the fields).
"""

from __future__ import annotations

from collections.abc import Mapping


class RouteFlow:
    """``FlowAccumulator(grid, **options)`` as a timed step: routes flow and accumulates drainage area."""

    def __init__(self, grid, **options):
        from landlab.components import FlowAccumulator

        self.component = FlowAccumulator(grid, **options)

    def run_one_step(self, dt: float) -> None:
        """Route the flow on the current topography (``dt`` in yr is not used)."""
        self.component.run_one_step()


def map_eroders(grid, flow: Mapping | None, fluvial: Mapping | None, hillslope: Mapping | None) -> list:
    """``[(name, step), ...]`` of the processes named (None: not built), in the order they run."""
    from landlab.components import FastscapeEroder, LinearDiffuser

    steps = []
    if flow is not None:
        steps.append(("flow", RouteFlow(grid, **flow)))
    if fluvial is not None:
        steps.append(("fluvial", FastscapeEroder(grid, K_sp="rock__erodibility", **fluvial)))
    if hillslope is not None:
        steps.append(("hillslope", LinearDiffuser(grid, **hillslope)))
    return steps


__all__ = ["RouteFlow", "map_eroders"]
