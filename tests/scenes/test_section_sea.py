"""``[sea]`` of the section scenes: a sea level in time, submarine diffusion below it, the sea in the files."""


import numpy as np
import pytest

from litholab.scenes import section as kind
from litholab.scenes.marine import MarineDiffusion, check_sea, sea_level


def test_a_sea_level_series_is_linear_between_its_points_and_constant_beyond():
    s = sea_level([[0.0, 0.0], [1.0e6, -100.0], [3.0e6, 20.0]])
    assert [s(t) for t in (0.0, 0.5e6, 2.0e6, 5.0e6)] == [0.0, -50.0, -40.0, 20.0]
    assert sea_level(-35.0)(7.0e6) == -35.0


@pytest.mark.parametrize("sea, message", [
    ({"level": float("nan")}, r"scene \[sea\] level must be a finite number of m or a series .* got nan"),
    ({"level": [[-1.0e5, 0.0], [1.0e6, -50.0]]}, r"scene \[sea\] level times must be >= 0 yr .* got -100000.0"),
    ({"level": [[0.0, 0.0], [0.0, -50.0]]}, r"times must increase strictly, got \[0.0, 0.0\]"),
    ({"level": [[0.0, 0.0, 1.0]]}, r"point 0 must be a pair \[t yr, level m\]"),
    ({"level": [[0.0, float("inf")]]}, r"point 0 must be a pair .* of finite numbers"),
    ({"level": "high"}, r"scene \[sea\] level must be"),
    ({"wave_base": 0.0}, r"wave_base"),
    ({"tidal_range": -1.0}, r"tidal_range"),
    ({"levle": 0.0}, r"levle"),
    ({"shallow_water_diffusivity": 1.0e5}, r"\[sea\] shallow_water_diffusivity = 100000 m2/yr"),
])
def test_bad_seas_are_refused_naming_the_key(tiny_section_scene, sea, message):
    scene = tiny_section_scene()
    scene["sea"] = sea
    with pytest.raises((ValueError, TypeError), match=message):
        kind.parse(scene)


def test_a_scene_with_a_sea_marks_it_on_the_map_and_in_the_file(tiny_section_scene, tmp_path):
    import xarray as xr

    from litholab.scenes import run_scene

    scene = tiny_section_scene(steps=3, png=True)
    scene["sea"] = {"level": [[0.0, 2.0], [60.0e3, -4.0]]}
    spec = kind.parse(scene)
    assert "water__depth" in spec.output["maps"]
    files = run_scene(scene, tmp_path, progress=False)
    with xr.open_dataset(next(f for f in files if f.name == "section.nc")) as ds:
        np.testing.assert_allclose(ds["sea_level"].values, [2.0, 0.0, -2.0, -4.0])     # at each snapshot's time
        assert ds["water__depth"].attrs["units"] == "m"
        z, depth = ds["topographic__elevation"].isel(time=-1), ds["water__depth"].isel(time=-1)
        np.testing.assert_allclose(depth, -4.0 - z)                                       # sea level - elevation
    assert {"section_section.png", "section_profile.png"} <= {f.name for f in files}


def _wedge_map():
    """A 40 km map with a sediment wedge from +20 m at x = 0 down to -80 m, under a sea at 0 m."""
    from litholab.scenes.section import build_map_grid

    grid = build_map_grid({"rows": 3, "columns": 17, "spacing": 2500.0, "initial_relief": 0.0, "seed": 0})
    z = grid.at_node["topographic__elevation"]
    z[:] = 20.0 - 100.0 * np.clip(grid.x_of_node / 20.0e3, 0.0, 1.0)
    return grid


def test_the_section_leaves_the_submarine_diffusion_as_landlab_alone_makes_it():
    """submarine_diffusion, first half: a wedge under sea level spreads on the coupled map exactly as
    Landlab's SimpleSubmarineDiffuser spreads it on the same map alone (the section at rest changes nothing)."""
    from landlab.components import SimpleSubmarineDiffuser

    from litholab.components import LithosphereSection

    sea = check_sea({"sea": {"level": 0.0}}, 20.0e3, 2500.0)
    coupled, alone = _wedge_map(), _wedge_map()
    sec = LithosphereSection(coupled, flow="kinematic", rock_uplift_rate=0.0, depth=5.0e3, air_thickness=1.0e3,
                             number_of_rows=10, thermal=False)
    marine = MarineDiffusion(coupled, sea, clock=lambda: sec.time)
    ssd = SimpleSubmarineDiffuser(alone, sea_level=0.0, wave_base=60.0, shallow_water_diffusivity=100.0,
                                  tidal_range=2.0)
    for _ in range(10):
        marine.run_one_step(20.0e3)
        sec.run_one_step(20.0e3)
        ssd.run_one_step(20.0e3)
    z, ref = coupled.at_node["topographic__elevation"], alone.at_node["topographic__elevation"]
    moved = np.abs(ref - _wedge_map().at_node["topographic__elevation"]).max()
    assert moved > 1.0                                       # the wedge did spread
    np.testing.assert_allclose(z, ref, rtol=0, atol=1e-9 * moved)
    assert sec.budget["deposited"] > 0.0 and sec.budget["eroded"] > 0.0


def test_water_load_hands_the_sea_level_to_the_section_only_when_asked(tiny_section_scene):
    scene = tiny_section_scene(steps=2)
    scene["sea"] = {"level": [[0.0, 50.0], [40.0e3, 10.0]], "water_density": 1030.0}
    run = kind.build(kind.parse(scene))
    run.step(20.0e3)
    assert run.section.sea_level is None                        # water_load = false: no load
    scene["sea"]["water_load"] = True
    run = kind.build(kind.parse(scene))
    assert run.section.surface_process.water_density == 1030.0
    run.step(20.0e3)
    run.step(20.0e3)
    assert run.section.sea_level == pytest.approx(30.0)         # the sea of the last step's start, t = 20 kyr
