"""The scene kinds: registry family ``scene_kind``, one runner per ``[model] kind``.

A scene names its kind in ``[model] kind = "..."``; :func:`litholab.scenes.run_scene`
looks the kind up in the registry and calls its runner,
``run(scene: dict, out_dir: pathlib.Path, *, progress: bool) -> list[pathlib.Path]``.
A runner is any object with such a ``run`` attribute (a module, an instance)
or a callable with that signature.

The built-in kinds are registered here as :class:`ModuleKind` entries, which
store only the path of the runner module and import it the first time the kind
runs: ``names("scene_kind")`` lists every built-in kind without importing
Landlab, and a kind whose module is missing fails only when it is used.

A user adds a kind from their own module, without editing litholab:

>>> from litholab.registry import register, names, unregister
>>> def run_hello(scene, out_dir, *, progress):
...     return []
>>> _ = register("scene_kind", "doctest-hello", run_hello, description="writes nothing, for a doctest")
>>> names("scene_kind")
('column', 'landscape', 'section', 'fold_thrust_belt', 'doctest-hello')
>>> unregister("scene_kind", "doctest-hello")

or lazily, by module path:
``register("scene_kind", "mine", ModuleKind("mine", "my_package.my_scene"), description="...")``.

What a kind provides is :class:`SceneKind`, stated once here: ``run``
(required) and, optionally, ``validate``, ``summary`` and ``SCHEMA``. The
dispatcher (:mod:`litholab.scenes`) and the parameter sweep (the ``sweep``
package, a layer above this one) look them up only through :func:`kind_runner`,
:func:`kind_validator`, :func:`kind_summary` and :func:`kind_schema`.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from pathlib import Path
from types import ModuleType
from typing import Any, Protocol

from litholab.registry import check_name, get, names, register


class SceneKind(Protocol):
    """What a scene kind provides: ``run``, and optionally ``validate``, ``summary`` and ``SCHEMA``.

    A kind is registered in the family ``scene_kind`` as a module (by
    :class:`ModuleKind`), an object with these attributes, or a bare callable
    with the signature of :meth:`run`. Only :meth:`run` is required; a kind
    without one of the optional members (``validate``, ``summary``, ``SCHEMA``) does not
    offer it: :func:`kind_validator` and :func:`kind_summary` then return
    None and :func:`kind_schema` an empty mapping.

    Attributes
    ----------
    SCHEMA : mapping, optional
        ``{section: {key: litholab.scenes.schema.Key}}``, the keys of the
        kind's scenes with their types, defaults and units. A parameter sweep
        reads from it the units of a swept key and the keys named ``seed``
        that it seeds per member.
    """

    SCHEMA: Mapping[str, Mapping[str, Any]]

    def run(self, scene: dict, out_dir: Path, *, progress: bool) -> list[Path]:
        """Run ``scene`` into the folder ``out_dir``; return the files written (required).

        Parameters
        ----------
        scene : dict
            The loaded scene; its ``name`` (default: the kind) names the files.
        out_dir : pathlib.Path
            The output folder; the run is already inside a
            :class:`~litholab.io.output.RunOutput` there (lock, temporary
            names, refusal of earlier outputs).
        progress : bool
            Whether to report progress (:func:`litholab.scenes.progress_bar`).

        Returns
        -------
        list of pathlib.Path
            The files the run wrote.
        """

    def validate(self, scene: Mapping) -> None:
        """Check every section, key and value of ``scene`` without building anything (optional).

        Raises
        ------
        ValueError, TypeError
            Naming the key as the scene writes it, the value and its unit.
        """

    def summary(self, out_dir: Path, scene: Mapping) -> Mapping[str, Any]:
        """Summary variables of the finished run of ``scene`` in ``out_dir``, for a sweep (optional).

        Returns
        -------
        mapping of str to float or xarray.DataArray
            ``{name: value}``, each value a float or a 0-d DataArray with
            ``units`` and ``long_name`` attributes
            (:mod:`litholab.scenes.summary`).
        """


class ModuleKind:
    """A scene kind whose runner is the function ``run`` of a module imported on first use.

    Parameters
    ----------
    name : str
        The kind, as ``[model] kind`` spells it.
    module : str
        Dotted path of the runner module, which defines
        ``run(scene, out_dir, *, progress) -> list[pathlib.Path]``.

    Examples
    --------
    >>> kind = ModuleKind("nowhere", "litholab.scenes.no_such_module")
    >>> kind
    ModuleKind('nowhere', 'litholab.scenes.no_such_module')
    >>> kind.run({}, Path("."), progress=False)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ImportError: scene kind 'nowhere' runs in module 'litholab.scenes.no_such_module', which cannot be imported: No...
    """

    def __init__(self, name: str, module: str):
        if not isinstance(module, str) or not module:
            raise ValueError(f"module of scene kind {name!r} must be a dotted module path, got {module!r}")
        self.name = name
        self.module_path = module

    def __repr__(self) -> str:
        return f"ModuleKind({self.name!r}, {self.module_path!r})"

    def load(self) -> ModuleType:
        """Import and return the runner module.

        Raises
        ------
        ImportError
            If the module does not exist (naming the kind and the module); an
            import error inside an existing module propagates unchanged.
        AttributeError
            If the module has no ``run`` function.
        """
        try:
            module = importlib.import_module(self.module_path)
        except ModuleNotFoundError as err:
            if err.name != self.module_path:  # the module exists; something it imports is missing
                raise
            raise ImportError(f"scene kind {self.name!r} runs in module {self.module_path!r}, which cannot be "
                              f"imported: {err}") from err
        if not callable(getattr(module, "run", None)):
            raise AttributeError(f"scene kind {self.name!r}: module {self.module_path!r} must define "
                                 f"run(scene, out_dir, *, progress)")
        return module

    def run(self, scene: dict, out_dir: Path, *, progress: bool) -> list[Path]:
        """Import the runner module and run ``scene`` into ``out_dir``; return the files written."""
        return self.load().run(scene, out_dir, progress=progress)


def kind_provider(kind: str):
    """Return what provides the members of :class:`SceneKind` for the registered scene kind ``kind``.

    The runner module of a :class:`ModuleKind` (imported now), else the
    registered object itself.

    Raises
    ------
    ValueError
        If ``kind`` is not a registered scene kind (the message lists them).
    ImportError
        If the runner module of a :class:`ModuleKind` cannot be imported.
    """
    kind = check_name("scene_kind", kind, "scene [model] kind")
    entry = get("scene_kind", kind)
    return entry.load() if isinstance(entry, ModuleKind) else entry


def _optional(kind, member: str):
    """The optional ``member`` of scene kind ``kind``; None if it has none or ``kind`` is not registered."""
    if kind not in names("scene_kind"):
        return None
    return getattr(kind_provider(kind), member, None)


def kind_runner(kind: str) -> Callable[..., list[Path]]:
    """Return ``run(scene, out_dir, *, progress) -> list[Path]`` of scene kind ``kind``.

    The ``run`` attribute of the registered entry (a :class:`ModuleKind`
    imports its module only when it runs), or the entry itself when it is a
    bare callable.

    Raises
    ------
    ValueError
        If ``kind`` is not a registered scene kind (the message lists them).
    TypeError
        If the entry is neither callable nor has a callable ``run``.
    """
    kind = check_name("scene_kind", kind, "scene [model] kind")
    entry = get("scene_kind", kind)
    run = getattr(entry, "run", entry)
    if not callable(run):
        raise TypeError(f"scene kind {kind!r} must be registered as a callable or an object with run(), "
                        f"got {entry!r}")
    return run


def kind_validator(kind) -> Callable[[Mapping], None] | None:
    """Return ``validate(scene)`` of scene kind ``kind``, or None if it has none or ``kind`` is not registered.

    An unregistered kind is left to :func:`kind_runner`, which names the
    registered ones.
    """
    check = _optional(kind, "validate")
    return check if callable(check) else None


def kind_summary(kind: str) -> Callable[[Path, Mapping], Mapping] | None:
    """Return the ``summary(out_dir, scene) -> dict`` function of scene kind ``kind``, or None if it has none.

    A :class:`ModuleKind` is imported to look for a module-level ``summary``;
    any other runner is asked for its ``summary`` attribute.

    Raises
    ------
    ValueError
        If ``kind`` is not a registered scene kind (the message lists them).

    Examples
    --------
    >>> kind_summary("landscape").__name__
    'map_summary'
    """
    func = getattr(kind_provider(kind), "summary", None)
    return func if callable(func) else None


def kind_schema(kind) -> Mapping[str, Mapping[str, Any]]:
    """Return the ``SCHEMA`` of scene kind ``kind``: ``{section: {key: Key}}``, empty if it has none.

    An unregistered kind (or None) has an empty schema.

    Examples
    --------
    >>> kind_schema("landscape")["uplift"]["rate"].units
    'm/yr'
    >>> kind_schema("no-such-kind")
    {}
    """
    return _optional(kind, "SCHEMA") or {}


#: Built-in scene kinds: the module that runs each, and what it is.
BUILTIN_KINDS: dict[str, tuple[str, str]] = {
    "column": ("litholab.scenes.column", "a batch of 1D exhuming columns (heat and rock type)"),
    "landscape": ("litholab.scenes.landscape", "Landlab eroders over a 1D lithosphere column under every node"),
    "section": ("litholab.scenes.section", "a 2D lithosphere section shortened under a Landlab landscape"),
    "fold_thrust_belt": ("litholab.scenes.fold_thrust_belt",
                         "a cover over a weak detachment, shortened: markers and upwind side by side"),
}

for _name, (_module, _description) in BUILTIN_KINDS.items():
    register("scene_kind", _name, ModuleKind(_name, _module), description=_description)
del _name, _module, _description

def scene_kind(scene: Mapping):
    """Return the ``[model] kind`` of ``scene`` as written, or None if ``[model]`` is not a table.

    Examples
    --------
    >>> scene_kind({"model": {"kind": "landscape"}}), scene_kind({"model": 1}), scene_kind({})
    ('landscape', None, None)
    """
    model = scene.get("model")
    return model.get("kind") if isinstance(model, Mapping) else None


def run_name(scene: Mapping, kind: str | None = None) -> str:
    """The name of a run of ``scene``: its ``name``, else its kind (``kind`` or its ``[model] kind``).

    The run's files are ``<name>.nc``, ``<name>.lock``, ... (:class:`~litholab.io.output.RunOutput`).

    Examples
    --------
    >>> run_name({"name": "alps", "model": {"kind": "section"}}), run_name({"name": "", "model": {"kind": "section"}})
    ('alps', 'section')
    >>> run_name({}, "column")
    'column'
    """
    return str(scene.get("name") or kind or scene_kind(scene))


__all__ = ["BUILTIN_KINDS", "ModuleKind", "SceneKind", "kind_provider", "kind_runner", "kind_schema",
           "kind_summary", "kind_validator", "run_name", "scene_kind"]
