"""Apatite fission-track ages and mean track lengths: the Ketcham et al. (2007) annealing model.

Annealing of the reference apatite (the "simultaneous fit" fanning-curvilinear
model of Ketcham, Carter, Donelick, Barbarand & Hurford 2007, Am. Mineral. 92,
799-810):

    ((1 - r_mr) / r_mr)^alpha = C0 + C1 (ln t - C2) / (ln(1/T) - C3),

t in s, T in K, with C0 = 0.39528, C1 = 0.01073, C2 = -65.12969,
C3 = -7.91715, alpha = 0.04672 (their simultaneous fit; the same numbers as
Thermochron.jl's ``Ketcham2007FC``). A less resistant apatite follows
``r_lr = ((r_mr - rmr0) / (1 - rmr0))^kappa`` with ``kappa = 1.04 - rmr0``
(Ketcham et al. 2007), and ``r_lr = 0`` where ``r_mr <= rmr0``. Reduced
lengths become reduced track densities by Ketcham et al. (2000) eqs. 7a/7b:
``rho = 1.6 r - 0.6`` for ``r >= 0.765``, ``9.205 r^2 - 9.157 r + 2.269`` for
``0.5274 <= r < 0.765`` (the quadratic's root) and 0 below.

A path is a sequence of isothermal intervals, each at the mean of the
temperatures at its ends; one track population is born in each interval. The
lengths of all populations are found in one backward pass with the
equivalent-time principle: the population born in interval k is annealed
first at the temperature of the youngest interval, the equivalent time then
carried to each older interval (Ketcham's scheme in HeFTy / AFTSolve and in
Thermochron.jl's ``modelage``). It takes the intervals in reverse order, which
is what makes it O(nsteps) per path; for monotonic histories the order changes
the reduced length by a few 1e-4.

* age (Myr) = the integral of ``rho`` over birth time (the sum over
  populations below) divided by the reduced density of the age standard. By default (``convention="durango"``) that is
  the field's calibration, 0.893: the Durango standard's spontaneous over
  induced mean length, 14.47 / 16.21 um, taken as its density reduction
  (Ketcham et al. 2000's AFTSolve, HeFTy, pyFTracks' ``calculate_age``, which
  divide by ``std_length_reduction = 0.893``); ``convention="raw"`` divides by
  1 (the raw sum, as Thermochron.jl's ``modelage``);
* mean track length (um) = ``l0 int(rho r) / int(rho)`` over birth time
  (populations weighted by the tracks born in them, ``dt_k``, times their
  observation probability, taken equal to their reduced density), the
  c-axis-projected length for ``l0 = 16.38`` um.

The population born in an interval is the one born at its start, annealed over
the rest of the path exactly (Ketcham's scheme), so the sum over populations is
a quadrature in birth time: the trapezoid rule by default (second order; AFTSolve
and pyFTracks average the lengths of adjacent populations, after Willett 1992),
the left sum of Thermochron.jl's ``modelage`` by name (first order in the
interval). Paths are subdivided internally, linear in time between their
points: into pieces of at most ``max_temperature_step`` (2 K, chosen from the
convergence study in benchmarks/README.md, issue 23, where the trapezoid
converges and the left sum does not), of at most ``max_time_growth`` (0.1)
times their time before the present, since lengths depend on the logarithm of
the annealing time (so that an isothermal path given by its two ends converges
too),
and of at most twice the next younger piece (a long hot interval before a
cooling one ramps up instead of taking half the cooled population's density
over its whole length). The youngest piece, 1e-4 of the path, takes its
start's density, so that a path hot to the end keeps no tracks.

Conventions: temperature in **kelvin**, time in Myr; ages in Myr before the
last time of the path, lengths in um.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from litholab.parallel import DEFAULT, ParallelPolicy

from ._paths import SECONDS_PER_MYR, check_paths, check_temperature_step

#: Ketcham et al. (2007) simultaneous-fit fanning-curvilinear coefficients.
KETCHAM_2007 = {"C0": 0.39528, "C1": 0.01073, "C2": -65.12969, "C3": -7.91715, "alpha": 0.04672}
#: Initial (unannealed) c-axis-projected track length (um), Thermochron.jl's default for this model.
INITIAL_LENGTH_UM = 16.38
#: Default rmr0: Ketcham et al. (1999)'s value for the most resistant end of their Dpar relation
#: (Dpar <= 1.75 um), a Durango-like apatite.
DEFAULT_RMR0 = 0.84
#: Reduced density of the age standard used by AFTSolve / HeFTy and pyFTracks (Durango): its spontaneous
#: over induced mean track length, 14.47 / 16.21 um (Ketcham et al. 2000; Ketcham 2005), taken equal to its
#: density reduction.
HEFTY_STANDARD_DENSITY = 0.893
#: Age conventions by name: the reduced density of the age standard that model ages are divided by.
#: ``"durango"`` (default) is the field's calibration (AFTSolve, HeFTy, pyFTracks); ``"raw"`` is the sum
#: of the populations' reduced densities times their durations (Thermochron.jl's ``modelage``).
AGE_CONVENTIONS = {"durango": HEFTY_STANDARD_DENSITY, "raw": 1.0}
#: Default age convention.
DEFAULT_CONVENTION = "durango"
#: Default largest temperature change (K) of one annealing interval (the path is subdivided below it).
DEFAULT_MAX_TEMPERATURE_STEP = 2.0
#: Default largest ratio of an interval's duration to its time before the present (a geometric grading).
DEFAULT_TIME_GROWTH = 0.1
#: Shortest piece of the geometric grading, as a fraction of the path's duration.
MIN_PIECE_FRACTION = 1e-4
#: Largest ratio of a piece to the next younger one (with the grading): where the path's intervals change
#: length abruptly, as at the end of a long hot interval, the pieces ramp up instead of jumping.
PIECE_RATIO = 2.0


def rmr0_from_dpar(dpar):
    """rmr0 from the etch-pit width Dpar (um): Ketcham et al. (1999), ``1 - exp(0.647 (Dpar - 1.75) - 1.834)``.

    Clipped to [0, 0.84] as AFTSolve / tc1d's ``ketch.c`` do (0.84 for Dpar <= 1.75 um, 0 for Dpar >= 4.58 um).

    Examples
    --------
    >>> round(float(rmr0_from_dpar(2.16)), 4)
    0.7917
    """
    d = np.asarray(dpar, dtype=float)
    if not np.all(np.isfinite(d)) or not np.all(d > 0):
        raise ValueError(f"dpar must be > 0 (um), got {dpar!r}")
    r = np.where(d <= 1.75, 0.84, np.where(d >= 4.58, 0.0, 1.0 - np.exp(0.647 * (d - 1.75) - 1.834)))
    return float(r) if r.ndim == 0 else r


@njit(cache=True, error_model="numpy")
def reduced_density(r):
    """Reduced track density from reduced length (Ketcham et al. 2000, eqs. 7a/7b), scalar (numba)."""
    if r >= 1.0:
        return 1.0
    if r >= 0.765:
        return 1.6 * r - 0.6
    if r >= 0.5274435106696789:
        return 9.205 * r * r - 9.157 * r + 2.269
    return 0.0


@njit(cache=True, error_model="numpy")
def reduced_length(t_seconds, temperature, c0, c1, c2, c3, alpha):
    """Reduced length r_mr of the reference apatite after ``t_seconds`` at ``temperature`` (K), scalar (numba)."""
    g = c0 + c1 * (np.log(t_seconds) - c2) / (np.log(1.0 / temperature) - c3)
    if g <= 0.0:
        return 1.0
    return 1.0 / (g ** (1.0 / alpha) + 1.0)


@njit(cache=True, error_model="numpy")
def _one_path(time, temperature, p, tp, c0, c1, c2, c3, alpha, rmr0, kappa, smyr, max_step, growth, min_fraction,
              trapezoid, out):
    nint = temperature.shape[1] - 1
    age = 0.0
    wsum = 0.0
    rwsum = 0.0
    teq = 0.0
    x_next = 0.0
    first = True
    # weight of the younger bound in the quadrature over birth time: 1/2 trapezoid, 0 the left sum
    w = 0.5 if trapezoid else 0.0
    rho_next = 0.0
    rlr_next = 0.0
    t_end = time[tp, nint]
    h_min = (t_end - time[tp, 0]) * min_fraction
    h_prev = np.inf
    graded = growth < np.inf
    for k in range(nint - 1, -1, -1):
        t_start = time[tp, k]
        t_stop = time[tp, k + 1]
        dt_myr = t_stop - t_start
        t0 = temperature[p, k]
        dtemp = temperature[p, k + 1] - t0
        # the path is linear in time between its points: pieces of at most max_step kelvin and of at most
        # `growth` times their time before the present (a geometric grading toward it: the annealing
        # model's lengths depend on the logarithm of the annealing time), down to h_min
        h_temp = dt_myr
        if abs(dtemp) > max_step:
            h_temp = dt_myr / np.ceil(abs(dtemp) / max_step)
        pos = t_stop
        while pos > t_start:
            h = min(h_temp, max(growth * (t_end - pos), h_min), PIECE_RATIO * h_prev)
            if h >= pos - t_start:
                h = pos - t_start
                tm = t0 + 0.5 * dtemp if h == dt_myr else t0 + dtemp * (0.5 * h / dt_myr)
                pos = t_start
            else:
                tm = t0 + dtemp * ((pos - 0.5 * h - t_start) / dt_myr)
                pos -= h
            if graded:
                h_prev = h
            dt = h * smyr
            x = np.log(1.0 / tm) - c3
            youngest = first
            if first:
                teq = dt
                first = False
            else:
                # equivalent time: the older population's annealing carried to this piece's temperature
                teq = np.exp(c2 + (np.log(teq) - c2) * x / x_next) + dt
            x_next = x
            g = c0 + c1 * (np.log(teq) - c2) / x
            rmr = 1.0 if g <= 0.0 else 1.0 / (g ** (1.0 / alpha) + 1.0)
            rlr = ((rmr - rmr0) / (1.0 - rmr0)) ** kappa if rmr > rmr0 else 0.0
            rho = reduced_density(rlr)
            if youngest:
                # the youngest piece (graded down to 1e-4 of the path) takes its start's value: a path hot
                # until the end keeps no tracks
                rho_next = rho
                rlr_next = rlr
            # rlr is the length of the tracks born at the start of this piece; tracks born in it are as
            # many as its duration, observed in proportion to rho
            rho_w = (1.0 - w) * rho + w * rho_next
            age += rho_w * h
            wsum += rho_w * h
            rwsum += ((1.0 - w) * rho * rlr + w * rho_next * rlr_next) * h
            rho_next = rho
            rlr_next = rlr
    out[p, 0] = age
    out[p, 1] = rwsum / wsum if wsum > 0.0 else np.nan


@njit(cache=True, parallel=True, error_model="numpy")
def _aft_parallel(time, temperature, c0, c1, c2, c3, alpha, rmr0, kappa, smyr, max_step, growth, min_fraction,
                  trapezoid, out):
    shared = time.shape[0] == 1
    for p in prange(temperature.shape[0]):
        tp = np.int64(0) if shared else np.int64(p)
        _one_path(time, temperature, p, tp, c0, c1, c2, c3, alpha, rmr0, kappa, smyr, max_step, growth, min_fraction,
                  trapezoid, out)


@njit(cache=True, error_model="numpy")
def _aft_serial(time, temperature, c0, c1, c2, c3, alpha, rmr0, kappa, smyr, max_step, growth, min_fraction,
                trapezoid, out):
    shared = time.shape[0] == 1
    for p in range(temperature.shape[0]):
        tp = np.int64(0) if shared else np.int64(p)
        _one_path(time, temperature, p, tp, c0, c1, c2, c3, alpha, rmr0, kappa, smyr, max_step, growth, min_fraction,
                  trapezoid, out)


def _checked_options(rmr0, kappa, initial_length, convention, standard_density, max_temperature_step,
                     max_time_growth, quadrature) -> tuple:
    """:func:`aft_ages`' options checked: ``(rmr0, kappa, standard density, temperature step, time growth,
    smallest piece as a fraction of the path)``; a ValueError names the option that is out of range."""
    rmr0 = float(rmr0)
    if not 0.0 <= rmr0 < 1.0:
        raise ValueError(f"rmr0 must be in [0, 1), got {rmr0!r}")
    kappa = 1.04 - rmr0 if kappa is None else float(kappa)
    if not kappa > 0:
        raise ValueError(f"kappa must be > 0, got {kappa!r}")
    if not (np.isfinite(initial_length) and initial_length > 0):
        raise ValueError(f"initial_length must be > 0 (um), got {initial_length!r}")
    if standard_density is None:
        if not isinstance(convention, str) or convention not in AGE_CONVENTIONS:
            raise ValueError(f"convention must be one of {', '.join(repr(c) for c in AGE_CONVENTIONS)}, "
                             f"got {convention!r}")
        standard_density = AGE_CONVENTIONS[convention]
    try:
        standard_density = float(standard_density)
    except (TypeError, ValueError):
        raise ValueError(f"standard_density must be a number in (0, 1], got {standard_density!r}") from None
    if not 0.0 < standard_density <= 1.0:
        raise ValueError(f"standard_density must be in (0, 1], got {standard_density!r}")
    max_step = check_temperature_step(max_temperature_step)
    try:
        growth = float(max_time_growth)
    except (TypeError, ValueError):
        raise ValueError(f"max_time_growth must be a number > 0 or inf, got {max_time_growth!r}") from None
    if not growth > 0:
        raise ValueError(f"max_time_growth must be > 0 or inf, got {max_time_growth!r}")
    min_fraction = MIN_PIECE_FRACTION if np.isfinite(growth) else 1.0
    if quadrature not in ("trapezoid", "left"):
        raise ValueError(f"quadrature must be 'trapezoid' or 'left', got {quadrature!r}")
    return rmr0, kappa, standard_density, max_step, growth, min_fraction


def aft_ages(time, temperature, *, rmr0: float = DEFAULT_RMR0, kappa: float | None = None,
             initial_length: float = INITIAL_LENGTH_UM, convention: str = DEFAULT_CONVENTION,
             standard_density: float | None = None, max_temperature_step: float = DEFAULT_MAX_TEMPERATURE_STEP,
             max_time_growth: float = DEFAULT_TIME_GROWTH, quadrature: str = "trapezoid",
             parallel: ParallelPolicy | None = None):
    """Apatite fission-track ages (Myr) and mean track lengths (um) of a batch of T-t paths.

    Parameters
    ----------
    time : array_like, shape (nsteps,) or (npaths, nsteps)
        Model time (Myr), strictly increasing; ages are those at the last time.
    temperature : array_like, shape (nsteps,) or (npaths, nsteps)
        Temperature (**K**) at each time.
    rmr0 : float
        Reduced length of the reference apatite at which the modelled apatite's
        tracks vanish, in [0, 1) (kinetic parameter; :func:`rmr0_from_dpar`).
    kappa : float, optional
        Exponent of the rmr0 conversion (default ``1.04 - rmr0``, Ketcham et al. 2007).
    initial_length : float
        Unannealed track length l0 (um).
    convention : str
        Age calibration by name (:data:`AGE_CONVENTIONS`): ``"durango"`` (the
        field's: ages divided by the Durango standard's reduced density 0.893,
        as AFTSolve, HeFTy and pyFTracks) or ``"raw"`` (divided by 1).
    standard_density : float, optional
        Reduced density of the age standard, in (0, 1]; given, it replaces the
        convention's value.
    max_temperature_step : float
        Largest temperature change (K) of one isothermal interval: an interval
        of the path whose temperature changes by more is split into equal
        sub-intervals (one track population each), the path taken linear in
        time between its points (``inf``: never split).
    max_time_growth : float
        Largest ratio of an interval's duration to its time before the present
        (the last time): intervals are also split so that they grow
        geometrically away from the present, down to 1e-4 of the path's
        duration, since the annealing model's lengths depend on the logarithm
        of the annealing time (``inf``: never split by time).
    quadrature : str
        The sum over track populations in birth time: ``"trapezoid"`` (default;
        the mean of the populations born at an interval's two ends, as AFTSolve
        and pyFTracks average adjacent lengths after Willett 1992; second order)
        or ``"left"`` (the population born at an interval's start for all of it,
        as Thermochron.jl's ``modelage``; first order in the interval).
    parallel : ParallelPolicy, optional
        When the loop over paths runs on numba's threads.

    Returns
    -------
    ages : ndarray, shape (npaths,)
        Fission-track ages (Myr).
    mean_length : ndarray, shape (npaths,)
        Mean track lengths (um); NaN where every track is annealed.

    Examples
    --------
    A cold apatite keeps its tracks: age close to the duration, long tracks.

    >>> age, mtl = aft_ages(np.linspace(0.0, 100.0, 101), np.full(101, 283.15), convention="raw")
    >>> round(float(age[0]), 1), round(float(mtl[0]), 2)
    (89.7, 15.33)

    The field's convention (the default) divides by the Durango standard's 0.893:

    >>> round(float(aft_ages(np.linspace(0.0, 100.0, 101), np.full(101, 283.15))[0][0]), 1)
    100.5
    """
    t, temp = check_paths(time, temperature)
    rmr0, kappa, standard_density, max_step, growth, min_fraction = _checked_options(
        rmr0, kappa, initial_length, convention, standard_density, max_temperature_step, max_time_growth,
        quadrature)
    c = KETCHAM_2007
    out = np.empty((temp.shape[0], 2))
    kernel = _aft_parallel if (parallel or DEFAULT).pays(temp.size, "nodes") else _aft_serial
    kernel(t, temp, c["C0"], c["C1"], c["C2"], c["C3"], c["alpha"], rmr0, kappa, SECONDS_PER_MYR, max_step,
           growth, min_fraction, quadrature == "trapezoid", out)
    return out[:, 0] / standard_density, out[:, 1] * initial_length


__all__ = ["AGE_CONVENTIONS", "DEFAULT_CONVENTION", "DEFAULT_MAX_TEMPERATURE_STEP", "DEFAULT_RMR0",
           "HEFTY_STANDARD_DENSITY", "INITIAL_LENGTH_UM", "KETCHAM_2007", "aft_ages",
           "reduced_density", "reduced_length", "rmr0_from_dpar"]
