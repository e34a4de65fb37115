"""Verification cases of the visco-plastic rheology and the Picard iterations (group ``plasticity``).

* ``yield_stress``: a homogeneous box in pure shear of a composite material
  (linear creep capped by Drucker-Prager yield) driven above yield; the
  second stress invariant ``tau_II = 2 eta eps_II`` must equal
  ``C cos(phi) + P sin(phi)`` in every cell, with the pressure the solution's.
  Intact and fully softened (accumulated strain past ``softening_end``)
  material, each at two resolutions. The set-up is exact on the grid (a
  linear velocity field), so the error is the solver's round-off and no
  convergence order is reported.

The other cases of the group live in their own modules:
``shear_band_angle`` and ``spiegelman_2016``
(:mod:`litholab.verify.plasticity_benchmarks`), ``critical_taper``
(:mod:`litholab.verify.taper`), ``weak_layer_diffusion``
(:mod:`litholab.verify.weak_layer`), ``thrust_sequence``
(:mod:`litholab.verify.thrust_sequence`), ``nonlinear_methods``
(:mod:`litholab.verify.nonlinear_methods`) and ``nonlinear_tolerance``
(:mod:`litholab.verify.nonlinear_tolerance`).
"""

from __future__ import annotations

import numpy as np

from ..grid import StaggeredGrid
from ..grid.operators import basic_to_pressure, strain_rates
from ..markers import MarkerSwarm
from ..materials import Material, MaterialTable
from ..model import Model, StokesFlow
from ..stokes import BoundaryConditions
from ..stokes.boundary import Side
from .nonlinear_methods import nonlinear_methods
from .nonlinear_tolerance import nonlinear_tolerance
from .plasticity_benchmarks import shear_band_angle, spiegelman_2016
from .report import Record, timed
from .taper import critical_taper
from .thrust_sequence import thrust_sequence_case
from .weak_layer import weak_layer_diffusion

GROUP = "plasticity"

#: Set-up of ``yield_stress`` (SI units): box, strain-rate invariant, mean pressure and the material.
YIELD_BOX = dict(width=100e3, height=100e3, strain_rate=1e-15, pressure=1e8, creep_viscosity=1e24,
                 cohesion=2e7, friction_angle=30.0, cohesion_softened=5e6, friction_angle_softened=15.0,
                 softening_start=0.5, softening_end=1.0)


def _pure_shear_model(n: int, softened: bool, p=YIELD_BOX) -> Model:
    """The ``yield_stress`` box: shortening in x, extension in y at ``eps_II = strain_rate``, no gravity."""
    g = StaggeredGrid(n, n, p["width"], p["height"])
    sw = MarkerSwarm.regular(g, 4, seed=0)
    strain = 2.0 * p["softening_end"] if softened else 0.0
    sw.add_property("accumulated_strain", np.full(len(sw), strain), units="1", long_name="accumulated strain")
    u, v = 0.5 * p["strain_rate"] * p["width"], 0.5 * p["strain_rate"] * p["height"]
    bc = BoundaryConditions(left=Side("free_slip", normal_velocity=u), right=Side("free_slip", normal_velocity=-u),
                            bottom=Side("free_slip", normal_velocity=-v), top=Side("free_slip", normal_velocity=v),
                            pressure_value=p["pressure"])
    rheology = {"law": "composite", "creep": [{"law": "constant", "eta0": p["creep_viscosity"]}],
                "yield": {"law": "drucker-prager", **{k: p[k] for k in (
                    "cohesion", "friction_angle", "cohesion_softened", "friction_angle_softened",
                    "softening_start", "softening_end")}}}
    mats = MaterialTable([Material("rock", density=2700.0, thermal_conductivity=1.0, heat_capacity=1.0,
                                   viscosity=p["creep_viscosity"], rheology=rheology)])
    stokes = StokesFlow(bc=bc, gravity=0.0, solver="superlu", nonlinear_tolerance=1e-10, max_picard=10)
    return Model(g, sw, mats, stokes=stokes, population=None)


def yield_stress(quick: bool) -> list[Record]:
    """tau_II = 2 eta eps_II against the Drucker-Prager yield stress, intact and softened."""
    p = YIELD_BOX
    records = []
    for softened in (False, True):
        c, phi = ((p["cohesion_softened"], p["friction_angle_softened"]) if softened
                  else (p["cohesion"], p["friction_angle"]))
        for n in (8, 16) if quick else (8, 16, 32):
            model = _pure_shear_model(n, softened)
            report, wall = timed(model.step, 1e10)
            f, grid = model.fields, model.state.grid
            exx, eyy, exy = strain_rates(grid, f["vx"], f["vy"])
            exy_c = basic_to_pressure(exy)
            eps_ii = np.sqrt(0.5 * exx**2 + 0.5 * eyy**2 + exy_c**2)
            tau_ii = 2.0 * f["viscosity_pressure"] * eps_ii
            tau_y = c * np.cos(np.radians(phi)) + np.maximum(f["pressure"], 0.0) * np.sin(np.radians(phi))
            rel = float(np.max(np.abs(tau_ii - tau_y) / tau_y))
            records.append(Record.of(GROUP,
                "yield_stress", "drucker-prager/softened" if softened else "drucker-prager", [n, n], "tau_ii_rel",
                float(tau_ii.mean()), float(tau_y.mean()), rel, wall, order=float("nan"),
                cohesion_Pa=c, friction_angle_deg=phi, pressure_Pa=float(f["pressure"].mean()),
                strain_rate_ii=float(eps_ii.mean()), creep_viscosity=p["creep_viscosity"],
                yield_viscosity=float(f["viscosity_pressure"].mean()),
                picard_iterations=report.info["picard_iterations"],
                picard_residuals=report.info["picard_residuals"], picard_converged=report.info["picard_converged"]))
    return records


CASES = {
    "yield_stress": yield_stress,
    "shear_band_angle": shear_band_angle,
    "spiegelman_2016": spiegelman_2016,
    "critical_taper": critical_taper,
    "weak_layer_diffusion": weak_layer_diffusion,
    "thrust_sequence": thrust_sequence_case,
    "nonlinear_methods": nonlinear_methods,
    "nonlinear_tolerance": nonlinear_tolerance,
}
