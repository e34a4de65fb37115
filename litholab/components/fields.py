"""What the litholab components share of Landlab's contract: ``_info`` entries and ``_cite_as``.

Both components write the surface state a Landlab eroder reads (rock type,
erodibility) and the thermal and exhumation state a user maps; the entries are
defined once here so that their names, units and docs agree.
"""

from __future__ import annotations

import numpy as np

#: The reference both components cite (``_cite_as``).
GERYA_2019_BIBTEX = """
@book{gerya2019introduction,
  author    = {Gerya, Taras},
  title     = {Introduction to Numerical Geodynamic Modelling},
  edition   = {2},
  publisher = {Cambridge University Press},
  year      = {2019},
  doi       = {10.1017/9781316534243}
}
"""


def node_field(doc: str, units: str, *, dtype=float, intent: str = "out", optional: bool = False,
               mapping: str = "node") -> dict:
    """One ``_info`` entry of a Landlab component (Landlab's keys: dtype, intent, optional, units, mapping, doc).

    Examples
    --------
    >>> node_field("Land surface topographic elevation", "m", intent="inout")["intent"]
    'inout'
    """
    return {"dtype": dtype, "intent": intent, "optional": optional, "units": units, "mapping": mapping, "doc": doc}


#: The surface state both components write (and the topography they read).
SURFACE_FIELDS = {
    "topographic__elevation": node_field("Land surface topographic elevation", "m", intent="inout"),
    "rock_type__id": node_field(
        "Material id (index into the component's MaterialTable) of the rock exposed at the surface", "-", dtype=int),
    "rock__erodibility": node_field(
        "Stream-power erodibility K_sp of the rock exposed at the surface (for FastscapeEroder K_sp)", "m^(1-2m)/yr"),
    "surface__heat_flux": node_field(
        "Conductive heat flux through the land surface, positive upward (out of the rock)", "W/m^2"),
    "rock__cumulative_exhumation": node_field(
        "Cumulative exhumation: cumulative rock uplift minus surface elevation change (negative: net deposition)",
        "m"),
}


#: What :class:`~litholab.components.LithosphereSection` writes besides the surface state.
SECTION_FIELDS = {
    "surface__heat_flux": {**SURFACE_FIELDS["surface__heat_flux"], "optional": True},  # with thermal only
    "rock__exhumation_rate": node_field(
        "Erosion rate of the rock surface over the last step (negative: deposition)", "m/yr"),
    "rock__uplift_rate": node_field("Vertical velocity of the rock at the deformed land surface (positive up)",
                                    "m/yr"),
    "rock__horizontal_velocity": node_field(
        "Velocity of the rock at the deformed land surface along the grid's x axis", "m/yr"),
    "topographic__tectonic_change": node_field(
        "Change of the land surface at fixed x due to rock uplift and horizontal advection over the last step",
        "m"),
    "advection__velocity": node_field("Link-parallel advection velocity magnitude", "m/y", mapping="link"),
}


class GridFields:
    """The fields of a Landlab grid as restart state (:mod:`litholab.persist`).

    Every field at every location that holds any (node, link, ...) is kept;
    on restore an existing field is filled in place -- eroders and components
    hold fields by reference -- and a field the rebuilt grid lacks is added.

    Parameters
    ----------
    grid : landlab.ModelGrid
        The grid.

    Examples
    --------
    >>> import numpy as np
    >>> from landlab import RasterModelGrid
    >>> from litholab.persist import capture, restore
    >>> g = RasterModelGrid((3, 3))
    >>> z = g.add_ones("topographic__elevation", at="node")
    >>> state = capture(GridFields(g))
    >>> z[:] = 0.0
    >>> restore(GridFields(g), state)
    >>> float(z.sum())
    9.0
    """

    #: Where a Landlab grid may hold fields.
    LOCATIONS = ("node", "link", "patch", "corner", "face", "cell", "grid")

    def __init__(self, grid):
        self.grid = grid

    def restart_state(self) -> dict:
        """``{location: {field: values}}`` of every field (copies)."""
        out = {}
        for at in self.LOCATIONS:
            fields = getattr(self.grid, f"at_{at}", None)
            if fields is not None and len(fields):
                out[at] = {name: np.array(fields[name]) for name in fields}
        return out

    def restore_state(self, state) -> None:
        """Fill the grid's fields with ``state`` (in place), adding those it lacks."""
        for at, fields in state.items():
            target = getattr(self.grid, f"at_{at}")
            for name, values in fields.items():
                values = np.asarray(values)
                if name in target:
                    target[name][...] = values.reshape(np.shape(target[name]))
                else:
                    self.grid.add_field(name, values.copy(), at=at)
