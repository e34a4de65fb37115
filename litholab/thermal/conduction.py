"""Implicit 2D heat conduction on the basic nodes of the staggered grid.

Temperature lives on the basic nodes (cell corners, Gerya 2010, ch. 10), shape
``(ny + 1, nx + 1)``. The energy equation

    rho c (dT/dt + v . grad T) = div(k grad T) + H

is discretised by finite volumes around each basic node (boundary nodes own a
half or quarter cell), so that heat is conserved exactly: the change of
``sum(V rho c T)`` equals the heat produced plus the heat entering through the
sides. Face conductivities are the arithmetic mean of the two nodes'. The
optional advection term is centred (second order; use it where the cell Peclet
number ``|v| dx / kappa`` stays below about 2, or carry temperature on markers).

Time stepping is the theta method: ``"explicit"`` (theta = 0, refused past its
stability limit), ``"crank-nicolson"`` (theta = 1/2) and ``"implicit"``
(backward Euler, theta = 1; ``dt = inf`` gives the steady state). Matrices are
assembled from index arrays (COO -> CSR). With ``solver="auto"`` a step whose
matrix is diagonally dominant enough (:data:`JACOBI_MAX_COUPLING`: a step of
at most a few diffusion times of a cell) is solved first by flexible GMRES
preconditioned by its diagonal (the ``"jacobi"`` back end), from the old
temperature, for at most :data:`JACOBI_MAX_ITERATIONS` iterations to :data:`JACOBI_RTOL`;
otherwise, and when that does not converge, by a sparse direct solver
(SciPy's SuperLU or pypardiso) to :data:`HEAT_RTOL`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from litholab.grid import StaggeredGrid
from litholab.linalg import SolverError, SolverWorkspace, resolve_backend, solve_linear
from litholab.theta import theta as scheme_theta
from litholab.validation import check_finite, check_positive, check_shape

from .boundary import ThermalBC, side_index

#: Relative residual every heat solve reaches (row-equilibrated, :func:`litholab.linalg.solve_linear`).
HEAT_RTOL = 1e-8
#: Largest ratio of a row's off-diagonal sum to its diagonal for which ``"auto"`` tries the diagonal
#: preconditioner first: the preconditioned matrix's eigenvalues then lie within ``1 +- 0.95``
#: (Gershgorin), a condition number of at most 39; where FGMRES does not reach :data:`JACOBI_RTOL`
#: within :data:`JACOBI_MAX_ITERATIONS` the direct solve takes over.
JACOBI_MAX_COUPLING = 0.95
#: Iterations of that first attempt before the direct solve takes over.
JACOBI_MAX_ITERATIONS = 60
#: Relative residual of the diagonal attempt: below :data:`HEAT_RTOL`, at the round-off a direct solve
#: leaves, because the energy balance of the step (``sum(V rho c dT)`` against the sources and the
#: side fluxes) carries the residual of the solve.
JACOBI_RTOL = 1e-13


@dataclass
class HeatSolution:
    """Result of one conduction step.

    Attributes
    ----------
    temperature : ndarray
        New temperature on the basic nodes, shape ``(ny + 1, nx + 1)`` (K).
    change : ndarray
        ``temperature - old temperature`` (K): the increment a model applies.
    dt : float
        The time step taken (s).
    scheme : str
        The scheme used.
    """

    temperature: np.ndarray
    change: np.ndarray
    dt: float
    scheme: str


def control_volumes(grid: StaggeredGrid) -> tuple[np.ndarray, np.ndarray]:
    """Widths ``(wx, wy)`` of the basic nodes' control volumes (m).

    Interior nodes own a full cell width, boundary nodes half of it.

    Examples
    --------
    >>> g = StaggeredGrid(2, 2, 2.0, 2.0)
    >>> control_volumes(g)[0]
    array([0.5, 1. , 0.5])
    """
    wx = np.full(grid.nx + 1, grid.dx)
    wx[[0, -1]] = 0.5 * grid.dx
    wy = np.full(grid.ny + 1, grid.dy)
    wy[[0, -1]] = 0.5 * grid.dy
    return wx, wy


def node_volumes(grid: StaggeredGrid) -> np.ndarray:
    """Area of each basic node's control volume, shape ``(ny + 1, nx + 1)`` (m^2 per m)."""
    wx, wy = control_volumes(grid)
    return wy[:, None] * wx[None, :]


def _basic(grid: StaggeredGrid, name: str, value, units: str, *, positive: bool) -> np.ndarray:
    """Validate a basic-node field given as a scalar or an array of the basic shape."""
    shape = grid.shape("basic")
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0:
        arr = np.full(shape, float(arr))
    check_shape(name, arr, shape)
    if positive:
        check_positive(name, arr, units)
    else:
        check_finite(name, arr, units)
    return arr


def conduction_operator(
    grid: StaggeredGrid,
    conductivity: np.ndarray,
    bc: ThermalBC,
    *,
    rho_c: np.ndarray | None = None,
    velocity: tuple[np.ndarray, np.ndarray] | None = None,
) -> tuple[sp.csr_matrix, np.ndarray]:
    """Assemble the heat operator ``L`` and boundary source ``s`` (W/m^3).

    ``L @ T + s`` is ``div(k grad T) - rho c v . grad T`` at every basic node
    (flattened row-major), with the fixed-flux and insulating sides built in.
    Rows of fixed-temperature nodes are assembled like the others; the time
    stepper replaces them. No input checks (see :func:`solve_heat`).

    Parameters
    ----------
    grid : StaggeredGrid
    conductivity : ndarray
        Thermal conductivity on the basic nodes (W/m/K).
    bc : ThermalBC
    rho_c : ndarray, optional
        Volumetric heat capacity on the basic nodes (J/m^3/K); needed with ``velocity``.
    velocity : (ndarray, ndarray), optional
        ``(vx, vy)`` on the basic nodes (m/s) for the centred advection term.

    Returns
    -------
    L : scipy.sparse.csr_matrix
        Shape ``(n, n)`` with ``n = (ny + 1) (nx + 1)`` (W/m^3/K).
    s : ndarray
        Shape ``(n,)`` (W/m^3).
    """
    ny1, nx1 = grid.shape("basic")
    n = ny1 * nx1
    k = conductivity
    wx, wy = control_volumes(grid)
    idx = np.arange(n).reshape(ny1, nx1)
    rows, cols, vals = [], [], []

    def couple(a, b, g, wa, wb):
        # flux g (T_b - T_a) leaves b's control volume and enters a's
        a, b, g = a.ravel(), b.ravel(), g.ravel()
        wa, wb = wa.ravel(), wb.ravel()
        rows.extend((a, a, b, b))
        cols.extend((a, b, b, a))
        vals.extend((-g / wa, g / wa, -g / wb, g / wb))

    gx = 0.5 * (k[:, :-1] + k[:, 1:]) / grid.dx
    couple(idx[:, :-1], idx[:, 1:], gx, np.broadcast_to(wx[:-1], gx.shape), np.broadcast_to(wx[1:], gx.shape))
    gy = 0.5 * (k[:-1, :] + k[1:, :]) / grid.dy
    couple(idx[:-1, :], idx[1:, :], gy, np.broadcast_to(wy[:-1, None], gy.shape),
           np.broadcast_to(wy[1:, None], gy.shape))

    source = np.zeros((ny1, nx1))
    normal_gradient = {}
    for name in ("left", "right", "bottom", "top"):
        side = bc.side(name)
        if side.is_fixed:
            continue
        q = bc.along(grid, name, side.flux_in())
        s_idx = side_index(name)
        width = wx[0] if name in ("left", "right") else wy[0]
        source[s_idx] += q / width
        # -k dT/dn_out = q_in  =>  dT/dx (left) = -q/k, dT/dx (right) = +q/k, likewise in y
        sign = -1.0 if name in ("left", "bottom") else 1.0
        normal_gradient[name] = sign * q / k[s_idx]

    if velocity is not None:
        vx, vy = velocity
        m = rho_c
        # interior centred differences in x
        cx = (-m * vx / (2.0 * grid.dx))[:, 1:-1]
        rows.extend((idx[:, 1:-1].ravel(), idx[:, 1:-1].ravel()))
        cols.extend((idx[:, 2:].ravel(), idx[:, :-2].ravel()))
        vals.extend((cx.ravel(), -cx.ravel()))
        cy = (-m * vy / (2.0 * grid.dy))[1:-1, :]
        rows.extend((idx[1:-1, :].ravel(), idx[1:-1, :].ravel()))
        cols.extend((idx[2:, :].ravel(), idx[:-2, :].ravel()))
        vals.extend((cy.ravel(), -cy.ravel()))
        # boundary nodes: the normal gradient is the one the flux condition imposes
        for name, grad in normal_gradient.items():
            s_idx = side_index(name)
            v = vx if name in ("left", "right") else vy
            source[s_idx] -= m[s_idx] * v[s_idx] * grad
    L = sp.coo_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n)
    ).tocsr()
    return L, source.ravel()


def stable_dt(grid: StaggeredGrid, conductivity, rho_c) -> float:
    """Largest stable time step of the explicit scheme (s).

    ``dt <= min(rho c / |L_ii|)`` over the nodes, where ``L_ii`` is the diagonal
    of the conduction operator: for uniform properties the 2D limit
    ``kappa dt (1/dx^2 + 1/dy^2) <= 1/2``.

    Examples
    --------
    >>> g = StaggeredGrid(10, 10, 1.0, 1.0)
    >>> round(stable_dt(g, 1.0, 1.0), 12)
    0.0025
    """
    k = _basic(grid, "conductivity", conductivity, "W m-1 K-1", positive=True)
    m = _basic(grid, "rho_c", rho_c, "J m-3 K-1", positive=True)
    L, _ = conduction_operator(grid, k, ThermalBC())
    return float(np.min(m.ravel() / np.abs(L.diagonal())))


def solve_heat(
    grid: StaggeredGrid,
    temperature,
    dt: float,
    *,
    conductivity,
    rho_c,
    heat_production=0.0,
    bc: ThermalBC | None = None,
    scheme: str = "implicit",
    velocity: tuple | None = None,
    solver="auto",
) -> HeatSolution:
    """Advance temperature on the basic nodes by one time step.

    Parameters
    ----------
    grid : StaggeredGrid
    temperature : array_like
        Temperature on the basic nodes, shape ``(ny + 1, nx + 1)`` (K).
    dt : float
        Time step (s), > 0; ``numpy.inf`` with ``scheme="implicit"`` solves for
        the steady state.
    conductivity : float or array_like
        Thermal conductivity on the basic nodes (W/m/K), > 0.
    rho_c : float or array_like
        Volumetric heat capacity rho * c on the basic nodes (J/m^3/K), > 0.
    heat_production : float or array_like, optional
        Heat sources on the basic nodes (W/m^3): radiogenic, shear and
        adiabatic heating summed (see :mod:`litholab.thermal.sources`).
    bc : ThermalBC, optional
        Boundary conditions (default: insulating on every side).
    scheme : str, optional
        ``"implicit"`` (default), ``"crank-nicolson"`` or ``"explicit"``.
    velocity : (array_like, array_like), optional
        ``(vx, vy)`` on the basic nodes (m/s): adds centred advection
        ``-rho c v . grad T`` (for Eulerian temperature transport).
    solver : str or SolverWorkspace, optional
        Linear-solver back end (:func:`litholab.linalg.solve_linear`; family
        ``linear_solver``): ``"superlu"`` (SciPy), ``"pardiso"`` (pypardiso),
        ``"jacobi"`` (FGMRES on the diagonal alone) or ``"auto"`` (the diagonal
        first where the step's matrix is diagonally dominant enough, see the
        module docstring, then pardiso when installed, except for small
        systems); or a :class:`~litholab.linalg.SolverWorkspace` that keeps the
        factorisation between the direct solves of a run (its ``"auto"`` tries
        the diagonal first as well).

    Returns
    -------
    HeatSolution

    Raises
    ------
    ValueError
        On a wrong shape, a non-positive conductivity or heat capacity, a NaN
        temperature, an unknown scheme, or an explicit ``dt`` past its
        stability limit (the message gives the limit).

    Examples
    --------
    Steady conduction between 0 and 100 K is linear:

    >>> g = StaggeredGrid(4, 4, 1.0, 1.0)
    >>> bc = ThermalBC(bottom=("temperature", 100.0), top=("temperature", 0.0))
    >>> s = solve_heat(g, np.zeros((5, 5)), np.inf, conductivity=3.0, rho_c=3e6, bc=bc)
    >>> s.temperature[:, 2]
    array([100.,  75.,  50.,  25.,   0.])
    """
    theta = scheme_theta(scheme)
    shape = grid.shape("basic")
    T = check_finite("temperature", check_shape("temperature", temperature, shape), "K")
    k = _basic(grid, "conductivity", conductivity, "W m-1 K-1", positive=True)
    m = _basic(grid, "rho_c", rho_c, "J m-3 K-1", positive=True)
    H = _basic(grid, "heat_production", heat_production, "W m-3", positive=False)
    dt = float(check_positive("dt", dt, "s")) if np.isfinite(dt) else float(dt)
    if not dt > 0:
        raise ValueError(f"dt must be > 0 s, got {dt!r}")
    if not np.isfinite(dt) and theta != 1.0:
        raise ValueError(f"dt = inf (steady state) needs scheme 'implicit', got scheme {scheme!r}")
    if velocity is not None:
        velocity = tuple(check_finite(n, check_shape(n, v, shape), "m s-1") for n, v in zip(("vx", "vy"), velocity))
    if theta == 0.0:
        limit = stable_dt(grid, k, m)
        if dt > limit * (1.0 + 1e-12):
            raise ValueError(
                f"dt must be <= {limit:.6g} s for the explicit scheme "
                f"(kappa dt (1/dx^2 + 1/dy^2) <= 1/2), got {dt!r}; use 'implicit' or a smaller step"
            )
    bc = bc or ThermalBC()
    diagonal_first = (solver.solver if isinstance(solver, SolverWorkspace) else solver) == "auto"
    backend = resolve_backend(solver, T.size)
    new = _theta_step(grid, T, dt, k, m, H, bc, theta, velocity, backend, diagonal_first)
    if not np.all(np.isfinite(new)):
        raise ValueError("the heat solve produced non-finite temperatures; check dt and the material properties")
    return HeatSolution(new, new - T, dt, scheme)


def _theta_step(grid, T, dt, k, m, H, bc, theta, velocity, backend, diagonal_first=False) -> np.ndarray:
    """The theta-method step without input checks (inputs validated by the caller).

    ``diagonal_first``: try the ``"jacobi"`` back end from the old temperature
    when the matrix is diagonally dominant enough (:func:`_coupling`), then ``backend``.
    """
    shape = T.shape
    L, s = conduction_operator(grid, k, bc, rho_c=m, velocity=velocity)
    fixed, values = bc.fixed_nodes(grid)
    fixed, values = fixed.ravel(), values.ravel()
    t = T.ravel()
    mdt = m.ravel() / dt if np.isfinite(dt) else np.zeros(t.size)
    rhs = mdt * t + H.ravel() + s
    if theta < 1.0:
        rhs += (1.0 - theta) * (L @ t)
    if theta == 0.0:
        new = rhs / mdt
    else:
        free = (~fixed).astype(float)
        K = (sp.diags(free) @ (sp.diags(mdt) - theta * L) + sp.diags(fixed.astype(float))).tocsr()
        K.eliminate_zeros()
        b = np.where(fixed, values, rhs)
        new = None
        if diagonal_first and _coupling(K) <= JACOBI_MAX_COUPLING:
            try:
                new, _ = solve_linear(K, b, solver="jacobi", rtol=JACOBI_RTOL, max_iterations=JACOBI_MAX_ITERATIONS,
                                      x0=np.where(fixed, values, t))
            except SolverError:
                new = None
        if new is None:
            new, _ = solve_linear(K, b, solver=backend, rtol=HEAT_RTOL)
    new = np.where(fixed, values, new)
    return new.reshape(shape)


def _coupling(matrix: sp.csr_matrix) -> float:
    """Largest ratio of a row's off-diagonal absolute sum to its diagonal (0: diagonal; inf: a zero diagonal)."""
    diagonal = np.abs(matrix.diagonal())
    off = np.asarray(abs(matrix).sum(axis=1)).ravel() - diagonal
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(diagonal > 0, off / diagonal, np.inf)
    return float(ratio.max(initial=0.0))
