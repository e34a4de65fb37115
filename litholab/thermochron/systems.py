"""Thermochronometers by name: the ``thermochronometer`` registry family.

Built-in members (``litholab.registry.names("thermochronometer")``):

========  =========================================  ==========================================
name      system                                     kinetics
========  =========================================  ==========================================
``ahe``   apatite (U-Th)/He, sphere, a = 60 um       Farley (2000): Ea = 138 kJ/mol, D0 = 50 cm^2/s
``zhe``   zircon (U-Th)/He, sphere, a = 60 um        Reiners et al. (2004): Ea = 169 kJ/mol,
                                                     D0 = 0.46 cm^2/s
``mar``   muscovite 40Ar/39Ar, cylinder, a = 100 um  Harrison et al. (2009), 10 kbar:
                                                     Ea = 63 kcal/mol, D0 = 2.3 cm^2/s
``aft``   apatite fission track                      Ketcham et al. (2007), rmr0 = 0.84; ages
                                                     calibrated to the Durango standard (0.893)
========  =========================================  ==========================================

Every member has ``ages(time, temperature, **options)`` over a batch of paths
(temperature in **kelvin**, time in Myr, ages in Myr before the last time; paths
are subdivided to a temperature step each method needs, the path taken linear in
time between its points: 1 K for the diffusion systems, 2 K for ``aft``) and
``field_name``, the Landlab-style name of its age field (``apatite_he__age``).
Diffusion systems also have ``closure_temperature(cooling_rate)`` (Dodson 1973,
K, cooling rate in K/Myr).

>>> from litholab.registry import names
>>> names("thermochronometer")
('ahe', 'zhe', 'mar', 'aft')
>>> round(closure_temperature("zhe", 10.0) - 273.15, 1)
182.9
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from litholab.parallel import ParallelPolicy
from litholab.registry import check_name, get, names, register

from ._paths import check_positive
from .diffusion import (
    DEFAULT_FOURIER_LIMIT,
    DEFAULT_GRADING,
    DEFAULT_MAX_TEMPERATURE_STEP,
    DEFAULT_NODES,
    check_geometry,
    diffusion_ages,
)
from .dodson import closure_temperature as dodson_closure_temperature
from .fission_track import AGE_CONVENTIONS, DEFAULT_CONVENTION, DEFAULT_RMR0, INITIAL_LENGTH_UM, aft_ages

#: One calorie (J).
CALORIE = 4.184


@dataclass(frozen=True)
class DiffusionSystem:
    """A production-diffusion thermochronometer (noble-gas ingrowth and loss from a grain).

    Parameters
    ----------
    name : str
        Registry name (``"ahe"``).
    label : str
        Human-readable name.
    activation_energy : float
        ``Ea`` (J/mol).
    diffusivity : float
        ``D0`` (m^2/s).
    radius : float
        Default grain radius (m).
    geometry : str
        ``"sphere"``, ``"cylinder"`` or ``"plane"``.
    field_name : str
        Name of the age field (Myr) in Landlab grids and NetCDF files.
    source : str
        Where the kinetics come from.
    mineral : str, optional
        ``"apatite"`` or ``"zircon"`` for a (U-Th)/He system: its alpha
        stopping distances (:mod:`~litholab.thermochron.alpha_ejection`), so
        that a grain's predicted raw (uncorrected) age can be given; None
        for other systems.
    """

    name: str
    label: str
    activation_energy: float
    diffusivity: float
    radius: float
    geometry: str
    field_name: str
    source: str
    mineral: str | None = None

    @property
    def raw_field_name(self) -> str | None:
        """Name of the predicted raw-age field (Myr, Ft times the age) of a (U-Th)/He system; None for others."""
        return None if self.mineral is None else self.field_name.replace("__age", "__raw_age")

    def __post_init__(self):
        check_positive(self.activation_energy, "activation_energy", "J/mol")
        check_positive(self.diffusivity, "diffusivity", "m^2/s")
        check_positive(self.radius, "radius", "m")
        check_geometry(self.geometry)

    def with_radius(self, radius: float) -> DiffusionSystem:
        """A copy with grain radius ``radius`` (m)."""
        return replace(self, radius=check_positive(radius, "radius", "m"))

    def ages(self, time, temperature, *, radius: float | None = None, nodes: int = DEFAULT_NODES,
             theta: float = 0.5, fourier_limit: float = DEFAULT_FOURIER_LIMIT,
             max_temperature_step: float = DEFAULT_MAX_TEMPERATURE_STEP, grading: float = DEFAULT_GRADING,
             parallel: ParallelPolicy | None = None) -> np.ndarray:
        """Bulk ages (Myr) of a batch of paths; see :func:`~litholab.thermochron.diffusion.diffusion_ages`.

        Parameters
        ----------
        time : array_like, shape (nsteps,) or (npaths, nsteps)
            Model time (Myr), strictly increasing.
        temperature : array_like, shape (nsteps,) or (npaths, nsteps)
            Temperature (**K**).
        radius : float, optional
            Grain radius (m); default the system's.
        nodes, theta, fourier_limit, max_temperature_step, grading, parallel
            Radial finite volumes, time implicitness, stiff-step limit, largest
            temperature change of one time step (K; longer steps are subdivided),
            radial grading exponent (1: uniform cells), thread policy.
        """
        return diffusion_ages(time, temperature, activation_energy=self.activation_energy,
                              diffusivity=self.diffusivity, radius=self.radius if radius is None else radius,
                              geometry=self.geometry, nodes=nodes, theta=theta, fourier_limit=fourier_limit,
                              max_temperature_step=max_temperature_step, grading=grading, parallel=parallel)

    def closure_temperature(self, cooling_rate, *, radius: float | None = None):
        """Dodson (1973) closure temperature (K) at ``cooling_rate`` (K/Myr) for this system's geometry."""
        return dodson_closure_temperature(self.activation_energy, self.diffusivity,
                                          self.radius if radius is None else radius, cooling_rate, self.geometry)


@dataclass(frozen=True)
class FissionTrackSystem:
    """Apatite fission track with the Ketcham et al. (2007) annealing model.

    Parameters
    ----------
    name, label, field_name, source : str
        As for :class:`DiffusionSystem`.
    rmr0 : float
        Kinetic parameter of the apatite (see :func:`~litholab.thermochron.fission_track.aft_ages`).
    initial_length : float
        l0 (um).
    convention : str
        Age calibration (:data:`~litholab.thermochron.fission_track.AGE_CONVENTIONS`): ``"durango"``, the
        field's (ages divided by the Durango standard's reduced density 0.893, as AFTSolve, HeFTy and
        pyFTracks), or ``"raw"``.
    length_field_name : str
        Name of the mean-track-length field (um).
    """

    name: str
    label: str
    rmr0: float
    initial_length: float
    convention: str
    field_name: str
    length_field_name: str
    source: str

    def __post_init__(self):
        if self.convention not in AGE_CONVENTIONS:
            raise ValueError(f"convention must be one of {', '.join(repr(c) for c in AGE_CONVENTIONS)}, "
                             f"got {self.convention!r}")

    def ages_and_lengths(self, time, temperature, *, rmr0: float | None = None, initial_length: float | None = None,
                         convention: str | None = None, **options):
        """``(ages in Myr, mean track lengths in um)`` of a batch of paths (temperature in **K**, time in Myr).

        Parameters
        ----------
        time : array_like, shape (nsteps,) or (npaths, nsteps)
            Model time (Myr), strictly increasing.
        temperature : array_like, shape (nsteps,) or (npaths, nsteps)
            Temperature (**K**).
        rmr0, initial_length, convention : optional
            Default the system's.
        **options
            Every other option of :func:`~litholab.thermochron.fission_track.aft_ages` (``kappa``,
            ``standard_density``, ``max_temperature_step``, ``parallel``).
        """
        return aft_ages(time, temperature, rmr0=self.rmr0 if rmr0 is None else rmr0,
                        initial_length=self.initial_length if initial_length is None else initial_length,
                        convention=self.convention if convention is None else convention, **options)

    def ages(self, time, temperature, **options) -> np.ndarray:
        """Fission-track ages (Myr) of a batch of paths; options as :meth:`ages_and_lengths`."""
        return self.ages_and_lengths(time, temperature, **options)[0]


AHE = DiffusionSystem("ahe", "apatite (U-Th)/He", 138.0e3, 50.0e-4, 60.0e-6, "sphere", "apatite_he__age",
                      "Farley (2000), JGR 105, 2903: Ea = 138 kJ/mol, D0 = 50 cm^2/s", mineral="apatite")
ZHE = DiffusionSystem("zhe", "zircon (U-Th)/He", 169.0e3, 0.46e-4, 60.0e-6, "sphere", "zircon_he__age",
                      "Reiners et al. (2004), GCA 68, 1857: Ea = 169 kJ/mol, D0 = 0.46 cm^2/s", mineral="zircon")
MAR = DiffusionSystem("mar", "muscovite 40Ar/39Ar", 63.0e3 * CALORIE, 2.3e-4, 100.0e-6, "cylinder",
                      "muscovite_ar__age",
                      "Harrison et al. (2009), GCA 73, 1039: Ea = 63 kcal/mol, D0 = 2.3 cm^2/s at 10 kbar, cylinder")
AFT = FissionTrackSystem("aft", "apatite fission track", DEFAULT_RMR0, INITIAL_LENGTH_UM, DEFAULT_CONVENTION,
                         "apatite_ft__age",
                         "apatite_ft__mean_track_length",
                         "Ketcham et al. (2007), Am. Mineral. 92, 799: simultaneous-fit fanning-curvilinear model")
register("thermochronometer", "ahe", AHE, description="apatite (U-Th)/He, Farley (2000) diffusion in a sphere")
register("thermochronometer", "zhe", ZHE, description="zircon (U-Th)/He, Reiners et al. (2004) diffusion in a sphere")
register("thermochronometer", "mar", MAR,
         description="muscovite 40Ar/39Ar, Harrison et al. (2009) diffusion in a cylinder")
register("thermochronometer", "aft", AFT, description="apatite fission track, Ketcham et al. (2007) annealing")


def system(name: str, parameter: str = "system"):
    """The registered thermochronometer ``name`` (raises naming ``parameter`` if unknown)."""
    return get("thermochronometer", check_name("thermochronometer", name, parameter))


def ages(name: str, time, temperature, **options) -> np.ndarray:
    """Ages (Myr) of a batch of T-t paths for the system ``name``.

    Parameters
    ----------
    name : str
        A registered system (``"ahe"``, ``"zhe"``, ``"mar"``, ``"aft"``, ...).
    time : array_like, shape (nsteps,) or (npaths, nsteps)
        Model time (Myr), strictly increasing; ages are those at the last time.
    temperature : array_like, shape (nsteps,) or (npaths, nsteps)
        Temperature (**K**).
    **options
        Passed to the system's ``ages``: for diffusion systems ``radius``, ``nodes``, ``theta``,
        ``fourier_limit``, ``max_temperature_step``, ``grading``, ``parallel``; for ``aft`` every option of
        :func:`~litholab.thermochron.fission_track.aft_ages` (``rmr0``, ``kappa``, ``initial_length``,
        ``convention``, ``standard_density``, ``max_temperature_step``, ``parallel``).

    Returns
    -------
    ndarray, shape (npaths,)
        Ages (Myr).

    Examples
    --------
    >>> [round(float(ages(s, [0.0, 5.0], [283.15, 283.15])[0]), 1) for s in ("ahe", "zhe")]
    [5.0, 5.0]
    """
    return system(name).ages(time, temperature, **options)


def closure_temperature(name: str, cooling_rate, *, radius: float | None = None):
    """Dodson (1973) closure temperature (K) of the diffusion system ``name`` at ``cooling_rate`` (K/Myr)."""
    member = system(name)
    if not isinstance(member, DiffusionSystem):
        diffusion = [n for n in names("thermochronometer") if isinstance(get("thermochronometer", n), DiffusionSystem)]
        raise ValueError(f"system must be a diffusion system ({', '.join(repr(n) for n in diffusion)}) for a "
                         f"Dodson closure temperature, got {name!r}")
    return member.closure_temperature(cooling_rate, radius=radius)


__all__ = ["DiffusionSystem", "FissionTrackSystem", "ages", "closure_temperature", "system"]
