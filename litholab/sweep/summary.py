"""The summary of a sweep, ``summary.nc``: one Dataset over the swept dimensions, from the members' records.

The summary (written to ``summary.part.nc`` and renamed) has the swept keys
as dimensions (Cartesian sweep) or a ``member`` dimension (list of members,
the overrides as coordinates along it), and per member: the variables its
scene kind declares (``summary(out_dir, scene)`` of
:class:`litholab.scenes.kinds.SceneKind`, :mod:`litholab.scenes.summary`:
final mean and maximum elevation, mean cumulative exhumation, mean surface
ages, ...; NaN where a member failed), ``wall_time`` (s), ``status``
(``complete`` or ``failed``), ``error`` and ``path`` (the member folder,
relative to the sweep's folder), and the member's seeds (``seed:grid.seed``,
...).
"""

from __future__ import annotations

import json
import math
import numbers
import os
from collections.abc import Mapping
from pathlib import Path

from litholab.io.conventions import CONVENTIONS
from litholab.io.output import utc_now
from litholab.scenes.kinds import kind_schema
from litholab.sweep.members import Member, scene_kind
from litholab.sweep.overrides import format_value
from litholab.sweep.records import MEMBERS

#: The sweep's summary Dataset, inside its output folder.
SUMMARY = "summary.nc"


def _coordinate(values: list):
    """A coordinate array of scene values: numbers, booleans or strings as such, anything else as text."""
    import numpy as np

    if all(isinstance(v, (bool, numbers.Number, str)) for v in values):
        if all(isinstance(v, str) for v in values):
            return np.array(values, dtype=object)
        if all(isinstance(v, numbers.Number) and not isinstance(v, bool) for v in values):
            return np.array(values)
        if all(isinstance(v, bool) for v in values):
            return np.array(values, dtype=bool)
    return np.array([format_value(v) for v in values], dtype=object)


def _units(scene: Mapping, key: str) -> str | None:
    """Units of ``section.key`` from the scene kind's schema, None if unknown."""
    section, _, leaf = key.partition(".")
    schema = kind_schema(scene_kind(scene))
    if section == "materials" and leaf.count(".") == 1:
        from litholab.scenes.schema import material_schema

        spec = material_schema().get(leaf.split(".")[1])
    else:
        spec = schema.get(section, {}).get(leaf)
    units = getattr(spec, "units", None)
    return units or None


def _scene_coordinate(ds, key: str, dim: str, values: list, scene: Mapping) -> None:
    """Add the scene values of ``key`` along ``dim`` as a coordinate, with its units from the kind's schema."""
    ds.coords[key] = (dim, _coordinate(values))
    ds[key].attrs["long_name"] = f"scene value {key}"
    units = _units(scene, key)
    if units:
        ds[key].attrs["units"] = units


def _gather(members: list[Member], shape: tuple, records: Mapping[str, Mapping]) -> tuple[dict, dict, dict]:
    """Arrays over the summary's dimensions of each member's status, seeds and summary variables."""
    import numpy as np

    def full(fill, dtype):
        return np.full(shape, fill, dtype=dtype)

    fields = {"status": full("missing", object), "error": full("", object), "path": full("", object),
              "wall_time": full(np.nan, float)}
    seeds: dict[str, np.ndarray] = {}
    values: dict[str, tuple[np.ndarray, dict]] = {}
    for m in members:
        record = records.get(m.key, {})
        pos = m.position
        fields["status"][pos] = record.get("status", "missing")
        fields["error"][pos] = record.get("error", "")
        fields["path"][pos] = f"{MEMBERS}/{m.key}"
        fields["wall_time"][pos] = record.get("wall_time", np.nan)
        for k, s in m.seeds.items():
            seeds.setdefault(k, full(-1, np.int64))[pos] = s
        for k, v in (record.get("summary") or {}).items():
            values.setdefault(k, (full(np.nan, float), dict(v.get("attrs", {}))))[0][pos] = v.get("value", np.nan)
    return fields, seeds, values


def build_summary(members: list[Member], dims: Mapping, records: Mapping[str, Mapping], *, scene: Mapping,
                  out: str | Path):
    """Assemble the summary Dataset of a sweep from its members' records (:func:`litholab.sweep.run_member`).

    Parameters
    ----------
    members : list of Member
        The sweep's members (:func:`litholab.sweep.member_scenes`).
    dims : mapping
        ``{dimension: [coordinate values]}`` of the summary.
    records : mapping
        ``{member key: record}``; a member without a record is ``missing``.
    scene : mapping
        The base scene (its kind's schema gives the units of the coordinates).
    out : str or pathlib.Path
        The sweep's folder (recorded in the attributes).

    Returns
    -------
    xarray.Dataset
        Dimensions ``dims``; variables ``status``, ``error``, ``path``,
        ``wall_time`` (s), the members' seeds and the kind's summary variables
        (NaN where a member has none), with ``units`` and ``long_name``.
    """
    import xarray as xr

    from litholab import __version__

    names = list(dims)
    fields, seeds, values = _gather(members, tuple(len(v) for v in dims.values()), records)
    ds = xr.Dataset()
    for name, coords in dims.items():
        if name == "member":
            ds.coords[name] = (name, _coordinate(coords))
            ds[name].attrs.update(long_name="member of the sweep (its index in the list)", units="1")
        else:
            _scene_coordinate(ds, name, name, coords, scene)
    if "member" in dims:  # a list: each override is a coordinate along member
        for k in dict.fromkeys(k for m in members for k in m.overrides):
            _scene_coordinate(ds, k, "member", [m.overrides.get(k, math.nan) for m in members], scene)
    for k, (v, attrs) in values.items():
        ds[k] = (names, v, attrs)
    ds["wall_time"] = (names, fields["wall_time"], {"units": "s",
                                                   "long_name": "wall time of the member's run (last attempt)"})
    ds["status"] = (names, fields["status"], {"long_name": "status of the member: complete or failed"})
    ds["error"] = (names, fields["error"], {"long_name": "error message of a failed member ('' if complete)"})
    ds["path"] = (names, fields["path"], {"long_name": "folder of the member, relative to the sweep's folder"})
    for k, s in seeds.items():
        ds[f"seed:{k}"] = (names, s, {"units": "1", "long_name": f"{k} of the member (set by the sweep)"})
    status = fields["status"]
    ds.attrs.update({
        "Conventions": CONVENTIONS, "title": f"litholab sweep of scene {scene.get('name', '?')!r}",
        "source": f"litholab {__version__}", "history": f"{utc_now()} written by litholab.sweep",
        "scene_json": json.dumps(scene, sort_keys=True),
        "members": len(members), "members_complete": int(sum(1 for s in status.flat if s == "complete")),
        "members_failed": int(sum(1 for s in status.flat if s == "failed")),
        "seeds": "derived per member from the overrides (litholab.sweep)" if seeds else "the scene's",
        "out": str(Path(out)),
    })
    return ds


def write_summary(summary, path: str | Path) -> Path:
    """Write the summary Dataset to ``path`` atomically (``<stem>.part.nc``, then renamed); return the path.

    Parameters
    ----------
    summary : xarray.Dataset
        The summary (:func:`build_summary`); text variables are written as strings.
    path : str or pathlib.Path
        The summary's file, ``<out>/summary.nc``.

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    from litholab.io.output import part_name

    path = Path(path)
    part = path.with_name(part_name(path.name))
    part.unlink(missing_ok=True)
    encoding = {name: {"dtype": str} for name, var in summary.variables.items() if var.dtype == object}
    summary.to_netcdf(part, encoding=encoding)
    os.replace(part, path)
    return path


__all__ = ["SUMMARY", "build_summary", "write_summary"]
