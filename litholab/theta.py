"""The theta method of the heat equations (family ``thermal_scheme``).

``(T1 - T0) / dt = theta L(T1) + (1 - theta) L(T0)``: ``explicit`` (theta = 0,
conditionally stable), ``implicit`` (backward Euler, theta = 1) and
``crank-nicolson`` (theta = 1/2, second order in time). One table serves the 1D
column (:mod:`litholab.column.thermal`) and the 2D conduction
(:mod:`litholab.thermal.conduction`).

>>> from litholab.registry import names
>>> names("thermal_scheme"), theta("crank-nicolson")
(('explicit', 'implicit', 'crank-nicolson'), 0.5)
"""

from __future__ import annotations

from .registry import check_name, get, register

register("thermal_scheme", "explicit", 0.0,
         description="forward Euler (theta = 0): stable for kappa dt / dz^2 <= 1/2, first order in time")
register("thermal_scheme", "implicit", 1.0,
         description="backward Euler (theta = 1): unconditionally stable, first order in time")
register("thermal_scheme", "crank-nicolson", 0.5,
         description="Crank-Nicolson (theta = 1/2): unconditionally stable, second order in time")


def theta(scheme: str, parameter: str = "scheme") -> float:
    """The implicitness ``theta`` of the registered scheme ``scheme`` (0 explicit ... 1 implicit)."""
    return float(get("thermal_scheme", check_name("thermal_scheme", scheme, parameter)))
