"""A Landlab driver loop: LithosphereSection under SpaceLargeScaleEroder, a falling sea level and marine diffusion.

The rivers erode bedrock under a sediment cover (``soil__depth``) and deposit
it where they lose capacity; below the sea level Landlab's
SimpleSubmarineDiffuser spreads it. The section uplifts the bedrock with the
topography (``topographic__elevation = bedrock__elevation + soil__depth``
after every step) and turns what the surface gains into sediment markers.
"""

import numpy as np
from landlab import RasterModelGrid
from landlab.components import FlowAccumulator, SimpleSubmarineDiffuser, SpaceLargeScaleEroder

from litholab.components.lithosphere_section import LithosphereSection
from litholab.scenes.kinematics import plate_boundaries

grid = RasterModelGrid((5, 81), xy_spacing=2500.0)          # 200 km along x, rivers drain to both ends
z = grid.add_zeros("topographic__elevation", at="node")
z[grid.core_nodes] = np.random.default_rng(0).random(grid.core_nodes.size)
grid.set_closed_boundaries_at_grid_edges(right_is_closed=False, top_is_closed=True,
                                         left_is_closed=False, bottom_is_closed=True)
soil = grid.add_zeros("soil__depth", at="node")                       # no cover at the start (m)
grid.add_field("bedrock__elevation", z - soil, at="node")

bc = plate_boundaries({"kind": "basal_discontinuity", "convergence_rate": 0.02, "s_point": 100e3,
                       "base": "winkler", "winkler_stiffness": 3924.0})
section = LithosphereSection(grid, profile_row=2, depth=35e3, air_thickness=20e3, number_of_columns=80,
                             number_of_rows=28, boundary_conditions=bc, inflow=[],
                             layers=[("basement", 20e3), ("lower_crust", None)],
                             material_overrides={"basement": {"viscosity": 1e22}, "lower_crust": {"viscosity": 1e21}},
                             thermal=False)

flow = FlowAccumulator(grid, flow_director="D8", depression_finder="DepressionFinderAndRouter")
space = SpaceLargeScaleEroder(grid, K_sed=2e-5, K_br=4e-6, F_f=0.0, phi=0.0, H_star=0.1, v_s=1.0,
                              m_sp=0.5, n_sp=1.0)
space.K_br = "rock__erodibility"           # the exposed bedrock's erodibility, kept up to date by the section
sea = SimpleSubmarineDiffuser(grid, sea_level=0.0, wave_base=60.0, shallow_water_diffusivity=100.0)

dt, substeps = 50e3, 10                    # yr; SPACE has no adaptive step: 5 kyr sub-steps, routed each
for step in range(20):
    sea.sea_level = -100.0 * step * dt / 1e6   # sea level falling at 100 m/Myr
    for _ in range(substeps):
        flow.run_one_step()
        space.run_one_step(dt / substeps)  # SPACE rebuilds z = bedrock + soil
    sea.run_one_step(dt)                   # diffuses the topography below sea level
    soil[grid.core_nodes] = np.maximum(z - grid.at_node["bedrock__elevation"], 0.0)[grid.core_nodes]
    grid.at_node["bedrock__elevation"][:] = z - soil        # the marine change goes into the cover
    section.run_one_step(dt)               # cover in, the section over dt, bedrock + cover uplifted out
print(f"cover up to {soil.max():.0f} m; deposited {section.budget['deposited'] / 1e6:.2f} km^2, "
      f"air -> sediment conversions {section.budget['air_to_sediment'] / 1e6:.2f} km^2")
