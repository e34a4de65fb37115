"""Thermochronometer ages from batches of temperature-time paths (independent of markers and Landlab).

Conventions: temperature in **kelvin**, time in **Myr** (model time, strictly
increasing; the last time is the present), ages in Myr before the last time,
grain radius in m, kinetics in SI (J/mol, m^2/s).

* :mod:`.systems`: the ``thermochronometer`` registry family (``ahe``, ``zhe``,
  ``mar``, ``aft``) and :func:`ages`, :func:`closure_temperature`, :func:`system`;
* :mod:`.diffusion`: production-diffusion in a sphere, cylinder or plane sheet
  (finite volumes in radius, Crank-Nicolson in time), numba over paths;
* :mod:`.fission_track`: the Ketcham et al. (2007) apatite annealing model;
* :mod:`.dodson`: Dodson's (1973) closure temperature;
* :mod:`.alpha_ejection`: alpha ejection, the retained fraction Ft of a sphere
  and of a grain's U-Th-Sm (Farley et al. 1996; Ketcham et al. 2011), the
  Ft-corrected age of a laboratory's raw age and, for a model age (no ejection in
  the solve, the corrected age's equivalent), a grain's predicted raw age;
* :mod:`.tracking`: temperature-time paths of samples carried up a 1D column.

>>> import numpy as np
>>> from litholab.thermochron import ages
>>> t = np.linspace(0.0, 30.0, 601)              # Myr
>>> T = 273.15 + 300.0 - 10.0 * t                # K: 10 K/Myr from 300 degC to 0 degC
>>> [round(float(a), 1) for a in (ages("ahe", t, T)[0], ages("zhe", t, T)[0], ages("aft", t, T)[0])]
[6.7, 18.4, 10.0]
"""

from .diffusion import diffusion_ages, steady_bulk_age
from .dodson import DODSON_A
from .fission_track import aft_ages, rmr0_from_dpar
from .systems import DiffusionSystem, FissionTrackSystem, ages, closure_temperature, system
from .tracking import surface_sample_paths

__all__ = ["DODSON_A", "DiffusionSystem", "FissionTrackSystem", "aft_ages", "ages", "closure_temperature",
           "diffusion_ages", "rmr0_from_dpar", "steady_bulk_age", "surface_sample_paths", "system"]
