"""Landlab components: thin adapters from litholab's numerical core to a grid's fields.

:class:`LithosphereColumns`
    A 1D lithosphere column (rock type and temperature) under every core node,
    exhumed by the erosion Landlab computes; it feeds the surface rock type and
    its erodibility back to Landlab's eroders.

The runner of the ``landscape`` scene kind is :mod:`litholab.components.scene`.
"""

from .lithosphere_columns import LithosphereColumns

__all__ = ["LithosphereColumns"]
