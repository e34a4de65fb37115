"""Reference 1D exhuming-column heat solver written the textbook way, for comparison.

This is the code the column benchmark compares litholab against: the
implicit (backward Euler) scheme with centred advection, variable
conductivity, fixed top and base temperature, with the matrix assembled node by
node in a Python loop and solved with a sparse direct solver each step, as in
the MATLAB listings of Gerya (2019, ch. 9). It is deliberately plain;
do not use it for anything but timing and cross-checking.

Run ``python benchmarks/reference_column_loop.py`` to time it on the
benchmark case (251 nodes, L = 125 km, k = 2.5 W/m/K, rho = 3000 kg/m^3,
c = 1000 J/kg/K, exhumation 1 mm/yr, 0 and 1300 degC).
"""

from __future__ import annotations

import time

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.linalg import spsolve


def reference_step(T, k, rho_c, v, dz, dt, t_top, t_base):
    """One backward-Euler step; matrix assembled node by node in a Python loop.

    Parameters
    ----------
    T, k, rho_c : ndarray (n,)
        Temperature (degC), conductivity (W/m/K), rho c (J/m^3/K) at the nodes.
    v : float
        Exhumation rate (m/s, rock moving up).
    dz, dt : float
        Node spacing (m), time step (s).
    t_top, t_base : float
        Boundary temperatures (degC).

    Returns
    -------
    ndarray (n,)
        Temperature after the step (degC).
    """
    n = T.size
    rows, cols, vals = [], [], []
    rhs = np.zeros(n)
    for i in range(n):
        if i == 0 or i == n - 1:
            rows.append(i)
            cols.append(i)
            vals.append(1.0)
            rhs[i] = t_top if i == 0 else t_base
            continue
        km = 0.5 * (k[i - 1] + k[i])
        kp = 0.5 * (k[i] + k[i + 1])
        r = dt / (rho_c[i] * dz * dz)
        a = dt * v / (2.0 * dz)
        rows += [i, i, i]
        cols += [i - 1, i, i + 1]
        vals += [-km * r + a, 1.0 + (km + kp) * r, -kp * r - a]
        rhs[i] = T[i]
    L = csr_matrix((vals, (rows, cols)), shape=(n, n))
    return spsolve(L, rhs)


def run_reference(nodes=251, nsteps=1000, dt_years=1.0e5, thickness=125e3):
    """Run the benchmark case; return (temperature, seconds per step)."""
    k = np.full(nodes, 2.5)
    rho_c = np.full(nodes, 3000.0 * 1000.0)
    dz = thickness / (nodes - 1)
    v = 1.0e-3 / (365.25 * 24 * 3600)
    dt = dt_years * 365.25 * 24 * 3600
    T = np.linspace(0.0, 1300.0, nodes)
    t0 = time.perf_counter()
    for _ in range(nsteps):
        T = reference_step(T, k, rho_c, v, dz, dt, 0.0, 1300.0)
    return T, (time.perf_counter() - t0) / nsteps


if __name__ == "__main__":
    _, per_step = run_reference()
    print(f"reference (Python-loop assembly + spsolve): {per_step * 1e3:.3f} ms per step, 251 nodes")
