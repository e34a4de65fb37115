"""litholab: a marker-in-cell lithosphere under Landlab.

The package has three layers:

* a numerical core (:mod:`litholab.column`, :mod:`litholab.markers`,
  :mod:`litholab.stokes`, :mod:`litholab.thermal`) that uses numpy, scipy and
  numba and knows nothing of Landlab;
* thin Landlab components (:mod:`litholab.components`) that adapt the core to a
  grid's fields;
* I/O (:mod:`litholab.io`) that turns model state into CF-style xarray Datasets
  and NetCDF files.

Units are SI inside the core (m, s, kg, Pa, K); at the Landlab boundary time is
in years unless a parameter says otherwise.
"""

__version__ = "0.1.0"

SECONDS_PER_YEAR = 365.25 * 24 * 3600.0
"""Seconds in one Julian year (s/yr)."""

__all__ = ["SECONDS_PER_YEAR", "__version__"]
