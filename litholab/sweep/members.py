"""The members of a sweep: their overrides, folder keys, seeds and scenes; the registry family ``sweep_seed``.

A sweep is the Cartesian product of values per key, or an explicit list of
members (:func:`member_scenes`). Each member has

* a folder key (:func:`member_key`): the overrides in key order, reduced to
  the characters ``A-Z a-z 0-9 . _ = + -``, then ``-`` and the first 8 hex
  digits of the SHA-256 of the overrides, so that two members never share a
  folder;
* seeds (family ``sweep_seed``): with ``member`` (default), each key of the
  scene kind's schema named ``seed`` that the sweep does not override gets
  the integer in ``[0, 2**31)`` read from the first 4 bytes (little-endian)
  of the SHA-256 of ``"<scene's seed>:<seed key>:<member's canonical
  overrides>"``, which depends on the member's overrides and not on its
  position, so that growing the sweep keeps the seeds (and the results) of
  the members already run; with ``scene``, every member keeps the scene's
  seeds (the same initial noise throughout, so that differences come from
  the parameters alone).
"""

from __future__ import annotations

import hashlib
import itertools
import numbers
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

from litholab.registry import check_name, register_names
from litholab.scenes.kinds import kind_schema, scene_kind
from litholab.sweep.overrides import apply_overrides, canonical, check_key, check_unique, format_value, plain

#: Characters of a member's key that are replaced (by ``_``) in its readable part.
_SAFE = re.compile(r"[^A-Za-z0-9._=+-]+")


def member_key(overrides: Mapping) -> str:
    """Return the folder name of the member with ``overrides``: readable, stable, unique.

    Parameters
    ----------
    overrides : mapping
        ``{section.key: value}`` of the member.

    Returns
    -------
    str
        At most 120 readable characters, ``-`` and 8 hex digits of the
        overrides' SHA-256 (``base`` when there are no overrides).

    Examples
    --------
    >>> member_key({"uplift.rate": 1e-3, "grid.spacing": 500})
    'grid.spacing=500__uplift.rate=0.001-87b01c4d'
    """
    items = sorted(overrides.items())
    readable = _SAFE.sub("_", "__".join(f"{k}={format_value(v)}" for k, v in items)).strip("._") or "base"
    digest = hashlib.sha256(canonical([[k, v] for k, v in items]).encode()).hexdigest()[:8]
    return f"{readable[:120]}-{digest}"


def _derived_seed(base: int, path: str, overrides: Mapping) -> int:
    """The seed of key ``path`` of the member with ``overrides`` (module notes), in ``[0, 2**31)``."""
    text = f"{base}:{path}:{canonical(sorted(overrides.items()))}"
    return int.from_bytes(hashlib.sha256(text.encode()).digest()[:4], "little") & 0x7FFFFFFF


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
        ``{section.key: value}`` of this member, in the scene's units.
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
        return "" if self.scene is None else hashlib.sha256(canonical(self.scene).encode()).hexdigest()


def seed_keys(scene: Mapping) -> dict[str, int]:
    """Return ``{section.key: seed}`` of the seeds of ``scene``: its kind's schema keys named ``seed``.

    The value is the scene's, else the schema's default (0 when it has none).
    A kind without a ``SCHEMA`` (:func:`litholab.scenes.kinds.kind_schema`)
    has no seeds.

    Parameters
    ----------
    scene : mapping
        A loaded scene.

    Returns
    -------
    dict of str to int
        ``{"grid.seed": 0, ...}``, the seeds of the random generators (1).
    """
    seeds = {}
    for section, keys in kind_schema(scene_kind(scene)).items():
        if isinstance(keys, Mapping) and "seed" in keys:
            table = scene.get(section, {})
            value = table.get("seed") if isinstance(table, Mapping) else None
            if value is None:
                default = getattr(keys["seed"], "default", 0)
                value = default if isinstance(default, numbers.Integral) else 0
            seeds[f"{section}.seed"] = value
    return seeds


def _product_rows(overrides: Mapping) -> tuple[list[tuple[tuple, dict]], dict]:
    """``[(position, overrides)]`` of the Cartesian product of ``{key: [values]}``, and its dimensions."""
    if not overrides:
        raise ValueError("overrides must give at least one section.key with its values, got {}")
    dims = {}
    for key, values in overrides.items():
        check_key(key)
        if isinstance(values, (str, bytes, Mapping)) or not hasattr(values, "__iter__") or not len(values):
            raise TypeError(f"overrides[{key!r}] must be a non-empty list of values, got {values!r}")
        values = [plain(v) for v in values]
        check_unique(key, values, "overrides")
        dims[key] = values
    rows = [(pos, dict(zip(dims, (dims[k][i] for k, i in zip(dims, pos)))))
            for pos in itertools.product(*(range(len(v)) for v in dims.values()))]
    return rows, dims


def _list_rows(overrides) -> tuple[list[tuple[tuple, dict]], dict]:
    """``[(position, overrides)]`` of a list of members, and its ``member`` dimension."""
    if isinstance(overrides, (str, bytes)) or not isinstance(overrides, Sequence) or not overrides:
        raise TypeError(f"overrides must be a mapping {{section.key: [values]}} or a non-empty list of "
                        f"mappings {{section.key: value}}, got {overrides!r}")
    rows = []
    for i, row in enumerate(overrides):
        if not isinstance(row, Mapping):
            raise TypeError(f"overrides[{i}] must be a mapping {{section.key: value}}, got {row!r}")
        for key in row:
            check_key(key, f"overrides[{i}]")
        rows.append(((i,), {k: plain(v) for k, v in row.items()}))
    return rows, {"member": list(range(len(rows)))}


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
        Values are in the scene's units.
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
    rows, dims = _product_rows(overrides) if isinstance(overrides, Mapping) else _list_rows(overrides)
    base_seeds = seed_keys(scene)
    members, keys = [], {}
    for index, (position, values) in enumerate(rows):
        key = member_key(values)
        if key in keys:
            raise ValueError(f"overrides: members {keys[key]} and {index} are the same ({values})")
        keys[key] = index
        seeds = {} if seed == "scene" else {path: _derived_seed(base, path, values)
                                            for path, base in base_seeds.items() if path not in values}
        member = Member(index, position, key, values, seeds=seeds)
        try:
            member.scene = apply_overrides(scene, {**values, **seeds})
        except (ValueError, TypeError) as err:
            member.error = f"{type(err).__name__}: {err}"
        members.append(member)
    return members, dims


#: Values of ``seed`` (family ``sweep_seed``).
SEED_MODES = register_names("sweep_seed", {
    "member": "each member's own seeds, derived from its overrides (SHA-256 of its key)",
    "scene": "every member keeps the scene's seeds"})


__all__ = ["SEED_MODES", "Member", "member_key", "member_scenes", "seed_keys"]
