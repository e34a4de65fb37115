"""Sticky air: a weak, light layer above the rock that stands in for a free surface."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..validation import check_positive


@dataclass(frozen=True)
class StickyAir:
    """A sticky-air layer.

    Parameters
    ----------
    thickness : float
        Layer thickness ``h_air`` (m), > 0.
    viscosity : float
        Air viscosity ``eta_air`` (Pa s), > 0.
    density : float, optional
        Air density (kg/m^3), >= 0 (default 0).

    Examples
    --------
    >>> air = StickyAir(thickness=50e3, viscosity=1e18)
    >>> print(f"{air.crameri_c(wavelength=2800e3, eta_lid=1e23):.3g}")
    0.0106
    """

    thickness: float
    viscosity: float
    density: float = 0.0

    def __post_init__(self):
        check_positive("thickness", self.thickness, "m")
        check_positive("viscosity", self.viscosity, "Pa s")
        check_positive("density", self.density, "kg/m^3", allow_zero=True)

    def crameri_c(self, wavelength: float, eta_lid: float) -> float:
        """Crameri et al. (2012) ``C = 3/(16 pi^3) (L/h_air)^3 (eta_air/eta_lid)``.

        The layer behaves as a free surface when ``C << 1``.

        Parameters
        ----------
        wavelength : float
            Topography wavelength ``L`` (m).
        eta_lid : float
            Viscosity of the rock under the air (Pa s).
        """
        check_positive("wavelength", wavelength, "m")
        check_positive("eta_lid", eta_lid, "Pa s")
        return float(3.0 / (16.0 * np.pi**3) * (wavelength / self.thickness) ** 3 * (self.viscosity / eta_lid))
