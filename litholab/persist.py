"""The explicit state of an object between two steps, for restart files: plain arrays and numbers, by name.

A class that carries state from one step to the next names it in
``restart_fields``: attributes holding arrays, numbers, strings, None, dicts
of those, a NumPy random generator, or an object that names its own state.
:func:`capture` returns that state as a nested dict of plain values (a copy);
:func:`restore` puts it back into an object built afresh from the same
set-up, in place where an array keeps its shape (so that views of it, and
Landlab components holding it, still see it). A class whose state is not a set
of attributes (a list of records of growing length) defines
``restart_state()`` and ``restore_state(state)`` instead; one that caches
what it derives from its state defines ``after_restore()``, called last.

What is not named is rebuilt from the set-up (grids, materials, schemas,
boundary conditions, solver factorisations, caches): a restart file holds
data, never code, and survives a rename of any class.

>>> import numpy as np
>>> class Counter:
...     restart_fields = ("count", "values")
...     def __init__(self):
...         self.count, self.values = 0, np.zeros(3)
>>> a = Counter(); a.count = 2; a.values += 1.5
>>> state = capture(a)
>>> b = Counter(); restore(b, state)
>>> b.count, b.values.tolist()
(2, [1.5, 1.5, 1.5])
"""

from __future__ import annotations

import json
from collections.abc import Mapping

import numpy as np

#: Key of a captured random generator's state (the JSON of ``bit_generator.state``).
GENERATOR = "bit_generator_state"


def has_state(obj) -> bool:
    """True for an object that names its state (``restart_fields`` or ``restart_state``)."""
    return hasattr(obj, "restart_fields") or callable(getattr(obj, "restart_state", None))


def capture(obj) -> dict:
    """The state of ``obj``: ``{name: value}`` of its ``restart_fields`` (or its own ``restart_state()``).

    Raises
    ------
    TypeError
        If ``obj`` names no state, or a field holds a value a restart file cannot keep.
    """
    if callable(getattr(obj, "restart_state", None)):
        return {str(k): _value(v, f"{type(obj).__name__}.{k}") for k, v in obj.restart_state().items()}
    if not hasattr(obj, "restart_fields"):
        raise TypeError(f"{type(obj).__name__} names no restart state (restart_fields or restart_state)")
    return {name: _value(getattr(obj, name), f"{type(obj).__name__}.{name}") for name in obj.restart_fields}


def _value(value, where: str):
    """A plain copy of one state value."""
    if has_state(value):
        return capture(value)
    if isinstance(value, np.random.Generator):
        return {GENERATOR: json.dumps(value.bit_generator.state)}
    if isinstance(value, np.ndarray):
        return np.array(value)
    if isinstance(value, np.generic):
        return value.item()
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    if isinstance(value, Mapping):
        return {str(k): _value(v, f"{where}[{k!r}]") for k, v in value.items()}
    raise TypeError(f"{where} holds a {type(value).__name__}, which a restart file cannot keep")


def restore(obj, state: Mapping) -> None:
    """Put ``state`` (from :func:`capture`) back into ``obj``, built afresh from the same set-up.

    Raises
    ------
    KeyError
        If ``state`` lacks a field the object names.
    """
    if callable(getattr(obj, "restore_state", None)):
        obj.restore_state(state)
    else:
        for name in obj.restart_fields:
            if name not in state:
                raise KeyError(f"the restart state of {type(obj).__name__} has no {name!r}")
            current = getattr(obj, name, None)
            new = _restored(current, state[name])
            if new is not current:
                setattr(obj, name, new)
    if callable(getattr(obj, "after_restore", None)):
        obj.after_restore()   # caches derived from the restored state


def _restored(current, saved):
    """The value of a field after the restore: ``current`` filled in place where it can be, else ``saved``."""
    if current is not None and has_state(current):
        restore(current, saved)
        return current
    if isinstance(current, np.random.Generator):
        current.bit_generator.state = json.loads(saved[GENERATOR])
        return current
    if isinstance(current, np.ndarray) and isinstance(saved, np.ndarray) and current.shape == saved.shape \
            and current.dtype == saved.dtype and current.flags.writeable:
        current[...] = saved
        return current
    if isinstance(current, dict) and isinstance(saved, Mapping):
        current.clear()
        current.update({k: (dict(v) if isinstance(v, Mapping) else v) for k, v in saved.items()})
        return current
    return saved


__all__ = ["GENERATOR", "capture", "has_state", "restore"]
