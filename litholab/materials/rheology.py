"""Rheology laws, one per material (family ``rheology``).

Each :class:`~litholab.materials.Material` names its law; sticky air keeps a
constant viscosity while rock follows its own law. A law is a small frozen
dataclass with validated parameters, the names of the state it ``needs``
(among :data:`STATE_INPUTS`) and a pure, vectorised :meth:`RheologyLaw.viscosity`
of those arrays. Built in:

* ``constant``: ``eta0`` (Pa s);
* ``arrhenius``: ``eta0 exp((E + P V) / (R T) - E / (R T0))`` (T in K, P in Pa);
* ``frank-kamenetskii``: ``eta0 exp(-gamma (T - T0))``, the linearised form of
  the convection benchmarks (Blankenbach case 2a has ``gamma = ln 1000``);
* ``power-law``: dislocation creep ``0.5 A^(-1/n) eps_II^((1-n)/n) exp((Q + P V) / (n R T))``;
* ``diffusion-creep``: ``0.5 d^m / A exp((Q + P V) / (R T))``;
* ``drucker-prager``: plastic viscosity ``tau_y / (2 eps_II)`` with
  ``tau_y = C cos(phi) + P sin(phi)``, linear strain softening and a damper;
* ``composite``: creep members in series (harmonic mean, or solved at one stress), capped by a yield member.

Invariants: ``eps_II = sqrt(0.5 eps_ij eps_ij)`` of the deviatoric strain rate
(1/s) and ``tau_II = sqrt(0.5 tau_ij tau_ij) = 2 eta eps_II`` (Pa). The creep
laws take their pre-factor either in this invariant form (Pa, the default) or
as a laboratory paper gives it (``A_units``, e.g. ``"MPa-n s-1"``, and the
``experiment`` whose stress and strain-rate measures it relates, family
``flow_law_experiment``: :func:`geometry_factor`). A law that
needs ``strain_rate_ii`` or ``pressure`` is nonlinear: :class:`litholab.model.StokesFlow`
iterates on it with ``nonlinear_tolerance`` (Picard iterations).

Every law clips its result to ``[eta_min, eta_max]`` (Pa s), which keeps the
Stokes system solvable. A user registers another law from their own module:

>>> from dataclasses import dataclass
>>> from litholab.registry import register, unregister
>>> @register("rheology", "doctest-linear-in-T", description="viscosity linear in T, for a doctest")
... @dataclass(frozen=True)
... class LinearInT(RheologyLaw):
...     eta0: float = 1e21
...     slope: float = 0.0
...     needs = ("temperature",)
...     def evaluate(self, inputs):
...         return self.eta0 * (1.0 + self.slope * inputs["temperature"])
>>> law = make_law({"law": "doctest-linear-in-T", "slope": 1e-3}, viscosity=1e20)
>>> float(law.viscosity({"temperature": np.array([1000.0])})[0])
2e+20
>>> unregister("rheology", "doctest-linear-in-T")
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ..registry import check_name, choose, get, names, register
from ..validation import check_finite, check_positive

#: Gas constant (J/mol/K).
GAS_CONSTANT = 8.314462618

#: State a law may need, with units: marker temperature, pressure, the second
#: invariant of the strain rate and the accumulated strain.
STATE_INPUTS: dict[str, str] = {
    "temperature": "K",
    "pressure": "Pa",
    "strain_rate_ii": "s-1",
    "accumulated_strain": "1",
}


@dataclass(frozen=True)
class RheologyLaw:
    """Base of the rheology laws: clipping limits and the state a law needs.

    Parameters
    ----------
    eta_min, eta_max : float
        Lower and upper viscosity limits (Pa s), ``0 <= eta_min < eta_max``.

    Subclasses set ``needs`` (a tuple of :data:`STATE_INPUTS` keys) and
    ``checks`` (``{parameter: (units, rule)}`` with rule ``">0"``, ``">=0"``
    or ``"finite"``, checked on construction), and implement :meth:`evaluate`.
    """

    eta_min: float = 0.0
    eta_max: float = np.inf

    needs: ClassVar[tuple] = ()
    checks: ClassVar[dict] = {}
    #: Fields that hold other laws or options rather than numbers (not checked as numbers).
    members: ClassVar[tuple] = ()

    def __post_init__(self):
        for f in dataclasses.fields(self):
            if f.name in self.members:
                continue
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
                raise ValueError(f"rheology {self.law_name!r}: {f.name} must be a number, got {value!r}")
            if np.isnan(value):
                raise ValueError(f"rheology {self.law_name!r}: {f.name} must not be NaN")
        if not 0.0 <= self.eta_min < self.eta_max:
            raise ValueError(f"rheology {self.law_name!r}: eta_min and eta_max must satisfy 0 <= eta_min < eta_max "
                             f"(Pa s), got {self.eta_min!r}, {self.eta_max!r}")
        for name, (units, rule) in self.checks.items():
            if rule == "finite":
                check_finite(name, getattr(self, name), units)
            else:
                check_positive(name, getattr(self, name), units, allow_zero=rule == ">=0")
        unknown = sorted(set(self.needs) - set(STATE_INPUTS))
        if unknown:
            raise ValueError(f"rheology {self.law_name!r} needs unknown state {unknown}; known: {sorted(STATE_INPUTS)}")

    @property
    def law_name(self) -> str:
        """The registry name of this law (its class name if unregistered)."""
        for name in names("rheology"):
            if get("rheology", name) is type(self):
                return name
        return type(self).__name__

    def __format__(self, spec: str) -> str:
        """A law formats as its name and parameters (numbers in the format asked, options as text)."""
        params = ", ".join(f"{f.name}={_format_value(getattr(self, f.name), spec)}" for f in dataclasses.fields(self))
        return f"{self.law_name}({params})"

    @property
    def is_constant(self) -> bool:
        """True when the viscosity depends on no state."""
        return not self.needs

    def evaluate(self, inputs: Mapping[str, np.ndarray]) -> np.ndarray:
        """The unclipped viscosity (Pa s) from the arrays in ``inputs`` (override)."""
        raise NotImplementedError

    def plastic_fraction(self, inputs: Mapping[str, np.ndarray], size: int) -> np.ndarray:
        """Fraction in [0, 1] of the strain rate that is plastic (0 for a viscous law; override)."""
        return np.zeros(size)

    def creep_response(self, inputs: Mapping[str, np.ndarray], size: int):
        """The law's strain rate as a function of stress at the state ``inputs`` (``size`` points).

        Returns a function ``tau -> (eps_II, slope)``: the strain-rate
        invariant (1/s) at which the law carries the stress invariant ``tau``
        (Pa, an array of ``size``), the inverse of ``tau_II = 2 eta(eps_II)
        eps_II``, and ``slope = d log eps_II / d log tau_II`` (the local stress
        exponent). A :class:`Composite` with ``same_stress`` needs it of its
        creep members. A law that does not depend on the strain rate has
        ``tau / (2 eta)`` and slope 1; a law that does overrides this.
        """
        if "strain_rate_ii" in self.needs:
            raise NotImplementedError(f"rheology {self.law_name!r} depends on the strain rate and has no "
                                      f"creep_response(inputs, size): it cannot be a member of a same-stress "
                                      f"composite")
        eta = self.viscosity(inputs, size=size)

        def response(tau):
            return tau / (2.0 * eta), 1.0

        return response

    def strain_rate(self, stress, inputs: Mapping[str, np.ndarray]) -> np.ndarray:
        """The strain-rate invariant (1/s) at which the law carries the stress invariant ``stress`` (Pa).

        Examples
        --------
        >>> law = PowerLaw(A=1e-25, n=3.0)
        >>> eps = law.strain_rate(np.array([2e7]), {})
        >>> round(float(2 * law.viscosity({"strain_rate_ii": eps})[0] * eps[0] / 2e7), 12)
        1.0
        """
        tau = np.atleast_1d(np.asarray(stress, dtype=float))
        with np.errstate(divide="ignore", invalid="ignore"):
            eps, _ = self.creep_response(inputs, tau.size)(tau)
        return np.where(tau > 0.0, eps, 0.0)

    def viscosity(self, inputs: Mapping[str, np.ndarray], size: int | None = None) -> np.ndarray:
        """Viscosity (Pa s) from ``inputs`` (arrays of :data:`STATE_INPUTS`), clipped to the limits.

        ``size`` is the number of values a law that needs no state returns.
        """
        missing = [k for k in self.needs if k not in inputs]
        if missing:
            needed = ", ".join(STATE_INPUTS[k] for k in missing)
            raise ValueError(f"rheology {self.law_name!r} needs {missing} ({needed}); "
                             f"the model provides {sorted(inputs)}")
        eta = np.asarray(self.evaluate(inputs), dtype=float)
        if eta.ndim == 0:
            n = size if size is not None else next((np.size(v) for v in inputs.values()), 1)
            eta = np.full(n, float(eta))
        return np.clip(eta, self.eta_min, self.eta_max)


def _format_value(value, spec: str) -> str:
    """``value`` in the number format ``spec``; an option (a string) as itself."""
    return value if isinstance(value, str) else format(value, spec)


@register("rheology", "constant", description="a constant viscosity eta0")
@dataclass(frozen=True)
class Constant(RheologyLaw):
    """A constant viscosity ``eta0`` (Pa s).

    Examples
    --------
    >>> Constant(eta0=1e21).viscosity({}, size=2).tolist()
    [1e+21, 1e+21]
    """

    eta0: float = 1.0e21

    checks = {"eta0": ("Pa s", ">0")}

    def evaluate(self, inputs):
        return self.eta0


@register("rheology", "arrhenius",
          description="temperature- and pressure-activated creep eta0 exp((E + P V) / (R T) - E / (R T0))")
@dataclass(frozen=True)
class Arrhenius(RheologyLaw):
    """``eta0 exp((E + P V) / (R T) - E / (R T0))`` (T, T0 in K).

    Parameters
    ----------
    eta0 : float
        Viscosity at ``T0`` and zero pressure (Pa s), > 0.
    reference_temperature : float
        ``T0`` (K), > 0.
    activation_energy : float
        ``E`` (J/mol), >= 0.
    activation_volume : float
        ``V`` (m^3/mol), >= 0; the pressure term is used when it is > 0.

    Examples
    --------
    >>> law = Arrhenius(eta0=1e21, reference_temperature=1573.0, activation_energy=3e5)
    >>> float(law.viscosity({"temperature": np.array([1573.0])})[0])
    1e+21
    """

    eta0: float = 1.0e21
    reference_temperature: float = 1573.0
    activation_energy: float = 0.0
    activation_volume: float = 0.0

    needs = ("temperature",)
    checks = {"eta0": ("Pa s", ">0"), "reference_temperature": ("K", ">0"),
              "activation_energy": ("J mol-1", ">=0"), "activation_volume": ("m3 mol-1", ">=0")}

    def __post_init__(self):
        super().__post_init__()
        if self.activation_volume > 0:
            object.__setattr__(self, "needs", ("temperature", "pressure"))

    def evaluate(self, inputs):
        T = np.asarray(inputs["temperature"], dtype=float)
        if T.size and not np.all(T > 0):
            raise ValueError(f"temperature must be > 0 K (absolute) for the Arrhenius law, got min {T.min()!r}")
        energy = self.activation_energy
        if self.activation_volume > 0:
            energy = energy + np.asarray(inputs["pressure"], dtype=float) * self.activation_volume
        return self.eta0 * np.exp(energy / (GAS_CONSTANT * T)
                                  - self.activation_energy / (GAS_CONSTANT * self.reference_temperature))


@register("rheology", "frank-kamenetskii", description="the linearised Arrhenius law eta0 exp(-gamma (T - T0))")
@dataclass(frozen=True)
class FrankKamenetskii(RheologyLaw):
    """``eta0 exp(-gamma (T - T0))``.

    Parameters
    ----------
    eta0 : float
        Viscosity at ``T0`` (Pa s, or 1 non-dimensional), > 0.
    gamma : float
        ``gamma`` (1/K), >= 0.
    reference_temperature : float
        ``T0`` (K, or any offset of a non-dimensional temperature).

    Examples
    --------
    >>> law = FrankKamenetskii(eta0=1.0, gamma=np.log(1000.0), reference_temperature=0.0)
    >>> [round(float(v), 6) for v in law.viscosity({"temperature": np.array([0.0, 1.0])})]
    [1.0, 0.001]
    """

    eta0: float = 1.0e21
    gamma: float = 0.0
    reference_temperature: float = 0.0

    needs = ("temperature",)
    checks = {"eta0": ("Pa s", ">0"), "gamma": ("K-1", ">=0"), "reference_temperature": ("K", "finite")}

    def evaluate(self, inputs):
        return self.eta0 * np.exp(-self.gamma * (np.asarray(inputs["temperature"], dtype=float)
                                                 - self.reference_temperature))


# --------------------------------------------------------------------------- laboratory flow laws
# A laboratory flow law eps = A sigma^n exp(-(Q + P V) / (R T)) relates the stress and the strain-rate
# measures of its experiment; the model's laws relate the second invariants (eps_II, tau_II of the
# deviatoric tensors). With eps = E eps_II and sigma = S tau_II for the experiment's state,
# eps_II = (S^n / E) A tau_II^n: the geometry factor F(n) = S^n / E (Gerya 2019, ch. 6, "Rheology":
# the tensorial form of laboratory flow laws; Ranalli 1995).


def _invariant_factor(n: float) -> float:
    """F = 1: the law already relates ``eps_II`` and ``tau_II``."""
    return 1.0


def _uniaxial_factor(n: float) -> float:
    """F = 3^((n + 1) / 2) / 2: axial strain rate and differential stress of a (triaxial) compression test."""
    return 3.0 ** ((n + 1.0) / 2.0) / 2.0


def _simple_shear_factor(n: float) -> float:
    """F = 2^(n - 1): engineering shear strain rate and differential stress of a simple-shear test."""
    return 2.0 ** (n - 1.0)


register("flow_law_experiment", "invariant", _invariant_factor,
         description="eps_II = A tau_II^n: the second invariants of the deviatoric tensors (no conversion)")
register("flow_law_experiment", "uniaxial", _uniaxial_factor,
         description="axial strain rate and differential stress sigma_1 - sigma_3 of (triaxial) compression: "
                     "F = 3^((n+1)/2) / 2")
register("flow_law_experiment", "simple-shear", _simple_shear_factor,
         description="engineering shear strain rate 2 eps_xy and differential stress 2 tau_xy of simple shear: "
                     "F = 2^(n-1)")


def geometry_factor(experiment: str, n: float) -> float:
    """The factor ``F`` of ``eps_II = F A tau_II^n`` for a flow law ``eps = A sigma^n`` of an ``experiment`` geometry.

    A laboratory law relates the strain-rate and stress measures of its
    experiment; with ``eps = E eps_II`` and ``sigma = S tau_II`` in that
    experiment's state, ``eps_II = (S^n / E) A tau_II^n``, so ``F = S^n / E``
    (Gerya 2019, ch. 6; Ranalli 1995). Invariants:
    ``eps_II = sqrt(0.5 eps'_ij eps'_ij)``, ``tau_II = sqrt(0.5 tau_ij tau_ij)``.

    * ``"invariant"``: ``F = 1``.
    * ``"uniaxial"`` (axisymmetric compression, the triaxial rig): axial
      strain rate ``eps_ax`` and differential stress ``sigma = sigma_1 -
      sigma_3``. The deviatoric stress is ``sigma diag(2/3, -1/3, -1/3)``, so
      ``tau_II = sqrt(0.5 (4/9 + 1/9 + 1/9)) sigma = sigma / sqrt(3)``; the
      incompressible strain rate is ``eps_ax diag(1, -1/2, -1/2)``, so
      ``eps_II = sqrt(0.5 (1 + 1/4 + 1/4)) eps_ax = (sqrt(3) / 2) eps_ax``.
      Then ``S = sqrt(3)``, ``E = 2 / sqrt(3)`` and
      ``F = 3^(n/2) sqrt(3) / 2 = 3^((n + 1) / 2) / 2``.
    * ``"simple-shear"``: engineering shear strain rate ``gamma_dot = 2
      eps_xy`` and differential stress ``sigma_1 - sigma_3 = 2 tau_xy`` (the
      principal stresses of simple shear are ``+- tau_xy``; Gerya 2019, ch. 6).
      ``eps_II = eps_xy = gamma_dot / 2`` and ``tau_II = tau_xy``, so
      ``S = 2``, ``E = 2`` and ``F = 2^(n - 1)``.

    The effective viscosity ``eta = 0.5 (F A)^(-1/n) eps_II^((1-n)/n) ...``
    is then Gerya's ``2^((1-n)/n) 3^(-(n+1)/(2n)) A^(-1/n) ...`` for uniaxial
    data and ``2^((1-2n)/n) A^(-1/n) ...`` for simple shear.

    Parameters
    ----------
    experiment : str
        A member of the family ``flow_law_experiment``.
    n : float
        Stress exponent, > 0.

    Returns
    -------
    float
        ``F`` (dimensionless).

    Examples
    --------
    >>> geometry_factor("uniaxial", 1.0), geometry_factor("simple-shear", 3.0), geometry_factor("invariant", 3.5)
    (1.5, 4.0, 1.0)
    """
    return float(choose("flow_law_experiment", experiment, "experiment")(float(n)))


#: Stress units a pre-factor may be given in, with their size in Pa.
STRESS_UNITS: dict[str, float] = {"Pa": 1.0, "MPa": 1.0e6, "GPa": 1.0e9}
#: Grain-size units a diffusion-creep pre-factor may be given in, with their size in m.
LENGTH_UNITS: dict[str, float] = {"m": 1.0, "mm": 1.0e-3, "um": 1.0e-6}
#: Units of a power-law pre-factor ``A`` (the stress part's size in Pa), as ``A_units`` spells them.
POWER_LAW_UNITS: dict[str, float] = {f"{s}-n s-1": v for s, v in STRESS_UNITS.items()}
#: Units of a diffusion-creep pre-factor ``A`` (sizes of the stress part in Pa, of the grain-size part in m).
DIFFUSION_CREEP_UNITS: dict[str, tuple[float, float]] = {
    f"{s}-1 {g}^m s-1": (sv, gv) for s, sv in STRESS_UNITS.items() for g, gv in LENGTH_UNITS.items()}


def _check_units(units, accepted) -> None:
    if not isinstance(units, str) or units not in accepted:
        raise ValueError(f"A_units must be one of {', '.join(map(repr, accepted))} (the units of the pre-factor A "
                         f"as the paper gives it), got {units!r}")


#: Default floor of the strain-rate invariant (1/s) of the strain-rate dependent laws: below it
#: ``eps_II`` is taken as the floor, so that a resting fluid (``eps_II = 0``, e.g. before the
#: first solve) has a finite viscosity.
STRAIN_RATE_FLOOR = 1.0e-22


def _strain_rate(inputs, floor):
    """``max(eps_II, floor)`` (1/s) from ``inputs``."""
    return np.maximum(np.asarray(inputs["strain_rate_ii"], dtype=float), floor)


def _thermal_factor(inputs, energy, volume, stress_exponent, law):
    """``exp((Q + P V) / (n R T))``: 1 without activation energy and volume."""
    if energy == 0.0 and volume == 0.0:
        return 1.0
    T = np.asarray(inputs["temperature"], dtype=float)
    if T.size and not np.all(T > 0):
        raise ValueError(f"temperature must be > 0 K (absolute) for the {law} law, got min {T.min()!r}")
    e = energy
    if volume > 0.0:
        e = e + np.maximum(np.asarray(inputs["pressure"], dtype=float), 0.0) * volume
    return np.exp(e / (stress_exponent * GAS_CONSTANT * T))


def _creep_needs(energy, volume, *extra):
    needs = list(extra)
    if energy > 0.0 or volume > 0.0:
        needs.append("temperature")
    if volume > 0.0:
        needs.append("pressure")
    return tuple(needs)


@register("rheology", "power-law", description="dislocation creep, stress exponent n (strain-rate dependent)")
@dataclass(frozen=True)
class PowerLaw(RheologyLaw):
    """Dislocation (power-law) creep.

    ``eta = 0.5 A_II^(-1/n) eps_II^((1 - n)/n) exp((Q + P V) / (n R T))`` (Pa s),
    from the flow law ``eps_II = A_II tau_II^n exp(-(Q + P V) / (R T))`` with the
    second invariants ``eps_II = sqrt(0.5 eps_ij eps_ij)`` of the deviatoric
    strain rate and ``tau_II = sqrt(0.5 tau_ij tau_ij) = 2 eta eps_II`` of the
    deviatoric stress. ``A_II`` (:attr:`invariant_prefactor`, Pa^-n s^-1) is
    ``A`` itself by default; a laboratory law ``eps = A sigma^n ...`` is given
    as published, with ``A_units`` and ``experiment``, and converted:
    ``A_II = F(n) A u^-n`` with ``u`` the size of the paper's stress unit in
    Pa and ``F`` the :func:`geometry_factor` of the experiment (uniaxial:
    ``3^((n+1)/2) / 2``). ``eps_II`` below ``strain_rate_floor`` is taken as
    the floor; the pressure is clipped at 0.

    Parameters
    ----------
    A : float
        Pre-factor (``A_units``), > 0.
    n : float
        Stress exponent, > 0 (1 is linear).
    activation_energy : float
        ``Q`` (J/mol), >= 0; with ``V`` zero the law needs no temperature.
    activation_volume : float
        ``V`` (m^3/mol), >= 0; the pressure term is used when it is > 0.
    strain_rate_floor : float
        Smallest ``eps_II`` used (1/s), > 0.
    A_units : str, optional
        Units of ``A``: ``"Pa-n s-1"`` (default), ``"MPa-n s-1"`` or
        ``"GPa-n s-1"`` (:data:`POWER_LAW_UNITS`).
    experiment : str, optional
        The stress and strain-rate measures ``A`` relates (family
        ``flow_law_experiment``): ``"invariant"`` (default), ``"uniaxial"``
        or ``"simple-shear"``.

    Examples
    --------
    >>> law = PowerLaw(A=1e-25, n=3.0)
    >>> eta = law.viscosity({"strain_rate_ii": np.array([1e-15])})[0]
    >>> round(float(eta / (0.5 * 1e-25 ** (-1 / 3) * 1e-15 ** (-2 / 3))), 12)
    1.0

    Gleason & Tullis (1995) quartzite, as the paper gives it (uniaxial, MPa):

    >>> qtz = PowerLaw(A=1.1e-4, A_units="MPa-n s-1", experiment="uniaxial", n=4.0, activation_energy=223e3)
    >>> f"{qtz.invariant_prefactor:.4g}"
    '8.574e-28'
    """

    A: float = 1.0e-25
    n: float = 3.0
    activation_energy: float = 0.0
    activation_volume: float = 0.0
    strain_rate_floor: float = STRAIN_RATE_FLOOR
    A_units: str = "Pa-n s-1"
    experiment: str = "invariant"

    needs = ("strain_rate_ii",)
    checks = {"A": ("", ">0"), "n": ("1", ">0"), "activation_energy": ("J mol-1", ">=0"),
              "activation_volume": ("m3 mol-1", ">=0"), "strain_rate_floor": ("s-1", ">0")}
    members = ("A_units", "experiment")

    def __post_init__(self):
        super().__post_init__()
        _check_units(self.A_units, POWER_LAW_UNITS)
        factor = geometry_factor(self.experiment, self.n)
        stress_unit = POWER_LAW_UNITS[self.A_units]
        prefactor = self.A
        if stress_unit != 1.0:
            prefactor = prefactor * stress_unit ** (-self.n)
        if factor != 1.0:
            prefactor = prefactor * factor
        object.__setattr__(self, "_invariant_prefactor", float(prefactor))
        object.__setattr__(self, "needs", _creep_needs(self.activation_energy, self.activation_volume,
                                                       "strain_rate_ii"))

    @property
    def invariant_prefactor(self) -> float:
        """``A_II`` of ``eps_II = A_II tau_II^n exp(-(Q + P V) / (R T))`` (Pa^-n s^-1)."""
        return self._invariant_prefactor

    def evaluate(self, inputs):
        eps = _strain_rate(inputs, self.strain_rate_floor)
        n = self.n
        return (0.5 * self._invariant_prefactor ** (-1.0 / n) * eps ** ((1.0 - n) / n)
                * _thermal_factor(inputs, self.activation_energy, self.activation_volume, n, "power-law"))

    def creep_response(self, inputs, size):
        """``tau -> (eps_II, slope)``: ``eps_II = A_II tau^n exp(-(Q + P V) / (R T))``, within the law's limits.

        Below ``strain_rate_floor`` the law is linear with the floor's
        viscosity and where the viscosity is clipped it is ``tau / (2
        eta_limit)`` (slope 1 in both), as :meth:`viscosity` does in the
        forward direction. See :meth:`RheologyLaw.creep_response`.
        """
        n = self.n
        # exp(-(Q + P V) / (R T)) A_II: the thermal factor with n = 1 is exp((Q + P V) / (R T))
        rate = np.broadcast_to(self._invariant_prefactor / _thermal_factor(
            inputs, self.activation_energy, self.activation_volume, 1.0, "power-law"), (size,))
        floor = self.strain_rate_floor
        eta_floor = 0.5 * rate ** (-1.0 / n) * floor ** ((1.0 - n) / n)  # unclipped, as evaluate() at the floor

        def response(tau):
            eps = rate * tau ** n
            below = eps < floor
            eps = np.where(below, tau / (2.0 * eta_floor), eps)
            eta = tau / (2.0 * eps)
            clipped = (eta < self.eta_min) | (eta > self.eta_max)
            eps = np.where(clipped, tau / (2.0 * np.clip(eta, self.eta_min, self.eta_max)), eps)
            return eps, np.where(below | clipped, 1.0, n)

        return response


@register("rheology", "diffusion-creep", description="diffusion creep, linear in stress and grain-size sensitive")
@dataclass(frozen=True)
class DiffusionCreep(RheologyLaw):
    """Diffusion (linear, grain-size sensitive) creep.

    ``eta = 0.5 d^m / A_II exp((Q + P V) / (R T))`` (Pa s), from
    ``eps_II = A_II tau_II d^-m exp(-(Q + P V) / (R T))`` (invariants as in
    :class:`PowerLaw`, ``n = 1``); the pressure is clipped at 0. ``A_II``
    (:attr:`invariant_prefactor`, Pa^-1 m^m s^-1) is ``A`` itself by default;
    a laboratory law ``eps = A sigma d^-m ...`` is given as published, with
    ``A_units`` and ``experiment``: ``A_II = F(1) A u^-1 g^m`` with ``u`` the
    size of the paper's stress unit in Pa, ``g`` that of its grain-size unit
    in m and ``F`` the :func:`geometry_factor` (uniaxial: 3/2).

    Parameters
    ----------
    A : float
        Pre-factor (``A_units``), > 0.
    grain_size : float
        ``d`` (m), > 0.
    grain_size_exponent : float
        ``m``, >= 0 (0, the default, drops the grain size).
    activation_energy : float
        ``Q`` (J/mol), >= 0.
    activation_volume : float
        ``V`` (m^3/mol), >= 0.
    A_units : str, optional
        Units of ``A``: ``"Pa-1 m^m s-1"`` (default) or another stress unit
        (Pa, MPa, GPa) with another grain-size unit (m, mm, um), e.g.
        ``"MPa-1 um^m s-1"`` (:data:`DIFFUSION_CREEP_UNITS`).
    experiment : str, optional
        As for :class:`PowerLaw`: ``"invariant"`` (default), ``"uniaxial"``
        or ``"simple-shear"``.

    Examples
    --------
    >>> f"{DiffusionCreep(A=1e-21).viscosity({}, size=1)[0]:.6g}"
    '5e+20'

    Hirth & Kohlstedt (2003) dry olivine, ``A = 1.5e9 MPa^-1 um^3 s^-1`` from
    uniaxial tests: ``1.5e9 x 1e-6 x (1e-6)^3 x 3/2`` Pa^-1 m^3 s^-1:

    >>> law = DiffusionCreep(A=1.5e9, A_units="MPa-1 um^m s-1", experiment="uniaxial", grain_size_exponent=3.0)
    >>> f"{law.invariant_prefactor:.4g}"
    '2.25e-15'
    """

    A: float = 1.0e-21
    grain_size: float = 1.0e-3
    grain_size_exponent: float = 0.0
    activation_energy: float = 0.0
    activation_volume: float = 0.0
    A_units: str = "Pa-1 m^m s-1"
    experiment: str = "invariant"

    checks = {"A": ("", ">0"), "grain_size": ("m", ">0"), "grain_size_exponent": ("1", ">=0"),
              "activation_energy": ("J mol-1", ">=0"), "activation_volume": ("m3 mol-1", ">=0")}
    members = ("A_units", "experiment")

    def __post_init__(self):
        super().__post_init__()
        _check_units(self.A_units, DIFFUSION_CREEP_UNITS)
        factor = geometry_factor(self.experiment, 1.0)
        stress_unit, length_unit = DIFFUSION_CREEP_UNITS[self.A_units]
        prefactor = self.A
        if stress_unit != 1.0 or length_unit != 1.0:
            prefactor = prefactor / stress_unit * length_unit ** self.grain_size_exponent
        if factor != 1.0:
            prefactor = prefactor * factor
        object.__setattr__(self, "_invariant_prefactor", float(prefactor))
        object.__setattr__(self, "needs", _creep_needs(self.activation_energy, self.activation_volume))

    @property
    def invariant_prefactor(self) -> float:
        """``A_II`` of ``eps_II = A_II tau_II d^-m exp(-(Q + P V) / (R T))`` (Pa^-1 m^m s^-1)."""
        return self._invariant_prefactor

    def evaluate(self, inputs):
        return (0.5 / self._invariant_prefactor * self.grain_size ** self.grain_size_exponent
                * _thermal_factor(inputs, self.activation_energy, self.activation_volume, 1.0, "diffusion-creep"))


@register("rheology", "drucker-prager",
          description="Drucker-Prager plastic yield (plane strain) with linear strain softening")
@dataclass(frozen=True)
class DruckerPrager(RheologyLaw):
    """Drucker-Prager plasticity in 2D (plane strain), dilation angle 0, with linear strain softening.

    Yield stress ``tau_y = C cos(phi) + max(P, 0) sin(phi)`` (Pa) with the
    pressure ``P`` (Pa, positive in compression) clipped at 0; the plastic
    viscosity ``eta_p = tau_y / (2 eps_II) + eta_vp`` (Pa s) puts the second
    stress invariant ``tau_II = 2 eta eps_II`` on the yield surface
    (invariants as in :class:`PowerLaw`; ``eps_II`` below
    ``strain_rate_floor`` is taken as the floor). ``eta_vp`` is the plastic
    damper (``damper_viscosity``): a viscosity in parallel with the
    frictional slider, ``tau_II = tau_y + 2 eta_vp eps_II`` (viscoplastic
    regularisation), which bounds the localisation width; 0 turns it off.

    Softening: with the accumulated strain ``a`` (marker property
    ``accumulated_strain``) the cohesion and the friction angle go linearly
    from ``cohesion``, ``friction_angle`` at ``a <= softening_start`` to
    ``cohesion_softened``, ``friction_angle_softened`` at
    ``a >= softening_end``.

    Parameters
    ----------
    cohesion : float
        ``C`` (Pa), >= 0.
    friction_angle : float
        ``phi`` (degrees), in [0, 90).
    cohesion_softened, friction_angle_softened : float, optional
        The fully softened values (Pa, degrees); None (default): no softening
        of that parameter.
    softening_start, softening_end : float, optional
        Accumulated strains (dimensionless) between which the softening is
        linear, ``0 <= softening_start < softening_end``.
    damper_viscosity : float, optional
        ``eta_vp`` (Pa s), >= 0.
    strain_rate_floor : float, optional
        Smallest ``eps_II`` used (1/s), > 0.

    Examples
    --------
    >>> law = DruckerPrager(cohesion=1e7, friction_angle=30.0)
    >>> eta = law.viscosity({"strain_rate_ii": np.array([1e-15]), "pressure": np.array([1e8])})[0]
    >>> round(float(2 * eta * 1e-15 / (1e7 * np.cos(np.pi / 6) + 1e8 * 0.5)), 12)
    1.0
    """

    cohesion: float = 1.0e7
    friction_angle: float = 30.0
    cohesion_softened: float | None = None
    friction_angle_softened: float | None = None
    softening_start: float = 0.0
    softening_end: float = 1.0
    damper_viscosity: float = 0.0
    strain_rate_floor: float = STRAIN_RATE_FLOOR

    checks = {"cohesion": ("Pa", ">=0"), "cohesion_softened": ("Pa", ">=0"), "softening_start": ("1", ">=0"),
              "softening_end": ("1", ">0"), "damper_viscosity": ("Pa s", ">=0"),
              "strain_rate_floor": ("s-1", ">0")}

    def __post_init__(self):
        if self.cohesion_softened is None:
            object.__setattr__(self, "cohesion_softened", self.cohesion)
        if self.friction_angle_softened is None:
            object.__setattr__(self, "friction_angle_softened", self.friction_angle)
        super().__post_init__()
        for name in ("friction_angle", "friction_angle_softened"):
            value = getattr(self, name)
            if not 0.0 <= value < 90.0:
                raise ValueError(f"{name} must be in [0, 90) degrees, got {value!r}")
        if not self.softening_end > self.softening_start:
            raise ValueError(f"softening_end must be > softening_start (accumulated strains increasing), "
                             f"got {self.softening_start!r} and {self.softening_end!r}")
        needs = ["strain_rate_ii"]
        if self.friction_angle > 0 or self.friction_angle_softened > 0:
            needs.append("pressure")
        if self.softens:
            needs.append("accumulated_strain")
        object.__setattr__(self, "needs", tuple(needs))

    @property
    def softens(self) -> bool:
        """True when the cohesion or the friction angle softens with accumulated strain."""
        return self.cohesion_softened != self.cohesion or self.friction_angle_softened != self.friction_angle

    def softened(self, accumulated_strain) -> tuple[np.ndarray, np.ndarray]:
        """Cohesion (Pa) and friction angle (degrees) at ``accumulated_strain`` (dimensionless).

        Examples
        --------
        >>> law = DruckerPrager(cohesion=2e7, cohesion_softened=1e7, softening_start=0.5, softening_end=1.5)
        >>> [float(c) for c in law.softened(np.array([0.0, 1.0, 3.0]))[0]]
        [20000000.0, 15000000.0, 10000000.0]
        """
        a = np.asarray(accumulated_strain, dtype=float)
        w = np.clip((a - self.softening_start) / (self.softening_end - self.softening_start), 0.0, 1.0)
        return (self.cohesion + w * (self.cohesion_softened - self.cohesion),
                self.friction_angle + w * (self.friction_angle_softened - self.friction_angle))

    def yield_stress(self, inputs: Mapping[str, np.ndarray]) -> np.ndarray:
        """``tau_y = C cos(phi) + max(P, 0) sin(phi)`` (Pa) from ``inputs`` (pressure, accumulated strain)."""
        if self.softens:
            c, phi = self.softened(inputs["accumulated_strain"])
        else:
            c, phi = self.cohesion, self.friction_angle
        phi = np.radians(phi)
        tau = c * np.cos(phi)
        if "pressure" in self.needs:
            tau = tau + np.maximum(np.asarray(inputs["pressure"], dtype=float), 0.0) * np.sin(phi)
        return tau

    def evaluate(self, inputs):
        eps = _strain_rate(inputs, self.strain_rate_floor)
        return self.yield_stress(inputs) / (2.0 * eps) + self.damper_viscosity

    def plastic_fraction(self, inputs, size):
        """1 where the material yields, 0 where ``eta_max`` caps it (its stress is then below yield).

        Examples
        --------
        >>> law = DruckerPrager(cohesion=1e7, friction_angle=0.0, eta_max=1e24)
        >>> law.plastic_fraction({"strain_rate_ii": np.array([1e-18, 1e-14])}, 2).tolist()
        [0.0, 1.0]
        """
        eta = np.asarray(self.evaluate(inputs), dtype=float)
        return np.broadcast_to(eta <= self.eta_max, (size,)).astype(float)


class _Members(tuple):
    """The member laws of a composite law (formats as their descriptions)."""

    def __format__(self, spec):
        return "[" + "; ".join(format(m, spec) for m in self) + "]"


@register("rheology", "composite",
          description="creep mechanisms in series, capped by a yield member, within viscosity limits")
@dataclass(frozen=True)
class Composite(RheologyLaw):
    """Creep mechanisms combined, capped by yield, within viscosity limits.

    The creep members act in series: their strain rates add at the same
    stress.

    * ``same_stress = False`` (default): ``eta_creep = 1 / sum_i (1 /
      eta_i(eps_II))`` (Pa s), each member's viscosity at the total strain
      rate. Exact when every member is Newtonian (independent of the strain
      rate); with a power-law member it underestimates the series viscosity
      (that member is taken at a faster strain rate than it carries).
    * ``same_stress = True``: the stress ``tau_II`` at which the members'
      strain rates add up, ``sum_i eps_i(tau_II) = eps_II``, solved by
      Newton's method on ``log tau_II`` (each ``eps_i`` from the member's
      :meth:`~RheologyLaw.creep_response`; the sum is convex in ``log tau_II``
      for stress exponents >= 1, so the iteration converges), and
      ``eta_creep = tau_II / (2 eps_II)``.

    With a ``yield`` member of plastic viscosity ``eta_p`` (e.g.
    :class:`DruckerPrager`):

    * ``harmonic = False`` (default): ``eta = min(eta_creep, eta_p)``, the
      stress is capped at the yield stress;
    * ``harmonic = True``: ``eta = 1 / (1 / eta_creep + 1 / eta_p)``, a smooth
      blend (always below both, so slightly below yield).

    Each member clips to its own limits, then the result to ``eta_min``,
    ``eta_max``. In a scene (TOML) the members are tables::

        rheology = {law = "composite", eta_min = 1e18, eta_max = 1e25,
                    creep = [{law = "power-law", A = 1e-25, n = 3.0}],
                    yield = {law = "drucker-prager", cohesion = 2e7, friction_angle = 30.0}}

    A member's ``eta0`` defaults to the material's viscosity as for a plain law.

    Parameters
    ----------
    creep : tuple of RheologyLaw
        At least one viscous mechanism.
    plastic : RheologyLaw, optional
        The yield member (scene key ``yield``); None: no yield.
    harmonic : bool, optional
        Blend instead of cap (above).
    same_stress : bool, optional
        Solve the series of creep members at one stress (above); default
        False, the harmonic mean at the total strain rate.

    Examples
    --------
    >>> law = Composite(creep=(Constant(eta0=1e22), Constant(eta0=1e22)), plastic=DruckerPrager(
    ...     cohesion=1e7, friction_angle=0.0), eta_max=1e25)
    >>> law.viscosity({"strain_rate_ii": np.array([1e-16, 1e-14]), "pressure": np.zeros(2)}).tolist()
    [5e+21, 5e+20]

    Two equal power laws in series carry each half the strain rate at the
    same stress: ``eta = 2^(-1/n) eta_1(eps_II)`` exactly.

    >>> pair = Composite(creep=(PowerLaw(A=1e-25, n=3.0), PowerLaw(A=1e-25, n=3.0)), same_stress=True)
    >>> one = PowerLaw(A=1e-25, n=3.0).viscosity({"strain_rate_ii": np.array([1e-15])})[0]
    >>> round(float(pair.viscosity({"strain_rate_ii": np.array([1e-15])})[0] / one * 2 ** (1 / 3)), 10)
    1.0
    """

    creep: tuple = ()
    plastic: RheologyLaw | None = None
    harmonic: bool = False
    same_stress: bool = False

    members = ("creep", "plastic", "harmonic", "same_stress")
    aliases: ClassVar[dict] = {"yield": "plastic"}

    def __post_init__(self):
        super().__post_init__()
        creep = self.creep
        if isinstance(creep, RheologyLaw):
            creep = (creep,)
        if not isinstance(creep, (tuple, list)) or not creep or not all(isinstance(m, RheologyLaw) for m in creep):
            raise ValueError(f"creep must be a non-empty list of rheology laws, got {self.creep!r}")
        object.__setattr__(self, "creep", _Members(creep))
        if self.plastic is not None and not isinstance(self.plastic, RheologyLaw):
            raise ValueError(f"yield must be a rheology law or absent, got {self.plastic!r}")
        for name in ("harmonic", "same_stress"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"{name} must be true or false, got {getattr(self, name)!r}")
        laws = list(self.creep) + ([self.plastic] if self.plastic is not None else [])
        object.__setattr__(self, "needs", tuple(dict.fromkeys(k for m in laws for k in m.needs)))

    def __format__(self, spec):
        plastic = "none" if self.plastic is None else format(self.plastic, spec)
        return (f"composite(eta_min={self.eta_min:{spec}}, eta_max={self.eta_max:{spec}}, "
                f"creep={self.creep:{spec}}, yield={plastic}, harmonic={self.harmonic}, "
                f"same_stress={self.same_stress})")

    @classmethod
    def from_spec(cls, params: dict, viscosity: float) -> Composite:
        """Build from a scene table: ``creep`` a table or list of tables, ``yield`` a table (see above)."""
        params = dict(params)
        creep = params.pop("creep", None)
        if creep is None:
            raise ValueError("creep is missing: give at least one viscous law, e.g. creep = [{law = \"constant\"}]")
        if isinstance(creep, (Mapping, str, RheologyLaw)):
            creep = [creep]
        plastic = params.pop("yield", params.pop("plastic", None))
        kwargs = {k: float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else v
                  for k, v in params.items()}
        return cls(creep=tuple(make_law(m, viscosity) for m in creep),
                   plastic=None if plastic is None else make_law(plastic, viscosity), **kwargs)

    def creep_viscosity(self, inputs: Mapping[str, np.ndarray], size: int) -> np.ndarray:
        """The creep members' series viscosity (Pa s): ``1 / sum(1 / eta_i)``, or at one stress (``same_stress``)."""
        fluidity = 0.0
        for m in self.creep:
            fluidity = fluidity + 1.0 / m.viscosity({k: inputs[k] for k in m.needs}, size=size)
        eta = 1.0 / fluidity
        if self.same_stress and len(self.creep) > 1 and "strain_rate_ii" in self.needs:
            eta = self._same_stress_viscosity(inputs, size, eta)
        return eta

    #: Newton iterations of the same-stress series: the most, and the step in log tau_II that ends them.
    SERIES_ITERATIONS: ClassVar[int] = 100
    SERIES_TOLERANCE: ClassVar[float] = 1.0e-12

    def _same_stress_viscosity(self, inputs, size, eta_start):
        """``tau_II / (2 eps_II)`` with ``sum_i eps_i(tau_II) = eps_II`` (Newton on log tau_II from ``eta_start``)."""
        eps = np.broadcast_to(np.maximum(np.asarray(inputs["strain_rate_ii"], dtype=float), STRAIN_RATE_FLOOR),
                              (size,))
        responses = [m.creep_response({k: inputs[k] for k in m.needs if k != "strain_rate_ii"}, size)
                     for m in self.creep]
        log_tau = np.log(2.0 * eta_start * eps)  # the harmonic mean is below the series viscosity
        target = np.log(eps)
        for _ in range(self.SERIES_ITERATIONS):
            tau = np.exp(log_tau)
            total, weighted = 0.0, 0.0
            for response in responses:
                e, slope = response(tau)
                total, weighted = total + e, weighted + slope * e
            # Newton on log(sum eps_i) = log eps_II; its derivative is the rate-weighted stress exponent
            step = (target - np.log(total)) * total / weighted
            log_tau = log_tau + step
            if np.max(np.abs(step), initial=0.0) < self.SERIES_TOLERANCE:
                return np.exp(log_tau) / (2.0 * eps)
        raise RuntimeError(f"the same-stress series of {len(self.creep)} creep members did not converge in "
                           f"{self.SERIES_ITERATIONS} Newton iterations (largest log-stress step "
                           f"{np.max(np.abs(step)):.3g})")

    def evaluate(self, inputs):
        size = next((np.size(v) for v in inputs.values()), 1)
        eta = self.creep_viscosity(inputs, size)
        if self.plastic is None:
            return eta
        eta_p = self.plastic.viscosity({k: inputs[k] for k in self.plastic.needs}, size=size)
        return 1.0 / (1.0 / eta + 1.0 / eta_p) if self.harmonic else np.minimum(eta, eta_p)

    def plastic_fraction(self, inputs, size):
        """Plastic part of the strain rate: 1 where yield caps the creep (0 elsewhere); blended, ``eta / eta_p``.

        Examples
        --------
        >>> law = Composite(creep=(Constant(eta0=1e22),), plastic=DruckerPrager(cohesion=1e7, friction_angle=0.0))
        >>> law.plastic_fraction({"strain_rate_ii": np.array([1e-16, 1e-14]), "pressure": np.zeros(2)}, 2).tolist()
        [0.0, 1.0]
        """
        if self.plastic is None:
            return np.zeros(size)
        eta = self.creep_viscosity(inputs, size)
        eta_p = self.plastic.viscosity({k: inputs[k] for k in self.plastic.needs}, size=size)
        if self.harmonic:
            return eta / (eta + eta_p)
        return (eta_p < eta).astype(float)


def check_bare_law(name: str, parameter: str = "rheology") -> None:
    """Refuse a rheology law given by its name alone unless it is ``"constant"``.

    Every other law's defaults make it degenerate (an Arrhenius law of zero
    activation energy, a Frank-Kamenetskii law of gamma 0, a power law of
    n = 1 are constant or linear viscosities): its parameters must be named.

    Examples
    --------
    >>> check_bare_law("constant")
    >>> check_bare_law("arrhenius")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: rheology = 'arrhenius' names a law without its parameters; its defaults make it ...
    """
    check_name("rheology", name, parameter)
    if name == "constant":
        return
    cls = get("rheology", name)
    params = [f.name for f in dataclasses.fields(cls) if f.name not in ("eta_min", "eta_max", "eta0")]
    raise ValueError(f"{parameter} = {name!r} names a law without its parameters; its defaults make it a "
                     f"degenerate viscosity: give a table {{law = {name!r}, ...}} with its parameters "
                     f"({', '.join(params)})")


def make_law(spec, viscosity: float = 1.0e21) -> RheologyLaw:
    """Build a law from a material's ``rheology`` entry.

    Parameters
    ----------
    spec : None, str, mapping or RheologyLaw
        None: ``constant`` at ``viscosity``; a law name (its ``eta0`` is
        ``viscosity`` unless the law has no ``eta0``); a mapping
        ``{"law": name, parameter: value, ...}`` as a scene or
        ``data/materials.toml`` writes it; or a ready law.
    viscosity : float, optional
        The material's reference viscosity (Pa s), the default ``eta0``.

    Examples
    --------
    >>> make_law(None, 1e20)
    Constant(eta_min=0.0, eta_max=inf, eta0=1e+20)
    >>> make_law({"law": "arrhenius", "activation_energy": 3e5}).activation_energy
    300000.0
    >>> make_law({"law": "arrhenius", "activaton_energy": 3e5})  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: rheology 'arrhenius' has no parameter 'activaton_energy'; parameters: activation_energy,...
    """
    if isinstance(spec, RheologyLaw):
        return spec
    if spec is None:
        spec = {"law": "constant"}
    elif isinstance(spec, str):
        check_bare_law(spec)
        spec = {"law": spec}
    if not isinstance(spec, Mapping):
        raise ValueError(f"rheology must be a law name, a table {{law = ..., ...}} or a RheologyLaw, got {spec!r}")
    params = dict(spec)
    name = check_name("rheology", params.pop("law", None), "rheology law")
    cls = get("rheology", name)
    fields = {f.name for f in dataclasses.fields(cls)} | set(getattr(cls, "aliases", {}))
    unknown = sorted(set(params) - fields)
    if unknown:
        raise ValueError(f"rheology {name!r} has no parameter {unknown[0]!r}; parameters: {', '.join(sorted(fields))}")
    if "eta0" in fields and "eta0" not in params:
        params["eta0"] = float(viscosity)
    if hasattr(cls, "from_spec"):
        try:
            return cls.from_spec(params, viscosity)
        except ValueError as err:
            raise ValueError(f"rheology {name!r}: {err}") from None
    try:
        params = {k: float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else v
                  for k, v in params.items()}
        return cls(**params)
    except ValueError as err:
        raise ValueError(f"rheology {name!r}: {err}") from None


def marker_viscosity(laws, material_ids: np.ndarray, inputs: Mapping[str, np.ndarray]) -> np.ndarray:
    """Viscosity (Pa s) of every marker from its material's law.

    Parameters
    ----------
    laws : sequence of RheologyLaw
        One law per material id.
    material_ids : ndarray of int
        Each marker's material id.
    inputs : mapping
        Marker arrays of the state the laws need (:data:`STATE_INPUTS`).

    Examples
    --------
    >>> laws = [Constant(eta0=1e18), FrankKamenetskii(eta0=1e21, gamma=0.01, reference_temperature=1000.0)]
    >>> marker_viscosity(laws, np.array([0, 1]), {"temperature": np.array([300.0, 1000.0])}).tolist()
    [1e+18, 1e+21]
    """
    ids = np.asarray(material_ids)
    if all(law.is_constant for law in laws):
        values = np.array([law.viscosity({}, size=1)[0] for law in laws])
        return values[ids]
    out = np.empty(ids.size)
    for mid, law in enumerate(laws):
        sel = ids == mid
        if not sel.any():
            continue
        if law.is_constant:
            out[sel] = law.viscosity({}, size=1)[0]
        else:
            out[sel] = law.viscosity({k: inputs[k][sel] for k in law.needs if k in inputs}, size=int(sel.sum()))
    return out


def marker_plastic_fraction(laws, material_ids: np.ndarray, inputs: Mapping[str, np.ndarray]) -> np.ndarray:
    """Plastic fraction in [0, 1] of every marker's strain rate from its material's law.

    Parameters are as for :func:`marker_viscosity`.
    """
    ids = np.asarray(material_ids)
    out = np.zeros(ids.size)
    for mid, law in enumerate(laws):
        sel = ids == mid
        if sel.any():
            out[sel] = law.plastic_fraction({k: inputs[k][sel] for k in law.needs if k in inputs}, int(sel.sum()))
    return out


def grid_viscosity(law: RheologyLaw, temperature: np.ndarray) -> np.ndarray:
    """A temperature-dependent law evaluated on a grid field of temperature (K), same shape."""
    T = np.asarray(temperature, dtype=float)
    return law.viscosity({"temperature": T.ravel()}, size=T.size).reshape(T.shape)


def strength_profile(law: Composite, temperature, pressure, strain_rate_ii, accumulated_strain=0.0) -> dict:
    """Creep and yield strength, and the effective viscosity, of a composite law along a profile.

    At each point the creep strength is ``2 eta_creep eps_II`` (the creep
    members in series, before the yield cap and the composite's limits), the
    yield strength the yield member's ``tau_y`` and the viscosity the law's
    own (capped and clipped); where the yield strength is below the creep
    strength the material is brittle (``plastic``).

    Parameters
    ----------
    law : Composite
        A composite law with a yield member (e.g. a material's ``law``).
    temperature : array_like
        Temperature (K), > 0.
    pressure : array_like
        Pressure (Pa).
    strain_rate_ii : array_like
        Second invariant of the deviatoric strain rate (1/s), > 0.
    accumulated_strain : array_like, optional
        Accumulated plastic strain (dimensionless), >= 0; default 0 (intact).

    Returns
    -------
    dict of ndarray
        ``creep_stress`` and ``yield_stress`` (Pa, second invariants),
        ``viscosity`` (Pa s), ``stress`` (``2 viscosity eps_II``, Pa) and
        ``plastic`` (bool), broadcast to the inputs' common shape.

    Examples
    --------
    >>> law = Composite(creep=(Constant(eta0=1e23),), plastic=DruckerPrager(cohesion=1e7, friction_angle=0.0))
    >>> p = strength_profile(law, [300.0, 300.0], [0.0, 0.0], [1e-17, 1e-15])
    >>> p["creep_stress"].tolist(), p["plastic"].tolist()
    ([2000000.0, 200000000.0], [False, True])
    """
    if not isinstance(law, Composite) or law.plastic is None:
        raise TypeError(f"law must be a composite rheology law with a yield member, got {law!r}")
    arrays = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in
                                   (temperature, pressure, strain_rate_ii, accumulated_strain)))
    T, P, eps, strain = (np.ravel(a) for a in arrays)
    check_finite("pressure", P, "Pa")
    if not np.all(T > 0):
        raise ValueError(f"temperature must be > 0 K (absolute), got min {float(T.min())!r}")
    if not np.all(eps > 0):
        raise ValueError(f"strain_rate_ii must be > 0 1/s, got min {float(eps.min())!r}")
    check_positive("accumulated_strain", strain, "1", allow_zero=True)
    inputs = {"temperature": T, "pressure": P, "strain_rate_ii": eps, "accumulated_strain": strain}
    used = {k: inputs[k] for k in law.needs}
    creep = 2.0 * law.creep_viscosity(used, T.size) * eps
    tau_y = np.broadcast_to(law.plastic.yield_stress(used), T.shape).astype(float)
    eta = law.viscosity(used, size=T.size)
    shape = arrays[0].shape
    return {"creep_stress": creep.reshape(shape), "yield_stress": tau_y.reshape(shape),
            "viscosity": eta.reshape(shape), "stress": (2.0 * eta * eps).reshape(shape),
            "plastic": (tau_y < creep).reshape(shape)}
