"""The ``fold_thrust_belt`` scene kind: validation, the pushed cover's boundary, and a tiny run of both carriers.

The tiny run (40 x 9 km, cells of 0.5 km, a two-cell evaporite, 0.25 Myr
at 2 cm/yr) checks on the scene itself why rock type rides on markers: the markers keep
the evaporite's area and its thickness on the grid, the upwind foil keeps the
area (it is conservative) but smears the layer over cells where it is no
longer the majority. It also checks the belt's boundary rules (base level
away from the wall, intact rock entering) and the fields its file holds.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest
import xarray as xr

from litholab import SECONDS_PER_YEAR
from litholab.grid import StaggeredGrid
from litholab.scenes import fold_thrust_belt as kind
from litholab.scenes import load_scene, run_scene
from litholab.scenes.kinematics import cover_push

try:
    import cf_units
except ImportError:  # the units are then checked against the writers' spelling only
    cf_units = None


def tiny(duration: float = 0.25e6) -> dict:
    """The built-in scene at 80 x 18 cells of 0.5 km, 25 kyr steps, a snapshot every 125 kyr."""
    scene = copy.deepcopy(load_scene("fold_thrust_belt"))
    scene["grid"].update(width=40.0e3)
    scene["section"].update(depth=6.0e3, air_thickness=3.0e3, rows=18, markers_per_cell=16,
                            layers=[["carbonate", 1.0e3], ["sandstone", 2.0e3], ["evaporite", 3.0e3], ["basement"]])
    scene["kinematics"].update(convergence_rate=0.02)
    del scene["kinematics"]["push_depth"]                 # default: the top of the tracked layer
    scene["time"].update(dt=25.0e3, duration=duration, output_interval=125.0e3)
    return scene


# --------------------------------------------------------------------------- validation
@pytest.mark.parametrize("section, key, value, error, match", [
    ("transport", "method", ["markers"], ValueError, r"\[transport\] has unknown key\(s\) \['method'\]"),
    ("stokes", "max_picrd", 4, ValueError, r"\[stokes\] has unknown key\(s\) \['max_picrd'\]"),
    ("transport", "methods", ["markers", "upwnd"], ValueError,
     r"scene \[transport\] methods must be one of 'markers', 'upwind', got 'upwnd'"),
    ("transport", "methods", ["markers", "markers"], ValueError,
     r"\[transport\] methods names 'markers' more than once, got \['markers', 'markers'\]"),
    ("transport", "layer", "salt", ValueError, r"\[transport\] layer must be one of the \[section\] layers"),
    ("stokes", "nonlinear_tolerance", "tight", TypeError, r"\[stokes\] nonlinear_tolerance must be a number"),
    ("stokes", "max_picard", 0, ValueError, r"\[stokes\] max_picard must be an integer >= 1"),
    ("stokes", "picard_acceleration", "newton", ValueError,
     r"\[stokes\] picard_acceleration must be one of 'none', 'anderson', got 'newton'"),
    ("stokes", "nonlinear_solver", "broyden", ValueError,
     r"\[stokes\] nonlinear_solver must be one of 'picard', 'newton', got 'broyden'"),
    ("kinematics", "kind", "bulldozer", ValueError,
     r"\[kinematics\] kind must be one of 'basal_discontinuity', 'side_inflow', 'plate_collision', 'cover_push'"),
    ("kinematics", "push_depth", 20.0e3, ValueError, r"\[kinematics\] push_depth must lie above the base"),
    ("time", "output_interval", 0.31e6, ValueError, r"\[time\] output_interval .* whole number of steps"),
])
def test_scene_errors_name_the_key(section, key, value, error, match):
    scene = copy.deepcopy(load_scene("fold_thrust_belt"))
    scene.setdefault(section, {})[key] = value
    with pytest.raises(error, match=match):
        kind.parse(scene)


def test_misspelled_material_property_and_unknown_section_are_refused():
    scene = copy.deepcopy(load_scene("fold_thrust_belt"))
    scene["materials"]["evaporite"]["viscosty"] = 1e19
    with pytest.raises(ValueError, match=r"\[materials.evaporite\] has unknown material property \['viscosty'\]"):
        kind.parse(scene)
    scene = copy.deepcopy(load_scene("fold_thrust_belt"))
    scene["thermal"] = {}
    with pytest.raises(ValueError, match=r"has unknown key\(s\) \['thermal'\]"):
        kind.parse(scene)


def test_builtin_scene_parses_to_the_stated_set_up():
    spec = kind.parse(load_scene("fold_thrust_belt"))
    assert spec.methods == ("markers", "upwind") and spec.layer == "evaporite"
    assert (spec.section["number_of_columns"], spec.section["number_of_rows"]) == (240, 52)
    # at least 8-10 cells across the cover for thrust ramps: 16 rows of 0.25 km over the 4 km cover
    cell_height = (spec.section["depth"] + spec.section["air_thickness"]) / spec.section["number_of_rows"]
    assert spec.kinematics["push_depth"] / cell_height >= 10
    assert spec.kinematics["kind"] == "backstop" and spec.push_above_surface is False
    assert spec.section["thermal"] is False and spec.section["stokes"]["nonlinear_tolerance"] == 1e-2
    assert spec.section["stokes"]["picard_acceleration"] == "none"
    scene = copy.deepcopy(load_scene("fold_thrust_belt"))
    scene["stokes"]["picard_acceleration"] = "anderson"
    assert kind.parse(scene).section["stokes"]["picard_acceleration"] == "anderson"
    assert spec.section["stokes"]["nonlinear_solver"] == "newton"
    scene["stokes"]["nonlinear_solver"] = "newton"
    assert kind.parse(scene).section["stokes"]["nonlinear_solver"] == "newton"
    assert spec.kinematics["push_depth"] == dict(spec.section["layers"])["sandstone"] == 4.0e3
    assert spec.time["steps"] == 120 and spec.time["every"] == 10
    # 30 km of shortening: 3 Myr at 1 cm/yr
    assert spec.time["duration"] * spec.kinematics["convergence_rate"] == pytest.approx(30.0e3)


def test_cover_push_balances_and_pushes_only_the_cover():
    """The rows above push_depth enter at the rate; the top lets out exactly that flux."""
    from litholab.stokes.boundary import resolve

    g = StaggeredGrid(10, 12, 50.0e3, 12.0e3, y0=-9.0e3)
    bc = cover_push(g, {"convergence_rate": 0.02, "push_depth": 4.0e3})
    v = resolve(bc, g)                          # raises if the box does not balance
    rate = 0.02 / SECONDS_PER_YEAR
    np.testing.assert_allclose(v.vx_left, np.where((g.y_centres < 0) & (g.y_centres > -4.0e3), rate, 0.0))
    assert np.count_nonzero(v.vx_left) == 4     # 4 km of cover in 1 km rows
    np.testing.assert_allclose(v.vy_top.sum() * g.dx, 4.0e3 * rate)
    assert not np.any(v.vx_right) and not np.any(v.vy_bottom)


# --------------------------------------------------------------------------- a tiny run of both methods
@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("ftb")
    files = run_scene(tiny(), out, progress=False)
    return out, files


def test_tiny_run_writes_the_netcdf_and_pngs(tiny_run):
    out, files = tiny_run
    assert sorted(p.name for p in files) == ["fold_thrust_belt.nc", "fold_thrust_belt_layer.png",
                                             "fold_thrust_belt_materials.png", "fold_thrust_belt_metrics.png",
                                             "fold_thrust_belt_strain_rate.png"]
    for p in files:
        assert p.is_file() and p.stat().st_size > 0
    with xr.open_dataset(out / "fold_thrust_belt.nc") as ds:
        assert ds["transport"].values.tolist() == ["markers", "upwind"]
        np.testing.assert_allclose(ds["time"].values, [0.0, 125.0e3, 250.0e3])
        assert ds["time"].attrs["units"] == "yr"
        for name in ("evaporite_area", "evaporite_area_error", "evaporite_smeared_fraction"):
            assert ds[name].dims == ("time", "transport")
            assert np.all(np.isfinite(ds[name].values))
        assert ds["evaporite_area"].attrs["units"] == "m2"
        assert ds["evaporite_area_error"].attrs["units"] == "1"
        assert ds["material_cell"].dims == ("time", "transport", "depth_cell", "x_cell")
        assert ds["material"].dims == ("time", "transport", "depth", "x")
        for name, var in list(ds.data_vars.items()) + list(ds.coords.items()):
            assert "units" in var.attrs and "long_name" in var.attrs, name
            if cf_units is not None:
                unit = cf_units.Unit(var.attrs["units"])
                assert not unit.is_unknown(), (name, var.attrs["units"])
        # the layer starts on whole cells: 2 rows of 0.5 km over 40 km, nothing smeared
        np.testing.assert_allclose(ds["evaporite_area"].values[0], 40.0e3 * 1.0e3)
        np.testing.assert_allclose(ds["evaporite_smeared_fraction"].values[0], 0.0)
        assert np.all(np.diff(ds["wall_time"].values, axis=0) > 0)
        assert ds["strain_rate"].dims == ("time", "transport", "depth", "x")
        assert ds["viscosity"].dims == ("time", "transport", "depth", "x")
        assert ds["plastic_strain"].dims == ("time", "transport", "depth_cell", "x_cell")
        assert ds["topography"].dims == ("time", "transport", "x_profile")
        assert (ds["strain_rate"].attrs["units"], ds["viscosity"].attrs["units"]) == ("s-1", "Pa s")
        assert (ds["plastic_strain"].attrs["units"], ds["topography"].attrs["units"]) == ("1", "m")


def test_markers_keep_the_layer_and_upwind_smears_it(tiny_run):
    out, _ = tiny_run
    with xr.open_dataset(out / "fold_thrust_belt.nc") as ds:
        err = ds["evaporite_area_error"].sel(transport="markers").values
        smeared = ds["evaporite_smeared_fraction"].isel(time=-1).load()
        upwind_err = ds["evaporite_area_error"].sel(transport="upwind").values
        fraction = ds["evaporite_fraction"].isel(time=-1).load()
    assert np.max(np.abs(err)) <= 0.02                       # markers: area within 2 %
    # upwind is conservative: its area follows the net flux through the sides, counted with the mean of
    # each step's first and last fraction in the boundary cells (the model sub-steps within a step, so the
    # count is the trapezoidal rule in time, not the sub-steps' own fluxes)
    assert np.max(np.abs(upwind_err)) <= 1e-3
    # both spread the layer where the wedge deforms it near the wall (real thickening into partial cells);
    # within 0.25 Myr the smeared fractions are alike (the belt's full run separates them, see the slow test)
    assert float(smeared.sel(transport="upwind")) > 0.0
    # markers: a cell holds all or none of the layer's markers far from the deformation (up to one stray
    # marker of the 16-20 in a cell)
    far = fraction.sel(x_cell=slice(30.0e3, None))
    assert np.all((far.sel(transport="markers").values < 0.1) | (far.sel(transport="markers").values > 0.9))


@pytest.mark.slow
def test_full_belt_upwind_smears_the_detachment_more_than_markers(tmp_path):
    """The built-in scene (30 km of shortening): upwind keeps the area but smears the evaporite more."""
    run_scene(copy.deepcopy(load_scene("fold_thrust_belt")), tmp_path, progress=False)
    with xr.open_dataset(tmp_path / "fold_thrust_belt.nc") as ds:
        smeared = ds["evaporite_smeared_fraction"].isel(time=-1).load()
        err = ds["evaporite_area_error"].load()
    m, u = float(smeared.sel(transport="markers")), float(smeared.sel(transport="upwind"))
    assert u > 1.2 * m, (m, u)
    assert np.max(np.abs(err.sel(transport="markers").values)) <= 0.02
    # upwind conserves; the reference counts the evaporite leaving under the backstop with the mean of each
    # step's first and last fraction in the boundary cells while the model sub-steps
    assert np.max(np.abs(err.sel(transport="upwind").values)) <= 1e-3


def test_file_holds_the_deformation_the_wedge_shows(tiny_run):
    """Strain rate, viscosity and plastic strain of the markers' run are physical and concentrated at the wall."""
    out, _ = tiny_run
    with xr.open_dataset(out / "fold_thrust_belt.nc") as ds:
        m = ds.sel(transport="markers").isel(time=-1)
        names = str(ds["material"].attrs["flag_meanings"]).split()
        rock = (m["material"] != names.index("sticky_air")).values
        eps, eta = m["strain_rate"].values, m["viscosity"].values
        strain = m["plastic_strain"].load()
        cover = strain.sel(depth_cell=slice(0.0, 2.0e3))             # below the initial surface, above the detachment
        first = ds["strain_rate"].isel(time=0).values
    assert np.all(np.isnan(first))                                    # no Stokes solve yet at t = 0
    assert np.all(np.isfinite(eps[rock])) and np.all(eps[rock] >= 0)
    # viscosities inside the materials' limits (sticky air 1e18 .. basement 1e23 Pa s)
    assert np.nanmin(eta) >= 1e18 * (1 - 1e-9) and np.nanmax(eta) <= 1e24 * (1 + 1e-9)
    assert float(np.nanmin(strain)) >= 0.0
    near = float(cover.sel(x_cell=slice(0.0, 8.0e3)).mean())
    far = float(cover.sel(x_cell=slice(30.0e3, None)).mean())
    assert near > 0.1 > far, (near, far)                              # the wedge softens near the wall only
    # the rock deforms faster near the wall than in the undeformed foreland
    x = m["x"].values
    assert np.nanmedian(np.where(rock, eps, np.nan)[:, x < 8.0e3]) > 10 * np.nanmedian(
        np.where(rock, eps, np.nan)[:, x > 30.0e3])


def test_base_level_is_the_foreland_and_the_wedge_at_the_wall_is_not_eroded(tiny_run):
    out, _ = tiny_run
    with xr.open_dataset(out / "fold_thrust_belt.nc") as ds:
        topo = ds["topography"].sel(transport="markers").load()
        surface = ds["surface_elevation"].sel(transport="markers").load()
    end = topo.isel(time=-1).values
    # the wedge stands highest at the push wall and falls towards the open (base-level) foreland edge
    assert end[0] >= end.max() - 50.0 and end[0] > 500.0
    assert abs(end[-1]) < 0.02 * end[0]
    # Landlab's topography and the section's rock surface agree at the wall (no erosion pit at the wall), to
    # less than one step's growth of the wedge there (5 steps of 25 kyr between snapshots): the wall's map
    # node is closed, no eroder works on it
    wall = topo.isel(x_profile=0).values
    one_step = (wall[-1] - wall[-2]) / 5.0
    assert one_step > 0.0
    np.testing.assert_allclose(topo.isel(time=-1, x_profile=0), surface.isel(time=-1, x_profile=0),
                               atol=one_step)
    assert np.all(np.diff(topo.isel(x_profile=0).values) >= 0)      # it grows all the time


def test_wall_push_moves_the_whole_wall_above_the_detachment_and_balances():
    from litholab.stokes.boundary import resolve

    g = StaggeredGrid(10, 12, 50.0e3, 12.0e3, y0=-9.0e3)
    v = resolve(kind.wall_push({"convergence_rate": 0.02, "push_depth": 4.0e3})(g), g)
    rate = 0.02 / SECONDS_PER_YEAR
    np.testing.assert_allclose(v.vx_left, np.where(g.y_centres > -4.0e3, rate, 0.0))
    np.testing.assert_allclose(v.vy_top.sum() * g.dx, 7.0e3 * rate)     # 4 km of cover + 3 km above it
    with pytest.raises(ValueError, match=r"wall_push: push_depth must be a finite number > 0 m"):
        kind.wall_push({"convergence_rate": 0.02, "push_depth": -1.0})
    with pytest.raises(ValueError, match=r"wall_push: convergence_rate must be a finite number >= 0 m/yr"):
        kind.wall_push({"convergence_rate": float("nan"), "push_depth": 4.0e3})


def test_push_above_surface_is_refused_with_other_kinematics():
    scene = copy.deepcopy(load_scene("fold_thrust_belt"))
    scene["kinematics"].update(kind="side_inflow", push_above_surface=True)
    with pytest.raises(ValueError, match=r"\[kinematics\] push_above_surface applies to kind = 'cover_push'"):
        kind.parse(scene)
    scene["kinematics"].pop("push_above_surface")
    scene["kinematics"].pop("push_depth")
    assert kind.parse(scene).push_above_surface is False


@pytest.mark.parametrize("kinematics, side, rows", [
    ({"kind": "backstop"}, "right", lambda y: y < 0.0),                       # the foreland, below the surface
    ({"kind": "cover_push", "push_above_surface": True}, "left", lambda y: y > -2.0e3),   # the wall's rows
])
def test_rock_entering_through_a_side_is_intact(kinematics, side, rows):
    scene = tiny(duration=50.0e3)
    scene["transport"]["methods"] = ["markers"]
    scene["kinematics"].update(kinematics)
    (belt,) = kind.build(scene)
    for _ in range(2):
        belt.step(25.0e3)
    sw, g = belt.section.markers, belt.sgrid
    strain = sw.properties["accumulated_strain"]
    at_side = (sw.x < g.x0 + g.dx) if side == "left" else (sw.x > g.x1 - g.dx)
    entering = at_side & rows(sw.y)
    assert entering.any() and np.all(strain[entering] == 0.0)
    assert strain[~entering].max() > 0.0                  # the rock deforms once inside


# --------------------------------------------------------------------------- the component's new options
def _section(**kwargs):
    from landlab import RasterModelGrid

    from litholab.components import LithosphereSection

    grid = RasterModelGrid((3, 11), xy_spacing=1000.0)
    grid.add_zeros("topographic__elevation", at="node")
    return LithosphereSection(grid, depth=4.0e3, air_thickness=1.0e3, number_of_rows=10, thermal=False,
                              layers=[("sediment", 2.0e3), ("basement", None)], **kwargs)


def test_section_refuses_an_unknown_transport_and_builds_strain_only_for_softening():
    with pytest.raises(ValueError, match=r"material_transport must be one of 'markers', 'upwind', got 'eulerian'"):
        _section(material_transport="eulerian")
    plain = _section()
    assert plain.model.marker_updates == [] and "accumulated_strain" not in plain.markers.properties
    assert plain.model.composition is None and plain.material_transport == "markers"
    soft = _section(material_overrides={"sediment": {"rheology": {
        "law": "drucker-prager", "cohesion": 1e7, "cohesion_softened": 1e6, "eta_max": 1e23}}},
        stokes={"nonlinear_tolerance": 1e-3, "max_picard": 3})
    assert [type(u).__name__ for u in soft.model.marker_updates] == ["AccumulatedStrain"]
    assert soft.model.marker_updates[0].plastic and "accumulated_strain" in soft.markers.properties
    assert (soft.model.stokes.nonlinear_tolerance, soft.model.stokes.max_picard) == (1e-3, 3)
    assert soft.model.stokes.picard_acceleration == "none"
    anderson = _section(stokes={"nonlinear_tolerance": 1e-3, "picard_acceleration": "anderson"})
    assert anderson.model.stokes.picard_acceleration == "anderson"


def test_upwind_section_takes_rock_type_from_the_fractions():
    sec = _section(material_transport="upwind")
    f = sec.cell_fractions()
    np.testing.assert_allclose(f.sum(axis=0), 1.0)
    # 4 km of rock in 0.5 km rows: 4 rows of sediment above 4 of basement, 2 rows of air
    np.testing.assert_allclose(sec.material_fraction("sediment").mean(axis=1), [0] * 4 + [1] * 4 + [0] * 2)
    assert np.all(sec.grid.at_node["rock_type__id"] == sec.materials.id("sediment"))
    material = sec.section_fields()["material"][0]
    assert material[0, 0] == sec.materials.id("basement") and material[-1, 0] == sec.materials.id("sticky_air")
    with pytest.raises(ValueError, match=r"material_fraction: material must be one of .* got 'salt'"):
        sec.material_fraction("salt")
    sec.run_one_step(1.0e3)
    assert sec.model.fields["material_fraction"].shape == f.shape


def test_a_backstop_builds_the_wedge_from_what_came_in_and_lets_the_detachment_out(tmp_path):
    """kind = "backstop": the foreland enters from the right on a moving base and the rock below the
    detachment's top leaves under the backstop. The evaporite that leaves is counted (net flux through the
    sides), so its area stays within the markers' sampling of the reference; the left wall lets no cover in."""
    from litholab.scenes.kinematics import boundary_conditions, inward_velocities

    scene = tiny(duration=0.25e6)
    scene["kinematics"]["kind"] = "backstop"
    scene["kinematics"].pop("push_above_surface", None)
    scene["transport"]["methods"] = ["markers"]
    spec = kind.parse(scene)
    g = StaggeredGrid(80, 18, 40.0e3, 9.0e3, y0=-6.0e3)
    left, right = inward_velocities(boundary_conditions(g, spec.kinematics), g)
    y = g.y_centres
    assert np.all(left[y > -spec.kinematics["push_depth"]] == 0.0)      # nothing enters behind the wedge
    assert np.all(left[y < -spec.kinematics["push_depth"]] < 0.0)       # the detachment and basement leave
    assert np.all(right[y < 0.0] > 0.0)                                  # the foreland comes in
    files = run_scene(scene, tmp_path, progress=False)
    with xr.open_dataset(next(f for f in files if f.suffix == ".nc")) as ds:
        err = ds["evaporite_area_error"].sel(transport="markers").values
        assert np.all(np.abs(err) < 0.02), err
