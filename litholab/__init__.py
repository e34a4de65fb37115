"""litholab: a marker-in-cell lithosphere under Landlab.

The package has three parts:

* a numerical core (:mod:`litholab.column`, :mod:`litholab.markers`,
  :mod:`litholab.stokes`, :mod:`litholab.thermal`, :mod:`litholab.model`) that
  uses numpy, scipy and numba and knows nothing of Landlab;
* thin Landlab components (:mod:`litholab.components`) that adapt the core to a
  grid's fields;
* I/O (:mod:`litholab.io`) that turns model state into CF-style xarray Datasets
  and NetCDF files.

Above these sit the scenes (:mod:`litholab.scenes`) and what drives them
(sweeps, verification, benchmarks, the command line). The full import order,
from this module's constants up to the command line, is stated once and
enforced by ``tests/test_layers.py``; ``docs/architecture.md`` draws it, with
one time step and one coupled step file by file.

Units are SI inside the core (m, s, kg, Pa; temperature in kelvin in the 1D and
2D cores alike); at the Landlab boundary time is in years and temperature in
degC unless a parameter says otherwise, each stated in the parameter's units.
"""

__version__ = "0.1.0"

SECONDS_PER_YEAR = 365.25 * 24 * 3600.0
"""Seconds in one Julian year (s/yr)."""

ZERO_CELSIUS = 273.15
"""0 degC in kelvin (K): the cores work in K; scenes and components that take degC convert once by it."""

__all__ = ["SECONDS_PER_YEAR", "ZERO_CELSIUS", "__version__"]
