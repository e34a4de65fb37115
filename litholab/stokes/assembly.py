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
* identity rows ``v = v_boundary`` for the normal velocity on each side.

Tangential velocities beyond a side are ghost values: free slip mirrors the
inner value (``dv_t/dn = 0``); no slip uses the quadratic extrapolation
``v_ghost = 8/3 v_wall - 2 v_0 + 1/3 v_1`` through the wall value, second
order at the wall (so that plane Poiseuille flow is exact).

The free-surface stabilisation (Kaus et al. 2010) adds
``theta dt g (vx drho/dx + vy drho/dy)`` to the y-momentum rows: the body
force is evaluated with the density advected to ``t + theta dt``.

Everything is built from index arrays into one COO matrix and converted to
CSR; no Python loop runs over nodes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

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


class _Builder:
    """Collects COO triplets and the right-hand side (internal)."""

    def __init__(self, n: int):
        self.rows, self.cols, self.vals = [], [], []
        self.rhs = np.zeros(n)

    def add(self, row, coef, ref):
        """Add ``coef * ref`` to rows ``row``; ``ref`` is indices or (cols, weights, const)."""
        if isinstance(ref, tuple):
            cols, weights, const = ref
            for c, w in zip(cols, weights):
                self.rows.append(row)
                self.cols.append(c)
                self.vals.append(coef * w)
            self.rhs[row] -= coef * const
        else:
            self.rows.append(row)
            self.cols.append(np.broadcast_to(ref, row.shape))
            self.vals.append(np.broadcast_to(coef, row.shape))

    def matrix(self, n: int) -> sp.csr_matrix:
        rows = np.concatenate([np.ravel(r) for r in self.rows])
        cols = np.concatenate([np.ravel(c) for c in self.cols])
        vals = np.concatenate([np.ravel(v) for v in self.vals])
        keep = vals != 0.0
        return sp.csr_matrix((vals[keep], (rows[keep], cols[keep])), shape=(n, n))


def _ghost(inside, neighbour, own, second, no_slip: bool, wall):
    """Reference to a tangential neighbour that may lie beyond a wall."""
    if not no_slip:
        return (np.where(inside, neighbour, own)[None], np.ones((1,) + own.shape), np.zeros(own.shape))
    cols = np.stack([np.where(inside, neighbour, own), second])
    weights = np.stack([np.where(inside, 1.0, -2.0), np.where(inside, 0.0, 1.0 / 3.0)])
    const = np.where(inside, 0.0, 8.0 / 3.0 * wall)
    return cols, weights, const


def pressure_scale(grid: StaggeredGrid, eta_min: float) -> float:
    """Gerya's pressure scale ``K = 2 eta_min / (dx + dy)`` (Pa s / m)."""
    return 2.0 * eta_min / (grid.dx + grid.dy)


def assemble(grid: StaggeredGrid, eta_basic: np.ndarray, eta_pressure: np.ndarray, force_x: np.ndarray,
             force_y: np.ndarray, bv: BoundaryValues, *, kcont: float, pressure_cell: tuple[int, int],
             pressure_value: float = 0.0, fssa_drho_dx: np.ndarray | None = None,
             fssa_drho_dy: np.ndarray | None = None) -> tuple[sp.csr_matrix, np.ndarray, Layout]:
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

    Returns
    -------
    matrix : scipy.sparse.csr_matrix
        The system matrix (not equilibrated).
    rhs : ndarray
        The right-hand side.
    layout : Layout
        The numbering of the unknowns.
    """
    nx, ny, dx, dy = grid.nx, grid.ny, grid.dx, grid.dy
    L = Layout(nx, ny)
    B = _Builder(L.size)

    # x-momentum at interior vx nodes
    I, J = np.meshgrid(np.arange(ny), np.arange(1, nx), indexing="ij")
    row = L.vx(I, J)
    c_r = 2.0 * eta_pressure[I, J] / dx**2
    c_l = 2.0 * eta_pressure[I, J - 1] / dx**2
    c_t = eta_basic[I + 1, J] / dy**2
    c_b = eta_basic[I, J] / dy**2
    x_t = eta_basic[I + 1, J] / (dx * dy)
    x_b = eta_basic[I, J] / (dx * dy)
    own = L.vx(I, J)
    up = _ghost(I < ny - 1, L.vx(np.minimum(I + 1, ny - 1), J), own, L.vx(np.maximum(I - 1, 0), J),
                bv.no_slip["top"], bv.vx_wall_top[J])
    down = _ghost(I > 0, L.vx(np.maximum(I - 1, 0), J), own, L.vx(np.minimum(I + 1, ny - 1), J),
                  bv.no_slip["bottom"], bv.vx_wall_bottom[J])
    B.add(row, c_r, L.vx(I, J + 1))
    B.add(row, c_l, L.vx(I, J - 1))
    B.add(row, -(c_r + c_l + c_t + c_b), own)
    B.add(row, c_t, up)
    B.add(row, c_b, down)
    B.add(row, x_t, L.vy(I + 1, J))
    B.add(row, -x_t, L.vy(I + 1, J - 1))
    B.add(row, -x_b, L.vy(I, J))
    B.add(row, x_b, L.vy(I, J - 1))
    B.add(row, -kcont / dx, L.p(I, J))
    B.add(row, kcont / dx, L.p(I, J - 1))
    B.rhs[row] -= force_x[I, J]

    # y-momentum at interior vy nodes
    I, J = np.meshgrid(np.arange(1, ny), np.arange(nx), indexing="ij")
    row = L.vy(I, J)
    c_t = 2.0 * eta_pressure[I, J] / dy**2
    c_b = 2.0 * eta_pressure[I - 1, J] / dy**2
    c_r = eta_basic[I, J + 1] / dx**2
    c_l = eta_basic[I, J] / dx**2
    x_r = eta_basic[I, J + 1] / (dx * dy)
    x_l = eta_basic[I, J] / (dx * dy)
    own = L.vy(I, J)
    right = _ghost(J < nx - 1, L.vy(I, np.minimum(J + 1, nx - 1)), own, L.vy(I, np.maximum(J - 1, 0)),
                   bv.no_slip["right"], bv.vy_wall_right[I])
    left = _ghost(J > 0, L.vy(I, np.maximum(J - 1, 0)), own, L.vy(I, np.minimum(J + 1, nx - 1)),
                  bv.no_slip["left"], bv.vy_wall_left[I])
    diag = -(c_r + c_l + c_t + c_b)
    if fssa_drho_dy is not None:
        diag = diag + fssa_drho_dy[I, J]
        q = 0.25 * fssa_drho_dx[I, J]
        for ii, jj in ((I, J), (I, J + 1), (I - 1, J), (I - 1, J + 1)):
            B.add(row, q, L.vx(ii, jj))
    B.add(row, c_t, L.vy(I + 1, J))
    B.add(row, c_b, L.vy(I - 1, J))
    B.add(row, diag, own)
    B.add(row, c_r, right)
    B.add(row, c_l, left)
    B.add(row, x_r, L.vx(I, J + 1))
    B.add(row, -x_r, L.vx(I - 1, J + 1))
    B.add(row, -x_l, L.vx(I, J))
    B.add(row, x_l, L.vx(I - 1, J))
    B.add(row, -kcont / dy, L.p(I, J))
    B.add(row, kcont / dy, L.p(I - 1, J))
    B.rhs[row] -= force_y[I, J]

    # continuity, scaled by K, in every cell but the pressure cell
    I, J = np.meshgrid(np.arange(ny), np.arange(nx), indexing="ij")
    pi, pj = pressure_cell[0] % ny, pressure_cell[1] % nx
    keep = ~((I == pi) & (J == pj))
    I, J = I[keep], J[keep]
    row = L.p(I, J)
    B.add(row, kcont / dx, L.vx(I, J + 1))
    B.add(row, -kcont / dx, L.vx(I, J))
    B.add(row, kcont / dy, L.vy(I + 1, J))
    B.add(row, -kcont / dy, L.vy(I, J))
    prow = np.array([L.p(pi, pj)])
    B.add(prow, 1.0, prow)
    B.rhs[prow] = pressure_value / kcont

    # normal velocity on the sides: identity rows
    iy = np.arange(ny)
    jx = np.arange(nx)
    for idx, value in ((L.vx(iy, 0), bv.vx_left), (L.vx(iy, nx), bv.vx_right),
                       (L.vy(0, jx), bv.vy_bottom), (L.vy(ny, jx), bv.vy_top)):
        B.add(idx, 1.0, idx)
        B.rhs[idx] = value
    return B.matrix(L.size), B.rhs, L
