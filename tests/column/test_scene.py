"""The column scene runner, the verification registry and the benchmark records."""

import copy

import numpy as np
import pytest
import xarray as xr

from litholab.io import read_marker_snapshot
from litholab.scenes import load_scene
from litholab.scenes.column import build, run


@pytest.fixture
def small_scene():
    scene = copy.deepcopy(load_scene("column"))
    scene["grid"]["nodes"] = 61
    scene["time"] = {"dt_kyr": 100.0, "end_myr": 2.0, "snapshot_every_myr": 0.5}
    return scene


def test_builtin_scene_builds_what_it_names():
    col = build(load_scene("column"))
    assert col.transport == "markers" and col.markers is not None
    assert col.materials.names == ["weak_cover", "basement", "sediment"]
    assert col.exhumation(0.0)[0] * 3.15576e7 * 1e3 == pytest.approx(1.0)  # 1 mm/yr
    assert "heat_production" in col.properties


def test_run_writes_cf_netcdf_markers_and_png(small_scene, tmp_path):
    paths = run(small_scene, tmp_path, progress=False)
    names = sorted(p.name for p in paths)
    assert names == ["column.nc", "column.png", "column_markers.nc"]
    with xr.open_dataset(tmp_path / "column.nc") as ds:
        assert ds["temperature"].dims == ("time", "depth")
        assert ds.sizes["time"] == 5  # 0, 0.5, 1, 1.5, 2 Myr
        np.testing.assert_allclose(ds["time"].values, [0.0, 0.5e6, 1.0e6, 1.5e6, 2.0e6])  # yr
        assert ds["time"].attrs["units"] == "yr"
        for name, var in ds.variables.items():
            assert "units" in var.attrs and "long_name" in var.attrs, name
        assert ds.attrs["Conventions"].startswith("CF")
        assert ds.attrs["scene.exhumation.rate_mm_per_yr"] == 1.0
        # 2 km exhumed: the cover/basement interface moved from 8 km to 6 km
        mat = ds["material"].isel(time=-1).values
        depth = ds["depth"].values
        assert np.all(mat[depth < 5.5e3] == 0) and np.all(mat[depth > 6.5e3] == 1)
    markers = read_marker_snapshot(tmp_path / "column_markers.nc", -1)
    assert markers.sizes["marker"] == 40 * 60
    assert markers["depth"].attrs["units"] == "m"
    assert (tmp_path / "column.png").stat().st_size > 1000


def test_run_without_markers_writes_no_marker_file(small_scene, tmp_path):
    small_scene["transport"]["method"] = "upwind"
    small_scene["output"]["markers"] = False
    paths = run(small_scene, tmp_path, progress=False)
    assert not any("markers" in p.name for p in paths)
    small_scene["output"]["markers"] = True
    with pytest.raises(ValueError, match="markers = true needs \\[transport\\] method = 'markers'"):
        run(small_scene, tmp_path, progress=False)


@pytest.mark.parametrize("section,key", [("thermal", "shceme"), ("grid", "dz"), ("scene", "thermall")])
def test_unknown_scene_keys_refused(small_scene, section, key):
    if section == "scene":
        small_scene[key] = {}
    else:
        small_scene[section][key] = 1
    with pytest.raises(ValueError, match=f"unknown key\\(s\\) \\['{key}'\\]"):
        build(small_scene)


def test_missing_layer_depth_refused(small_scene):
    del small_scene["layers"][0]["bottom_m"]
    with pytest.raises(ValueError, match=r"\[layers\[0\]\] must give 'bottom_m'"):
        build(small_scene)


def test_rate_table_scene(small_scene):
    small_scene["exhumation"] = {"rate_mm_per_yr": [1.0, -1.0], "times_myr": [0.0, 1.0]}
    col = build(small_scene)
    myr = 3.15576e13
    assert col.exhumation(0.5 * myr)[0] == pytest.approx(0.0, abs=1e-25)
    assert col.exhumation(2 * myr)[0] < 0


def test_verification_cases_registered_and_shared_format():
    from litholab.verify import available_cases
    from litholab.verify.column import interface_diffusion_case

    assert set(available_cases()["column"]) == {
        "steady_geotherm", "transient_exhumation", "interface_diffusion", "two_material_column"}
    records = interface_diffusion_case(True)
    keys = {"case", "group", "method", "resolution", "metric", "value", "reference", "error", "order", "wall_s",
            "extra"}
    for r in records:
        d = r.to_json()
        assert set(d) == keys and d["group"] == "column" and d["wall_s"] > 0
        assert "interface_width_cells" in d["extra"]
        if d["method"].startswith("markers"):
            assert d["extra"]["interface_width_cells"] <= 1.0
        if d["method"].startswith("upwind") and d["resolution"] == 101:
            assert d["extra"]["interface_width_cells"] >= 3.0


def test_tridiagonal_benchmark_solvers_agree():
    from litholab.bench.column import tridiagonal_bench

    records = tridiagonal_bench(True)
    assert {r.unit for r in records} == {"ms", "ratio"}
    assert all(r.extra["max_abs_difference"] < 1e-10 for r in records)


def test_an_implausible_exhumation_rate_needs_allow_extreme(small_scene):
    """rate_mm_per_yr = 1000 (1 m/yr) ran with warnings only: refused beyond 100 mm/yr."""
    small_scene["exhumation"] = {"rate_mm_per_yr": 1000.0}
    with pytest.raises(ValueError, match=r"\[exhumation\] rate_mm_per_yr \(in m/yr\) = 1 m/yr is outside the "
                                         r"plausible range \[-0.1, 0.1\] m/yr"):
        build(small_scene)
    small_scene["exhumation"]["allow_extreme"] = True
    build(small_scene)
