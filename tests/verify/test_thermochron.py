"""``litholab verify thermochron`` within the issue's tolerances; the benchmark's paths."""

from __future__ import annotations

import numpy as np

from litholab.bench.thermochron import BENCHES, cooling_paths
from litholab.verify import GROUPS
from litholab.verify.thermochron import CASES


def test_every_quick_case_is_within_its_tolerance():
    assert GROUPS["thermochron"] == "litholab.verify.thermochron"
    assert set(CASES) == {"dodson", "radial_convergence", "exhumation_age", "aft_linear_cooling"}
    for name, case in CASES.items():
        records = case(True)
        assert records, name
        for r in records:
            assert r.wall_s >= 0 and r.group == "thermochron" and r.case == name
            if name == "dodson":
                assert r.error <= r.extra["tolerance_K"], r.method
            elif name == "exhumation_age":
                assert r.error <= 0.03, r.method
            elif name == "aft_linear_cooling":
                assert r.error <= 1e-9 * abs(r.reference), r.method
            else:
                assert r.error < 0.02, r.method


def test_benchmark_paths_cool_and_are_reproducible():
    assert "ages" in BENCHES
    t, T = cooling_paths(8, 50)
    t2, T2 = cooling_paths(8, 50)
    assert t.shape == (50,) and T.shape == (8, 50)
    np.testing.assert_array_equal(T, T2)
    assert np.all(T[:, 0] > T[:, -1] + 300.0) and np.all(T > 0)


def test_surface_sample_paths_follow_the_rock_up_the_geotherm():
    from litholab.column.analytic import steady_geotherm
    from litholab.thermochron import ages
    from litholab.thermochron.tracking import surface_sample_paths
    from litholab.verify.thermochron import exhumation_run

    # a steady geotherm recorded in 3 columns exhuming at 1 mm/yr = 1000 m/Myr (the exhumation_age case)
    p = {"thickness": 125e3, "diffusivity": 2.5 / 3e6, "rate": 1e-3 / 3.15576e7, "top": 273.15, "base": 1573.15,
         "heat_production": 1e-6, "rho_c": 3e6}
    z = np.linspace(0.0, 125e3, 1251)
    geo = steady_geotherm(z, p["thickness"], p["diffusivity"], p["rate"], p["top"], p["base"],
                          p["heat_production"], p["rho_c"])
    age_direct, _, info = exhumation_run("ahe", 2001)
    t = np.linspace(0.0, info["duration_myr"], 2001)
    T = np.broadcast_to(geo, (t.size, 3, z.size))
    depth, temp, deep = surface_sample_paths(t, z, T, np.full(t.size - 1, 1000.0))
    assert not deep.any()
    np.testing.assert_allclose(depth[:, 0], info["start_depth_m"], rtol=1e-9)
    a = ages("ahe", t, temp)
    np.testing.assert_allclose(a, age_direct, rtol=1e-4)   # nodes every 100 m: interpolation error only
