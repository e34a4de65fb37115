"""The large-batch step path: level-major theta kernel, incremental interface mixing, surface rock, threads."""

import os
import subprocess
import sys

import numba
import numpy as np
import pytest

from litholab.column import Column, PropertyMixer
from litholab.column.interface import InterfaceTracker, mix_layers
from litholab.column.thermal import BLOCK, operator_bands, solve_tridiagonal, thermal_work, theta_update
from litholab.materials import load_materials

MATS = load_materials(["weak_cover", "basement", "sediment"])
COVER, BASEMENT, SEDIMENT = 0, 1, 2


def random_batch(ncol, nlev, seed=0):
    rng = np.random.default_rng(seed)
    temperature = np.linspace(0.0, 600.0, nlev)[None, :] + 5.0 * rng.random((ncol, nlev))
    conductivity = 1.5 + 2.0 * rng.random((ncol, nlev))
    rho_c = 2.0e6 + 1.0e6 * rng.random((ncol, nlev))
    heat = 2e-6 * rng.random((ncol, nlev))
    velocity = 3e-10 * rng.normal(size=ncol)   # exhumation and deposition, up to ~10 mm/yr
    return rng, temperature, conductivity, rho_c, heat, velocity


def reference_step(temperature, conductivity, rho_c, heat, velocity, dz, dt, theta, upwind, top, base_is_flux,
                   base_value):
    """The theta scheme spelled out: operator bands, right-hand side, a generic batch Thomas solve."""
    lower, diag, upper, source = operator_bands(conductivity, rho_c, heat, velocity, dz, upwind, base_is_flux,
                                                base_value)
    lt = diag * temperature
    lt[:, 1:] += lower[:, 1:] * temperature[:, :-1]
    lt[:, :-1] += upper[:, :-1] * temperature[:, 1:]
    rhs = temperature + (1.0 - theta) * dt * lt + dt * source
    rhs[:, 0] = top
    if not base_is_flux:
        rhs[:, -1] = base_value
    return solve_tridiagonal(-theta * dt * lower, 1.0 - theta * dt * diag, -theta * dt * upper, rhs)


@pytest.mark.parametrize("theta", [0.0, 0.5, 1.0])
@pytest.mark.parametrize("upwind", [False, True])
@pytest.mark.parametrize("base_is_flux", [False, True])
@pytest.mark.parametrize("with_heat", [False, True])
def test_level_major_step_equals_the_spelled_out_theta_scheme(theta, upwind, base_is_flux, with_heat):
    ncol, nlev, dz = BLOCK + 7, 23, 500.0   # more than one block, and a partial last one
    rng, temperature, conductivity, rho_c, heat, velocity = random_batch(ncol, nlev)
    heat = heat if with_heat else np.zeros((0, 0))
    top = rng.random(ncol)
    base_value = 0.06 + 0.01 * rng.random(ncol) if base_is_flux else 600.0 + rng.random(ncol)
    dt = 0.4 * dz**2 * rho_c.min() / conductivity.max() if theta == 0.0 else 3.15e12   # explicit: stable step
    expected = reference_step(temperature, conductivity, rho_c, heat, velocity, dz, dt, theta, upwind, top,
                              base_is_flux, base_value)
    level_major = [np.ascontiguousarray(a.T) for a in (temperature, conductivity, rho_c)]
    heat_lm = np.ascontiguousarray(heat.T) if with_heat else heat
    theta_update(*level_major, heat_lm, velocity, dz, dt, theta, upwind, top, base_is_flux, base_value,
                 thermal_work(nlev))
    np.testing.assert_allclose(level_major[0].T, expected, rtol=1e-12, atol=1e-9)


_ONE_VS_TWO_THREADS = """
import numpy as np
from litholab.column import MM_PER_YR, Column
from litholab.materials import load_materials
mats = load_materials(["weak_cover", "basement", "sediment"])
results = []
for threads in (1, 2):
    col = Column(mats, thickness=30e3, nodes=101, layers=["weak_cover", "basement"], interfaces=[300.0],
                 ncol=1200, transport="interface", thermal="crank-nicolson", sediment="sediment",
                 threads=threads)
    rate = MM_PER_YR * np.sin(np.arange(1200))   # erosion and deposition side by side
    for _ in range(3):
        col.step(3.15e10, rate)
    results.append(col.temperature.copy())
print(float(np.max(np.abs(results[0] - results[1]))))
"""


def test_step_identical_on_one_and_on_two_threads():
    # a fresh interpreter with a numba pool of two threads, whatever the machine's core count
    env = dict(os.environ, NUMBA_NUM_THREADS="2")
    out = subprocess.run([sys.executable, "-c", _ONE_VS_TWO_THREADS], env=env, capture_output=True, text=True,
                         check=True)
    assert float(out.stdout.strip().splitlines()[-1]) == 0.0


def test_interface_properties_updated_where_swept_equal_a_full_mix():
    # random erosion and deposition: the incremental update equals mixing every node afresh, bit for bit,
    # and the volume-fraction average of the fractions to round-off
    ncol, nlev, dz = 40, 31, 100.0
    rng = np.random.default_rng(3)
    mixer = PropertyMixer(MATS, heat_production=True)
    interfaces = np.sort(rng.uniform(50.0, 2900.0, (ncol, 2)), axis=1)
    tracker = InterfaceTracker(interfaces, [COVER, BASEMENT, COVER], np.full(ncol, SEDIMENT))
    incremental = tracker.mix(dz, mixer.values, mixer.empty(nlev, ncol))
    for _ in range(60):
        displacement = rng.normal(0.0, 60.0, ncol) * (rng.random(ncol) < 0.8)   # some columns still
        tracker.step_and_mix(displacement, dz, mixer.values, incremental)
        fresh = mixer.empty(nlev, ncol)
        mix_layers(tracker.depth, tracker.count, tracker.layer_material, dz, mixer.values, fresh)
        np.testing.assert_array_equal(incremental, fresh)
    assert tracker.count.max() > 2   # deposition inserted sediment layers
    from_fractions = mixer.mix_into(tracker.fractions(dz, nlev, len(MATS)), mixer.empty(nlev, ncol))
    np.testing.assert_allclose(incremental, from_fractions, rtol=1e-14)


def test_column_properties_are_views_of_the_level_major_state():
    col = Column(MATS, thickness=10e3, nodes=11, layers=["weak_cover", "basement"], interfaces=[2000.0],
                 ncol=3, transport="interface", sediment="sediment")
    props = col.properties
    k = np.array([m.thermal_conductivity for m in (MATS[COVER], MATS[BASEMENT])])
    # nodes 0-1 are cover, node 2 ([1500, 2500] m) half and half, the rest basement
    np.testing.assert_allclose(props["thermal_conductivity"][0], [k[0], k[0], k.mean()] + [k[1]] * 8, rtol=1e-15)
    np.testing.assert_allclose(props["heat_capacity"], props["rho_c"] / props["density"])
    np.testing.assert_allclose(col.fractions.sum(axis=1), 1.0, atol=1e-15)
    before = col.temperature
    col.step(3.15e12)
    assert before is not col.temperature and np.shares_memory(before, col.temperature)   # updated in place


def test_temperature_assignment_validated():
    col = Column(MATS, thickness=10e3, nodes=11, layers=["basement"], ncol=2)
    col.temperature = np.full((2, 11), 20.0)
    assert np.all(col.temperature == 20.0)
    with pytest.raises(ValueError, match="temperature must have shape"):
        col.temperature = np.zeros((3, 11))
    with pytest.raises(ValueError, match="temperature must be finite"):
        col.temperature = np.full((2, 11), np.nan)


@pytest.mark.parametrize("transport", ["interface", "markers", "upwind"])
def test_surface_material_at_depth_and_above_the_surface(transport):
    col = Column(MATS, thickness=20e3, nodes=41, layers=["weak_cover", "basement"], interfaces=[2e3],
                 ncol=3, transport=transport, sediment="sediment")
    rock = col.surface_material(np.array([0.0, 5e3, -1.0]))
    assert rock.tolist() == [COVER, BASEMENT, SEDIMENT]
    assert col.surface_material().tolist() == [COVER] * 3
    with pytest.raises(ValueError, match="depth must be finite"):
        col.surface_material(np.nan)


def test_surface_material_exact_with_interface_tracking():
    # 1 m above and below an interface: the node field cannot tell, the layers can
    col = Column(MATS, thickness=20e3, nodes=41, layers=["weak_cover", "basement"], interfaces=[2e3], ncol=2,
                 transport="interface")
    col.step(3.15e13, np.array([1999.0, 2001.0]) / 3.15e13)   # erode to 1 m above / below the interface
    assert col.surface_material().tolist() == [COVER, BASEMENT]


@pytest.mark.parametrize("threads", [0, 1.5, True, numba.config.NUMBA_NUM_THREADS + 1])
def test_bad_thread_count_refused(threads):
    with pytest.raises(ValueError, match=r"threads must be None or an integer in \[1, "):
        Column(MATS, thickness=10e3, nodes=11, layers=["basement"], threads=threads)


@pytest.mark.parametrize("attribute", ["top_temperature", "base_value"])
def test_boundary_value_turned_nan_between_steps_raises_instead_of_propagating(attribute):
    col = Column(MATS, thickness=10e3, nodes=11, layers=["basement"], ncol=4)
    getattr(col, attribute)[2] = np.nan   # the caller may change these (ncol,) arrays between steps
    with pytest.raises(ValueError, match=r"turned the temperature non-finite in column\(s\) \[2\]"):
        col.step(3.15e12)


def test_serial_kernels_equal_their_parallel_builds():
    # small batches run the serial versions: same results, bit for bit
    from litholab.column.interface import mix_layers_serial, move_and_mix, move_and_mix_serial
    from litholab.column.thermal import theta_update_serial
    from litholab.column.transport import mix_fractions, mix_fractions_serial

    ncol, nlev, dz = 2 * BLOCK + 3, 17, 100.0
    rng, temperature, conductivity, rho_c, heat, velocity = random_batch(ncol, nlev, seed=5)
    level_major = [np.ascontiguousarray(a.T) for a in (temperature, conductivity, rho_c, heat)]
    args = (velocity, dz, 3.15e12, 0.5, False, np.zeros(ncol), False, np.full(ncol, 600.0), thermal_work(nlev))
    results = []
    for kernel in (theta_update, theta_update_serial):
        t = level_major[0].copy()
        kernel(t, *level_major[1:], *args)
        results.append(t)
    np.testing.assert_array_equal(results[0], results[1])

    mixer = PropertyMixer(MATS, heat_production=True)
    interfaces = np.sort(rng.uniform(50.0, 1500.0, (ncol, 2)), axis=1)
    trackers = [InterfaceTracker(interfaces, [COVER, BASEMENT, COVER], np.full(ncol, SEDIMENT)) for _ in range(2)]
    props = [mixer.empty(nlev, ncol) for _ in range(2)]
    mix_layers(trackers[0].depth, trackers[0].count, trackers[0].layer_material, dz, mixer.values, props[0])
    mix_layers_serial(trackers[1].depth, trackers[1].count, trackers[1].layer_material, dz, mixer.values, props[1])
    displacement = rng.normal(0.0, 80.0, ncol)
    for tracker, out, kernel in zip(trackers, props, (move_and_mix, move_and_mix_serial)):
        kernel(tracker.depth, tracker.count, tracker.layer_material, displacement, tracker.top_material, dz,
               mixer.values, out)
    np.testing.assert_array_equal(props[0], props[1])
    fractions = trackers[0].fractions(dz, nlev, len(MATS))
    mixed = [mixer.empty(nlev, ncol) for _ in range(2)]
    mix_fractions(fractions, mixer.values, mixed[0])
    mix_fractions_serial(fractions, mixer.values, mixed[1])
    np.testing.assert_array_equal(mixed[0], mixed[1])
