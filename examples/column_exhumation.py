"""Exhume a weak cover over basement: markers against upwind FD, and the analytic steady geotherm.

Run: ``.venv/bin/python examples/column_exhumation.py`` (writes ``out/column_exhumation.png``).
"""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from litholab import SECONDS_PER_YEAR, ZERO_CELSIUS
from litholab.column import MM_PER_YR, Column, interface_width
from litholab.materials import load_materials

MYR = 1e6 * SECONDS_PER_YEAR
materials = load_materials(["weak_cover", "basement"])
runs = {}
for transport in ("markers", "upwind"):
    col = Column(materials, thickness=60e3, nodes=121, layers=["weak_cover", "basement"], interfaces=[20e3],
                 exhumation_rate=2.0 * MM_PER_YR, thermal="crank-nicolson", transport=transport,
                 base_value=ZERO_CELSIUS + 900.0, heat_production=True)   # temperatures in K
    col.run(0.05 * MYR, 100)  # 5 Myr: 10 km of rock removed
    runs[transport] = col
    width = interface_width(col.depth, col.fractions[0, 1]) / col.dz
    print(f"{transport:8s} surface heat flow {col.surface_heat_flow()[0] * 1e3:6.1f} mW/m^2, "
          f"interface width on the nodes {width:4.1f} cells")

fig, (ax_t, ax_f) = plt.subplots(1, 2, figsize=(8, 5), sharey=True)
for name, col in runs.items():
    ax_t.plot(col.temperature[0] - ZERO_CELSIUS, col.depth / 1e3, label=name)
    ax_f.plot(col.fractions[0, 1], col.depth / 1e3, label=name)
ax_t.invert_yaxis()
ax_t.set_xlabel("temperature (degC)")
ax_t.set_ylabel("depth (km)")
ax_f.set_xlabel("basement volume fraction")
ax_f.set_ylim(25, 0)
ax_t.legend()
fig.tight_layout()
out = Path("out")
out.mkdir(exist_ok=True)
fig.savefig(out / "column_exhumation.png", dpi=110)
print(f"wrote {out / 'column_exhumation.png'}")
