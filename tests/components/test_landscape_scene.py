"""The landscape scene runner: NetCDF layout, CF attributes, PNG maps, composition, bad scenes."""

import copy

import numpy as np
import pytest
import xarray as xr

from litholab.scenes import landscape, load_scene


def small_scene(**changes):
    scene = copy.deepcopy(load_scene("landscape"))
    scene["grid"].update(shape=[8, 10], spacing=1000.0)
    scene["time"].update(dt=5000.0, duration=50000.0, output_interval=25000.0)
    scene["lithosphere"].update(number_of_levels=11, column_depth=10000.0, temperature_depth=2000.0)
    for section, values in changes.items():
        if values is None:
            scene.pop(section)
        else:
            scene.setdefault(section, {}).update(values)
    return scene


def test_landscape_scene_names_its_processes_and_the_default_is_the_coupled_section():
    scene = load_scene("landscape")
    assert scene["model"]["kind"] == "landscape"
    assert {"flow", "fluvial", "hillslope", "lithosphere", "uplift"} <= set(scene)
    default = load_scene("default")
    assert default["model"]["kind"] == "section"
    assert {"flow", "fluvial", "hillslope", "section", "kinematics", "thermal"} <= set(default)


def test_run_writes_cf_netcdf_on_time_y_x_depth_and_png_maps(tmp_path):
    scene = small_scene()
    paths = landscape.run(scene, tmp_path, progress=False)
    names = sorted(p.name for p in paths)
    assert names == ["landscape.nc", "landscape_ages.png", "landscape_exhumation.png", "landscape_rock_type.png",
                     "landscape_topography.png"]
    with xr.open_dataset(tmp_path / "landscape.nc") as ds:
        assert ds["topographic__elevation"].dims == ("time", "y", "x")
        assert ds["rock_type__id"].dims == ("time", "y", "x")
        assert ds["column_temperature"].dims == ("time", "y", "x", "depth")
        assert ds.sizes == {"time": 3, "y": 8, "x": 10, "depth": 11}
        np.testing.assert_allclose(ds["time"], [0.0, 25000.0, 50000.0])
        np.testing.assert_allclose(ds["x"], np.arange(10) * 1000.0)
        for name in list(ds.data_vars) + list(ds.coords):
            assert "units" in ds[name].attrs and "long_name" in ds[name].attrs, name
        assert ds["topographic__elevation"].attrs["units"] == "m"
        assert ds["column_temperature"].attrs["units"] == "degC"
        assert ds.attrs["scene.model.kind"] == "landscape"
        assert ds["rock_type__id"].attrs["flag_meanings"] == "weak_cover basement sediment"
        np.testing.assert_array_equal(ds["rock_type__id"].attrs["flag_values"], [0, 1, 2])
        assert ds.attrs["material_1"].startswith("basement: density=2700")
        # columns only under core nodes: the frame is NaN, the interior a geotherm from 0 degC up
        temp = ds["column_temperature"].isel(time=-1).values
        assert np.all(np.isnan(temp[0])) and np.all(np.isfinite(temp[1:-1, 1:-1]))
        assert np.allclose(temp[1:-1, 1:-1, 0], 0.0) and np.all(np.diff(temp[1:-1, 1:-1], axis=-1) > 0)
        # the exhumation balances uplift and surface change in the file too
        exh = ds["rock__cumulative_exhumation"].isel(time=-1).values[1:-1, 1:-1]
        assert np.all(np.isfinite(exh)) and exh.max() > 0.0
        # the scene's [thermochron] systems: age maps in Myr, set from the start by the spin-up
        for name in ("apatite_he__age", "zircon_he__age"):
            assert ds[name].dims == ("time", "y", "x") and ds[name].attrs["units"] == "Myr"
            assert "age" in ds[name].attrs["long_name"]
            age = ds[name].values
            assert np.all(np.isnan(age[:, 0])) and np.all(np.isfinite(age[:, 1:-1, 1:-1]))
        assert "muscovite_ar__age" not in ds
        # faster uplift on the right (tilted block): younger apatite ages there
        ahe = ds["apatite_he__age"].isel(time=-1).values[1:-1, 1:-1]
        assert ahe[:, -1].mean() < ahe[:, 0].mean()


def test_what_the_scene_does_not_name_is_not_built_or_written(tmp_path):
    scene = small_scene(hillslope=None, thermochron=None, output={"column_temperature": False, "png": False,
                                                 "maps": ["topographic__elevation", "rock_type__id"]})
    paths = landscape.run(scene, tmp_path, progress=False)
    assert [p.name for p in paths] == ["landscape.nc"]
    with xr.open_dataset(paths[0]) as ds:
        assert set(ds.data_vars) == {"topographic__elevation", "rock_type__id"}
        assert "depth" not in ds.dims
    grid = landscape.build_grid(scene["grid"])
    steps, _ = landscape.build_processes(grid, landscape.validate(scene))
    assert [name for name, _ in steps] == ["flow", "fluvial", "lithosphere"]


def test_thermochron_section_is_validated_and_optional(tmp_path):
    with pytest.raises(ValueError, match=r"scene \[thermochron\] systems must be one of .* got 'apatite'"):
        landscape.run(small_scene(thermochron={"systems": ["apatite"]}), tmp_path, progress=False)
    with pytest.raises(ValueError, match=r"scene section \[thermochron\] has unknown key\(s\) \['system'\]"):
        landscape.run(small_scene(thermochron={"system": ["ahe"]}), tmp_path, progress=False)
    with pytest.raises(ValueError, match=r"\[thermochron\] interval must be a number > 0"):
        landscape.run(small_scene(thermochron={"interval": -5.0}), tmp_path, progress=False)
    paths = landscape.run(small_scene(thermochron=None, output={"png": False}), tmp_path, progress=False)
    with xr.open_dataset(paths[0]) as ds:
        assert not [v for v in ds.data_vars if v.endswith("__age")]


def test_tilted_uplift_grows_with_x():
    scene = small_scene()
    grid = landscape.build_grid(scene["grid"])
    rate = landscape.uplift_rate(grid, {"kind": "tilted", "rate": 2e-3, "rate_min": 1e-3})
    assert rate[grid.x_of_node == 0].min() == pytest.approx(1e-3)
    assert rate[grid.x_of_node == grid.x_of_node.max()].max() == pytest.approx(2e-3)


@pytest.mark.parametrize("changes, match", [
    ({"lithosphere": {"colum_depth": 1.0}}, r"\[lithosphere\] has unknown key\(s\) \['colum_depth'\]"),
    ({"uplift": {"kind": "dome"}}, r"\[uplift\] kind must be one of 'block', 'tilted', got 'dome'"),
    ({"time": {"dt": -1.0}}, r"\[time\] dt must be (a number )?> 0 yr"),
    ({"grid": {"shape": [2, 10]}}, r"\[grid\] shape must be \[rows, columns\]"),
    ({"lithosphere": None}, r"must have a \[lithosphere\] section"),
    ({"flow": None}, r"\[fluvial\] needs a \[flow\] section"),
    ({"output": {"maps": ["soil__depth"]}}, r"names node field 'soil__depth'"),
    ({"lithosphere": {"thermal_scheme": "magic"}}, r"thermal_scheme must be one of"),
])
def test_bad_scenes_raise_clear_errors(tmp_path, changes, match):
    with pytest.raises(ValueError, match=match):
        landscape.run(small_scene(**changes), tmp_path, progress=False)
