"""Population control: outflow removal, deletion, injection and inflow boundaries.

One :meth:`PopulationControl.apply` pass, in this order:

1. **Outflow**: markers outside the domain (they left through a side) are removed.
2. **Deletion**: in a cell with more than ``max_per_cell`` markers, randomly
   chosen markers are removed down to ``max_per_cell``.
3. **Injection**: a cell with fewer than ``min_per_cell`` markers is refilled
   to ``per_cell`` with markers at uniformly random positions in the cell.
   A new marker's material is the nearest old marker's, and each property gets
   the value its :class:`~litholab.markers.swarm.PropertySpec` declares:
   the nearest old marker's (``"nearest"``), interpolated from a grid field
   (``"grid"``, fields passed to :meth:`apply`) or a fixed value.
4. **Inflow**: a new marker in the row or column of cells along an
   :class:`Inflow` side takes that side's material and the side's values for
   the properties it names (others follow their declared policy), because
   there the cell emptied as material entered through the boundary. An
   inflow with a :class:`Stratigraphy` instead gives every marker in those
   cells, old or new, the layer of its elevation: the rock that enters is the
   layering outside the side (a boundary condition on rock type; without it,
   markers injected by nearest-marker copy carry a layer boundary along the
   wall).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from ..grid import SIDES, StaggeredGrid
from ..validation import check_choice, check_finite
from .interpolate import grid_to_markers
from .locate import bincount, cell_ids, markers_per_cell, nearest_marker
from .swarm import MarkerSwarm, random_in_cells

__all__ = ["Inflow", "PopulationChange", "PopulationControl", "Stratigraphy", "markers_per_cell"]


@dataclass(frozen=True)
class Stratigraphy:
    """Rock type by elevation outside a side of the domain: the layering that enters there.

    Parameters
    ----------
    surface : float
        Elevation of the top of the layering (m).
    materials : sequence of int
        Material ids of the layers, top to bottom.
    bottoms : sequence of float, optional
        Depth below ``surface`` of the bottom of every layer but the last (m,
        increasing); the last layer reaches down without end.
    above : int or None, optional
        Material above ``surface`` (e.g. sticky air); None: the top layer
        (rock piled above the initial surface at the side is the top layer's).
    keep : sequence of int, optional
        Materials left as they are (e.g. the air above a wedge).

    Examples
    --------
    >>> s = Stratigraphy(0.0, materials=(1, 2), bottoms=(100.0,), above=0)
    >>> s.materials_at(np.array([10.0, -50.0, -150.0]), np.array([1, 1, 1])).tolist()
    [0, 1, 2]
    """

    surface: float
    materials: tuple
    bottoms: tuple = ()
    above: int | None = None
    keep: tuple = ()

    def __post_init__(self):
        object.__setattr__(self, "surface", float(check_finite("stratigraphy surface", self.surface, "m")))
        object.__setattr__(self, "materials", tuple(int(m) for m in self.materials))
        bottoms = np.asarray(self.bottoms, dtype=float)
        if len(self.materials) < 1 or bottoms.shape != (len(self.materials) - 1,) or np.any(np.diff(bottoms) <= 0):
            raise ValueError(f"stratigraphy needs one material per layer and an increasing bottom depth (m) for "
                             f"every layer but the last, got materials {self.materials} and bottoms {self.bottoms}")
        object.__setattr__(self, "bottoms", tuple(float(b) for b in bottoms))
        object.__setattr__(self, "keep", tuple(int(m) for m in self.keep))

    def materials_at(self, y, material) -> np.ndarray:
        """The material of the layering at elevations ``y`` (m) for markers now of ``material``."""
        depth = self.surface - np.asarray(y, dtype=float)
        out = np.asarray(self.materials, dtype=np.int32)[np.searchsorted(self.bottoms, depth, side="right")]
        if self.above is not None:
            out[depth <= 0.0] = self.above
        if self.keep:
            out = np.where(np.isin(material, self.keep), material, out).astype(np.int32)
        return out


@dataclass(frozen=True)
class Inflow:
    """Material entering the domain through one side.

    Parameters
    ----------
    side : {"left", "right", "bottom", "top"}
        The boundary where material enters.
    material : int, optional
        Material id of markers injected in the cells along the side.
    values : dict of str to float, optional
        Values of marker properties for those markers (in each property's
        units); properties not named follow their declared policy.
    stratigraphy : Stratigraphy, optional
        Instead of ``material``: every marker in the cells along the side, old
        or injected, takes the layer of its elevation at every pass.
    from_interior : bool, optional
        Instead of both (left and right sides): a marker injected in the
        cells along the side copies the nearest marker of its own cell row
        (material and ``"nearest"`` properties), so that a plate brings in
        the layering it carries to the side, wherever that side column has
        risen or sunk with an open base. Never a marker of the row above or
        below: a nearest-marker injection there copies a basin's sediment
        down the side column as the plate moves in. Own side of the rock
        surface still rules (population control's ``surface``).
    rows : array_like of bool, optional
        With ``stratigraphy`` or ``from_interior``: the cells along the side
        where material enters (one flag per cell row on left/right, per cell
        column on bottom/top); default all.
    """

    side: str
    material: int | None = None
    values: Mapping[str, float] = field(default_factory=dict)
    stratigraphy: Stratigraphy | None = None
    rows: object = None
    from_interior: bool = False

    def __post_init__(self):
        check_choice("inflow side", self.side, SIDES)
        given = (self.material is not None) + (self.stratigraphy is not None) + bool(self.from_interior)
        if given != 1:
            raise ValueError(f"inflow on the {self.side} side needs a material, a stratigraphy or from_interior "
                             f"(one of them), got material={self.material!r}, stratigraphy={self.stratigraphy!r}, "
                             f"from_interior={self.from_interior!r}")
        if self.from_interior and self.side not in ("left", "right"):
            raise ValueError(f"from_interior applies to the left and right sides (a plate's layering by cell row), "
                             f"got side={self.side!r}")
        if self.from_interior and self.values:
            raise ValueError(f"from_interior copies the interior's markers; values apply to a material inflow, "
                             f"got values={dict(self.values)!r}")
        if self.material is not None and (int(self.material) != self.material or self.material < 0):
            raise ValueError(f"inflow material must be an id >= 0, got {self.material!r}")
        if self.stratigraphy is not None and not isinstance(self.stratigraphy, Stratigraphy):
            raise TypeError(f"inflow stratigraphy must be a Stratigraphy, got {type(self.stratigraphy).__name__}")
        if self.rows is not None:
            object.__setattr__(self, "rows", np.asarray(self.rows, dtype=bool).ravel())
        for k, v in self.values.items():
            check_finite(f"inflow value {k!r}", v)

    def along(self, grid: StaggeredGrid, x, y) -> np.ndarray:
        """True for the positions ``x, y`` (m) inside the cells along this side (of ``rows``)."""
        x, y = np.asarray(x), np.asarray(y)
        if self.side in ("left", "right"):
            inside = x < grid.x0 + grid.dx if self.side == "left" else x > grid.x1 - grid.dx
            position, origin, spacing, n = y, grid.y0, grid.dy, grid.ny
        else:
            inside = y < grid.y0 + grid.dy if self.side == "bottom" else y > grid.y1 - grid.dy
            position, origin, spacing, n = x, grid.x0, grid.dx, grid.nx
        if self.rows is None:
            return inside
        if self.rows.shape != (n,):
            raise ValueError(f"inflow rows of the {self.side} side must have one flag per cell along it ({n}), "
                             f"got {self.rows.size}")
        return inside & self.rows[np.clip(((position - origin) / spacing).astype(np.int64), 0, n - 1)]

    def cells(self, grid: StaggeredGrid) -> np.ndarray:
        """Boolean mask ``(ny, nx)`` of the cells along this side."""
        m = np.zeros((grid.ny, grid.nx), dtype=bool)
        index = {"left": (slice(None), 0), "right": (slice(None), -1),
                 "bottom": (0, slice(None)), "top": (-1, slice(None))}[self.side]
        m[index] = True
        return m


class PopulationControl:
    """Keep every cell between a minimum and a maximum number of markers.

    Parameters
    ----------
    min_per_cell : int, optional
        Cells with fewer markers are refilled (default 5, >= 1).
    max_per_cell : int, optional
        Cells with more markers are thinned (default ``2 * per_cell``).
    per_cell : int, optional
        Number of markers a refilled cell gets (default 40).
    inflow : sequence of Inflow, optional
        Sides where material enters.
    seed : int, optional
        Seed of the random generator for positions and deletions.
    sort : bool, optional
        After a pass that injected markers, sort the swarm by cell
        (:meth:`MarkerSwarm.sort_by_cell`) for memory locality (default True).

    Examples
    --------
    >>> from litholab.grid import StaggeredGrid
    >>> g = StaggeredGrid(4, 4, width=1.0, height=1.0)
    >>> s = MarkerSwarm.regular(g, 16)
    >>> s.remove(s.x < 0.25)                                  # empty the left column of cells
    >>> counts = PopulationControl(min_per_cell=5, per_cell=16).apply(g, s)
    >>> counts["injected"], int(markers_per_cell(g, s.x, s.y).min())
    (64, 16)
    """

    #: What a restart file keeps (:mod:`litholab.persist`): the random generator of positions and deletions.
    restart_fields = ("rng",)

    def __init__(self, min_per_cell: int = 5, max_per_cell: int | None = None, per_cell: int = 40,
                 inflow: Sequence[Inflow] = (), seed: int = 0, sort: bool = True):
        for name, v in (("min_per_cell", min_per_cell), ("per_cell", per_cell)):
            if int(v) != v or v < 1:
                raise ValueError(f"{name} must be an integer >= 1 markers per cell, got {v!r}")
        if per_cell < min_per_cell:
            raise ValueError(f"per_cell must be >= min_per_cell={min_per_cell}, got {per_cell!r}")
        max_per_cell = 2 * int(per_cell) if max_per_cell is None else max_per_cell
        if int(max_per_cell) != max_per_cell or max_per_cell < per_cell:
            raise ValueError(f"max_per_cell must be an integer >= per_cell={per_cell}, got {max_per_cell!r}")
        self.min_per_cell, self.max_per_cell, self.per_cell = int(min_per_cell), int(max_per_cell), int(per_cell)
        self.inflow = tuple(inflow)
        for f in self.inflow:
            if not isinstance(f, Inflow):
                raise ValueError(f"inflow must be a sequence of Inflow, got {type(f).__name__}")
        self.rng = np.random.default_rng(seed)
        self.sort = bool(sort)

    def apply(self, grid: StaggeredGrid, swarm: MarkerSwarm,
              fields: Mapping[str, tuple[str, np.ndarray]] | None = None, *, surface=None) -> dict[str, int]:
        """Plan one population-control pass and apply it to ``swarm`` in place.

        The same as ``self.plan(grid, swarm, fields, surface=surface).apply_to(grid, swarm)``.

        Returns
        -------
        dict
            ``{"outflow": removed outside, "deleted": thinned, "injected": new markers,
            "inflow": new markers that took an inflow side's material}``.
        """
        return self.plan(grid, swarm, fields, surface=surface).apply_to(grid, swarm)

    def plan(self, grid: StaggeredGrid, swarm: MarkerSwarm,
             fields: Mapping[str, tuple[str, np.ndarray]] | None = None, *, surface=None) -> PopulationChange:
        """The markers one pass removes and adds, without changing ``swarm``.

        Parameters
        ----------
        grid : StaggeredGrid
        swarm : MarkerSwarm
        fields : mapping, optional
            ``{property: (family, field)}`` grid fields for properties whose
            policy is ``"grid"``.
        surface : (array_like, array_like, int), optional
            ``(x, height, air)``: a rock surface (m) and the air's material id.
            A new marker takes its material and ``"nearest"`` properties from
            the nearest marker on its own side of the surface (air above,
            rock below), so that a cell the surface cuts never gets air below
            it or rock above it (air below the surface would float, and would
            become sediment that nothing deposited). None: the nearest marker.

        Returns
        -------
        PopulationChange
        """
        fields = dict(fields or {})
        for name, spec in swarm.schema.items():
            if spec.new_value == "grid" and name not in fields:
                raise ValueError(f"property {name!r} has policy 'grid': pass fields={{{name!r}: (family, array)}}")
        for f in self.inflow:
            unknown = sorted(set(f.values) - set(swarm.schema))
            if unknown:
                raise ValueError(f"inflow values for {unknown}: no such marker property; have {sorted(swarm.schema)}")
        if not (np.all(np.isfinite(swarm.x)) and np.all(np.isfinite(swarm.y))):
            raise ValueError("marker positions must be finite, got NaN or inf (a failed solve or advection?)")
        # the markers that stay are all of them unless some left the domain or are thinned out
        # (``keep`` None): no copy of the swarm's arrays in the common case
        outside = ~grid.contains(swarm.x, swarm.y)
        n_out = int(np.count_nonzero(outside))
        keep = ~outside if n_out else None
        x, y = (swarm.x, swarm.y) if keep is None else (swarm.x[keep], swarm.y[keep])

        cells = cell_ids(grid, x, y)
        counts = bincount(cells, grid.n_cells)
        n_del = 0
        if counts.max(initial=0) > self.max_per_cell:
            drop = self._thin(cells, counts)
            n_del = int(drop.size)
            stay = np.ones(x.size, dtype=bool)
            stay[drop] = False
            if keep is None:
                keep = stay
            else:
                keep[np.flatnonzero(keep)[drop]] = False
            x, y = x[stay], y[stay]
            counts = np.minimum(counts, self.max_per_cell)

        under = np.flatnonzero(counts < self.min_per_cell)
        new_cells = np.repeat(under, self.per_cell - counts[under])
        change = PopulationChange(None if keep is None else ~keep,
                                  counts={"outflow": n_out, "deleted": n_del, "injected": int(new_cells.size),
                                          "inflow": 0}, sort=self.sort)
        if new_cells.size:
            self._inject(grid, swarm, keep, x, y, new_cells, fields, change, surface)
        self._layer_inflow(grid, swarm, keep, change)
        return change

    def _layer_inflow(self, grid, swarm, keep, change) -> None:
        """Markers along a stratigraphy inflow, old (that stay) and new, take the layering's material."""
        for f in self.inflow:
            if f.stratigraphy is None:
                continue
            old = f.along(grid, swarm.x, swarm.y)
            if keep is not None:
                old &= keep
            index = np.flatnonzero(old)
            if index.size:
                change.relabel.append((index, f.stratigraphy.materials_at(swarm.y[index], swarm.material[index])))
            if change.x.size:
                new = f.along(grid, change.x, change.y)
                change.material[new] = f.stratigraphy.materials_at(change.y[new], change.material[new])

    def _thin(self, cells: np.ndarray, counts: np.ndarray) -> np.ndarray:
        """Indices of randomly chosen markers to delete from overfull cells."""
        idx = np.flatnonzero(counts[cells] > self.max_per_cell)
        idx = self.rng.permutation(idx)
        c = cells[idx]
        order = np.argsort(c, kind="stable")
        idx, c = idx[order], c[order]
        first = np.searchsorted(c, c, side="left")
        rank = np.arange(c.size) - first
        return idx[rank >= self.max_per_cell]

    def _inject(self, grid, swarm, keep, x_kept, y_kept, new_cells, fields, change, surface=None) -> None:
        """New markers in ``new_cells``, valued from the markers that stay (mask ``keep``, None: all)."""
        x, y = random_in_cells(grid, new_cells, self.rng)
        side = np.full(new_cells.size, -1)
        for k, f in enumerate(self.inflow):
            if f.material is None:   # a stratigraphy inflow layers its markers after the injection
                continue
            in_side = f.cells(grid).ravel()[new_cells] & (side < 0)
            side[in_side] = k
        need_nearest = np.any(side < 0) or any(s.new_value == "nearest" for s in swarm.schema.values())
        near = None
        if need_nearest:
            if x_kept.size == 0:
                raise ValueError("population control cannot inject by nearest marker into an empty swarm; "
                                 "give the cells an Inflow side or start with markers")
            near = nearest_marker(grid, x_kept, y_kept, x, y)
            self._from_interior(grid, x_kept, y_kept, x, y, new_cells, side, near)
            if keep is not None:
                near = np.flatnonzero(keep)[near]
            if surface is not None:
                near = _nearest_on_own_side(grid, swarm, keep, x, y, near, surface)
        material = swarm.material[near] if near is not None else np.zeros(x.size, dtype=np.int32)
        props = {}
        for name, spec in swarm.schema.items():
            old = swarm.properties[name]
            if spec.new_value == "nearest":
                v = old[near]
            elif spec.new_value == "grid":
                family, arr = fields[name]
                v = grid_to_markers(grid, family, arr, x, y).astype(old.dtype, copy=False)
            else:
                v = np.full(x.size, spec.new_value, dtype=old.dtype)
            props[name] = v
        for k, f in enumerate(self.inflow):
            sel = side == k
            if not np.any(sel):
                continue
            material[sel] = f.material
            for name, value in f.values.items():
                props[name][sel] = value
        change.x, change.y, change.material, change.properties = x, y, material, props
        change.counts["inflow"] = int(np.count_nonzero(side >= 0))

    def _from_interior(self, grid, x_kept, y_kept, x, y, new_cells, side, near) -> None:
        """``near`` (indices into the kept markers) of new markers in ``from_interior`` cells: their own row's nearest.

        The donors are the kept markers of the same cell row within the
        first three cell columns from the side (the layering next to it).
        """
        for f in self.inflow:
            if not f.from_interior:
                continue
            mine = f.cells(grid).ravel()[new_cells] & (side < 0)
            if f.rows is not None:
                mine &= np.repeat(f.rows, grid.nx)[new_cells]
            if not mine.any():
                continue
            rows_new = new_cells // grid.nx
            reach = 3 * grid.dx
            near_side = x_kept < grid.x0 + reach if f.side == "left" else x_kept > grid.x1 - reach
            row_kept = np.clip(((y_kept - grid.y0) / grid.dy).astype(np.int64), 0, grid.ny - 1)
            for r in np.unique(rows_new[mine]):
                query = np.flatnonzero(mine & (rows_new == r))
                pool = np.flatnonzero(near_side & (row_kept == r))
                if pool.size == 0:
                    continue            # an empty row next to the side: the nearest marker anywhere
                d2 = (x_kept[pool][None, :] - x[query][:, None]) ** 2 + (y_kept[pool][None, :] - y[query][:, None]) ** 2
                near[query] = pool[np.argmin(d2, axis=1)]


def _nearest_on_own_side(grid, swarm, keep, x, y, near, surface) -> np.ndarray:
    """``near`` with each new marker's donor taken from its own side of the rock ``surface`` where one exists."""
    chain_x, chain_h, air = surface
    below = y < np.interp(x, chain_x, chain_h)
    kept = np.arange(len(swarm)) if keep is None else np.flatnonzero(keep)
    kept_air = swarm.material[kept] == int(air)
    donor_is_air = swarm.material[near] == int(air)
    out = near.copy()
    for new, pool, wants_air in ((below, kept[~kept_air], False), (~below, kept[kept_air], True)):
        wrong = new & (donor_is_air != wants_air)
        if wrong.any() and pool.size:
            out[wrong] = pool[nearest_marker(grid, swarm.x[pool], swarm.y[pool], x[wrong], y[wrong])]
    return out


@dataclass
class PopulationChange:
    """The increment of one population-control pass: markers removed and added.

    Attributes
    ----------
    remove : ndarray of bool or None
        Markers of the swarm the pass was planned on that go (outflow and
        thinning); None when none goes.
    x, y : ndarray
        Positions of the new markers (m).
    material : ndarray of int
        Their material ids.
    properties : dict
        Their value of every marker property.
    counts : dict
        ``{"outflow", "deleted", "injected", "inflow"}`` marker counts.
    sort : bool
        Sort the swarm by cell after adding markers.
    relabel : list of (ndarray of int, ndarray of int)
        New materials of markers of the planning swarm (indices, ids): a
        stratigraphy inflow's layering.
    """

    remove: np.ndarray | None
    x: np.ndarray = field(default_factory=lambda: np.empty(0))
    y: np.ndarray = field(default_factory=lambda: np.empty(0))
    material: np.ndarray = field(default_factory=lambda: np.empty(0, dtype=np.int32))
    properties: dict = field(default_factory=dict)
    counts: dict = field(default_factory=dict)
    sort: bool = True
    relabel: list = field(default_factory=list)

    def apply_to(self, grid: StaggeredGrid, swarm: MarkerSwarm) -> dict[str, int]:
        """Relabel, remove and add the planned markers (new ones get new ids); return :attr:`counts`."""
        if self.remove is not None and self.remove.shape != (len(swarm),):
            raise ValueError(f"this change was planned on {self.remove.size} markers, the swarm has {len(swarm)}")
        for index, material in self.relabel:
            swarm.material[index] = material
        if self.remove is not None:
            swarm.keep(~self.remove)
        if self.x.size:
            swarm.append(self.x, self.y, self.material,
                         {k: self.properties.get(k, np.empty(0)) for k in swarm.properties})
            if self.sort:
                swarm.sort_by_cell(grid)
        return dict(self.counts)
