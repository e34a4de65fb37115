"""SIGKILL scene runs at random moments and check that every snapshot completed before the kill is readable.

Each run is ``litholab run`` of a small column scene with markers in a child
process that logs, on stdout, every snapshot append that returned (``G`` for
the grid file, ``M`` for the marker file) and the moments it starts the first
snapshot (``B``), gathers the markers (``C``) and commits (``D``). The parent
kills it (SIGKILL) at a random moment and checks the output folder:

* no file carries a final name unless the run committed;
* the grid file (``<name>.part.nc`` or ``<name>.nc``) opens with xarray and
  holds at least every snapshot whose append returned;
* the marker snapshots (the snapshot folder, or the gathered file) hold at least
  every marker snapshot whose append returned, each one opening with xarray;
* a rerun with ``--overwrite`` completes and leaves none of the killed run's files.

Usage::

    python benchmarks/kill_runs.py [--runs 20] [--seed 0]

:func:`kill_run` and :func:`check_killed` are also used by
``tests/io/test_output_faults.py``.
"""

from __future__ import annotations

import argparse
import os
import random
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

SCENE = """\
name = "kill"
[model]
kind = "column"
[grid]
thickness_m = 60.0e3
nodes = {nodes}
[[layers]]
material = "weak_cover"
bottom_m = 8.0e3
[[layers]]
material = "basement"
[exhumation]
rate_mm_per_yr = 1.0
[thermal]
scheme = "implicit"
[transport]
method = "markers"
markers_per_cell = {markers_per_cell}
[time]
dt_kyr = 50.0
end_myr = {end_myr}
snapshot_every_myr = {every_myr}
[output]
markers = true
plot = {plot}
"""

#: The child: ``litholab run`` with every completed snapshot append logged on stdout.
CHILD = textwrap.dedent("""
    import os, sys, time
    from litholab.io import netcdf

    gate = os.environ.get("KILL_RUNS_GATE")  # wait after the first grid snapshot until this file exists

    def logged(cls, tag):
        append = cls.append
        def wrapper(self, t, snapshot):
            if self.count == 0 and tag == "G":
                print("B", flush=True)
            append(self, t, snapshot)
            print(tag, self.count, flush=True)
            if gate and tag == "G" and self.count == 1:
                deadline = time.monotonic() + 60
                while not os.path.exists(gate) and time.monotonic() < deadline:
                    time.sleep(0.01)
        cls.append = wrapper

    logged(netcdf.SnapshotWriter, "G")
    logged(netcdf.MarkerWriter, "M")
    close = netcdf.MarkerWriter.close
    def closing(self):
        print("C", flush=True)
        close(self)
    netcdf.MarkerWriter.close = closing
    from litholab.cli import main
    status = main(sys.argv[1:])
    print("D", status, flush=True)
    sys.exit(status)
""")


def write_scene(folder: Path, *, nodes: int = 121, markers_per_cell: int = 40, end_myr: float = 4.0,
                every_myr: float = 0.2, plot: bool = True) -> Path:
    """Write the kill scene (a column with markers) into ``folder``; return its path."""
    path = Path(folder) / "kill.toml"
    path.write_text(SCENE.format(nodes=nodes, markers_per_cell=markers_per_cell, end_myr=end_myr,
                                 every_myr=every_myr, plot=str(plot).lower()))
    return path


def _env() -> dict:
    env = dict(os.environ)
    env.setdefault("OMP_NUM_THREADS", "1")
    return env


def start_run(scene: Path, out: Path, *, extra: tuple[str, ...] = (), gate: Path | None = None):
    """Start the logging child on ``scene``; return the :class:`subprocess.Popen` (text stdout and stderr).

    With ``gate``, the child pauses after its first grid snapshot until the file ``gate`` exists.
    """
    cmd = [sys.executable, "-c", CHILD, "run", str(scene), "--out", str(out), "--no-progress", *extra]
    env = _env()
    if gate is not None:
        env["KILL_RUNS_GATE"] = str(gate)
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)


def kill_run(scene: Path, out: Path, *, after: str, count: int = 0, delay: float = 0.0,
             extra: tuple[str, ...] = ()) -> dict:
    """Run the scene in a child and SIGKILL it after its ``count``-th ``after`` line and ``delay`` seconds.

    ``after`` is ``"B"`` (the first snapshot starts), ``"G"`` / ``"M"`` (a grid or
    marker append returned), ``"C"`` (gathering the markers) or ``"never"`` (let it
    finish). Returns ``{"G": grid appends returned, "M": marker appends returned,
    "done": whether the run finished, "lines": the log}``.
    """
    proc = start_run(scene, out, extra=extra)
    lines: list[str] = []
    seen = 0
    killed = False
    for line in proc.stdout:
        lines.append(line.strip())
        if after != "never" and line.split()[0] == after:
            seen += 1
            if seen > count:
                if delay:
                    time.sleep(delay)
                proc.send_signal(signal.SIGKILL)
                killed = True
                break
    rest, err = proc.communicate()
    lines += [ln.strip() for ln in rest.splitlines()]
    proc.wait()
    tags = [ln.split()[0] for ln in lines if ln]
    done = "D" in tags
    if not killed and (proc.returncode != 0 or not done):
        raise RuntimeError(f"child failed (status {proc.returncode}): {err.strip()[-2000:]}")
    return {"G": tags.count("G"), "M": tags.count("M"), "done": done, "lines": lines,
            "status": proc.returncode}


def check_killed(out: Path, log: dict, name: str = "kill") -> dict:
    """Check the folder of a killed run against its log; return what was found.

    Raises ``AssertionError`` naming the file on any loss; returns
    ``{"grid": snapshots in the grid file, "markers": marker snapshots, "committed": bool}``.
    """
    import xarray as xr

    from litholab.io import read_marker_snapshot
    from litholab.io.netcdf import marker_snapshot_files

    out = Path(out)
    committed = (out / f"{name}.nc").exists()
    finals = [out / f"{name}.nc", out / f"{name}_markers.nc", out / f"{name}.png"]
    if not committed:
        present = [p.name for p in finals if p.exists()]
        assert not present, f"killed run left final names {present} without committing"
    grid = out / (f"{name}.nc" if committed else f"{name}.part.nc")
    if log["G"] == 0 and not grid.exists():
        n_grid = 0
    else:
        with xr.open_dataset(grid) as ds:
            n_grid = ds.sizes["time"]
            ds.load()
    assert n_grid >= log["G"], f"{grid} holds {n_grid} snapshots, {log['G']} were completed"
    markers = out / (f"{name}_markers.nc" if committed else f"{name}_markers.part.nc")
    files = marker_snapshot_files(markers)
    if files is None and markers.exists():
        with xr.open_dataset(markers) as ds:
            n_markers = ds.sizes["time"]
            ds.load()
        if n_markers:
            read_marker_snapshot(markers, -1)
    else:
        for f in files or []:
            with xr.open_dataset(f) as ds:
                ds.load()
        n_markers = len(files or [])
        if n_markers:
            read_marker_snapshot(markers, -1)
    assert n_markers >= log["M"], f"{markers} holds {n_markers} snapshots, {log['M']} were completed"
    for p in out.iterdir():  # every visible NetCDF file opens
        if p.suffix == ".nc" and not p.name.startswith("."):
            with xr.open_dataset(p) as ds:
                ds.load()
    return {"grid": n_grid, "markers": n_markers, "committed": committed}


def main(argv=None) -> int:
    """Kill ``--runs`` runs at random moments; print the counts; exit 1 on any loss."""
    import tempfile

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", type=int, default=20)
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args(argv)
    rng = random.Random(args.seed)
    counts = {"runs": 0, "readable": 0, "lost": 0, "killed in first snapshot": 0, "killed while gathering": 0,
              "committed before the kill": 0, "rerun clean": 0, "grid snapshots checked": 0,
              "marker snapshots checked": 0}
    with tempfile.TemporaryDirectory() as tmp:
        scene = write_scene(Path(tmp))
        for i in range(args.runs):
            out = Path(tmp) / f"out{i}"
            moment = rng.choice(["B", "B", "M", "M", "M", "M", "C"])
            count = rng.randrange(0, 20) if moment == "M" else 0
            delay = rng.uniform(0.0, 0.004 if moment in "BC" else 0.05)
            log = kill_run(scene, out, after=moment, count=count, delay=delay)
            counts["runs"] += 1
            try:
                found = check_killed(out, log)
            except (AssertionError, OSError, ValueError, RuntimeError) as err:
                counts["lost"] += 1
                print(f"run {i}: kill after {moment}#{count} +{delay * 1e3:.1f} ms: LOST: {err}")
                continue
            counts["readable"] += 1
            counts["killed in first snapshot"] += log["G"] == 0
            counts["killed while gathering"] += "C" in [ln.split()[0] for ln in log["lines"] if ln] \
                and not found["committed"]
            counts["committed before the kill"] += found["committed"]
            counts["grid snapshots checked"] += log["G"]
            counts["marker snapshots checked"] += log["M"]
            kill_run(scene, out, after="never", extra=("--overwrite",))
            leftover = sorted(p.name for p in out.iterdir() if ".part" in p.name or p.name.startswith("."))
            if not leftover and not (out / "kill.lock").exists():
                counts["rerun clean"] += 1
            print(f"run {i}: kill after {moment}#{count} +{delay * 1e3:.1f} ms: completed G={log['G']} "
                  f"M={log['M']}, found grid={found['grid']} markers={found['markers']}"
                  f"{' (committed)' if found['committed'] else ''}; rerun left {leftover or 'nothing'}")
    print(", ".join(f"{k}: {v}" for k, v in counts.items()))
    return 1 if counts["lost"] else 0


if __name__ == "__main__":
    sys.exit(main())
