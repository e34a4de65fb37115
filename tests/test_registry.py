"""The registry: every family loads, every member is described, and a misspelt module or a clash is an error."""

import pytest

from litholab import registry
from litholab.cli import main


@pytest.mark.parametrize("family", list(registry.FAMILIES))
def test_every_family_loads_and_every_member_has_a_one_line_description(family):
    members = registry.names(family)
    assert members, f"family {family!r} has no built-in member"
    described = registry.describe(family)
    assert list(described) == list(members)
    for name, text in described.items():
        assert text.strip() and "\n" not in text, (family, name)
    spec = registry.FAMILIES[family]
    assert spec.description and spec.interface


def test_a_family_whose_module_is_missing_is_an_error(monkeypatch):
    monkeypatch.setitem(registry.FAMILIES, "test-missing", registry.Family("x", "y", "litholab.no_such_module"))
    with pytest.raises(ModuleNotFoundError, match="litholab.no_such_module"):
        registry.names("test-missing")


def test_a_verify_group_whose_module_is_missing_is_an_error():
    with pytest.raises(ModuleNotFoundError, match="litholab.verify.nope"):
        registry.import_groups({"none": "litholab.verify.nope"}, "CASES")


def test_another_member_under_a_taken_name_is_refused_and_the_same_one_is_accepted():
    euler = registry.get("integrator", "euler")
    with pytest.raises(ValueError, match="integrator 'euler' is already registered"):
        registry.register("integrator", "euler", object(), description="not Euler")
    assert registry.register("integrator", "euler", euler, description="forward Euler, one stage, first order") \
        is euler


@pytest.mark.parametrize("description", [None, "", "two\nlines"])
def test_a_member_needs_a_one_line_description(description):
    with pytest.raises(ValueError, match="description must be one non-empty line"):
        registry.register("integrator", "test-undescribed", object(), description=description)
    assert "test-undescribed" not in registry.names("integrator")


def test_none_is_a_member_where_a_family_can_be_switched_off():
    assert registry.get("picard_acceleration", "none") is None
    assert registry.get("material_transport", "markers") is None


def test_litholab_families_lists_every_family_and_member(capsys):
    assert main(["families"]) == 0
    out = capsys.readouterr().out
    for family in registry.FAMILIES:
        assert f"{family}: {registry.FAMILIES[family].description}" in out
        for name, text in registry.describe(family).items():
            assert f"{name:22s} {text}" in out
    assert main(["families", "integrator"]) == 0
    assert capsys.readouterr().out.startswith("integrator: ")
    assert main(["families", "integrators"]) == 2
    assert "FAMILY must be one of 'integrator'" in capsys.readouterr().err


@pytest.mark.parametrize("family", ["thermal_boundary", "velocity_boundary", "column_base", "sweep_seed"])
def test_a_family_of_dispatched_names_is_closed(family):
    before = registry.names(family)
    with pytest.raises(ValueError, match=rf"{family} is a closed family: its members .* 'test-new' cannot be added"):
        registry.register(family, "test-new", "test-new", description="a name no module dispatches on")
    assert registry.names(family) == before
    again = registry.describe(family)[before[0]]
    assert registry.register(family, before[0], before[0], description=again) == before[0]
