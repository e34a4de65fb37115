"""CF-style NetCDF writers (attributes, appending, a killed run stays readable) and run-output ownership."""

import json
import os
import socket
import subprocess
import sys
import textwrap

import numpy as np
import pytest
import xarray as xr

from litholab.io import MarkerWriter, SnapshotWriter, read_marker_snapshot, scene_attrs
from litholab.io.netcdf import marker_snapshot_files
from litholab.io.output import OutputExists, OutputLocked, RunOutput, check_run_name


def _snapshot(T):
    depth = xr.DataArray(np.linspace(0, 1000.0, T.size), dims="depth",
                         attrs={"units": "m", "long_name": "depth below surface", "positive": "down"})
    return xr.Dataset(
        {"temperature": ("depth", T, {"units": "degC", "long_name": "temperature"}),
         "material": ("depth", np.zeros(T.size, np.int32), {"units": "1", "long_name": "material id"})},
        coords={"depth": depth},
    )


def test_snapshots_append_along_time_with_cf_attributes(tmp_path):
    path = tmp_path / "col.nc"
    scene = {"model": {"kind": "column"}, "thermal": {"scheme": "implicit", "substep": True}}
    with SnapshotWriter(path, scene_attrs(scene)) as w:
        for i in range(3):
            w.append(10.0 * i, _snapshot(np.full(5, float(i))))
    ds = xr.open_dataset(path)
    assert ds.attrs["Conventions"].startswith("CF-")
    assert ds.attrs["scene.thermal.scheme"] == "implicit"
    assert ds.attrs["scene.thermal.substep"] == 1
    np.testing.assert_array_equal(ds["time"].values, [0.0, 10.0, 20.0])
    np.testing.assert_array_equal(ds["temperature"].values[:, 0], [0.0, 1.0, 2.0])
    for name in list(ds.data_vars) + list(ds.coords):
        assert "units" in ds[name].attrs and "long_name" in ds[name].attrs, name


def test_variable_without_units_is_refused(tmp_path):
    snap = _snapshot(np.zeros(3))
    del snap["temperature"].attrs["units"]
    with pytest.raises(ValueError, match="'temperature' must carry attributes \\['units'\\]"):
        SnapshotWriter(tmp_path / "x.nc").append(0.0, snap)


def test_killed_run_keeps_every_snapshot_it_wrote(tmp_path):
    path = tmp_path / "killed.nc"
    mpath = tmp_path / "killed_markers.nc"
    code = textwrap.dedent(f"""
        import os, numpy as np, xarray as xr
        from litholab.io import SnapshotWriter, MarkerWriter
        depth = xr.DataArray(np.arange(4.0), dims="depth", attrs={{"units": "m", "long_name": "depth"}})
        w = SnapshotWriter({str(path)!r})
        m = MarkerWriter({str(mpath)!r}, {{"z": {{"units": "m", "long_name": "marker depth"}}}})
        for i in range(3):
            w.append(i, xr.Dataset({{"T": ("depth", np.full(4, i * 1.0), {{"units": "K", "long_name": "T"}})}},
                                   coords={{"depth": depth}}))
            m.append(i, {{"z": np.arange(5 + i, dtype=float)}})
        os._exit(9)   # die without closing either file
    """)
    proc = subprocess.run([sys.executable, "-c", code])
    assert proc.returncode == 9
    ds = xr.open_dataset(path)
    assert ds.sizes["time"] == 3
    np.testing.assert_array_equal(ds["T"].values[:, 0], [0.0, 1.0, 2.0])
    # the marker writer never gathered its snapshots: one complete file each, read through the file's name
    assert not mpath.exists()
    files = marker_snapshot_files(mpath)
    assert [f.name for f in files] == ["000000.nc", "000001.nc", "000002.nc"]
    for i, f in enumerate(files):
        with xr.open_dataset(f) as one:
            np.testing.assert_array_equal(one["z"].values, np.arange(5.0 + i))
    last = read_marker_snapshot(mpath, -1)
    np.testing.assert_array_equal(last["z"].values, np.arange(7.0))
    assert last.attrs["time"] == 2.0
    np.testing.assert_array_equal(read_marker_snapshot(files[0].parent, 0)["z"].values, np.arange(5.0))


def test_marker_writer_gathers_on_close_and_keeps_the_snapshots_after_an_error(tmp_path):
    meta = {"x": {"units": "m", "long_name": "x"}, "alive": {"units": "1", "long_name": "flag"}}
    path = tmp_path / "m.nc"
    with MarkerWriter(path, meta, time_units="Myr") as w:
        for i in range(3):
            w.append(0.5 * i, {"x": np.arange(i + 1.0), "alive": np.ones(i + 1, bool)})
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.nc"]  # the snapshot folder is gone
    with xr.open_dataset(path) as ds:
        np.testing.assert_array_equal(ds["row_size"].values, [1, 2, 3])
        np.testing.assert_array_equal(ds["time"].values, [0.0, 0.5, 1.0])
        assert ds["time"].attrs["units"] == "Myr" and ds["row_size"].attrs["sample_dimension"] == "obs"
        assert ds["alive"].dtype == np.int8
    np.testing.assert_array_equal(read_marker_snapshot(path, 1)["x"].values, [0.0, 1.0])

    broken = tmp_path / "b.nc"
    with pytest.raises(RuntimeError, match="model diverged"):
        with MarkerWriter(broken, meta) as w:
            w.append(0.0, {"x": np.zeros(2), "alive": np.ones(2, bool)})
            raise RuntimeError("model diverged")
    assert not broken.exists() and len(marker_snapshot_files(broken)) == 1
    with pytest.raises(FileNotFoundError, match="does not exist, nor does its snapshot folder"):
        read_marker_snapshot(tmp_path / "none.nc")


def test_a_grid_file_gets_its_name_only_with_its_first_snapshot(tmp_path):
    path = tmp_path / "g.nc"
    w = SnapshotWriter(path)
    with pytest.raises(ValueError, match="must carry attributes"):
        w.append(0.0, xr.Dataset({"T": ("depth", np.zeros(2))}))
    w.close()
    assert list(tmp_path.iterdir()) == []
    with SnapshotWriter(path) as w:
        w.append(0.0, _snapshot(np.zeros(3)))
        assert path.exists() and not (tmp_path / ".g.nc.new").exists()


def test_marker_snapshots_are_ragged_and_checked(tmp_path):
    path = tmp_path / "m.nc"
    meta = {"x": {"units": "m", "long_name": "x"}, "material": {"units": "1", "long_name": "material id"}}
    with MarkerWriter(path, meta) as w:
        w.append(0.0, {"x": np.array([1.0, 2.0]), "material": np.array([0, 1], np.int32)})
        w.append(5.0, {"x": np.array([3.0, 4.0, 5.0]), "material": np.array([1, 1, 0], np.int32)})
        with pytest.raises(ValueError, match="must give \\['material'\\]"):
            w.append(6.0, {"x": np.array([1.0])})
    first = read_marker_snapshot(path, 0)
    np.testing.assert_array_equal(first["x"].values, [1.0, 2.0])
    np.testing.assert_array_equal(read_marker_snapshot(path, 1)["material"].values, [1, 1, 0])


def test_builders_are_exported_lazily_and_unambiguously():
    import litholab.io as io
    from litholab.io import conventions, landscape

    assert io.landscape_snapshot is landscape.landscape_snapshot and io.raster_coords is conventions.raster_coords
    builders = io._builders()
    assert "landscape_snapshot" in builders and "landscape_snapshot" in dir(io)
    with pytest.raises(AttributeError, match="has no attribute 'no_such_builder'"):
        _ = io.no_such_builder
    ambiguous = sorted(name for name, modules in builders.items() if len(modules) > 1)
    for name in ambiguous:
        with pytest.raises(AttributeError, match=f"litholab.io.{name} is ambiguous"):
            getattr(io, name)


def test_import_of_litholab_io_loads_neither_landlab_nor_the_builders():
    code = "import sys, litholab.io; print('landlab' in sys.modules, 'litholab.io.landscape' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]


# ------------------------------------------------------------------ run-output ownership
def _run(folder, name, files, *, overwrite=False):
    """A run writing ``{filename: text}``; returns the committed paths."""
    with RunOutput(folder, name, overwrite=overwrite) as out:
        for filename, text in files.items():
            out.file(filename).write_text(text)
        return out.commit()


def test_a_run_writes_under_temporary_names_and_renames_on_commit(tmp_path):
    with RunOutput(tmp_path, "a") as out:
        tmp = out.file("a.nc")
        assert tmp == tmp_path / "a.part.nc" and out.file("a_map.png") == tmp_path / "a_map.part.png"
        tmp.write_text("grid")
        (tmp_path / "a_map.part.png").write_text("png")
        assert (tmp_path / "a.lock").exists() and not (tmp_path / "a.nc").exists()
        lock = json.loads((tmp_path / "a.lock").read_text())
        assert lock["pid"] == os.getpid() and lock["host"] == socket.gethostname()
        manifest = json.loads((tmp_path / "a.run.json").read_text())
        assert manifest["status"] == "running" and manifest["partial"] == ["a.part.nc", "a_map.part.png"]
        assert out.commit() == [tmp_path / "a.nc", tmp_path / "a_map.png"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.nc", "a.run.json", "a_map.png"]
    manifest = json.loads((tmp_path / "a.run.json").read_text())
    assert manifest["status"] == "complete" and manifest["files"] == ["a.nc", "a_map.png"]


def test_a_rerun_refuses_and_overwrite_replaces_every_file_of_the_old_run(tmp_path):
    _run(tmp_path, "a", {"a.nc": "old", "a_markers.nc": "old", "a_map.png": "old"})
    _run(tmp_path, "b", {"b.nc": "other run"})
    with pytest.raises(OutputExists, match=r"a\.nc exists \(from an earlier run, with 2 more file\(s\)\); pass "
                                           r"--overwrite"):
        _run(tmp_path, "a", {"a.nc": "new"})
    with pytest.raises(OutputExists):
        RunOutput(tmp_path, "a").check()
    assert (tmp_path / "a.nc").read_text() == "old" and not (tmp_path / "a.lock").exists()
    # a failing overwrite leaves the old run untouched
    with pytest.raises(RuntimeError, match="diverged"):
        with RunOutput(tmp_path, "a", overwrite=True) as out:
            out.file("a.nc").write_text("half")
            raise RuntimeError("diverged")
    assert (tmp_path / "a.nc").read_text() == "old" and (tmp_path / "a_map.png").exists()
    manifest = json.loads((tmp_path / "a.run.json").read_text())
    assert manifest["status"] == "failed" and "RuntimeError: diverged" in manifest["error"]
    assert manifest["partial"] == ["a.part.nc"] and sorted(manifest["files"]) == ["a.nc", "a_map.png",
                                                                                  "a_markers.nc"]
    with pytest.raises(OutputExists):  # the old run's files are still known after the failed attempt
        _run(tmp_path, "a", {"a.nc": "new"})
    _run(tmp_path, "a", {"a.nc": "new"}, overwrite=True)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.nc", "a.run.json", "b.nc", "b.run.json"]
    assert (tmp_path / "a.nc").read_text() == "new" and (tmp_path / "b.nc").read_text() == "other run"


def test_an_interrupted_run_is_refused_until_overwrite(tmp_path):
    with pytest.raises(KeyboardInterrupt):
        with RunOutput(tmp_path, "a") as out:
            out.file("a.nc").write_text("partial")
            raise KeyboardInterrupt
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.part.nc", "a.run.json"]
    with pytest.raises(OutputExists, match=r"a\.part\.nc is left from an interrupted run \(status failed"):
        _run(tmp_path, "a", {"a.nc": "new"})
    _run(tmp_path, "a", {"a.nc": "new"}, overwrite=True)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.nc", "a.run.json"]


def test_a_file_that_an_earlier_run_did_not_list_is_not_replaced_silently(tmp_path):
    (tmp_path / "a_map.png").write_text("someone's figure")
    with pytest.raises(OutputExists, match=r"a_map\.png exists \(not written by an earlier run of 'a'\)"):
        _run(tmp_path, "a", {"a.nc": "x", "a_map.png": "y"})
    (tmp_path / "a.nc").write_text("made by an older litholab, without a manifest")
    with pytest.raises(OutputExists, match=r"a\.nc exists \(from an earlier run\)"):
        _run(tmp_path, "a", {"a.nc": "x"})


def test_a_live_lock_refuses_at_once_and_a_stale_lock_is_taken_over(tmp_path):
    sleeper = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(30)"])
    try:
        info = {"pid": sleeper.pid, "host": socket.gethostname(), "started": "2024-01-01T00:00:00+00:00",
                "command": "litholab run a"}
        (tmp_path / "a.lock").write_text(json.dumps(info))
        with pytest.raises(OutputLocked) as err:
            RunOutput(tmp_path, "a").check()
        message = str(err.value)
        assert message == (f"{tmp_path / 'a.nc'} is being written by another run (pid {sleeper.pid} on host "
                           f"{socket.gethostname()}, started 2024-01-01T00:00:00+00:00: litholab run a); "
                           f"lock {tmp_path / 'a.lock'}")
        with pytest.raises(OutputLocked, match=f"pid {sleeper.pid}"):
            _run(tmp_path, "a", {"a.nc": "x"})
        assert sorted(p.name for p in tmp_path.iterdir()) == ["a.lock"]
    finally:
        sleeper.kill()
        sleeper.wait()
    RunOutput(tmp_path, "a").check()  # the holder is gone: its lock is stale
    assert _run(tmp_path, "a", {"a.nc": "x"}) == [tmp_path / "a.nc"]
    assert not (tmp_path / "a.lock").exists()
    (tmp_path / "b.lock").write_text(json.dumps({**info, "host": "elsewhere"}))
    with pytest.raises(OutputLocked, match="on host elsewhere.*remove the lock if that run is gone"):
        _run(tmp_path, "b", {"b.nc": "x"})


def test_a_lock_is_reentrant_within_a_process_and_keeps_the_holders_overwrite(tmp_path):
    _run(tmp_path, "a", {"a.nc": "old", "a.png": "old"})
    with RunOutput(tmp_path, "a", overwrite=True):
        with RunOutput(tmp_path, "a") as inner:  # a scene runner joining the command's lock
            inner.file("a.nc").write_text("new")
            inner.commit()
        assert (tmp_path / "a.lock").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.nc", "a.run.json"]


@pytest.mark.parametrize("name", ["../x", "a/b", "/abs", ".hidden", "..", "", "a\\b", 3])
def test_a_run_name_cannot_leave_the_output_folder(tmp_path, name):
    with pytest.raises(ValueError, match="scene name must be a plain file name .* so that outputs stay inside "
                                         "the output folder; got"):
        RunOutput(tmp_path / "out", name)
    assert not (tmp_path / "out").exists() and check_run_name("x-1.v2") == "x-1.v2"


def test_an_output_folder_that_is_a_file_is_refused(tmp_path):
    (tmp_path / "f").write_text("")
    with pytest.raises(NotADirectoryError, match="exists and is not a folder"):
        RunOutput(tmp_path / "f", "a").check()
    with pytest.raises(NotADirectoryError, match="exists and is not a folder"):
        _run(tmp_path / "f", "a", {})
