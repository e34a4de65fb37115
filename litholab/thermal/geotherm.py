"""The analytic steady conductive geotherm of a layered lithosphere over an adiabatic asthenosphere.

Depth ``z`` counts down from the rock surface (m); temperature is in K.
The lithosphere ``0 <= z <= L`` is a stack of layers, each with a constant
thermal conductivity ``k_i`` (W/m/K) and heat production ``H_i`` (W/m^3);
optionally an exponentially decaying production ``H0 exp(-z / h_r)`` replaces
the layers' own down to a depth ``z_e`` (the radiogenic crust of Turcotte &
Schubert, ch. 4). The surface is held at ``T0`` and the base of the thermal
lithosphere, ``z = L``, at the asthenosphere temperature ``T_a``. Below ``L``
the asthenosphere follows its adiabat ``T_a + gamma (z - L)``.

With the upward heat flow ``q(z) = k dT/dz`` (positive up, W/m^2), the steady
heat equation ``d/dz (k dT/dz) = -H`` integrates twice in closed form
(Turcotte & Schubert, Geodynamics, ch. 4, the geotherms with uniform and
exponential heat production, applied layer by layer):

    q(z) = q_s - P(z),            P(z) = int_0^z H dz'
    T(z) = T0 + int_0^z q(z') / k(z') dz'

and ``T(L) = T_a`` fixes the surface heat flow

    q_s = (T_a - T0 + int_0^L P / k dz) / int_0^L dz / k.

Within a layer ``[a, b]`` of constant ``k`` and ``H`` (and the exponential
term ``E H0 exp(-z / h_r)``, ``E`` 1 where it applies, else 0), with
``d = z - a``::

    P(z) = P(a) + H d + E H0 h_r (exp(-a/h_r) - exp(-z/h_r))
    T(z) = T(a) + [(q_s - P(a)) d - H d^2 / 2
                   - E H0 h_r exp(-a/h_r) (d - h_r (1 - exp(-d/h_r)))] / k

so temperature and heat flow are continuous at every interface and every
value is exact to round-off. For one layer the formulas are the textbook ones:
uniform ``H``, ``T = T0 + q_s z / k - H z^2 / (2 k)``; exponential ``H`` over
the whole column, ``T = T0 + q_m z / k + H0 h_r^2 (1 - exp(-z/h_r)) / k`` with
the reduced heat flow ``q_m = q_s - H0 h_r``.

The mantle heat flow at ``L`` is ``q_m = q_s - P(L)``; a heat production the
lithosphere cannot carry with ``T(L) = T_a`` (``q_m < 0``: a temperature
maximum above ``T_a`` inside the lithosphere) is refused.

The adiabatic gradient of the asthenosphere is ``gamma = alpha g T / c_p``;
with ``alpha = 3e-5 1/K``, ``g = 9.81 m/s^2``, ``T = 1600 K`` and
``c_p = 1.2 kJ/kg/K`` it is about 0.4 K/km, the default (Turcotte & Schubert,
ch. 4, the adiabatic temperature gradient; Katsura et al. 2010, PEPI 183,
give 0.4-0.5 K/km in the upper mantle).

Examples
--------
A 20 km upper crust of 2 uW/m^3 over a mantle without heat production, both
of 3 W/m/K, 1330 degC at 120 km:

>>> g = SteadyGeotherm([20e3], conductivity=[3.0, 3.0], heat_production=[2e-6, 0.0],
...                    lithosphere_thickness=120e3, surface_temperature=273.15,
...                    asthenosphere_temperature=1603.15)
>>> round(g.surface_heat_flow * 1e3, 4), round(g.mantle_heat_flow * 1e3, 4)   # mW/m^2
(69.9167, 29.9167)
>>> [round(float(t) - 273.15, 3) for t in g.temperature([0.0, 120e3, 130e3])]   # degC
[0.0, 1330.0, 1334.0]
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from litholab.validation import check_finite, check_positive

#: Default adiabatic gradient of the asthenosphere (K/m): ``alpha g T / c_p`` (module notes).
ADIABATIC_GRADIENT = 0.4e-3


@dataclass(frozen=True)
class ExponentialHeatProduction:
    """Heat production ``H0 exp(-z / h_r)`` from the surface down to ``bottom``, in place of the layers' own.

    Parameters
    ----------
    surface_value : float
        ``H0`` at the rock surface (W/m^3, >= 0).
    length_scale : float
        The decay depth ``h_r`` (m, > 0); Turcotte & Schubert quote about 10 km.
    bottom : float
        Depth (m, > 0) down to which the exponential replaces the layers'
        heat production; below it the layers' own applies again.
    """

    surface_value: float
    length_scale: float
    bottom: float

    def __post_init__(self):
        object.__setattr__(self, "surface_value", float(check_positive(
            "exponential heat production surface_value", self.surface_value, "W/m^3", allow_zero=True)))
        object.__setattr__(self, "length_scale", float(check_positive(
            "exponential heat production length_scale", self.length_scale, "m")))
        object.__setattr__(self, "bottom", float(check_positive(
            "exponential heat production bottom", self.bottom, "m")))


def _values(name: str, values, n: int, units: str, *, allow_zero: bool) -> tuple[float, ...]:
    arr = np.atleast_1d(check_positive(name, values, units, allow_zero=allow_zero)).ravel()
    if arr.size != n:
        raise ValueError(f"{name} must have one value per layer ({n}: one more than layer_bottoms), "
                         f"got {arr.size}")
    return tuple(float(v) for v in arr)


@dataclass(frozen=True)
class SteadyGeotherm:
    """Steady conductive geotherm of a layered lithosphere over an adiabatic asthenosphere (module notes).

    Parameters
    ----------
    layer_bottoms : sequence of float
        Bottom depths (m below the rock surface, > 0, strictly increasing) of
        every layer but the last, which reaches ``lithosphere_thickness``.
        Layers that start at or below ``lithosphere_thickness`` are the
        asthenosphere's and are not used.
    conductivity : sequence of float
        Thermal conductivity of each layer (W/m/K, > 0), one more than ``layer_bottoms``.
    heat_production : sequence of float
        Heat production of each layer (W/m^3, >= 0).
    lithosphere_thickness : float
        Depth ``L`` of the base of the thermal lithosphere (m, > 0).
    surface_temperature : float
        ``T0`` at the rock surface (K, > 0).
    asthenosphere_temperature : float
        ``T_a`` at ``L`` (K, above ``surface_temperature``); 1300-1350 degC is typical.
    adiabatic_gradient : float, optional
        ``gamma`` of the asthenosphere below ``L`` (K/m, >= 0), default
        :data:`ADIABATIC_GRADIENT` (0.4 K/km).
    exponential : ExponentialHeatProduction, optional
        Heat production decaying with depth in place of the layers' down to
        its ``bottom`` (default None: the layers' own everywhere).

    Attributes
    ----------
    surface_heat_flow : float
        ``q_s`` (W/m^2, positive up).
    mantle_heat_flow : float
        ``q_m``, the heat flow at ``L`` from above (W/m^2, positive up).

    Raises
    ------
    ValueError
        For a value that is not finite or out of range (each message names
        the parameter), and for heat production so large that ``q_m < 0``.
    """

    layer_bottoms: Sequence[float]
    conductivity: Sequence[float]
    heat_production: Sequence[float]
    lithosphere_thickness: float
    surface_temperature: float
    asthenosphere_temperature: float
    adiabatic_gradient: float = ADIABATIC_GRADIENT
    exponential: ExponentialHeatProduction | None = None
    surface_heat_flow: float = field(init=False, compare=False)
    mantle_heat_flow: float = field(init=False, compare=False)
    _tops: np.ndarray = field(init=False, repr=False, compare=False)
    _k: np.ndarray = field(init=False, repr=False, compare=False)
    _h: np.ndarray = field(init=False, repr=False, compare=False)
    _e: np.ndarray = field(init=False, repr=False, compare=False)
    _t_top: np.ndarray = field(init=False, repr=False, compare=False)
    _p_top: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        bottoms = np.atleast_1d(check_finite("layer_bottoms", self.layer_bottoms, "m")).ravel()
        if np.any(bottoms <= 0):
            raise ValueError(f"layer_bottoms must be > 0 m (depths below the rock surface), got {bottoms.tolist()}")
        if np.any(np.diff(bottoms) <= 0):
            raise ValueError(f"layer_bottoms must be strictly increasing (m), got {bottoms.tolist()}")
        n = bottoms.size + 1
        k = _values("conductivity", self.conductivity, n, "W/m/K", allow_zero=False)
        h = _values("heat_production", self.heat_production, n, "W/m^3", allow_zero=True)
        L = float(check_positive("lithosphere_thickness", self.lithosphere_thickness, "m"))
        t0 = float(check_positive("surface_temperature", self.surface_temperature, "K"))
        ta = float(check_finite("asthenosphere_temperature", self.asthenosphere_temperature, "K"))
        if not ta > t0:
            raise ValueError(f"asthenosphere_temperature must be above surface_temperature ({t0!r} K), "
                             f"got {self.asthenosphere_temperature!r} K")
        gamma = float(check_positive("adiabatic_gradient", self.adiabatic_gradient, "K/m", allow_zero=True))
        exp = self.exponential
        if exp is not None and not isinstance(exp, ExponentialHeatProduction):
            raise TypeError(f"exponential must be an ExponentialHeatProduction or None, got {type(exp).__name__}")
        for name, value in (("layer_bottoms", tuple(float(b) for b in bottoms)), ("conductivity", k),
                            ("heat_production", h), ("lithosphere_thickness", L), ("surface_temperature", t0),
                            ("asthenosphere_temperature", ta), ("adiabatic_gradient", gamma)):
            object.__setattr__(self, name, value)
        self._pieces(bottoms, np.array(k), np.array(h), L, t0, ta, exp)

    def _pieces(self, bottoms, k, h, L, t0, ta, exp) -> None:
        """Split ``[0, L]`` where a property changes; integrate ``P`` and ``T`` piece by piece."""
        cuts = [b for b in bottoms if b < L]
        if exp is not None and exp.bottom < L:
            cuts.append(exp.bottom)
        tops = np.unique(np.array([0.0, *cuts]))
        bottom = np.append(tops[1:], L)
        layer = np.searchsorted(bottoms, tops, side="right")       # the layer each piece lies in
        in_exp = np.zeros(tops.size) if exp is None else (tops < exp.bottom).astype(float)
        kp = k[layer]
        hp = np.where(in_exp > 0, 0.0, h[layer])
        h0, hr = (0.0, 1.0) if exp is None else (exp.surface_value, exp.length_scale)
        d = bottom - tops
        decay = np.exp(-tops / hr)
        # production within each piece and the part of int P/k that does not depend on q_s
        prod = hp * d + in_exp * h0 * hr * decay * -np.expm1(-d / hr)
        p_top = np.concatenate([[0.0], np.cumsum(prod)[:-1]])
        own = (p_top * d + hp * d**2 / 2 + in_exp * h0 * hr * decay * (d + hr * np.expm1(-d / hr))) / kp
        qs = (ta - t0 + own.sum()) / np.sum(d / kp)
        t_top = t0 + np.concatenate([[0.0], np.cumsum((qs * d) / kp - own)[:-1]])
        qm = qs - (p_top[-1] + prod[-1])
        if qm < 0:
            raise ValueError(f"heat_production is more than the lithosphere carries with asthenosphere_temperature "
                             f"at lithosphere_thickness: the mantle heat flow would be {qm:.6g} W/m^2 < 0 (a "
                             "temperature maximum above asthenosphere_temperature inside the lithosphere); lower "
                             "the heat production or raise asthenosphere_temperature")
        for name, value in (("surface_heat_flow", float(qs)), ("mantle_heat_flow", float(qm)), ("_tops", tops),
                            ("_k", kp), ("_h", hp), ("_e", in_exp * h0), ("_t_top", t_top), ("_p_top", p_top)):
            object.__setattr__(self, name, value)

    def _depths(self, depth) -> np.ndarray:
        z = check_finite("depth", depth, "m")
        if np.any(z < 0):
            raise ValueError(f"depth must be >= 0 m below the rock surface, got min {float(np.min(z))!r}")
        return z

    def _local(self, z):
        """Piece index, depth into the piece and the decay factor at its top, at depths ``z`` <= L."""
        i = np.clip(np.searchsorted(self._tops, z, side="right") - 1, 0, self._tops.size - 1)
        hr = 1.0 if self.exponential is None else self.exponential.length_scale
        return i, z - self._tops[i], np.exp(-self._tops[i] / hr), hr

    def temperature(self, depth) -> np.ndarray:
        """Temperature (K) at ``depth`` below the rock surface (m, >= 0, any shape).

        The conductive solution down to ``lithosphere_thickness``, the adiabat below.
        """
        z = self._depths(depth)
        L = self.lithosphere_thickness
        i, d, decay, hr = self._local(np.minimum(z, L))
        lith = self._t_top[i] + ((self.surface_heat_flow - self._p_top[i]) * d - self._h[i] * d**2 / 2
                                 - self._e[i] * hr * decay * (d + hr * np.expm1(-d / hr))) / self._k[i]
        return np.where(z <= L, lith, self.asthenosphere_temperature + self.adiabatic_gradient * (z - L))

    def heat_flow(self, depth) -> np.ndarray:
        """Upward conductive heat flow ``k dT/dz`` (W/m^2) at ``depth`` in the lithosphere (0 to ``L`` m).

        At an interface, where it is continuous, the value of the layer below.
        """
        z = self._depths(depth)
        if np.any(z > self.lithosphere_thickness):
            raise ValueError(f"depth must be <= lithosphere_thickness ({self.lithosphere_thickness!r} m) for "
                             f"the conductive heat flow, got max {float(np.max(z))!r}")
        i, d, decay, hr = self._local(z)
        produced = self._h[i] * d - self._e[i] * hr * decay * np.expm1(-d / hr)
        return self.surface_heat_flow - self._p_top[i] - produced

    def heat_production_at(self, depth) -> np.ndarray:
        """Heat production (W/m^3) at ``depth`` in the lithosphere (0 to ``L`` m), the layer below at an interface."""
        z = np.minimum(self._depths(depth), self.lithosphere_thickness)
        i, d, decay, hr = self._local(z)
        return self._h[i] + self._e[i] * decay * np.exp(-d / hr)


__all__ = ["ADIABATIC_GRADIENT", "ExponentialHeatProduction", "SteadyGeotherm"]
