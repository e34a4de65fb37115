"""Benchmarks behind ``litholab bench``: timings as records, printed and as JSON.

Each group is a module ``litholab.bench.<group>`` that defines ``BENCHES``, a
dict from benchmark name to a function ``bench(quick: bool) -> list[BenchRecord]``.
Timings are taken after a warm-up call that absorbs JIT compilation, as the
minimum or median of several repeats (the record's ``extra["statistic"]`` says
which). Tests never assert wall-clock times; benchmarks print them.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Iterable
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from litholab.registry import import_groups

#: Benchmark groups and the module that holds each one's benchmarks.
GROUPS: dict[str, str] = {
    "column": "litholab.bench.column",
    "coupled": "litholab.bench.coupled",
    "markers": "litholab.bench.markers",
    "section": "litholab.bench.section",
    "stokes": "litholab.bench.stokes",
    "thermal": "litholab.bench.thermal",
    "thermochron": "litholab.bench.thermochron",
}


@dataclass
class BenchRecord:
    """One timing: ``value`` in ``unit`` for ``name`` at ``size``.

    Parameters
    ----------
    group : str
        Benchmark group (``"column"``).
    name : str
        What was timed, e.g. ``"step/implicit/markers"`` or ``"solve/pardiso/200x200"``.
    value : float
        The figure, in ``unit``.
    unit : str
        ``"ms"``, ``"s"``, ``"Mmarkers/s"``, ``"ratio"``, ...
    size : int or list
        Nodes, cells or markers.
    extra : dict
        Repeats, statistic (``"min"`` or ``"median"``) and anything else.
    """

    group: str
    name: str
    value: float
    unit: str
    size: int | list
    extra: dict = field(default_factory=dict)

    def to_json(self) -> dict:
        """Return the record as a JSON-ready dict."""
        from litholab.verify.report import _plain

        return _plain(asdict(self))


def time_call(fn: Callable, *, repeats: int = 5, warmup: int = 1, statistic: str = "min") -> float:
    """Time ``fn()`` after ``warmup`` calls; return the min or median of ``repeats`` (s)."""
    for _ in range(warmup):
        fn()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.min(times) if statistic == "min" else np.median(times))


def available() -> dict[str, dict]:
    """Return ``{group: {name: function}}`` for every group that imports."""
    return import_groups(GROUPS, "BENCHES")


def format_table(records: Iterable[BenchRecord]) -> str:
    """Return the records as a plain-text table."""
    records = list(records)
    rows = [(r.group, r.name, f"{r.value:.4g}", r.unit,
             "x".join(map(str, r.size)) if isinstance(r.size, (list, tuple)) else str(r.size)) for r in records]
    head = ("group", "name", "value", "unit", "size")
    w = [max([len(head[i])] + [len(row[i]) for row in rows]) for i in range(5)]
    lines = ["  ".join(h.ljust(w[i]) for i, h in enumerate(head)), "  ".join("-" * x for x in w)]
    lines += ["  ".join(c.rjust(w[i]) if i == 2 else c.ljust(w[i]) for i, c in enumerate(row)) for row in rows]
    return "\n".join(lines)


def run(groups: Iterable[str] = (), *, quick: bool = False, echo=print) -> list[BenchRecord]:
    """Run the benchmarks of ``groups`` (all when empty) and return their records."""
    groups = list(groups)
    known = [g for g in groups if g in GROUPS]
    benches = import_groups({g: GROUPS[g] for g in known}, "BENCHES") if groups else available()
    groups = groups or list(benches)
    unknown = [g for g in groups if g not in benches]
    if unknown:
        raise ValueError(f"unknown benchmark group(s) {unknown}; known: {', '.join(GROUPS)}")
    records = []
    for group in groups:
        for name, fn in benches[group].items():
            recs = fn(quick)
            if echo:
                echo(f"# {group}/{name}")
                echo(format_table(recs))
                echo("")
            records += recs
    return records


def write_json(records: Iterable[BenchRecord], path: str | Path) -> Path:
    """Write benchmark records as a JSON list."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps([r.to_json() for r in records], indent=1))
    return path
