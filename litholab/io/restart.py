"""Checkpoints of scene runs, and resuming a run that was interrupted.

At every snapshot a scene run writes ``<name>.checkpoint.pkl`` beside its
outputs (under a temporary name, then renamed, so the file is always whole):
the whole run state -- the built run objects (markers with their ids,
temperatures, interface chains, the Landlab grid and its fields, the Landlab
components and the eroders' internal state, every random generator), the step
index and model time -- and how many snapshots each output file held then.
``litholab run SCENE --resume`` (``run_scene(..., resume=True)``) loads it,
cuts the outputs back to those snapshot counts (a kill may have come after a
later snapshot was written but before its checkpoint) and goes on; the
resumed run's files are bit for bit those of a run that was never interrupted.
A completed run removes its checkpoint unless asked to keep it
(``--keep-checkpoint``).

File format: the line ``LITHOLAB-CHECKPOINT 1``, one line of JSON (the
header: scene, kind, step, time, snapshot counts, litholab and Python
versions), then a pickle of the state. The header is read without unpickling,
so that a changed scene is refused before anything is built.

.. warning::
   A checkpoint is a pickle: loading it runs code named in the file. Resume
   only checkpoints you (or your own runs) wrote; never one from an untrusted
   source.

The state is pickled with the standard library's :mod:`pickle`, extended to
the local functions (closures) of litholab modules, which scene builders use
as process steps (``lambda dt: flow.run_one_step()``): their code is stored
with :mod:`marshal`, which is why a checkpoint is refused by another Python
version. NumPy views stay views of the array they view (plain pickling would
copy them apart). Attributes listed in :data:`TRANSIENT` are left out: a
linear-solver workspace's factorisation (a C library's object) is rebuilt at
the first solve after a resume. Everything else the runs hold pickles as it
is: Landlab grids and components, litholab models and marker swarms, NumPy
generators and numba dispatchers (by reference).

This module imports only the standard library.
"""

from __future__ import annotations

import copy
import importlib
import io
import json
import marshal
import os
import pickle
import sys
import types
from collections.abc import Mapping
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path

from litholab import __version__

#: Suffix of a run's checkpoint file: ``<name>.checkpoint.pkl``.
CHECKPOINT_SUFFIX = ".checkpoint.pkl"
_MAGIC = b"LITHOLAB-CHECKPOINT 1\n"


class NothingToResume(FileNotFoundError):
    """``resume`` was asked for, but the output folder holds no checkpoint of the run."""


class SceneChanged(ValueError):
    """The scene differs from the one the checkpoint was written for; the message names the keys."""


class CheckpointError(ValueError):
    """A checkpoint file that cannot be read (truncated, another format, another Python or litholab)."""


def checkpoint_name(name: str) -> str:
    """Return the file name of run ``name``'s checkpoint.

    Examples
    --------
    >>> checkpoint_name("column")
    'column.checkpoint.pkl'
    """
    return f"{name}{CHECKPOINT_SUFFIX}"


# --------------------------------------------------------------------------- pickling
def _function(code: bytes, module: str, name: str, qualname: str, defaults, kwdefaults, cells):
    """Rebuild a local function of a litholab module pickled by :class:`_Pickler`."""
    fn = types.FunctionType(marshal.loads(code), importlib.import_module(module).__dict__, name, defaults,
                            tuple(types.CellType(c) for c in cells) or None)
    fn.__qualname__ = qualname
    fn.__kwdefaults__ = kwdefaults
    return fn


#: Attributes that a checkpoint leaves out (set to None), by class: they hold what cannot be pickled
#: (a sparse factorisation held by a C library) and what the object rebuilds when it finds None.
TRANSIENT: dict[tuple[str, str], tuple[str, ...]] = {
    ("litholab.linalg", "_Entry"): ("factor",),   # a linear-solver workspace refactorises at its next solve
}


def _view(root, offset: int, shape: tuple, strides: tuple, dtype):
    """Rebuild a NumPy view of ``root`` pickled by :class:`_Pickler`."""
    import numpy as np

    return np.ndarray(shape, dtype, buffer=root, offset=offset, strides=strides)


class _Pickler(pickle.Pickler):
    """A pickler that keeps NumPy views as views and also stores the local functions of litholab modules.

    Plain pickling copies every array on its own, so that a view (a model's
    conductivity row of its property table, a Landlab field reshaped to the
    raster) would come back as a separate array that no longer follows the
    one it viewed. A view is stored instead as its base array (stored once,
    shared by every view of it) with the offset, shape and strides.
    """

    def __init__(self, *args, **kwargs):
        import numpy as np

        super().__init__(*args, **kwargs)
        self._ndarray = np.ndarray

    def reducer_override(self, obj):
        transient = TRANSIENT.get((type(obj).__module__, type(obj).__qualname__))
        if transient and any(getattr(obj, name, None) is not None for name in transient):
            clone = copy.copy(obj)
            for name in transient:
                setattr(clone, name, None)
            return clone.__reduce_ex__(5)
        if type(obj) is self._ndarray and isinstance(obj.base, self._ndarray) and not obj.dtype.hasobject:
            root = obj.base
            while isinstance(root.base, self._ndarray):
                root = root.base
            if root.flags.c_contiguous or root.flags.f_contiguous:
                offset = obj.__array_interface__["data"][0] - root.__array_interface__["data"][0]
                return _view, (root, offset, obj.shape, obj.strides, obj.dtype)
        if (type(obj) is types.FunctionType and "<locals>" in obj.__qualname__
                and str(obj.__module__).split(".")[0] == "litholab"):
            try:
                cells = tuple(c.cell_contents for c in obj.__closure__ or ())
            except ValueError:
                raise pickle.PicklingError(f"cannot checkpoint {obj.__qualname__}: a variable it refers to "
                                           f"is not set yet") from None
            return _function, (marshal.dumps(obj.__code__), obj.__module__, obj.__name__, obj.__qualname__,
                               obj.__defaults__, obj.__kwdefaults__, cells)
        return NotImplemented


def dumps(state) -> bytes:
    """Pickle ``state`` (protocol 5), including local functions of litholab modules.

    Examples
    --------
    >>> import pickle
    >>> pickle.loads(dumps({"step": 3}))
    {'step': 3}
    """
    buffer = io.BytesIO()
    _Pickler(buffer, protocol=5).dump(state)
    return buffer.getvalue()


# --------------------------------------------------------------------------- scenes
def canonical_scene(scene: Mapping) -> dict:
    """Return ``scene`` as plain JSON data (what a checkpoint stores and compares)."""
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
    """Return one line per scene key whose value differs between a checkpoint's scene and ``scene``.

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


# --------------------------------------------------------------------------- files
@dataclass
class Checkpoint:
    """A checkpoint as read by :func:`read_checkpoint`.

    Attributes
    ----------
    path : pathlib.Path
        The file.
    header : dict
        ``kind``, ``name``, ``scene`` (the canonical scene), ``step`` (steps
        taken), ``time`` (model time, in the run's time unit), ``snapshots``
        (``{writer: snapshots it held}``), ``litholab``, ``python``, ``written``.
    state : object
        The unpickled run state (None when read with ``state=False``).
    """

    path: Path
    header: dict
    state: object = field(default=None, repr=False)

    @property
    def step(self) -> int:
        """Steps the run had taken at the checkpoint."""
        return int(self.header["step"])

    @property
    def snapshots(self) -> dict[str, int]:
        """``{writer name: snapshots written}`` at the checkpoint."""
        return dict(self.header["snapshots"])


def _python() -> str:
    return ".".join(map(str, sys.version_info[:2]))


def write_checkpoint(path, *, scene: Mapping, step: int, snapshots: Mapping[str, int], state,
                     time: float | None = None) -> Path:
    """Write a checkpoint atomically (temporary file, flushed to disk, renamed); return its path.

    Parameters
    ----------
    path : path
        The checkpoint file (``<out>/<name>.checkpoint.pkl``).
    scene : mapping
        The scene of the run (``[model] kind`` and ``name`` are read from it).
    step : int
        Steps taken (>= 0).
    snapshots : mapping
        ``{writer name: snapshots written}``, for example ``{"grid": 3, "markers": 3}``.
    state : object
        The run state, pickled with :func:`dumps`.
    time : float, optional
        Model time, stored in the header for people reading it (the state holds the exact value).
    """
    path = Path(path)
    data = dumps(state)
    header = {"kind": canonical_scene(scene).get("model", {}).get("kind"), "name": scene.get("name"),
              "step": int(step), "time": time, "snapshots": {k: int(v) for k, v in snapshots.items()},
              "litholab": __version__, "python": _python(),
              "written": datetime.now(UTC).isoformat(timespec="seconds"),
              "scene": canonical_scene(scene)}
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        with open(tmp, "wb") as fh:
            fh.write(_MAGIC)
            fh.write(json.dumps(header, sort_keys=True).encode() + b"\n")
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException as err:
        tmp.unlink(missing_ok=True)
        if isinstance(err, OSError) and (err.filename is None or err.filename == str(tmp)):
            raise OSError(err.errno, err.strerror or str(err), str(path)) from err  # name the checkpoint
        raise
    return path


def read_checkpoint(path, *, state: bool = True) -> Checkpoint:
    """Read a checkpoint; with ``state=False`` only its header (nothing is unpickled).

    The state is a pickle: read only checkpoints you trust (see the module notes).

    Raises
    ------
    FileNotFoundError
        If ``path`` does not exist.
    CheckpointError
        If it is not a litholab checkpoint, is truncated, or was written by
        another Python or litholab version.
    """
    path = Path(path)
    with open(path, "rb") as fh:
        magic = fh.readline()
        if magic != _MAGIC:
            raise CheckpointError(f"{path} is not a litholab checkpoint (it starts with {magic[:40]!r})")
        try:
            header = json.loads(fh.readline())
        except ValueError:
            raise CheckpointError(f"checkpoint {path} has an unreadable header") from None
        for what, mine in (("python", _python()), ("litholab", __version__)):
            if header.get(what) != mine:
                raise CheckpointError(f"checkpoint {path} was written by {what} {header.get(what)}, this is "
                                      f"{what} {mine}; resume it with that version or rerun with --overwrite")
        if not state:
            return Checkpoint(path, header)
        try:
            return Checkpoint(path, header, pickle.load(fh))
        except (EOFError, pickle.UnpicklingError) as err:
            raise CheckpointError(f"checkpoint {path} is truncated or damaged ({err}); rerun with "
                                  f"--overwrite") from None


def check_scene(path, scene: Mapping) -> Checkpoint:
    """Return the header of checkpoint ``path`` if it was written for ``scene``; else raise :class:`SceneChanged`.

    Raises
    ------
    SceneChanged
        Naming every scene key that differs (up to five) and the value in the checkpoint.
    """
    ckpt = read_checkpoint(path, state=False)
    diff = scene_differences(ckpt.header.get("scene", {}), scene)
    if diff:
        more = f"; and {len(diff) - 5} more" if len(diff) > 5 else ""
        raise SceneChanged(f"cannot resume {path}: the scene differs from the one it was written for: "
                           f"{'; '.join(diff[:5])}{more}; restore the scene, or rerun with --overwrite")
    return ckpt


class Checkpointer:
    """Write a run's checkpoint at each snapshot and load it when the run resumes.

    Parameters
    ----------
    output : litholab.io.output.RunOutput
        The run's (entered) output; it knows the checkpoint's path and whether
        the run resumes.
    scene : mapping
        The run's scene (stored in every checkpoint, compared on resume).

    Examples
    --------
    A runner (sketch)::

        with RunOutput(out_dir, name) as out:
            ckpt = Checkpointer(out, scene)
            restored = ckpt.load()              # None unless resuming
            model = build(scene) if restored is None else restored.state
            writer = SnapshotWriter(out.file(f"{name}.nc"))
            if restored is not None:
                writer.resume(restored.snapshots["grid"])
            ...
            writer.append(t, snapshot)
            ckpt.save(step, model, grid=writer)
    """

    def __init__(self, output, scene: Mapping):
        self.output = output
        self.scene = scene
        self.path = output.checkpoint_path

    @property
    def resuming(self) -> bool:
        """Whether the run continues from a checkpoint."""
        return self.output.resuming

    def load(self) -> Checkpoint | None:
        """Return the checkpoint to resume from (state unpickled), or None if the run starts afresh.

        Raises
        ------
        NothingToResume
            If the run resumes but the checkpoint is gone.
        SceneChanged
            If the checkpoint was written for another scene.
        """
        if not self.resuming:
            return None
        if not self.path.is_file():
            raise NothingToResume(f"nothing to resume: {self.path} does not exist")
        check_scene(self.path, self.scene)
        return read_checkpoint(self.path)

    def save(self, step: int, state, *, time: float | None = None, **writers) -> Path:
        """Write the checkpoint after a snapshot: ``state`` after ``step`` steps, and each writer's ``count``.

        ``writers`` are ``name=writer`` (an object with ``count``, or None for a writer the run does not use).
        """
        counts = {name: w.count for name, w in writers.items() if w is not None}
        return write_checkpoint(self.path, scene=self.scene, step=step, snapshots=counts, state=state, time=time)


def start_or_resume(restored, save, **writers) -> int:
    """Begin a run's output or continue it from a checkpoint; return the step to continue from.

    Without a checkpoint (``restored`` None) ``save(0)`` writes the first
    snapshot and the run starts at step 0; with one, each writer given by name
    (as it was named to :meth:`Checkpointer.save`; None for an absent one) is
    cut back to the checkpoint's snapshot count and the run continues at its step.
    """
    if restored is None:
        save(0)
        return 0
    for name, writer in writers.items():
        if writer is not None:
            writer.resume(restored.snapshots[name])
    return restored.step


__all__ = ["CHECKPOINT_SUFFIX", "Checkpoint", "CheckpointError", "Checkpointer", "NothingToResume", "SceneChanged",
           "check_scene", "checkpoint_name", "dumps", "read_checkpoint", "scene_differences", "start_or_resume",
           "write_checkpoint"]
