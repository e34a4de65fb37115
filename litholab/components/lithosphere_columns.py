"""The Landlab component :class:`LithosphereColumns`: a 1D lithosphere column under every node.

An adapter only: the numerics (heat equation, rock-type transport, deposition,
stability) are those of :class:`litholab.column.Column`, which advances all the
columns of a grid together as one ``(ncolumns, nlevels)`` batch. This module
turns Landlab's surface changes into per-column exhumation and the columns'
surface state back into Landlab fields.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from landlab import Component

from litholab import SECONDS_PER_YEAR
from litholab.column import TRANSPORTS, THERMAL_SCHEMES, ADVECTION_SCHEMES, Column
from litholab.materials import MaterialTable, load_materials
from litholab.validation import check_choice, check_finite, check_positive, check_shape

_BIBTEX = """
@book{gerya2019introduction,
  author    = {Gerya, Taras},
  title     = {Introduction to Numerical Geodynamic Modelling},
  edition   = {2},
  publisher = {Cambridge University Press},
  year      = {2019},
  doi       = {10.1017/9781316534243}
}
"""


class LithosphereColumns(Component):
    """A 1D lithosphere column (rock type and temperature) under every core node.

    Each core node carries a column of ``number_of_levels`` nodes from the
    surface down to ``column_depth`` (depth measured down from the moving
    surface). At every call the rock removed at each node since the last call,
    ``exhumation = rock uplift - surface elevation change``, moves the rock and
    its heat up the column; where the surface rose above the rock (deposition,
    a negative exhumation) material of type ``sediment`` enters at the top.
    The surface rock type, its erodibility (for ``FastscapeEroder(K_sp=
    "rock__erodibility")``), the surface heat flux and the temperature at
    ``temperature_depth`` are written to node fields.

    Build this component before ``FastscapeEroder(grid,
    K_sp="rock__erodibility")``: the eroder holds the field by reference, and
    the component updates it in place.

    Rock uplift: with ``apply_uplift=True`` (default) the component itself adds
    ``rock_uplift_rate * dt`` to ``topographic__elevation`` at the core nodes at
    the end of :meth:`run_one_step`, so a driver calls the flow router and
    eroders first and this component last, and never uplifts the surface
    itself. With ``apply_uplift=False`` the driver raises the surface and must
    tell the component the same ``rock_uplift_rate``. Either way the
    bookkeeping is exact to round-off: ``rock__cumulative_exhumation =
    cumulative rock uplift - (topographic__elevation - initial elevation)``.

    Thermal scheme, rock-type transport and stability are the 1D column's
    (:class:`litholab.column.Column`); the column sub-steps the explicit scheme
    as stability requires, so the caller's ``dt`` is always honoured. All
    columns advance together in numba kernels; there is no Python loop over
    nodes. Out fields are computed at core nodes; boundary nodes, which have no
    column, keep the values of the initial state (top layer, initial geotherm,
    zero exhumation).

    The surface rock type is exact with ``rock_transport="interface"`` (the
    layer at depth 0); with markers or upwind transport it is the dominant
    material of the top node's control volume (the top ``dz / 2``), so a
    cover or a sediment veneer thinner than about ``dz / 4`` does not show.

    The balance is taken at each call: surface changes made after the last
    call are accounted at the next one.

    Parameters
    ----------
    grid : landlab.ModelGrid
        A grid with cells (raster, hex, ...); every core node gets a column.
    materials : MaterialTable or sequence of str, optional
        The rock types. Default: the materials named in ``layers`` and
        ``sediment``, loaded from litholab's built-in table.
    material_overrides : mapping, optional
        ``{name: {property: value}}`` applied to the built-in table (SI units;
        erodibility in m^(1-2m)/yr). Only when ``materials`` is not a table.
    layers : sequence of (str, float or array_like or None)
        The initial stack, top to bottom: material name and bottom depth (m)
        of each layer, a scalar or one value per grid node; the last layer
        extends to the column base (its depth may be None). Default: 500 m of
        ``weak_cover`` over ``basement``.
    sediment : str or None, optional
        Material deposited where the surface rises above the rock (default
        ``"sediment"``); None forbids deposition (an error is raised).
    column_depth : float, optional
        Column depth (m), default 30 km.
    number_of_levels : int, optional
        Nodes per column (>= 3), default 61.
    surface_temperature : float, optional
        Surface temperature (degC), default 0.
    basal_temperature : float, optional
        Temperature at the column base (degC); default 600 unless
        ``basal_heat_flux`` is given.
    basal_heat_flux : float, optional
        Heat flux into the column base (W/m^2, positive up) instead of a fixed
        basal temperature.
    heat_production : bool, optional
        Include radiogenic heat production of the materials (default False).
    initial_temperature : array_like, optional
        Initial geotherm (degC), shape (number_of_levels,) or
        (number_of_core_nodes, number_of_levels); default linear.
    thermal_scheme : {"crank-nicolson", "implicit", "explicit"}, optional
        Time scheme of the heat equation (default Crank-Nicolson).
    advection : {"centred", "upwind"}, optional
        Discretisation of heat advection (default centred, second order).
        Centred advection warns when the cell Peclet number ``|v| dz / kappa``
        exceeds 2 (very fast exhumation, e.g. a knickpoint eroding metres per
        year), where it may oscillate; ``advection="upwind"`` with
        ``thermal_scheme="implicit"`` keeps temperatures within their bounds
        at any rate.
    rock_transport : {"interface", "markers", "upwind"}, optional
        How rock type moves in the columns (default interface tracking, exact
        for layered stacks).
    markers_per_cell : int, optional
        Marker population with ``rock_transport="markers"`` (default 40).
    rock_uplift_rate : float, array_like or str, optional
        Rock uplift rate (m/yr): a scalar, one value per node, or the name of
        a node field (read at every call). Default 0.
    apply_uplift : bool, optional
        Whether the component adds the rock uplift to
        ``topographic__elevation`` (default True).
    temperature_depth : float, optional
        Depth (m) of ``rock__temperature_at_depth``, in [0, column_depth];
        default 1000 m.
    thermal_timestep : float or None, optional
        Multi-rate coupling (yr). None (default): the columns advance at every
        call. Otherwise they advance once the calls since their last advance
        add up to at least ``thermal_timestep`` years, over that whole
        interval, with its mean exhumation rate (the heat equation of a
        column tens of km deep does not need a landscape's time step). In
        between, the surface rock type and erodibility are those of the rock
        at the pending exhumation depth (exact with interface tracking), and
        the heat flux and temperature fields lag by less than
        ``thermal_timestep``; erosion and deposition that cancel within one
        interval leave no sediment layer. The exhumation bookkeeping stays
        exact at every call.
    threads : int or None, optional
        Numba threads the column kernels may use during :meth:`run_one_step`
        (default 1, like the Landlab eroders it runs beside; None: numba's
        setting). More threads pay only on an otherwise idle machine:
        waking the worker threads at every call costs more than the
        parallel kernels save when the cores are busy (``litholab bench
        coupled`` reports both).

    References
    ----------
    **Required Software Citation(s) Specific to this Component**

    Gerya, T. (2019). Introduction to Numerical Geodynamic Modelling, 2nd
    edition. Cambridge University Press. https://doi.org/10.1017/9781316534243
    (the marker-in-cell method and the exhuming column run here under every node).

    **Additional References**

    Braun, J., van der Beek, P., Batt, G. (2006). Quantitative
    Thermochronology. Cambridge University Press (steady geotherms under
    exhumation, Pe = U L / kappa).

    Examples
    --------
    A 4 x 5 raster with one 300 m weak cover over basement, uplifted at
    1 mm/yr while the surface is held fixed (erosion balances uplift):

    >>> from landlab import RasterModelGrid
    >>> grid = RasterModelGrid((4, 5), xy_spacing=1000.0)
    >>> z = grid.add_zeros("topographic__elevation", at="node")
    >>> cols = LithosphereColumns(grid, layers=[("weak_cover", 300.0), ("basement", None)],
    ...                           rock_uplift_rate=1e-3, column_depth=10e3, number_of_levels=21)
    >>> grid.at_node["rock_type__id"][grid.core_nodes]
    array([0, 0, 0, 0, 0, 0])
    >>> for _ in range(4):
    ...     z[grid.core_nodes] -= 100.0    # an eroder removes 100 m, then
    ...     cols.run_one_step(100e3)       # 100 kyr at 1 mm/yr uplift restore the surface
    >>> grid.at_node["rock__cumulative_exhumation"][grid.core_nodes]
    array([400., 400., 400., 400., 400., 400.])
    >>> [cols.materials.names[i] for i in grid.at_node["rock_type__id"][grid.core_nodes[:2]]]
    ['basement', 'basement']
    >>> bool(np.all(grid.at_node["surface__heat_flux"][grid.core_nodes] > 0.0))
    True
    """

    _name = "LithosphereColumns"

    _unit_agnostic = False

    _cite_as = _BIBTEX

    _info = {
        "topographic__elevation": {
            "dtype": float,
            "intent": "inout",
            "optional": False,
            "units": "m",
            "mapping": "node",
            "doc": "Land surface topographic elevation",
        },
        "rock_type__id": {
            "dtype": int,
            "intent": "out",
            "optional": False,
            "units": "-",
            "mapping": "node",
            "doc": "Material id (index into the component's MaterialTable) of the rock exposed at the surface",
        },
        "rock__erodibility": {
            "dtype": float,
            "intent": "out",
            "optional": False,
            "units": "m^(1-2m)/yr",
            "mapping": "node",
            "doc": "Stream-power erodibility K_sp of the rock exposed at the surface (for FastscapeEroder K_sp)",
        },
        "surface__heat_flux": {
            "dtype": float,
            "intent": "out",
            "optional": False,
            "units": "W/m^2",
            "mapping": "node",
            "doc": "Conductive heat flux through the land surface, positive upward (out of the rock)",
        },
        "rock__cumulative_exhumation": {
            "dtype": float,
            "intent": "out",
            "optional": False,
            "units": "m",
            "mapping": "node",
            "doc": "Cumulative exhumation: cumulative rock uplift minus surface elevation change (negative: net deposition)",
        },
        "rock__temperature_at_depth": {
            "dtype": float,
            "intent": "out",
            "optional": False,
            "units": "degC",
            "mapping": "node",
            "doc": "Rock temperature at the component's temperature_depth below the land surface",
        },
    }

    def __init__(
        self,
        grid,
        materials: MaterialTable | Sequence[str] | None = None,
        material_overrides: Mapping[str, Mapping[str, float]] | None = None,
        layers: Sequence = (("weak_cover", 500.0), ("basement", None)),
        sediment: str | None = "sediment",
        column_depth: float = 30.0e3,
        number_of_levels: int = 61,
        surface_temperature: float = 0.0,
        basal_temperature: float | None = None,
        basal_heat_flux: float | None = None,
        heat_production: bool = False,
        initial_temperature=None,
        thermal_scheme: str = "crank-nicolson",
        advection: str = "centred",
        rock_transport: str = "interface",
        markers_per_cell: int = 40,
        rock_uplift_rate=0.0,
        apply_uplift: bool = True,
        temperature_depth: float = 1000.0,
        thermal_timestep: float | None = None,
        threads: int | None = 1,
    ):
        number_of_cells = getattr(grid, "number_of_cells", 0)
        if not number_of_cells:
            raise ValueError(
                f"grid must have cells (a raster or hex grid with core nodes) to hold one column per cell; "
                f"got a {type(grid).__name__} with {number_of_cells} cells"
            )
        super().__init__(grid)
        if grid.number_of_core_nodes == 0:
            raise ValueError(f"grid must have core nodes to hold columns; got a {type(grid).__name__} whose "
                             f"{grid.number_of_nodes} nodes are all boundary nodes")
        if isinstance(number_of_levels, bool) or int(number_of_levels) != number_of_levels or number_of_levels < 3:
            raise ValueError(f"number_of_levels must be an integer >= 3, got {number_of_levels!r}")

        check_choice("thermal_scheme", thermal_scheme, THERMAL_SCHEMES)
        check_choice("advection", advection, ADVECTION_SCHEMES)
        check_choice("rock_transport", rock_transport, TRANSPORTS)
        column_depth = float(check_positive("column_depth", column_depth, "m"))
        temperature_depth = float(check_finite("temperature_depth", temperature_depth, "m"))
        if not 0.0 <= temperature_depth <= column_depth:
            raise ValueError(
                f"temperature_depth must lie in [0, column_depth = {column_depth:g}] m, got {temperature_depth!r}"
            )
        if basal_heat_flux is not None and basal_temperature is not None:
            raise ValueError(
                f"give basal_temperature or basal_heat_flux, not both; got basal_temperature={basal_temperature!r} "
                f"and basal_heat_flux={basal_heat_flux!r}"
            )

        self._nodes = np.asarray(grid.core_nodes)
        self._apply_uplift = bool(apply_uplift)
        self._sediment = sediment
        self._uplift_rate = self._parse_uplift(rock_uplift_rate)
        names, interfaces = self._parse_layers(layers, column_depth)
        self._materials = self._build_materials(materials, material_overrides, names, sediment)
        if basal_heat_flux is not None:
            base, base_value = "heat_flux", check_finite("basal_heat_flux", basal_heat_flux, "W/m^2")
        else:
            base = "temperature"
            base_value = check_finite("basal_temperature", 600.0 if basal_temperature is None else basal_temperature,
                                      "degC")
        self._column = Column(
            self._materials,
            thickness=column_depth,
            nodes=number_of_levels,
            layers=names,
            interfaces=interfaces,
            ncol=self._nodes.size,
            thermal=thermal_scheme,
            advection=advection,
            transport=rock_transport,
            markers_per_cell=markers_per_cell,
            top_temperature=surface_temperature,
            base=base,
            base_value=base_value,
            heat_production=heat_production,
            sediment=sediment,
            substep=True,
            initial_temperature=initial_temperature,
            threads=threads,
        )
        self._erodibility = self._materials.values("erodibility")
        level = temperature_depth / self._column.dz
        self._level = min(int(level), self._column.nlev - 2)
        self._level_weight = level - self._level
        self._thermal_timestep = (None if thermal_timestep is None else
                                  float(check_positive("thermal_timestep", thermal_timestep, "yr")))
        self._pending_exhumation = np.zeros(self._nodes.size)
        self._pending_time = 0.0

        z = grid.at_node["topographic__elevation"]
        check_finite("topographic__elevation", z[self._nodes], "m")
        self._last_elevation = z[self._nodes].copy()
        self._cumulative_uplift = np.zeros(grid.number_of_nodes)

        self.initialize_output_fields()
        self._fields = {name: self.grid.at_node[name] for name in self._info}
        self._fields["rock__cumulative_exhumation"].fill(0.0)
        # boundary nodes (no column) keep the initial state of the first column
        for name, values in {**self._surface_state(), **self._thermal_state()}.items():
            field = self._fields[name]
            field[:] = values[0] if values.size else 0
            field[self._nodes] = values

    # -- set-up ------------------------------------------------------------
    def _parse_uplift(self, rate):
        if isinstance(rate, str):
            if rate not in self.grid.at_node:
                raise ValueError(
                    f"rock_uplift_rate names node field {rate!r}, which the grid does not have; "
                    f"node fields: {sorted(self.grid.at_node)}"
                )
            return rate
        arr = check_finite("rock_uplift_rate", rate, "m/yr")
        if arr.ndim == 0:
            return float(arr)
        check_shape("rock_uplift_rate", arr, (self.grid.number_of_nodes,))
        return arr[self._nodes]  # a copy, at the core nodes

    def _parse_layers(self, layers, column_depth):
        layers = [tuple(layer) for layer in layers]
        if not layers or any(len(layer) != 2 or not isinstance(layer[0], str) for layer in layers):
            raise ValueError(
                f"layers must be a non-empty sequence of (material name, bottom depth in m) pairs, got {layers!r}"
            )
        names = [name for name, _ in layers]
        bottoms = []
        for name, bottom in layers[:-1]:
            b = check_finite(f"layers: bottom depth of {name!r}", bottom, "m")
            if b.ndim:
                b = check_shape(f"layers: bottom depth of {name!r}", b, (self.grid.number_of_nodes,))[self._nodes]
            bottoms.append(np.broadcast_to(b, self._nodes.shape))
        interfaces = np.stack(bottoms, axis=1) if bottoms else np.zeros((self._nodes.size, 0))
        if interfaces.size and (interfaces.min() <= 0.0 or interfaces.max() >= column_depth):
            raise ValueError(
                f"layers: bottom depths must lie inside the column (0, column_depth = {column_depth:g}) m, "
                f"got values in [{interfaces.min():g}, {interfaces.max():g}]"
            )
        return names, interfaces

    @staticmethod
    def _build_materials(materials, overrides, names, sediment):
        if isinstance(materials, MaterialTable):
            if overrides:
                raise ValueError("material_overrides apply to the built-in table; pass them to load_materials "
                                 f"instead of with a MaterialTable, got {sorted(overrides)}")
            table = materials
        else:
            wanted = list(materials) if materials is not None else list(dict.fromkeys(
                names + ([sediment] if sediment else [])))
            try:
                table = load_materials(wanted, overrides)
            except KeyError as err:
                raise ValueError(f"materials: {err.args[0]}") from None
        missing = [n for n in names + ([sediment] if sediment else []) if n not in table.names]
        if missing:
            raise ValueError(f"layers/sediment name materials {missing} missing from materials {table.names}")
        return table

    # -- properties --------------------------------------------------------
    @property
    def materials(self) -> MaterialTable:
        """The rock types; ``rock_type__id`` indexes this table."""
        return self._materials

    @property
    def column(self) -> Column:
        """The underlying batch of 1D columns (:class:`litholab.column.Column`), one per core node."""
        return self._column

    @property
    def column_nodes(self) -> np.ndarray:
        """Grid node id of each column (the core nodes), shape (ncolumns,)."""
        return self._nodes

    @property
    def depth(self) -> np.ndarray:
        """Depth of the column levels below the surface (m), shape (number_of_levels,)."""
        return self._column.depth

    @property
    def temperature(self) -> np.ndarray:
        """Column temperatures (degC), shape (ncolumns, number_of_levels); row j under ``column_nodes[j]``."""
        return self._column.temperature

    @property
    def cumulative_rock_uplift(self) -> np.ndarray:
        """Rock uplift accumulated at every node since the component was built (m)."""
        return self._cumulative_uplift

    def uplift_rate(self) -> np.ndarray:
        """Rock uplift rate at the core nodes (m/yr), shape (ncolumns,)."""
        rate = self._uplift_rate
        if isinstance(rate, str):
            return check_finite(f"rock_uplift_rate field {rate!r}", self.grid.at_node[rate][self._nodes], "m/yr")
        if isinstance(rate, float):
            return np.full(self._nodes.size, rate)
        return rate

    # -- stepping ------------------------------------------------------------
    def _surface_state(self) -> dict[str, np.ndarray]:
        """Surface rock type and erodibility: the rock at the pending exhumation depth (0 after an advance)."""
        rock = self._column.surface_material(self._pending_exhumation)
        return {"rock_type__id": rock, "rock__erodibility": self._erodibility[rock]}

    def _thermal_state(self) -> dict[str, np.ndarray]:
        """Surface heat flux and temperature at ``temperature_depth`` of the columns' last advance."""
        col = self._column
        temp = col.temperature
        w = self._level_weight
        return {
            "surface__heat_flux": col.surface_heat_flow(),
            "rock__temperature_at_depth": (1.0 - w) * temp[:, self._level] + w * temp[:, self._level + 1],
        }

    def run_one_step(self, dt: float) -> None:
        """Advance the columns by ``dt`` years and update the out fields.

        Parameters
        ----------
        dt : float
            Time step (yr), > 0.

        Raises
        ------
        ValueError
            ``dt`` not positive and finite; ``topographic__elevation`` or the
            uplift rate not finite at a core node; deposition without a
            ``sediment`` material.
        """
        dt = float(check_positive("dt", dt, "yr"))
        nodes = self._nodes
        z = self._fields["topographic__elevation"]
        uplift = self.uplift_rate() * dt
        surface = z[nodes] + uplift if self._apply_uplift else z[nodes].copy()
        check_finite("topographic__elevation", surface, "m")
        exhumation = uplift - (surface - self._last_elevation)
        if self._sediment is None and np.any(exhumation < 0.0):
            bad = int(np.argmin(exhumation))
            raise ValueError(
                f"the surface rose {-exhumation[bad]:.6g} m above the rock at node {int(nodes[bad])} (deposition), "
                "but sediment=None forbids deposition; pass sediment='<material name>'"
            )
        self._pending_exhumation += exhumation
        self._pending_time += dt
        if self._thermal_timestep is None or self._pending_time >= self._thermal_timestep * (1.0 - 1e-12):
            seconds = self._pending_time * SECONDS_PER_YEAR
            self._column.step(seconds, self._pending_exhumation / seconds)
            self._pending_exhumation[:] = 0.0
            self._pending_time = 0.0
            self._write(self._thermal_state())
        z[nodes] = surface
        self._last_elevation = surface
        self._cumulative_uplift[nodes] += uplift
        self._fields["rock__cumulative_exhumation"][nodes] += exhumation
        self._write(self._surface_state())

    def _write(self, values: dict[str, np.ndarray]) -> None:
        for name, v in values.items():
            self._fields[name][self._nodes] = v
