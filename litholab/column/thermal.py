"""Heat equation of an exhuming column: stability limits, the theta-scheme kernels, the banded solve.

The equation, in a frame fixed to the surface with depth ``z`` downward and rock
moving **up** at the exhumation rate ``v`` (m/s; negative for deposition), is

    rho c (dT/dt - v dT/dz) = d/dz (k dT/dz) + H,

with the temperature ``T`` in kelvin (the column core works in K throughout;
the Landlab component and the column scene convert degC at their boundary).

Space: nodes ``z_i = i dz``; conservative finite-difference conduction (Gerya 2019,
ch. 9), ``(k_{i+1/2} (T_{i+1} - T_i) - k_{i-1/2} (T_i - T_{i-1})) / dz^2`` with
``k_{i+1/2} = (k_i + k_{i+1}) / 2``; advection ``v dT/dz`` centred
(``(T_{i+1} - T_{i-1}) / 2 dz``, second order) or upwind (first order, taken
from the side the rock comes from). Boundaries: fixed surface temperature; at
the base a fixed temperature or a fixed heat flux ``q = k dT/dz`` (W/m^2,
positive when heat flows up into the column), the latter as a half control
volume.

Time, with the operator ``L`` above and ``theta`` from the registry family
``thermal_scheme`` (:func:`litholab.theta.theta`: 0 explicit, forward
Euler; 1 implicit, backward Euler; 1/2 Crank-Nicolson):
``(I - theta dt L) T^{n+1} = (I + (1 - theta) dt L) T^n + dt H / (rho c)``.

One implementation: the rows of ``L`` (:func:`_interior_row`,
:func:`_flux_base_row`, on scalars so that loops over columns vectorise), the right-hand side (:func:`_interior_rhs`,
:func:`_base_rhs`) and the Thomas elimination of ``I - theta dt L``
(:func:`_eliminate`) are written once, as inline numba functions. Two drivers
loop over them: :func:`_theta_block` assembles and eliminates in one sweep per
step, level by level with the columns innermost (the batch step; serial and
parallel entries :func:`theta_update_serial` / :func:`theta_update`), and
:func:`theta_run` eliminates once and repeats only the right-hand side and the
substitutions for steps with fixed coefficients (the same arithmetic, so its
steps equal repeated :func:`theta_update` steps bit for bit).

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

Every public array has a leading column axis: shape ``(ncol, nlev)``; the
kernels work on level-major ``(nlev, ncol)`` arrays.
"""

from __future__ import annotations

import math
import warnings

import numba
import numpy as np
from numba import njit, prange

from litholab import ZERO_CELSIUS
from litholab.parallel import DEFAULT, ParallelPolicy
from litholab.registry import check_name, register_names
from litholab.theta import theta as scheme_theta
from litholab.validation import check_finite, check_positive, check_shape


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
    """Solve a batch of general tridiagonal systems with the Thomas algorithm (numba).

    A general solver (the benchmark compares it with LAPACK); the theta scheme
    eliminates its own rows in :func:`_eliminate`.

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


@njit(cache=True, inline="always", error_model="numpy")
def _interior_bands(km, kp, r, v, dz, upwind):
    """``(lower, diag, upper)`` of an interior row.

    Conduction ``km, kp`` (W/m/K) over ``rho c dz^2`` (``r``), advection ``v``.
    """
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


@njit(cache=True, inline="always", error_model="numpy")
def _interior_row(k_above, k_centre, k_below, rho_c, v, dz, upwind):
    """``(lower, diag, upper)`` (1/s) of an interior row of ``L`` from the node's and its neighbours' values.

    ``k_*``: conductivity (W/m/K) of nodes ``i - 1, i, i + 1``; ``rho_c``
    (J/m^3/K) of node ``i``; ``v`` the exhumation rate (m/s). Scalars, so
    that the drivers' loops over columns stay vectorisable.
    """
    r = 1.0 / (rho_c * dz * dz)
    km = 0.5 * (k_above + k_centre)
    kp = 0.5 * (k_centre + k_below)
    return _interior_bands(km, kp, r, v, dz, upwind)


@njit(cache=True, inline="always", error_model="numpy")
def _flux_base_row(k_above, k_centre, rho_c, v, base_flux, dz):
    """``(lower, diag, source)`` of the base row under a fixed heat flux (W/m^2; half control volume).

    The source (K/s) is the flux's; the caller adds heat production.
    """
    r = 1.0 / (rho_c * dz * dz)
    km = 0.5 * (k_above + k_centre)
    return 2.0 * km * r, -2.0 * km * r, 2.0 * base_flux / (rho_c * dz) + v * base_flux / k_centre


@njit(cache=True, inline="always", error_model="numpy")
def _interior_rhs(old, above_old, below_old, lower, diag, upper, source, explicit_dt, dt):
    """Right-hand side ``T_i + (1 - theta) dt (L T)_i + dt s_i`` of an interior row (K).

    ``above_old``, ``below_old``: ``T_{i-1}``, ``T_{i+1}`` before the step;
    ``explicit_dt = (1 - theta) dt`` (s).
    """
    return old + explicit_dt * (diag * old + lower * above_old + upper * below_old) + dt * source


@njit(cache=True, inline="always", error_model="numpy")
def _base_rhs(old, above_old, lower, diag, source, explicit_dt, dt):
    """Right-hand side of the fixed-flux base row (K)."""
    return old + explicit_dt * (diag * old + lower * above_old) + dt * source


@njit(cache=True, inline="always", error_model="numpy")
def _eliminate(lower, diag, upper, implicit_dt, c_above):
    """Thomas elimination of one row of ``I - theta dt L`` (``implicit_dt = theta dt``).

    Returns ``(a, inv, c)``: the row's sub-diagonal ``a``, the inverse pivot
    ``inv`` and the eliminated super-diagonal ``c``; the forward sweep is then
    ``x_i = (rhs_i - a x_{i-1}) inv`` and the back substitution
    ``T_i = x_i - c T_{i+1}``. ``c_above`` is ``c`` of the row above.
    """
    a = -implicit_dt * lower
    inv = 1.0 / (1.0 - implicit_dt * diag - a * c_above)
    return a, inv, -implicit_dt * upper * inv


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
        ``(L T)_i = lower_i T_{i-1} + diag_i T_i + upper_i T_{i+1}`` (1/s),
        source in K/s. Rows of fixed-temperature nodes are zero (the caller
        imposes the value).
    """
    ncol, n = conductivity.shape
    has_h = heat_production.shape[0] > 0
    lower = np.zeros((ncol, n))
    diag = np.zeros((ncol, n))
    upper = np.zeros((ncol, n))
    source = np.zeros((ncol, n))
    k, rc = conductivity, rho_c
    for j in range(ncol):
        for i in range(1, n - 1):
            lower[j, i], diag[j, i], upper[j, i] = _interior_row(k[j, i - 1], k[j, i], k[j, i + 1], rc[j, i],
                                                                 velocity[j], dz, upwind)
            source[j, i] = heat_production[j, i] / rc[j, i] if has_h else 0.0
        if base_is_flux:
            i = n - 1
            lower[j, i], diag[j, i], s = _flux_base_row(k[j, i - 1], k[j, i], rc[j, i], velocity[j], base_value[j], dz)
            source[j, i] = s + heat_production[j, i] / rc[j, i] if has_h else s
    return lower, diag, upper, source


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

    Rows are assembled and eliminated in one forward sweep, level by level
    with the columns innermost (contiguous, SIMD); the previous row's Thomas
    coefficients live in their own vectors (``cprev``, ``dprev``) so that the
    sweep carries no dependence through the big scratch; the back substitution
    does the same with the next row's solution. Column indices are unsigned so
    that numba emits no negative-index wraparound, which would keep the
    compiler from vectorising the sweeps across columns.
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
            lower, diag, upper = _interior_row(conductivity[i - 1, j], conductivity[i, j], conductivity[i + 1, j],
                                               rho_c[i, j], velocity[j], dz, upwind)
            s = heat_production[i, j] / rho_c[i, j] if has_h else 0.0
            rhs = _interior_rhs(temperature[i, j], temperature[i - 1, j], temperature[i + 1, j], lower, diag, upper,
                                s, e, dt)
            a, inv, c = _eliminate(lower, diag, upper, tdt, cprev[b])
            x = (rhs - a * dprev[b]) * inv
            cprev[b] = c
            dprev[b] = x
            cp[i, b] = c
            dd[i, b] = x
    i = n - 1
    for b in range(nb):   # base row: fixed temperature (identity) or fixed flux (half control volume)
        j = j0 + b
        if base_is_flux:
            lower, diag, s = _flux_base_row(conductivity[i - 1, j], conductivity[i, j], rho_c[i, j], velocity[j],
                                            base_value[j], dz)
            if has_h:
                s += heat_production[i, j] / rho_c[i, j]
            rhs = _base_rhs(temperature[i, j], temperature[i - 1, j], lower, diag, s, e, dt)
        else:
            lower = 0.0
            diag = 0.0
            rhs = base_value[j]
        a, inv, _ = _eliminate(lower, diag, 0.0, tdt, cprev[b])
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
    :func:`thermal_work`). Blocks of :data:`BLOCK` columns (:func:`_theta_block`)
    are spread over the numba threads; :func:`theta_update_serial` runs the
    same blocks on the calling thread.

    Parameters
    ----------
    temperature : ndarray, shape (nlev, ncol)
        Temperature (K), overwritten with the new one.
    conductivity, rho_c : ndarray, shape (nlev, ncol)
        Thermal conductivity (W/m/K) and ``rho c`` (J/m^3/K).
    heat_production : ndarray, shape (nlev, ncol) or (0, 0)
        Heat production (W/m^3); empty for none.
    velocity, top_temperature, base_value : ndarray, shape (ncol,)
        Exhumation rate (m/s), surface temperature (K), base temperature (K)
        or heat flux (W/m^2).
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


@njit(cache=True, error_model="numpy")
def theta_run(temperature, conductivity, rho_c, heat_production, velocity, dz, dt, theta, upwind,
              top_temperature, base_is_flux, base_value, nsteps):
    """``nsteps`` theta steps with fixed properties and rate, in place, in one call (numba).

    The rows and their elimination (:func:`_eliminate`) do not change between
    steps, so they are computed once; each step forms the right-hand side and
    substitutes forward and back, column by column. Every step equals a
    :func:`theta_update` step bit for bit (the same inline arithmetic). With
    ``theta = 0`` the system is the identity and the step is the right-hand
    side itself.

    Arrays are indexed ``[level, column]``, shape ``(nlev, ncol)``, in any
    memory layout: pass transposed views of column-major ``(ncol, nlev)``
    arrays for contiguous columns. Units and arguments as in
    :func:`theta_update`.
    """
    n, ncol = temperature.shape
    has_h = heat_production.shape[0] > 0
    tdt = theta * dt
    e = (1.0 - theta) * dt
    bands = np.zeros((ncol, 4, n))   # lower, diag, upper, source of every row
    factor = np.zeros((ncol, 3, n))  # a, inv, c of every row
    for j in range(ncol):
        c_above = -0.0
        for i in range(1, n):
            if i < n - 1:
                lower, diag, upper = _interior_row(conductivity[i - 1, j], conductivity[i, j], conductivity[i + 1, j],
                                                   rho_c[i, j], velocity[j], dz, upwind)
                s = heat_production[i, j] / rho_c[i, j] if has_h else 0.0
            elif base_is_flux:
                lower, diag, s = _flux_base_row(conductivity[i - 1, j], conductivity[i, j], rho_c[i, j], velocity[j],
                                                base_value[j], dz)
                if has_h:
                    s += heat_production[i, j] / rho_c[i, j]
                upper = 0.0
            else:
                lower = diag = upper = s = 0.0
            a, inv, c = _eliminate(lower, diag, upper, tdt, c_above)
            bands[j, 0, i], bands[j, 1, i], bands[j, 2, i], bands[j, 3, i] = lower, diag, upper, s
            factor[j, 0, i], factor[j, 1, i], factor[j, 2, i] = a, inv, c
            c_above = c
        factor[j, 2, 0] = -0.0
    forward = np.empty(n)
    for _ in range(nsteps):
        for j in range(ncol):
            band, fac = bands[j], factor[j]
            above_old = temperature[0, j]
            x = top_temperature[j]
            forward[0] = x
            for i in range(1, n - 1):
                old = temperature[i, j]
                rhs = _interior_rhs(old, above_old, temperature[i + 1, j], band[0, i], band[1, i], band[2, i],
                                    band[3, i], e, dt)
                above_old = old
                if theta == 0.0:
                    temperature[i - 1, j] = x
                    x = rhs
                else:
                    x = (rhs - fac[0, i] * x) * fac[1, i]
                    forward[i] = x
            i = n - 1
            if base_is_flux:
                rhs = _base_rhs(temperature[i, j], above_old, band[0, i], band[1, i], band[3, i], e, dt)
            else:
                rhs = base_value[j]
            if theta == 0.0:
                temperature[i - 1, j] = x
                temperature[i, j] = rhs
                continue
            x = (rhs - fac[0, i] * x) * fac[1, i]
            temperature[i, j] = x
            for i in range(n - 2, -1, -1):
                x = forward[i] - fac[2, i] * x
                temperature[i, j] = x


def theta_step(temperature, conductivity, rho_c, heat_production, velocity, dz, dt, theta, upwind,
               top_temperature, base_is_flux, base_value, *, parallel: ParallelPolicy | None = None):
    """Advance every column by one theta-scheme step and return the new temperature.

    Arguments as in :func:`operator_bands` (column-major, shape ``(ncol,
    nlev)``), plus ``temperature`` (ncol, nlev) in K, ``dt`` (s), ``theta``
    (0, 1/2 or 1) and ``top_temperature`` (ncol,) in K; ``base_value`` is the
    base temperature (K) or heat flux (W/m^2). No checks: callers validate
    (see :func:`thermal_step`). Runs :func:`theta_update` (or, below
    ``parallel.min_nodes`` nodes, :func:`theta_update_serial`; default policy
    :data:`litholab.parallel.DEFAULT`) on level-major copies.
    """
    policy = DEFAULT if parallel is None else parallel
    level_major = [np.ascontiguousarray(np.asarray(a, dtype=float).T) for a in (temperature, conductivity, rho_c)]
    heat = np.ascontiguousarray(heat_production.T) if heat_production.size else np.zeros((0, 0))
    t, k, rc = level_major
    kernel = theta_update if policy.pays(t.size, "nodes") else theta_update_serial
    kernel(t, k, rc, heat, np.ascontiguousarray(velocity, dtype=float), float(dz), float(dt), float(theta),
           bool(upwind), np.ascontiguousarray(top_temperature, dtype=float), bool(base_is_flux),
           np.ascontiguousarray(base_value, dtype=float), thermal_work(t.shape[0]))
    return np.ascontiguousarray(t.T)


def thermal_step(temperature, conductivity, rho_c, dt: float, dz: float, velocity, *, scheme: str = "implicit",
                 advection: str = "centred", top_temperature=ZERO_CELSIUS, base: str = "temperature",
                 base_value=ZERO_CELSIUS + 1300.0, heat_production=None, substep: bool = False,
                 parallel: ParallelPolicy | None = None) -> np.ndarray:
    """Advance a batch of columns by ``dt`` with validated inputs (public entry point).

    Parameters
    ----------
    temperature : array_like, shape (ncol, nlev)
        Temperature (K), finite, at least 3 levels.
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
    scheme : str
        A member of the registry family ``thermal_scheme`` (built in:
        ``"explicit"``, ``"implicit"``, ``"crank-nicolson"``).
    advection : {"centred", "upwind"}
        Advection discretisation.
    top_temperature : float or array_like (ncol,)
        Surface temperature (K), default 273.15 K (0 degC).
    base : {"temperature", "heat_flux"}
        Kind of base condition.
    base_value : float or array_like (ncol,)
        Base temperature (K; default 1573.15 K = 1300 degC) or basal heat flux
        (W/m^2, up into the column).
    heat_production : array_like (ncol, nlev), optional
        Radiogenic heat production (W/m^3), >= 0; None for none.
    substep : bool
        With the explicit scheme, split a step beyond the stability limit into
        equal stable sub-steps instead of refusing it.
    parallel : ParallelPolicy, optional
        When the step runs on numba's threads (default
        :data:`litholab.parallel.DEFAULT`: from ``min_nodes`` nodes).

    Returns
    -------
    ndarray, shape (ncol, nlev)
        Temperature after the step (K).

    Raises
    ------
    ValueError
        Bad input, or an explicit step beyond the stability limit without ``substep``.

    Examples
    --------
    >>> T = 273.15 + np.linspace(0.0, 100.0, 11)[None, :]
    >>> k = np.full_like(T, 2.0); rc = np.full_like(T, 2.0e6)
    >>> T1 = thermal_step(T, k, rc, 3.15e10, 100.0, 0.0, base_value=373.15)
    >>> bool(np.allclose(T1, T))   # a linear profile is steady without advection
    True
    >>> thermal_step(T, k, rc, 1e10, 100.0, 0.0, scheme="explicit")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: explicit thermal scheme: time step dt = 1e+10 s exceeds its stability limit dt_max = 5e+09 s (kappa...
    """
    theta = scheme_theta(scheme, "scheme")
    check_name("column_heat_advection", advection, "advection")
    check_name("column_base", base, "base")
    temperature = check_finite("temperature", np.atleast_2d(temperature), "K")
    if temperature.shape[1] < 3:
        raise ValueError(f"temperature must have at least 3 levels, got shape {temperature.shape}")
    shape = temperature.shape
    conductivity = check_positive("conductivity", check_shape("conductivity", np.atleast_2d(conductivity), shape),
                                  "W m-1 K-1")
    rho_c = check_positive("rho_c", check_shape("rho_c", np.atleast_2d(rho_c), shape), "J m-3 K-1")
    dt = float(check_positive("dt", dt, "s"))
    dz = float(check_positive("dz", dz, "m"))
    ncol = shape[0]
    velocity = np.broadcast_to(check_finite("velocity", velocity, "m s-1"), (ncol,)).astype(float)
    top = np.broadcast_to(check_finite("top_temperature", top_temperature, "K"), (ncol,)).astype(float)
    bval = np.broadcast_to(check_finite("base_value", base_value, "K" if base == "temperature" else "W m-2"),
                           (ncol,)).astype(float)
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
                         top, base == "heat_flux", bval, parallel=parallel)
    return out


#: Discretisations of the advection term ``v dT/dz`` (family ``column_heat_advection``).
ADVECTION_SCHEMES = register_names("column_heat_advection", {
    "centred": "centred differences of v dT/dz: second order, may oscillate at a cell Peclet number > 2",
    "upwind": "upwind differences of v dT/dz: first order, bounded with the implicit scheme at any rate"})
#: Kinds of base boundary condition (family ``column_base``).
BASE_CONDITIONS = register_names("column_base", {
    "temperature": "a fixed temperature at the column base (K)",
    "heat_flux": "a fixed heat flux into the column base (W/m^2)"})
