"""The ``litholab`` command: ``run``, ``verify``, ``bench`` and ``scenes``."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path


def _cmd_run(args) -> int:
    from litholab.scenes import load_scene, run_scene

    scene = load_scene(args.scene)
    paths = run_scene(scene, args.out, progress=not args.no_progress)
    for p in paths:
        print(f"wrote {p}")
    return 0


def _cmd_verify(args) -> int:
    from litholab import verify

    records = verify.run(args.names, quick=args.quick)
    if args.json:
        print(f"wrote {verify.write_json(records, args.json)}")
    if args.plot:
        for p in verify.plot_error_vs_time(records, args.plot):
            print(f"wrote {p}")
    return 0


def _cmd_bench(args) -> int:
    from litholab import bench

    records = bench.run(args.groups, quick=args.quick)
    if args.json:
        print(f"wrote {bench.write_json(records, args.json)}")
    return 0


def _cmd_scenes(args) -> int:
    from litholab.scenes import builtin_scenes, describe

    for name, path in sorted(builtin_scenes().items()):
        print(f"{name:24s} {describe(path)}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser of the ``litholab`` command."""
    p = argparse.ArgumentParser(prog="litholab", description="Marker-in-cell lithosphere models under Landlab.")
    sub = p.add_subparsers(dest="command", required=True)

    r = sub.add_parser("run", help="run a scene (a built-in name or a TOML file)",
                       description="Run a scene: a built-in name (see `litholab scenes`) or a TOML file.")
    r.add_argument("scene", help="built-in scene name or path to a scene TOML file")
    r.add_argument("--out", default="out", help="output folder (default: out)")
    r.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    r.set_defaults(func=_cmd_run)

    v = sub.add_parser("verify", help="run verification cases: error and wall time side by side",
                       description="Run verification cases against analytic or published references.")
    v.add_argument("names", nargs="*", metavar="GROUP|CASE", help="groups or cases (default: all)")
    v.add_argument("--quick", action="store_true", help="reduced set that runs in a few minutes")
    v.add_argument("--json", metavar="FILE", help="write the records as JSON")
    v.add_argument("--plot", metavar="DIR", help="write log-log PNGs of error against wall time")
    v.set_defaults(func=_cmd_verify)

    b = sub.add_parser("bench", help="run benchmarks and print timings",
                       description="Run benchmarks (after a JIT warm-up) and print timings.")
    b.add_argument("groups", nargs="*", metavar="GROUP", help="benchmark groups (default: all)")
    b.add_argument("--quick", action="store_true", help="fewer repeats and smaller sizes")
    b.add_argument("--json", metavar="FILE", help="write the records as JSON")
    b.set_defaults(func=_cmd_bench)

    s = sub.add_parser("scenes", help="list the built-in scenes", description="List the built-in scenes.")
    s.set_defaults(func=_cmd_scenes)
    return p


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``litholab`` console script."""
    os.environ.setdefault("OMP_NUM_THREADS", "1")  # Landlab's OpenMP kernels on a busy 2-core machine
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except (ValueError, KeyError, FileNotFoundError) as err:
        print(f"litholab {args.command}: error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
