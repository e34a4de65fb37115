"""Detrital age distributions: the ages of the sediment a Landlab map's catchments deliver to their outlets.

The sediment leaving an outlet mixes the rock eroded in its catchment, each
node contributing in proportion to its erosion rate times its cell area (the
sediment flux it supplies; Brewer et al. 2003, Ruhl & Hodges 2005, Pecube's
detrital module, Whipp et al. 2009). A grain from a node carries that node's
surface age, dated with an uncertainty; the distribution of grain ages
at the outlet is then the erosion-weighted probability density

    p(a) = sum_i w_i N(a; a_i, s_i) / sum_i w_i,   w_i = max(E_i, 0) A_i,

over the catchment's nodes ``i`` with a finite age ``a_i`` (Myr), ``E_i`` the
erosion (exhumation) rate (m/yr) and ``A_i`` the cell area (m^2; boundary
nodes have none and supply nothing); the grain
age's 1-sigma ``s_i = sqrt((r a_i)^2 + h^2)`` (a relative error ``r``, and the
age grid's spacing ``h`` so that the density of a zero age stays resolved):
the probability density plot of detrital thermochronology (Brandon 1996).
The catchments are Landlab's flow routing (``flow__receiver_node``, as
``FlowAccumulator`` leaves it; :func:`landlab.utils.get_watershed_mask`). A
node that is eroded nowhere contributes nothing; a catchment with no eroding
node has no distribution (NaN).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from litholab.validation import check_finite

#: Relative 1-sigma uncertainty of a grain age by default (5 %).
RELATIVE_ERROR = 0.05


def outlet_nodes(grid, outlet) -> np.ndarray:
    """The node ids of an outlet: an int, a sequence of ints, or ``"left"``/``"right"`` (the open edge nodes there).

    Raises
    ------
    ValueError
        For a node id outside the grid, an edge without open nodes, or anything else.
    """
    if isinstance(outlet, str):
        if outlet not in ("left", "right"):
            raise ValueError(f"an outlet must be a node id, a list of node ids, 'left' or 'right', got {outlet!r}")
        column = 0 if outlet == "left" else grid.shape[1] - 1
        nodes = np.asarray(grid.nodes[:, column]).ravel()
        nodes = nodes[grid.status_at_node[nodes] != grid.BC_NODE_IS_CLOSED]
        if nodes.size == 0:
            raise ValueError(f"the {outlet} edge of the map has no open node to be an outlet")
        return nodes
    ids = np.atleast_1d(np.asarray(outlet))
    if ids.size == 0 or ids.dtype.kind not in "iu" or np.any((ids < 0) | (ids >= grid.number_of_nodes)):
        raise ValueError(f"an outlet must be node ids in [0, {grid.number_of_nodes - 1}], 'left' or 'right', "
                         f"got {outlet!r}")
    return ids.astype(np.int64)


def catchment(grid, outlet) -> np.ndarray:
    """Boolean mask of the nodes whose flow reaches ``outlet`` (:func:`outlet_nodes`), the outlet's nodes included."""
    from landlab.utils import get_watershed_mask

    if "flow__receiver_node" not in grid.at_node:
        raise ValueError("detrital ages need Landlab's flow routing on the map (flow__receiver_node): run "
                         "FlowAccumulator first")
    mask = np.zeros(grid.number_of_nodes, dtype=bool)
    for node in outlet_nodes(grid, outlet):
        mask |= get_watershed_mask(grid, int(node))
    return mask


def detrital_age_pdf(grid, ages, outlets: Mapping | Sequence, age_grid, *, erosion_rate="rock__exhumation_rate",
                     relative_error: float = RELATIVE_ERROR) -> tuple[np.ndarray, np.ndarray]:
    """Erosion-weighted detrital age densities at the ``outlets`` of a Landlab map (module docstring).

    Parameters
    ----------
    grid : landlab.RasterModelGrid
        The map, with Landlab's flow routing.
    ages : str or array_like
        Surface ages at the nodes (Myr; NaN where none), or the name of a node field.
    outlets : mapping or sequence
        ``{name: outlet}`` or a sequence of outlets (:func:`outlet_nodes`).
    age_grid : array_like
        Increasing ages at which the density is evaluated (Myr, evenly spaced).
    erosion_rate : str or array_like, optional
        Erosion rate at the nodes (m/yr) or a node field's name.
    relative_error : float, optional
        Relative 1-sigma error of a grain age (default 5 %).

    Returns
    -------
    pdf : ndarray
        Shape ``(n_outlets, n_ages)``, 1/Myr; NaN for a catchment without eroding dated nodes.
    weight : ndarray
        The summed weight of each catchment (m^3/yr: the eroded volume rate its dated nodes deliver).

    Examples
    --------
    Two nodes draining to one outlet, the faster-eroding twice as heavy:

    >>> from landlab import RasterModelGrid
    >>> from landlab.components import FlowAccumulator
    >>> g = RasterModelGrid((3, 4), xy_spacing=1000.0)
    >>> z = g.add_field("topographic__elevation", g.x_of_node.astype(float), at="node")
    >>> g.set_closed_boundaries_at_grid_edges(True, True, False, True)
    >>> FlowAccumulator(g).run_one_step()
    >>> ages = np.where(g.x_of_node == 1000.0, 2.0, 10.0)
    >>> rate = np.where(g.x_of_node == 1000.0, 2e-3, 1e-3)
    >>> a = np.linspace(0.0, 20.0, 2001)
    >>> pdf, w = detrital_age_pdf(g, ages, [4], a, erosion_rate=rate)
    >>> round(float(np.trapezoid(np.where(a < 6.0, pdf[0], 0.0), a)), 3)
    0.667
    """
    a = check_finite("age_grid", age_grid, "Myr")
    if a.ndim != 1 or a.size < 2 or np.any(np.diff(a) <= 0):
        raise ValueError(f"age_grid must be increasing ages (Myr), at least 2, got shape {a.shape}")
    if not (np.isfinite(relative_error) and relative_error >= 0):
        raise ValueError(f"relative_error must be a finite number >= 0, got {relative_error!r}")
    age = np.asarray(grid.at_node[ages] if isinstance(ages, str) else ages, dtype=float)
    rate = np.asarray(grid.at_node[erosion_rate] if isinstance(erosion_rate, str) else erosion_rate, dtype=float)
    for label, v in (("ages", age), ("erosion_rate", rate)):
        if v.shape != (grid.number_of_nodes,):
            raise ValueError(f"{label} must have one value per node ({grid.number_of_nodes}), got shape {v.shape}")
    named = dict(outlets) if isinstance(outlets, Mapping) else dict(enumerate(outlets))
    h = float(np.mean(np.diff(a)))
    area = np.asarray(grid.cell_area_at_node, dtype=float)     # 0 at boundary nodes: they supply no sediment
    pdf = np.full((len(named), a.size), np.nan)
    weight = np.zeros(len(named))
    for k, outlet in enumerate(named.values()):
        inside = catchment(grid, outlet) & np.isfinite(age) & np.isfinite(rate)
        w = np.where(inside, np.maximum(rate, 0.0) * area, 0.0)
        weight[k] = float(w.sum())
        if weight[k] <= 0.0:
            continue
        nodes = np.flatnonzero(w > 0.0)
        s = np.hypot(relative_error * age[nodes], h)
        kernel = np.exp(-0.5 * ((a[None, :] - age[nodes, None]) / s[:, None]) ** 2) / (s[:, None] * np.sqrt(2 * np.pi))
        pdf[k] = (w[nodes] @ kernel) / weight[k]
    return pdf, weight


__all__ = ["RELATIVE_ERROR", "catchment", "detrital_age_pdf", "outlet_nodes"]
