"""MarkerSwarm: schema, editing, bad input, NetCDF round trip."""

import numpy as np
import pytest

from litholab.grid import StaggeredGrid
from litholab.io.netcdf import MarkerWriter, read_marker_snapshot
from litholab.markers import MarkerSwarm, PropertySpec


def test_keep_remove_append_keep_arrays_aligned():
    s = MarkerSwarm([0.0, 1.0, 2.0], [0.0, 0.0, 0.0], [1, 2, 3])
    s.add_property("temperature", [10.0, 20.0, 30.0], units="K", long_name="temperature")
    s.remove(s.x == 1.0)
    assert s.material.tolist() == [1, 3] and s["temperature"].tolist() == [10.0, 30.0]
    s.append([5.0], [1.0], 7, {"temperature": [50.0]})
    assert len(s) == 3 and s.material.dtype == np.int32 and s["temperature"][-1] == 50.0
    with pytest.raises(ValueError, match=r"append must give exactly the properties \['temperature'\]"):
        s.append([5.0], [1.0], 7)


def test_bad_inputs():
    with pytest.raises(ValueError, match="x must be finite"):
        MarkerSwarm([np.nan, 0.0], [0.0, 0.0])
    with pytest.raises(ValueError, match="material must be integer ids"):
        MarkerSwarm([0.0], [0.0], 1.5)
    with pytest.raises(ValueError, match="material ids must be >= 0"):
        MarkerSwarm([0.0], [0.0], [-1])
    with pytest.raises(ValueError, match="need a PropertySpec"):
        MarkerSwarm([0.0], [0.0], 0, properties={"strain": [0.0]})
    with pytest.raises(ValueError, match="new_value must be one of 'nearest', 'grid' or a float"):
        PropertySpec("K", "temperature", "closest")
    s = MarkerSwarm([0.0], [0.0])
    with pytest.raises(ValueError, match="one value per marker"):
        s.add_property("strain", [0.0, 1.0], units="1", long_name="strain")
    with pytest.raises(ValueError, match="reserved"):
        s.add_property("x", [0.0], units="m", long_name="x")
    with pytest.raises(ValueError, match="inside the domain"):
        MarkerSwarm([5.0], [0.5]).check_inside(StaggeredGrid(2, 2, width=1.0, height=1.0))


def test_marker_writer_round_trip(tmp_path):
    g = StaggeredGrid(3, 3, width=3.0, height=3.0)
    s = MarkerSwarm.regular(g, 4, material=2)
    s.add_property("temperature", 273.0 + s.y, units="K", long_name="temperature")
    path = tmp_path / "markers.nc"
    with MarkerWriter(path, s.variables()) as w:
        w.append(0.0, s.snapshot())
    ds = read_marker_snapshot(path)
    np.testing.assert_allclose(ds["temperature"].values, s["temperature"])
    assert ds["temperature"].attrs["units"] == "K" and ds["material"].values.tolist() == s.material.tolist()


def test_sort_by_cell_keeps_markers_and_orders_cells():
    g = StaggeredGrid(5, 4, width=5.0, height=4.0)
    rng = np.random.default_rng(0)
    s = MarkerSwarm(5.0 * rng.random(300), 4.0 * rng.random(300), rng.integers(0, 4, 300))
    s.add_property("temperature", 100.0 * s.x + s.y, units="K", long_name="temperature")
    before = sorted(zip(s.x, s.y, s.material, s["temperature"]))
    s.sort_by_cell(g)
    assert sorted(zip(s.x, s.y, s.material, s["temperature"])) == before
    np.testing.assert_array_equal(s["temperature"], 100.0 * s.x + s.y)  # rows stay together
    cells = np.floor(s.y).astype(int) * 5 + np.floor(s.x).astype(int)
    assert np.all(np.diff(cells) >= 0)
