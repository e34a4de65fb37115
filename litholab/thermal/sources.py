"""Heat sources besides radiogenic heat: shear (viscous) and adiabatic heating.

Each function returns a volumetric source on the basic nodes (W/m^3) to add to
the radiogenic ``heat_production`` passed to
:func:`litholab.thermal.conduction.solve_heat`.
"""

from __future__ import annotations

import numpy as np

from litholab.grid import StaggeredGrid
from litholab.grid.operators import pressure_to_basic, strain_rates
from litholab.validation import check_finite, check_positive, check_shape


def shear_heating(grid: StaggeredGrid, vx, vy, viscosity_basic, viscosity_pressure) -> np.ndarray:
    """Shear heating ``H_s = sigma'_ij eps'_ij`` on the basic nodes (W/m^3).

    ``H_s = 2 eta_n (exx^2 + eyy^2) + 4 eta_s exy^2`` with the normal part on
    the pressure nodes (carried to the basic nodes) and the shear part on the
    basic nodes (Gerya 2010, ch. 9).

    Parameters
    ----------
    grid : StaggeredGrid
    vx, vy : ndarray
        Staggered velocity (m/s).
    viscosity_basic : ndarray
        Shear viscosity on the basic nodes (Pa s), > 0.
    viscosity_pressure : ndarray
        Normal viscosity on the pressure nodes (Pa s), > 0.

    Examples
    --------
    Simple shear ``vx = g y`` heats at ``eta g^2``:

    >>> grid = StaggeredGrid(4, 4, 1.0, 1.0)
    >>> _, Y = grid.family("vx").meshgrid()
    >>> H = shear_heating(grid, 2.0 * Y, np.zeros(grid.shape("vy")),
    ...                   np.full(grid.shape("basic"), 3.0), np.full(grid.shape("pressure"), 3.0))
    >>> float(H.min()), float(H.max())
    (12.0, 12.0)
    """
    eta_s = check_positive("viscosity_basic", check_shape("viscosity_basic", viscosity_basic, grid.shape("basic")),
                           "Pa s")
    eta_n = check_positive("viscosity_pressure", check_shape("viscosity_pressure", viscosity_pressure,
                                                             grid.shape("pressure")), "Pa s")
    exx, eyy, exy = strain_rates(grid, vx, vy)
    normal = 2.0 * eta_n * (exx**2 + eyy**2)
    return pressure_to_basic(grid, normal) + 4.0 * eta_s * exy**2


def adiabatic_heating(temperature, thermal_expansion, density, vy_basic, gravity: float = 9.81) -> np.ndarray:
    """Adiabatic heating ``H_a = T alpha DP/Dt ~ -T alpha rho g vy`` (W/m^3).

    With ``y`` upward and a lithostatic pressure gradient ``dP/dy = -rho g``,
    rising material (``vy > 0``) cools and sinking material warms.

    Parameters
    ----------
    temperature : ndarray
        Absolute temperature on the basic nodes (K), > 0.
    thermal_expansion : float or ndarray
        Volumetric expansion coefficient (1/K), >= 0.
    density : float or ndarray
        Density (kg/m^3), > 0.
    vy_basic : ndarray
        Vertical velocity on the basic nodes (m/s).
    gravity : float, optional
        Gravitational acceleration (m/s^2), >= 0.

    Examples
    --------
    >>> print(f"{float(adiabatic_heating(1000.0, 3e-5, 3300.0, 1e-9, 10.0)):.3g}")
    -9.9e-07
    """
    T = check_positive("temperature", temperature, "K")
    alpha = check_positive("thermal_expansion", thermal_expansion, "K-1", allow_zero=True)
    rho = check_positive("density", density, "kg m-3")
    vy = check_finite("vy_basic", vy_basic, "m s-1")
    g = float(check_positive("gravity", gravity, "m s-2", allow_zero=True))
    return -T * alpha * rho * g * vy
