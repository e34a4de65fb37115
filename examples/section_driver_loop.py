"""A Landlab driver loop: a lithosphere section shortened under a map, eroded by three Landlab components.

The section (``LithosphereSection``: crust and mantle lithosphere under sticky
air, Stokes flow, heat) lies under row 2 of a 5-row raster. Both plates
converge at 1 cm/yr over a basal velocity discontinuity at x = 100 km
(``litholab.scenes.kinematics.plate_boundaries`` makes those Stokes boundary
conditions on the grid the section builds); the section applies rock uplift and horizontal advection to
``topographic__elevation`` itself, so the loop only erodes::

    python examples/section_driver_loop.py
"""

from __future__ import annotations

import numpy as np
from landlab import RasterModelGrid
from landlab.components import FastscapeEroder, FlowAccumulator, LinearDiffuser

from litholab.components.lithosphere_section import LithosphereSection
from litholab.scenes.kinematics import plate_boundaries

# the map: 5 rows x 81 columns at 2.5 km; rivers drain to the open left and right edges (base level 0 m)
grid = RasterModelGrid((5, 81), xy_spacing=2500.0)
z = grid.add_zeros("topographic__elevation", at="node")
z[grid.core_nodes] = np.random.default_rng(0).random(grid.core_nodes.size)
grid.set_closed_boundaries_at_grid_edges(right_is_closed=False, top_is_closed=True, left_is_closed=False,
                                         bottom_is_closed=True)

# the section: 80 x 28 cells, 100 km of lithosphere under 20 km of sticky air (above the profile's highest node)
shape = {"profile_row": 2, "surface": "row", "depth": 100.0e3, "air_thickness": 20.0e3, "number_of_columns": 80,
         "number_of_rows": 28}
bc = plate_boundaries({"kind": "basal_discontinuity", "convergence_rate": 0.02, "s_point": 100.0e3})
section = LithosphereSection(grid, **shape, layers=[("basement", 20.0e3), ("lower_crust", 35.0e3), ("mantle", None)],
                             material_overrides={"mantle": {"viscosity": 1.0e22}}, boundary_conditions=bc,
                             inflow=[], basal_temperature=1200.0)

flow = FlowAccumulator(grid, flow_director="D8", depression_finder="DepressionFinderAndRouter")
fluvial = FastscapeEroder(grid, K_sp="rock__erodibility", m_sp=0.5, n_sp=1.0)   # K_sp from the surface rock
hillslope = LinearDiffuser(grid, linear_diffusivity=0.5)

dt = 50.0e3  # yr
for step in range(20):
    flow.run_one_step()
    fluvial.run_one_step(dt)
    hillslope.run_one_step(dt)
    section.run_one_step(dt)     # erosion in, the section over dt, uplift and advection out
    if (step + 1) % 5 == 0:
        profile = z.reshape(grid.shape)[2]
        print(f"t = {section.time / 1e6:.2f} Myr: highest {profile.max():6.0f} m, lowest {profile.min():6.0f} m, "
              f"eroded {section.budget['eroded'] / 1e6:6.1f} km^2 of section, "
              f"mean exhumation rate {grid.at_node['rock__exhumation_rate'][grid.core_nodes].mean() * 1e3:.2f} mm/yr")
