"""Output: CF-style NetCDF written snapshot by snapshot, and readers."""

from .netcdf import MarkerWriter, SnapshotWriter, read_marker_snapshot, scene_attrs

__all__ = ["MarkerWriter", "SnapshotWriter", "read_marker_snapshot", "scene_attrs"]
