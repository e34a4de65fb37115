"""Analytic references for the exhuming column (see VERIFICATION.md).

Depth ``z`` down from the surface (m), exhumation rate ``v`` (m/s, rock moving
up), diffusivity ``kappa`` (m^2/s), temperatures in degC.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.special import erfc, erfinv


def steady_geotherm(z, thickness: float, diffusivity: float, velocity: float, top_temperature: float,
                    base_temperature: float, heat_production: float = 0.0, rho_c: float = 1.0):
    """Steady geotherm of a column exhumed at a constant rate.

    ``T(z) = T_s + (T_L - T_s) F(z) - H / (rho c v) [z - L F(z)]`` with
    ``F(z) = (1 - exp(-Pe z/L)) / (1 - exp(-Pe))``, ``Pe = v L / kappa``; for
    ``v = 0`` the conductive limit ``T_s + (T_L - T_s) z/L + H z (L - z) / (2 k)``.

    Parameters
    ----------
    z : array_like
        Depth (m).
    thickness : float
        Column depth L (m).
    diffusivity : float
        Thermal diffusivity k / (rho c) (m^2/s).
    velocity : float
        Exhumation rate v (m/s).
    top_temperature, base_temperature : float
        T at z = 0 and z = L (degC).
    heat_production : float
        Uniform radiogenic heat production H (W/m^3).
    rho_c : float
        Volumetric heat capacity rho c (J/m^3/K), used with ``heat_production``.

    Returns
    -------
    ndarray
        Temperature (degC).

    Examples
    --------
    >>> T = steady_geotherm([0.0, 125e3], 125e3, 2.5 / 3e6, 1e-3 / 3.15576e7, 0.0, 1300.0)
    >>> [float(round(x, 9)) for x in T]
    [0.0, 1300.0]
    """
    z = np.asarray(z, dtype=float)
    L = float(thickness)
    if velocity == 0.0:
        k = diffusivity * rho_c
        return top_temperature + (base_temperature - top_temperature) * z / L + heat_production * z * (L - z) / (2 * k)
    pe = velocity * L / diffusivity
    shape = np.expm1(-pe * z / L) / np.expm1(-pe)
    return (top_temperature + (base_temperature - top_temperature) * shape
            - heat_production / (rho_c * velocity) * (z - L * shape))


def transient_exhumation(z, t: float, gradient: float, velocity: float, diffusivity: float):
    """Carslaw & Jaeger: a half-space with initial ``T = G z`` exhumed at rate ``v`` with ``T(0, t) = 0``.

    ``T = G (z + v t) + G/2 [(z - v t) exp(-v z / kappa) erfc((z - v t) / (2 sqrt(kappa t)))
    - (z + v t) erfc((z + v t) / (2 sqrt(kappa t)))]``.

    Parameters
    ----------
    z : array_like
        Depth (m).
    t : float
        Time since exhumation started (s), > 0.
    gradient : float
        Initial gradient G (K/m).
    velocity : float
        Exhumation rate v (m/s).
    diffusivity : float
        kappa (m^2/s).

    Returns
    -------
    ndarray
        Temperature above the surface temperature (K).

    Examples
    --------
    >>> float(transient_exhumation(0.0, 3.15e13, 0.02, 3e-11, 1e-6))
    0.0
    """
    z = np.asarray(z, dtype=float)
    s = 2.0 * np.sqrt(diffusivity * t)
    a = z - velocity * t
    b = z + velocity * t
    # exp(-v z / kappa) erfc(a / s) may be inf * 0 at great depth: use the scaled form where needed
    expo = -velocity * z / diffusivity
    term = np.where(a / s > 5.0, 0.0, np.exp(np.minimum(expo, 700.0)) * erfc(a / s))
    return gradient * b + 0.5 * gradient * (a * term - b * erfc(b / s))


#: 10-90 % width of an error-function step, in units of sqrt(kappa t).
ERF_WIDTH_FACTOR = 4.0 * float(erfinv(0.8))


def upwind_interface_width(dz: float, distance: float, courant: float) -> float:
    """Expected 10-90 % width (m) of a step advected ``distance`` by first-order upwind FD.

    Upwind adds a numerical diffusivity ``kappa_num = |u| dz / 2 (1 - C)``; after
    ``t = distance / |u|`` a step becomes an error function of 10-90 % width
    ``4 erfinv(0.8) sqrt(kappa_num t)``.

    Examples
    --------
    >>> round(float(upwind_interface_width(1000.0, 20e3, 0.5)) / 1000.0, 2)
    8.11
    """
    return ERF_WIDTH_FACTOR * math.sqrt(0.5 * dz * (1.0 - courant) * distance)


def interface_width(depth, fraction) -> float:
    """10-90 % width (m) of a transition of ``fraction`` from 0 to 1 with depth.

    The profile is sampled at increasing ``depth`` (nodes, or markers sorted by
    depth) and interpolated linearly between samples; a non-monotone profile is
    replaced by its running maximum.

    Examples
    --------
    >>> interface_width([0.0, 1.0, 2.0, 3.0], [0.0, 0.0, 1.0, 1.0])
    0.8
    """
    depth = np.asarray(depth, dtype=float)
    envelope = np.maximum.accumulate(np.asarray(fraction, dtype=float))
    i10 = int(np.argmax(envelope >= 0.1))
    i90 = int(np.argmax(envelope >= 0.9))

    def crossing(i, level):
        if i == 0:
            return depth[0]
        f0, f1 = envelope[i - 1], envelope[i]
        return depth[i - 1] + (level - f0) / (f1 - f0) * (depth[i] - depth[i - 1])

    return float(round(crossing(i90, 0.9) - crossing(i10, 0.1), 12))
