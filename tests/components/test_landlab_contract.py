"""Landlab's generic component checks, reproduced for LithosphereColumns.

Landlab runs these over its own ``landlab.components.COMPONENTS`` in
``tests/components/test_components.py`` (not shipped with the installed
package); every check it makes is repeated here on our component, plus the
documented contract (``_name``, ``_cite_as``, a default for every parameter,
``run_one_step(dt)``, the base class's field checks).
"""

import inspect
import re

import numpy as np
import pytest
from landlab import Component, FieldError, RasterModelGrid
from landlab.components import COMPONENTS

from litholab.components import LithosphereColumns, LithosphereSection

_VALID_LOCS = {"grid", "node", "link", "patch", "corner", "face", "cell"}
_REQUIRED_ATTRS = {"doc", "mapping", "dtype", "intent", "optional", "units"}
#: What each component's contract test expects beyond the generic checks.
_EXPECTED = {
    LithosphereColumns: {"outputs": {"topographic__elevation", "rock_type__id", "rock__erodibility",
                                     "surface__heat_flux", "rock__cumulative_exhumation",
                                     "rock__temperature_at_depth"},
                         "shared_docs": {"topographic__elevation"}},
    LithosphereSection: {"outputs": {"topographic__elevation", "rock_type__id", "rock__erodibility",
                                     "rock__exhumation_rate", "rock__cumulative_exhumation", "rock__uplift_rate",
                                     "rock__horizontal_velocity", "topographic__tectonic_change",
                                     "advection__velocity"},
                         "shared_docs": {"topographic__elevation", "advection__velocity"}},
}


@pytest.fixture(params=list(_EXPECTED), ids=lambda c: c.__name__)
def Comp(request):
    """Each litholab Landlab component in turn."""
    return request.param


def _add_input_fields_to_grid(cls, grid):
    for name, meta in cls._info.items():
        if meta["intent"].startswith("in"):
            at = cls.var_loc(name)
            dtype = cls.var_type(name)
            if at == "grid":
                grid.at_grid[name] = np.array(0, dtype=dtype)
            else:
                grid.add_zeros(name, at=at, dtype=dtype)
    return grid


def test_component_info_unit_agnostic(Comp):
    assert Comp._unit_agnostic in (True, False)
    assert Comp.unit_agnostic is False


def test_component_output_fields(Comp):
    """Landlab's check: on a 10 x 10 raster with zeroed inputs, every required output exists with its dtype."""
    grid = _add_input_fields_to_grid(Comp, RasterModelGrid((10, 10)))
    Comp(grid)
    for name, meta in Comp._info.items():
        if meta["intent"].endswith("out") and not meta["optional"]:
            at = meta["mapping"]
            assert name in grid[at], f"missing output variable {name} at {at}"
            assert grid[at][name].dtype == meta["dtype"], f"{name}: dtype {grid[at][name].dtype} != {meta['dtype']}"


def test_component_info_missing_attrs(Comp):
    for name, meta in Comp._info.items():
        assert not _REQUIRED_ATTRS - set(meta), f"{name} misses {sorted(_REQUIRED_ATTRS - set(meta))}"


def test_component_info_unknown_attrs(Comp):
    for name, meta in Comp._info.items():
        assert not set(meta) - _REQUIRED_ATTRS, f"{name} has extra {sorted(set(meta) - _REQUIRED_ATTRS)}"


def test_component_info_valid_dtype(Comp):
    for name, meta in Comp._info.items():
        dtype = np.dtype(meta["dtype"])  # raises TypeError for an invalid dtype, as Landlab's check does
        assert dtype.kind in "biuf", f"{name}: dtype {dtype} is not a numeric or boolean field type"


def test_component_info_valid_locations(Comp):
    for name, meta in Comp._info.items():
        assert meta["mapping"] in _VALID_LOCS, f"{name}: mapping {meta['mapping']!r}"


def test_consistent_doc_names_with_landlab_components(Comp):
    """A field shared with any Landlab component must carry the same doc string."""
    docs = {}
    for comp in COMPONENTS:
        for name, meta in comp._info.items():
            docs.setdefault(name, set()).add(meta["doc"])
    shared = [name for name in Comp._info if name in docs]
    assert _EXPECTED[Comp]["shared_docs"] <= set(shared)
    for name in shared:
        assert docs[name] == {Comp._info[name]["doc"]}, f"{name}: {Comp._info[name]['doc']!r} vs {docs[name]}"


def test_component_metadata_and_signature(Comp):
    assert issubclass(Comp, Component)
    assert Comp._name == Comp.name == Comp.__name__
    assert "Gerya" in Comp.cite_as and "@book" in Comp.cite_as
    for name, meta in Comp._info.items():
        assert meta["intent"] in ("in", "out", "inout"), name
        assert isinstance(meta["units"], str) and meta["units"], name
        assert isinstance(meta["doc"], str) and meta["doc"], name
        assert "__" in name, f"{name} does not follow thing__quantity"
    params = list(inspect.signature(Comp.__init__).parameters.values())[2:]  # self, grid
    assert params, "the component takes parameters"
    for p in params:
        assert p.default is not inspect.Parameter.empty, f"parameter {p.name} has no default"
    assert list(inspect.signature(Comp.run_one_step).parameters) == ["self", "dt"]
    assert Comp.input_var_names == ("topographic__elevation",)
    required = {n for n, m in Comp._info.items() if m["intent"].endswith("out") and not m["optional"]}
    assert _EXPECTED[Comp]["outputs"] <= set(Comp.output_var_names) and required <= _EXPECTED[Comp]["outputs"]
    for name in Comp._info:
        assert Comp.var_units(name) == Comp._info[name]["units"]
        assert Comp.var_definition(name) == Comp._info[name]["doc"]
        assert Comp.var_loc(name) == Comp._info[name]["mapping"]


def test_every_parameter_is_documented(Comp):
    doc = Comp.__doc__
    assert "**Required Software Citation(s) Specific to this Component**" in doc  # Landlab's References layout
    assert "Examples\n    --------\n    " in doc and ">>> " in doc
    parameters = doc.split("    Parameters\n    ----------\n")[1]
    parameters = parameters.split("\n\n    Attributes")[0].split("\n    References")[0]
    documented = set()
    for entry in re.findall(r"^    (\w[\w, ]*) :", parameters, flags=re.M):   # numpydoc: "a, b : type" documents both
        documented.update(name.strip() for name in entry.split(","))
    for name in list(inspect.signature(Comp.__init__).parameters)[1:]:
        assert name in documented, f"parameter {name} missing from the docstring"


def test_missing_required_field_raises_field_error(Comp):
    grid = RasterModelGrid((4, 5))
    with pytest.raises(FieldError, match="topographic__elevation"):
        Comp(grid)


def test_wrong_dtype_of_required_field_raises_field_error(Comp):
    grid = RasterModelGrid((4, 5))
    grid.add_zeros("topographic__elevation", at="node", dtype=int)
    with pytest.raises(FieldError, match="dtype"):
        Comp(grid)


def test_existing_output_fields_are_updated_in_place():
    """Fields an eroder already holds by reference (K_sp="rock__erodibility") keep their memory."""
    grid = RasterModelGrid((4, 5), xy_spacing=1000.0)
    z = grid.add_zeros("topographic__elevation", at="node")
    K = grid.add_zeros("rock__erodibility", at="node")
    cols = LithosphereColumns(grid, layers=[("weak_cover", 50.0), ("basement", None)], rock_uplift_rate=1e-3,
                column_depth=5e3, number_of_levels=11)
    assert grid.at_node["rock__erodibility"] is K
    assert np.all(K[grid.core_nodes] == cols.materials["weak_cover"].erodibility)
    cols.run_one_step(100e3)   # 100 m of uplift at 1 mm/yr ...
    z[grid.core_nodes] = 0.0   # ... removed by an eroder: the 50 m cover is gone
    cols.run_one_step(100e3)
    assert np.all(K[grid.core_nodes] == cols.materials["basement"].erodibility)
