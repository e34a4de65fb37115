"""Scene kinds in the registry, run through ``run_scene`` and the CLI; the CLI's thread default."""

import json
import os
import subprocess
import sys

import pytest

from litholab.cli import main
from litholab.registry import names, register, unregister
from litholab.scenes import run_scene
from litholab.scenes.kinds import ModuleKind


class EchoRunner:
    """A scene kind defined outside litholab: writes the scene it got as JSON."""

    def __init__(self):
        self.calls = []

    def run(self, scene, out_dir, *, progress):
        self.calls.append(progress)
        path = out_dir / f"{scene['name']}.json"
        path.write_text(json.dumps(scene))
        return [path]


@pytest.fixture
def echo_kind():
    runner = EchoRunner()
    register("scene_kind", "test-echo", runner, description="a test member")
    yield runner
    unregister("scene_kind", "test-echo")


def test_builtin_kinds_are_registered():
    assert {"column", "landscape", "section"} <= set(names("scene_kind"))


def test_a_kind_registered_from_a_user_module_runs_through_run_scene(tmp_path, echo_kind):
    scene = {"name": "hello", "model": {"kind": "test-echo"}, "grid": {"n": 3}}
    paths = run_scene(scene, tmp_path / "out", progress=False)
    assert paths == [tmp_path / "out" / "hello.json"]
    assert json.loads(paths[0].read_text()) == scene
    assert echo_kind.calls == [False]


def test_a_plain_function_is_a_runner_and_the_cli_runs_a_user_kind_from_a_file(tmp_path, capsys):
    def run(scene, out_dir, *, progress):
        path = out_dir / "marker.txt"
        path.write_text(scene["model"]["kind"])
        return [path]

    register("scene_kind", "test-function", run, description="a test member")
    try:
        toml = tmp_path / "mine.toml"
        toml.write_text('[model]\nkind = "test-function"\n')
        assert main(["run", str(toml), "--out", str(tmp_path / "o"), "--no-progress"]) == 0
    finally:
        unregister("scene_kind", "test-function")
    assert (tmp_path / "o" / "marker.txt").read_text() == "test-function"
    assert f"wrote {tmp_path / 'o' / 'marker.txt'}" in capsys.readouterr().out


def test_an_unknown_kind_lists_the_registered_kinds(tmp_path, echo_kind, capsys):
    listed = ", ".join(repr(n) for n in names("scene_kind"))
    assert "'test-echo'" in listed and "'landscape'" in listed
    with pytest.raises(ValueError) as err:
        run_scene({"model": {"kind": "nope"}}, tmp_path, progress=False)
    assert str(err.value) == f"scene [model] kind must be one of {listed}, got 'nope'"
    with pytest.raises(ValueError, match=r"scene \[model\] kind must be one of .*, got None"):
        run_scene({"name": "x"}, tmp_path, progress=False)
    toml = tmp_path / "bad.toml"
    toml.write_text('[model]\nkind = "nope"\n')
    assert main(["run", str(toml), "--out", str(tmp_path)]) == 2
    assert f"must be one of {listed}, got 'nope'" in capsys.readouterr().err


def test_a_kind_whose_module_is_missing_fails_only_when_used(tmp_path, capsys):
    register("scene_kind", "test-missing", ModuleKind("test-missing", "litholab.scenes.not_written_yet"),
             description="a test member")
    try:
        assert "test-missing" in names("scene_kind")
        with pytest.raises(ImportError, match="scene kind 'test-missing' runs in module "
                                              "'litholab.scenes.not_written_yet', which cannot be imported"):
            run_scene({"model": {"kind": "test-missing"}}, tmp_path, progress=False)
        toml = tmp_path / "m.toml"
        toml.write_text('[model]\nkind = "test-missing"\n')
        assert main(["run", str(toml), "--out", str(tmp_path)]) == 2
        assert "litholab.scenes.not_written_yet" in capsys.readouterr().err
    finally:
        unregister("scene_kind", "test-missing")


def _omp_after(code, **env):
    clean = {k: v for k, v in os.environ.items() if k != "OMP_NUM_THREADS"}
    clean.update(env)
    out = subprocess.run([sys.executable, "-c", code + "; import os; print(os.environ.get('OMP_NUM_THREADS'))"],
                         env=clean, capture_output=True, text=True, check=True)
    return out.stdout.strip().splitlines()[-1]


def test_the_cli_defaults_omp_threads_to_one_unless_the_user_set_it():
    assert _omp_after("import litholab.cli") == "1"
    assert _omp_after("import litholab.cli", OMP_NUM_THREADS="3") == "3"


def test_the_library_sets_no_environment_variable():
    """Importing the scenes (Landlab included), the I/O and the components leaves OMP_NUM_THREADS unset."""
    assert _omp_after("import litholab.scenes.landscape, litholab.scenes.kinds, litholab.io.landscape") == "None"


# ------------------------------------------------------------------ output ownership and one-line errors
COLUMN = """\
name = "{name}"
[model]
kind = "column"
[grid]
thickness_m = 60.0e3
nodes = 41
[[layers]]
material = "weak_cover"
bottom_m = 8.0e3
[[layers]]
material = "basement"
[exhumation]
rate_mm_per_yr = 1.0
[transport]
method = "markers"
[time]
dt_kyr = 100.0
end_myr = 1.0
snapshot_every_myr = 0.5
[output]
markers = {markers}
plot = {plot}
"""


def _column(tmp_path, name="c", *, markers=True, plot=True, file="c.toml"):
    path = tmp_path / file
    path.write_text(COLUMN.format(name=name, markers=str(markers).lower(), plot=str(plot).lower()))
    return str(path)


def _one_line_error(capsys):
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    assert err.startswith("litholab run: error: ")
    return err


def test_version(capsys):
    from litholab import __version__

    with pytest.raises(SystemExit) as exit_:
        main(["--version"])
    assert exit_.value.code == 0 and capsys.readouterr().out.strip() == f"litholab {__version__}"


def test_a_rerun_refuses_and_overwrite_leaves_no_file_of_the_old_run(tmp_path, capsys):
    import xarray as xr

    out = tmp_path / "out"
    assert main(["run", _column(tmp_path), "--out", str(out), "--no-progress"]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["c.nc", "c.png", "c.run.json", "c_markers.nc"]
    capsys.readouterr()
    lean = _column(tmp_path, markers=False, plot=False, file="lean.toml")
    assert main(["run", lean, "--out", str(out), "--no-progress"]) == 2
    err = _one_line_error(capsys)
    assert f"{out / 'c.nc'} exists (from an earlier run, with 2 more file(s)); pass --overwrite" in err
    assert main(["run", lean, "--out", str(out), "--no-progress", "--overwrite"]) == 0
    assert capsys.readouterr().out.split() == ["wrote", str(out / "c.nc")]
    assert sorted(p.name for p in out.iterdir()) == ["c.nc", "c.run.json"]
    with xr.open_dataset(out / "c.nc") as ds:
        assert ds.sizes["time"] == 3


def test_a_scene_name_with_a_path_is_refused(tmp_path, capsys):
    out = tmp_path / "deep" / "out"
    assert main(["run", _column(tmp_path, name="../x"), "--out", str(out), "--no-progress"]) == 2
    err = _one_line_error(capsys)
    assert "scene name must be a plain file name" in err and "got '../x'" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.toml"]


def test_an_output_folder_that_is_a_file_is_one_line(tmp_path, capsys):
    (tmp_path / "file").write_text("")
    assert main(["run", _column(tmp_path), "--out", str(tmp_path / "file"), "--no-progress"]) == 2
    assert f"output folder {str(tmp_path / 'file')!r} exists and is not a folder" in _one_line_error(capsys)


@pytest.mark.parametrize("command", ["run", "sweep"])
def test_an_empty_output_folder_is_refused_before_any_file_is_written(tmp_path, capsys, monkeypatch, command):
    """--out "" would write into the current folder: argparse refuses it (status 2, one line) and nothing
    is written there."""
    monkeypatch.chdir(tmp_path)
    args = ["run", _column(tmp_path), "--out", "", "--no-progress"] if command == "run" else \
        ["sweep", _column(tmp_path), "--out", "  "]
    with pytest.raises(SystemExit) as exit_:
        main(args)
    assert exit_.value.code == 2
    assert "--out must name a folder, got " in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.toml"]


def test_a_bad_scene_is_one_line_naming_the_key(tmp_path, capsys):
    toml = tmp_path / "bad.toml"
    toml.write_text(open(_column(tmp_path)).read().replace("nodes = 41", "nodez = 41"))
    assert main(["run", str(toml), "--out", str(tmp_path / "o"), "--no-progress"]) == 2
    assert "nodez" in _one_line_error(capsys)
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("error, line", [
    (PermissionError(13, "Permission denied", "o/x.nc"), "o/x.nc: Permission denied"),
    (FileExistsError(17, "File exists", "o/x.nc"), "o/x.nc: File exists"),
    (NotADirectoryError(20, "Not a directory", "o/file/x.nc"), "o/file/x.nc: Not a directory"),
    (KeyError("scene [grid] must give 'nodes'"), "scene [grid] must give 'nodes'"),
    (TypeError("scene [grid] nodes must be an integer, got '4'"), "scene [grid] nodes must be an integer, got '4'"),
])
def test_user_errors_are_one_line_with_status_2_and_a_traceback_only_with_debug(tmp_path, capsys, error, line):
    def run(scene, out_dir, *, progress):
        raise error

    register("scene_kind", "test-raise", run, description="a test member")
    try:
        toml = tmp_path / "r.toml"
        toml.write_text('[model]\nkind = "test-raise"\n')
        assert main(["run", str(toml), "--out", str(tmp_path / "o")]) == 2
        assert _one_line_error(capsys) == f"litholab run: error: {line}"
        with pytest.raises(type(error)):
            main(["--debug", "run", str(toml), "--out", str(tmp_path / "o")])
        with pytest.raises(type(error)):
            main(["run", str(toml), "--out", str(tmp_path / "o"), "--debug"])
    finally:
        unregister("scene_kind", "test-raise")


def test_a_full_disk_is_one_line_naming_the_file(tmp_path):
    """A file size limit makes writing fail as on a full disk: the NetCDF library ("NetCDF: HDF error") or
    the checkpoint ("File too large"), whichever reaches the limit first."""
    code = ("import resource, signal, sys\n"
            "signal.signal(signal.SIGXFSZ, signal.SIG_IGN)\n"
            "resource.setrlimit(resource.RLIMIT_FSIZE, (40_000, 40_000))\n"
            "from litholab.cli import main\n"
            "sys.exit(main(sys.argv[1:]))\n")
    out = tmp_path / "out"
    proc = subprocess.run([sys.executable, "-c", code, "run", _column(tmp_path), "--out", str(out), "--no-progress"],
                          capture_output=True, text=True, env={**os.environ, "OMP_NUM_THREADS": "1"})
    assert proc.returncode == 2, proc.stderr
    line, = proc.stderr.strip().splitlines()
    assert line.startswith(f"litholab run: error: {out}/c")
    assert "NetCDF: HDF error" in line or "File too large" in line, line
    assert not (out / "c.nc").exists() and not (out / "c.lock").exists()
