"""Run-output ownership: a lock, temporary names renamed on success, and a manifest.

A run named ``name`` writing into ``out_dir`` owns these names there:

``<name>.lock``
    Created exclusively when the run starts and removed when it ends; it holds
    the process id, the host and the start time. A second run into the same
    outputs finds it and refuses at once (:class:`OutputLocked`), naming the
    file and the running process. A lock left by a process that no longer runs
    on this host (a killed run) is stale and is taken over.
``<stem>.part<suffix>`` (for example ``<name>.part.nc``, ``<name>_map.part.png``)
    Every output file is written under a temporary name and renamed to its
    final name only when the run completes (:meth:`RunOutput.commit`). A run
    that is interrupted leaves its ``.part`` files, which never claim to be a
    result; they open like the final files (``xarray.open_dataset("x.part.nc")``,
    and :func:`litholab.io.read_marker_snapshot` for a marker file, whose
    snapshots are kept one file each in ``<name>_markers.part.snapshots/`` until
    the run completes).
``<name>.restart.nc``
    The run's explicit state at the last snapshot (:mod:`litholab.io.restart`), from
    which ``resume=True`` (``litholab run --resume``) continues an interrupted
    run; removed when the run completes unless ``keep_checkpoint=True``
    (then it is listed with the run's files).
``<name>.run.json``
    The manifest: the files of the last complete run (``files``), the
    temporary files of a run that is under way or was interrupted
    (``partial``), the status (``running``, ``complete``, ``failed``), the
    process, host, litholab version and times.

Outputs of an earlier run (every file in the manifest, and ``<name>.nc``) and
the temporaries and checkpoint of an interrupted one are refused unless
``overwrite=True`` (``litholab run --overwrite``) or, for an interrupted run,
``resume=True`` (``litholab run --resume``: its temporary files are kept and
continued). With it, the
old run's files stay untouched until the new run completes; then every file of
the old run is replaced or removed, so no companion of the old run (a PNG, a
marker file the new run does not write) remains beside the new ones.

A lock is re-entrant within one process: ``litholab run`` takes it before
importing the models (so that a refusal is immediate) and the scene runner's own
:class:`RunOutput` joins it, keeping the command's ``overwrite`` choice. From
Python, ``with RunOutput(out_dir, name, overwrite=True): run_scene(scene, out_dir)``
replaces an earlier run.

This module imports only the standard library (and :mod:`litholab.io.restart`, which does too).
"""

from __future__ import annotations

import glob
import json
import os
import shutil
import socket
import sys
from datetime import UTC, datetime
from pathlib import Path

from litholab import __version__
from litholab.io.restart import NothingToResume, checkpoint_name

#: Infix of temporary output names: ``a.nc`` is written as ``a.part.nc``.
PART = ".part"


class OutputLocked(FileExistsError):
    """Another run (alive) is writing the same outputs; the message names the lock and the process."""


class OutputExists(FileExistsError):
    """Outputs of an earlier run exist and ``overwrite`` was not asked for."""


def check_run_name(name, parameter: str = "scene name") -> str:
    """Return ``name`` if it can name files inside an output folder, else raise ``ValueError``.

    A run name must be a non-empty string without path separators, not ``.``
    or ``..``, not starting with ``.`` (hidden), and without a NUL character,
    so that every file the run writes stays inside its output folder.

    Examples
    --------
    >>> check_run_name("column")
    'column'
    >>> check_run_name("../x")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: scene name must be a plain file name (no '/', '\\\\', no leading '.'), so that outputs stay inside...
    """
    bad = (not isinstance(name, str) or not name.strip() or name.startswith(".") or "\0" in name
           or any(sep in name for sep in ("/", "\\", os.sep, os.altsep or "/")))
    if bad:
        raise ValueError(f"{parameter} must be a plain file name (no '/', '\\\\', no leading '.'), so that "
                         f"outputs stay inside the output folder; got {name!r}")
    return name


def part_name(filename: str) -> str:
    """Return the temporary name of output ``filename``: ``PART`` before its suffix.

    Examples
    --------
    >>> part_name("a_map.png"), part_name("a.nc"), part_name("README")
    ('a_map.part.png', 'a.part.nc', 'README.part')
    """
    path = Path(filename)
    return f"{path.stem}{PART}{path.suffix}" if path.suffix else f"{filename}{PART}"


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # it exists, owned by someone else
        return True
    return True


def utc_now() -> str:
    """The current UTC time, ISO 8601 to the second (the time stamps of manifests and sweep records)."""
    return datetime.now(UTC).isoformat(timespec="seconds")


def _remove(path: Path) -> None:
    """Remove a file or a folder (a marker writer's snapshot folder), if present."""
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path)
    elif path.exists() or path.is_symlink():
        path.unlink()


def _remove_part(part: Path) -> None:
    """Remove a temporary output and what its writer keeps beside it (set-up file, snapshot folder)."""
    for path in (part, part.with_name(f".{part.name}.new"), marker_snapshot_dir(part)):
        _remove(path)


def write_json_atomic(path: Path, data: dict) -> None:
    """Write ``data`` as JSON to ``path`` atomically: a temporary file of this process, then renamed.

    Values JSON does not know (a path, a numpy scalar) are written as their ``str``.
    """
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(json.dumps(data, indent=1, default=str) + "\n")
    os.replace(tmp, path)


#: Runs whose lock this process holds, by lock path (a lock is re-entrant within a process).
_HELD: dict[Path, _Run] = {}


class _Run:
    """The state of one locked run, shared by the nested :class:`RunOutput` that join it."""

    def __init__(self, out_dir: Path, name: str, overwrite: bool, resume: bool = False,
                 keep_checkpoint: bool = False):
        self.out_dir = out_dir
        self.name = name
        self.overwrite = overwrite
        self.resume = resume
        self.keep_checkpoint = keep_checkpoint
        self.lock = out_dir / f"{name}.lock"
        self.manifest_path = out_dir / f"{name}.run.json"
        self.checkpoint = out_dir / checkpoint_name(name)
        self.files: list[str] = []      # final names registered by this run, in order
        self.old: list[str] = []        # files of the earlier run, removed or replaced at commit
        self.committed: list[Path] | None = None
        self.users = 0
        self.started = utc_now()

    # ---------------------------------------------------------------- lock
    def acquire(self) -> None:
        """Create the lock exclusively (taking over a stale one), then check for earlier outputs."""
        try:
            self.out_dir.mkdir(parents=True, exist_ok=True)
        except FileExistsError:
            raise NotADirectoryError(f"output folder {str(self.out_dir)!r} exists and is not a folder") from None
        info = {"pid": os.getpid(), "host": socket.gethostname(), "started": self.started,
                "command": " ".join([Path(sys.argv[0]).name] + sys.argv[1:]) if sys.argv else "python"}
        tmp = self.out_dir / f".{self.name}.lock.{os.getpid()}"
        tmp.write_text(json.dumps(info) + "\n")
        try:
            for _ in range(3):
                try:
                    os.link(tmp, self.lock)  # atomic, fails if the lock exists; the lock is never half-written
                    break
                except FileExistsError:
                    holder = self._holder()
                    if holder is not None:
                        raise OutputLocked(holder) from None
            else:
                raise OutputLocked(f"cannot take the lock {str(self.lock)!r}: it keeps reappearing")
        finally:
            tmp.unlink(missing_ok=True)
        try:
            self._check_earlier()
        except BaseException:
            self.release()
            raise
        # checkpoint temporaries of a run killed while writing one: holding the lock, nothing else writes them
        for tmp in self.out_dir.glob(f".{glob.escape(self.checkpoint.name)}.*.tmp"):
            tmp.unlink(missing_ok=True)

    def _holder(self, remove_stale: bool = True) -> str | None:
        """Return a message naming the live holder of the lock, or None (after removing a stale lock)."""
        try:
            info = json.loads(self.lock.read_text())
        except FileNotFoundError:
            return None  # released meanwhile: try again
        except (OSError, ValueError):
            info = {}
        pid, host = info.get("pid"), info.get("host")
        if isinstance(pid, int) and host == socket.gethostname() and not _pid_alive(pid):
            if not remove_stale:
                return None
            stale = self.lock.with_name(f".{self.lock.name}.stale.{os.getpid()}")
            try:
                os.replace(self.lock, stale)  # only one taker wins the stale lock
            except FileNotFoundError:
                return None
            try:
                taken = json.loads(stale.read_text())
            except (OSError, ValueError):
                taken = info
            if taken.get("pid") != pid:  # another taker renewed the lock meanwhile: give it back
                try:
                    os.link(stale, self.lock)
                except FileExistsError:
                    pass
            stale.unlink(missing_ok=True)
            return None
        who = f"pid {pid} on host {host}" if pid is not None else "an unknown process"
        return (f"{self.out_dir / (self.name + '.nc')} is being written by another run ({who}, started "
                f"{info.get('started', '?')}: {info.get('command', '?')}); lock {self.lock}"
                + ("" if host == socket.gethostname() else "; remove the lock if that run is gone"))

    def release(self) -> None:
        self.lock.unlink(missing_ok=True)

    # ---------------------------------------------------------------- earlier run
    def _manifest(self) -> dict:
        try:
            return json.loads(self.manifest_path.read_text())
        except FileNotFoundError:
            return {}
        except (OSError, ValueError) as err:
            raise ValueError(f"run manifest {str(self.manifest_path)!r} cannot be read ({err}); "
                             f"remove it and the files of that run") from None

    def check(self) -> None:
        """Raise as :meth:`acquire` would, without creating or removing anything."""
        if self.out_dir.exists() and not self.out_dir.is_dir():
            raise NotADirectoryError(f"output folder {str(self.out_dir)!r} exists and is not a folder")
        if self.lock.exists():
            holder = self._holder(remove_stale=False)
            if holder is not None:
                raise OutputLocked(holder)
        self._check_earlier(clean=False)

    def _check_earlier(self, clean: bool = True) -> None:
        old = self._manifest()
        if self.resume:
            self._check_resumable(old)
            return
        finals = [f for f in dict.fromkeys(list(old.get("files", [])) + [f"{self.name}.nc"])
                  if (self.out_dir / f).exists()]
        partial = [f for f in old.get("partial", []) if (self.out_dir / f).exists()  # something to keep
                   or any(marker_snapshot_dir(self.out_dir / f).glob("[0-9]*.nc"))]
        resumable = self.checkpoint.is_file() and self.checkpoint.name not in finals
        if resumable:
            partial.append(self.checkpoint.name)
        if (finals or partial) and not self.overwrite:
            if finals:
                what = f"{self.out_dir / finals[0]} exists (from an earlier run"
                what += f", with {len(finals) - 1} more file(s))" if len(finals) > 1 else ")"
            else:
                what = (f"{self.out_dir / partial[0]} is left from an interrupted run "
                        f"(status {old.get('status', '?')}, started {old.get('started', '?')})")
            resume = "pass --resume (resume=True) to continue it, or " if resumable and not finals else "pass "
            raise OutputExists(f"{what}; {resume}--overwrite (overwrite=True) to replace every file of that run")
        if not clean:
            return
        for f in partial:  # temporaries of an interrupted run: not results, removed now
            _remove_part(self.out_dir / f)
        self.old = finals  # the manifest changes only when this run registers its first file

    def _check_resumable(self, old: dict) -> None:
        """Accept an interrupted run with a checkpoint (keeping its files), else raise :class:`NothingToResume`."""
        where = f"{self.name!r} in {str(self.out_dir)!r}"
        if old.get("status") == "complete":
            raise NothingToResume(f"nothing to resume: the run {where} completed (finished "
                                  f"{old.get('finished', '?')}); pass --overwrite to run it again")
        if not self.checkpoint.is_file():
            raise NothingToResume(f"nothing to resume: no checkpoint {self.checkpoint} of a run {where} (a run "
                                  f"writes one at every snapshot)")
        # The interrupted run accepted the files of the run before it (it could not start otherwise):
        # they are still replaced at commit.
        self.old = [f for f in old.get("files", []) if (self.out_dir / f).exists() and f != self.checkpoint.name]

    # ---------------------------------------------------------------- files
    def _write_manifest(self, status: str, error: str | None = None) -> None:
        done = self.committed is not None
        files = list(self.files) if done else list(self.old)
        if done and self.keep_checkpoint and self.checkpoint.is_file():
            files.append(self.checkpoint.name)
        data = {
            "name": self.name, "status": status, "litholab": __version__,
            "pid": os.getpid(), "host": socket.gethostname(), "started": self.started,
            "files": files,
            "partial": [] if done else [part_name(f) for f in self.files],
        }
        if self.resume:
            data["resumed"] = True
        if status != "running":
            data["finished"] = utc_now()
        if error:
            data["error"] = error
        write_json_atomic(self.manifest_path, data)

    def file(self, filename: str) -> Path:
        if self.committed is not None:
            raise RuntimeError(f"run {self.name!r} in {str(self.out_dir)!r} is committed; no file can be added")
        check_run_name(filename, "output file name")
        if filename in (self.lock.name, self.manifest_path.name, self.checkpoint.name):
            raise ValueError(f"output file name {filename!r} is reserved for the run's lock, manifest or "
                             f"checkpoint")
        final = self.out_dir / filename
        if final.exists() and filename not in self.old and not self.overwrite:
            raise OutputExists(f"{final} exists (not written by an earlier run of {self.name!r}); "
                               f"pass --overwrite (overwrite=True) to replace it")
        if filename not in self.files:
            self.files.append(filename)
            if final.exists() and filename not in self.old:
                self.old.append(filename)
            self._write_manifest("running")
        part = self.out_dir / part_name(filename)
        if not self.resume:  # a resumed run continues its temporaries (its writers cut them back)
            _remove_part(part)
        return part

    def commit(self) -> list[Path]:
        if self.committed is not None:
            return self.committed
        for f in self.files:
            part = self.out_dir / part_name(f)
            if not part.exists():
                raise FileNotFoundError(f"output {str(part)!r} of run {self.name!r} was registered but not written")
        for f in self.files:
            os.replace(self.out_dir / part_name(f), self.out_dir / f)
        for f in self.old:
            if f not in self.files and f != self.checkpoint.name:
                _remove(self.out_dir / f)
        self.committed = [self.out_dir / f for f in self.files]
        self._write_manifest("complete")
        if not self.keep_checkpoint:
            self.checkpoint.unlink(missing_ok=True)
        return self.committed

    def fail(self, err: BaseException) -> None:
        if self.committed is None and (self.files or self.manifest_path.exists()):
            self._write_manifest("failed", f"{type(err).__name__}: {err}".splitlines()[0][:300])


def marker_snapshot_dir(path) -> Path:
    """Return the folder where a :class:`~litholab.io.MarkerWriter` for ``path`` keeps its snapshots.

    Examples
    --------
    >>> marker_snapshot_dir("out/a_markers.part.nc").as_posix()
    'out/a_markers.part.snapshots'
    """
    path = Path(path)
    return path.with_name(f"{path.stem}.snapshots")


class RunOutput:
    """Own the output files of one run: lock, temporary names, commit on success.

    Parameters
    ----------
    out_dir : str or pathlib.Path
        Output folder (created if missing).
    name : str
        Run name (the scene's ``name``); a plain file name (:func:`check_run_name`).
    overwrite : bool, optional
        Replace the files of an earlier run of ``name`` (default False: refuse
        them with :class:`OutputExists`). Ignored when this process already
        holds the run's lock (the holder's choice applies, as for the
        options below).
    resume : bool, optional
        Continue an interrupted run of ``name`` from its checkpoint
        (:mod:`litholab.io.restart`): its temporary files are kept for its
        writers to continue, and :attr:`resuming` is True. Excludes ``overwrite``.
    keep_checkpoint : bool, optional
        Keep ``<name>.restart.nc`` when the run completes (default False:
        it is removed at :meth:`commit`).

    Raises
    ------
    OutputLocked
        On entering, if a live process holds ``<name>.lock``.
    OutputExists
        On entering, if an earlier run's outputs exist and ``overwrite`` is False.
    litholab.io.restart.NothingToResume
        On entering with ``resume=True``, if there is no checkpoint of an interrupted run.
    ValueError
        If ``name`` is not a plain file name, or both ``overwrite`` and ``resume`` are asked for.
    NotADirectoryError
        If ``out_dir`` is a file.

    Examples
    --------
    >>> import tempfile
    >>> folder = Path(tempfile.mkdtemp())
    >>> with RunOutput(folder, "demo") as out:
    ...     tmp = out.file("demo.txt")
    ...     _ = tmp.write_text("result")
    ...     tmp.name
    ...     [p.name for p in out.commit()]
    'demo.part.txt'
    ['demo.txt']
    >>> sorted(p.name for p in folder.iterdir())
    ['demo.run.json', 'demo.txt']
    >>> RunOutput(folder, "demo").__enter__()  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    litholab.io.output.OutputExists: .../demo.txt exists (from an earlier run); pass --overwrite (overwrite=True) to...
    """

    def __init__(self, out_dir, name: str, *, overwrite: bool = False, resume: bool = False,
                 keep_checkpoint: bool = False):
        self.out_dir = Path(out_dir)
        self.name = check_run_name(name)
        self.overwrite = bool(overwrite)
        self.resume = bool(resume)
        self.keep_checkpoint = bool(keep_checkpoint)
        if self.overwrite and self.resume:
            raise ValueError("overwrite and resume exclude each other: resume continues the interrupted run, "
                             "overwrite replaces it")
        self._run: _Run | None = None

    @property
    def lock_path(self) -> Path:
        """Path of the run's lock file, ``<out_dir>/<name>.lock``."""
        return self.out_dir / f"{self.name}.lock"

    def __enter__(self) -> RunOutput:
        key = self.lock_path.absolute()
        run = _HELD.get(key)
        if run is None:
            run = _Run(self.out_dir, self.name, self.overwrite, self.resume, self.keep_checkpoint)
            run.acquire()
            _HELD[key] = run
        run.users += 1
        self._run = run
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        run, self._run = self._run, None
        if run is None:
            return
        run.users -= 1
        if exc is not None:
            run.fail(exc)
        if run.users == 0:
            _HELD.pop(self.lock_path.absolute(), None)
            run.release()

    def check(self) -> None:
        """Raise what entering would raise (:class:`OutputLocked`, :class:`OutputExists`), touching nothing.

        ``litholab run`` calls it first, so that a run that cannot write refuses
        before the scene is validated or the models imported. Entering still
        takes the lock exclusively (another run may start in between).
        """
        if self.lock_path.absolute() not in _HELD:
            _Run(self.out_dir, self.name, self.overwrite, self.resume, self.keep_checkpoint).check()

    @property
    def checkpoint_path(self) -> Path:
        """Path of the run's restart file, ``<out_dir>/<name>.restart.nc``."""
        return self.out_dir / checkpoint_name(self.name)

    @property
    def resuming(self) -> bool:
        """Whether this run continues an interrupted one (the lock holder's ``resume``)."""
        return self._active().resume

    def _active(self) -> _Run:
        if self._run is None:
            raise RuntimeError("RunOutput must be entered (`with RunOutput(...) as out:`) before use")
        return self._run

    def file(self, filename: str) -> Path:
        """Register output ``filename`` (a plain name inside ``out_dir``) and return its temporary path.

        Write the file at the returned path (``<stem>.part<suffix>``); :meth:`commit`
        renames it to ``out_dir / filename``.
        """
        return self._active().file(filename)

    def final(self, filename: str) -> Path:
        """Return the final path of output ``filename``."""
        return self.out_dir / filename

    def commit(self) -> list[Path]:
        """Rename every registered file to its final name and remove the earlier run's other files.

        Returns
        -------
        list of pathlib.Path
            The final paths, in the order the files were registered.
        """
        return self._active().commit()


__all__ = ["PART", "OutputExists", "OutputLocked", "RunOutput", "check_run_name", "marker_snapshot_dir", "part_name",
           "utc_now", "write_json_atomic"]
