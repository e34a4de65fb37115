"""Validation of batches of temperature-time paths, shared by every system.

Conventions of :mod:`litholab.thermochron`: **temperature in kelvin**, **time in
Myr** (model time, increasing; the last entry is the present, where ages are
measured), ages in Myr before the last time.
"""

from __future__ import annotations

import numpy as np

from litholab import SECONDS_PER_YEAR

#: Seconds in one Myr (s).
SECONDS_PER_MYR = 1.0e6 * SECONDS_PER_YEAR
#: Gas constant (J/mol/K).
GAS_CONSTANT = 8.314462618


def check_paths(time, temperature, *, time_name: str = "time", temperature_name: str = "temperature"):
    """Return ``(time, temperature)`` as float64 arrays of shapes ``(1 or npaths, nsteps)`` and ``(npaths, nsteps)``.

    Parameters
    ----------
    time : array_like, shape (nsteps,) or (npaths, nsteps)
        Model time (Myr), strictly increasing along each path; one axis shared
        by every path or one row per path.
    temperature : array_like, shape (nsteps,) or (npaths, nsteps)
        Temperature (K) at each time, finite and > 0.

    Raises
    ------
    ValueError
        For a wrong shape, NaN or non-positive temperatures, or times that do
        not increase.
    """
    t = np.asarray(time, dtype=float)
    temp = np.asarray(temperature, dtype=float)
    if temp.ndim == 1:
        temp = temp[None, :]
    if t.ndim == 1:
        t = t[None, :]
    if temp.ndim != 2 or temp.shape[1] < 2:
        raise ValueError(f"{temperature_name} must have shape (nsteps,) or (npaths, nsteps) with nsteps >= 2 (K), "
                         f"got shape {np.shape(temperature)}")
    if t.ndim != 2 or t.shape[1] != temp.shape[1] or t.shape[0] not in (1, temp.shape[0]):
        raise ValueError(f"{time_name} must have shape ({temp.shape[1]},) or ({temp.shape[0]}, {temp.shape[1]}) "
                         f"to match {temperature_name} (Myr), got shape {np.shape(time)}")
    if not np.all(np.isfinite(t)):
        raise ValueError(f"{time_name} must be finite (Myr), got NaN or inf")
    steps = np.diff(t, axis=1)
    if not np.all(steps > 0):
        bad = np.argwhere(~(steps > 0))[0]
        raise ValueError(f"{time_name} must increase strictly along each path (Myr), got "
                         f"{t[bad[0], bad[1]]!r} followed by {t[bad[0], bad[1] + 1]!r}")
    if not np.all(np.isfinite(temp)):
        raise ValueError(f"{temperature_name} must be finite (K), got NaN or inf in path "
                         f"{int(np.argwhere(~np.isfinite(temp))[0, 0])}")
    if not np.all(temp > 0):
        raise ValueError(f"{temperature_name} must be > 0 K (kelvin, not degC), got {float(temp.min())!r}")
    return np.ascontiguousarray(t), np.ascontiguousarray(temp)


def check_positive(value, name: str, unit: str) -> float:
    """Return ``value`` as a float if it is finite and > 0, else raise naming ``name``."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number > 0 ({unit}), got {value!r}") from None
    if not np.isfinite(v) or v <= 0:
        raise ValueError(f"{name} must be > 0 ({unit}), got {value!r}")
    return v


def check_temperature_step(value, name: str = "max_temperature_step") -> float:
    """Return ``value`` as a float if it is > 0 K (``inf`` allowed: never subdivide), else raise naming ``name``."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number > 0 (K) or inf, got {value!r}") from None
    if not v > 0:  # also refuses NaN
        raise ValueError(f"{name} must be > 0 (K) or inf, got {value!r}")
    return v
