"""The rock surface and sticky air: interfaces as heights, tracking, air layer.

* :mod:`litholab.surface.interface`: sub-cell fractions of an interface on the
  grid and :class:`InterfaceChain` (the surface advected with the flow).
* :mod:`litholab.surface.sticky_air`: :class:`StickyAir` and Crameri et al.'s
  (2012) criterion ``C`` for a sticky-air layer to act as a free surface.
"""

from .erosion import SurfaceErosion
from .interface import InterfaceChain, fraction_below
from .sticky_air import StickyAir

__all__ = ["InterfaceChain", "StickyAir", "SurfaceErosion", "fraction_below"]
