"""Restart files of scene runs (``<name>.restart.nc``), and resuming a run that was interrupted.

At every snapshot a scene run writes a *checkpoint*: a NetCDF-4 restart file
beside its outputs (under a temporary name, flushed, then renamed, so the file
is always whole) holding the run's explicit state -- what the next step reads,
captured by :func:`litholab.persist.capture` from the objects that name it
(markers with ids and every property, the surface chain, the model's grid
fields, time and last step, each random generator's bit-generator state, the
components' counters, budgets and temperature records, the Landlab grid's
fields) -- and how many snapshots each output file held then.
``litholab run SCENE --resume`` (``run_scene(..., resume=True)``) rebuilds the
run from the stored scene, restores that state, cuts the outputs back to the
snapshot counts (a kill may have come after a later snapshot was written but
before its checkpoint) and goes on. What is rebuilt rather than stored (grids,
materials, boundary conditions, a linear solver's factorisation) makes the
resumed run the uninterrupted one bit for bit where the solves start afresh
at every step, and within the solver tolerance where a solver reuses its
last factorisation.

**Format** (version :data:`FORMAT_VERSION`; it opens with ``xarray.open_dataset``,
each group with ``group="section/markers"``). The root group's attributes:
``litholab_restart_format`` (the format version), ``litholab_version``,
``kind``, ``name``, ``step`` (steps taken), ``time`` (model time in the run's
unit), ``snapshots`` (JSON ``{writer: snapshots}``), ``scene`` (the canonical
scene, JSON) and ``written``. Below it, one group per object of the state,
nested as the objects are: an array is a variable with dimensions
``<name>_0, <name>_1, ...``, a number a scalar variable, a string an attribute,
None a name in the group's ``none`` attribute, a boolean a ``uint8`` variable
named in its ``booleans`` attribute. A file of a newer format version, or no
restart file, is refused in one line. Loading a restart file runs no code.
"""

from __future__ import annotations

import errno
import json
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path

import numpy as np

from litholab import __version__

#: Suffix of a run's restart file: ``<name>.restart.nc``.
CHECKPOINT_SUFFIX = ".restart.nc"
#: Version of the restart format this litholab writes and the newest it reads.
FORMAT_VERSION = 1


class NothingToResume(FileNotFoundError):
    """``resume`` was asked for, but the output folder holds no restart file of the run."""


class SceneChanged(ValueError):
    """The scene differs from the one the restart file was written for; the message names the keys."""


class CheckpointError(ValueError):
    """A restart file that cannot be read (truncated, not a litholab restart file, a newer format)."""


def checkpoint_name(name: str) -> str:
    """Return the file name of run ``name``'s restart file.

    Examples
    --------
    >>> checkpoint_name("column")
    'column.restart.nc'
    """
    return f"{name}{CHECKPOINT_SUFFIX}"


# --------------------------------------------------------------------------- scenes
def canonical_scene(scene: Mapping) -> dict:
    """Return ``scene`` as plain JSON data (what a restart file stores and compares)."""
    return json.loads(json.dumps(scene, sort_keys=True, default=str))


def _flat(node, path: str, out: dict) -> dict:
    if isinstance(node, Mapping):
        for k, v in node.items():
            _flat(v, f"{path}.{k}" if path else str(k), out)
    else:
        out[path] = node
    return out


def _key(path: str) -> str:
    """``"time.end_myr"`` -> ``"[time] end_myr"``; ``"name"`` -> ``"name"``."""
    section, _, key = path.rpartition(".")
    return f"[{section}] {key}" if section else key


def scene_differences(checkpoint_scene: Mapping, scene: Mapping) -> list[str]:
    """Return one line per scene key whose value differs between a restart file's scene and ``scene``.

    Examples
    --------
    >>> scene_differences({"time": {"dt": 1.0, "end": 5}}, {"time": {"dt": 2.0, "end": 5}, "name": "x"})
    ['[time] dt = 2.0 (the checkpoint has 1.0)', 'name = "x" (the checkpoint has no name)']
    """
    old, new = _flat(canonical_scene(checkpoint_scene), "", {}), _flat(canonical_scene(scene), "", {})
    lines = []
    for path in list(dict.fromkeys(list(old) + list(new))):
        if path not in new:
            lines.append(f"{_key(path)} is missing (the checkpoint has {json.dumps(old[path])})")
        elif path not in old:
            lines.append(f"{_key(path)} = {json.dumps(new[path])} (the checkpoint has no "
                         f"{_key(path).split()[-1]})")
        elif old[path] != new[path]:
            lines.append(f"{_key(path)} = {json.dumps(new[path])} (the checkpoint has {json.dumps(old[path])})")
    return lines


# --------------------------------------------------------------------------- the file
def _write_group(group, state: Mapping) -> None:
    """Write a nested state into a netCDF4 group (module notes)."""
    none, booleans = [], []
    for name, value in state.items():
        if isinstance(value, Mapping):
            _write_group(group.createGroup(name), value)
        elif value is None:
            none.append(name)
        elif isinstance(value, str):
            group.setncattr(f"str_{name}", value)
        else:
            array = np.asarray(value)
            if array.dtype == bool:
                booleans.append(name)
                array = array.astype(np.uint8)
            if array.dtype.kind not in "iuf":
                raise TypeError(f"restart state {group.path}/{name} has dtype {array.dtype}, which the file cannot "
                                "keep")
            dims = tuple(f"{name}_{axis}" for axis in range(array.ndim))
            for dim, size in zip(dims, array.shape):
                group.createDimension(dim, size)
            group.createVariable(name, array.dtype, dims)[...] = array
    group.setncattr("none", json.dumps(none))
    group.setncattr("booleans", json.dumps(booleans))


def _read_group(group) -> dict:
    """The nested state of a netCDF4 group, as :func:`_write_group` wrote it."""
    booleans = set(json.loads(group.getncattr("booleans")))
    out: dict = dict.fromkeys(json.loads(group.getncattr("none")))
    for attr in group.ncattrs():
        if attr.startswith("str_"):
            out[attr[4:]] = group.getncattr(attr)
    for name, var in group.variables.items():
        var.set_auto_maskandscale(False)
        value = np.asarray(var[...])
        if name in booleans:
            value = value.astype(bool)
        out[name] = value.item() if value.ndim == 0 else value
    for name, sub in group.groups.items():
        out[name] = _read_group(sub)
    return out


@dataclass
class Checkpoint:
    """A restart file as read by :func:`read_checkpoint`.

    Attributes
    ----------
    path : pathlib.Path
        The file.
    header : dict
        ``kind``, ``name``, ``scene`` (the canonical scene), ``step`` (steps
        taken), ``time`` (model time, in the run's time unit), ``snapshots``
        (``{writer: snapshots it held}``), ``litholab``, ``format``, ``written``.
    state : dict or None
        The nested state (None when read with ``state=False``).
    """

    path: Path
    header: dict
    state: dict | None = field(default=None, repr=False)

    @property
    def step(self) -> int:
        """Steps the run had taken at the checkpoint."""
        return int(self.header["step"])

    @property
    def snapshots(self) -> dict[str, int]:
        """``{writer name: snapshots written}`` at the checkpoint."""
        return dict(self.header["snapshots"])


def write_checkpoint(path, *, scene: Mapping, step: int, snapshots: Mapping[str, int], state: Mapping,
                     time: float | None = None) -> Path:
    """Write a restart file atomically (temporary file, flushed to disk, renamed); return its path.

    Parameters
    ----------
    path : path
        The file (``<out>/<name>.restart.nc``).
    scene : mapping
        The scene of the run (``[model] kind`` and ``name`` are read from it).
    step : int
        Steps taken (>= 0).
    snapshots : mapping
        ``{writer name: snapshots written}``, for example ``{"grid": 3, "markers": 3}``.
    state : mapping
        The nested state (:func:`litholab.persist.capture` of each object).
    time : float, optional
        Model time, for people reading the header (the state holds the exact value).
    """
    import netCDF4

    path = Path(path)
    canonical = canonical_scene(scene)
    header = {"kind": canonical.get("model", {}).get("kind") or "", "name": scene.get("name") or "",
              "step": int(step), "time": float("nan") if time is None else float(time),
              "snapshots": json.dumps({k: int(v) for k, v in snapshots.items()}), "litholab_version": __version__,
              "litholab_restart_format": FORMAT_VERSION, "scene": json.dumps(canonical, sort_keys=True),
              "written": datetime.now(UTC).isoformat(timespec="seconds"),
              "title": f"litholab restart file of run {scene.get('name')!r}"}
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        with netCDF4.Dataset(tmp, "w", format="NETCDF4") as nc:
            nc.setncatts(header)
            _write_group(nc, state)
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException as err:
        tmp.unlink(missing_ok=True)
        if isinstance(err, OSError) and (err.filename is None or err.filename == str(tmp)):
            raise OSError(err.errno, err.strerror or str(err), str(path)) from err  # name the restart file
        if isinstance(err, RuntimeError) and str(err).startswith("NetCDF:"):   # a full disk, a size limit
            raise OSError(errno.EIO, f"{err} while writing (is the disk full?)", str(path)) from err
        raise
    return path


def read_checkpoint(path, *, state: bool = True) -> Checkpoint:
    """Read a restart file; with ``state=False`` only its header.

    Raises
    ------
    FileNotFoundError
        If ``path`` does not exist.
    CheckpointError
        If it is not a litholab restart file, is truncated or damaged, or was
        written in a newer format than this litholab reads.
    """
    import netCDF4

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(errno.ENOENT, os.strerror(errno.ENOENT), str(path))
    try:
        nc = netCDF4.Dataset(path)
    except OSError as err:
        raise CheckpointError(f"restart file {path} is truncated or damaged ({err}); rerun with --overwrite") from None
    with nc:
        attrs = {k: nc.getncattr(k) for k in nc.ncattrs()}
        version = attrs.get("litholab_restart_format")
        if version is None:
            raise CheckpointError(f"{path} is not a litholab restart file (no litholab_restart_format attribute)")
        if int(version) > FORMAT_VERSION:
            raise CheckpointError(f"restart file {path} has format version {int(version)}, newer than this "
                                  f"litholab {__version__} reads ({FORMAT_VERSION}); resume it with a newer "
                                  "litholab or rerun with --overwrite")
        header = {"kind": attrs["kind"], "name": attrs["name"], "step": int(attrs["step"]),
                  "time": float(attrs["time"]), "snapshots": json.loads(attrs["snapshots"]),
                  "scene": json.loads(attrs["scene"]), "litholab": attrs["litholab_version"],
                  "format": int(version), "written": attrs["written"]}
        try:
            return Checkpoint(path, header, _read_group(nc) if state else None)
        except (RuntimeError, OSError, KeyError, ValueError) as err:
            raise CheckpointError(f"restart file {path} is truncated or damaged ({err}); rerun with "
                                  f"--overwrite") from None


def check_scene(path, scene: Mapping) -> Checkpoint:
    """Return the header of restart file ``path`` if it was written for ``scene``; else raise :class:`SceneChanged`.

    Raises
    ------
    SceneChanged
        Naming every scene key that differs (up to five) and the value in the restart file.
    """
    return _same_scene(path, read_checkpoint(path, state=False), scene)


def _same_scene(path, ckpt: Checkpoint, scene: Mapping) -> Checkpoint:
    """``ckpt`` (read from ``path``) if it was written for ``scene``; else raise :class:`SceneChanged`."""
    diff = scene_differences(ckpt.header.get("scene", {}), scene)
    if diff:
        more = f"; and {len(diff) - 5} more" if len(diff) > 5 else ""
        raise SceneChanged(f"cannot resume {path}: the scene differs from the one it was written for: "
                           f"{'; '.join(diff[:5])}{more}; restore the scene, or rerun with --overwrite")
    return ckpt


class Checkpointer:
    """Write a run's restart file at each snapshot and read it when the run resumes.

    Parameters
    ----------
    output : litholab.io.output.RunOutput
        The run's (entered) output; it knows the restart file's path and
        whether the run resumes.
    scene : mapping
        The run's scene (stored in every restart file, compared on resume).

    Examples
    --------
    A runner (sketch)::

        with RunOutput(out_dir, name) as out:
            ckpt = Checkpointer(out, scene)
            run = build(scene)                  # always from the scene
            restored = ckpt.load()              # None unless resuming
            if restored is not None:
                restore(run, restored.state)    # litholab.persist.restore
            writer = SnapshotWriter(out.file(f"{name}.nc"))
            ...
            writer.append(t, snapshot)
            ckpt.save(step, capture(run), grid=writer)
    """

    def __init__(self, output, scene: Mapping):
        self.output = output
        self.scene = scene
        self.path = output.checkpoint_path

    @property
    def resuming(self) -> bool:
        """Whether the run continues from a restart file."""
        return self.output.resuming

    def load(self) -> Checkpoint | None:
        """Return the restart file to resume from (state read), or None if the run starts afresh.

        Raises
        ------
        NothingToResume
            If the run resumes but the restart file is gone.
        SceneChanged
            If the restart file was written for another scene.
        """
        if not self.resuming:
            return None
        if not self.path.is_file():
            raise NothingToResume(f"nothing to resume: {self.path} does not exist")
        return _same_scene(self.path, read_checkpoint(self.path), self.scene)

    def save(self, step: int, state: Mapping, *, time: float | None = None, **writers) -> Path:
        """Write the restart file after a snapshot: ``state`` after ``step`` steps, and each writer's ``count``.

        ``writers`` are ``name=writer`` (an object with ``count``, or None for a writer the run does not use).
        """
        counts = {name: w.count for name, w in writers.items() if w is not None}
        return write_checkpoint(self.path, scene=self.scene, step=step, snapshots=counts, state=state, time=time)


def start_or_resume(restored, save, **writers) -> int:
    """Begin a run's output or continue it from a restart file; return the step to continue from.

    Without one (``restored`` None) ``save(0)`` writes the first snapshot and
    the run starts at step 0; with one, each writer given by name (as it was
    named to :meth:`Checkpointer.save`; None for an absent one) is cut back to
    the restart file's snapshot count and the run continues at its step.
    """
    if restored is None:
        save(0)
        return 0
    for name, writer in writers.items():
        if writer is not None:
            writer.resume(restored.snapshots[name])
    return restored.step


__all__ = ["CHECKPOINT_SUFFIX", "FORMAT_VERSION", "Checkpoint", "CheckpointError", "Checkpointer",
           "NothingToResume", "SceneChanged", "canonical_scene", "check_scene", "checkpoint_name", "read_checkpoint",
           "scene_differences", "start_or_resume", "write_checkpoint"]
