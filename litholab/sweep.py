"""Parameter sweeps of any scene on a ``dask.distributed`` cluster.

A sweep runs one scene many times, each *member* with its own overrides of
the scene's keys: the Cartesian product of values per key
(``{"uplift.rate": [1e-3, 2e-3], "hillslope.linear_diffusivity": [0.01, 0.05]}``
makes four members) or an explicit list of members (one mapping of overrides
each). Every member is a normal scene run (:func:`litholab.scenes.run_scene`)
in its own folder, with its own NetCDF file and its own seed, executed as one
task on a dask cluster: a :class:`distributed.LocalCluster` by default (one
process per worker, one thread each, BLAS/OpenMP/numba threads pinned to 1),
or any running scheduler given by its address (a cluster of
``dask-jobqueue``, for example), the only change between a laptop and a
cluster. ``litholab sweep`` is the command line of :func:`run`.

Layout of the output folder ``out``::

    out/members/<key>/<name>.nc     the member's run (and its other files, its manifest <name>.run.json)
    out/members/<key>/member.json   the member's record: overrides, seeds, status, error, wall time, summary
    out/summary.nc                  one Dataset over all members

``<key>`` is readable and stable: the overrides in key order,
``hillslope.linear_diffusivity=0.05__uplift.rate=0.001``, reduced to the
characters ``A-Z a-z 0-9 . _ = + -``, then ``-`` and the first 8 hex digits of
the SHA-256 of the overrides (so that two members never share a folder).

Seeds: each key of the scene kind's schema named ``seed`` (``[grid] seed`` of
a landscape, ``[grid] seed`` and ``[section] seed`` of a section) that the
sweep does not override gets, per member, the integer in ``[0, 2**31)`` read
from the first 4 bytes (little-endian) of the SHA-256 of
``"<scene's seed>:<seed key>:<member's canonical overrides>"``: it depends on
the member's overrides, not on its position, so that growing the sweep keeps
the seeds (and the results) of the members already run. ``seed="scene"``
keeps the scene's seeds in every member instead (the same initial noise
throughout, so that differences come from the parameters alone).

Resumable and fault tolerant:

* a member is *complete* when its run's manifest says ``complete``, every file
  it lists exists, and its ``member.json`` says ``complete`` for the same
  member scene; a rerun skips complete members (and starts no cluster if
  nothing is left to run); a complete member whose scene differs from the one
  asked for (the base scene changed) is refused unless ``overwrite=True``;
* a member whose overrides its scene kind refuses (checked with
  :func:`litholab.scenes.validate_scene` before anything is submitted) is
  recorded ``failed`` with the refusal, in ``member.json`` and in the summary;
  a member that raises while it runs (a failure of the model) is recorded the
  same way by its task, which returns that record instead of raising, so that
  dask does not retry it; neither stops the other members;
* a worker that dies (killed, out of memory) while running a member: the
  scheduler runs the task again on a live worker (up to
  ``distributed.scheduler.allowed-failures`` times); the member continues from
  its checkpoint, or starts again cleanly when it has none. The dead
  process's lock is stale (:mod:`litholab.io.output`); on another host than
  the rerun's, a lock is stale when its process is not one of the cluster's
  live workers.

The summary ``out/summary.nc`` (written to ``summary.part.nc`` and renamed)
has the swept keys as dimensions (Cartesian sweep) or a ``member`` dimension
(list of members, the overrides as coordinates along it), and per member:
the variables its scene kind declares (a runner module's
``summary(out_dir, scene)``, see :func:`litholab.scenes.kinds.kind_summary`:
final mean and maximum elevation, mean cumulative exhumation, mean surface
ages, ...; NaN where a member failed), ``wall_time`` (s), ``status``
(``complete`` or ``failed``), ``error`` and ``path`` (the member folder,
relative to ``out``), and the member's seeds (``seed:grid.seed``, ...).
``out`` must be a folder that
the client and every worker see (a shared file system on a cluster).
"""

from __future__ import annotations

import contextlib
import csv
import hashlib
import itertools
import json
import math
import numbers
import os
import re
import socket
import sys
import time
import tomllib
import uuid
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path

from litholab.registry import check_name, names, register
from litholab.scenes.summary import summarise_maps

#: Environment of the worker processes of the LocalCluster that :func:`run` starts: one thread per
#: worker for BLAS, OpenMP (Landlab's kernels) and numba, so that workers do not compete for the cores.
WORKER_ENV: dict[str, str] = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
                              "NUMBA_NUM_THREADS": "1"}
#: Folder of the members inside a sweep's output folder.
MEMBERS = "members"
#: The record of one member, inside its folder.
RECORD = "member.json"
#: The sweep's summary Dataset, inside its output folder.
SUMMARY = "summary.nc"
register("sweep_seed", "member", "member",
         description="each member's own seeds, derived from its overrides (SHA-256 of its key)")
register("sweep_seed", "scene", "scene", description="every member keeps the scene's seeds")
#: Values of ``seed`` (family ``sweep_seed``).
SEED_MODES = names("sweep_seed")

_SAFE = re.compile(r"[^A-Za-z0-9._=+-]+")


# --------------------------------------------------------------------------- overrides
def parse_value(text: str):
    """Return the value of one override as TOML reads it; text that is no TOML value stays a string.

    Examples
    --------
    >>> parse_value("1e-3"), parse_value("500"), parse_value("true"), parse_value("[12, 16]")
    (0.001, 500, True, [12, 16])
    >>> parse_value("D8"), parse_value('"D8"')
    ('D8', 'D8')
    """
    text = text.strip()
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def split_values(text: str) -> list[str]:
    """Split ``text`` at the commas outside brackets, braces and quotes.

    Examples
    --------
    >>> split_values("1,2.5, 3")
    ['1', '2.5', ' 3']
    >>> split_values('[12,16],[20,30],"a,b"')
    ['[12,16]', '[20,30]', '"a,b"']
    """
    parts, depth, quote, start = [], 0, None, 0
    for i, ch in enumerate(text):
        if quote:
            if ch == quote:
                quote = None
        elif ch in "\"'":
            quote = ch
        elif ch in "[{":
            depth += 1
        elif ch in "]}":
            depth -= 1
        elif ch == "," and depth == 0:
            parts.append(text[start:i])
            start = i + 1
    parts.append(text[start:])
    return parts


def check_key(key, parameter: str = "override") -> str:
    """Return ``key`` if it is a dotted scene key ``section.key`` (or deeper), else raise ``ValueError``.

    Examples
    --------
    >>> check_key("materials.basement.erodibility")
    'materials.basement.erodibility'
    >>> check_key("spacing")
    Traceback (most recent call last):
    ...
    ValueError: override key must be section.key (for example grid.spacing), got 'spacing'
    """
    parts = key.split(".") if isinstance(key, str) else []
    if len(parts) < 2 or not all(p.strip() == p and p for p in parts):
        raise ValueError(f"{parameter} key must be section.key (for example grid.spacing), got {key!r}")
    return key


def parse_set(text: str) -> tuple[str, list]:
    """Parse one ``--set section.key=v1,v2,...``; return ``(key, [values])`` (TOML values).

    Raises
    ------
    ValueError
        If there is no ``=``, the key is not dotted, a value is empty or a
        value is repeated.

    Examples
    --------
    >>> parse_set("uplift.rate=1e-3,2e-3")
    ('uplift.rate', [0.001, 0.002])
    >>> parse_set("grid.shape=[12,16]")
    ('grid.shape', [[12, 16]])
    >>> parse_set("uplift.rate")
    Traceback (most recent call last):
    ...
    ValueError: --set must be section.key=value[,value...], got 'uplift.rate'
    """
    key, sep, values = text.partition("=")
    if not sep:
        raise ValueError(f"--set must be section.key=value[,value...], got {text!r}")
    key = check_key(key.strip(), "--set")
    raw = split_values(values)
    if any(not v.strip() for v in raw):
        raise ValueError(f"--set {key}: every value must be non-empty, got {values!r}")
    parsed = [parse_value(v) for v in raw]
    _check_unique(key, parsed, "--set")
    return key, parsed


def _check_unique(key: str, values: Sequence, parameter: str) -> None:
    seen = set()
    for v in values:
        c = _canonical(v)
        if c in seen:
            raise ValueError(f"{parameter} {key}: value {v!r} is given twice")
        seen.add(c)


def read_list(path: str | Path) -> list[dict]:
    """Read a list of members: one mapping of overrides ``{section.key: value}`` per member.

    A ``.json`` file holds a list of objects; any other file is CSV with a
    header row of dotted keys and one member per row, each cell a TOML value
    (``0.001``, ``true``, ``"D8"``, ``[12, 16]``; a bare word is a string).

    Raises
    ------
    FileNotFoundError
        If the file does not exist.
    ValueError
        If a key is not dotted, a row has a different number of cells than the
        header, or the file holds no member.
    """
    path = Path(path)
    text = path.read_text()
    if path.suffix.lower() == ".json":
        rows = json.loads(text)
        if not isinstance(rows, list) or not all(isinstance(r, dict) for r in rows):
            raise ValueError(f"member list {str(path)!r} must hold a JSON list of objects {{\"section.key\": value}}")
    else:
        reader = csv.reader(line for line in text.splitlines() if line.strip() and not line.lstrip().startswith("#"))
        table = list(reader)
        if not table:
            raise ValueError(f"member list {str(path)!r} is empty (expected a header row of section.key names)")
        header = [h.strip() for h in table[0]]
        rows = []
        for n, row in enumerate(table[1:], start=2):
            if len(row) != len(header):
                raise ValueError(f"member list {str(path)!r} line {n}: {len(row)} values for {len(header)} keys "
                                 f"({', '.join(header)})")
            rows.append({k: parse_value(v) for k, v in zip(header, row)})
    for row in rows:
        for key in row:
            check_key(key, f"member list {str(path)!r}:")
    if not rows:
        raise ValueError(f"member list {str(path)!r} holds no member")
    return rows


def apply_overrides(scene: Mapping, overrides: Mapping) -> dict:
    """Return a copy of ``scene`` with ``overrides`` ``{"section.key": value}`` set.

    A dotted key walks nested tables (``materials.basement.erodibility``) and,
    by integer components, arrays (``layers.0.bottom_m``); a missing table on
    the way is created, so that the scene's validator judges the result (an
    unknown key is its error, naming the key).

    Raises
    ------
    ValueError
        If a key walks into a value that is neither a table nor an array, or
        an array index is out of range.

    Examples
    --------
    >>> apply_overrides({"grid": {"spacing": 400.0}}, {"grid.spacing": 500.0, "uplift.rate": 2e-3})
    {'grid': {'spacing': 500.0}, 'uplift': {'rate': 0.002}}
    """
    out = json.loads(json.dumps(scene))  # deep copy, TOML values only
    for key, value in overrides.items():
        parts = check_key(key).split(".")
        node = out
        for depth, part in enumerate(parts):
            last = depth == len(parts) - 1
            where = ".".join(parts[:depth]) or "scene"
            if isinstance(node, list):
                if not part.isdigit() or int(part) >= len(node):
                    raise ValueError(f"override {key}: {where} is an array of {len(node)} entries, "
                                     f"{part!r} is not an index of it")
                part = int(part)
            elif not isinstance(node, dict):
                raise ValueError(f"override {key}: {where} = {node!r} is not a table")
            if last:
                node[part] = value
            else:
                if isinstance(node, dict) and part not in node:
                    node[part] = {}
                node = node[part]
    return out


def _plain(value):
    """``value`` with numpy scalars and arrays as Python numbers and lists (scene values are TOML values)."""
    tolist = getattr(value, "tolist", None)
    return tolist() if callable(tolist) and not isinstance(value, (str, bytes)) else value


def _canonical(value) -> str:
    return json.dumps(value, sort_keys=True, separators=(",", ":"))


def _format(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, str):
        return value
    return _canonical(value)


def member_key(overrides: Mapping) -> str:
    """Return the folder name of the member with ``overrides``: readable, stable, unique.

    Examples
    --------
    >>> member_key({"uplift.rate": 1e-3, "grid.spacing": 500})
    'grid.spacing=500__uplift.rate=0.001-87b01c4d'
    """
    items = sorted(overrides.items())
    readable = _SAFE.sub("_", "__".join(f"{k}={_format(v)}" for k, v in items)).strip("._") or "base"
    digest = hashlib.sha256(_canonical([[k, v] for k, v in items]).encode()).hexdigest()[:8]
    return f"{readable[:120]}-{digest}"


def _derived_seed(base: int, path: str, overrides: Mapping) -> int:
    text = f"{base}:{path}:{_canonical(sorted(overrides.items()))}"
    return int.from_bytes(hashlib.sha256(text.encode()).digest()[:4], "little") & 0x7FFFFFFF


# --------------------------------------------------------------------------- members
@dataclass
class Member:
    """One member of a sweep.

    Attributes
    ----------
    index : int
        Position in the sweep (row-major over the swept dimensions).
    position : tuple of int
        Index along each dimension of the summary.
    key : str
        Folder name (:func:`member_key`).
    overrides : dict
        ``{section.key: value}`` of this member.
    seeds : dict
        ``{section.key: seed}`` set by the sweep (:func:`member_scenes`).
    scene : dict or None
        The member's scene; None if the overrides could not be applied (then
        ``error`` says why).
    error : str or None
        Why the overrides could not be applied.
    """

    index: int
    position: tuple
    key: str
    overrides: dict
    seeds: dict = field(default_factory=dict)
    scene: dict | None = None
    error: str | None = None

    @property
    def scene_sha(self) -> str:
        """SHA-256 of the member's scene (canonical JSON), '' without a scene."""
        return "" if self.scene is None else hashlib.sha256(_canonical(self.scene).encode()).hexdigest()


def _kind_module(kind):
    from litholab.registry import get, names
    from litholab.scenes.kinds import ModuleKind

    if kind not in names("scene_kind"):
        return None
    runner = get("scene_kind", kind)
    return runner.load() if isinstance(runner, ModuleKind) else runner


def seed_keys(scene: Mapping) -> dict[str, int]:
    """Return ``{section.key: seed}`` of the seeds of ``scene``: its kind's schema keys named ``seed``.

    The value is the scene's, else the schema's default (0 when it has none).
    A kind without a ``SCHEMA`` (``{section: {key: Key}}``) has no seeds.
    """
    module = _kind_module(scene.get("model", {}).get("kind") if isinstance(scene.get("model"), Mapping) else None)
    schema = getattr(module, "SCHEMA", None) or {}
    seeds = {}
    for section, keys in schema.items():
        if isinstance(keys, Mapping) and "seed" in keys:
            table = scene.get(section, {})
            value = table.get("seed") if isinstance(table, Mapping) else None
            if value is None:
                default = getattr(keys["seed"], "default", 0)
                value = default if isinstance(default, numbers.Integral) else 0
            seeds[f"{section}.seed"] = value
    return seeds


def member_scenes(scene: Mapping, overrides, *, seed: str = "member") -> tuple[list[Member], dict]:
    """Expand a sweep into its members.

    Parameters
    ----------
    scene : mapping
        The base scene (loaded).
    overrides : mapping or sequence of mappings
        ``{section.key: [values]}`` (a list, a tuple or a numpy array of
        values): the Cartesian product, one dimension per key in the order
        given; or a sequence of ``{section.key: value}``, one member each.
    seed : {"member", "scene"}, optional
        ``member`` (default): every seed key of the scene's kind that is not
        overridden gets a seed derived from the member's overrides (module
        notes); ``scene``: the scene's seeds everywhere.

    Returns
    -------
    members : list of Member
    dims : dict
        ``{dimension: [coordinate values]}`` of the summary: the swept keys,
        or ``{"member": [0, 1, ...]}`` for a list.

    Raises
    ------
    ValueError, TypeError
        If ``overrides`` is empty, a key is not dotted, a key has no values or
        a repeated value, two listed members are the same, or ``seed`` is not
        one of :data:`SEED_MODES`.
    """
    check_name("sweep_seed", seed, "seed")
    if isinstance(overrides, Mapping):
        if not overrides:
            raise ValueError("overrides must give at least one section.key with its values, got {}")
        dims = {}
        for key, values in overrides.items():
            check_key(key)
            if isinstance(values, (str, bytes, Mapping)) or not hasattr(values, "__iter__") or not len(values):
                raise TypeError(f"overrides[{key!r}] must be a non-empty list of values, got {values!r}")
            values = [_plain(v) for v in values]
            _check_unique(key, values, "overrides")
            dims[key] = values
        rows = [(pos, dict(zip(dims, (dims[k][i] for k, i in zip(dims, pos)))))
                for pos in itertools.product(*(range(len(v)) for v in dims.values()))]
    else:
        if isinstance(overrides, (str, bytes)) or not isinstance(overrides, Sequence) or not overrides:
            raise TypeError(f"overrides must be a mapping {{section.key: [values]}} or a non-empty list of "
                            f"mappings {{section.key: value}}, got {overrides!r}")
        rows = []
        for i, row in enumerate(overrides):
            if not isinstance(row, Mapping):
                raise TypeError(f"overrides[{i}] must be a mapping {{section.key: value}}, got {row!r}")
            for key in row:
                check_key(key, f"overrides[{i}]")
            rows.append(((i,), {k: _plain(v) for k, v in row.items()}))
        dims = {"member": list(range(len(rows)))}
    base_seeds = seed_keys(scene)
    members, keys = [], {}
    for index, (position, values) in enumerate(rows):
        key = member_key(values)
        if key in keys:
            raise ValueError(f"overrides: members {keys[key]} and {index} are the same ({values})")
        keys[key] = index
        seeds = {} if seed == "scene" else {path: _derived_seed(base, path, values)
                                            for path, base in base_seeds.items() if path not in values}
        member = Member(index, position, key, values, seeds)
        try:
            member.scene = apply_overrides(scene, {**values, **seeds})
        except (ValueError, TypeError) as err:
            member.error = f"{type(err).__name__}: {err}"
        members.append(member)
    return members, dims


# --------------------------------------------------------------------------- one member (runs on a worker)
def _read_json(path: Path) -> dict:
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return {}


def _write_json(path: Path, data: dict) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(json.dumps(data, indent=1, default=str) + "\n")
    os.replace(tmp, path)


def run_complete(member_dir: str | Path, name: str) -> bool:
    """Whether the run ``name`` in ``member_dir`` finished: its manifest says ``complete`` and its files exist."""
    member_dir = Path(member_dir)
    manifest = _read_json(member_dir / f"{name}.run.json")
    files = manifest.get("files")
    return (manifest.get("status") == "complete" and isinstance(files, list) and bool(files)
            and all((member_dir / f).is_file() for f in files))


def member_complete(member_dir: str | Path, name: str, scene_sha: str | None = None) -> bool:
    """Whether a member is complete: its run finished and its record says ``complete`` (for ``scene_sha``)."""
    record = _read_json(Path(member_dir) / RECORD)
    return (record.get("status") == "complete" and run_complete(member_dir, name)
            and (scene_sha is None or record.get("scene_sha") == scene_sha))


def _now() -> str:
    return datetime.now(UTC).isoformat(timespec="seconds")


def _error(err: BaseException) -> str:
    """``Type: message`` of an error, in one line (a KeyError's message without its quotes)."""
    text = err.args[0] if isinstance(err, KeyError) and len(err.args) == 1 and isinstance(err.args[0], str) else err
    return " ".join(f"{type(err).__name__}: {text}".split())[:2000]


def _take_lock_of_dead_worker(member_dir: Path, name: str) -> bool:
    """Remove the lock of ``name`` if it was left by a process that is not a live worker of this cluster.

    Used when a rerun on another host finds the lock of a worker that died
    (:mod:`litholab.io.output` judges locks of its own host). Returns whether
    the lock was removed.
    """
    try:
        from distributed import get_client
    except ImportError:
        return False
    lock = member_dir / f"{name}.lock"
    info = _read_json(lock)
    if not info or info.get("host") == socket.gethostname():
        return False
    try:
        live = get_client().run(lambda: (socket.gethostname(), os.getpid()))
    except Exception:
        return False
    if (info.get("host"), info.get("pid")) in {tuple(v) for v in live.values()}:
        return False
    stale = lock.with_name(f".{lock.name}.stale.{os.getpid()}")
    try:
        os.replace(lock, stale)
    except FileNotFoundError:
        return False
    stale.unlink(missing_ok=True)
    return True


def _run_once(scene: dict, member_dir: Path, name: str, same_scene: bool, overwrite: bool) -> list[Path]:
    """Run the member's scene, continuing or replacing what an earlier attempt left; return its files."""
    from litholab.scenes import run_scene

    if not overwrite and same_scene and run_complete(member_dir, name):
        return [member_dir / f for f in _read_json(member_dir / f"{name}.run.json")["files"]]
    resume = not overwrite and same_scene and (member_dir / f"{name}.checkpoint.pkl").is_file()
    # The member folder belongs to the sweep: what is not resumed is replaced.
    return run_scene(scene, member_dir, progress=False, overwrite=not resume, resume=resume)


def _register_kind(scene: Mapping, runner) -> None:
    """Register the scene's kind in this (worker) process from ``(runner, description)`` if it is not here."""
    from litholab.registry import names, register

    kind = scene.get("model", {}).get("kind")
    if runner is not None and isinstance(kind, str) and kind not in names("scene_kind"):
        register("scene_kind", kind, runner[0], description=runner[1])


class _Invalid(ValueError):
    """A member whose scene was refused before it was submitted (its message is the refusal)."""


def run_member(task: Mapping) -> dict:
    """Run one member in its folder and return its record; never raises for a failure of the member.

    This is the task a sweep submits to the cluster. It continues an
    interrupted run from its checkpoint, or replaces it; it does nothing when
    the run is complete for the same scene (a task run again after its worker
    died past the commit). Then it computes the kind's summary
    (:func:`litholab.scenes.kinds.kind_summary`) and writes ``member.json``.

    Parameters
    ----------
    task : mapping
        ``scene`` (the member's scene), ``dir`` (its folder), ``key``,
        ``overrides``, ``seeds``, ``scene_sha``, ``overwrite`` (bool), and
        ``runner``: the registry entry of a scene kind that is not built in,
        registered in the worker's process when it has no such kind.

    Returns
    -------
    dict
        The record: ``key``, ``overrides``, ``seeds``, ``scene_sha``,
        ``status`` (``complete``/``failed``), ``error`` ('' when complete),
        ``wall_time`` (s, of this attempt), ``files``, ``summary``
        (``{name: {"value": float, "attrs": {...}}}``), ``host``, ``pid``,
        ``started``, ``finished``.
    """
    from litholab import __version__
    from litholab.io.output import OutputLocked

    start = time.perf_counter()
    member_dir = Path(task["dir"])
    scene = task.get("scene")
    record = {"key": task["key"], "overrides": [[k, v] for k, v in task["overrides"].items()],
              "seeds": dict(task.get("seeds", {})), "scene_sha": task.get("scene_sha", ""),
              "status": "running", "error": "", "wall_time": math.nan, "files": [], "summary": {},
              "host": socket.gethostname(), "pid": os.getpid(), "litholab": __version__, "started": _now()}
    try:
        member_dir.mkdir(parents=True, exist_ok=True)
        if scene is None:
            raise _Invalid(task.get("error") or "the member has no scene")
        name = str(scene.get("name") or scene.get("model", {}).get("kind"))
        _register_kind(scene, task.get("runner"))
        # an earlier attempt is continued only if it ran this very scene (its record says so)
        same_scene = _read_json(member_dir / RECORD).get("scene_sha") == record["scene_sha"]
        _write_json(member_dir / RECORD, record)
        overwrite = bool(task.get("overwrite"))
        try:
            files = _run_once(scene, member_dir, name, same_scene, overwrite)
        except OutputLocked:
            if not _take_lock_of_dead_worker(member_dir, name):
                raise
            files = _run_once(scene, member_dir, name, same_scene, overwrite)
        record["files"] = [Path(f).name for f in files]
        record["summary"] = _member_summary(member_dir, scene)
        record["status"] = "complete"
    except _Invalid as err:
        record["status"], record["error"] = "failed", str(err)
    except Exception as err:
        record["status"], record["error"] = "failed", _error(err)
    record["wall_time"] = time.perf_counter() - start
    record["finished"] = _now()
    try:
        _write_json(member_dir / RECORD, record)
    except OSError as err:
        record["status"], record["error"] = "failed", _error(err)
    return record


def _member_summary(member_dir: Path, scene: Mapping) -> dict:
    from litholab.scenes.kinds import kind_summary

    func = kind_summary(scene.get("model", {}).get("kind"))
    if func is None:
        return {}
    out = {}
    for name, value in dict(func(member_dir, dict(scene))).items():
        attrs = dict(getattr(value, "attrs", {}) or {})
        out[str(name)] = {"value": float(value), "attrs": {k: str(v) for k, v in attrs.items()}}
    return out


# --------------------------------------------------------------------------- the cluster
def local_cluster(workers: int, **kwargs):
    """Start a :class:`distributed.LocalCluster` of ``workers`` processes, one thread each.

    The worker processes get :data:`WORKER_ENV` (BLAS, OpenMP and numba
    threads pinned to 1) before they start, as dask's
    ``distributed.nanny.pre-spawn-environ`` (with dask's own entries). The
    nanny sets those variables in the environment of the process that spawns
    the workers (this one) while the cluster runs and leaves them there
    (``litholab sweep`` gives its process's environment back afterwards).
    Further keyword arguments go to ``LocalCluster``.

    Raises
    ------
    ImportError
        If ``dask[distributed]`` is not installed (``pip install litholab[sweep]``).
    ValueError
        If ``workers`` is not a positive integer.
    """
    distributed = _distributed()
    import dask

    if isinstance(workers, bool) or not isinstance(workers, numbers.Integral) or workers < 1:
        raise ValueError(f"workers must be a positive integer (worker processes), got {workers!r}")
    options = dict(n_workers=int(workers), threads_per_worker=1, processes=True, dashboard_address=":0",
                   env=dict(WORKER_ENV))
    options.update(kwargs)
    pre_spawn = {**dask.config.get("distributed.nanny.pre-spawn-environ", {}), **WORKER_ENV}
    with dask.config.set({"distributed.nanny.pre-spawn-environ": pre_spawn}):  # read once by each nanny
        return distributed.LocalCluster(**options)


def _distributed():
    try:
        import distributed
    except ImportError as err:
        raise ImportError("a sweep runs on dask.distributed, which is not installed: pip install "
                          "'litholab[sweep]' (or 'dask[distributed]')") from err
    return distributed


class _Progress:
    """Progress over members: tqdm on a terminal, otherwise one line per member."""

    def __init__(self, total: int, desc: str, enabled: bool, stream=None):
        self.total, self.desc, self.enabled, self.n = total, desc, enabled, 0
        self.stream = sys.stderr if stream is None else stream
        self.bar = None
        if enabled and callable(getattr(self.stream, "isatty", None)) and self.stream.isatty():
            from tqdm import tqdm

            self.bar = tqdm(total=total, desc=desc, unit="member", file=self.stream, dynamic_ncols=True)

    def update(self, record: Mapping) -> None:
        self.n += 1
        if not self.enabled:
            return
        if self.bar is not None:
            self.bar.update()
            self.bar.set_postfix_str(f"{record['key']}: {record['status']}")
        else:
            print(f"{self.desc}: member {self.n}/{self.total} {record['status']} ({record['key']}, "
                  f"{record['wall_time']:.1f} s)", file=self.stream, flush=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _execute(tasks: list[dict], *, workers, scheduler, progress: bool, desc: str) -> list[dict]:
    """Run ``tasks`` (:func:`run_member`) on the cluster; return their records as they complete."""
    distributed = _distributed()
    records = []
    bar = _Progress(len(tasks), desc, progress)
    with contextlib.ExitStack() as stack:
        stack.callback(bar.close)
        if isinstance(scheduler, distributed.Client):
            client = scheduler
        elif scheduler is not None:
            client = stack.enter_context(distributed.Client(scheduler))
        else:
            cluster = stack.enter_context(local_cluster(workers or min(len(tasks), os.cpu_count() or 1)))
            client = stack.enter_context(distributed.Client(cluster))
        salt = uuid.uuid4().hex[:12]  # task keys of this call only: a scheduler may serve several sweeps
        futures = {client.submit(run_member, task, key=f"litholab-sweep-{salt}-{task['key']}", pure=False): task
                   for task in tasks}
        for future in distributed.as_completed(futures):
            task = futures[future]
            try:
                record = future.result()
            except Exception as err:
                record = {"key": task["key"], "overrides": [[k, v] for k, v in task["overrides"].items()],
                          "seeds": task.get("seeds", {}), "scene_sha": task.get("scene_sha", ""),
                          "status": "failed", "error": _error(err), "wall_time": math.nan, "files": [],
                          "summary": {}}
                _write_json(Path(task["dir"]) / RECORD, record)
            records.append(record)
            bar.update(record)
    return records


# --------------------------------------------------------------------------- the sweep
def run(scene, overrides, *, out, workers: int | None = None, scheduler=None, progress: bool = True,
        overwrite: bool = False, seed: str = "member"):
    """Run a parameter sweep of ``scene`` on a dask cluster; write and return its summary.

    Parameters
    ----------
    scene : str, pathlib.Path or mapping
        A built-in scene name, a scene TOML file (:func:`litholab.scenes.load_scene`)
        or a loaded scene.
    overrides : mapping or sequence of mappings
        ``{"section.key": [values]}``: the Cartesian product, one summary
        dimension per key in the order given; or a list of
        ``{"section.key": value}``, one member each (a ``member`` dimension).
        Values are in the scene's units (as the scene file writes them).
    out : str or pathlib.Path
        The sweep's folder: ``members/<key>/`` per member and ``summary.nc``;
        it must be visible to the client and to every worker.
    workers : int, optional
        Worker processes of the LocalCluster started when no ``scheduler`` is
        given (default: the smaller of the members to run and the CPU count).
    scheduler : str, distributed.Client or a dask cluster, optional
        The address of a running scheduler (``"tcp://10.0.0.1:8786"``), a
        Client, or a cluster object (``dask_jobqueue.SLURMCluster(...)``);
        then no LocalCluster is started and ``workers`` must be None.
    progress : bool, optional
        A progress bar over members (default True).
    overwrite : bool, optional
        Run every member again, replacing its files (default False: complete
        members are skipped).
    seed : {"member", "scene"}, optional
        Per-member seeds derived from the overrides (default) or the scene's
        seeds in every member (module notes).

    Returns
    -------
    xarray.Dataset
        The summary, as written to ``out/summary.nc`` (module notes); its
        attribute ``members_run`` counts the members this call ran.

    Raises
    ------
    ValueError, TypeError
        An unknown ``[model] kind``, bad ``overrides`` (:func:`member_scenes`), both ``workers`` and
        ``scheduler``, or complete members that were run with another scene
        (without ``overwrite``). Failures of members are not raised: they are
        in the summary's ``status`` and ``error``.
    ImportError
        If ``dask[distributed]`` is not installed and a member must run.
    FileNotFoundError
        If ``scene`` is neither a built-in scene nor a file.

    Notes
    -----
    The LocalCluster's workers are spawned processes that import the main
    module: in a script, call :func:`run` under ``if __name__ == "__main__":``.
    A member runs again after its worker died; with ``overwrite=True`` it
    then starts again from its beginning rather than from its checkpoint.
    """
    from litholab.registry import check_name
    from litholab.scenes import load_scene, validate_scene

    if workers is not None and scheduler is not None:
        raise ValueError(f"give workers (a LocalCluster) or scheduler (a running cluster), not both; got "
                         f"workers={workers!r}, scheduler={scheduler!r}")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, numbers.Integral)
                                or workers < 1):
        raise ValueError(f"workers must be a positive integer (worker processes), got {workers!r}")
    if not isinstance(scene, Mapping):
        scene = load_scene(scene, validate=False)
    scene = dict(scene)
    model = scene.get("model", {})
    kind = check_name("scene_kind", model.get("kind") if isinstance(model, Mapping) else None,
                      "scene [model] kind")
    name = str(scene.get("name") or kind)
    members, dims = member_scenes(scene, overrides, seed=seed)
    out = Path(out)
    folder = out / MEMBERS
    folder.mkdir(parents=True, exist_ok=True)

    records: dict[str, dict] = {}
    tasks, changed = [], []
    for m in members:
        member_dir = folder / m.key
        record = _read_json(member_dir / RECORD)
        if not overwrite and member_complete(member_dir, name):
            if record.get("scene_sha") == m.scene_sha:
                records[m.key] = record
                continue
            changed.append(m.key)
        if m.scene is not None:  # a scene its kind refuses fails here, without a cluster
            try:
                validate_scene(m.scene)
            except (ValueError, TypeError, KeyError) as err:
                m.error = _error(err)
        tasks.append({"scene": None if m.error else m.scene, "error": m.error, "dir": str(member_dir),
                      "key": m.key, "overrides": m.overrides, "seeds": m.seeds, "scene_sha": m.scene_sha,
                      "overwrite": overwrite})
    if changed:
        raise ValueError(f"{len(changed)} complete member(s) in {str(folder)!r} were run with another scene "
                         f"(first: {changed[0]}); write the sweep to another folder, or pass --overwrite "
                         f"(overwrite=True) to run every member again")
    runner = _user_runner(kind)
    for task in tasks:
        task["runner"] = runner
    local = [t for t in tasks if t["scene"] is None]
    for task in local:  # overrides that cannot be applied: recorded without a cluster
        records[task["key"]] = run_member(task)
    remote = [t for t in tasks if t["scene"] is not None]
    if remote:
        for record in _execute(remote, workers=workers, scheduler=scheduler, progress=progress,
                               desc=f"sweep {name}"):
            records[record["key"]] = record
    summary = build_summary(members, dims, records, scene=scene, out=out)
    summary.attrs["members_run"] = len(remote)  # by this call, on the cluster
    write_summary(summary, out / SUMMARY)
    return summary


def _user_runner(kind):
    """``(runner, description)`` of scene kind ``kind`` if it is not built in (it travels with the tasks), else None."""
    from litholab.registry import describe, get, names
    from litholab.scenes.kinds import BUILTIN_KINDS

    if not isinstance(kind, str) or kind in BUILTIN_KINDS or kind not in names("scene_kind"):
        return None
    return get("scene_kind", kind), describe("scene_kind")[kind]


def _coordinate(values: list):
    import numpy as np

    if all(isinstance(v, (bool, numbers.Number, str)) for v in values):
        if all(isinstance(v, str) for v in values):
            return np.array(values, dtype=object)
        if all(isinstance(v, numbers.Number) and not isinstance(v, bool) for v in values):
            return np.array(values)
        if all(isinstance(v, bool) for v in values):
            return np.array(values, dtype=bool)
    return np.array([_format(v) for v in values], dtype=object)


def _units(scene: Mapping, key: str) -> str | None:
    """Units of ``section.key`` from the scene kind's schema, None if unknown."""
    section, _, leaf = key.partition(".")
    module = _kind_module(scene.get("model", {}).get("kind") if isinstance(scene.get("model"), Mapping) else None)
    if section == "materials" and leaf.count(".") == 1:
        from litholab.scenes.schema import material_schema

        spec = material_schema().get(leaf.split(".")[1])
    else:
        spec = (getattr(module, "SCHEMA", None) or {}).get(section, {}).get(leaf)
    units = getattr(spec, "units", None)
    return units or None


def build_summary(members: list[Member], dims: Mapping, records: Mapping[str, Mapping], *, scene: Mapping,
                  out: str | Path):
    """Assemble the summary Dataset of a sweep from its members' records (:func:`run_member`).

    Returns
    -------
    xarray.Dataset
        Dimensions ``dims``; variables ``status``, ``error``, ``path``,
        ``wall_time`` (s), the members' seeds and the kind's summary variables
        (NaN where a member has none), with ``units`` and ``long_name``.
    """
    import numpy as np
    import xarray as xr

    from litholab import __version__

    shape = tuple(len(v) for v in dims.values())
    names = list(dims)

    def full(fill, dtype):
        return np.full(shape, fill, dtype=dtype)

    status, error, path = full("missing", object), full("", object), full("", object)
    wall = full(np.nan, float)
    seeds: dict[str, np.ndarray] = {}
    values: dict[str, np.ndarray] = {}
    attrs: dict[str, dict] = {}
    for m in members:
        record = records.get(m.key, {})
        pos = m.position
        status[pos] = record.get("status", "missing")
        error[pos] = record.get("error", "")
        path[pos] = f"{MEMBERS}/{m.key}"
        wall[pos] = record.get("wall_time", np.nan)
        for k, s in m.seeds.items():
            seeds.setdefault(k, full(-1, np.int64))[pos] = s
        for k, v in (record.get("summary") or {}).items():
            values.setdefault(k, full(np.nan, float))[pos] = v.get("value", np.nan)
            attrs.setdefault(k, dict(v.get("attrs", {})))
    ds = xr.Dataset()
    for name, coords in dims.items():
        ds.coords[name] = (name, _coordinate(coords))
        if name == "member":
            ds[name].attrs.update(long_name="member of the sweep (its index in the list)", units="1")
        else:
            ds[name].attrs["long_name"] = f"scene value {name}"
            units = _units(scene, name)
            if units:
                ds[name].attrs["units"] = units
    if "member" in dims:  # a list: each override is a coordinate along member
        keys = list(dict.fromkeys(k for m in members for k in m.overrides))
        for k in keys:
            column = [m.overrides.get(k, math.nan) for m in members]
            ds.coords[k] = ("member", _coordinate(column))
            ds[k].attrs["long_name"] = f"scene value {k}"
            units = _units(scene, k)
            if units:
                ds[k].attrs["units"] = units
    for k, v in values.items():
        ds[k] = (names, v, attrs.get(k, {}))
    ds["wall_time"] = (names, wall, {"units": "s", "long_name": "wall time of the member's run (last attempt)"})
    ds["status"] = (names, status, {"long_name": "status of the member: complete or failed"})
    ds["error"] = (names, error, {"long_name": "error message of a failed member ('' if complete)"})
    ds["path"] = (names, path, {"long_name": "folder of the member, relative to the sweep's folder"})
    for k, s in seeds.items():
        ds[f"seed:{k}"] = (names, s, {"units": "1", "long_name": f"{k} of the member (set by the sweep)"})
    ds.attrs.update({
        "Conventions": "CF-1.8", "title": f"litholab sweep of scene {scene.get('name', '?')!r}",
        "source": f"litholab {__version__}", "history": f"{_now()} written by litholab.sweep",
        "scene_json": json.dumps(scene, sort_keys=True),
        "members": len(members), "members_complete": int(sum(1 for s in status.flat if s == "complete")),
        "members_failed": int(sum(1 for s in status.flat if s == "failed")),
        "seeds": "derived per member from the overrides (litholab.sweep)" if seeds else "the scene's",
        "out": str(Path(out)),
    })
    return ds


def write_summary(summary, path: str | Path) -> Path:
    """Write the summary Dataset to ``path`` atomically (``<stem>.part.nc``, then renamed); return the path."""
    from litholab.io.output import part_name

    path = Path(path)
    part = path.with_name(part_name(path.name))
    part.unlink(missing_ok=True)
    encoding = {name: {"dtype": str} for name, var in summary.variables.items() if var.dtype == object}
    summary.to_netcdf(part, encoding=encoding)
    os.replace(part, path)
    return path


__all__ = ["MEMBERS", "RECORD", "SEED_MODES", "SUMMARY", "WORKER_ENV", "Member", "apply_overrides", "build_summary",
           "check_key", "local_cluster", "member_complete", "member_key", "member_scenes", "parse_set",
           "parse_value", "read_list", "run", "run_complete", "run_member", "seed_keys", "split_values",
           "summarise_maps", "write_summary"]
