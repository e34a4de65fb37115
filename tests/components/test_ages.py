"""Thermochronometer ages in the Landlab components: records, paths, physics, fields and bad input."""

import numpy as np
import pytest
from landlab import RasterModelGrid
from scipy.optimize import brentq

from litholab import SECONDS_PER_YEAR, ZERO_CELSIUS
from litholab.column.analytic import steady_geotherm
from litholab.components import LithosphereColumns, LithosphereSection
from litholab.thermochron import ages, closure_temperature, surface_sample_paths
from litholab.thermochron.tracking import ColumnHistory, MarkerHistory, age_fields, check_systems

SMALL = dict(column_depth=10e3, number_of_levels=21)


def raster(shape=(3, 4), spacing=1000.0):
    grid = RasterModelGrid(shape, xy_spacing=spacing)
    grid.add_zeros("topographic__elevation", at="node")
    return grid


def eroded_run(cols, grid, dt, nsteps, erosion=None):
    """Steps in which an 'eroder' lowers the core nodes by ``erosion`` (m per step) before the columns run."""
    z = grid.at_node["topographic__elevation"]
    for _ in range(nsteps):
        if erosion is not None:
            z[grid.core_nodes] -= erosion
        cols.run_one_step(dt)


# --------------------------------------------------------------------------- LithosphereColumns
def test_column_ages_are_the_ages_of_the_recorded_surface_paths():
    """The fields equal litholab.thermochron.ages on the paths rebuilt independently from the raw records."""
    grid = raster((4, 5))
    cols = LithosphereColumns(grid, rock_uplift_rate=np.linspace(0.5e-3, 2e-3, grid.number_of_nodes),
                              thermochronometers=["ahe", "zhe", "aft"], age_interval=2e5, **SMALL)
    erosion = np.linspace(50.0, 200.0, grid.number_of_core_nodes)
    eroded_run(cols, grid, 1e5, 15, erosion)
    h = cols.age_history
    np.testing.assert_allclose(h.time, np.arange(8) * 0.2)            # records every 2 steps, from t = 0
    # first interval: no erosion before the first step's balance -> exactly the erosion of later steps
    np.testing.assert_allclose(h.exhumation_rate[1:], np.broadcast_to(erosion * 10.0, (6, erosion.size)))
    depth, temp, below = surface_sample_paths(h.time, cols.depth, h.temperature, h.exhumation_rate)
    assert not below.any()
    t, d2, temp2 = cols.sample_paths()
    np.testing.assert_array_equal(t, h.time)
    np.testing.assert_allclose(temp2, temp)
    core = grid.core_nodes
    # the last step (1.5 Myr) is after the last record (1.4 Myr): the fields refer to 1.4 Myr
    assert cols.ages_time == pytest.approx(1.4e6)
    for name in ("ahe", "zhe", "aft"):
        field = {"ahe": "apatite_he__age", "zhe": "zircon_he__age", "aft": "apatite_ft__age"}[name]
        np.testing.assert_allclose(grid.at_node[field][core], ages(name, h.time, temp), rtol=1e-12)
    assert np.all(np.isnan(grid.at_node["apatite_he__age"][grid.boundary_nodes]))
    assert np.all((grid.at_node["apatite_ft__mean_track_length"][core] > 10.0)
                  & (grid.at_node["apatite_ft__mean_track_length"][core] < 16.4))
    # faster exhumation brings up hotter rock: younger ages
    age = grid.at_node["apatite_he__age"][core]
    assert age[np.argmax(erosion)] < age[np.argmin(erosion)]


def test_steady_exhumation_through_the_steady_geotherm_gives_closure_depth_over_rate():
    """1 mm/yr through the column's steady advective geotherm for 12 Myr: age ~ z_c / v.

    z_c is the depth of Dodson's closure temperature at the sample's cooling rate there (fixed
    point, as the thermochron verification does). Tolerance 5 %: Dodson's closure depth is itself an
    approximation of the age equation (about 1-2 % at these rates, see ``litholab verify
    thermochron``), and the paths here are the 500 m column discretisation read at 0.1 Myr records.
    """
    rate = 1e-3                                                   # m/yr
    L, Tb = 30e3, 600.0
    k, rho, c = 2.5, 2700.0, 1000.0
    kappa = k / (rho * c)
    v = rate / SECONDS_PER_YEAR
    z = np.linspace(0.0, L, 61)
    geotherm = steady_geotherm(z, L, kappa, v, 0.0, Tb)           # degC
    grid = raster()
    cols = LithosphereColumns(grid, layers=[("basement", None)], column_depth=L, number_of_levels=61,
                              material_overrides={"basement": {"thermal_conductivity": k, "density": rho,
                                                               "heat_capacity": c, "heat_production": 0.0}},
                              basal_temperature=Tb, initial_temperature=geotherm, rock_uplift_rate=rate,
                              thermochronometers=["ahe", "zhe"], age_interval=1e5)
    dt = 1e5
    eroded_run(cols, grid, dt, 120, erosion=rate * dt)            # 12 Myr, surface held fixed
    np.testing.assert_allclose(cols.temperature[0], geotherm, atol=0.5)  # still the steady geotherm
    for name, field in (("ahe", "apatite_he__age"), ("zhe", "zircon_he__age")):
        depth = 1.0e3
        for _ in range(50):                                       # z_c: Tc(cooling rate at z_c) = T(z_c)
            gradient = float(np.interp(depth, z, np.gradient(geotherm, z)))     # K/m
            tc = closure_temperature(name, gradient * rate * 1e6) - ZERO_CELSIUS
            depth = brentq(lambda d: float(steady_geotherm(d, L, kappa, v, 0.0, Tb)) - tc, 0.0, L)
        expected = depth / (rate * 1e6)                           # Myr
        age = grid.at_node[field][grid.core_nodes]
        np.testing.assert_allclose(age, expected, rtol=0.05, err_msg=name)
        # the sample started 12 km deep, far below its closure depth: a cooling age, not a minimum age
        assert expected < 0.6 * 12.0


def test_spinup_is_the_steady_history_before_the_run():
    """A 10 Myr spin-up at the steady state gives the ages of 10 Myr of recorded steady exhumation."""
    rate, L = 1e-3, 30e3
    kappa = 2.5 / (2700.0 * 1000.0)
    z = np.linspace(0.0, L, 31)
    geotherm = steady_geotherm(z, L, kappa, rate / SECONDS_PER_YEAR, 0.0, 600.0)
    common = dict(layers=[("basement", None)], column_depth=L, number_of_levels=31, basal_temperature=600.0,
                  material_overrides={"basement": {"thermal_conductivity": 2.5, "density": 2700.0,
                                                   "heat_capacity": 1000.0, "heat_production": 0.0}},
                  initial_temperature=geotherm, rock_uplift_rate=rate, thermochronometers=["ahe"],
                  age_interval=1e5)
    g1, g2 = raster(), raster()
    spun = LithosphereColumns(g1, age_spinup=10e6, **common)
    # with a spin-up the fields exist from the start
    assert np.all(np.isfinite(g1.at_node["apatite_he__age"][g1.core_nodes]))
    run = LithosphereColumns(g2, **common)
    eroded_run(spun, g1, 1e5, 2, erosion=100.0)
    eroded_run(run, g2, 1e5, 102, erosion=100.0)
    # the spin-up's geotherm is held exactly steady, the column's drifts by its discretisation error
    np.testing.assert_allclose(g1.at_node["apatite_he__age"][g1.core_nodes],
                               g2.at_node["apatite_he__age"][g2.core_nodes], rtol=0.02)


def test_age_fields_exist_only_for_the_named_systems_and_are_optional_outputs():
    for name in ("apatite_he__age", "zircon_he__age", "muscovite_ar__age", "apatite_ft__age"):
        meta = LithosphereColumns._info[name]
        assert meta["optional"] and meta["units"] == "Myr" and meta["intent"] == "out"
        assert LithosphereSection._info[name]["units"] == "Myr"
    assert LithosphereColumns._info["apatite_ft__mean_track_length"]["units"] == "um"
    grid = raster()
    cols = LithosphereColumns(grid, **SMALL)
    assert not [f for f in grid.at_node if f.endswith("__age")] and cols.age_history is None
    with pytest.raises(RuntimeError, match="pass thermochronometers"):
        cols.update_ages()
    grid = raster()
    LithosphereColumns(grid, thermochronometers=["zhe"], **SMALL)
    assert [f for f in grid.at_node if f.endswith("__age")] == ["zircon_he__age"]
    assert grid.field_units("zircon_he__age", at="node") == "Myr"
    assert np.all(np.isnan(grid.at_node["zircon_he__age"]))     # before the second record


def test_request_mode_updates_only_when_asked_and_uses_the_current_state():
    grid = raster()
    cols = LithosphereColumns(grid, rock_uplift_rate=1e-3, thermochronometers=["ahe"], age_interval=1e5,
                              age_update="request", **SMALL)
    eroded_run(cols, grid, 1e5, 3, erosion=100.0)
    assert np.all(np.isnan(grid.at_node["apatite_he__age"]))
    eroded_run(cols, grid, 5e4, 1, erosion=50.0)                  # now 0.35 Myr, last record 0.3 Myr
    out = cols.update_ages()
    t, _, temp = cols.sample_paths(current=True)
    np.testing.assert_allclose(t, [0.0, 0.1, 0.2, 0.3, 0.35])
    np.testing.assert_allclose(out["apatite_he__age"], ages("ahe", t, temp))
    np.testing.assert_allclose(grid.at_node["apatite_he__age"][grid.core_nodes], out["apatite_he__age"])
    assert cols.ages_time == pytest.approx(3.5e5)


@pytest.mark.parametrize("kwargs, error, match", [
    (dict(thermochronometers=["ahe", "xhe"]), ValueError,
     r"thermochronometers must be one of 'ahe', 'zhe', 'mar', 'aft', got 'xhe'"),
    (dict(thermochronometers=[3]), TypeError, r"thermochronometers must be a sequence of system names"),
    (dict(thermochronometers=["ahe"], age_interval=0.0), ValueError, r"age_interval must be > 0"),
    (dict(thermochronometers=["ahe"], age_spinup=-1.0), ValueError, r"age_spinup must be >= 0"),
    (dict(thermochronometers=["ahe"], age_update="always"), ValueError, r"age_update must be one of"),
    (dict(thermochronometers=["ahe"], age_options={"zhe": {}}), ValueError, r"age_options names systems \['zhe'\]"),
    (dict(thermochronometers=["ahe"], age_options={"ahe": {"radius_um": 60.0}}), ValueError,
     r"age_options\['ahe'\] has unknown option\(s\) \['radius_um'\]; ahe takes radius, nodes"),
    (dict(thermochronometers=["ahe"], age_options={"ahe": {"radius": -1e-6}}), ValueError,
     r"age_options\['ahe'\]\['radius'\] must be a grain radius > 0 m, got -1e-06"),
    (dict(thermochronometers=["aft"], age_options={"aft": {"rmr": 0.8}}), ValueError,
     r"age_options\['aft'\] has unknown option\(s\) \['rmr'\]; aft takes rmr0, kappa"),
    (dict(thermochronometers=["mar"], age_options={"mar": {"alpha_ejection": {"u_ppm": 1, "th_ppm": 1}}}),
     ValueError, r"age_options\['mar'\] has unknown option\(s\) \['alpha_ejection'\]"),
])
def test_bad_thermochron_input_is_refused(kwargs, error, match):
    with pytest.raises(error, match=match):
        LithosphereColumns(raster(), **SMALL, **kwargs)


def test_age_options_reach_the_system():
    g1, g2 = raster(), raster()
    kw = dict(rock_uplift_rate=2e-3, thermochronometers=["ahe"], **SMALL)
    small = LithosphereColumns(g1, age_options={"ahe": {"radius": 30e-6}}, **kw)
    big = LithosphereColumns(g2, **kw)
    for c, g in ((small, g1), (big, g2)):
        eroded_run(c, g, 1e5, 10, erosion=200.0)
    # a smaller grain loses helium more easily: younger
    assert np.all(g1.at_node["apatite_he__age"][g1.core_nodes] < g2.at_node["apatite_he__age"][g2.core_nodes])


# --------------------------------------------------------------------------- the records
def test_column_history_deposited_rock_sat_at_the_surface():
    z = np.linspace(0.0, 4e3, 5)
    h = ColumnHistory(z, 2)
    T = 273.15 + 0.03 * z
    for k in range(3):
        h.append(float(k), np.stack([T, T]), [0.0, 0.0] if k == 0 else [1e3, -500.0])
    t, depth, temp, below = h.surface_paths()
    np.testing.assert_allclose(depth, [[2e3, 1e3, 0.0], [-1e3, -500.0, 0.0]])
    np.testing.assert_allclose(temp[1], 273.15)                    # sediment: surface temperature
    np.testing.assert_allclose(temp[0], 273.15 + np.array([60.0, 30.0, 0.0]))
    with pytest.raises(ValueError, match="time must increase"):
        h.append(2.0, np.stack([T, T]), 0.0)


def test_marker_history_inherits_the_nearest_markers_past():
    h = MarkerHistory()
    h.append(0.0, [10, 11, 12], [0.0, 1.0, 2.0], [0.0, 0.0, 0.0], [300.0, 310.0, 320.0])
    h.append(1.0, [11, 12, 20], [1.0, 2.0, 1.9], [0.0, 0.0, 0.0], [311.0, 321.0, 319.0])   # 10 gone, 20 new
    h.append(2.0, [12, 20, 30], [2.0, 1.9, 1.1], [0.0, 0.0, 0.0], [322.0, 318.0, 312.0])   # 11 gone, 30 new
    t, T = h.paths([30, 20, 11, 10])
    np.testing.assert_array_equal(t, [0.0, 1.0, 2.0])
    # 30 appeared nearest to 20 (x = 1.9), which appeared nearest to 12: 12's record, then 20's, then its own
    np.testing.assert_array_equal(T[0], [320.0, 319.0, 312.0])
    np.testing.assert_array_equal(T[1], [320.0, 319.0, 318.0])
    np.testing.assert_array_equal(T[2], [310.0, 311.0, np.nan])
    np.testing.assert_array_equal(T[3], [300.0, np.nan, np.nan])
    with pytest.raises(KeyError, match="marker id 99 was never recorded"):
        h.paths([99])


def test_a_marker_that_enters_through_an_inflow_side_holds_its_first_value_before_it():
    """A marker carried in from outside the box has no recorded past: it keeps its first temperature (the
    plate's steady state) instead of the nearest marker's, which at a depleted inflow wall may lie km deeper;
    a marker it parents inherits that held path."""
    h = MarkerHistory()
    h.append(0.0, [10, 11], [5.0, 5.0], [-3.0, 0.0], [400.0, 280.0])          # 10 deep and hot
    h.append(1.0, [10, 11, 20, 21], [5.0, 5.0, 0.1, 4.0], [-3.0, 0.0, -2.9, -2.9], [401.0, 281.0, 290.0, 399.0],
             entering=[False, False, True, False])
    h.append(2.0, [20, 21, 30], [0.3, 4.0, 0.3], [-2.9, -2.9, -2.8], [291.0, 398.0, 292.0],
             entering=[True, False, True])
    t, T = h.paths([20, 21, 30])
    np.testing.assert_array_equal(T[0], [290.0, 290.0, 291.0])   # entered at record 1: held before it
    np.testing.assert_array_equal(T[1], [400.0, 399.0, 398.0])   # appeared inside: its nearest marker's past (10)
    np.testing.assert_array_equal(T[2], [292.0, 292.0, 292.0])   # entered at record 2


def test_check_systems_and_age_fields():
    assert check_systems("aft") == ("aft",) and check_systems(None) == ()
    assert age_fields(["mar"]) == {
        "muscovite_ar__age": ("mar", "Myr", "muscovite 40Ar/39Ar age of the rock at the surface")}
    with pytest.raises(ValueError, match="systems must be one of .* got 'AHe'"):
        check_systems(["AHe"], "systems")


# --------------------------------------------------------------------------- LithosphereSection
def _kinematic_section(grid, **kw):
    args = dict(flow="kinematic", rock_uplift_rate=1e-3, depth=20e3, air_thickness=2e3, number_of_rows=22,
                basal_temperature=600.0, thermochronometers=["ahe", "zhe"], age_interval=1e5,
                material_overrides={"sticky_air": {"heat_capacity": 1e9, "thermal_conductivity": 3.0}})
    args.update(kw)
    return LithosphereSection(grid, **args)


def test_section_ages_at_the_surface_after_erosion():
    """A kinematic section uplifted at 1 mm/yr for 3 Myr, the uplift eroded: the surface markers came from
    about 3 km (about 90 degC on the 600 degC / 22 km geotherm), so AHe is reset (younger than 3 Myr) and
    ZHe (closure near 180 degC) is not (the run time)."""
    grid = raster((3, 11))
    z = grid.at_node["topographic__elevation"]
    sec = _kinematic_section(grid)
    assert np.all(np.isnan(grid.at_node["apatite_he__age"]))
    for _ in range(30):
        sec.run_one_step(100e3)
        z[grid.core_nodes] = 0.0
    assert len(sec.age_history) == 31 and sec.ages_time == pytest.approx(3e6)
    surface = sec.surface_ages()
    ahe, zhe = surface["apatite_he__age"], surface["zircon_he__age"]
    assert ahe.shape == sec.profile_x.shape and np.all(np.isfinite(ahe))
    # the interior samples were eroded; the edge samples follow the section's surface (edges="follow"):
    # no eroder works there, so their rock was never exhumed; their surface marker is the shallowest within
    # half a sample spacing, under the chain's slope down to the first eroded sample, so it may have been
    # exhumed in part: older than every eroded sample, no older than the run
    eroded = np.isin(sec.profile_x, sec.profile.x_support[sec.profile.support_core])
    assert np.all((0.8 < ahe[eroded]) & (ahe[eroded] < 2.5)), ahe
    assert np.all((ahe[~eroded] > ahe[eroded].max()) & (ahe[~eroded] <= 3.0 + 1e-9)), ahe
    np.testing.assert_allclose(zhe, 3.0, rtol=1e-3)
    # extruded along y like the rock type: every node of a map column has its nearest sample's age
    field = grid.at_node["apatite_he__age"].reshape(grid.shape)
    np.testing.assert_array_equal(field[0], field[2])
    np.testing.assert_allclose(field[1], ahe[sec.profile.column_sample])
    # each sample's age is the age of its marker's recorded path
    ids = sec.surface_marker_ids
    t, T = sec.marker_paths(ids)
    np.testing.assert_allclose(ahe, ages("ahe", t, T))
    t0, T0 = sec.marker_path(ids[3])
    np.testing.assert_array_equal(T0, T[3])
    assert T0[0] > T0[-1] + 50.0 and T0[-1] < 10.0 + ZERO_CELSIUS   # cooled on the way up
    depth = sec.surface_marker_depth
    assert np.all((depth >= -1e-6) & (depth <= 2 * sec.section_grid.dy))
    # the surface markers are rock
    index = np.searchsorted(np.sort(sec.markers.ids), ids)
    assert np.all(sec.markers.material[np.argsort(sec.markers.ids)[index]] != sec.materials.id("sticky_air"))


def test_section_records_injected_markers_and_refuses_bad_input():
    grid = raster((3, 11))
    sec = _kinematic_section(grid, age_update="request", rock_uplift_rate=5e-3)   # empties the bottom cells
    initial = len(sec.markers)
    for _ in range(5):
        sec.run_one_step(100e3)
        grid.at_node["topographic__elevation"][grid.core_nodes] = 0.0
    assert np.all(np.isnan(grid.at_node["zircon_he__age"]))
    recorded = sec.age_history.ids
    assert recorded.size > initial                                # population control added markers
    injected = sec.markers.ids[sec.markers.ids >= initial]       # ids of markers made after the start
    assert injected.size
    t, T = sec.marker_paths(injected)
    assert t.size == 6 and np.all(np.isfinite(T))                # present now: a full (inherited) path
    out = sec.update_ages()
    assert set(out) == {"apatite_he__age", "zircon_he__age"}
    with pytest.raises(ValueError, match="need the section's heat"):
        _kinematic_section(raster((3, 11)), thermal=False)
    with pytest.raises(ValueError, match="thermochronometers must be one of .* got 'ft'"):
        _kinematic_section(raster((3, 11)), thermochronometers=["ft"])
    plain = _kinematic_section(raster((3, 11)), thermochronometers=())
    assert plain.age_history is None and "apatite_he__age" not in plain.grid.at_node
    with pytest.raises(RuntimeError, match="pass thermochronometers"):
        plain.marker_path(0)


def test_nearest_marker_search_is_exact():
    """The parent search gives the brute-force nearest point."""
    from litholab.thermochron.tracking import _nearest

    rng = np.random.default_rng(3)
    xo, yo = rng.random(5000) * 400e3, rng.random(5000) * 100e3
    xn = np.r_[rng.random(40) * 400e3, rng.random(10) * 1e3]           # spread out, and clustered
    yn = np.r_[rng.random(40) * 1e3, rng.random(10) * 100e3]
    brute = np.argmin((xo[None] - xn[:, None]) ** 2 + (yo[None] - yn[:, None]) ** 2, axis=1)
    np.testing.assert_array_equal(_nearest(xo, yo, xn, yn), brute)
