"""The Landlab processes a scene runs on its map, as small named steps.

Each step has ``run_one_step(dt)`` (dt in years) and a ``component``; the
scenes build the ones their ``[flow]``, ``[fluvial]`` and ``[hillslope]``
sections name, in that order, with :func:`map_eroders`:

* :class:`RouteFlow` -- ``FlowAccumulator`` (flow directions, drainage area;
  it takes no time step);
* :class:`StreamPower` -- ``FastscapeEroder`` with ``K_sp`` the surface rock's
  ``rock__erodibility`` field, which the litholab components keep up to date;
* :class:`Hillslope` -- ``LinearDiffuser``.

These Landlab components keep no state of their own between steps besides the
grid's fields (a restart restores the fields).
"""

from __future__ import annotations

from collections.abc import Mapping


class RouteFlow:
    """``FlowAccumulator(grid, **options)``: routes flow and accumulates drainage area; ``dt`` is unused."""

    def __init__(self, grid, **options):
        from landlab.components import FlowAccumulator

        self.component = FlowAccumulator(grid, **options)

    def run_one_step(self, dt: float) -> None:
        """Route the flow on the current topography (``dt`` in yr is not used)."""
        self.component.run_one_step()


class StreamPower:
    """``FastscapeEroder(grid, K_sp="rock__erodibility", **options)``: stream-power erosion by the surface rock."""

    def __init__(self, grid, **options):
        from landlab.components import FastscapeEroder

        self.component = FastscapeEroder(grid, K_sp="rock__erodibility", **options)

    def run_one_step(self, dt: float) -> None:
        """Erode for ``dt`` years."""
        self.component.run_one_step(dt)


class Hillslope:
    """``LinearDiffuser(grid, **options)``: linear hillslope diffusion."""

    def __init__(self, grid, **options):
        from landlab.components import LinearDiffuser

        self.component = LinearDiffuser(grid, **options)

    def run_one_step(self, dt: float) -> None:
        """Diffuse for ``dt`` years."""
        self.component.run_one_step(dt)


def map_eroders(grid, flow: Mapping | None, fluvial: Mapping | None, hillslope: Mapping | None) -> list:
    """``[(name, step), ...]`` of the processes named (None: not built), in the order they run."""
    steps = []
    for name, kind, options in (("flow", RouteFlow, flow), ("fluvial", StreamPower, fluvial),
                                ("hillslope", Hillslope, hillslope)):
        if options is not None:
            steps.append((name, kind(grid, **options)))
    return steps


__all__ = ["Hillslope", "RouteFlow", "StreamPower", "map_eroders"]
