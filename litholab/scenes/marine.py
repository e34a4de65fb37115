"""Sea level and the marine domain of a section scene: the ``[sea]`` table and Landlab's submarine diffusion.

``[sea]`` names a sea level and the marine transport below it:

``level``
    The sea level (m): a number, or a time series ``[[t, level], ...]`` (t in
    yr from the start, strictly increasing and >= 0; levels in m), linear
    between its points and constant beyond its ends. Default 0 m.
``wave_base``, ``shallow_water_diffusivity``, ``tidal_range``
    Landlab's ``SimpleSubmarineDiffuser`` (m, m^2/yr, m; defaults 60, 100,
    2): sediment diffuses below sea level with ``D0`` in the shallow water,
    decaying as ``exp(-(h - h_w) / h_w)`` below the wave base ``h_w``, and
    on land with a vanishing diffusivity.
``water_load``, ``water_density``
    Whether the water column loads the seafloor in the section's Stokes solve
    (default false) and its density (kg/m^3, default 1025): the section's
    nodes between the rock surface and the sea level take the water's
    density (:func:`litholab.model.surface_load.chain_density`).

The diffuser runs after the river and hillslope processes of each step, with
the sea level at the step's start (:class:`MarineDiffusion`). Landlab's
``water__depth`` (m, positive below sea level) marks what is submarine on the
map; the section file holds ``sea_level`` per snapshot, both of the
snapshot's time and topography (:meth:`MarineDiffusion.mark`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping

import numpy as np

from litholab.scenes.schema import Boolean, Key, Number, check_substeps, check_table, section_table

#: Keys of ``[sea]`` and their defaults.
SEA_SCHEMA = {"level": Key("any", 0.0), "wave_base": Number(60.0, "m", gt=0),
              "shallow_water_diffusivity": Number(100.0, "m2/yr", ge=0), "tidal_range": Number(2.0, "m", ge=0),
              "water_load": Boolean(False), "water_density": Number(1025.0, "kg/m3", gt=0)}


class SeaLevel:
    """A sea level in time: constant, or linear between the points of a series and constant beyond its ends.

    Parameters
    ----------
    times : array_like
        Strictly increasing times (yr from the start, >= 0).
    levels : array_like
        Sea level at ``times`` (m).

    Examples
    --------
    >>> s = SeaLevel([0.0, 1.0e6], [0.0, -100.0])
    >>> s(5.0e5), s(2.0e6)
    (-50.0, -100.0)
    """

    def __init__(self, times, levels):
        self.times = np.asarray(times, dtype=float)
        self.levels = np.asarray(levels, dtype=float)

    def __call__(self, t: float) -> float:
        """The sea level (m) at ``t`` (yr)."""
        return float(np.interp(t, self.times, self.levels))


def sea_level(value, where: str = "scene [sea] level") -> SeaLevel:
    """Check a sea level as a scene gives it (a number or ``[[t yr, level m], ...]``); return the :class:`SeaLevel`.

    Raises
    ------
    ValueError, TypeError
        A level that is not a finite number, a series that is empty or not of
        pairs, a time that is not finite and >= 0, or times that do not
        increase; the message names ``where``.

    Examples
    --------
    >>> sea_level([[0.0, 0.0], [2.0e6, -120.0]])(1.0e6)
    -60.0
    >>> sea_level(float("nan"))
    Traceback (most recent call last):
    ...
    ValueError: scene [sea] level must be a finite number of m or a series [[t yr, level m], ...], got nan
    """
    expected = "a finite number of m or a series [[t yr, level m], ...]"
    if isinstance(value, bool):
        raise TypeError(f"{where} must be {expected}, got {value!r}")
    if isinstance(value, (int, float)):
        if not math.isfinite(value):
            raise ValueError(f"{where} must be {expected}, got {value!r}")
        return SeaLevel([0.0], [float(value)])
    if not isinstance(value, (list, tuple)) or not value:
        raise TypeError(f"{where} must be {expected}, got {value!r}")
    pairs = []
    for k, point in enumerate(value):
        ok = (isinstance(point, (list, tuple)) and len(point) == 2
              and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in point))
        if not ok or not all(math.isfinite(v) for v in point):
            raise ValueError(f"{where} point {k} must be a pair [t yr, level m] of finite numbers, got {point!r}")
        pairs.append((float(point[0]), float(point[1])))
    times = np.array([p[0] for p in pairs])
    if times[0] < 0.0:
        raise ValueError(f"{where} times must be >= 0 yr (from the start of the run), got {float(times[0])!r}")
    if np.any(np.diff(times) <= 0.0):
        raise ValueError(f"{where} times must increase strictly, got {times.tolist()}")
    return SeaLevel(times, [p[1] for p in pairs])


def check_sea(scene: Mapping, dt: float, spacing: float) -> dict | None:
    """The checked ``[sea]`` table (None without one); refuses a ``dt`` the diffuser would split too finely.

    Returns ``{"level": SeaLevel, "wave_base": m, "shallow_water_diffusivity":
    m^2/yr, "tidal_range": m}``. The diffuser (a ``LinearDiffuser``) takes
    explicit sub-steps of ``0.15 dx^2 / D0``; ``dt`` (yr) may not need more than
    :data:`~litholab.scenes.schema.MAX_SUBSTEPS` of them.
    """
    if "sea" not in scene:
        return None
    v = check_table("sea", section_table(scene, "sea"), SEA_SCHEMA)
    v["level"] = sea_level(v["level"])
    d0 = v["shallow_water_diffusivity"]
    stable = 0.15 * spacing * spacing / d0 if d0 > 0 else math.inf
    check_substeps(dt / stable, f"[time] dt = {dt:g} yr with [sea] shallow_water_diffusivity = {d0:g} m2/yr on "
                                f"[grid] spacing = {spacing:g} m (the diffuser's stable step {stable:.4g} yr)")
    return v


class MarineDiffusion:
    """Landlab's ``SimpleSubmarineDiffuser`` at the sea level of the step's start, as a timed map process.

    Parameters
    ----------
    grid : landlab.RasterModelGrid
        The map, with ``topographic__elevation`` (m).
    sea : mapping
        The checked ``[sea]`` table (:func:`check_sea`).
    clock : callable
        ``clock() -> t`` (yr): the run's time at the start of the step.
    """

    def __init__(self, grid, sea: Mapping, clock: Callable[[], float]):
        from landlab.components import SimpleSubmarineDiffuser

        self.level, self.clock = sea["level"], clock
        self.component = SimpleSubmarineDiffuser(
            grid, sea_level=self.level(clock()), wave_base=sea["wave_base"],
            shallow_water_diffusivity=sea["shallow_water_diffusivity"], tidal_range=sea["tidal_range"])
        self.component.calc_diffusion_coef()          # water__depth marks the sea from the first snapshot on
        grid.at_node.set_units("water__depth", "m")   # Landlab adds it without units: sea level - elevation

    @property
    def sea_level(self) -> float:
        """The sea level (m) the diffuser holds."""
        return float(self.component.sea_level)

    def mark(self, t: float) -> None:
        """Set the sea level of time ``t`` (yr) and ``water__depth`` (m) of the current topography (a snapshot's)."""
        self.component.sea_level = self.level(t)
        self.component.calc_diffusion_coef()

    def run_one_step(self, dt: float) -> None:
        """Set the sea level of the step's start, then diffuse below it over ``dt`` (yr)."""
        self.component.sea_level = self.level(self.clock())
        self.component.run_one_step(dt)
        self.component.calc_diffusion_coef()          # water__depth of the new topography


__all__ = ["SEA_SCHEMA", "MarineDiffusion", "SeaLevel", "check_sea", "sea_level"]
