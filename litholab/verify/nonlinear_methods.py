"""Verification case ``nonlinear_methods`` (group ``plasticity``): each nonlinear Stokes method on the running wedges.

The same two shortened plastic wedges as ``critical_taper`` (the sandbox over a
frictional base of 10 degrees, :func:`~litholab.verify.taper.run_taper`) and
``thrust_sequence`` (the fold-and-thrust belt over its evaporite detachment,
:func:`~litholab.verify.thrust_sequence.run_belt`), run with every method of
:data:`~litholab.verify.solver_cost.NONLINEAR_METHODS` (Picard, Picard with
Anderson mixing, Newton-Krylov) at the cases' own tolerances and caps. Each
record holds the case's outcome for that method (the wedge's slope against
Dahlen's critical taper; the thrusts that form in sequence and where) and its
cost per step (:mod:`litholab.verify.solver_cost`): linear systems, the
fraction of steps that converged, and the linear-solve equivalents, median and
mean. Spiegelman et al. (2016)'s stiff shear bands, where the methods differ
most, are ``spiegelman_2016``'s records. These numbers choose
:class:`~litholab.model.StokesFlow`'s default method.
"""

from __future__ import annotations

from .report import Record
from .solver_cost import NONLINEAR_METHODS, cost_summary
from .taper import RUNS, TAPER, critical_taper_angle, run_taper
from .thrust_sequence import THRUST_SEQUENCE, frontal_thrust, run_belt, thrust_sequence

GROUP = "plasticity"

#: The basal friction angle (degrees) of the sandbox the methods run.
TAPER_BASE = 10.0


def nonlinear_methods(quick: bool) -> list[Record]:
    """The sandbox's slope and the belt's thrust sequence, with each method's solves and cost per step."""
    records = []
    run = RUNS[bool(quick)]
    alpha_c = critical_taper_angle(TAPER["friction_angle"], TAPER_BASE)
    mode = THRUST_SEQUENCE["quick" if quick else "full"]
    rows = mode["rows"][-1]
    for label, (solver, acceleration) in NONLINEAR_METHODS.items():
        method = dict(nonlinear_solver=solver, picard_acceleration=acceleration)
        p = {**TAPER, **method}
        out = run_taper(TAPER_BASE, run["cells_per_thickness"], run["shortening"], run["samples"], p)
        m, geo = out["measurement"], out["geometry"]
        records.append(Record.of(
            GROUP, "nonlinear_methods", f"critical_taper/{label}", [geo["nx"], geo["ny"]], "slope_error_deg",
            m["slope_deg"], alpha_c, abs(m["slope_deg"] - alpha_c), sum(out["flow_s"]), order=None,
            basal_friction_angle_deg=TAPER_BASE, shortening_per_thickness=run["shortening"], steps=out["steps"],
            converged_fraction=out["picard_converged_fraction"], nonlinear_tolerance=p["nonlinear_tolerance"],
            max_picard=p["max_picard"], wall_meaning="the steps' Stokes phases and their viscosity transfers",
            **method, **cost_summary(out["solves_per_step"], out["flow_s"], out["linear_solve_s"])))
        belt = run_belt(rows, mode["duration"], stokes=method)
        sequence = thrust_sequence(belt["front"], belt["shortening"],
                                   min_separation=THRUST_SEQUENCE["min_separation_sheets"] * belt["sheet"])
        required = THRUST_SEQUENCE["required"]
        records.append(Record.of(
            GROUP, "nonlinear_methods", f"thrust_sequence/{label}", list(belt["grid"]), "thrusts_in_sequence",
            len(sequence), required, max(0, required - len(sequence)), belt["wall_s"], order=None,
            thrust_x_m=[t["x"] for t in sequence], formed_at_shortening_m=[t["shortening"] for t in sequence],
            final_front_m=frontal_thrust(belt["thrusts"][-1]), final_slope_deg=belt["slope"][-1],
            shortening_m=belt["shortening"][-1], converged_fraction=sum(belt["converged"]) / len(belt["converged"]),
            wall_meaning="the belt's coupled steps",
            **method, **cost_summary(belt["solves_per_step"], belt["flow_s"], belt["linear_solve_s"])))
    return records
