"""A batch of columns advanced together: different (and negative) exhumation rates per column.

This is how a Landlab component keeps one column under every node: one ``Column`` with
``ncol`` columns, and per step the exhumation rate of each node (m/s) -- negative where
sediment is deposited.

Run: ``.venv/bin/python examples/column_batch.py``.
"""

import numpy as np

from litholab import SECONDS_PER_YEAR, ZERO_CELSIUS
from litholab.column import MM_PER_YR, Column
from litholab.materials import load_materials

YR = SECONDS_PER_YEAR
ncol = 400
rng = np.random.default_rng(0)
materials = load_materials(["weak_cover", "basement", "sediment"])
col = Column(materials, thickness=30e3, nodes=61, layers=["weak_cover", "basement"], interfaces=[2e3], ncol=ncol,
             thermal="implicit", transport="markers", sediment="sediment",
             base_value=ZERO_CELSIUS + 600.0)   # the column core is in K: 600 degC at the base
trend = np.linspace(-1.0, 3.0, ncol)  # mm/yr: burial on the left, fast exhumation on the right
for _ in range(200):
    erosion = (trend + rng.normal(0.0, 1.0, ncol)) * MM_PER_YR  # this step's exhumation of each node (m/s)
    col.step(10e3 * YR, exhumation_rate=erosion)  # 2 Myr in all
surface = col.material[:, 0]
for i, name in enumerate(materials.names):
    print(f"{name:10s} at the surface of {np.count_nonzero(surface == i):4d} of {ncol} columns")
q = col.surface_heat_flow() * 1e3
print(f"surface heat flow {q.mean():.1f} +/- {q.std():.1f} mW/m^2; "
      f"{col.markers.size} markers")
