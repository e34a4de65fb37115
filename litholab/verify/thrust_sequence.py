"""Verification case ``thrust_sequence`` (group ``plasticity``): imbricate thrusts of the fold-and-thrust belt.

The built-in ``fold_thrust_belt`` scene (:mod:`litholab.scenes.fold_thrust_belt`:
a frictional-plastic cover that softens with plastic strain, over a weak
frictional detachment, shortened against a backstop at the left) runs with
markers only.
A thrust is a localised band of high strain rate cutting up through the
cover from the detachment (:func:`find_thrusts`): along a horizontal line in
the lower cover the second invariant of the strain rate has a peak above
``peak_factor`` times the line's median, narrower than ``max_width``; its dip
comes from the shift of the same peak on two lines half a kilometre above
and below.

A thrust ramp is fixed to its footwall, and the footwall of the frontal
thrust is the undeformed foreland, which moves at most at the plate rate
(towards a backstop): the frontal thrust stays where it formed, or drifts
with the foreland, until a new one takes over. So a jump of the frontal
thrust towards the foreland by more than ``min_separation`` is a new thrust
(:func:`thrust_sequence`). Critical-taper wedges grow that way, thrust after
thrust from the hinterland to the foreland (Davis et al. 1983; Dahlen 1990;
the sandbox benchmarks of Buiter et al. 2006, 2016).

Records (method ``markers``, one resolution in quick mode, two in full):

* ``thrusts_in_sequence``: the number of thrusts that formed in sequence,
  each further from the wall than the last, against the required 2 (error
  ``max(0, 2 - n)``); extra: their positions and the shortening (m) at which
  each formed.
* after every ``step`` (10 km) of shortening, ``frontal_thrust_x_m`` (the
  frontal thrust's distance from the wall) and ``surface_slope_deg`` (the
  mean slope of the wedge's rock surface between the wall and the frontal
  thrust, least squares); extra: all thrusts found, their dips and widths.
  The reference of the slope is None: the wedge is cohesive and softens, so
  Dahlen's dry cohesionless taper is only a guide (its angles for the
  intact and the softened cover are in ``extra``).
"""

from __future__ import annotations

import copy
import time
from functools import partial

import numpy as np

from .report import Record
from .solver_cost import cost_summary, linear_solve_seconds, step_cost
from .taper import critical_taper_angle

GROUP = "plasticity"

#: Set-up. ``line_fraction``: the line's depth below the initial surface as a fraction of the cover (the
#: rock above the detachment, ``push_depth``): 3/4 puts it in the lower cover, which every ramp rooted in
#: the detachment crosses and the roof flats of the upper sheets do not. ``peak_factor``: a thrust's strain
#: rate is an order of magnitude above the line's median. ``max_width_sheets``: the widest band that is a
#: thrust, in cover thicknesses (imbricate thrusts of critical wedges are 1-3 sheet thicknesses apart, so a
#: wider band is distributed shortening, not one thrust). ``min_separation_sheets``: the smallest forward
#: jump of the frontal thrust that is a new thrust, in cover thicknesses (half a sheet: more than the peak's
#: wander by a cell or two). ``dip_offset``: the lines above and below for the dip (m); ``max_dip``: the
#: steepest band that is a thrust (degrees; the shear along the backstop is vertical). Records after every
#: ``step`` of shortening (m); the thrusts required; the section's cell rows (the scene's 52 are cells of
#: 0.5 x 0.25 km, 26 square cells of 0.5 km) and the duration (yr) of each mode.
THRUST_SEQUENCE = dict(step=10.0e3, line_fraction=0.75, peak_factor=10.0, max_width_sheets=3.0,
                       min_separation_sheets=0.5, dip_offset=0.5e3, max_dip=60.0, required=2,
                       quick=dict(rows=(52,), duration=2.0e6), full=dict(rows=(26, 52), duration=3.0e6))

_record = partial(Record.of, GROUP, "thrust_sequence")


def find_thrusts(x, depth, strain_rate, *, line_depth, peak_factor: float = THRUST_SEQUENCE["peak_factor"],
                 max_width: float = 12.0e3, dip_offset: float = THRUST_SEQUENCE["dip_offset"],
                 max_dip: float = THRUST_SEQUENCE["max_dip"]) -> list[dict]:
    """Thrusts as localised bands of high strain rate crossing a horizontal line.

    Along the line at ``line_depth`` every local
    maximum above ``peak_factor`` times the line's median is a band (the
    strongest first; a weaker maximum inside a stronger band's full width at
    half maximum belongs to it); a band whose full width at half maximum is
    no wider than ``max_width`` is a thrust, at its maximum.
    Its dip comes from the maxima of the same band on the lines
    ``dip_offset`` above and below: positive when the thrust dips towards
    the wall (x = 0) and rises towards the foreland (a forethrust),
    negative for a backthrust, NaN if the band is not found on both lines.
    A band steeper than ``max_dip`` is not a thrust (Andersonian thrusts dip
    about 45 - phi / 2, 25-35 deg here; the shear along a vertical wall or
    backstop is a band of about 90 deg) and is left out, as is a band whose
    peak lies at either end of the line (the wall's own shear).

    Parameters
    ----------
    x : array_like
        Node x (m), shape ``(nx,)``, increasing.
    depth : array_like
        Node depth (m, positive down), shape ``(nz,)``, monotonic.
    strain_rate : array_like
        Second invariant of the strain rate (1/s), shape ``(nz, nx)``, >= 0 (NaN ignored).
    line_depth : float or array_like
        Depth of the line (m), one for all columns or one per column
        (shape ``(nx,)``), within ``depth``; the strain rate is linear
        between node rows.
    peak_factor : float, optional
        A band's strain rate exceeds this many times the line's median (> 1).
    max_width : float, optional
        Widest band counted as a thrust (m, > 0).
    dip_offset : float, optional
        Vertical distance of the lines used for the dip (m, > 0).
    max_dip : float, optional
        Steepest band counted as a thrust (degrees, default 60).

    Returns
    -------
    list of dict
        One per thrust, ordered by x: ``x`` (m), ``width`` (m),
        ``strain_rate`` (1/s, the peak), ``dip`` (degrees).

    Raises
    ------
    ValueError
        For shapes that do not match, a line outside the section, or
        parameters out of range (the message names the parameter).

    Examples
    --------
    >>> x = np.arange(0.0, 20.0e3, 250.0)
    >>> z = np.arange(0.0, 4.0e3, 250.0)
    >>> X, Z = np.meshgrid(x, z)
    >>> eps = 1e-16 + 1e-13 * np.exp(-((X - 10.0e3 + Z / np.tan(np.radians(30.0))) / 300.0) ** 2)
    >>> t = find_thrusts(x, z, eps, line_depth=2.0e3)
    >>> len(t), round(t[0]["x"]), round(t[0]["dip"])    # 10 km - 2 km / tan(30 deg) = 6536 m
    (1, 6536, 30)
    """
    x, z, field, line = _checked_lines(x, depth, strain_rate, line_depth, peak_factor=peak_factor,
                                       max_width=max_width, dip_offset=dip_offset)
    found = [b for b in _bands(x, z, field, line, peak_factor) if b["width"] <= max_width]
    if not found:
        return []
    upper = _bands(x, z, field, np.clip(line - dip_offset, z[0], z[-1]), peak_factor)
    lower = _bands(x, z, field, np.clip(line + dip_offset, z[0], z[-1]), peak_factor)
    reach = max_width + dip_offset / np.tan(np.radians(10.0))    # a ramp dipping >= 10 deg stays this close
    for band in found:
        band["dip"] = _dip(band["x"], upper, lower, 2.0 * dip_offset, reach)
    # a band at the section's end is the shear along the wall or backstop, not a thrust
    return [band for band in found if not abs(band["dip"]) > max_dip and x[0] < band["x"] < x[-1]]


def _checked_lines(x, depth, strain_rate, line_depth, *, peak_factor, max_width, dip_offset):
    """:func:`find_thrusts`' inputs checked; ``(x, depths increasing, strain rate on them, line depth per column)``."""
    x = np.asarray(x, dtype=float)
    depth = np.asarray(depth, dtype=float)
    eps = np.asarray(strain_rate, dtype=float)
    if x.ndim != 1 or depth.ndim != 1 or eps.shape != (depth.size, x.size):
        raise ValueError(f"strain_rate must have shape (len(depth), len(x)) = ({depth.size}, {x.size}), "
                         f"got {eps.shape}")
    if x.size < 3 or not np.all(np.diff(x) > 0):
        raise ValueError("x must hold at least 3 increasing node positions (m)")
    if not peak_factor > 1:
        raise ValueError(f"peak_factor must be > 1 (times the line's median), got {peak_factor!r}")
    if not max_width > 0:
        raise ValueError(f"max_width must be > 0 m, got {max_width!r}")
    if not dip_offset > 0:
        raise ValueError(f"dip_offset must be > 0 m, got {dip_offset!r}")
    line = np.broadcast_to(np.asarray(line_depth, dtype=float), x.shape)
    if not np.all((line >= np.min(depth)) & (line <= np.max(depth))):
        raise ValueError(f"line_depth must lie within the section's depths [{np.min(depth):g}, "
                         f"{np.max(depth):g}] m at every x, got {line_depth!r}")
    if np.any(eps[np.isfinite(eps)] < 0):
        raise ValueError("strain_rate must be >= 0 1/s (a second invariant)")
    order = np.argsort(depth)
    return x, depth[order], eps[order], line


def _line_at(x, z, field, d) -> np.ndarray:
    """The strain rate along the line at depths ``d`` (m, one per column), linear between node rows ``z``."""
    k = np.clip(np.searchsorted(z, d) - 1, 0, z.size - 2)
    w = np.clip((d - z[k]) / (z[k + 1] - z[k]), 0.0, 1.0)
    cols = np.arange(x.size)
    return (1.0 - w) * field[k, cols] + w * field[k + 1, cols]


def _bands(x, z, field, d, peak_factor) -> list[dict]:
    """Bands of high strain rate along the line at ``d``: ``x`` (m), ``width`` (m, FWHM), ``strain_rate``, by x."""
    values = _line_at(x, z, field, d)
    finite = np.isfinite(values)
    if not finite.any():
        return []
    filled = np.where(finite, values, 0.0)
    median = float(np.median(values[finite]))
    left, right = np.r_[-np.inf, filled[:-1]], np.r_[filled[1:], -np.inf]
    peaks = np.flatnonzero((filled >= left) & (filled > right) & (filled > peak_factor * median))
    claimed = np.zeros(x.size, dtype=bool)
    out = []
    for i in peaks[np.argsort(filled[peaks])[::-1]]:          # the strongest first
        if claimed[i]:
            continue
        half = filled >= 0.5 * filled[i]                         # full width at half maximum
        runs = np.cumsum(np.r_[True, half[1:] != half[:-1]])
        band = runs == runs[i]
        claimed |= band
        a, b = np.flatnonzero(band)[[0, -1]]
        lo = 0.5 * (x[a - 1] + x[a]) if a > 0 else x[0]       # half way to the neighbours
        hi = 0.5 * (x[b] + x[b + 1]) if b < x.size - 1 else x[-1]
        out.append(dict(x=_vertex(x, filled, i), width=float(hi - lo), strain_rate=float(filled[i])))
    return sorted(out, key=lambda t: t["x"])


def _dip(x0: float, upper: list, lower: list, dz: float, reach: float) -> float:
    """Dip (degrees) of the band at ``x0`` from its peaks on the lines ``dz`` apart; NaN if one is missing."""
    if not upper or not lower:
        return float("nan")
    xu = np.array([b["x"] for b in upper])
    xl = np.array([b["x"] for b in lower])
    iu, il = int(np.argmin(np.abs(xu - x0))), int(np.argmin(np.abs(xl - x0)))
    if abs(xu[iu] - x0) > reach or abs(xl[il] - x0) > reach:
        return float("nan")
    dip = float(np.degrees(np.arctan2(dz, xu[iu] - xl[il])))
    return dip - 180.0 if dip > 90.0 else dip                   # rising towards the wall: a backthrust


def _vertex(x, values, i: int) -> float:
    """x (m) of the maximum of the parabola through log ``values`` at nodes ``i - 1, i, i + 1`` (node ``i`` at an end).

    The sub-node position of a peak, so that dips taken over a short
    vertical distance are not quantised by the node spacing.
    """
    if i == 0 or i == len(x) - 1 or min(values[i - 1], values[i + 1]) <= 0:
        return float(x[i])
    a, b, c = np.log(values[i - 1]), np.log(values[i]), np.log(values[i + 1])
    curvature = a - 2.0 * b + c
    if curvature >= 0:
        return float(x[i])
    shift = 0.5 * (a - c) / curvature                      # in node spacings, within (-0.5, 0.5]
    h = 0.5 * (x[i + 1] - x[i - 1])
    return float(x[i] + shift * h)


def frontal_thrust(thrusts: list[dict]) -> float:
    """x (m) of the thrust furthest from the wall among ``thrusts`` (:func:`find_thrusts`); NaN if none."""
    return max((t["x"] for t in thrusts), default=float("nan"))


def thrust_sequence(fronts, shortening, *, min_separation: float = 2.0e3) -> list[dict]:
    """The thrusts that formed in sequence, from the frontal thrust's position over time.

    A new thrust forms when the frontal thrust jumps further from the wall
    than any frontal thrust before by more than ``min_separation``; NaN
    (no thrust found) is skipped.

    Parameters
    ----------
    fronts : array_like
        Frontal thrust x (m) at successive samples.
    shortening : array_like
        Shortening at those samples (m), same length.
    min_separation : float, optional
        Smallest forward jump that is a new thrust (m, > 0).

    Returns
    -------
    list of dict
        ``x`` (m) and ``shortening`` (m) of each thrust, in the order they formed.

    Examples
    --------
    >>> [t["x"] for t in thrust_sequence([20e3, 20.5e3, 31e3, 30e3, 45e3], [2e3, 4e3, 6e3, 8e3, 10e3])]
    [20000.0, 31000.0, 45000.0]
    """
    fronts = np.asarray(fronts, dtype=float)
    shortening = np.asarray(shortening, dtype=float)
    if fronts.shape != shortening.shape or fronts.ndim != 1:
        raise ValueError(f"fronts and shortening must be 1D of the same length, got {fronts.shape} and "
                         f"{shortening.shape}")
    if not min_separation > 0:
        raise ValueError(f"min_separation must be > 0 m, got {min_separation!r}")
    out: list[dict] = []
    for xf, s in zip(fronts, shortening):
        if np.isfinite(xf) and (not out or xf > out[-1]["x"] + min_separation):
            out.append(dict(x=float(xf), shortening=float(s)))
    return out


def wedge_slope(x, surface, front: float) -> float:
    """Mean slope (degrees, positive falling towards the foreland) of ``surface`` (m) at ``x`` (m) in [0, front].

    The least-squares line through the samples between the wall and the
    frontal thrust; NaN with fewer than 2 samples there.
    """
    x = np.asarray(x, dtype=float)
    h = np.asarray(surface, dtype=float)
    inside = (x >= x.min()) & (x <= front) & np.isfinite(h)
    if not np.isfinite(front) or inside.sum() < 2:
        return float("nan")
    slope = np.polyfit(x[inside], h[inside], 1)[0]
    return float(-np.degrees(np.arctan(slope)))


def _scene(rows: int, duration: float, stokes: dict | None = None) -> dict:
    """The built-in fold-and-thrust belt with markers only, at ``rows`` section cell rows, for ``duration`` yr.

    ``stokes``: entries that replace the scene's ``[stokes]`` ones (e.g. ``nonlinear_solver``).
    """
    from litholab.scenes import load_scene

    scene = copy.deepcopy(load_scene("fold_thrust_belt"))
    scene["transport"]["methods"] = ["markers"]
    scene["section"]["rows"] = int(rows)
    scene["time"]["duration"] = float(duration)
    scene["output"]["png"] = False
    scene["stokes"].update(stokes or {})
    return scene


def run_belt(rows: int, duration: float, p=THRUST_SEQUENCE, stokes: dict | None = None) -> dict:
    """Run the belt at ``rows`` cell rows for ``duration`` yr; the thrusts and the wedge slope at every snapshot.

    ``stokes``: entries that replace the scene's ``[stokes]`` ones.

    Returns
    -------
    dict
        ``shortening`` (m), ``thrusts`` (lists of :func:`find_thrusts`),
        ``front`` (m), ``slope`` (degrees) per snapshot, the ``grid`` size,
        ``line_depth`` and ``sheet`` (the cover's thickness) in m,
        ``wall_s`` (s, the stepping), and the cost of the nonlinear Stokes
        steps (:mod:`litholab.verify.solver_cost`): ``solves_per_step``,
        ``flow_s`` and ``converged`` (all its model steps met the nonlinear
        tolerance) per coupled step, ``linear_solve_s``, and the
        ``nonlinear_solver`` and ``picard_acceleration`` that ran.
    """
    from litholab.io.fold_thrust_belt import flow_fields
    from litholab.io.section import on_depth, section_coords
    from litholab.scenes import fold_thrust_belt as kind

    spec = kind.parse(_scene(rows, duration, stokes))
    belt = kind.MethodRun(spec, "markers")
    g = belt.sgrid
    coords = section_coords(g)
    x, depth = coords["x"].values, coords["depth"].values
    sheet = spec.kinematics["push_depth"]
    line_depth = p["line_fraction"] * sheet
    rate, dt = spec.kinematics["convergence_rate"], spec.time["dt"]
    out = dict(shortening=[], thrusts=[], front=[], slope=[], grid=(g.nx, g.ny), line_depth=line_depth,
               sheet=sheet, solves_per_step=[], flow_s=[], converged=[])
    t0 = time.perf_counter()
    for n in range(1, spec.time["steps"] + 1):
        belt.step(dt)
        solves, seconds, converged = step_cost(belt.section.last_reports)
        out["solves_per_step"].append(solves)
        out["flow_s"].append(seconds)
        out["converged"].append(converged)
        if n % spec.time["every"] and n != spec.time["steps"]:
            continue
        eps = on_depth(g, flow_fields(belt.section)[0], "strain_rate")
        thrusts = find_thrusts(x, depth, eps, line_depth=line_depth, peak_factor=p["peak_factor"],
                               max_width=p["max_width_sheets"] * sheet, dip_offset=p["dip_offset"])
        front = frontal_thrust(thrusts)
        out["shortening"].append(rate * n * dt)
        out["thrusts"].append(thrusts)
        out["front"].append(front)
        out["slope"].append(wedge_slope(belt.section.profile_x, belt.section.surface_elevation, front))
    out["wall_s"] = time.perf_counter() - t0
    flow = belt.section.model.stokes
    out.update(linear_solve_s=linear_solve_seconds(belt.section.model, belt.section.last_reports[-1].dt),
               nonlinear_solver=flow.nonlinear_solver, picard_acceleration=flow.picard_acceleration)
    return out


def thrust_sequence_case(quick: bool, p=THRUST_SEQUENCE) -> list[Record]:
    """At least two thrusts found in the belt, each forming further from the wall than the last."""
    from litholab.scenes import load_scene

    materials = load_scene("fold_thrust_belt")["materials"]
    cover, base = materials["carbonate"]["rheology"], materials["evaporite"]["rheology"]
    dahlen = {f"dahlen_taper_deg_phi{phi:g}": critical_taper_angle(phi, base["friction_angle"])
              for phi in (cover["friction_angle"], cover["friction_angle_softened"])}
    records = []
    mode = p["quick"] if quick else p["full"]
    for rows in mode["rows"]:
        out = run_belt(rows, mode["duration"], p)
        wall = out["wall_s"]
        shortening = np.asarray(out["shortening"])
        sequence = thrust_sequence(out["front"], shortening, min_separation=p["min_separation_sheets"] * out["sheet"])
        n = len(sequence)
        resolution = list(out["grid"])
        records.append(_record("markers", resolution, "thrusts_in_sequence", n, p["required"],
                               max(0, p["required"] - n), wall, order=float("nan"),
                               thrust_x_m=[t["x"] for t in sequence],
                               formed_at_shortening_m=[t["shortening"] for t in sequence],
                               line_depth_m=out["line_depth"], peak_factor=p["peak_factor"],
                               max_width_m=p["max_width_sheets"] * out["sheet"],
                               min_separation_m=p["min_separation_sheets"] * out["sheet"],
                               tolerance=0, **dahlen, nonlinear_solver=out["nonlinear_solver"],
                               picard_acceleration=out["picard_acceleration"], **cost_summary(
                                   out["solves_per_step"], out["flow_s"], out["linear_solve_s"])))
        marks = np.arange(p["step"], shortening[-1] + 0.5 * p["step"], p["step"])
        for mark in marks:
            i = int(np.argmin(np.abs(shortening - mark)))
            thrusts = out["thrusts"][i]
            common = dict(shortening_m=float(shortening[i]), thrusts_x_m=[t["x"] for t in thrusts],
                          dips_deg=[t["dip"] for t in thrusts], widths_m=[t["width"] for t in thrusts])
            records.append(_record("markers", resolution, "frontal_thrust_x_m", out["front"][i], None, None, wall,
                                   order=float("nan"), **common))
            records.append(_record("markers", resolution, "surface_slope_deg", out["slope"][i], None, None, wall,
                                   order=float("nan"), **common, **dahlen))
    return records


__all__ = ["THRUST_SEQUENCE", "find_thrusts", "frontal_thrust", "run_belt", "thrust_sequence",
           "thrust_sequence_case", "wedge_slope"]
