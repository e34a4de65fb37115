"""The ``litholab`` command: ``run``, ``verify``, ``bench``, ``scenes`` and ``sweep``.

Input and output failures (a bad scene, an unwritable or full output folder,
outputs that exist or are being written by another run) print one line naming
the file or the scene key and exit with status 2; ``--debug`` shows the
traceback instead. ``litholab --version`` prints the version.

``litholab run SCENE --resume`` continues an interrupted run of the scene
from the restart file written at its last snapshot (``<name>.restart.nc``,
:mod:`litholab.io.restart`: explicit state in NetCDF, no code); nothing to
resume, or a scene that differs from the restart file's, is a one-line error.

The command (never the library) sets ``OMP_NUM_THREADS=1`` unless the user set
it, so that Landlab's OpenMP kernels do not compete for the cores with litholab's
own numba kernels (which choose their parallelism through :mod:`litholab.parallel`).
It is set when this module is imported; the module imports only the standard
library at its top, and the commands import Landlab and numba later. It also
sets ``PYPARDISO_MKL_RT`` before a command runs (:func:`point_pypardiso_at_mkl`).
"""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
from collections.abc import Iterable
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")


def _out_folder(value: str) -> str:
    """``--out``: a folder name; an empty one would write into the current folder (argparse exits 2)."""
    if not value.strip():
        raise argparse.ArgumentTypeError(f"--out must name a folder, got {value!r} (use --out . for the current one)")
    return value


def _wrote(paths: Iterable[Path]) -> None:
    for p in paths:
        print(f"wrote {p}")


def _cmd_run(args) -> int:
    # Outputs that are locked by another run or exist are refused before the scene
    # is validated or the models are imported, so that the refusal is immediate;
    # the scene runner's own RunOutput joins the lock taken here, and run_scene
    # refuses a changed scene on resume before anything is built.
    from litholab.io.output import RunOutput
    from litholab.scenes import load_scene, run_scene, validate_scene

    scene = load_scene(args.scene, validate=False)
    options = dict(overwrite=args.overwrite, resume=args.resume, keep_checkpoint=args.keep_checkpoint)
    output = RunOutput(args.out, scene.get("name"), **options)
    output.check()
    validate_scene(scene)
    with output:
        paths = run_scene(scene, args.out, progress=not args.no_progress, **options)
    _wrote(paths)
    return 0


@contextlib.contextmanager
def environment_kept():
    """Give back this process's environment as it was on entry (after dask's nannies changed it)."""
    before = dict(os.environ)
    try:
        yield
    finally:
        for key in set(os.environ) - set(before):
            del os.environ[key]
        for key, value in before.items():
            if os.environ.get(key) != value:
                os.environ[key] = value


def _cmd_sweep(args) -> int:
    # One value of --set fixes a key in every member; two or more make a dimension of the sweep.
    from litholab import sweep
    from litholab.scenes import load_scene

    scene = load_scene(args.scene, validate=False)
    fixed, swept = {}, {}
    for text in args.set:
        key, values = sweep.parse_set(text)
        if key in fixed or key in swept:
            raise ValueError(f"--set {key} is given twice")
        if len(values) == 1:
            fixed[key] = values[0]
        else:
            swept[key] = values
    if args.list and swept:
        raise ValueError(f"--list {args.list} gives the members; --set may then only fix one value per key, got "
                         f"--set {next(iter(swept))}={','.join(map(str, next(iter(swept.values()))))}")
    overrides = sweep.read_list(args.list) if args.list else swept
    if not overrides:
        raise ValueError("litholab sweep needs --set section.key=v1,v2[,...] (two or more values) or --list FILE")
    with environment_kept():  # a LocalCluster's nannies write their pre-spawn variables into os.environ
        summary = sweep.run(sweep.apply_overrides(scene, fixed), overrides, out=args.out, workers=args.workers,
                            scheduler=args.scheduler, progress=not args.no_progress, overwrite=args.overwrite,
                            seed=args.seed)
    status = summary["status"].values.ravel()
    failed = [(p, e) for p, s, e in zip(summary["path"].values.ravel(), status, summary["error"].values.ravel())
              if s != "complete"]
    print(f"{status.size} members: {status.size - len(failed)} complete, {len(failed)} failed; "
          f"{summary.attrs['members_run']} run now")
    for path, error in failed:
        print(f"failed {Path(args.out) / path}: {error}", file=sys.stderr)
    _wrote([Path(args.out) / sweep.SUMMARY])
    return 1 if failed else 0


def _run_records(group_module, names, args) -> list:
    """Run ``group_module.run(names)`` (verify or bench); write its JSON if asked."""
    records = group_module.run(names, quick=args.quick)
    if args.json:
        _wrote([group_module.write_json(records, args.json)])
    return records


def _cmd_verify(args) -> int:
    from litholab import verify

    records = _run_records(verify, args.names, args)
    if args.plot:
        _wrote(verify.plot_error_vs_time(records, args.plot))
    return 0


def _cmd_bench(args) -> int:
    from litholab import bench

    _run_records(bench, args.groups, args)
    return 0


def _cmd_scenes(args) -> int:
    from litholab.scenes import builtin_scenes, describe

    for name, path in sorted(builtin_scenes().items()):
        print(f"{name:24s} {describe(path)}")
    return 0


def _cmd_families(args) -> int:
    from litholab.registry import FAMILIES, describe
    from litholab.validation import check_choice

    for name in args.families:
        check_choice("FAMILY", name, FAMILIES)
    for i, family in enumerate(args.families or FAMILIES):
        spec = FAMILIES[family]
        print(("\n" if i else "") + f"{family}: {spec.description}")
        print(f"  a member provides: {spec.interface}")
        for name, text in describe(family).items():
            print(f"  {name:22s} {text}")
    return 0


def _records_command(sub, name: str, func, help: str, description: str, selection: tuple[str, str, str],
                     quick: str) -> argparse.ArgumentParser:
    """Add a sub-command that runs records (verify, bench): a selection, ``--quick`` and ``--json``."""
    dest, metavar, selection_help = selection
    c = sub.add_parser(name, help=help, description=description)
    c.add_argument(dest, nargs="*", metavar=metavar, help=selection_help)
    c.add_argument("--quick", action="store_true", help=quick)
    c.add_argument("--json", metavar="FILE", help="write the records as JSON")
    c.set_defaults(func=func)
    return c


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser of the ``litholab`` command."""
    from litholab import __version__
    from litholab.registry import describe, names

    p = argparse.ArgumentParser(prog="litholab", description="Marker-in-cell lithosphere models under Landlab.")
    p.add_argument("--version", action="version", version=f"litholab {__version__}")
    p.add_argument("--debug", action="store_true", help="show the traceback of an error")
    sub = p.add_subparsers(dest="command", required=True)

    r = sub.add_parser("run", help="run a scene (a built-in name or a TOML file)",
                       description="Run a scene: a built-in name (see `litholab scenes`) or a TOML file.")
    r.add_argument("scene", help="built-in scene name or path to a scene TOML file")
    r.add_argument("--out", default="out", type=_out_folder, help="output folder (default: out)")
    r.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    again = r.add_mutually_exclusive_group()
    again.add_argument("--overwrite", action="store_true",
                       help="replace the outputs of an earlier run of this scene (every file it wrote)")
    again.add_argument("--resume", action="store_true",
                       help="continue an interrupted run of this scene from its last snapshot (its restart file "
                            "<name>.restart.nc)")
    r.add_argument("--keep-checkpoint", action="store_true",
                   help="keep <name>.restart.nc when the run completes (removed by default)")
    r.set_defaults(func=_cmd_run)

    v = _records_command(sub, "verify", _cmd_verify, "run verification cases: error and wall time side by side",
                         "Run verification cases against analytic or published references.",
                         ("names", "GROUP|CASE", "groups or cases (default: all)"),
                         "reduced set that runs in a few minutes")
    v.add_argument("--plot", metavar="DIR", help="write log-log PNGs of error against wall time")
    b = _records_command(sub, "bench", _cmd_bench, "run benchmarks and print timings",
                     "Run benchmarks (after a JIT warm-up) and print timings.",
                     ("groups", "GROUP", "benchmark groups (default: all)"), "fewer repeats and smaller sizes")

    s = sub.add_parser("scenes", help="list the built-in scenes", description="List the built-in scenes.")
    s.set_defaults(func=_cmd_scenes)
    f = sub.add_parser("families", help="list every family of interchangeable members, with descriptions",
                       description="List every registry family (what its members are and provide) and its "
                                   "members with their descriptions; a scene or an argument chooses a member by "
                                   "name.")
    f.add_argument("families", nargs="*", metavar="FAMILY", help="families to list (default: all)")
    f.set_defaults(func=_cmd_families)

    w = sub.add_parser("sweep", help="run a parameter sweep of a scene on a dask cluster",
                       description="Run a scene once per member of a parameter sweep (the Cartesian product of "
                                   "the --set values, or the members of --list FILE), each member in "
                                   "OUT/members/<key>/ with its own seed, on a dask.distributed cluster: a "
                                   "LocalCluster of --workers processes, or the running scheduler at --scheduler. "
                                   "A rerun skips the complete members. Writes OUT/summary.nc. Exit status 1 if a "
                                   "member failed.")
    w.add_argument("scene", help="built-in scene name or path to a scene TOML file")
    w.add_argument("--set", action="append", default=[], metavar="SECTION.KEY=V1[,V2,...]",
                   help="values of a scene key (TOML values): two or more make a dimension of the sweep, one "
                        "sets the key in every member; repeat for more keys")
    w.add_argument("--list", metavar="FILE",
                   help="the members, one per row: CSV with a header of section.key names, or a JSON list of "
                        "objects")
    where = w.add_mutually_exclusive_group()
    where.add_argument("--scheduler", metavar="ADDRESS",
                       help="address of a running dask scheduler (tcp://host:port); default: a LocalCluster")
    where.add_argument("--workers", type=int, metavar="N",
                       help="worker processes of the LocalCluster (default: members to run, at most the CPUs)")
    w.add_argument("--out", required=True, metavar="DIR", type=_out_folder,
                   help="the sweep's folder (shared with the workers)")
    w.add_argument("--overwrite", action="store_true", help="run every member again, replacing its files")
    w.add_argument("--seed", choices=names("sweep_seed"), default="member",
                   help="; ".join(f"{n}: {d}" for n, d in describe("sweep_seed").items()) + " (default: member)")
    w.add_argument("--no-progress", action="store_true", help="hide the progress over members")
    w.set_defaults(func=_cmd_sweep)
    for command in (r, v, b, s, f, w):  # --debug is accepted after the command too
        command.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                             help="show the traceback of an error")
    return p


#: Errors that are the user's input or environment, reported in one line with exit status 2.
USER_ERRORS = (OSError, ValueError, KeyError, TypeError, OverflowError, ImportError)


def error_line(err: BaseException) -> str:
    """Return the one-line message for a user error: the file or key it names and what went wrong.

    Examples
    --------
    >>> error_line(PermissionError(13, "Permission denied", "out/a.nc"))
    'out/a.nc: Permission denied'
    >>> error_line(KeyError("scene [grid] must give 'nodes'"))
    "scene [grid] must give 'nodes'"
    """
    if isinstance(err, OSError) and err.filename is not None and err.strerror:
        where = err.filename if err.filename2 is None else f"{err.filename} -> {err.filename2}"
        text = f"{where}: {err.strerror}"
    elif isinstance(err, KeyError) and len(err.args) == 1 and isinstance(err.args[0], str):
        text = err.args[0]
    else:
        text = str(err) or type(err).__name__
    return " ".join(text.split())


def point_pypardiso_at_mkl() -> None:
    """Set ``PYPARDISO_MKL_RT`` to the MKL runtime beside this interpreter, unless the user set it.

    pypardiso otherwise searches every folder of a virtual environment for
    MKL when it is imported (:func:`litholab.linalg.pardiso.mkl_runtime`);
    the commands' workers (a sweep's dask processes) inherit the variable.
    Without pypardiso, or without MKL in the usual folder, nothing is set.
    """
    if "PYPARDISO_MKL_RT" in os.environ:
        return
    from litholab.linalg.pardiso import mkl_runtime, pardiso_available

    path = mkl_runtime() if pardiso_available() else None
    if path is not None:
        os.environ["PYPARDISO_MKL_RT"] = path


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``litholab`` console script.

    Returns the exit status: 0; 1 from ``sweep`` when a member failed (each
    failure printed with its message); 2 after printing a user error in one line
    (bad scene, unknown name, missing or unwritable file, outputs that exist or
    are locked by another run; see :data:`USER_ERRORS`), with the traceback
    only under ``--debug``; 130 after an interrupt (Ctrl-C).
    """
    args = build_parser().parse_args(argv)
    debug = getattr(args, "debug", False)
    point_pypardiso_at_mkl()
    try:
        return args.func(args)
    except KeyboardInterrupt:
        if debug:
            raise
        print(f"litholab {args.command}: interrupted", file=sys.stderr)
        return 130
    except USER_ERRORS as err:
        if debug:
            raise
        print(f"litholab {args.command}: error: {error_line(err)}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
