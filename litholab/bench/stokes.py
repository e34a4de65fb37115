"""Benchmarks of the Stokes solver (group ``stokes``): assembly against solve time.

The problem is SolCx (a 1e6 viscosity jump) on n x n cells. ``solve`` is the
factorisation, triangular solves and iterative refinement; ``assembly`` is
everything else :func:`~litholab.stokes.solve_stokes` does around them (input
checks, boundary values, COO -> CSR assembly, row equilibration, unpacking),
i.e. its total time minus ``solve``. Each figure is the minimum over repeated
calls after a warm-up call.
"""

from __future__ import annotations

from ..grid import StaggeredGrid
from ..stokes import pardiso_available, solve_stokes
from ..stokes.analytic import SolCx
from . import BenchRecord

GROUP = "stokes"


def _problem(n: int):
    ref = SolCx(1.0, 1e6)
    g = StaggeredGrid(n, n, width=1.0, height=1.0)
    eb = ref.viscosity(g.family("basic").meshgrid()[0])
    ep = ref.viscosity(g.family("pressure").meshgrid()[0])
    rho = ref.density(*g.family("vy").meshgrid())
    return g, eb, ep, rho


def assembly_and_solve(quick: bool) -> list[BenchRecord]:
    """Assembly and solve time per size and back end, and their ratio."""
    sizes = (100, 200) if quick else (100, 200, 400)
    backends = ["superlu"] + (["pardiso"] if pardiso_available() else [])
    records = []
    for n in sizes:
        g, eb, ep, rho = _problem(n)
        repeats = 3 if n <= 200 else 2
        for backend in backends:
            runs = [solve_stokes(g, eb, ep, density_vy=rho, gravity=1.0, solver=backend) for _ in range(repeats + 1)]
            runs = runs[1:]  # the first call is the warm-up
            solve = min(r.info["factorise_s"] + r.info["solve_s"] for r in runs)
            assembly = min(r.info["total_s"] - r.info["factorise_s"] - r.info["solve_s"] for r in runs)
            extra = dict(statistic="min", repeats=repeats, warmup=1, unknowns=runs[0].info["unknowns"],
                         nonzeros=runs[0].info["nonzeros"], refinements=runs[0].info["refinements"],
                         relative_residual=max(r.relative_residual for r in runs), contrast=1e6)
            size = [n, n]
            records += [
                BenchRecord(GROUP, f"assembly/{backend}/{n}x{n}", assembly, "s", size, dict(extra)),
                BenchRecord(GROUP, f"solve/{backend}/{n}x{n}", solve, "s", size, dict(extra)),
                BenchRecord(GROUP, f"ratio/{backend}/{n}x{n}", assembly / solve, "ratio", size,
                            dict(extra, definition="(total_s - solve_s) / solve_s")),
            ]
    return records


BENCHES = {"assembly_and_solve": assembly_and_solve}

__all__ = ["BENCHES", "assembly_and_solve"]
