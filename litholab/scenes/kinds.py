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

A kind may also declare the per-run summary variables of a parameter sweep
(:mod:`litholab.sweep`): a function ``summary(out_dir, scene) -> dict`` beside
``run`` (in the runner module, or as an attribute of the runner object) that
reads the finished run's files in ``out_dir`` and returns
``{name: value}``, each value a float or a 0-d ``xarray.DataArray`` with
``units`` and ``long_name`` attributes; :func:`kind_summary` finds it.
"""

from __future__ import annotations

import importlib
from pathlib import Path
from types import ModuleType

from litholab.registry import register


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


def kind_summary(kind: str):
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
    from litholab.registry import check_name, get

    kind = check_name("scene_kind", kind, "scene [model] kind")
    runner = get("scene_kind", kind)
    source = runner.load() if isinstance(runner, ModuleKind) else runner
    func = getattr(source, "summary", None)
    return func if callable(func) else None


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

__all__ = ["BUILTIN_KINDS", "ModuleKind", "kind_summary"]
