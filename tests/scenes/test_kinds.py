"""The scene-kind protocol: what a kind provides, looked up in one place, and scenes below the sweep."""

import ast
from pathlib import Path

import pytest

import litholab.scenes
from litholab.registry import register, unregister
from litholab.scenes import validate_scene
from litholab.scenes.kinds import kind_runner, kind_schema, kind_summary, kind_validator
from litholab.scenes.summary import column_summary, map_summary


def test_the_built_in_kinds_provide_run_validate_summary_and_schema():
    for kind, summary in [("column", column_summary), ("landscape", map_summary), ("section", map_summary)]:
        assert callable(kind_runner(kind)) and callable(kind_validator(kind))
        assert kind_summary(kind) is summary
        assert "grid" in kind_schema(kind)
    assert kind_schema("landscape")["grid"]["seed"].default == 0


def test_a_bare_callable_kind_provides_run_only():
    def run(scene, out_dir, *, progress):
        return []

    register("scene_kind", "test-kinds-bare", run, description="a test member")
    try:
        assert kind_runner("test-kinds-bare") is run
        assert kind_validator("test-kinds-bare") is None and kind_summary("test-kinds-bare") is None
        assert kind_schema("test-kinds-bare") == {}
        validate_scene({"model": {"kind": "test-kinds-bare"}})  # nothing to check
    finally:
        unregister("scene_kind", "test-kinds-bare")


def test_an_object_kind_provides_what_it_has_and_a_kind_without_run_is_refused():
    class Checked:
        SCHEMA = {"grid": {}}

        def run(self, scene, out_dir, *, progress):
            return []

        def validate(self, scene):
            raise ValueError("refused")

    register("scene_kind", "test-kinds-checked", Checked(), description="a test member")
    register("scene_kind", "test-kinds-none", object(), description="a test member")
    try:
        with pytest.raises(ValueError, match="refused"):
            validate_scene({"model": {"kind": "test-kinds-checked"}})
        assert kind_schema("test-kinds-checked") == {"grid": {}}
        with pytest.raises(TypeError, match="must be registered as a callable or an object with run"):
            kind_runner("test-kinds-none")
    finally:
        unregister("scene_kind", "test-kinds-checked")
        unregister("scene_kind", "test-kinds-none")
    assert kind_validator("test-kinds-checked") is None and kind_schema(None) == {}
    with pytest.raises(ValueError, match="scene \\[model\\] kind must be one of"):
        kind_summary("test-kinds-checked")


def test_no_scene_module_imports_the_sweep_not_even_inside_a_function():
    for path in Path(litholab.scenes.__file__).parent.glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module:
                imported = [node.module] + [f"{node.module}.{a.name}" for a in node.names]
            elif isinstance(node, ast.Import):
                imported = [a.name for a in node.names]
            else:
                continue
            assert not any(m == "litholab.sweep" or m.startswith("litholab.sweep.") for m in imported), path.name
