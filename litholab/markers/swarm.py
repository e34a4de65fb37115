"""The marker swarm: a struct of arrays with a property schema.

A :class:`MarkerSwarm` holds the positions ``x, y`` (m), the material id
(int32, an index into a :class:`~litholab.materials.MaterialTable`), a stable
int64 ``ids`` per marker (unique over a run: kept through advection, sorting and
removal; injected markers get new ids, never reused) and any registered property
(temperature, accumulated strain, ...). Each property declares its units, long name and how
a newly injected marker gets its value (:class:`PropertySpec`): from the nearest old marker, interpolated from a grid
field, or a fixed value.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..grid import StaggeredGrid
from ..registry import names, register_names
from ..validation import check_finite
from .locate import cell_order, check_positions


@dataclass(frozen=True)
class PropertySpec:
    """How a marker property is described and initialised on new markers.

    Parameters
    ----------
    units : str
        CF units string (``"K"``, ``"1"``).
    long_name : str
        Human-readable name.
    new_value : {"nearest", "grid"} or float
        ``"nearest"``: copy from the nearest existing marker; ``"grid"``:
        interpolate from a grid field passed to population control; a float:
        that value (in ``units``).
    """

    units: str
    long_name: str
    new_value: str | float = "nearest"

    def __post_init__(self):
        if isinstance(self.new_value, str):
            if self.new_value not in names("marker_new_value"):
                raise ValueError(f"new_value must be one of {', '.join(map(repr, names('marker_new_value')))} "
                                 f"or a float, got {self.new_value!r}")
        else:
            check_finite("new_value", self.new_value, self.units)


#: Schema entries of the built-in arrays.
BASE_VARIABLES = {
    "x": {"units": "m", "long_name": "marker x coordinate"},
    "y": {"units": "m", "long_name": "marker y coordinate (upward)"},
    "material": {"units": "1", "long_name": "marker material id"},
    "id": {"units": "1", "long_name": "marker id, unique over the run"},
}


class MarkerSwarm:
    """Markers as a struct of arrays.

    Parameters
    ----------
    x, y : array_like
        Positions (m), 1D of equal length.
    material : array_like or int
        Material id per marker (int32), or one id for all.
    properties : dict of str to array_like, optional
        Extra per-marker arrays; each needs an entry in ``schema``.
    schema : dict of str to PropertySpec, optional
        Description of each property.
    ids : array_like of int, optional
        Unique marker ids (int64, >= 0); default ``0 .. n - 1``. New markers
        (:meth:`append`) take ids from :attr:`next_id` on.

    Examples
    --------
    >>> s = MarkerSwarm([0.1, 0.2], [0.5, 0.5], 1)
    >>> s.add_property("temperature", [300.0, 310.0], units="K", long_name="temperature")
    >>> len(s), s.material.tolist(), s["temperature"].tolist()
    (2, [1, 1], [300.0, 310.0])
    >>> s.remove(s.x > 0.15); len(s)
    1
    >>> s.append([0.3], [0.5], 0, {"temperature": [305.0]}); s.ids.tolist()
    [0, 2]
    """

    #: What a restart file keeps (:mod:`litholab.persist`): the arrays, the ids and the next id to give.
    restart_fields = ("x", "y", "material", "ids", "next_id", "properties")

    def __init__(self, x, y, material=0, properties: dict[str, np.ndarray] | None = None,
                 schema: dict[str, PropertySpec] | None = None, ids=None):
        x = check_finite("x", x, "m").ravel()
        y = check_finite("y", y, "m").ravel()
        if x.shape != y.shape:
            raise ValueError(f"x and y must have equal length, got {x.size} and {y.size}")
        self.x = np.ascontiguousarray(x)
        self.y = np.ascontiguousarray(y)
        self.material = self._as_material(material, x.size)
        if ids is None:
            self.ids = np.arange(x.size, dtype=np.int64)
        else:
            ids = np.asarray(ids)
            if ids.dtype.kind not in "iu" or ids.shape != (x.size,):
                raise ValueError(f"ids must be {x.size} integers (one per marker), "
                                 f"got dtype {ids.dtype} shape {ids.shape}")
            if ids.size and (ids.min() < 0 or np.unique(ids).size != ids.size):
                raise ValueError("ids must be unique non-negative integers")
            self.ids = np.ascontiguousarray(ids, dtype=np.int64)
        #: The id the next appended marker gets (ids are never reused).
        self.next_id = int(self.ids.max()) + 1 if self.ids.size else 0
        self.schema: dict[str, PropertySpec] = {}
        self.properties: dict[str, np.ndarray] = {}
        properties = dict(properties or {})
        schema = dict(schema or {})
        missing = sorted(set(properties) - set(schema))
        if missing:
            raise ValueError(f"properties {missing} need a PropertySpec in schema")
        for name, values in properties.items():
            spec = schema[name]
            self.add_property(name, values, units=spec.units, long_name=spec.long_name, new_value=spec.new_value)

    @staticmethod
    def _as_material(material, n):
        m = np.asarray(material)
        if m.dtype.kind not in "iu" and not (m.dtype.kind == "f" and np.all(m == np.round(m))):
            raise ValueError(f"material must be integer ids, got dtype {m.dtype}")
        if m.ndim == 0:
            m = np.full(n, int(m), dtype=np.int32)
        elif m.shape != (n,):
            raise ValueError(f"material must be one id or one per marker ({n}), got shape {m.shape}")
        if m.size and m.min() < 0:
            raise ValueError(f"material ids must be >= 0, got min {int(m.min())}")
        return np.ascontiguousarray(m, dtype=np.int32)

    # ------------------------------------------------------------------ generators
    @classmethod
    def regular(cls, grid: StaggeredGrid, per_cell: int = 40, *, jitter: float = 0.5, seed: int = 0,
                material: int = 0, column_phase: bool = False) -> MarkerSwarm:
        """Markers on a regular sub-grid of each cell, with random jitter.

        Each cell gets ``k x k`` markers with ``k = round(sqrt(per_cell))``
        (36 for the default 40); each is moved by up to ``jitter`` of its
        sub-cell spacing in each direction. The markers come sorted by cell.

        With ``column_phase`` each vertical column of markers is instead
        shifted by its own random fraction of the vertical sub-spacing
        (wrapped inside its cell, so every cell keeps ``k x k``), and ``jitter``
        moves the markers in x only: the markers of a column stay evenly
        spaced in y, but rows no longer line up across columns. A horizontal
        interface then cuts every column at an independent, uniformly random
        phase, so the marker count below it is unbiased and off by at most one
        marker per column -- the initial layout for a rock surface whose
        erosion and deposition are counted in markers (with aligned rows a
        flat surface passes a whole row in every column at once).

        Parameters
        ----------
        grid : StaggeredGrid
        per_cell : int, optional
            Requested markers per cell (>= 4 so that each cell has at least 2 x 2).
        jitter : float, optional
            Random displacement as a fraction of the sub-spacing, in ``[0, 1]``.
        seed : int, optional
            Seed of the random generator.
        material : int, optional
            Material id of all markers.

        Examples
        --------
        >>> g = StaggeredGrid(3, 2, width=3.0, height=2.0)
        >>> len(MarkerSwarm.regular(g, 16))
        96
        """
        per_cell = _check_per_cell(per_cell)
        if not 0.0 <= float(jitter) <= 1.0:
            raise ValueError(f"jitter must be in [0, 1] (fraction of the marker spacing), got {jitter!r}")
        k = max(2, int(round(np.sqrt(per_cell))))
        mx, my = grid.nx * k, grid.ny * k
        hx, hy = grid.dx / k, grid.dy / k
        X, Y = np.meshgrid(grid.x0 + hx * (np.arange(mx) + 0.5), grid.y0 + hy * (np.arange(my) + 0.5))
        rng = np.random.default_rng(seed)
        x = X.ravel() + jitter * hx * (rng.random(X.size) - 0.5)
        if column_phase:
            phase = rng.random(mx)[None, :]                                  # one per marker column
            row = np.arange(my)[:, None]
            local = (row % k + 0.5 + phase) % k                              # sub-rows, wrapped in the cell
            y = (grid.y0 + hy * (row - row % k + local)).ravel()
        else:
            y = Y.ravel() + jitter * hy * (rng.random(Y.size) - 0.5)
        swarm = cls(x, y, material)
        swarm.sort_by_cell(grid)
        return swarm

    @classmethod
    def random(cls, grid: StaggeredGrid, per_cell: int = 40, *, seed: int = 0, material: int = 0) -> MarkerSwarm:
        """``per_cell`` uniformly random markers in every cell, sorted by cell (:meth:`sort_by_cell`).

        Examples
        --------
        >>> g = StaggeredGrid(3, 2, width=3.0, height=2.0)
        >>> len(MarkerSwarm.random(g, 10))
        60
        """
        per_cell = _check_per_cell(per_cell)
        x, y = random_in_cells(grid, np.repeat(np.arange(grid.n_cells), per_cell), np.random.default_rng(seed))
        swarm = cls(x, y, material)
        swarm.sort_by_cell(grid)
        return swarm

    # ------------------------------------------------------------------ properties
    def __len__(self) -> int:
        return self.x.size

    def __getitem__(self, name: str) -> np.ndarray:
        if name == "material":
            return self.material
        if name == "id":
            return self.ids
        if name in ("x", "y"):
            return getattr(self, name)
        try:
            return self.properties[name]
        except KeyError:
            raise KeyError(f"marker property {name!r} is not registered; have {sorted(self.properties)}") from None

    def add_property(self, name: str, values, *, units: str, long_name: str,
                     new_value: str | float = "nearest") -> None:
        """Register a per-marker property.

        Parameters
        ----------
        name : str
            Property name (snake_case physics name, e.g. ``"temperature"``).
        values : array_like or float
            One value per marker, or one for all.
        units, long_name : str
            CF metadata.
        new_value : {"nearest", "grid"} or float, optional
            How injected markers get their value (:class:`PropertySpec`).
        """
        if name in BASE_VARIABLES:
            raise ValueError(f"property name {name!r} is reserved ({sorted(BASE_VARIABLES)})")
        spec = PropertySpec(units, long_name, new_value)
        arr = np.asarray(values)
        if arr.ndim == 0:
            arr = np.full(len(self), arr, dtype=arr.dtype if arr.dtype.kind in "iuf" else float)
        if arr.shape != (len(self),):
            raise ValueError(f"property {name!r} must have one value per marker ({len(self)}), got shape {arr.shape}")
        if arr.dtype.kind == "f":
            check_finite(name, arr, units)
        self.schema[name] = spec
        self.properties[name] = np.ascontiguousarray(arr)

    def variables(self) -> dict[str, dict[str, str]]:
        """``{name: {"units", "long_name"}}`` of every array (for :class:`~litholab.io.netcdf.MarkerWriter`)."""
        out = {k: dict(v) for k, v in BASE_VARIABLES.items()}
        out.update({k: {"units": s.units, "long_name": s.long_name} for k, s in self.schema.items()})
        return out

    def snapshot(self) -> dict[str, np.ndarray]:
        """``{name: array}`` of every array (views, not copies)."""
        return {"x": self.x, "y": self.y, "material": self.material, "id": self.ids, **self.properties}

    # ------------------------------------------------------------------ editing
    def keep(self, mask) -> None:
        """Keep only the markers where boolean ``mask`` is True."""
        mask = np.asarray(mask)
        if mask.dtype != bool or mask.shape != (len(self),):
            raise ValueError(f"mask must be a boolean array of shape ({len(self)},), got {mask.dtype} {mask.shape}")
        self._take(mask)

    def _take(self, index) -> None:
        """Keep (and reorder) every array by a boolean mask or an index array."""
        self.x = self.x[index]
        self.y = self.y[index]
        self.material = self.material[index]
        self.ids = self.ids[index]
        self.properties = {k: v[index] for k, v in self.properties.items()}

    def sort_by_cell(self, grid: StaggeredGrid) -> None:
        """Reorder all arrays so that markers of one cell are contiguous (row-major cells, by quadrant inside).

        Memory locality of the grid <-> marker kernels improves, the marker ->
        grid averaging sums runs of markers in registers, and it can work on
        bands of rows in parallel (:func:`~litholab.markers.locate.cell_order`);
        marker indices change.

        Examples
        --------
        >>> g = StaggeredGrid(2, 2, width=1.0, height=1.0)
        >>> s = MarkerSwarm([0.9, 0.1, 0.6], [0.9, 0.1, 0.1], [3, 1, 2])
        >>> s.sort_by_cell(g); s.material.tolist()
        [1, 2, 3]
        """
        self._take(cell_order(grid, self.x, self.y))

    def remove(self, mask) -> None:
        """Remove the markers where boolean ``mask`` is True."""
        mask = np.asarray(mask)
        if mask.dtype != bool:
            raise ValueError(f"mask must be a boolean array, got dtype {mask.dtype}")
        self.keep(~mask)

    def append(self, x, y, material, properties: dict[str, np.ndarray] | None = None) -> None:
        """Append markers with new ids; every registered property must be given.

        Parameters
        ----------
        x, y : array_like
            Positions (m).
        material : array_like or int
            Material id(s).
        properties : dict, optional
            ``{name: values}`` for every registered property.
        """
        x = check_finite("x", x, "m").ravel()
        y = check_finite("y", y, "m").ravel()
        if x.shape != y.shape:
            raise ValueError(f"x and y must have equal length, got {x.size} and {y.size}")
        material = self._as_material(material, x.size)
        properties = dict(properties or {})
        if set(properties) != set(self.properties):
            raise ValueError(f"append must give exactly the properties {sorted(self.properties)}, "
                             f"got {sorted(properties)}")
        new = {}
        for k, v in properties.items():
            v = np.asarray(v)
            v = np.full(x.size, v) if v.ndim == 0 else v
            if v.shape != x.shape:
                raise ValueError(f"property {k!r} must have {x.size} values, got shape {v.shape}")
            new[k] = v
        self.x = np.concatenate([self.x, x])
        self.y = np.concatenate([self.y, y])
        self.material = np.concatenate([self.material, material])
        self.ids = np.concatenate([self.ids, np.arange(self.next_id, self.next_id + x.size, dtype=np.int64)])
        self.next_id += x.size
        self.properties = {k: np.concatenate([v, new[k].astype(v.dtype, copy=False)])
                           for k, v in self.properties.items()}

    def check_inside(self, grid: StaggeredGrid) -> None:
        """Raise a ValueError unless every marker is finite and inside ``grid``'s domain."""
        check_positions(grid, self.x, self.y)


def _check_per_cell(per_cell) -> int:
    if int(per_cell) != per_cell or per_cell < 4:
        raise ValueError(f"per_cell must be an integer >= 4 markers per cell, got {per_cell!r}")
    return int(per_cell)


def random_in_cells(grid: StaggeredGrid, cells: np.ndarray, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """One uniformly random point in each listed (flat) cell index (m)."""
    cells = np.asarray(cells, dtype=np.int64)
    ix = cells % grid.nx
    iy = cells // grid.nx
    x = grid.x0 + grid.dx * (ix + rng.random(cells.size))
    y = grid.y0 + grid.dy * (iy + rng.random(cells.size))
    # keep the points inside the closed domain despite round-off
    return np.minimum(x, grid.x1), np.minimum(y, grid.y1)


#: Names of the new-marker policies besides a fixed float value.
NEW_VALUE_POLICIES = register_names("marker_new_value", {
    "nearest": "the value of the nearest marker present before the injection",
    "grid": "interpolated from the grid field of the property (e.g. temperature)"})
