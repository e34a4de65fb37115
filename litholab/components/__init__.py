"""Landlab components: thin adapters from litholab's numerical core to a grid's fields.

:class:`LithosphereColumns`
    A 1D lithosphere column (rock type and temperature) under every core node,
    exhumed by the erosion Landlab computes; it feeds the surface rock type and
    its erodibility back to Landlab's eroders.
:class:`LithosphereSection`
    A 2D marker-in-cell section under a map profile
    (:func:`litholab.model.section.build_section`), eroded along the profile,
    its rock uplift and horizontal motion written back to the map.

What both share lives beside them: the map profile (:mod:`.profile`), the
surface ages (:mod:`.ages`), the parameter checks (:mod:`.parameters`) and the
Landlab contract's field entries (:mod:`.fields`). The scenes that drive them
are :mod:`litholab.scenes`, their Dataset builders :mod:`litholab.io`.
"""

from .lithosphere_columns import LithosphereColumns
from .lithosphere_section import LithosphereSection

__all__ = ["LithosphereColumns", "LithosphereSection"]
