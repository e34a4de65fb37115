"""Verification case ``weak_layer_diffusion`` (group ``plasticity``): a thin layer carried by markers and by upwind.

A thin weak layer (``evaporite``, ``WEAK_LAYER["thickness"]`` thick, on whole
cells at every resolution) lies across a closed square box of ``basement``.
A prescribed, divergence-free cellular flow (one vortex filling the box,
stream function ``psi = U L / pi sin(pi x / L) sin(pi y / L)``, the staggered
velocity its discrete curl, so that the discrete divergence is zero to
round-off and nothing crosses the walls) folds and stretches the layer into a
spiral for ``T = duration * L / U`` (:data:`WEAK_LAYER`), then the flow is reversed for another ``T``: the exact map
over ``2 T`` is the identity, so the layer must come back where it started.
Both runs go through :class:`~litholab.model.Model` with a
:class:`~litholab.model.PrescribedFlow` and rk4 markers at Courant 0.5:

* ``markers``: the markers' material carries the rock type; the layer's
  fraction per cell is the share of its markers
  (:func:`~litholab.model.composition.cell_fraction_from_markers`);
* ``upwind``: the same model with :class:`~litholab.model.UpwindComposition`
  (Courant 0.5 sub-steps): the fraction field itself.

Per method and resolution:

* ``area_error``: ``|A / A0 - 1|`` of the folded layer (after ``T``), ``A``
  from the layer's fraction per cell; markers must be within 2 %. Its
  ``extra.smeared_fraction`` is the share of the layer in cells where it is
  no longer the majority (:func:`~litholab.model.composition.layer_metrics`)
  and ``extra.area_error`` the signed area error, both of the folded layer;
  ``extra.smeared_fraction_returned`` and ``extra.area_error_returned`` are
  the same after the return (``2 T``). A sharp layer has a floor of smeared
  fraction where its folded interfaces cut cells (the markers' value); the
  rest is diffusion.
* ``centroid_error_m``: after ``2 T``, the distance of the layer's centroid
  from its initial one (the exact map's answer): the layer's markers'
  positions for ``markers``, the fraction field's for ``upwind``.

Upwind in flux form in a closed box with a divergence-free flow conserves the
area to round-off, but it smears: its smeared fraction grows with the
numerical diffusivity ``|u| dx / 2 (1 - C)`` and, being diffusion, does not
come back when the flow is reversed; the markers' layer comes back sharp.
"""

from __future__ import annotations

from functools import partial

import numpy as np

from ..grid import StaggeredGrid
from ..markers import MarkerSwarm
from ..materials import load_materials
from ..model import Model, PrescribedFlow, UpwindComposition, cell_fraction_from_markers, layer_metrics
from .report import Record, timed

GROUP = "plasticity"

#: Set-up (SI units): box side, layer base and thickness as fractions of the side, peak speed,
#: forward time in units of side / speed, markers per cell, the resolutions.
WEAK_LAYER = dict(side=100e3, base=0.25, thickness=3.0 / 32.0, speed=1e-9, duration=0.5, markers_per_cell=16,
                  quick=(32, 64), full=(32, 64, 128), markers_area_tolerance=0.02)

#: Material ids of the set-up.
MATRIX, LAYER = 0, 1


_record = partial(Record.of, GROUP, "weak_layer_diffusion")


def vortex_flow(grid: StaggeredGrid, speed: float) -> tuple[np.ndarray, np.ndarray]:
    """The staggered velocity (m/s) of one vortex filling the box, peak ``speed`` (m/s).

    ``vx = d psi / dy``, ``vy = -d psi / dx`` by differences of ``psi`` on the
    basic nodes, so the discrete divergence of every cell is zero to
    round-off; ``psi = 0`` on the walls, so no normal flow crosses them.
    """
    X, Y = grid.family("basic").meshgrid()
    psi = (speed * grid.width / np.pi) * np.sin(np.pi * (X - grid.x0) / grid.width) \
        * np.sin(np.pi * (Y - grid.y0) / grid.height)
    vx = np.diff(psi, axis=0) / grid.dy
    vy = -np.diff(psi, axis=1) / grid.dx
    return vx, vy


def _centroid(grid: StaggeredGrid, fraction) -> np.ndarray:
    X, Y = grid.family("pressure").meshgrid()
    w = fraction.sum()
    return np.array([(fraction * X).sum() / w, (fraction * Y).sum() / w])


def _run(n: int, method: str, p=WEAK_LAYER) -> dict:
    """One run at ``n x n`` cells: metrics when folded and after the return."""
    side = p["side"]
    grid = StaggeredGrid(n, n, side, side)
    sw = MarkerSwarm.regular(grid, p["markers_per_cell"], seed=0)
    base, top = p["base"] * side, (p["base"] + p["thickness"]) * side
    sw.material = ((sw.y >= base) & (sw.y < top)).astype(np.int32) * LAYER
    mats = load_materials(["basement", "evaporite"])
    vx, vy = vortex_flow(grid, p["speed"])
    composition = UpwindComposition(courant=0.5) if method == "upwind" else None
    model = Model(grid, sw, mats, stokes=PrescribedFlow(vx, vy), advection="rk4", courant=0.5,
                  composition=composition, population=None)   # the markers' own smear, none injected

    def fraction():
        if composition is None:
            return cell_fraction_from_markers(grid, model.markers, LAYER)
        return model.fields["material_fraction"][LAYER]

    def centroid():
        if composition is None:
            layer = model.markers.material == LAYER
            return np.array([model.markers.x[layer].mean(), model.markers.y[layer].mean()])
        return _centroid(grid, fraction())

    f0 = fraction()
    area0 = float(f0.sum()) * grid.dx * grid.dy
    c0 = centroid()
    duration = p["duration"] * side / p["speed"]
    folded_reports = model.run(duration)
    folded = layer_metrics(grid, fraction(), area0)
    model.stokes = PrescribedFlow(-vx, -vy)
    back_reports = model.run(duration)
    f1 = fraction()
    end = layer_metrics(grid, f1, area0)
    reports = folded_reports + back_reports
    return dict(grid=grid, area0=area0, folded=folded, end=end,
                centroid_error=float(np.hypot(*(centroid() - c0))), steps=len(reports),
                substeps=int(sum(r.info.get("composition_substeps", 0) for r in reports)),
                markers=len(model.markers), fraction_range=(float(f1.min()), float(f1.max())))


def weak_layer_diffusion(quick: bool) -> list[Record]:
    """A thin layer folded by a vortex and brought back: area, smearing and centroid, markers against upwind."""
    p = WEAK_LAYER
    records = []
    _run(p["quick"][0], "upwind", dict(p, duration=1e-3))  # compiles the kernels outside the timed runs
    for n in p["quick"] if quick else p["full"]:
        for method in ("markers", "upwind"):
            out, wall = timed(_run, n, method)
            grid, end, folded = out["grid"], out["end"], out["folded"]
            common = dict(thickness_cells=p["thickness"] * n, dx_m=grid.dx, steps=out["steps"],
                          composition_substeps=out["substeps"], n_markers=out["markers"],
                          duration_s=2 * p["duration"] * p["side"] / p["speed"], initial_area_m2=out["area0"])
            extra = dict(smeared_fraction=folded["smeared_fraction"], area_error=folded["area_error"],
                         smeared_fraction_returned=end["smeared_fraction"], area_error_returned=end["area_error"],
                         fraction_max_returned=out["fraction_range"][1], **common)
            if method == "markers":
                extra["tolerance"] = p["markers_area_tolerance"]
            records.append(_record(method, [n, n], "area_error", folded["area_error"], 0.0, abs(folded["area_error"]),
                                   wall, **extra))
            records.append(_record(method, [n, n], "centroid_error_m", out["centroid_error"], 0.0,
                                   out["centroid_error"], wall,
                                   centroid_error_cells=out["centroid_error"] / grid.dx, **common))
    return records
