"""Group registries: modules found by name, imported only when asked for.

``litholab verify`` and ``litholab bench`` keep a ``{group: module}`` table;
each module exposes a dict (``CASES`` or ``BENCHES``). A group whose module
does not exist is left out; any other import error is raised.
"""

from __future__ import annotations

import importlib
from collections.abc import Mapping


def import_groups(groups: Mapping[str, str], attribute: str) -> dict[str, dict]:
    """Return ``{group: dict(module.<attribute>)}`` for every group whose module exists.

    Examples
    --------
    >>> sorted(import_groups({"column": "litholab.verify.column", "none": "litholab.verify.nope"}, "CASES"))
    ['column']
    """
    out = {}
    for group, module in groups.items():
        try:
            mod = importlib.import_module(module)
        except ModuleNotFoundError as err:
            if err.name == module:
                continue
            raise
        out[group] = dict(getattr(mod, attribute))
    return out
