"""Read the landscape scene's thermochronometer age maps with xarray alone (no litholab import).

First run the scene: ``.venv/bin/litholab run landscape --out out`` (its ``[thermochron]`` section
names ``ahe`` and ``zhe``), then ``.venv/bin/python examples/landscape_age_map.py [out/landscape.nc]``.
It prints the age range of each system at the last snapshot, and writes ``out/landscape_age_vs_uplift.png``:
the apatite and zircon (U-Th)/He ages of every core node against its cumulative exhumation.
"""

import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import xarray as xr

path = sys.argv[1] if len(sys.argv) > 1 else "out/landscape.nc"
ds = xr.open_dataset(path)
ages = [name for name in ds.data_vars if name.endswith("__age")]   # apatite_he__age, zircon_he__age, ...
if not ages:
    sys.exit(f"{path} holds no age map: name systems in the scene's [thermochron] section")

last = ds.isel(time=-1, y=slice(1, -1), x=slice(1, -1))            # boundary nodes carry no column: NaN
for name in ages:
    age = last[name]
    print(f"{age.attrs['long_name']}: {float(age.min()):.2f} to {float(age.max()):.2f} {age.attrs['units']} "
          f"at t = {float(ds['time'][-1]) / 1e6:g} Myr")

fig, ax = plt.subplots(figsize=(6, 4))
exhumation = last["rock__cumulative_exhumation"].values.ravel()
for name in ages:
    ax.plot(exhumation, last[name].values.ravel(), ".", ms=3, label=last[name].attrs["long_name"].split(" age")[0])
ax.set_xlabel(f"cumulative exhumation during the run ({last['rock__cumulative_exhumation'].attrs['units']})")
ax.set_ylabel("age (Myr)")
ax.legend()
ax.set_title("surface ages against exhumation")
fig.tight_layout()
out = path.rsplit("/", 1)[0] + "/landscape_age_vs_uplift.png" if "/" in path else "landscape_age_vs_uplift.png"
fig.savefig(out, dpi=100)
print(f"wrote {out}")
