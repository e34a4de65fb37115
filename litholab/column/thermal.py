"""Heat equation of an exhuming column: stability limits, assembly and the banded solve.

The equation, in a frame fixed to the surface with depth ``z`` downward and rock
moving **up** at the exhumation rate ``v`` (m/s; negative for deposition), is

    rho c (dT/dt - v dT/dz) = d/dz (k dT/dz) + H.

Space: nodes ``z_i = i dz``; conduction as the lecture writes it (Gerya 2010,
ch. 9), ``(k_{i+1/2} (T_{i+1} - T_i) - k_{i-1/2} (T_i - T_{i-1})) / dz^2`` with
``k_{i+1/2} = (k_i + k_{i+1}) / 2``; advection ``v dT/dz`` centred
(``(T_{i+1} - T_{i-1}) / 2 dz``, second order) or upwind (first order, taken
from the side the rock comes from). Boundaries: fixed surface temperature; at
the base a fixed temperature or a fixed heat flux ``q = k dT/dz`` (W/m^2,
positive when heat flows up into the column), the latter as a half control
volume.

Time, with the operator ``L`` above and ``theta`` = 0 (explicit, the lecture's
forward Euler), 1 (implicit, backward Euler) or 1/2 (Crank-Nicolson):
``(I - theta dt L) T^{n+1} = (I + (1 - theta) dt L) T^n + dt H / (rho c)``.
The implicit schemes solve a tridiagonal system per column with a numba Thomas
solver over the whole batch (measured faster than ``scipy.linalg.solve_banded``
called per column: see ``litholab bench column``).

What each scheme guarantees
---------------------------
* ``explicit``: stable only for ``kappa dt / dz^2 <= 1/2`` and, with upwind
  advection, ``2 kappa dt / dz^2 + |v| dt / dz <= 1``; with centred advection
  ``v^2 dt <= 2 kappa`` (forward Euler with centred advection is unstable
  without diffusion). :func:`explicit_dt_limit` returns the binding limit;
  a step beyond it is refused (:class:`ValueError` naming dt and the limit) or
  sub-stepped on request.
* ``implicit``: unconditionally stable (L-stable: every mode decays), first
  order in time; with upwind advection the matrix is an M-matrix, so without
  heat production no step creates new extrema (discrete maximum principle).
* ``crank-nicolson``: unconditionally stable and second order in time, but not
  L-stable: with ``kappa dt / dz^2 >> 1`` the shortest modes decay slowly with
  alternating sign.
* Centred advection can oscillate when the cell Peclet number
  ``|v| dz / kappa`` exceeds 2, whatever the time scheme;
  :func:`check_cell_peclet` warns then. Upwind never oscillates but adds a
  numerical diffusivity ``|v| dz / 2``.

Every array has a leading column axis: shape ``(ncol, nlev)``.
"""

from __future__ import annotations

import math
import warnings

import numba
import numpy as np
from numba import njit, prange

from litholab.validation import check_choice, check_finite, check_positive, check_shape

#: Thermal time schemes and their theta (0 explicit, 1 backward Euler, 1/2 Crank-Nicolson).
THERMAL_SCHEMES: dict[str, float] = {"explicit": 0.0, "implicit": 1.0, "crank-nicolson": 0.5}
#: Discretisations of the advection term ``v dT/dz``.
ADVECTION_SCHEMES = ("centred", "upwind")
#: Kinds of base boundary condition.
BASE_CONDITIONS = ("temperature", "heat_flux")


def stability_numbers(dt: float, dz: float, diffusivity, velocity) -> dict[str, float]:
    """Return the largest diffusion, Courant and cell Peclet numbers of a step.

    Parameters
    ----------
    dt : float
        Time step (s).
    dz : float
        Node spacing (m).
    diffusivity : array_like
        Thermal diffusivity ``k / (rho c)`` at the nodes (m^2/s), any shape.
    velocity : array_like
        Exhumation rate of each column (m/s).

    Returns
    -------
    dict
        ``diffusion`` = max ``kappa dt / dz^2``, ``courant`` = max ``|v| dt / dz``,
        ``cell_peclet`` = max ``|v| dz / kappa``.

    Examples
    --------
    >>> n = stability_numbers(1.0, 1.0, 0.25, 0.5)
    >>> n["diffusion"], n["courant"], n["cell_peclet"]
    (0.25, 0.5, 2.0)
    """
    kappa = np.asarray(diffusivity, dtype=float)
    speed = float(np.max(np.abs(velocity))) if np.size(velocity) else 0.0
    return {
        "diffusion": float(np.max(kappa)) * dt / dz**2,
        "courant": speed * dt / dz,
        "cell_peclet": speed * dz / float(np.min(kappa)),
    }


def explicit_dt_limit(dz: float, diffusivity, velocity, advection: str) -> tuple[float, str]:
    """Largest stable time step of the explicit scheme (s) and the rule that sets it.

    Parameters
    ----------
    dz : float
        Node spacing (m).
    diffusivity : array_like
        Thermal diffusivity at the nodes (m^2/s).
    velocity : array_like
        Exhumation rate of each column (m/s).
    advection : {"centred", "upwind"}
        Advection discretisation.

    Returns
    -------
    dt_max : float
        The limit (s).
    rule : str
        The binding condition, e.g. ``"kappa dt/dz^2 <= 1/2"``.

    Examples
    --------
    >>> explicit_dt_limit(1.0, 1.0, 0.0, "centred")
    (0.5, 'kappa dt/dz^2 <= 1/2')
    >>> explicit_dt_limit(1.0, 1.0, 1.0, "upwind")
    (0.3333333333333333, '2 kappa dt/dz^2 + |v| dt/dz <= 1')
    """
    speed = float(np.max(np.abs(velocity))) if np.size(velocity) else 0.0
    return explicit_limit_scalar(dz, float(np.max(diffusivity)), float(np.min(diffusivity)), speed,
                                 advection == "upwind")


def explicit_limit_scalar(dz: float, kappa_max: float, kappa_min: float, speed: float,
                          upwind: bool) -> tuple[float, str]:
    """:func:`explicit_dt_limit` from precomputed extremes (diffusivities m^2/s, speed m/s)."""
    limits = [(0.5 * dz * dz / kappa_max, "kappa dt/dz^2 <= 1/2")]
    if speed > 0.0:
        if upwind:
            limits.append((1.0 / (2.0 * kappa_max / (dz * dz) + speed / dz), "2 kappa dt/dz^2 + |v| dt/dz <= 1"))
        else:
            limits.append((dz / speed, "|v| dt/dz <= 1"))
            limits.append((2.0 * kappa_min / (speed * speed), "v^2 dt / (2 kappa) <= 1 (centred advection)"))
    return min(limits)


def check_cell_peclet(dz: float, diffusivity, velocity, advection: str) -> float:
    """Warn when centred advection may oscillate (cell Peclet number > 2); return it.

    Examples
    --------
    >>> round(check_cell_peclet(500.0, 1e-6, 1e-9, "centred"), 3)
    0.5
    """
    peclet = float(np.max(np.abs(velocity))) * dz / float(np.min(diffusivity)) if np.size(velocity) else 0.0
    if advection == "centred":
        warn_cell_peclet(peclet)
    return peclet


def warn_cell_peclet(peclet: float) -> None:
    """Warn (RuntimeWarning) that centred advection may oscillate when ``peclet`` > 2."""
    if peclet > 2.0:
        warnings.warn(
            f"cell Peclet number |v| dz / kappa = {peclet:.3g} > 2: centred advection may oscillate; "
            "use advection='upwind' or refine dz",
            RuntimeWarning,
            stacklevel=4,
        )


def substeps_needed(dt: float, dt_limit: float) -> int:
    """Number of equal sub-steps so that each is within ``dt_limit``.

    Examples
    --------
    >>> substeps_needed(10.0, 3.0)
    4
    """
    return max(1, int(math.ceil(dt / dt_limit * (1.0 - 1e-12))))


def refuse_explicit_step(dt: float, dt_limit: float, rule: str) -> None:
    """Raise the explicit scheme's refusal: names ``dt``, the limit and the rule."""
    raise ValueError(
        f"explicit thermal scheme: time step dt = {dt:.6g} s exceeds its stability limit "
        f"dt_max = {dt_limit:.6g} s ({rule}); use a smaller dt, substep=True, or an implicit scheme"
    )


@njit(cache=True)
def solve_tridiagonal(lower, diag, upper, rhs):
    """Solve a batch of tridiagonal systems with the Thomas algorithm (numba).

    Parameters
    ----------
    lower, diag, upper, rhs : ndarray, shape (ncol, n)
        Row ``i`` of column ``j`` reads
        ``lower[j, i] x[i-1] + diag[j, i] x[i] + upper[j, i] x[i+1] = rhs[j, i]``;
        ``lower[:, 0]`` and ``upper[:, -1]`` are ignored.

    Returns
    -------
    ndarray, shape (ncol, n)
        The solutions.

    Examples
    --------
    >>> a = np.array([[0.0, -1.0, -1.0]]); b = np.array([[2.0, 2.0, 2.0]])
    >>> x = solve_tridiagonal(a, b, a[:, ::-1].copy(), np.array([[1.0, 0.0, 1.0]]))
    >>> np.round(x, 12)
    array([[1., 1., 1.]])
    """
    ncol, n = diag.shape
    x = np.empty_like(rhs)
    cp = np.empty(n)
    dp = np.empty(n)
    for j in range(ncol):
        cp[0] = upper[j, 0] / diag[j, 0]
        dp[0] = rhs[j, 0] / diag[j, 0]
        for i in range(1, n):
            m = diag[j, i] - lower[j, i] * cp[i - 1]
            cp[i] = upper[j, i] / m
            dp[i] = (rhs[j, i] - lower[j, i] * dp[i - 1]) / m
        x[j, n - 1] = dp[n - 1]
        for i in range(n - 2, -1, -1):
            x[j, i] = dp[i] - cp[i] * x[j, i + 1]
    return x


def solve_tridiagonal_banded(lower, diag, upper, rhs):
    """Same as :func:`solve_tridiagonal` through ``scipy.linalg.solve_banded``.

    One LAPACK call per column: the comparison the benchmark measures.
    """
    from scipy.linalg import solve_banded

    ncol, n = diag.shape
    x = np.empty_like(rhs)
    ab = np.zeros((3, n))
    for j in range(ncol):
        ab[0, 1:] = upper[j, :-1]
        ab[1] = diag[j]
        ab[2, :-1] = lower[j, 1:]
        x[j] = solve_banded((1, 1), ab, rhs[j], check_finite=False)
    return x


@njit(cache=True)
def operator_bands(conductivity, rho_c, heat_production, velocity, dz, upwind, base_is_flux, base_value):
    """Tridiagonal coefficients of ``dT/dt = L T + s`` for every column (numba).

    Parameters
    ----------
    conductivity, rho_c : ndarray, shape (ncol, nlev)
        Thermal conductivity (W/m/K) and volumetric heat capacity ``rho c``
        (J/m^3/K) at the nodes.
    heat_production : ndarray, shape (ncol, nlev) or (0, 0)
        Radiogenic heat production (W/m^3); an empty array means none.
    velocity : ndarray, shape (ncol,)
        Exhumation rate (m/s), positive when rock moves up.
    dz : float
        Node spacing (m).
    upwind : bool
        Upwind (True) or centred (False) advection.
    base_is_flux : bool
        Base condition: fixed heat flux (True) or fixed temperature (False).
    base_value : ndarray, shape (ncol,)
        Base heat flux (W/m^2, up into the column) when ``base_is_flux``.

    Returns
    -------
    lower, diag, upper, source : ndarray, shape (ncol, nlev)
        ``(L T)_i = lower_i T_{i-1} + diag_i T_i + upper_i T_{i+1}``, source in K/s.
        Rows of fixed-temperature nodes are zero (the caller imposes the value).
    """
    ncol, n = conductivity.shape
    lower = np.zeros((ncol, n))
    diag = np.zeros((ncol, n))
    upper = np.zeros((ncol, n))
    source = np.zeros((ncol, n))
    for j in range(ncol):
        _column_bands(j, conductivity, rho_c, heat_production, velocity, dz, upwind, base_is_flux, base_value,
                      lower[j], diag[j], upper[j], source[j])
    return lower, diag, upper, source


@njit(cache=True, inline="always", error_model="numpy")
def _interior_bands(km, kp, r, v, dz, upwind):
    """``(lower, diag, upper)`` of an interior row: conduction ``km, kp`` (W/m/K) over ``rho c dz^2`` (``r``), advection ``v``."""
    lower = km * r
    upper = kp * r
    diag = -(km + kp) * r
    if upwind:
        vp = max(v, 0.0)
        vm = min(v, 0.0)
        upper += vp / dz
        diag += (vm - vp) / dz
        lower -= vm / dz
    else:
        upper += 0.5 * v / dz
        lower -= 0.5 * v / dz
    return lower, diag, upper


@njit(cache=True, inline="always")
def _column_bands(j, conductivity, rho_c, heat_production, velocity, dz, upwind, base_is_flux, base_value,
                  lower, diag, upper, source):
    """Fill the 1D bands of column ``j`` (see :func:`operator_bands`); rows 0 and fixed-T base are zero."""
    n = conductivity.shape[1]
    has_h = heat_production.shape[0] > 0
    last = n - 1 if base_is_flux else n - 2
    v = velocity[j]
    lower[0] = diag[0] = upper[0] = source[0] = 0.0
    lower[n - 1] = diag[n - 1] = upper[n - 1] = source[n - 1] = 0.0
    for i in range(1, last + 1):
        r = 1.0 / (rho_c[j, i] * dz * dz)
        km = 0.5 * (conductivity[j, i - 1] + conductivity[j, i])
        if i < n - 1:
            kp = 0.5 * (conductivity[j, i] + conductivity[j, i + 1])
            lower[i], diag[i], upper[i] = _interior_bands(km, kp, r, v, dz, upwind)
            source[i] = 0.0
        else:  # base node with a fixed heat flux: half control volume
            lower[i] = 2.0 * km * r
            diag[i] = -2.0 * km * r
            source[i] = 2.0 * base_value[j] / (rho_c[j, i] * dz) + v * base_value[j] / conductivity[j, i]
        if has_h:
            source[i] += heat_production[j, i] / rho_c[j, i]


#: Smallest batch (columns x levels) worth the parallel kernels: below it, waking numba's worker threads at every
#: step costs more than they save (a 251-node column: 0.06 ms per step on one thread, over 2 ms with two on a busy
#: machine), so callers use the serial versions.
PARALLEL_MIN_NODES = 100_000

#: Columns per block of :func:`theta_update` (its scratch, 2 x nlev x BLOCK doubles per thread, stays in L2).
BLOCK = 256


def thermal_work(nlev: int) -> tuple[np.ndarray, ...]:
    """Scratch of :func:`theta_update` for columns of ``nlev`` nodes, one slab per possible numba thread.

    Four separate arrays (Thomas coefficients and right-hand sides of every
    level, and of the previous level only), so that the compiler may vectorise
    the sweeps across columns: rows of one array would be a dependence it
    cannot rule out.
    """
    nthreads = numba.config.NUMBA_NUM_THREADS
    return (np.empty((nthreads, nlev, BLOCK)), np.empty((nthreads, nlev, BLOCK)),
            np.empty((nthreads, BLOCK)), np.empty((nthreads, BLOCK)))


@njit(cache=True, inline="always", error_model="numpy")
def _theta_block(q, temperature, conductivity, rho_c, heat_production, velocity, dz, dt, theta, upwind,
                 top_temperature, base_is_flux, base_value, cp, dd, cprev, dprev):
    """One theta step of block ``q`` (columns ``q BLOCK ..``) of :func:`theta_update`, in place.

    Column indices are unsigned so that numba emits no negative-index
    wraparound, which would keep the compiler from vectorising the sweeps
    across columns.
    """
    n, ncol = temperature.shape
    j0 = np.uint64(q * BLOCK)
    nb = np.uint64(min(BLOCK, ncol - q * BLOCK))
    has_h = heat_production.shape[0] > 0
    tdt = theta * dt
    e = (1.0 - theta) * dt
    for b in range(nb):   # surface row: identity, value top_temperature
        cprev[b] = -0.0
        dprev[b] = top_temperature[j0 + b]
        cp[0, b] = -0.0
        dd[0, b] = dprev[b]
    for i in range(1, n - 1):
        for b in range(nb):
            j = j0 + b
            r = 1.0 / (rho_c[i, j] * dz * dz)
            km = 0.5 * (conductivity[i - 1, j] + conductivity[i, j])
            kp = 0.5 * (conductivity[i, j] + conductivity[i + 1, j])
            lower, diag, upper = _interior_bands(km, kp, r, velocity[j], dz, upwind)
            old = temperature[i, j]
            lt = diag * old + lower * temperature[i - 1, j] + upper * temperature[i + 1, j]
            s = 0.0
            if has_h:
                s += heat_production[i, j] / rho_c[i, j]
            rhs = old + e * lt + dt * s
            a = -tdt * lower
            inv = 1.0 / (1.0 - tdt * diag - a * cprev[b])
            c = -tdt * upper * inv
            x = (rhs - a * dprev[b]) * inv
            cprev[b] = c
            dprev[b] = x
            cp[i, b] = c
            dd[i, b] = x
    i = n - 1
    for b in range(nb):   # base row: fixed temperature (identity) or fixed flux (half control volume)
        j = j0 + b
        if base_is_flux:
            r = 1.0 / (rho_c[i, j] * dz * dz)
            km = 0.5 * (conductivity[i - 1, j] + conductivity[i, j])
            lower = 2.0 * km * r
            diag = -2.0 * km * r
            s = 2.0 * base_value[j] / (rho_c[i, j] * dz) + velocity[j] * base_value[j] / conductivity[i, j]
            if has_h:
                s += heat_production[i, j] / rho_c[i, j]
            old = temperature[i, j]
            rhs = old + e * (diag * old + lower * temperature[i - 1, j]) + dt * s
        else:
            lower = 0.0
            diag = 0.0
            rhs = base_value[j]
        a = -tdt * lower
        inv = 1.0 / (1.0 - tdt * diag - a * cprev[b])
        x = (rhs - a * dprev[b]) * inv
        dprev[b] = x
        temperature[i, j] = x
    for i in range(n - 2, -1, -1):
        for b in range(nb):
            x = dd[i, b] - cp[i, b] * dprev[b]
            dprev[b] = x
            temperature[i, j0 + b] = x


@njit(cache=True, parallel=True, error_model="numpy")
def theta_update(temperature, conductivity, rho_c, heat_production, velocity, dz, dt, theta, upwind,
                 top_temperature, base_is_flux, base_value, work):
    """Advance every column by one theta-scheme step, in place (numba, parallel over column blocks).

    The batch kernel of :class:`~litholab.column.Column`: arrays are
    **level-major**, shape ``(nlev, ncol)`` (C order), so that each level of a
    block of columns is contiguous; no allocation (``work`` from
    :func:`thermal_work`). Blocks of :data:`BLOCK` columns are spread over the
    numba threads (``numba.set_num_threads``). Results equal
    :func:`theta_step`'s bit for bit.

    In each block, rows are assembled and eliminated in one forward sweep, level by level with
    the columns innermost (contiguous, SIMD); the previous row's Thomas
    coefficients live in their own vectors (``cprev``, ``dprev``) so that the sweep
    carries no dependence through the big scratch; the back substitution does
    the same with the next row's solution. Same arithmetic, in the same order,
    as the per-column Thomas solve of the bands of :func:`operator_bands`.

    Parameters
    ----------
    temperature : ndarray, shape (nlev, ncol)
        Temperature (degC), overwritten with the new one.
    conductivity, rho_c : ndarray, shape (nlev, ncol)
        Thermal conductivity (W/m/K) and ``rho c`` (J/m^3/K).
    heat_production : ndarray, shape (nlev, ncol) or (0, 0)
        Heat production (W/m^3); empty for none.
    velocity, top_temperature, base_value : ndarray, shape (ncol,)
        Exhumation rate (m/s), surface temperature (degC), base temperature
        (degC) or heat flux (W/m^2).
    dz, dt, theta : float
        Node spacing (m), time step (s), theta (0, 1/2, 1).
    upwind, base_is_flux : bool
        Advection and base condition as in :func:`operator_bands`.
    work : tuple of ndarray
        Scratch from :func:`thermal_work` (``nlev`` must match).
    """
    ncol = temperature.shape[1]
    cps, dds, cprevs, dprevs = work
    for q in prange((ncol + BLOCK - 1) // BLOCK):
        tid = numba.get_thread_id()
        _theta_block(q, temperature, conductivity, rho_c, heat_production, velocity, dz, dt, theta, upwind,
                     top_temperature, base_is_flux, base_value, cps[tid], dds[tid], cprevs[tid], dprevs[tid])


@njit(cache=True, error_model="numpy")
def theta_update_serial(temperature, conductivity, rho_c, heat_production, velocity, dz, dt, theta, upwind,
                        top_temperature, base_is_flux, base_value, work):
    """:func:`theta_update` on the calling thread only (no worker launch: small batches, ``threads=1``)."""
    ncol = temperature.shape[1]
    cps, dds, cprevs, dprevs = work
    for q in range((ncol + BLOCK - 1) // BLOCK):
        _theta_block(q, temperature, conductivity, rho_c, heat_production, velocity, dz, dt, theta, upwind,
                     top_temperature, base_is_flux, base_value, cps[0], dds[0], cprevs[0], dprevs[0])

def theta_step(temperature, conductivity, rho_c, heat_production, velocity, dz, dt, theta, upwind,
               top_temperature, base_is_flux, base_value):
    """Advance every column by one theta-scheme step and return the new temperature.

    Arguments as in :func:`operator_bands` (column-major, shape ``(ncol,
    nlev)``), plus ``temperature`` (ncol, nlev) in degC, ``dt`` (s), ``theta``
    (0, 1/2 or 1) and ``top_temperature`` (ncol,) in degC; ``base_value`` is
    the base temperature (degC) or heat flux (W/m^2). No checks: callers
    validate (see :func:`thermal_step`). Runs :func:`theta_update` on
    level-major copies.
    """
    level_major = [np.ascontiguousarray(np.asarray(a, dtype=float).T) for a in (temperature, conductivity, rho_c)]
    heat = np.ascontiguousarray(heat_production.T) if heat_production.size else np.zeros((0, 0))
    t, k, rc = level_major
    kernel = theta_update if t.size >= PARALLEL_MIN_NODES else theta_update_serial
    kernel(t, k, rc, heat, np.ascontiguousarray(velocity, dtype=float), float(dz), float(dt), float(theta),
                 bool(upwind), np.ascontiguousarray(top_temperature, dtype=float), bool(base_is_flux),
                 np.ascontiguousarray(base_value, dtype=float), thermal_work(t.shape[0]))
    return np.ascontiguousarray(t.T)


@njit(cache=True)
def theta_run(temperature, conductivity, rho_c, heat_production, velocity, dz, dt, theta, upwind,
              top_temperature, base_is_flux, base_value, nsteps):
    """``nsteps`` steps of :func:`theta_step` with fixed properties and rate, in one call (numba).

    With fixed coefficients the operator and the Thomas factorisation of
    ``I - theta dt L`` are computed once; each step forms the right-hand side
    and back-substitutes. Same arithmetic as repeated :func:`theta_step`.
    """
    lower, diag, upper, source = operator_bands(
        conductivity, rho_c, heat_production, velocity, dz, upwind, base_is_flux, base_value
    )
    ncol, n = temperature.shape
    # factorise M = I - theta dt L (rows of fixed-temperature nodes are identity rows)
    m_lower = np.empty((ncol, n))
    cp = np.empty((ncol, n))
    inv_m = np.empty((ncol, n))
    for j in range(ncol):
        for i in range(n):
            m_lower[j, i] = -theta * dt * lower[j, i]
        prev = 0.0
        for i in range(n):
            d = 1.0 - theta * dt * diag[j, i]
            m = d - m_lower[j, i] * prev if i > 0 else d
            inv_m[j, i] = 1.0 / m
            prev = (-theta * dt * upper[j, i]) / m if i < n - 1 else 0.0
            cp[j, i] = prev
    t = temperature.copy()
    rhs = np.empty(n)
    for _ in range(nsteps):
        for j in range(ncol):
            for i in range(n):
                lt = diag[j, i] * t[j, i]
                if i > 0:
                    lt += lower[j, i] * t[j, i - 1]
                if i < n - 1:
                    lt += upper[j, i] * t[j, i + 1]
                rhs[i] = t[j, i] + (1.0 - theta) * dt * lt + dt * source[j, i]
            rhs[0] = top_temperature[j]
            if not base_is_flux:
                rhs[n - 1] = base_value[j]
            if theta == 0.0:
                for i in range(n):
                    t[j, i] = rhs[i]
                continue
            dp = rhs[0] * inv_m[j, 0]
            rhs[0] = dp
            for i in range(1, n):
                dp = (rhs[i] - m_lower[j, i] * dp) * inv_m[j, i]
                rhs[i] = dp
            t[j, n - 1] = rhs[n - 1]
            for i in range(n - 2, -1, -1):
                t[j, i] = rhs[i] - cp[j, i] * t[j, i + 1]
    return t


def thermal_step(temperature, conductivity, rho_c, dt: float, dz: float, velocity, *, scheme: str = "implicit",
                 advection: str = "centred", top_temperature=0.0, base: str = "temperature", base_value=1300.0,
                 heat_production=None, substep: bool = False) -> np.ndarray:
    """Advance a batch of columns by ``dt`` with validated inputs (public entry point).

    Parameters
    ----------
    temperature : array_like, shape (ncol, nlev)
        Temperature (degC).
    conductivity : array_like, shape (ncol, nlev)
        Thermal conductivity (W/m/K), > 0.
    rho_c : array_like, shape (ncol, nlev)
        Volumetric heat capacity rho c (J/m^3/K), > 0.
    dt : float
        Time step (s), > 0.
    dz : float
        Node spacing (m), > 0.
    velocity : float or array_like, shape (ncol,)
        Exhumation rate (m/s), positive up; negative for deposition.
    scheme : {"explicit", "implicit", "crank-nicolson"}
        Time scheme.
    advection : {"centred", "upwind"}
        Advection discretisation.
    top_temperature : float or array_like (ncol,)
        Surface temperature (degC).
    base : {"temperature", "heat_flux"}
        Kind of base condition.
    base_value : float or array_like (ncol,)
        Base temperature (degC) or basal heat flux (W/m^2, up into the column).
    heat_production : array_like (ncol, nlev), optional
        Radiogenic heat production (W/m^3), >= 0; None for none.
    substep : bool
        With the explicit scheme, split a step beyond the stability limit into
        equal stable sub-steps instead of refusing it.

    Returns
    -------
    ndarray, shape (ncol, nlev)
        Temperature after the step (degC).

    Raises
    ------
    ValueError
        Bad input, or an explicit step beyond the stability limit without ``substep``.

    Examples
    --------
    >>> T = np.linspace(0.0, 100.0, 11)[None, :]
    >>> k = np.full_like(T, 2.0); rc = np.full_like(T, 2.0e6)
    >>> T1 = thermal_step(T, k, rc, 3.15e10, 100.0, 0.0, base_value=100.0)
    >>> bool(np.allclose(T1, T))   # a linear profile is steady without advection
    True
    >>> thermal_step(T, k, rc, 1e10, 100.0, 0.0, scheme="explicit")
    Traceback (most recent call last):
    ...
    ValueError: explicit thermal scheme: time step dt = 1e+10 s exceeds its stability limit dt_max = 5e+09 s (kappa dt/dz^2 <= 1/2); use a smaller dt, substep=True, or an implicit scheme
    """
    theta = THERMAL_SCHEMES[check_choice("scheme", scheme, THERMAL_SCHEMES)]
    check_choice("advection", advection, ADVECTION_SCHEMES)
    check_choice("base", base, BASE_CONDITIONS)
    temperature = check_finite("temperature", np.atleast_2d(temperature), "degC")
    if temperature.shape[1] < 3:
        raise ValueError(f"temperature must have at least 3 levels, got shape {temperature.shape}")
    shape = temperature.shape
    conductivity = check_positive("conductivity", check_shape("conductivity", np.atleast_2d(conductivity), shape), "W m-1 K-1")
    rho_c = check_positive("rho_c", check_shape("rho_c", np.atleast_2d(rho_c), shape), "J m-3 K-1")
    dt = float(check_positive("dt", dt, "s"))
    dz = float(check_positive("dz", dz, "m"))
    ncol = shape[0]
    velocity = np.broadcast_to(check_finite("velocity", velocity, "m s-1"), (ncol,)).astype(float)
    top = np.broadcast_to(check_finite("top_temperature", top_temperature, "degC"), (ncol,)).astype(float)
    bval = np.broadcast_to(check_finite("base_value", base_value), (ncol,)).astype(float)
    if heat_production is None:
        hp = np.zeros((0, 0))
    else:
        hp = check_positive("heat_production", check_shape("heat_production", np.atleast_2d(heat_production), shape),
                            "W m-3", allow_zero=True)
    kappa = conductivity / rho_c
    nsub = 1
    if theta == 0.0:
        limit, rule = explicit_dt_limit(dz, kappa, velocity, advection)
        if dt > limit:
            if not substep:
                refuse_explicit_step(dt, limit, rule)
            nsub = substeps_needed(dt, limit)
    check_cell_peclet(dz, kappa, velocity, advection)
    out = temperature
    for _ in range(nsub):
        out = theta_step(out, conductivity, rho_c, hp, velocity, dz, dt / nsub, theta, advection == "upwind",
                         top, base == "heat_flux", bval)
    return out
