"""Output conventions of the landscape, section and column files (what xarray, cf_xarray and UDUNITS expect).

Every variable and coordinate has ``units`` and ``long_name``; the units parse
with UDUNITS (with ``cf_units`` where it is installed, and always with the
subset of the UDUNITS grammar the writers use, below); ``depth`` is a CF
vertical coordinate; map fields are NaN / ``_FillValue`` where the model
computes nothing; time is in years; the verification plots tell their series
apart and their tick labels do not collide.
"""

from __future__ import annotations

import copy
import re

import numpy as np
import pytest
import xarray as xr

from litholab.io.conventions import INT_FILL, erodibility_units, field_attrs, mask_nodes, udunits
from litholab.scenes import load_scene

try:  # the UDUNITS-2 library itself, where installed
    import cf_units
except ImportError:  # the grammar check below still runs
    cf_units = None

# ----------------------------------------------------------------------------------- the units checker
#: The UDUNITS symbols and prefixes the writers use; a unit is a space-separated product of
#: ``<prefix><symbol><integer exponent>`` terms (UDUNITS-2 grammar), or ``"1"``.
_SYMBOLS = ("degC", "yr", "kg", "mol", "Pa", "m", "s", "K", "g", "W", "J", "N")
_TERM = re.compile(rf"^(?:k|M|G|m|u|c|n)?(?:{'|'.join(_SYMBOLS)})(?:[+-]?[1-9]\d*)?$")


def udunits_parses(units: str) -> bool:
    """True when ``units`` is a UDUNITS unit (cf_units where installed, and the writers' grammar subset)."""
    if not isinstance(units, str) or not units.strip():
        return False
    grammar = units == "1" or all(_TERM.match(term) for term in units.split(" "))
    if cf_units is not None:
        try:
            unit = cf_units.Unit(units)
        except ValueError:
            return False
        return grammar and not unit.is_unknown() and not unit.is_no_unit()
    return grammar


@pytest.mark.parametrize("units, ok", [
    ("m yr-1", True), ("W m-2", True), ("K", True), ("1", True), ("kg m-3", True), ("Myr", True), ("um", True),
    ("degC", True), ("Pa s", True), ("m2", True), ("yr-1", True), ("J kg-1 K-1", True),
    ("m^(1-2m)/yr", False), ("-", False), ("", False), ("m/y", False), ("furlong", False),
])
def test_the_checker_accepts_udunits_and_refuses_landlab_spellings(units, ok):
    assert udunits_parses(units) is ok


def test_landlab_spellings_become_udunits():
    assert [udunits(u) for u in ("m/yr", "W/m^2", "-", None, "m**2/s", "m/y", "1/yr", "degC", "m^2")] == [
        "m yr-1", "W m-2", "1", "1", "m2 s-1", "m yr-1", "yr-1", "degC", "m2"]
    assert all(udunits_parses(udunits(u)) for u in ("m/yr", "W/m^2", "-", "m**2/s", "m/y", "1/yr"))


def test_erodibility_units_parse_and_note_the_real_unit():
    # E = K A^m S^n, E in m/yr and A in m^2: K in m^(1 - 2m) / yr
    assert erodibility_units(0.5)["units"] == "yr-1"
    assert erodibility_units(0.0)["units"] == "m yr-1"
    assert erodibility_units(1.0)["units"] == "m-1 yr-1"
    for m_sp in (None, 0.4, 0.5, 1.5):
        attrs = erodibility_units(m_sp)
        assert udunits_parses(attrs["units"]) and "m^(1 - 2 m_sp) yr-1" in attrs["units_note"]
    assert erodibility_units(0.4)["units"] == "1" and "m^0.2 yr-1" in erodibility_units(0.4)["units_note"]
    assert field_attrs("rock__erodibility", "m^(1-2m)/yr")["units"] == "1"


def test_mask_nodes_nan_for_floats_fill_value_for_integers():
    mask = np.array([True, False, True])
    f, fa = mask_nodes(np.array([1.0, 2.0, 3.0]), mask, "boundary nodes")
    i, ia = mask_nodes(np.array([4, 5, 6]), mask, "boundary nodes")
    assert np.isnan(f[[0, 2]]).all() and f[1] == 2.0 and "_FillValue" not in fa and "boundary" in fa["comment"]
    assert i.tolist() == [INT_FILL, 5, INT_FILL] and i.dtype == np.int32 and ia["_FillValue"] == INT_FILL


# ----------------------------------------------------------------------------------- one run of each kind
def _landscape_scene():
    scene = copy.deepcopy(load_scene("landscape"))
    scene["grid"].update(shape=[6, 7], spacing=1000.0)
    scene["time"].update(dt=5000.0, duration=10000.0, output_interval=5000.0)
    scene["lithosphere"].update(number_of_levels=11, column_depth=10000.0, temperature_depth=2000.0)
    scene["output"]["png"] = False
    return scene


def _column_scene():
    scene = copy.deepcopy(load_scene("column"))
    scene["grid"]["nodes"] = 31
    scene["time"] = {"dt_kyr": 100.0, "end_myr": 0.2, "snapshot_every_myr": 0.1}
    scene["output"] = {"plot": False}
    return scene


@pytest.fixture(scope="module")
def outputs(tmp_path_factory, tiny_section_scene):
    """``{kind: [paths of its NetCDF files]}`` of one small run of each scene kind."""
    from litholab.scenes import column, landscape, run_scene

    out = {}
    def section_scene():
        return tiny_section_scene(steps=1, marker_stride=4, png=False)

    for kind, make, runner in (("landscape", _landscape_scene, landscape.run), ("section", section_scene, run_scene),
                               ("column", _column_scene, column.run)):
        folder = tmp_path_factory.mktemp(kind)
        out[kind] = [p for p in runner(make(), folder, progress=False) if p.suffix == ".nc"]
    return out


@pytest.mark.parametrize("kind", ["landscape", "section", "column"])
def test_every_variable_has_units_and_long_name_that_udunits_parses(outputs, kind):
    assert outputs[kind], f"the {kind} run wrote no NetCDF file"
    for path in outputs[kind]:
        with xr.open_dataset(path, decode_times=False) as ds:
            for name, var in ds.variables.items():
                assert "units" in var.attrs and "long_name" in var.attrs, (path.name, name)
                assert udunits_parses(var.attrs["units"]), (path.name, name, var.attrs["units"])
            if "rock__erodibility" in ds:
                assert "m^(1 - 2 m_sp) yr-1" in ds["rock__erodibility"].attrs["units_note"]


@pytest.mark.parametrize("kind", ["landscape", "section", "column"])
def test_coordinates_carry_axis_and_standard_name(outputs, kind):
    with xr.open_dataset(outputs[kind][0], decode_times=False) as ds:
        depth = ds["depth"].attrs
        assert depth["axis"] == "Z" and depth["positive"] == "down" and depth["units"] == "m"
        # the section's depth is below elevation 0, the datum of topographic__elevation (surface_altitude)
        assert depth["standard_name"] == ("depth_below_geoid" if kind == "section" else "depth")
        assert ds["time"].attrs["axis"] == "T" and ds["time"].attrs["standard_name"] == "time"
        if kind != "column":
            assert ds["x"].attrs["standard_name"] == "projection_x_coordinate" and ds["x"].attrs["axis"] == "X"
            assert ds["y"].attrs["standard_name"] == "projection_y_coordinate" and ds["y"].attrs["axis"] == "Y"
            assert ds["topographic__elevation"].attrs["standard_name"] == "surface_altitude"


@pytest.mark.parametrize("kind", ["landscape", "section", "column"])
def test_time_is_model_time_in_years(outputs, kind):
    for path in outputs[kind]:
        with xr.open_dataset(path, decode_times=False) as ds:
            assert ds["time"].attrs["units"] == "yr" and ds["time"].attrs["long_name"] == "model time", path.name


def test_landscape_maps_are_masked_where_there_is_no_column(outputs):
    from landlab import RasterModelGrid

    scene = _landscape_scene()
    grid = RasterModelGrid(tuple(scene["grid"]["shape"]), xy_spacing=scene["grid"]["spacing"])
    grid.set_closed_boundaries_at_grid_edges(True, True, True, False)  # as the landscape scene sets them
    core = (grid.status_at_node == grid.BC_NODE_IS_CORE).reshape(grid.shape)
    closed = (grid.status_at_node == grid.BC_NODE_IS_CLOSED).reshape(grid.shape)
    path = next(p for p in outputs["landscape"] if not p.name.endswith("_markers.nc"))
    with xr.open_dataset(path) as ds:
        assert int(ds["rock_type__id"].encoding["_FillValue"]) == INT_FILL
        for name in ("rock_type__id", "rock__erodibility", "surface__heat_flux", "rock__cumulative_exhumation",
                     "rock__temperature_at_depth"):
            values = ds[name].values  # xarray decodes the integer fill to NaN
            assert np.isnan(values[:, ~core]).all() and np.isfinite(values[:, core]).all(), name
            assert "boundary nodes" in ds[name].attrs["comment"], name
        z = ds["topographic__elevation"].values
        assert np.isnan(z[:, closed]).all() and np.isfinite(z[:, ~closed]).all()  # open boundary kept
        temp = ds["column_temperature"].values
        assert np.isnan(temp[:, ~core]).all() and np.isfinite(temp[:, core]).all()


def test_section_maps_are_masked_at_closed_nodes(outputs):
    path = next(p for p in outputs["section"] if not p.name.endswith("_markers.nc"))
    with xr.open_dataset(path) as ds:
        for name in ("topographic__elevation", "rock_type__id", "rock__erodibility", "rock__cumulative_exhumation"):
            values = ds[name].values  # the first and last node rows are closed in the section scene
            assert np.isnan(values[:, [0, -1], :]).all() and np.isfinite(values[:, 1:-1, :]).all(), name
            assert "closed nodes" in ds[name].attrs["comment"], name


def test_section_fields_are_masked_outside_the_section_extent():
    from landlab import RasterModelGrid

    from litholab.io.section import map_dataset

    grid = RasterModelGrid((3, 5), xy_spacing=1000.0)
    grid.add_field("rock__exhumation_rate", np.arange(15.0), at="node")
    grid.add_field("topographic__elevation", np.ones(15), at="node")
    info = {"rock__exhumation_rate": {"intent": "out", "mapping": "node", "doc": "erosion rate"},
            "topographic__elevation": {"intent": "inout", "mapping": "node", "doc": "elevation"}}
    ds = map_dataset(grid, ["rock__exhumation_rate", "topographic__elevation"], info=info, x_extent=(1000.0, 3000.0))
    rate = ds["rock__exhumation_rate"].values
    assert np.isnan(rate[:, [0, 4]]).all() and np.isfinite(rate[:, 1:4]).all()
    assert np.isfinite(ds["topographic__elevation"].values).all()  # Landlab's field: no closed node here
    assert ds["rock__exhumation_rate"].attrs["units"] == "1" and "x extent" in ds["rock__exhumation_rate"].attrs[
        "comment"]


# ----------------------------------------------------------------------------------- verification plots
STEADY_GEOTHERM = [(f"{s}/{a}{h}", "max_abs_T_K") for s in ("explicit", "implicit", "crank-nicolson")
                   for a in ("centred", "upwind") for h in ("", "/heat_production")]


def test_plot_styles_one_colour_per_scheme_one_line_style_per_advection():
    from litholab.verify.report import series_styles

    styles = series_styles(STEADY_GEOTHERM)
    looks = {(st["color"], str(st["linestyle"]), st["marker"]) for st in styles.values()}
    assert len(looks) == 12  # every series drawn differently
    by = lambda part: {method.split("/")[part]: set() for method, _ in STEADY_GEOTHERM}
    colours, lines = by(0), by(1)
    for (method, _), st in styles.items():
        colours[method.split("/")[0]].add(st["color"])
        lines[method.split("/")[1]].add(str(st["linestyle"]))
    assert all(len(c) == 1 for c in colours.values()) and len(set.union(*colours.values())) == 3
    assert all(len(ls) == 1 for ls in lines.values()) and len(set.union(*lines.values())) == 2
    # a case without a thermal scheme: its options (the Courant number) are the colours, transport the line
    transport = series_styles([(f"{t}/C={c}", "w") for t in ("markers", "upwind") for c in (0.1, 0.5, 0.9)])
    assert len({st["color"] for st in transport.values()}) == 3
    assert len({str(st["linestyle"]) for st in transport.values()}) == 2


def _overlaps(boxes) -> bool:
    boxes = sorted(boxes, key=lambda b: b.x0)
    return any(a.overlaps(b) for i, a in enumerate(boxes) for b in boxes[i + 1:])


def test_log_axis_tick_labels_do_not_collide(tmp_path):
    from litholab.io.figures import pyplot
    from litholab.verify.report import _log_ticks

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(8.0, 4.8))
    x = [1.4e-3, 2.5e-3, 5e-3, 8e-2]   # under two decades: today's minor labels ran into each other
    ax.loglog(x, [80.0, 20.0, 1.0, 0.013], "o-")
    _log_ticks(ax.xaxis, x)
    _log_ticks(ax.yaxis, [80.0, 0.013])
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    for axis in (ax.xaxis, ax.yaxis):
        lo, hi = sorted(axis.get_view_interval())
        labels = [t.label1 for t in axis.get_major_ticks() + axis.get_minor_ticks()
                  if t.label1.get_visible() and t.label1.get_text() and lo <= t.get_loc() <= hi]
        assert len(labels) >= 2
        assert not _overlaps([label.get_window_extent(renderer) for label in labels])
    plt.close(fig)


def test_plot_error_vs_time_writes_one_png_per_case(tmp_path):
    from litholab.verify.report import Record, plot_error_vs_time

    records = [Record("steady_geotherm", "column", method, n, metric, None, None, 10.0 / n, 1e-3 * n)
               for method, metric in STEADY_GEOTHERM for n in (11, 21, 41)]
    paths = plot_error_vs_time(records, tmp_path)
    assert [p.name for p in paths] == ["steady_geotherm.png"] and paths[0].stat().st_size > 10_000
