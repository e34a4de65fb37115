"""Eulerian rock-type transport: the donor-cell foil of marker transport in the 2D model.

With ``Model(..., composition=UpwindComposition())`` the rock type is a set of
volume fractions on the cell centres (the pressure nodes),
``state.fields["material_fraction"]`` of shape ``(n_materials, ny, nx)``, each
cell summing to 1. They are set once from the markers' materials (marker
counts per cell) when the model is built; from then on they *are* the rock
type:

* density, thermal expansion, conductivity, ``rho c`` and heat production of a
  marker are the fraction-weighted arithmetic means of the materials' values;
* viscosity: every material's rheology law is evaluated at the marker (with the
  marker's temperature, pressure, strain rate, accumulated strain) and the
  values are mixed with the fraction weights by the flow's ``viscosity_mean``
  (geometric by default, ``exp(sum w log eta)``;
  :meth:`litholab.materials.MaterialTable.mixture_viscosity`);
* the markers -> grid averaging of those marker values is unchanged, so a
  model whose fractions are pure (0 or 1) sees exactly what the marker model sees.

The weights at a marker are, by default, the fractions of the cell it lies in
(``interpolation="cell"``): a layer set up on whole cells then starts with the
very properties of the marker model, and the difference between the two methods
is the transport alone. ``"bilinear"`` interpolates the fractions from the
four nearest cell centres (clamped at the domain edge, so weights stay in
[0, 1] and sum to 1), which smooths the property one more half cell.

Each step, after the markers move, the fractions are advanced by first-order
donor-cell upwind in flux form (:func:`litholab.eulerian.upwind_step`) with the
step's velocity, in equal sub-steps within ``courant`` of the upwind stability
limit. In a closed box with a divergence-free flow the flux form conserves each
material's area to round-off, but it smears an interface with the numerical
diffusivity ``|u| dx / 2 (1 - C)`` (``C`` the sub-step's Courant number): a
thin weak layer diffuses into its surroundings, which is why marker-in-cell
codes carry rock type on markers instead (Gerya 2019, ch. 8). After each sub-step negative round-off
is clipped and each cell renormalised to sum 1 (a Stokes velocity is
divergence-free only to the solver's tolerance).

The markers' ``material`` is not read by the equations while a composition
exists. After each step it is set to the material of largest weight at the
marker (for plots, output and the surface process's choice of which markers
to change).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..eulerian import upwind_dt_limit, upwind_step
from ..grid import StaggeredGrid
from ..markers.locate import cell_ids, check_positions, markers_per_cell
from ..registry import check_name, register, register_names
from ..validation import check_finite

#: How fractions on cell centres are read at a marker (family ``fraction_interpolation``).
INTERPOLATIONS = register_names("fraction_interpolation", {
    "cell": "the fractions of the cell the marker lies in",
    "bilinear": "bilinear from the four nearest cell centres"})


__all__ = ["INTERPOLATIONS", "UpwindComposition", "cell_fraction_from_markers", "layer_metrics",
           "material_fractions", "node_material", "transfer_fractions"]


@dataclass(frozen=True)
class UpwindComposition:
    """Rock type as volume fractions on cell centres, transported by donor-cell upwind.

    Parameters
    ----------
    courant : float, optional
        Courant number of the upwind sub-steps, in (0, 1]: each sub-step is at
        most ``courant`` times the stability limit
        ``1 / (max|vx| / dx + max|vy| / dy)`` (s). The numerical diffusivity
        ``|u| dx / 2 (1 - C)`` shrinks as ``C`` approaches 1.
    inflow_fraction : array_like of float, optional
        Fractions (dimensionless, shape ``(n_materials,)``, each >= 0, summing
        to 1) carried in where the boundary velocity points inward. None
        (default): zero gradient, inflow brings the boundary cell's own fractions.
    interpolation : {"cell", "bilinear"}, optional
        Fraction weights at a marker: those of the cell it lies in (default),
        or bilinear from the four nearest cell centres.

    Examples
    --------
    >>> UpwindComposition(courant=0.5).courant
    0.5
    >>> UpwindComposition(courant=1.5)
    Traceback (most recent call last):
    ...
    ValueError: courant must be in (0, 1] (fraction of the upwind stability limit), got 1.5
    >>> UpwindComposition(inflow_fraction=[0.5, 0.6])
    Traceback (most recent call last):
    ...
    ValueError: inflow_fraction must sum to 1, got sum 1.1 ([0.5, 0.6])
    """

    courant: float = 0.5
    inflow_fraction: object = None
    interpolation: str = "cell"
    _inflow: tuple | None = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self):
        c = self.courant
        if isinstance(c, bool) or not isinstance(c, (int, float, np.integer, np.floating)) \
                or not 0.0 < float(c) <= 1.0:
            raise ValueError(f"courant must be in (0, 1] (fraction of the upwind stability limit), got {c!r}")
        object.__setattr__(self, "courant", float(c))
        check_name("fraction_interpolation", self.interpolation, "interpolation")
        if self.inflow_fraction is not None:
            f = np.asarray(self.inflow_fraction, dtype=float)
            if f.ndim != 1 or f.size == 0:
                raise ValueError(f"inflow_fraction must be a 1D sequence of one fraction per material, "
                                 f"got shape {f.shape}")
            check_finite("inflow_fraction", f)
            if np.any(f < 0.0):
                raise ValueError(f"inflow_fraction must be >= 0 for every material, got {f.tolist()}")
            if abs(float(f.sum()) - 1.0) > 1e-9:
                raise ValueError(f"inflow_fraction must sum to 1, got sum {float(f.sum()):.6g} ({f.tolist()})")
            object.__setattr__(self, "_inflow", tuple(float(v) for v in f))

    # -- set-up ----------------------------------------------------------------------------------------
    def initial_fraction(self, grid: StaggeredGrid, x, y, material, n_materials: int) -> np.ndarray:
        """Fractions from the markers: each material's share of the markers in each cell.

        Parameters
        ----------
        grid : StaggeredGrid
        x, y : ndarray
            Marker positions (m).
        material : ndarray of int
            Marker material ids.
        n_materials : int
            Number of materials of the table.

        Returns
        -------
        ndarray, shape (n_materials, ny, nx)
            Dimensionless fractions, each cell summing to 1.

        Raises
        ------
        ValueError
            If ``inflow_fraction`` does not have ``n_materials`` entries, or a
            cell holds no marker (its fraction would be undefined).
        """
        if self._inflow is not None and len(self._inflow) != n_materials:
            raise ValueError(f"inflow_fraction must have one entry per material ({n_materials}), "
                             f"got {len(self._inflow)}")
        fractions, counts = _fractions_and_counts(grid, x, y, material, n_materials)
        empty = int(np.count_nonzero(counts == 0))
        if empty:
            iy, ix = np.argwhere(counts == 0)[0]
            raise ValueError(f"markers: {empty} of {counts.size} cells hold no marker (first: row {iy}, column "
                             f"{ix}); a composition needs at least one marker in every cell to set its fractions")
        return fractions

    # -- transport -------------------------------------------------------------------------------------
    def substeps(self, grid: StaggeredGrid, vx, vy, dt: float) -> int:
        """Number of equal upwind sub-steps over ``dt`` (s) within ``courant`` of the stability limit."""
        limit = upwind_dt_limit(grid, vx, vy)
        if not np.isfinite(limit):
            return 0
        return max(1, math.ceil(dt / (self.courant * limit) * (1.0 - 1e-12)))

    def advance(self, grid: StaggeredGrid, fraction, vx, vy, dt: float) -> tuple[np.ndarray, int]:
        """Advance the fractions over ``dt`` (s) through the staggered velocity ``vx, vy`` (m/s).

        Parameters
        ----------
        grid : StaggeredGrid
        fraction : ndarray, shape (n_materials, ny, nx)
            Dimensionless fractions on the cell centres.
        vx, vy : ndarray
            Velocities on the vx and vy nodes (m/s).
        dt : float
            The step (s).

        Returns
        -------
        fraction : ndarray
            The new fractions (a new array), each cell summing to 1.
        substeps : int
            The number of donor-cell sub-steps taken (0 for a fluid at rest).
        """
        f = check_fraction(grid, fraction)
        n = self.substeps(grid, vx, vy, dt)
        if n == 0:
            return f.copy(), 0
        sub = dt / n
        inflow = self._inflow
        out = f.copy()
        for _ in range(n):
            for k in range(out.shape[0]):  # a few materials, each one field of the numba kernel
                out[k] = upwind_step(grid, out[k], vx, vy, sub, inflow_value=None if inflow is None else inflow[k])
            _normalise(out)
        return out, n

    # -- weights at markers ----------------------------------------------------------------------------
    def at_markers(self, grid: StaggeredGrid, fraction, x, y) -> np.ndarray:
        """Fraction weights at points ``x, y`` (m), shape ``(n_materials, n)``, each column summing to 1.

        ``"cell"``: the fractions of the cell each point lies in; ``"bilinear"``:
        interpolated from the four nearest cell centres with the interpolation
        coordinates clamped to the centres' range (constant in the half cell
        along the edge), so that the weights stay convex.
        """
        f = np.asarray(fraction)
        nm = f.shape[0]
        flat = f.reshape(nm, -1)
        if self.interpolation == "cell":
            return np.take(flat, cell_ids(grid, x, y), axis=1)
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        u = np.clip((x - grid.x0) / grid.dx - 0.5, 0.0, grid.nx - 1.0)
        v = np.clip((y - grid.y0) / grid.dy - 0.5, 0.0, grid.ny - 1.0)
        j0 = np.minimum(u.astype(np.intp), max(grid.nx - 2, 0))
        i0 = np.minimum(v.astype(np.intp), max(grid.ny - 2, 0))
        j1, i1 = np.minimum(j0 + 1, grid.nx - 1), np.minimum(i0 + 1, grid.ny - 1)
        a, b = u - j0, v - i0
        nx = grid.nx
        return ((1 - a) * (1 - b) * np.take(flat, i0 * nx + j0, axis=1)
                + a * (1 - b) * np.take(flat, i0 * nx + j1, axis=1)
                + (1 - a) * b * np.take(flat, i1 * nx + j0, axis=1) + a * b * np.take(flat, i1 * nx + j1, axis=1))

    def marker_material(self, grid: StaggeredGrid, fraction, x, y) -> np.ndarray:
        """The material of largest weight at points ``x, y`` (m), int32 ids (the first on a tie).

        ``"cell"``: the largest fraction of the point's cell; ``"bilinear"``:
        of the interpolated weights (:meth:`at_markers`).
        """
        f = np.asarray(fraction)
        if self.interpolation == "cell":
            return np.argmax(f, axis=0).astype(np.int32).ravel()[cell_ids(grid, x, y)]
        w = self.at_markers(grid, f, x, y)
        best, out = w[0].copy(), np.zeros(w.shape[1], dtype=np.int32)
        for k in range(1, w.shape[0]):  # a few materials, each a vectorised comparison
            larger = w[k] > best
            best[larger] = w[k][larger]
            out[larger] = k
        return out


def check_fraction(grid: StaggeredGrid, fraction, name: str = "material_fraction") -> np.ndarray:
    """Return ``fraction`` as float64 of shape ``(n_materials, ny, nx)``, finite, or raise naming ``name``."""
    f = np.asarray(fraction, dtype=float)
    if f.ndim != 3 or f.shape[1:] != (grid.ny, grid.nx):
        raise ValueError(f"{name} must have shape (n_materials, {grid.ny}, {grid.nx}) (cell centres), "
                         f"got shape {f.shape}")
    if not np.all(np.isfinite(f)):
        bad = int(np.count_nonzero(~np.isfinite(f)))
        raise ValueError(f"{name} must be finite, got {bad} NaN or infinite values of {f.size}")
    return f


def _normalise(f: np.ndarray) -> None:
    """Clip negative round-off and rescale each cell to sum 1, in place."""
    np.maximum(f, 0.0, out=f)
    total = f.sum(axis=0)
    np.divide(f, total, out=f, where=total > 0.0)


def _fractions_and_counts(grid, x, y, material, n_materials):
    """Per-material marker shares per cell (n_materials, ny, nx) and marker counts (ny, nx); 0 in empty cells."""
    x, y = check_positions(grid, x, y)
    material = np.asarray(material, dtype=np.intp)
    nc = grid.n_cells
    cells = cell_ids(grid, x, y)
    counts = np.bincount(cells, minlength=nc)
    per = np.bincount(material * nc + cells, minlength=n_materials * nc).reshape(n_materials, nc)
    share = np.divide(per, counts, out=np.zeros(per.shape), where=counts > 0)
    return share.reshape(n_materials, grid.ny, grid.nx), counts.reshape(grid.ny, grid.nx)


def material_fractions(grid: StaggeredGrid, markers, n_materials: int) -> np.ndarray:
    """Every material's share of the markers in each cell, shape ``(n_materials, ny, nx)`` (0 in empty cells).

    Parameters
    ----------
    grid : StaggeredGrid
    markers : MarkerSwarm
    n_materials : int
        Number of materials (ids ``0 .. n_materials - 1``).
    """
    return _fractions_and_counts(grid, markers.x, markers.y, markers.material, int(n_materials))[0]


def cell_fraction_from_markers(grid: StaggeredGrid, markers, material_id: int) -> np.ndarray:
    """The share of the markers in each cell that carry ``material_id``, shape ``(ny, nx)``.

    Dimensionless, in [0, 1]; 0 in a cell without markers. The marker
    method's counterpart of one material's ``material_fraction``, for
    :func:`layer_metrics`.

    Examples
    --------
    >>> from litholab.markers import MarkerSwarm
    >>> g = StaggeredGrid(2, 2, width=2.0, height=2.0)
    >>> s = MarkerSwarm([0.2, 0.4, 0.6, 1.5], [0.5, 0.5, 0.5, 0.5], [1, 1, 0, 1])
    >>> cell_fraction_from_markers(g, s, 1).round(3).tolist()
    [[0.667, 1.0], [0.0, 0.0]]
    """
    material_id = int(material_id)
    x, y = check_positions(grid, markers.x, markers.y)
    cells = cell_ids(grid, x, y)
    counts = np.bincount(cells, minlength=grid.n_cells)
    hits = np.bincount(cells[markers.material == material_id], minlength=grid.n_cells)
    out = np.divide(hits, counts, out=np.zeros(grid.n_cells), where=counts > 0)
    return out.reshape(grid.ny, grid.nx)


def layer_metrics(grid: StaggeredGrid, fraction, initial_area: float) -> dict:
    """Area of one material and how much of it is smeared, from its fraction per cell.

    Parameters
    ----------
    grid : StaggeredGrid
    fraction : ndarray, shape (ny, nx)
        The material's fraction in each cell (dimensionless).
    initial_area : float
        The layer's area at the start (m^2, > 0).

    Returns
    -------
    dict
        ``area`` (m^2): ``sum f dx dy``; ``area_error`` (dimensionless, signed):
        ``area / initial_area - 1``; ``smeared_fraction`` (dimensionless, in
        [0, 1]): ``sum(f A over cells with f < 0.5) / sum(f A)``, the part of
        the layer that sits in cells where it is no longer the majority, i.e.
        spread beyond its thickness (0 for a layer on whole cells, 0 when the
        area is 0).

    Examples
    --------
    >>> g = StaggeredGrid(4, 2, width=4.0, height=2.0)
    >>> m = layer_metrics(g, np.array([[0.0, 1.0, 0.6, 0.4], [0.0, 0.0, 0.0, 0.0]]), initial_area=2.0)
    >>> m["area"], m["area_error"], round(m["smeared_fraction"], 6)
    (2.0, 0.0, 0.2)
    """
    f = np.asarray(fraction, dtype=float)
    if f.shape != (grid.ny, grid.nx):
        raise ValueError(f"fraction must have shape ({grid.ny}, {grid.nx}) (cell centres), got shape {f.shape}")
    check_finite("fraction", f)
    initial_area = float(initial_area)
    if not np.isfinite(initial_area) or initial_area <= 0.0:
        raise ValueError(f"initial_area must be > 0 m^2, got {initial_area!r}")
    cell = grid.dx * grid.dy
    total = float(f.sum())
    area = total * cell
    smeared = float(f[f < 0.5].sum()) / total if total > 0 else 0.0
    return {"area": area, "area_error": area / initial_area - 1.0, "smeared_fraction": smeared}


def transfer_fractions(grid: StaggeredGrid, fraction, x, y, index, old, new) -> np.ndarray:
    """Fractions after some markers changed material: each cell's share of changed markers moves.

    In each cell, ``(markers changed from a to b) / (markers in the cell)`` of
    fraction moves from material ``a`` to ``b``; where more would leave ``a``
    than the cell holds, every transfer out of ``a`` is scaled down to what
    there is. Each cell keeps summing to 1.

    Parameters
    ----------
    grid : StaggeredGrid
    fraction : ndarray, shape (n_materials, ny, nx)
        Fractions before the change (dimensionless).
    x, y : ndarray
        Positions of all markers (m).
    index : ndarray of int
        The changed markers.
    old, new : ndarray of int
        Their material ids before and after.

    Returns
    -------
    ndarray
        The new fractions (a new array).
    """
    f = check_fraction(grid, fraction)
    nm, nc = f.shape[0], grid.n_cells
    index = np.asarray(index, dtype=np.intp)
    old = np.broadcast_to(np.asarray(old, dtype=np.intp), index.shape)
    new = np.broadcast_to(np.asarray(new, dtype=np.intp), index.shape)
    moved = old != new
    if not moved.any():
        return f.copy()
    x, y = np.asarray(x), np.asarray(y)
    counts = markers_per_cell(grid, x, y).ravel()
    cells = cell_ids(grid, x[index[moved]], y[index[moved]])
    keys, n = np.unique((cells * nm + old[moved]) * nm + new[moved], return_counts=True)
    cell, src, dst = keys // (nm * nm), (keys // nm) % nm, keys % nm
    share = n / counts[cell]
    flat = f.reshape(nm, nc)
    out_of = np.bincount(cell * nm + src, weights=share, minlength=nc * nm)
    have = flat[src, cell]
    scale = np.minimum(1.0, have / out_of[cell * nm + src])
    amount = share * scale
    delta = (np.bincount(dst * nc + cell, weights=amount, minlength=nm * nc)
             - np.bincount(src * nc + cell, weights=amount, minlength=nm * nc))
    result = flat + delta.reshape(nm, nc)
    _normalise(result)
    return result.reshape(f.shape)


def node_material(section_grid, x, y, material, n_materials: int) -> np.ndarray:
    """The most common marker material around each basic node (``-1`` where no marker is near).

    Each marker counts for the basic node nearest to it (its quarter-cell
    neighbourhood); ties go to the lower id.

    Parameters
    ----------
    section_grid : StaggeredGrid
        The section.
    x, y : array_like
        Marker positions (m).
    material : array_like of int
        Marker material ids, in ``[0, n_materials)``.
    n_materials : int
        Number of materials.

    Returns
    -------
    ndarray of int32, shape ``(ny + 1, nx + 1)`` (rows upward)

    Examples
    --------
    >>> from litholab.grid import StaggeredGrid
    >>> g = StaggeredGrid(2, 2, 2.0, 2.0)
    >>> node_material(g, [0.1, 0.2, 0.1, 1.9], [0.1, 0.1, 0.2, 1.9], [1, 1, 0, 2], 3)
    array([[ 1, -1, -1],
           [-1, -1, -1],
           [-1, -1,  2]], dtype=int32)
    """
    rows, cols = section_grid.shape("basic")
    ix = np.clip(np.rint((np.asarray(x) - section_grid.x0) / section_grid.dx).astype(np.intp), 0, cols - 1)
    iy = np.clip(np.rint((np.asarray(y) - section_grid.y0) / section_grid.dy).astype(np.intp), 0, rows - 1)
    mat = np.asarray(material, dtype=np.intp)
    counts = np.bincount((iy * cols + ix) * n_materials + mat, minlength=rows * cols * n_materials)
    counts = counts.reshape(rows * cols, n_materials)
    out = np.argmax(counts, axis=1).astype(np.int32)
    out[counts.sum(axis=1) == 0] = -1
    return out.reshape(rows, cols)


register("material_transport", "markers", None,
         description="the markers carry the rock type: no numerical diffusion (Gerya 2019, ch. 8)")
register("material_transport", "upwind", UpwindComposition,
         description="cell fractions advected by donor-cell upwind: the Eulerian foil, which smears thin layers")
