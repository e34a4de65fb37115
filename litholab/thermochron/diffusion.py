"""Production-diffusion ages in a spherical, cylindrical or planar grain, over batches of T-t paths.

The age equation (Dodson 1973; Wolf et al. 1998; the "age" form used by
Pecube): the mean age ``A(r, t)`` of the daughter atoms at radius ``r`` obeys

    dA/dt = D(T) (1/r^m) d/dr (r^m dA/dr) + 1,   A = 0 at r = a,  dA/dr = 0 at r = 0,

with ``m = 2`` in a sphere, ``1`` in a cylinder and ``0`` in a plane sheet, and
``D(T) = D0 exp(-Ea / (R T))``. The grain starts with ``A = 0`` at the first
time of the path; the bulk age is the volume-weighted mean of ``A`` -- weight
``r^2`` in a sphere, ``r`` in a cylinder, ``1`` in a plane sheet. Radioactive
decay during the path is neglected (the age equation's approximation, exact in
the limit of ages much shorter than the parent's half-life).

Discretisation: cell-centred finite volumes on ``rho = r / a`` with exact
shell volumes and face areas (so the bulk mean carries the geometry's own
weight), the cells graded toward the grain surface (faces at
``1 - (1 - i/n)^2``, :func:`radial_operator`) and the outer boundary condition
on the grain surface. A cooling grain's age profile has a boundary layer at its
surface far thinner than any cell, with the age growing as the logarithm of
the depth below it: uniform cells converge at first order only on such a
profile, the graded cells at second order, as both do on an isothermal hold
(the orders are ``verify thermochron radial_convergence``'s records and
benchmarks/README's). In time a theta scheme, Crank-Nicolson (``theta = 1/2``,
second order) by default, with ``D`` at the mean temperature of each step.
Where a step's grain-scale Fourier number ``lambda_1 D dt / a^2`` exceeds
``fourier_limit`` (the slowest mode relaxes by ``exp(-5)`` within the step) the
step is taken fully implicit: Crank-Nicolson's amplification factor tends to
-1 on stiff steps (a hot grain) and would leave undamped oscillations, while
the implicit step is L-stable and, that hot, the age profile is at its
quasi-steady state anyway. (A criterion on the cell Fourier number instead took
steps near the closure temperature implicit on coarse paths, first order in
time.)

Paths are subdivided internally, linear in time between their points, so that
no step changes temperature by more than ``max_temperature_step``, 1 K by
default: ``D`` changes by ``exp(Ea dT / (R T^2))`` over a step, so the step
bounds the change of D near the closure temperature, and a linear cooling path
given by its two end points then gives the finely sampled path's age (the
``coarse_path`` verification; figures in benchmarks/README.md). In time, a (sub-)step at
most twice the previous one (from a grain-scale Fourier number of 1e-3 at the
start of the path) and of Fourier number at most 0.2 until the profile has
relaxed (Fourier numbers summing to ``fourier_limit``) after a transient: a
long step after the start or after a change of temperature, where
Crank-Nicolson is accurate only for Fourier numbers up to about 1 (an
isothermal hold given by its two ends then gives the finely sampled hold's
age). Steps already finer, or quasi-steady, are taken as given.

Conventions: **temperature in kelvin**, time in Myr, radius in m, ``D0`` in
m^2/s, ``Ea`` in J/mol; ages in Myr before the last time of the path.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from litholab.parallel import DEFAULT, ParallelPolicy

from ._paths import GAS_CONSTANT, SECONDS_PER_MYR, check_paths, check_positive, check_temperature_step

#: Exponent ``m`` of ``r`` in the radial Laplacian and in the bulk weight, per geometry.
GEOMETRY_EXPONENT = {"sphere": 2, "cylinder": 1, "plane": 0}
#: Default number of radial finite volumes.
DEFAULT_NODES = 40
#: Default grain-scale Fourier number ``lambda_1 D dt / a^2`` above which a Crank-Nicolson step is taken implicit.
DEFAULT_FOURIER_LIMIT = 5.0
#: Largest ratio of a sub-step to the previous one while the age profile is not quasi-steady.
STEP_GROWTH = 2.0
#: Largest grain-scale Fourier number of a sub-step while the profile relaxes after a transient.
RAMP_FOURIER = 0.2
#: Grain-scale Fourier number of the first sub-step of a path, times STEP_GROWTH.
START_FOURIER = 1e-3
#: Default exponent of the radial grading toward the grain surface (1: uniform cells).
DEFAULT_GRADING = 2.0
#: Slowest decay rate ``lambda_1`` of the age equation, in units of ``D / a^2``: ``pi^2`` (sphere), the first
#: zero of J0 squared (cylinder), ``(pi / 2)^2`` (plane sheet).
SLOWEST_MODE = {"sphere": np.pi**2, "cylinder": 2.404825557695773**2, "plane": (np.pi / 2.0) ** 2}
#: Default largest temperature change (K) of one time step (the path is subdivided below it).
DEFAULT_MAX_TEMPERATURE_STEP = 1.0


def check_geometry(geometry: str, parameter: str = "geometry") -> int:
    """Return the exponent ``m`` of ``geometry`` (``"sphere"``, ``"cylinder"``, ``"plane"``)."""
    if not isinstance(geometry, str) or geometry not in GEOMETRY_EXPONENT:
        raise ValueError(f"{parameter} must be one of {', '.join(repr(g) for g in GEOMETRY_EXPONENT)}, "
                         f"got {geometry!r}")
    return GEOMETRY_EXPONENT[geometry]


def radial_operator(nodes: int, geometry: str = "sphere", grading: float = DEFAULT_GRADING):
    """Finite-volume radial Laplacian on ``rho = r / a`` in [0, 1], graded toward the grain surface.

    Faces at ``rho_i = 1 - (1 - i / nodes)^grading`` (``grading = 1``: uniform
    cells); ``(L A)_i = lower_i (A_{i-1} - A_i) + upper_i (A_{i+1} - A_i)``
    with fluxes between cell centres and ``A = 0`` on the grain surface, the
    last centre's distance from it. The grading makes the cells near the
    surface finer, where a cooling grain's age profile has its boundary layer:
    its thickness, ``sqrt(D t)`` at the temperature the grain last passed
    through, is far below a uniform cell, and the profile below it grows with
    the logarithm of the depth, a profile that uniform cells integrate to first
    order only; graded cells restore second order (benchmarks/README.md, issue 23).

    Parameters
    ----------
    nodes : int
        Number of finite volumes (>= 2).
    geometry : str
        ``"sphere"``, ``"cylinder"`` or ``"plane"``.
    grading : float
        Exponent of the face mapping, >= 1.

    Returns
    -------
    centre, lower, upper, volume : ndarray, shape (nodes,)
        Cell centres (dimensionless radius), coupling coefficients (1/rho^2)
        and the exact shell volumes ``(rho_out^(m+1) - rho_in^(m+1)) / (m+1)``.

    Examples
    --------
    >>> c, lo, up, vol = radial_operator(4, "cylinder")
    >>> float(vol.sum())   # integral of rho d rho on [0, 1]
    0.5
    """
    if not isinstance(nodes, (int, np.integer)) or isinstance(nodes, bool) or nodes < 2:
        raise ValueError(f"nodes must be an integer >= 2, got {nodes!r}")
    m = check_geometry(geometry)
    q = float(grading)
    if not (np.isfinite(q) and q >= 1.0):
        raise ValueError(f"grading must be >= 1 (1: uniform cells), got {grading!r}")
    xi = np.arange(nodes + 1) / nodes
    faces = 1.0 - (1.0 - xi) ** q
    faces[0], faces[-1] = 0.0, 1.0
    volume = (faces[1:] ** (m + 1) - faces[:-1] ** (m + 1)) / (m + 1)
    area = faces ** m
    centre = 0.5 * (faces[1:] + faces[:-1])
    gap = np.diff(centre)
    lower = np.zeros(nodes)  # symmetry at the centre: no flux
    lower[1:] = area[1:-1] / gap / volume[1:]
    upper = np.empty(nodes)
    upper[:-1] = area[1:-1] / gap / volume[:-1]
    upper[-1] = area[-1] / (1.0 - centre[-1]) / volume[-1]  # to the surface value A = 0
    return centre, lower, upper, volume


@njit(cache=True, error_model="numpy", inline="always")
def _step(age, rhs, cprime, lower, upper, n, slowest, dt, tm, rate, ea_r, theta0, fourier_limit):
    """One theta step of the age equation over ``dt`` (Myr) at the temperature ``tm`` (K), in place."""
    f = rate * np.exp(-ea_r / tm) * dt
    z = f * slowest
    theta = theta0
    if z > fourier_limit:
        theta = 1.0
    fi = theta * f
    fe = (1.0 - theta) * f
    # right-hand side (explicit part) and forward elimination (Thomas algorithm)
    prev_c = 0.0
    prev_d = 0.0
    for i in range(n):
        a_left = age[i - 1] if i > 0 else 0.0
        a_right = age[i + 1] if i < n - 1 else 0.0
        r = age[i] + fe * (lower[i] * (a_left - age[i]) + upper[i] * (a_right - age[i])) + dt
        sub = -fi * lower[i]
        sup = -fi * upper[i] if i < n - 1 else 0.0
        diag = 1.0 + fi * (lower[i] + upper[i])
        denom = diag - sub * prev_c
        prev_c = sup / denom
        prev_d = (r - sub * prev_d) / denom
        cprime[i] = prev_c
        rhs[i] = prev_d
    x = rhs[n - 1]
    age[n - 1] = x
    for i in range(n - 2, -1, -1):
        x = rhs[i] - cprime[i] * x
        age[i] = x
    return z


@njit(cache=True, error_model="numpy")
def _one_path(time, temperature, p, tp, lower, upper, volume, rate, ea_r, theta0, fourier_limit, max_step,
              slowest, growth, max_fourier, age, rhs, cprime, profile):
    n = lower.shape[0]
    for i in range(n):
        age[i] = 0.0
    nsteps = temperature.shape[1]
    # length (Myr) of the previous sub-step: the first sub-step has a grain-scale Fourier number of at most
    # max_fourier / growth at the first temperature, so that steps ramp up geometrically from the cold start
    h_prev = max_fourier / growth / (rate * np.exp(-ea_r / temperature[p, 0]) * slowest)
    quasi = False
    for k in range(nsteps - 1):
        dt = time[tp, k + 1] - time[tp, k]
        t0 = temperature[p, k]
        dtemp = temperature[p, k + 1] - t0
        # the path is linear in time between its points: sub-steps of at most max_step kelvin ...
        nsub = 1
        h_temp = dt
        if abs(dtemp) > max_step:
            nsub = int(np.ceil(abs(dtemp) / max_step))
            h_temp = dt / nsub
        if quasi or h_temp <= growth * h_prev:
            # ... taken as they are (already fine or quasi-steady)
            if nsub == 1:
                z = _step(age, rhs, cprime, lower, upper, n, slowest, dt, t0 + 0.5 * dtemp, rate, ea_r, theta0,
                          fourier_limit)
            else:
                for j in range(nsub):
                    z = _step(age, rhs, cprime, lower, upper, n, slowest, h_temp, t0 + (j + 0.5) / nsub * dtemp,
                              rate, ea_r, theta0, fourier_limit)
            h_prev = h_temp
            quasi = z > fourier_limit
        else:
            # ... and at most `growth` times the previous one and of a grain-scale Fourier number of at most
            # RAMP_FOURIER until the profile has relaxed (Fourier numbers summing to fourier_limit): a long step
            # after a transient, where Crank-Nicolson is accurate only for Fourier numbers up to about 1
            pos = 0.0
            zsum = 0.0
            while pos < dt:
                h = h_temp
                if not quasi:
                    tm = t0 + dtemp * ((pos + 0.5 * min(h, growth * h_prev)) / dt)
                    h = min(h, growth * h_prev, RAMP_FOURIER / (rate * np.exp(-ea_r / tm) * slowest))
                last = h >= dt - pos
                if last:
                    h = dt - pos
                tm = t0 + dtemp * ((pos + 0.5 * h) / dt)
                z = _step(age, rhs, cprime, lower, upper, n, slowest, h, tm, rate, ea_r, theta0, fourier_limit)
                zsum += z
                quasi = quasi or zsum > fourier_limit
                h_prev = h
                pos = dt if last else pos + h
    total = 0.0
    vsum = 0.0
    for i in range(n):
        total += volume[i] * age[i]
        vsum += volume[i]
        profile[p, i] = age[i]
    return total / vsum


@njit(cache=True, parallel=True, error_model="numpy")
def _ages_parallel(time, temperature, lower, upper, volume, rate, ea_r, theta0, fourier_limit, max_step, slowest,
                   growth, max_fourier, out, profile):
    npaths = temperature.shape[0]
    n = lower.shape[0]
    shared = time.shape[0] == 1
    for p in prange(npaths):
        age = np.empty(n)
        rhs = np.empty(n)
        cprime = np.empty(n)
        tp = np.int64(0) if shared else np.int64(p)
        out[p] = _one_path(time, temperature, p, tp, lower, upper, volume, rate, ea_r, theta0, fourier_limit,
                           max_step, slowest, growth, max_fourier, age, rhs, cprime, profile)


@njit(cache=True, error_model="numpy")
def _ages_serial(time, temperature, lower, upper, volume, rate, ea_r, theta0, fourier_limit, max_step, slowest,
                 growth, max_fourier, out, profile):
    npaths = temperature.shape[0]
    n = lower.shape[0]
    shared = time.shape[0] == 1
    age = np.empty(n)
    rhs = np.empty(n)
    cprime = np.empty(n)
    for p in range(npaths):
        tp = np.int64(0) if shared else np.int64(p)
        out[p] = _one_path(time, temperature, p, tp, lower, upper, volume, rate, ea_r, theta0, fourier_limit,
                           max_step, slowest, growth, max_fourier, age, rhs, cprime, profile)


def diffusion_ages(time, temperature, *, activation_energy: float, diffusivity: float, radius: float,
                   geometry: str = "sphere", nodes: int = DEFAULT_NODES, theta: float = 0.5,
                   fourier_limit: float = DEFAULT_FOURIER_LIMIT,
                   max_temperature_step: float = DEFAULT_MAX_TEMPERATURE_STEP, grading: float = DEFAULT_GRADING,
                   return_profile: bool = False,
                   parallel: ParallelPolicy | None = None):
    """Bulk production-diffusion ages (Myr) of a batch of temperature-time paths.

    Parameters
    ----------
    time : array_like, shape (nsteps,) or (npaths, nsteps)
        Model time (Myr), strictly increasing; the age is the one at the last time.
    temperature : array_like, shape (nsteps,) or (npaths, nsteps)
        Temperature (**K**) at each time.
    activation_energy : float
        ``Ea`` (J/mol).
    diffusivity : float
        Pre-exponential factor ``D0`` (m^2/s).
    radius : float
        Grain (diffusion domain) radius ``a`` (m); the half-thickness for a plane sheet.
    geometry : str
        ``"sphere"``, ``"cylinder"`` or ``"plane"``.
    nodes : int
        Radial finite volumes.
    theta : float
        Time implicitness in [0.5, 1]: 0.5 Crank-Nicolson, 1 implicit.
    fourier_limit : float
        Grain-scale Fourier number ``lambda_1 D dt / a^2`` (``lambda_1`` the
        slowest decay rate of the geometry, :data:`SLOWEST_MODE`) above which a
        step is taken implicit (``inf``: never).
    max_temperature_step : float
        Largest temperature change (K) of one time step: a step of the path whose
        temperature changes by more is split into equal sub-steps, the path taken
        linear in time between its points (``inf``: never split). Steps already
        finer cost nothing extra.
    grading : float
        Exponent of the radial grid's grading toward the surface
        (:func:`radial_operator`; 1: uniform cells).
    return_profile : bool
        Also return the final radial age profile, shape (npaths, nodes), and the cell centres ``r / a``.
    parallel : ParallelPolicy, optional
        When the loop over paths runs on numba's threads.

    Returns
    -------
    ndarray, shape (npaths,)
        Bulk ages (Myr); with ``return_profile``, ``(ages, profile, centre)``.

    Examples
    --------
    A cold grain keeps nearly every daughter atom (a rim a fraction of a micron thick loses some): its
    age is nearly the time since the path began.

    >>> round(float(diffusion_ages([0.0, 10.0], [273.15, 273.15], activation_energy=138e3, diffusivity=50e-4,
    ...                            radius=60e-6)[0]), 1)
    10.0
    """
    t, temp = check_paths(time, temperature)
    ea = check_positive(activation_energy, "activation_energy", "J/mol")
    d0 = check_positive(diffusivity, "diffusivity", "m^2/s")
    a = check_positive(radius, "radius", "m")
    th = float(theta)
    if not 0.5 <= th <= 1.0:
        raise ValueError(f"theta must be in [0.5, 1] (0.5 Crank-Nicolson, 1 implicit), got {theta!r}")
    limit = float(fourier_limit)
    if not limit > 0:
        raise ValueError(f"fourier_limit must be > 0, got {fourier_limit!r}")
    max_step = check_temperature_step(max_temperature_step)
    centre, lower, upper, volume = radial_operator(nodes, geometry, grading)
    npaths = temp.shape[0]
    out = np.empty(npaths)
    profile = np.empty((npaths, nodes))
    kernel = _ages_parallel if (parallel or DEFAULT).pays(npaths * nodes, "nodes") else _ages_serial
    kernel(t, temp, lower, upper, volume, d0 / a**2 * SECONDS_PER_MYR, ea / GAS_CONSTANT, th, limit, max_step,
           SLOWEST_MODE[geometry], STEP_GROWTH, START_FOURIER, out, profile)
    if return_profile:
        return out, profile, centre
    return out


def steady_bulk_age(diffusivity_at_t: float, radius: float, geometry: str = "sphere") -> float:
    """Bulk age (Myr) of a grain held long at one temperature: the steady state of the age equation.

    ``A(r) = (a^2 - r^2) / (2 (m + 1) D)``, volume-averaged with weight ``r^m``:
    ``a^2 / (15 D)`` (sphere), ``a^2 / (8 D)`` (cylinder), ``a^2 / (3 D)`` (plane).

    Parameters
    ----------
    diffusivity_at_t : float
        ``D(T)`` (m^2/s).
    radius : float
        Grain radius (m).
    geometry : str
        ``"sphere"``, ``"cylinder"`` or ``"plane"``.

    Examples
    --------
    >>> round(steady_bulk_age(1e-20, 60e-6, "cylinder") / steady_bulk_age(1e-20, 60e-6, "sphere"), 6)
    1.875
    """
    m = check_geometry(geometry)
    d = check_positive(diffusivity_at_t, "diffusivity_at_t", "m^2/s")
    a = check_positive(radius, "radius", "m")
    # mean of (a^2 - r^2) with weight r^m: a^2 (1 - (m + 1) / (m + 3))
    mean = a**2 * (1.0 - (m + 1.0) / (m + 3.0))
    return mean / (2.0 * (m + 1.0) * d) / SECONDS_PER_MYR


__all__ = ["DEFAULT_FOURIER_LIMIT", "DEFAULT_GRADING", "DEFAULT_MAX_TEMPERATURE_STEP", "DEFAULT_NODES",
           "SLOWEST_MODE", "GEOMETRY_EXPONENT", "check_geometry", "diffusion_ages",
           "radial_operator", "steady_bulk_age"]
