"""The Landlab processes a scene runs on its map, each with ``run_one_step(dt)`` (dt in years).

The scenes build the ones their ``[flow]``, ``[fluvial]`` and ``[hillslope]``
sections name, in that order, with :func:`map_eroders`:

* ``FlowAccumulator`` (flow directions, drainage area) through
  :class:`RouteFlow`, since it takes no time step;
* the river incision of ``[fluvial] eroder`` (family ``fluvial_eroder``),
  its erodibility the surface rock's ``rock__erodibility`` field, which the
  litholab components keep up to date: ``FastscapeEroder`` (detachment
  limited: what it erodes leaves the map) or ``ErosionDeposition`` (Davy &
  Lague 2009: the sediment flux settles at ``v_s`` and deposits where the
  rivers lose capacity, so basins fill; the section turns the deposit into
  sediment markers);
* ``LinearDiffuser``.

These Landlab components keep no state of their own between steps besides the
grid's fields (a restart restores the fields).
"""

from __future__ import annotations

from collections.abc import Mapping

from litholab.registry import choose, register


class RouteFlow:
    """``FlowAccumulator(grid, **options)`` as a timed step: routes flow and accumulates drainage area."""

    def __init__(self, grid, **options):
        from landlab.components import FlowAccumulator

        self.component = FlowAccumulator(grid, **options)

    def run_one_step(self, dt: float) -> None:
        """Route the flow on the current topography (``dt`` in yr is not used)."""
        self.component.run_one_step()


def fastscape_eroder(grid, options: Mapping):
    """Landlab's ``FastscapeEroder`` (``m_sp``, ``n_sp``) with ``K_sp`` the surface rock's erodibility."""
    from landlab.components import FastscapeEroder

    return FastscapeEroder(grid, K_sp="rock__erodibility", m_sp=options["m_sp"], n_sp=options["n_sp"])


def erosion_deposition(grid, options: Mapping):
    """Landlab's ``ErosionDeposition`` (``m_sp``, ``n_sp``, ``v_s`` m/yr, ``F_f``) with ``K`` the surface rock's.

    It reads ``surface_water__discharge`` (m^3/yr, FlowAccumulator's, with
    the default unit runoff of 1 m/yr numerically the drainage area), so
    ``rock__erodibility`` keeps FastscapeEroder's numbers.
    """
    from landlab.components import ErosionDeposition

    return ErosionDeposition(grid, K="rock__erodibility", v_s=options["v_s"], F_f=options["F_f"],
                             m_sp=options["m_sp"], n_sp=options["n_sp"], solver="adaptive")


register("fluvial_eroder", "FastscapeEroder", fastscape_eroder,
         description="detachment-limited stream power (Braun & Willett 2013): what it erodes leaves the map")
register("fluvial_eroder", "ErosionDeposition", erosion_deposition,
         description="erosion and deposition by settling sediment flux (Davy & Lague 2009): basins fill")


def map_eroders(grid, flow: Mapping | None, fluvial: Mapping | None, hillslope: Mapping | None) -> list:
    """``[(name, step), ...]`` of the processes named (None: not built), in the order they run."""
    from landlab.components import LinearDiffuser

    steps = []
    if flow is not None:
        steps.append(("flow", RouteFlow(grid, **flow)))
    if fluvial is not None:
        build = choose("fluvial_eroder", fluvial["eroder"], "[fluvial] eroder")
        steps.append(("fluvial", build(grid, fluvial)))
    if hillslope is not None:
        steps.append(("hillslope", LinearDiffuser(grid, **hillslope)))
    return steps


__all__ = ["RouteFlow", "erosion_deposition", "fastscape_eroder", "map_eroders"]
