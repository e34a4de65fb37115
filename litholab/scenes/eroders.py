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
* ``LinearDiffuser``;
* below the sea level of ``[sea]``, Landlab's ``SimpleSubmarineDiffuser``
  (:mod:`litholab.scenes.marine`);
* with a sediment cover (SPACE), :class:`SettleCover` last, so that the
  diffusers' change of the topography goes into ``soil__depth``.

These Landlab components keep no state of their own between steps besides the
grid's fields (a restart restores the fields).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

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


class SpaceEroder:
    """Landlab's ``SpaceLargeScaleEroder`` (Shobe et al. 2017) on the map's sediment cover ``soil__depth``.

    SPACE keeps ``topographic__elevation = bedrock__elevation + soil__depth``
    and rebuilds the topography from the two at every step, so a change that
    another process made to the topography alone would be undone. At the
    start of each step the topography's change since SPACE last ran (hillslope
    or marine diffusion) is therefore put into the cover: a rise is deposited
    sediment, a fall strips the cover first and then the bedrock below it.
    Tectonics moves ``bedrock__elevation`` with the topography
    (:class:`~litholab.components.LithosphereSection` does), so it is not
    counted as cover. ``soil__depth`` (m) starts at zero unless the map has it.

    Parameters
    ----------
    grid : landlab.RasterModelGrid
        The map, with ``topographic__elevation`` (m) and routed flow.
    options : mapping
        ``m_sp``, ``n_sp``, ``v_s`` (m/yr), ``F_f``, ``phi`` (porosity of the
        deposit), ``H_star`` (m, the cover that shields the bedrock), ``K_sed``
        (1/yr, or None: the surface rock's ``rock__erodibility``). The
        bedrock's erodibility ``K_br`` is ``rock__erodibility``.
    """

    def __init__(self, grid, options: Mapping):
        from landlab.components import SpaceLargeScaleEroder

        f = grid.at_node
        z = f["topographic__elevation"]
        soil = f["soil__depth"] if "soil__depth" in f else grid.add_zeros("soil__depth", at="node", units="m")
        if "bedrock__elevation" not in f:
            grid.add_field("bedrock__elevation", z - soil, at="node", units="m")
        self.grid = grid
        self.router = None        # the map's FlowAccumulator, for the sub-steps (map_eroders sets it)
        k_sed = "rock__erodibility" if options["K_sed"] is None else options["K_sed"]
        self.component = SpaceLargeScaleEroder(
            grid, K_sed=k_sed, K_br="rock__erodibility", F_f=options["F_f"], phi=options["phi"],
            H_star=options["H_star"], v_s=options["v_s"], m_sp=options["m_sp"], n_sp=options["n_sp"])
        # Landlab 2.11's constructor stores a field name as the string itself; its setters resolve it
        # to the field (held by reference, so the section's updates of rock__erodibility reach it)
        self.component.K_br = "rock__erodibility"
        self.component.K_sed = k_sed

    #: Largest fraction of a link that a knickpoint crosses in one sub-step (Landlab's SPACE has no
    #: adaptive time stepper; its sediment erosion is explicit in the slope).
    COURANT = 0.5

    def substeps(self, dt: float) -> int:
        """Sub-steps of ``dt`` (yr) that keep the stream-power celerity ``K q^m S^(n-1)`` under :attr:`COURANT`.

        For ``n = 1`` a knickpoint moves upstream at ``c = K q^m`` (m/yr); the
        explicit sediment erosion of SPACE is stable while ``c dt`` stays
        below a link length (the Courant condition of the stream-power
        advection equation), larger ``dt`` grows the relief without bound.
        """
        c = self.component
        f = self.grid.at_node
        q = np.asarray(f["surface_water__discharge"], dtype=float)
        k = np.maximum(np.broadcast_to(c.K_sed, q.shape), np.broadcast_to(c.K_br, q.shape))
        slope = np.abs(np.asarray(f["topographic__steepest_slope"], dtype=float))
        core = self.grid.core_nodes
        celerity = k[core] * q[core] ** c._m_sp * slope[core] ** (c._n_sp - 1.0)
        links = self.grid.length_of_d8 if hasattr(self.grid, "length_of_d8") else None
        length = float(np.min(links)) if links is not None else float(self.grid.dx)
        worst = float(np.max(celerity, initial=0.0)) * dt / (self.COURANT * length)
        return max(1, int(np.ceil(worst)))

    def run_one_step(self, dt: float) -> None:
        """Put the other processes' change into the cover, then erode and deposit over ``dt`` (yr) in sub-steps.

        The flow is routed again before every sub-step after the first (by
        :attr:`router`, the map's ``FlowAccumulator``, when the scene has
        one): with the receivers of the step's start a node can cut below
        the receiver it had, and the relief then grows without bound.
        """
        settle_cover(self.grid)
        n = self.substeps(dt)
        for k in range(n):
            if k and self.router is not None:
                self.router.run_one_step()
            self.component.run_one_step(dt / n)


def settle_cover(grid) -> None:
    """Put the topography's change since ``bedrock__elevation + soil__depth`` was last true into the cover.

    A rise is deposited sediment (``soil__depth`` grows); a fall strips the
    cover first and the bedrock below it once the cover is gone; after it
    ``topographic__elevation = bedrock__elevation + soil__depth`` at every
    core node (m).
    """
    f, core = grid.at_node, grid.core_nodes
    z, soil, rock = f["topographic__elevation"], f["soil__depth"], f["bedrock__elevation"]
    soil[core] = np.maximum(z[core] - rock[core], 0.0)
    rock[core] = z[core] - soil[core]


class SettleCover:
    """The last map process with a sediment cover: :func:`settle_cover` after the diffusers (dt unused)."""

    def __init__(self, grid):
        self.grid = grid

    def run_one_step(self, dt: float) -> None:
        """Put the diffusers' change of the topography into the cover (``dt`` in yr is not used)."""
        settle_cover(self.grid)


register("fluvial_eroder", "FastscapeEroder", fastscape_eroder,
         description="detachment-limited stream power (Braun & Willett 2013): what it erodes leaves the map")
register("fluvial_eroder", "ErosionDeposition", erosion_deposition,
         description="erosion and deposition by settling sediment flux (Davy & Lague 2009): basins fill")
register("fluvial_eroder", "SpaceLargeScaleEroder", SpaceEroder,
         description="bedrock erosion under a sediment cover (soil__depth) that rivers entrain and deposit "
                     "(Shobe et al. 2017): basins fill, the cover shields the bedrock")


def map_eroders(grid, flow: Mapping | None, fluvial: Mapping | None, hillslope: Mapping | None,
                marine: Mapping | None = None, clock=None) -> list:
    """``[(name, step), ...]`` of the processes named (None: not built), in the order they run.

    ``marine`` is a checked ``[sea]`` table
    (:func:`litholab.scenes.marine.check_sea`) and ``clock() -> t`` (yr) the
    run's time, for :class:`~litholab.scenes.marine.MarineDiffusion`.
    """
    from landlab.components import LinearDiffuser

    from litholab.scenes.marine import MarineDiffusion

    steps = []
    if flow is not None:
        steps.append(("flow", RouteFlow(grid, **flow)))
    if fluvial is not None:
        build = choose("fluvial_eroder", fluvial["eroder"], "[fluvial] eroder")
        eroder = build(grid, fluvial)
        if hasattr(eroder, "router") and flow is not None:     # an eroder that sub-steps routes the flow again
            eroder.router = steps[0][1].component
        steps.append(("fluvial", eroder))
    if hillslope is not None:
        steps.append(("hillslope", LinearDiffuser(grid, **hillslope)))
    if marine is not None:
        steps.append(("marine", MarineDiffusion(grid, marine, clock)))
    if "bedrock__elevation" in grid.at_node and len(steps) > 1 and steps[-1][0] != "fluvial":
        steps.append(("cover", SettleCover(grid)))
    return steps


__all__ = ["RouteFlow", "SettleCover", "SpaceEroder", "erosion_deposition", "fastscape_eroder", "map_eroders",
           "settle_cover"]
