"""The restart file: explicit NetCDF state that opens with xarray, survives a patch release and runs no code.

A section run and a fold-and-thrust-belt run are interrupted after a snapshot
and resumed from their ``<name>.restart.nc``; with a fresh Stokes
factorisation at each solve the resumed files equal the uninterrupted run's
bit for bit (the fold-and-thrust belt's ``wall_time`` aside). The file itself
is read with xarray, refused when damaged or of a newer format, and accepted by
the next patch release of litholab.
"""

import copy
import json

import netCDF4
import numpy as np
import pytest
import xarray as xr

from litholab import persist
from litholab.io import restart
from litholab.scenes import load_scene, run_scene

from .test_resume import _variables, assert_bit_for_bit, fresh_factorisations, run_interrupted_and_resume


@pytest.fixture(scope="module")
def kept(tmp_path_factory, tiny_section_scene):
    """A finished tiny section run that kept its restart file."""
    out = tmp_path_factory.mktemp("kept")
    run_scene(tiny_section_scene(steps=2, png=False), out, progress=False, keep_checkpoint=True)
    return out / "section.restart.nc"


def test_a_restart_file_opens_with_xarray_and_holds_the_state_by_name(kept):
    with xr.open_dataset(kept) as root:
        assert root.attrs["litholab_restart_format"] == restart.FORMAT_VERSION
        assert root.attrs["kind"] == "section" and root.attrs["step"] == 2
        assert json.loads(root.attrs["scene"])["model"]["kind"] == "section"
    with xr.open_dataset(kept, group="section/_section/model/markers") as markers:
        assert {"x", "y", "material", "ids", "next_id"} <= set(markers.variables)
        assert markers["x"].size == markers["ids"].size == markers["material"].size
        assert int(markers["next_id"]) > int(markers["ids"].max())
    with xr.open_dataset(kept, group="section/_section/model/markers/properties") as props:
        assert {"temperature", "deposition_time"} <= set(props.variables)
    with xr.open_dataset(kept, group="grid/node") as node:
        assert "topographic__elevation" in node and "apatite_he__age" in node
    with xr.open_dataset(kept, group="section/_section/model/population/rng") as rng:
        assert json.loads(rng.attrs["str_bit_generator_state"])["bit_generator"] == "PCG64"


def test_the_file_holds_no_code_and_reads_back_what_was_captured(kept):
    raw = kept.read_bytes()
    assert b"pickle" not in raw and b"marshal" not in raw

    def kinds(group):      # every variable is numbers or text: nothing opaque that a reader would have to run
        yield from ((name, v.dtype) for name, v in group.variables.items())
        for sub in group.groups.values():
            yield from kinds(sub)
    with netCDF4.Dataset(kept) as nc:
        found = list(kinds(nc))
    assert found and all(dtype is str or np.dtype(dtype).kind in "biuf" for _, dtype in found), found
    ckpt = restart.read_checkpoint(kept)
    state = ckpt.state["section"]["_section"]["model"]
    assert state["state"]["time"] > 0 and isinstance(state["state"]["previous_dt"], float)
    assert state["surface"]["_pending"] is False and state["surface"]["budget"]["eroded"] > 0
    assert ckpt.state["section"]["_ages"]["history"]["times"].size == 3      # records at 0, 20 and 40 kyr


def test_the_next_patch_release_resumes_and_a_newer_format_is_refused(kept, tmp_path, monkeypatch):
    monkeypatch.setattr(restart, "__version__", "0.1.99")       # the next patch release of the writer's 0.1.0
    ckpt = restart.read_checkpoint(kept)
    assert ckpt.header["litholab"] != "0.1.99" and ckpt.step == 2
    newer = tmp_path / "newer.restart.nc"
    newer.write_bytes(kept.read_bytes())
    with netCDF4.Dataset(newer, "a") as nc:
        nc.litholab_restart_format = restart.FORMAT_VERSION + 1
    with pytest.raises(restart.CheckpointError, match="has format version 2, newer than this litholab"):
        restart.read_checkpoint(newer)
    truncated = tmp_path / "truncated.restart.nc"
    truncated.write_bytes(kept.read_bytes()[:1000])
    with pytest.raises(restart.CheckpointError, match="is truncated or damaged"):
        restart.read_checkpoint(truncated)
    plain = tmp_path / "plain.nc"
    xr.Dataset({"a": ("x", [1.0])}).to_netcdf(plain)
    with pytest.raises(restart.CheckpointError, match="is not a litholab restart file"):
        restart.read_checkpoint(plain)


def test_a_section_run_resumes_under_the_next_patch_release(monkeypatch, tmp_path, tiny_section_scene):
    fresh_factorisations(monkeypatch)
    ref, out = tmp_path / "ref", tmp_path / "out"
    scene = tiny_section_scene(steps=4, png=False)
    run_scene(scene, ref, progress=False)
    from .test_resume import Interrupt, interrupted

    undo = interrupted(monkeypatch, 2)
    with pytest.raises(Interrupt):
        run_scene(scene, out, progress=False)
    undo()
    monkeypatch.setattr(restart, "__version__", "0.1.99")
    run_scene(scene, out, progress=False, resume=True)
    assert_bit_for_bit(ref / "section.nc", out / "section.nc")


def test_a_fold_thrust_belt_run_resumes_bit_for_bit_with_fresh_factorisations(monkeypatch, tmp_path):
    fresh_factorisations(monkeypatch)
    scene = copy.deepcopy(load_scene("fold_thrust_belt"))
    scene["grid"].update(width=30.0e3)
    scene["section"].update(depth=6.0e3, air_thickness=3.0e3, rows=12, markers_per_cell=9,
                            layers=[["carbonate", 1.0e3], ["sandstone", 2.0e3], ["evaporite", 3.0e3], ["basement"]])
    del scene["kinematics"]["push_depth"]
    scene["time"].update(dt=25.0e3, duration=100.0e3, output_interval=25.0e3)
    scene["output"]["png"] = False
    ref, out = run_interrupted_and_resume(monkeypatch, scene, tmp_path, 3)
    a, b = _variables(ref / "fold_thrust_belt.nc"), _variables(out / "fold_thrust_belt.nc")
    assert list(a) == list(b)
    for name in a:
        if a[name].dtype == object:                 # the transport coordinate's strings
            assert a[name].tolist() == b[name].tolist(), name
        elif name != "wall_time":
            assert a[name].tobytes() == b[name].tobytes(), name


def test_capture_and_restore_keep_arrays_in_place_and_generators_exact():
    rng = np.random.default_rng(3)

    class Thing:
        restart_fields = ("values", "rng", "table", "nothing")

        def __init__(self):
            self.values, self.rng, self.table, self.nothing = np.zeros(3), np.random.default_rng(0), {}, None

    a = Thing()
    a.values[:] = 2.0
    a.rng = rng
    a.table = {"budget": 1.5, "ids": np.arange(4)}
    state = persist.capture(a)
    expected = rng.random(3)
    b = Thing()
    view = b.values
    persist.restore(b, state)
    assert b.values is view and view.tolist() == [2.0, 2.0, 2.0]
    np.testing.assert_array_equal(b.rng.random(3), expected)
    assert b.table["budget"] == 1.5 and b.table["ids"].tolist() == [0, 1, 2, 3] and b.nothing is None
    with pytest.raises(TypeError, match="names no restart state"):
        persist.capture(object())
