"""A member's folder on disk: its record ``member.json`` and whether its run is complete.

Layout of a sweep's output folder ``out``::

    out/members/<key>/<name>.nc     the member's run (and its other files, its manifest <name>.run.json)
    out/members/<key>/member.json   the member's record: overrides, seeds, status, error, wall time, summary

A member is *complete* when its run's manifest says ``complete``, every file
it lists exists, and its ``member.json`` says ``complete`` (for the same
member scene, by its SHA-256).
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path

#: Folder of the members inside a sweep's output folder.
MEMBERS = "members"
#: The record of one member, inside its folder.
RECORD = "member.json"


def read_json(path: Path) -> dict:
    """Return the JSON object in ``path``, or ``{}`` if it is missing or unreadable (a record not yet written)."""
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return {}


def run_complete(member_dir: str | Path, name: str) -> bool:
    """Whether the run ``name`` in ``member_dir`` finished: its manifest says ``complete`` and its files exist.

    Parameters
    ----------
    member_dir : str or pathlib.Path
        The member's folder.
    name : str
        The run's name (the scene's ``name``, default its kind).

    Returns
    -------
    bool
    """
    member_dir = Path(member_dir)
    manifest = read_json(member_dir / f"{name}.run.json")
    files = manifest.get("files")
    return (manifest.get("status") == "complete" and isinstance(files, list) and bool(files)
            and all((member_dir / f).is_file() for f in files))


def member_complete(member_dir: str | Path, name: str, record: Mapping | None = None) -> bool:
    """Whether a member is complete: its record says ``complete`` and its run finished.

    Parameters
    ----------
    member_dir, name
        As for :func:`run_complete`.
    record : mapping, optional
        The member's record (``member.json``) if already read; default read from ``member_dir``.

    Returns
    -------
    bool
    """
    record = read_json(Path(member_dir) / RECORD) if record is None else record
    return record.get("status") == "complete" and run_complete(member_dir, name)


def error_text(err: BaseException) -> str:
    """Return ``Type: message`` of an error in one line of at most 2000 characters (a KeyError's without quotes).

    Examples
    --------
    >>> error_text(KeyError("grid"))
    'KeyError: grid'
    """
    text = err.args[0] if isinstance(err, KeyError) and len(err.args) == 1 and isinstance(err.args[0], str) else err
    return " ".join(f"{type(err).__name__}: {text}".split())[:2000]


__all__ = ["MEMBERS", "RECORD", "error_text", "member_complete", "read_json", "run_complete"]
