"""The set-ups the ``section`` cases share: the map under a section, the component, and two reference problems.

:data:`GEOTHERM` is the kinematic steady geotherm's column and :data:`RELAX`
the cosine relaxation over a viscous half-space; :mod:`litholab.verify.section`
and :mod:`litholab.verify.section_load` both run them.
"""

from __future__ import annotations

import numpy as np

from litholab import SECONDS_PER_YEAR

#: The kinematic steady geotherm (SI units, temperatures degC, times yr).
GEOTHERM = dict(depth=30e3, width=15e3, rate_m_yr=3e-3, conductivity=3.0, density=2700.0, heat_capacity=1000.0,
                top_degC=0.0, base_degC=1000.0, duration_yr=60e6, air_conductivity=3.0, air_heat_capacity=1e9,
                track_time_yr=5e6)


#: The relaxation of a cosine topography on a viscous half-space (SI units, times yr).
RELAX = dict(wavelength=100e3, density=3300.0, viscosity=1e21, gravity=10.0, amplitude=1.5e3, air=20e3,
             air_viscosity=1e17, steps=12, dt_yr=5e3)


def relaxation_rates() -> tuple[float, float]:
    """``(rho g lambda / (4 pi eta), D (2 pi / lambda)^2)`` of :data:`RELAX` (1/yr), D chosen to make them equal."""
    p = RELAX
    relax = p["density"] * p["gravity"] * p["wavelength"] / (4 * np.pi * p["viscosity"]) * SECONDS_PER_YEAR
    return relax, relax


def _section(*args, **kwargs):
    from litholab.components.lithosphere_section import LithosphereSection

    return LithosphereSection(*args, **kwargs)


def _map(ncols, dx, *, x0=0.0, closed=False, z=0.0):
    from landlab import RasterModelGrid

    grid = RasterModelGrid((3, ncols), xy_spacing=dx, xy_of_lower_left=(x0, 0.0))
    topo = grid.add_zeros("topographic__elevation", at="node")
    topo[:] = z(grid.x_of_node) if callable(z) else z
    if closed:
        grid.set_closed_boundaries_at_grid_edges(True, True, True, True)
    return grid


def _warm_up() -> None:
    """One tiny coupled step of each kind, so that no record's wall time includes JIT compilation."""
    grid = _map(5, 1e3)
    sec = _section(grid, flow="kinematic", rock_uplift_rate=1e-3, depth=4e3, air_thickness=1e3, number_of_rows=5)
    sec.run_one_step(1e3)
    grid = _map(5, 1e3)
    sec = _section(grid, depth=4e3, air_thickness=1e3, number_of_rows=5, thermal=False)
    sec.run_one_step(1e3)
