"""Thermo-mechanical coupling: temperature-dependent density and viscosity,
the Boussinesq buoyancy of non-dimensional convection, and the combined time step.

Laws are small frozen dataclasses with a ``kind`` name (chosen by string from a
scene) and a vectorised ``__call__``:

* :class:`ViscosityLaw` ``"constant"``, ``"arrhenius"``
  (``eta0 exp((E + P V)/(R T) - E/(R T0))``, T in K) and
  ``"frank-kamenetskii"`` (``eta0 exp(-gamma (T - T0))``, the linearised form
  of the convection benchmarks: Blankenbach case 2a has ``gamma = ln 1000``);
* :func:`thermal_density` ``rho0 (1 - alpha (T - T0))``;
* :func:`boussinesq_force` ``Ra T`` on the vy nodes, the upward force of
  non-dimensional Boussinesq convection (with ``gravity = 0`` in the Stokes solve).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from litholab.grid import StaggeredGrid
from litholab.validation import check_choice, check_finite, check_positive, check_shape

#: Gas constant (J/mol/K).
GAS_CONSTANT = 8.314462618

#: Viscosity laws by name.
VISCOSITY_LAWS = ("constant", "arrhenius", "frank-kamenetskii")


@dataclass(frozen=True)
class ViscosityLaw:
    """Temperature-dependent viscosity.

    Parameters
    ----------
    kind : str
        ``"constant"``, ``"arrhenius"`` or ``"frank-kamenetskii"``.
    eta0 : float
        Viscosity at the reference temperature ``T0`` (Pa s, or 1 non-dimensional), > 0.
    T0 : float
        Reference temperature (K for Arrhenius; any offset for Frank-Kamenetskii).
    activation_energy : float
        ``E`` (J/mol), >= 0, for ``"arrhenius"``.
    activation_volume : float
        ``V`` (m^3/mol), >= 0, for ``"arrhenius"`` (multiplies the pressure).
    gamma : float
        ``gamma`` (1/K), >= 0, for ``"frank-kamenetskii"``.
    eta_min, eta_max : float
        Cut-offs (Pa s) applied after the law, keeping the Stokes system solvable.

    Examples
    --------
    >>> law = ViscosityLaw("frank-kamenetskii", eta0=1.0, gamma=np.log(1000.0))
    >>> [round(float(v), 6) for v in law(np.array([0.0, 1.0]))]
    [1.0, 0.001]
    >>> float(ViscosityLaw("arrhenius", eta0=1e21, T0=1573.0, activation_energy=3e5)(1573.0))
    1e+21
    >>> ViscosityLaw("power", eta0=1.0)
    Traceback (most recent call last):
    ...
    ValueError: viscosity law must be one of 'constant', 'arrhenius', 'frank-kamenetskii', got 'power'
    """

    kind: str = "constant"
    eta0: float = 1.0e21
    T0: float = 0.0
    activation_energy: float = 0.0
    activation_volume: float = 0.0
    gamma: float = 0.0
    eta_min: float = 0.0
    eta_max: float = np.inf

    def __post_init__(self):
        check_choice("viscosity law", self.kind, VISCOSITY_LAWS)
        check_positive("eta0", self.eta0, "Pa s")
        check_finite("T0", self.T0, "K")
        for name in ("activation_energy", "activation_volume", "gamma"):
            check_positive(name, getattr(self, name), allow_zero=True)
        if self.kind == "arrhenius" and not self.T0 > 0:
            raise ValueError(f"T0 must be > 0 K (absolute) for the Arrhenius law, got {self.T0!r}")
        if not 0.0 <= self.eta_min < self.eta_max:
            raise ValueError(f"eta_min and eta_max must satisfy 0 <= eta_min < eta_max, got {self.eta_min!r}, "
                             f"{self.eta_max!r}")

    def __call__(self, temperature, pressure=0.0) -> np.ndarray:
        """Viscosity (Pa s) at ``temperature`` (K) and ``pressure`` (Pa, Arrhenius only)."""
        T = np.asarray(temperature, dtype=float)
        if self.kind == "constant":
            eta = np.full(T.shape, self.eta0)
        elif self.kind == "frank-kamenetskii":
            eta = self.eta0 * np.exp(-self.gamma * (T - self.T0))
        else:
            if np.any(T <= 0):
                raise ValueError(f"temperature must be > 0 K (absolute) for the Arrhenius law, got min {T.min()!r}")
            R = GAS_CONSTANT
            eta = self.eta0 * np.exp((self.activation_energy + np.asarray(pressure) * self.activation_volume)
                                     / (R * T) - self.activation_energy / (R * self.T0))
        return np.clip(eta, self.eta_min, self.eta_max)

    def on_grid(self, grid: StaggeredGrid, temperature_basic: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Viscosity on the basic nodes and the cell centres from basic-node temperature.

        The cell-centre temperature is the mean of the cell's four corners.
        """
        T = check_shape("temperature", temperature_basic, grid.shape("basic"))
        centre = 0.25 * (T[:-1, :-1] + T[1:, :-1] + T[:-1, 1:] + T[1:, 1:])
        return self(T), self(centre)


def thermal_density(density0, thermal_expansion, temperature, T0: float = 273.0) -> np.ndarray:
    """Density with thermal expansion, ``rho0 (1 - alpha (T - T0))`` (kg/m^3).

    Examples
    --------
    >>> float(thermal_density(3300.0, 3e-5, 1273.0, 273.0))
    3201.0
    """
    rho0 = check_positive("density0", density0, "kg m-3")
    alpha = check_positive("thermal_expansion", thermal_expansion, "K-1", allow_zero=True)
    T = check_finite("temperature", temperature, "K")
    rho = rho0 * (1.0 - alpha * (T - T0))
    if np.any(rho <= 0):
        raise ValueError(f"thermal expansion makes the density non-positive: alpha (T - T0) reaches "
                         f"{float(np.max(alpha * (T - T0))):.3g}, expected < 1")
    return rho


def basic_to_vy(grid: StaggeredGrid, field_basic) -> np.ndarray:
    """Carry a basic-node field to the vy nodes (mean of the two basic nodes beside each)."""
    f = check_shape("field_basic", field_basic, grid.shape("basic"))
    return 0.5 * (f[:, :-1] + f[:, 1:])


def boussinesq_force(grid: StaggeredGrid, temperature_basic, rayleigh: float) -> np.ndarray:
    """Upward body force ``Ra T`` on the vy nodes of non-dimensional Boussinesq convection.

    Pass it as ``body_force_y`` to :func:`litholab.stokes.solve_stokes` with
    ``gravity=0``; with unit height, diffusivity and reference viscosity the
    velocity is then in units of ``kappa / height``.

    Examples
    --------
    >>> g = StaggeredGrid(2, 2, 1.0, 1.0)
    >>> boussinesq_force(g, np.ones((3, 3)), 1e4)[0]
    array([10000., 10000.])
    """
    Ra = float(check_positive("rayleigh", rayleigh))
    T = check_finite("temperature", temperature_basic)
    return Ra * basic_to_vy(grid, T)


def thermal_dt(grid: StaggeredGrid, diffusivity_max: float, *, fraction: float = 1.0) -> float:
    """Thermal time-step limit ``fraction * min(dx, dy)^2 / kappa_max`` (s).

    The implicit schemes are stable beyond it; it keeps the operator splitting
    between advection and diffusion (and the sub-grid relaxation on markers)
    accurate. ``fraction = 0.25`` is the explicit scheme's 2D limit for square cells.
    """
    kappa = float(check_positive("diffusivity_max", diffusivity_max, "m2 s-1"))
    fraction = float(check_positive("fraction", fraction))
    return fraction * min(grid.dx, grid.dy) ** 2 / kappa


def combined_dt(advection_dt: float, thermal_limit: float, requested: float | None = None) -> float:
    """The step that respects the advection (Courant) and thermal limits and the caller's step (s).

    Examples
    --------
    >>> combined_dt(2.0, 3.0, requested=5.0)
    2.0
    """
    limits = [float(advection_dt), float(thermal_limit)]
    if requested is not None:
        limits.append(float(check_positive("dt", requested, "s")))
    dt = min(limits)
    if not dt > 0:
        raise ValueError(f"time-step limits must be > 0 s, got advection {advection_dt!r}, thermal {thermal_limit!r}")
    return dt
