"""Rock-type table: loading, overrides, lookups and bad input."""

import numpy as np
import pytest

from litholab.materials import Material, MaterialTable, builtin_table_path, load_materials, read_material_file


def test_builtin_table_has_weak_cover_and_basement_with_units_consistent_values():
    lib = read_material_file(builtin_table_path())
    for name in ("weak_cover", "evaporite", "basement"):
        assert name in lib
    # a weak cover erodes faster and is lighter than crystalline basement
    assert lib["weak_cover"].erodibility > lib["basement"].erodibility
    assert lib["weak_cover"].density < lib["basement"].density
    # diffusivity of crustal rock is ~1e-6 m^2/s
    assert 5e-7 < lib["basement"].diffusivity < 2e-6


def test_table_ids_and_vectorised_lookup():
    t = load_materials(["weak_cover", "basement"], {"basement": {"thermal_conductivity": 3.5}})
    ids = np.array([1, 0, 1, 1])
    k = t.property("thermal_conductivity", ids)
    np.testing.assert_array_equal(k, [3.5, 2.0, 3.5, 3.5])
    assert t.id("weak_cover") == 0 and t["basement"].thermal_conductivity == 3.5


def test_new_material_fully_defined_by_override_and_extra_properties():
    t = load_materials(["salt"], {"salt": {"density": 2200.0, "thermal_conductivity": 5.0,
                                           "heat_capacity": 900.0, "extra": {"activation_energy": 5.3e4}}})
    assert t["salt"].get("activation_energy") == 5.3e4
    t = load_materials(["basement"], {"basement": {"extra": {"porosity": 0.01}}})
    assert t["basement"].get("porosity") == 0.01 and t["basement"].density == 2700.0


@pytest.mark.parametrize("key", ["densty", "heat_producton", "erodability", "activation_energy"])
def test_a_property_outside_the_material_keys_is_refused_listing_the_valid_ones(key):
    with pytest.raises(ValueError, match=rf"material 'basement' has unknown property '{key}'; valid properties: "
                                         r"density, thermal_conductivity, .*extra"):
        load_materials(["basement"], {"basement": {key: 1.0}})
    with pytest.raises(ValueError, match=rf"material 'salt' has unknown property '{key}'"):
        load_materials(["salt"], {"salt": {"density": 2200.0, "thermal_conductivity": 5.0, "heat_capacity": 900.0,
                                           key: 1.0}})


def test_a_misspelled_property_in_a_rock_type_file_names_the_file_and_table(tmp_path):
    path = tmp_path / "rocks.toml"
    path.write_text("[granite]\ndensity = 2700.0\nthermal_conductivity = 3.0\nheat_capacity = 1000.0\n"
                    "densty = 2650.0\n\n[salt]\ndensity = 2200.0\nthermal_conductivity = 5.0\n"
                    "heat_capacity = 900.0\n")
    with pytest.raises(ValueError, match=r"rock-type file '.*rocks.toml' table \[granite\] has unknown property "
                                         r"'densty'"):
        read_material_file(path)
    path.write_text("[salt]\ndensity = 2200.0\nthermal_conductivity = 5.0\nheat_capacity = 900.0\n\n"
                    "[salt.extra]\nactivation_energy = 5.3e4\n")
    assert read_material_file(path)["salt"].get("activation_energy") == 5.3e4


@pytest.mark.parametrize("prop, value, error, expected", [
    ("density", "2700", TypeError, "material 'basement': density must be a number (kg m-3), got '2700' (str)"),
    ("heat_production", True, TypeError, "heat_production must be a number (W m-3), got True (bool)"),
    ("extra", {"porosity": "0.01"}, TypeError, "extra property porosity must be a number, got '0.01'"),
    ("extra", {"density": 1.0}, ValueError, "extra property 'density' is a material property"),
    ("extra", [1.0], TypeError, "extra must be a table of named numbers"),
])
def test_property_values_must_be_numbers(prop, value, error, expected):
    import re

    with pytest.raises(error, match=re.escape(expected)):
        load_materials(["basement"], {"basement": {prop: value}})


@pytest.mark.parametrize("prop, value, expected", [
    ("thermal_conductivity", -2.5, "thermal_conductivity must be > 0 W m-1 K-1, got -2.5"),
    ("density", float("nan"), "density must be finite"),
    ("heat_production", -1e-6, "heat_production must be >= 0 W m-3"),
])
def test_bad_property_values_are_refused_with_name_and_value(prop, value, expected):
    with pytest.raises(ValueError, match=expected.replace("(", r"\(")):
        load_materials(["basement"], {"basement": {prop: value}})


def test_unknown_material_and_stray_override_are_refused():
    with pytest.raises(KeyError, match="unknown material 'granit'"):
        load_materials(["granit"])
    with pytest.raises(ValueError, match="not in the scene"):
        load_materials(["basement"], {"cover": {"density": 1.0}})
    with pytest.raises(ValueError, match="unique"):
        MaterialTable([Material("a", 1.0, 1.0, 1.0), Material("a", 2.0, 1.0, 1.0)])
