"""Assembly of the 2D staggered-grid Stokes system (Gerya 2010, ch. 7).

Unknowns, in this order: all ``vx`` nodes ``(ny, nx + 1)``, all ``vy`` nodes
``(ny + 1, nx)`` and the scaled pressure ``P' = P / K`` at the cell centres
``(ny, nx)``, each block flattened row-major. ``K = 2 eta_min / (dx + dy)`` is
Gerya's pressure scale (continuity rows are multiplied by it too), which keeps
the momentum and continuity blocks of one magnitude.

Equations:

* x-momentum at interior vx nodes and y-momentum at interior vy nodes,
  ``d(2 eta dv_i/dx_i)/dx_i + d(eta (dvx/dy + dvy/dx))/dx_j - dP/dx_i = -f_i``
  with the normal viscosity ``eta_pressure`` at the cell centres and the shear
  viscosity ``eta_basic`` at the basic nodes;
* continuity ``dvx/dx + dvy/dy = 0`` in every cell but one, whose row fixes
  the pressure constant;
* identity rows ``v = v_boundary`` for the normal velocity on each side,
  or, on an open side (bottom, top), the normal-stress row
  ``-P + 2 eta dv_n/dn - k dt v_out = -(t0 + k w)`` at the first row of cells
  inside it (``t0`` the prescribed traction, ``k`` the Winkler stiffness and
  ``w`` the deflection so far, zero for a plain traction side; the term in
  ``dt`` makes the restoring stress implicit in the coming step), divided by
  ``dy`` to the momentum rows' scale. No continuity row is then given up for
  the pressure constant: the traction fixes it. A plate of flexural
  rigidity ``D`` on the bottom's foundation adds ``D d^4 w_new / dx^4`` to the
  restoring stress (``w_new = w - dt vy``, implicit like the Winkler term),
  the five-point difference along the bottom's vy nodes, mirrored at the left
  and right sides.

Tangential velocities beyond a side are ghost values: free slip mirrors the
inner value (``dv_t/dn = 0``); no slip uses the quadratic extrapolation
``v_ghost = 8/3 v_wall - 2 v_0 + 1/3 v_1`` through the wall value, second
order at the wall (so that plane Poiseuille flow is exact); on an open
free-slip side the shear stress ``eta (dv_t/dn + dv_n/dt)`` is zero (the
normal velocity varies along it). A friction side
mirrors like free slip and adds the wall's shear stress on the nodes next to
it: a drag ``beta`` (Pa s/m, :mod:`litholab.stokes.friction`) on the wall's
slip, in series with the half cell of viscosity ``eta_w`` (the basic node on
the wall) between the wall and the node, ``tau = t (v_0 - v_wall)`` with
``t = beta / (1 + beta h / (2 eta_w))``: ``beta -> inf`` is no slip at the
wall, ``beta = 0`` free slip.

The free-surface stabilisation (Kaus et al. 2010) adds
``theta dt g (vx drho/dx + vy drho/dy)`` to the y-momentum rows: the body
force is evaluated with the density advected to ``t + theta dt``.

One numba kernel writes the COO triplets; they are summed into CSR on a
pattern kept between calls (consecutive steps assemble the same triplets).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numba import njit

from ..grid import StaggeredGrid
from .boundary import BoundaryValues


@dataclass(frozen=True)
class Layout:
    """Numbering of the unknowns of the Stokes system on one grid.

    Attributes
    ----------
    nx, ny : int
        Cells in x and y.
    n_vx, n_vy, n_p : int
        Number of vx, vy and pressure unknowns.
    """

    nx: int
    ny: int

    @property
    def n_vx(self) -> int:
        """Number of vx nodes, ``ny * (nx + 1)``."""
        return self.ny * (self.nx + 1)

    @property
    def n_vy(self) -> int:
        """Number of vy nodes, ``(ny + 1) * nx``."""
        return (self.ny + 1) * self.nx

    @property
    def n_p(self) -> int:
        """Number of pressure nodes, ``ny * nx``."""
        return self.ny * self.nx

    @property
    def size(self) -> int:
        """Total number of unknowns."""
        return self.n_vx + self.n_vy + self.n_p

    def vx(self, i, j):
        """Unknown index of ``vx[i, j]``."""
        return i * (self.nx + 1) + j

    def vy(self, i, j):
        """Unknown index of ``vy[i, j]``."""
        return self.n_vx + i * self.nx + j

    def p(self, i, j):
        """Unknown index of ``P'[i, j]``."""
        return self.n_vx + self.n_vy + i * self.nx + j

    def split(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Split a solution vector into ``vx``, ``vy`` and ``P'`` arrays."""
        a, b = self.n_vx, self.n_vx + self.n_vy
        return (x[:a].reshape(self.ny, self.nx + 1), x[a:b].reshape(self.ny + 1, self.nx),
                x[b:].reshape(self.ny, self.nx))


def csr_from_triplets(n: int, rows: np.ndarray, cols: np.ndarray, vals: np.ndarray, key=None) -> sp.csr_matrix:
    """The ``n x n`` CSR matrix of COO triplets: duplicates summed, exact zeros left out.

    The pattern (and the slot of every triplet in it) is kept for the next
    call with the same triplets, as consecutive steps of a run assemble. A
    caller whose ``rows`` and ``cols`` are a function of a hashable ``key``
    alone passes it, and the triplets are then not compared.
    """
    keep = vals != 0.0
    pattern = _pattern(n, rows, cols, keep, key)
    data = np.bincount(pattern.slot, weights=vals[keep], minlength=pattern.indices.size)
    matrix = sp.csr_matrix((data, pattern.indices, pattern.indptr), shape=(n, n), copy=False)
    matrix.has_sorted_indices = True
    return matrix


@dataclass(frozen=True)
class _Pattern:
    """A CSR sparsity pattern and, for each kept triplet, the slot of ``data`` it adds to (internal)."""

    rows: np.ndarray
    cols: np.ndarray
    keep: np.ndarray
    slot: np.ndarray
    indptr: np.ndarray
    indices: np.ndarray
    key: object = None


#: Recently used patterns: consecutive steps of a run assemble the same triplets.
_PATTERNS: list[_Pattern] = []
_MAX_PATTERNS = 2


def _pattern(n: int, rows: np.ndarray, cols: np.ndarray, keep: np.ndarray, key=None) -> _Pattern:
    """The pattern of the triplets ``(rows, cols)[keep]``, reused when the same triplets come again."""
    for k, p in enumerate(_PATTERNS):
        if (p.rows.size == rows.size and p.indptr.size == n + 1 and np.array_equal(p.keep, keep)
                and ((key is not None and p.key == key)
                     or (np.array_equal(p.rows, rows) and np.array_equal(p.cols, cols)))):
            _PATTERNS.insert(0, _PATTERNS.pop(k))
            return p
    linear = rows[keep].astype(np.int64) * n + cols[keep]
    unique, slot = np.unique(linear, return_inverse=True)
    indptr = np.zeros(n + 1, dtype=np.int32)
    np.cumsum(np.bincount(unique // n, minlength=n), out=indptr[1:])
    small = np.int32 if n < 2**31 else np.int64
    p = _Pattern(rows.astype(small), cols.astype(small), keep.copy(), slot.ravel().astype(small), indptr,
                 (unique % n).astype(np.int32), key)
    _PATTERNS.insert(0, p)
    del _PATTERNS[_MAX_PATTERNS:]
    return p


def pressure_scale(grid: StaggeredGrid, eta_min: float) -> float:
    """Gerya's pressure scale ``K = 2 eta_min / (dx + dy)`` (Pa s / m)."""
    return 2.0 * eta_min / (grid.dx + grid.dy)


def assemble(grid: StaggeredGrid, eta_basic: np.ndarray, eta_pressure: np.ndarray, force_x: np.ndarray,
             force_y: np.ndarray, bv: BoundaryValues, *, kcont: float, pressure_cell: tuple[int, int],
             pressure_value: float = 0.0, fssa_drho_dx: np.ndarray | None = None,
             fssa_drho_dy: np.ndarray | None = None,
             wall_drag: dict | None = None, winkler_deflection: dict | None = None,
             dt: float | None = None) -> tuple[sp.csr_matrix, np.ndarray, Layout]:
    """Assemble the Stokes matrix and right-hand side.

    Inputs are validated by :func:`litholab.stokes.solve_stokes`; this kernel
    does not check them.

    Parameters
    ----------
    grid : StaggeredGrid
        The grid.
    eta_basic : ndarray (ny + 1, nx + 1)
        Shear viscosity at the basic nodes (Pa s).
    eta_pressure : ndarray (ny, nx)
        Normal viscosity at the cell centres (Pa s).
    force_x : ndarray (ny, nx + 1)
        Body force density on the vx nodes (N/m^3).
    force_y : ndarray (ny + 1, nx)
        Body force density on the vy nodes (N/m^3), e.g. ``-rho g``.
    bv : BoundaryValues
        Resolved boundary conditions.
    kcont : float
        Pressure scale ``K`` (Pa s / m).
    pressure_cell : tuple of int
        Cell ``(iy, ix)`` whose continuity row fixes the pressure.
    pressure_value : float
        Pressure there (Pa).
    fssa_drho_dx, fssa_drho_dy : ndarray (ny + 1, nx), optional
        ``theta dt g drho/dx`` and ``theta dt g drho/dy`` on the vy nodes
        (N s m^-4): the stabilisation coefficients.
    wall_drag : dict, optional
        ``{side: beta}``, the drag coefficient (Pa s/m) of a friction side on
        its tangential nodes (``nx + 1`` on bottom/top, ``ny + 1`` on
        left/right): the wall's shear stress on the material is ``beta``
        times the slip on the wall (in series with the half cell next to it,
        see the module docstring). Sides left out have none.
    winkler_deflection : dict, optional
        ``{side: w}``: the outward deflection so far (m, ``nx`` values) of
        each Winkler side; zero where left out.
    dt : float, optional
        The coming step (s), needed by a Winkler side's implicit restoring stress.

    Returns
    -------
    matrix : scipy.sparse.csr_matrix
        The system matrix (not equilibrated).
    rhs : ndarray
        The right-hand side.
    layout : Layout
        The numbering of the unknowns.
    """
    nx, ny = grid.nx, grid.ny
    L = Layout(nx, ny)
    fssa = fssa_drho_dx is not None
    empty = np.zeros((1, 1))
    along = {"top": nx + 1, "bottom": nx + 1, "left": ny + 1, "right": ny + 1}
    drag = {side: np.zeros(n) for side, n in along.items()}
    for side, beta in (wall_drag or {}).items():
        drag[side] = np.asarray(beta, dtype=float)
    deflection = winkler_deflection or {}
    held, stiff = {}, {}
    for side in ("bottom", "top"):
        k = np.asarray(getattr(bv, f"winkler_{side}"), dtype=float) if bv.open else np.zeros(nx)
        w = np.asarray(deflection.get(side, np.zeros(nx)), dtype=float)
        t0 = np.asarray(getattr(bv, f"traction_{side}"), dtype=float) if bv.open else np.zeros(nx)
        held[side] = t0 + k * w
        stiff[side] = k * (float(dt) if dt is not None else 0.0)
    rigidity = float(bv.flexure_bottom) if bv.open.get("bottom", False) else 0.0
    flex = rigidity * (float(dt) if dt is not None else 0.0) / float(grid.dx) ** 4
    if rigidity > 0:
        held["bottom"] = held["bottom"] + rigidity * fourth_difference(
            np.asarray(deflection.get("bottom", np.zeros(nx)), dtype=float)) / float(grid.dx) ** 4
    open_bottom, open_top = bool(bv.open.get("bottom", False)), bool(bv.open.get("top", False))
    fix_pressure = not any(bv.open.values())
    rows, cols, vals, rhs = _triplets(
        nx, ny, float(grid.dx), float(grid.dy), np.ascontiguousarray(eta_basic, dtype=float),
        np.ascontiguousarray(eta_pressure, dtype=float), np.ascontiguousarray(force_x, dtype=float),
        np.ascontiguousarray(force_y, dtype=float), float(kcont),
        bool(bv.no_slip["top"]), bool(bv.no_slip["bottom"]), bool(bv.no_slip["left"]), bool(bv.no_slip["right"]),
        np.asarray(bv.vx_wall_top, dtype=float), np.asarray(bv.vx_wall_bottom, dtype=float),
        np.asarray(bv.vy_wall_left, dtype=float), np.asarray(bv.vy_wall_right, dtype=float),
        np.asarray(bv.vx_left, dtype=float), np.asarray(bv.vx_right, dtype=float),
        np.asarray(bv.vy_bottom, dtype=float), np.asarray(bv.vy_top, dtype=float),
        fssa, np.ascontiguousarray(fssa_drho_dx if fssa else empty, dtype=float),
        np.ascontiguousarray(fssa_drho_dy if fssa else empty, dtype=float),
        int(pressure_cell[0]) % ny if fix_pressure else -1, int(pressure_cell[1]) % nx, float(pressure_value),
        drag["top"], drag["bottom"], drag["left"], drag["right"],
        open_bottom, open_top, held["bottom"], held["top"], stiff["bottom"], stiff["top"], flex)
    # the triplets' rows and columns depend on the grid's shape, the wall kinds, the open sides, the
    # pressure cell, whether the stabilisation and the base's plate are on, nothing else
    key = ("stokes", nx, ny, *(bool(bv.no_slip[side]) for side in ("top", "bottom", "left", "right")),
           open_bottom, open_top, int(pressure_cell[0]) % ny if fix_pressure else -1, int(pressure_cell[1]) % nx,
           fssa, flex > 0)
    return csr_from_triplets(L.size, rows, cols, vals, key), rhs, L


def fourth_difference(w: np.ndarray) -> np.ndarray:
    """``w[j-2] - 4 w[j-1] + 6 w[j] - 4 w[j+1] + w[j+2]`` along a side, mirrored at its ends.

    The ghosts beyond each end mirror the values inside about the box's side
    (``w[-1] = w[0]``, ``w[-2] = w[1]``): zero slope and zero shear force
    there. Divided by ``dx^4`` it is ``d^4 w / dx^4``.

    Examples
    --------
    >>> fourth_difference(np.array([0.0, 0.0, 1.0, 0.0, 0.0]))
    array([ 1., -4.,  6., -4.,  1.])
    >>> fourth_difference(np.array([1.0, 0.0, 0.0, 0.0]))  # the ghosts mirror the end: w[-1] = w[0]
    array([ 2., -3.,  1.,  0.])
    """
    p = np.pad(np.asarray(w, dtype=float), 2, mode="symmetric")
    return p[:-4] - 4.0 * p[1:-3] + 6.0 * p[2:-2] - 4.0 * p[3:-1] + p[4:]


@njit(cache=True)
def _triplets(nx, ny, dx, dy, eta_b, eta_p, force_x, force_y, kcont, ns_top, ns_bottom, ns_left, ns_right,
              vx_wall_top, vx_wall_bottom, vy_wall_left, vy_wall_right, vx_left, vx_right, vy_bottom, vy_top,
              fssa, fssa_dx, fssa_dy, pi, pj, pressure_value, drag_top, drag_bottom, drag_left, drag_right,
              open_bottom, open_top, held_bottom, held_top, stiff_bottom, stiff_top, flex_bottom):
    """COO triplets and right-hand side of the Stokes system (the equations of the module docstring).

    Tangential neighbours beyond a side are ghosts: free slip mirrors the
    node itself; no slip is ``8/3 v_wall - 2 v_0 + 1/3 v_1`` (the wall term
    goes to the right-hand side). A wall drag ``beta`` (zero but on friction
    sides) adds ``-t (v_0 - v_wall) / h`` to the rows next to the side
    (``h`` the spacing across it, ``t`` of the module docstring): it joins
    the diagonal, so the pattern is that of free slip. An open side's row
    holds ``held`` (``t0 + k w``, Pa) and ``stiff`` (``k dt``, Pa s/m) per
    cell; ``pi < 0`` fixes no pressure cell. ``flex_bottom`` (``D dt / dx^4``,
    Pa s/m) couples the open bottom's vy nodes by the plate's five-point
    difference, the ghosts folded onto the mirrored nodes.
    """
    n_vx, n_vy = ny * (nx + 1), (ny + 1) * nx
    n = n_vx + n_vy + ny * nx
    cap = ny * (nx - 1) * 13 + (ny - 1) * nx * 17 + 4 * ny * nx + 2 * (ny + nx) + 9 * nx + 1
    rows = np.empty(cap, dtype=np.int64)
    cols = np.empty(cap, dtype=np.int64)
    vals = np.empty(cap)
    rhs = np.zeros(n)
    m = 0
    dxx, dyy, dxy = dx * dx, dy * dy, dx * dy

    # x-momentum at interior vx nodes
    for i in range(ny):
        for j in range(1, nx):
            r = i * (nx + 1) + j
            c_r = 2.0 * eta_p[i, j] / dxx
            c_l = 2.0 * eta_p[i, j - 1] / dxx
            c_t = eta_b[i + 1, j] / dyy
            c_b = eta_b[i, j] / dyy
            x_t = eta_b[i + 1, j] / dxy
            x_b = eta_b[i, j] / dxy
            m = _put(rows, cols, vals, m, r, r + 1, c_r)
            m = _put(rows, cols, vals, m, r, r - 1, c_l)
            diag = -(c_r + c_l + c_t + c_b)
            if i == ny - 1 and drag_top[j] > 0.0:
                d, q = _wall_drag(drag_top[j], eta_b[i + 1, j], dy, vx_wall_top[j])
                diag -= d
                rhs[r] -= q
            if i == 0 and drag_bottom[j] > 0.0:
                d, q = _wall_drag(drag_bottom[j], eta_b[i, j], dy, vx_wall_bottom[j])
                diag -= d
                rhs[r] -= q
            m = _put(rows, cols, vals, m, r, r, diag)
            if i < ny - 1:
                m = _put(rows, cols, vals, m, r, r + nx + 1, c_t)
            elif not ns_top:
                m = _put(rows, cols, vals, m, r, r, c_t)
            else:
                m = _put(rows, cols, vals, m, r, r, -2.0 * c_t)
                m = _put(rows, cols, vals, m, r, max(i - 1, 0) * (nx + 1) + j, c_t / 3.0)
                rhs[r] -= c_t * 8.0 / 3.0 * vx_wall_top[j]
            if i > 0:
                m = _put(rows, cols, vals, m, r, r - nx - 1, c_b)
            elif not ns_bottom:
                m = _put(rows, cols, vals, m, r, r, c_b)
            else:
                m = _put(rows, cols, vals, m, r, r, -2.0 * c_b)
                m = _put(rows, cols, vals, m, r, min(i + 1, ny - 1) * (nx + 1) + j, c_b / 3.0)
                rhs[r] -= c_b * 8.0 / 3.0 * vx_wall_bottom[j]
            up, here = n_vx + (i + 1) * nx + j, n_vx + i * nx + j
            # on an open free-slip side the whole shear stress vanishes, d(vy)/dx included
            if not (i == ny - 1 and open_top and not ns_top):
                m = _put(rows, cols, vals, m, r, up, x_t)
                m = _put(rows, cols, vals, m, r, up - 1, -x_t)
            if not (i == 0 and open_bottom and not ns_bottom):
                m = _put(rows, cols, vals, m, r, here, -x_b)
                m = _put(rows, cols, vals, m, r, here - 1, x_b)
            p = n_vx + n_vy + i * nx + j
            m = _put(rows, cols, vals, m, r, p, -kcont / dx)
            m = _put(rows, cols, vals, m, r, p - 1, kcont / dx)
            rhs[r] -= force_x[i, j]

    # y-momentum at interior vy nodes
    for i in range(1, ny):
        for j in range(nx):
            r = n_vx + i * nx + j
            c_t = 2.0 * eta_p[i, j] / dyy
            c_b = 2.0 * eta_p[i - 1, j] / dyy
            c_r = eta_b[i, j + 1] / dxx
            c_l = eta_b[i, j] / dxx
            x_r = eta_b[i, j + 1] / dxy
            x_l = eta_b[i, j] / dxy
            diag = -(c_r + c_l + c_t + c_b)
            if j == nx - 1 and drag_right[i] > 0.0:
                d, q = _wall_drag(drag_right[i], eta_b[i, j + 1], dx, vy_wall_right[i])
                diag -= d
                rhs[r] -= q
            if j == 0 and drag_left[i] > 0.0:
                d, q = _wall_drag(drag_left[i], eta_b[i, j], dx, vy_wall_left[i])
                diag -= d
                rhs[r] -= q
            vx_here, vx_below = i * (nx + 1) + j, (i - 1) * (nx + 1) + j
            if fssa:
                diag += fssa_dy[i, j]
                q = 0.25 * fssa_dx[i, j]
                m = _put(rows, cols, vals, m, r, vx_here, q)
                m = _put(rows, cols, vals, m, r, vx_here + 1, q)
                m = _put(rows, cols, vals, m, r, vx_below, q)
                m = _put(rows, cols, vals, m, r, vx_below + 1, q)
            m = _put(rows, cols, vals, m, r, r + nx, c_t)
            m = _put(rows, cols, vals, m, r, r - nx, c_b)
            m = _put(rows, cols, vals, m, r, r, diag)
            if j < nx - 1:
                m = _put(rows, cols, vals, m, r, r + 1, c_r)
            elif not ns_right:
                m = _put(rows, cols, vals, m, r, r, c_r)
            else:
                m = _put(rows, cols, vals, m, r, r, -2.0 * c_r)
                m = _put(rows, cols, vals, m, r, n_vx + i * nx + max(j - 1, 0), c_r / 3.0)
                rhs[r] -= c_r * 8.0 / 3.0 * vy_wall_right[i]
            if j > 0:
                m = _put(rows, cols, vals, m, r, r - 1, c_l)
            elif not ns_left:
                m = _put(rows, cols, vals, m, r, r, c_l)
            else:
                m = _put(rows, cols, vals, m, r, r, -2.0 * c_l)
                m = _put(rows, cols, vals, m, r, n_vx + i * nx + min(j + 1, nx - 1), c_l / 3.0)
                rhs[r] -= c_l * 8.0 / 3.0 * vy_wall_left[i]
            m = _put(rows, cols, vals, m, r, vx_here + 1, x_r)
            m = _put(rows, cols, vals, m, r, vx_below + 1, -x_r)
            m = _put(rows, cols, vals, m, r, vx_here, -x_l)
            m = _put(rows, cols, vals, m, r, vx_below, x_l)
            p = n_vx + n_vy + i * nx + j
            m = _put(rows, cols, vals, m, r, p, -kcont / dy)
            m = _put(rows, cols, vals, m, r, p - nx, kcont / dy)
            rhs[r] -= force_y[i, j]

    # continuity, scaled by K, in every cell but the pressure cell, whose row fixes the pressure
    for i in range(ny):
        for j in range(nx):
            r = n_vx + n_vy + i * nx + j
            if i == pi and j == pj:
                m = _put(rows, cols, vals, m, r, r, 1.0)
                rhs[r] = pressure_value / kcont
                continue
            vx_here, vy_here = i * (nx + 1) + j, n_vx + i * nx + j
            m = _put(rows, cols, vals, m, r, vx_here + 1, kcont / dx)
            m = _put(rows, cols, vals, m, r, vx_here, -kcont / dx)
            m = _put(rows, cols, vals, m, r, vy_here + nx, kcont / dy)
            m = _put(rows, cols, vals, m, r, vy_here, -kcont / dy)

    # normal velocity on the sides: identity rows
    for i in range(ny):
        for r, value in ((i * (nx + 1), vx_left[i]), (i * (nx + 1) + nx, vx_right[i])):
            m = _put(rows, cols, vals, m, r, r, 1.0)
            rhs[r] = value
    n_p0 = n_vx + n_vy
    for j in range(nx):
        r = n_vx + j
        if open_bottom:
            c = 2.0 * eta_p[0, j] / dyy
            m = _put(rows, cols, vals, m, r, r + nx, c)
            m = _put(rows, cols, vals, m, r, r, -c - stiff_bottom[j] / dy)
            m = _put(rows, cols, vals, m, r, n_p0 + j, -kcont / dy)
            if flex_bottom > 0.0:
                for o in range(-2, 3):
                    jj = j + o
                    if jj < 0:
                        jj = -jj - 1
                    elif jj > nx - 1:
                        jj = 2 * nx - 1 - jj
                    coef = 6.0 if o == 0 else (-4.0 if (o == 1 or o == -1) else 1.0)
                    m = _put(rows, cols, vals, m, r, n_vx + jj, -flex_bottom * coef / dy)
            rhs[r] = -held_bottom[j] / dy
        else:
            m = _put(rows, cols, vals, m, r, r, 1.0)
            rhs[r] = vy_bottom[j]
        r = n_vx + ny * nx + j
        if open_top:
            c = 2.0 * eta_p[ny - 1, j] / dyy
            # the bottom row's equation mirrored (times -1, so that the diagonal is negative like the rest)
            m = _put(rows, cols, vals, m, r, r, -c - stiff_top[j] / dy)
            m = _put(rows, cols, vals, m, r, r - nx, c)
            m = _put(rows, cols, vals, m, r, n_p0 + (ny - 1) * nx + j, kcont / dy)
            rhs[r] = held_top[j] / dy
        else:
            m = _put(rows, cols, vals, m, r, r, 1.0)
            rhs[r] = vy_top[j]
    return rows[:m], cols[:m], vals[:m], rhs


@njit(cache=True, inline="always")
def _wall_drag(beta, eta_wall, h, v_wall):
    """Diagonal and right-hand-side terms ``t / h`` and ``t v_wall / h`` of a wall drag ``beta`` (Pa s/m).

    ``t = beta / (1 + beta h / (2 eta_wall))``: the drag in series with the
    half cell of viscosity ``eta_wall`` between the wall and the node.
    """
    t = beta / (1.0 + beta * h / (2.0 * eta_wall)) / h
    return t, t * v_wall


@njit(cache=True, inline="always")
def _put(rows, cols, vals, m, row, col, value):
    rows[m], cols[m], vals[m] = row, col, value
    return m + 1
