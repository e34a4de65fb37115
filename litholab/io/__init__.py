"""Output: the Dataset builders of every model, CF-style NetCDF writers and readers, PNG figures.

Writers and readers (:mod:`litholab.io.netcdf`)
    :class:`SnapshotWriter`, :class:`MarkerWriter`, :func:`read_marker_snapshot`,
    :func:`scene_attrs`.
Conventions (:mod:`litholab.io.conventions`)
    The CF conventions every builder follows and the helpers that apply them
    (:func:`~litholab.io.conventions.udunits`, :func:`~litholab.io.conventions.field_attrs`,
    :func:`~litholab.io.conventions.mask_nodes`, :func:`~litholab.io.conventions.raster_coords`, ...).
Dataset builders: model state -> :class:`xarray.Dataset` without a time dimension
    :mod:`litholab.io.landscape` (raster + lithosphere columns),
    :mod:`litholab.io.column` (1D columns), :mod:`litholab.io.model` (the 2D
    marker-in-cell model), :mod:`litholab.io.section` (a Landlab section).
    They are imported on first use (``litholab.io.landscape_snapshot``), so that
    ``import litholab.io`` loads neither Landlab nor the models.
Figures (:mod:`litholab.io.figures`)
    :func:`~litholab.io.figures.pyplot`, :func:`~litholab.io.figures.save_png`.
"""

from __future__ import annotations

import importlib

from .netcdf import MarkerWriter, SnapshotWriter, read_marker_snapshot, scene_attrs

#: Modules of Dataset builders and of the conventions they share; each lists what it exports in ``__all__``.
BUILDER_MODULES = ("litholab.io.conventions", "litholab.io.landscape", "litholab.io.column", "litholab.io.model",
                   "litholab.io.section")


def _builders() -> dict[str, list[str]]:
    """Return ``{builder name: [modules that define it]}`` over the builder modules that exist."""
    out: dict[str, list[str]] = {}
    for module in BUILDER_MODULES:
        try:
            mod = importlib.import_module(module)
        except ModuleNotFoundError as err:
            if err.name == module:  # not written (yet): its builders are simply absent
                continue
            raise
        for name in getattr(mod, "__all__", ()):
            out.setdefault(name, []).append(module)
    return out


def __getattr__(name: str):
    if name.startswith("__"):
        raise AttributeError(name)
    modules = _builders().get(name)
    if not modules:
        raise AttributeError(f"module 'litholab.io' has no attribute {name!r}")
    if len(modules) > 1:
        raise AttributeError(f"litholab.io.{name} is ambiguous: {', '.join(modules)} each define {name!r}; "
                             f"import it from one of them")
    value = getattr(importlib.import_module(modules[0]), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_builders()))


__all__ = ["MarkerWriter", "SnapshotWriter", "read_marker_snapshot", "scene_attrs"]
