"""The ``deposition_age`` case: sediment deposited at a constant rate keeps the time it was deposited."""

import pytest

from litholab.verify import section_strata


def test_every_sediment_marker_is_dated_within_one_step_of_the_constant_rate():
    """A marker at elevation y was deposited at y / R; it records the start of the step that buried it:
    between 0 and 1 step earlier, never later. The recorded times form a staircase of ``steps`` treads, so
    their regression slope against elevation is 1 / R within 1 / steps."""
    info = section_strata._deposition_run(16)
    p = section_strata.STRATA
    assert info["sediment_markers"] > 100
    assert 0.0 <= info["min_lag_steps"] and info["max_age_error_steps"] <= 1.0
    assert info["slope_relative"] < 1.0 / p["steps"]


def test_records_have_the_shared_format():
    records = section_strata.deposition_age(True)
    assert [list(r.resolution) for r in records] == [[16], [36]]
    for r in records:
        assert r.group == "section" and r.metric == "max_age_error_steps" and r.reference == 1.0
        assert r.error == pytest.approx(max(0.0, r.value - 1.0)) and r.wall_s > 0


def test_the_section_file_reads_the_deposition_age_at_any_point(tmp_path):
    """The snapshot's sediment_deposition_time, read back with litholab.io.deposition_age: in the sediment
    the age of a constant-rate deposit (t_end - y / R, within a step and the node spacing's share of it),
    NaN in the rock below; chronostratigraphy older downwards."""
    import numpy as np
    import xarray as xr

    from litholab import SECONDS_PER_YEAR
    from litholab.io import SnapshotWriter, deposition_age
    from litholab.io.section import section_snapshot
    from litholab.verify.section_setups import _map, _section

    p = section_strata.STRATA
    grid = _map(p["columns"] + 1, p["width"] / p["columns"])
    sec = _section(grid, flow="kinematic", rock_uplift_rate=0.0, depth=p["depth"], air_thickness=p["air"],
                   number_of_columns=p["columns"], number_of_rows=p["rows"], thermal=False, seed=5)
    z = grid.at_node["topographic__elevation"]
    step_m = p["rate_m_yr"] * p["dt_yr"]
    with SnapshotWriter(tmp_path / "s.nc") as w:
        for _ in range(p["steps"]):
            z[grid.core_nodes] += step_m
            sec.run_one_step(p["dt_yr"])
        w.append(p["steps"] * p["dt_yr"], section_snapshot(sec, grid, ["topographic__elevation"]))
    t_end = sec.model.time / SECONDS_PER_YEAR
    with xr.open_dataset(tmp_path / "s.nc") as ds:
        assert ds["sediment_deposition_time"].attrs["units"] == "yr"
        depth = -np.array([100.0, 300.0, 500.0, 700.0])           # elevations 100-700 m: in the deposit
        ages = deposition_age(ds, np.full(4, 5e3), depth)
        expected = (t_end - (-depth) / p["rate_m_yr"]) / 1e6
        node_dy = sec.section_grid.dy / p["rate_m_yr"] / 1e6       # one node spacing of deposit, in Myr
        assert np.all(np.abs(ages - expected) <= p["dt_yr"] / 1e6 + node_dy)
        assert np.all(np.diff(ages) < 0)                           # younger upwards
        assert np.isnan(deposition_age(ds, [5e3], [1000.0])).all()  # 1 km below the initial surface: rock


def test_the_chronostratigraphy_png_is_drawn_from_the_file(tmp_path):
    import numpy as np
    import xarray as xr

    from litholab.io import SnapshotWriter
    from litholab.io.section import section_snapshot
    from litholab.scenes.section_plots import plot_strata
    from litholab.verify.section_setups import _map, _section

    p = section_strata.STRATA
    grid = _map(p["columns"] + 1, p["width"] / p["columns"])
    sec = _section(grid, flow="kinematic", rock_uplift_rate=0.0, depth=p["depth"], air_thickness=p["air"],
                   number_of_columns=p["columns"], number_of_rows=p["rows"], thermal=False, seed=5)
    z = grid.at_node["topographic__elevation"]
    with SnapshotWriter(tmp_path / "s.nc") as w:
        for k in range(4):
            z[grid.core_nodes] += 150.0
            sec.run_one_step(p["dt_yr"])
            w.append((k + 1) * p["dt_yr"], section_snapshot(sec, grid, ["topographic__elevation"]))
    with xr.open_dataset(tmp_path / "s.nc") as ds:
        assert np.isfinite(ds["sediment_deposition_time"][-1]).any()
        out = plot_strata(ds, tmp_path / "strata.png")
    assert out.stat().st_size > 0
