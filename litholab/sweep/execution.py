"""Running members on a ``dask.distributed`` cluster: the cluster, one member's task, locks, retries and resume.

Every member is one task (:func:`run_member`) on a dask cluster: a
:class:`distributed.LocalCluster` by default (:func:`local_cluster`: one
process per worker, one thread each, BLAS/OpenMP/numba threads pinned to 1),
or any running scheduler given by its address (a cluster of
``dask-jobqueue``, for example), the only change between a laptop and a
cluster.

Fault tolerance:

* a member that raises while it runs (a failure of the model) is recorded
  ``failed`` by its task, which returns that record instead of raising, so
  that dask does not retry it; it does not stop the other members;
* a worker that dies (killed, out of memory) while running a member: the
  scheduler runs the task again on a live worker (up to
  ``distributed.scheduler.allowed-failures`` times); the member continues from
  its checkpoint, or starts again cleanly when it has none. The dead
  process's lock is stale (:mod:`litholab.io.output`); on another host than
  the rerun's, a lock is stale when its process is not one of the cluster's
  live workers (:func:`_take_lock_of_dead_worker`).
"""

from __future__ import annotations

import contextlib
import math
import numbers
import os
import socket
import sys
import time
import uuid
from collections.abc import Mapping
from pathlib import Path

from litholab.io.output import utc_now, write_json_atomic
from litholab.io.restart import checkpoint_name
from litholab.registry import describe, get, names, register
from litholab.scenes import run_scene
from litholab.scenes.kinds import BUILTIN_KINDS, kind_summary, run_name, scene_kind
from litholab.sweep.records import RECORD, error_text, read_json, run_complete

#: Environment of the worker processes of the LocalCluster that :func:`litholab.sweep.run` starts: one
#: thread per worker for BLAS, OpenMP (Landlab's kernels) and numba, so that workers do not compete for
#: the cores.
WORKER_ENV: dict[str, str] = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
                              "NUMBA_NUM_THREADS": "1"}


# --------------------------------------------------------------------------- the cluster
def _distributed():
    """The ``distributed`` module, or an ImportError saying how to install it."""
    try:
        import distributed
    except ImportError as err:
        raise ImportError("a sweep runs on dask.distributed, which is not installed: pip install "
                          "'litholab[sweep]' (or 'dask[distributed]')") from err
    return distributed


def check_workers(workers) -> None:
    """Refuse ``workers`` that is not a positive integer (worker processes)."""
    if isinstance(workers, bool) or not isinstance(workers, numbers.Integral) or workers < 1:
        raise ValueError(f"workers must be a positive integer (worker processes), got {workers!r}")


def local_cluster(workers: int, **kwargs):
    """Start a :class:`distributed.LocalCluster` of ``workers`` processes, one thread each.

    The worker processes get :data:`WORKER_ENV` (BLAS, OpenMP and numba
    threads pinned to 1) before they start, as dask's
    ``distributed.nanny.pre-spawn-environ`` (with dask's own entries). The
    nanny sets those variables in the environment of the process that spawns
    the workers (this one) while the cluster runs and leaves them there
    (``litholab sweep`` gives its process's environment back afterwards).

    Parameters
    ----------
    workers : int
        Worker processes.
    **kwargs
        Further keyword arguments of ``LocalCluster``.

    Returns
    -------
    distributed.LocalCluster

    Raises
    ------
    ImportError
        If ``dask[distributed]`` is not installed (``pip install litholab[sweep]``).
    ValueError
        If ``workers`` is not a positive integer.
    """
    distributed = _distributed()
    import dask

    check_workers(workers)
    options = dict(n_workers=int(workers), threads_per_worker=1, processes=True, dashboard_address=":0",
                   env=dict(WORKER_ENV))
    options.update(kwargs)
    pre_spawn = {**dask.config.get("distributed.nanny.pre-spawn-environ", {}), **WORKER_ENV}
    with dask.config.set({"distributed.nanny.pre-spawn-environ": pre_spawn}):  # read once by each nanny
        return distributed.LocalCluster(**options)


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


def _base_record(task: Mapping, status: str, error: str = "") -> dict:
    """The fields of a member's record that its task gives, with ``status`` and ``error`` (no files, no summary)."""
    return {"key": task["key"], "overrides": [[k, v] for k, v in task["overrides"].items()],
            "seeds": dict(task.get("seeds", {})), "scene_sha": task.get("scene_sha", ""),
            "status": status, "error": error, "wall_time": math.nan, "files": [], "summary": {}}


def _lost_record(task: Mapping, err: BaseException) -> dict:
    """The record of a task that raised on the cluster (its workers died too often), written to its folder."""
    record = _base_record(task, "failed", error_text(err))
    write_json_atomic(Path(task["dir"]) / RECORD, record)
    return record


def execute(tasks: list[dict], *, workers, scheduler, progress: bool, desc: str) -> list[dict]:
    """Run ``tasks`` (:func:`run_member`) on a cluster; return their records in the order they complete.

    Parameters
    ----------
    tasks : list of dict
        The members' tasks (:func:`run_member`).
    workers : int or None
        Worker processes of the LocalCluster started when ``scheduler`` is
        None (None: the smaller of the tasks and the CPU count).
    scheduler : str, distributed.Client, a dask cluster or None
        A running scheduler's address, a Client or a cluster object.
    progress : bool
        A progress bar over members.
    desc : str
        The progress bar's name.

    Returns
    -------
    list of dict
        One record per task.
    """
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
            except Exception as err:  # the task died with its workers (KilledWorker) or was lost
                record = _lost_record(task, err)
            records.append(record)
            bar.update(record)
    return records


# --------------------------------------------------------------------------- a scene kind of the user's
def portable_kind(kind) -> tuple | None:
    """Return ``(entry, description)`` of scene kind ``kind`` if it is not built in, else None.

    A kind registered by the user in the client's process travels with the
    tasks and is registered in each worker's process (:func:`run_member`);
    a built-in kind is registered on import everywhere.

    Parameters
    ----------
    kind : str
        The scene's ``[model] kind``.

    Returns
    -------
    tuple or None
        The registry entry and its one-line description.
    """
    if not isinstance(kind, str) or kind in BUILTIN_KINDS or kind not in names("scene_kind"):
        return None
    return get("scene_kind", kind), describe("scene_kind")[kind]


def _register_kind(scene: Mapping, runner) -> None:
    """Register the scene's kind in this (worker) process from ``(entry, description)`` if it is not here."""
    kind = scene_kind(scene)
    if runner is not None and isinstance(kind, str) and kind not in names("scene_kind"):
        register("scene_kind", kind, runner[0], description=runner[1])


# --------------------------------------------------------------------------- one member (runs on a worker)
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
    info = read_json(lock)
    if not info or info.get("host") == socket.gethostname():
        return False
    try:
        live = get_client().run(lambda: (socket.gethostname(), os.getpid()))
    except Exception:  # not on a worker, or the scheduler cannot be asked: leave the lock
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
    if not overwrite and same_scene and run_complete(member_dir, name):
        return [member_dir / f for f in read_json(member_dir / f"{name}.run.json")["files"]]
    # what an interrupted attempt left to continue from: the restart file named by litholab.io.restart
    resume = not overwrite and same_scene and (member_dir / checkpoint_name(name)).is_file()
    # The member folder belongs to the sweep: what is not resumed is replaced.
    return run_scene(scene, member_dir, progress=False, overwrite=not resume, resume=resume)


def _member_summary(member_dir: Path, scene: Mapping) -> dict:
    """The kind's summary of the finished member as ``{name: {"value": float, "attrs": {str: str}}}``."""
    func = kind_summary(scene_kind(scene))
    if func is None:
        return {}
    out = {}
    for name, value in dict(func(member_dir, dict(scene))).items():
        attrs = dict(getattr(value, "attrs", {}) or {})
        out[str(name)] = {"value": float(value), "attrs": {k: str(v) for k, v in attrs.items()}}
    return out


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
        ``runner``: ``(registry entry, description)`` of a scene kind that is
        not built in (:func:`portable_kind`; None for a built-in one),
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
    record = {**_base_record(task, "running"), "host": socket.gethostname(), "pid": os.getpid(),
              "litholab": __version__, "started": utc_now()}
    try:
        member_dir.mkdir(parents=True, exist_ok=True)
        if scene is None:
            raise _Invalid(task.get("error") or "the member has no scene")
        name = run_name(scene)
        _register_kind(scene, task.get("runner"))
        # an earlier attempt is continued only if it ran this very scene (its record says so)
        same_scene = read_json(member_dir / RECORD).get("scene_sha") == record["scene_sha"]
        write_json_atomic(member_dir / RECORD, record)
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
    except Exception as err:  # a failed member is a result of the sweep, recorded with its message
        record["status"], record["error"] = "failed", error_text(err)
    record["wall_time"] = time.perf_counter() - start
    record["finished"] = utc_now()
    try:
        write_json_atomic(member_dir / RECORD, record)
    except OSError as err:
        record["status"], record["error"] = "failed", error_text(err)
    return record


__all__ = ["WORKER_ENV", "check_workers", "execute", "local_cluster", "portable_kind", "run_member"]
