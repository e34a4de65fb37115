"""Verification report: orders, table, JSON in the shared format, plots; CLI wiring."""

import json

import numpy as np
import pytest

from litholab import verify
from litholab.cli import main
from litholab.verify.report import RECORD_KEYS, Record, fill_orders, format_table, plot_error_vs_time, write_json


def _series(order=2.0):
    recs = []
    for n in (11, 21, 41):
        h = 1.0 / (n - 1)
        recs.append(Record("c", "g", "m", n, "max_abs", None, None, 3.0 * h**order, 0.01 * n))
    return recs


def test_observed_orders_recover_the_order_of_a_synthetic_series():
    recs = fill_orders(_series(2.0))
    assert recs[0].order is None
    assert recs[1].order == pytest.approx(2.0) and recs[2].order == pytest.approx(2.0)


def test_json_has_exactly_the_shared_keys_and_table_shows_error_and_time(tmp_path):
    recs = fill_orders(_series(1.0))
    recs[0].extra = {"interface_width_cells": np.float64(1.5), "stable": np.bool_(True)}
    out = json.loads(write_json(recs, tmp_path / "v.json").read_text())
    assert [tuple(r) for r in out] == [RECORD_KEYS] * 3
    assert out[0]["extra"] == {"interface_width_cells": 1.5, "stable": True}
    table = format_table(recs)
    assert "error" in table and "wall_s" in table and "0.41" in table


def test_plot_writes_one_png_per_case(tmp_path):
    paths = plot_error_vs_time(_series(), tmp_path)
    assert [p.name for p in paths] == ["c.png"] and paths[0].stat().st_size > 1000


def test_unknown_case_is_refused_with_the_known_names(capsys):
    with pytest.raises(ValueError, match="unknown verification group or case 'nope'"):
        verify.select(["nope"])
    assert main(["verify", "nope"]) == 2
    assert "unknown verification group or case" in capsys.readouterr().err


def test_cli_lists_builtin_scenes_and_refuses_an_unknown_one(capsys):
    from litholab.scenes import builtin_scenes

    assert main(["scenes"]) == 0
    out = capsys.readouterr().out
    assert all(name in out for name in builtin_scenes())
    assert main(["run", "no_such_scene"]) == 2
    assert "neither a built-in scene" in capsys.readouterr().err
