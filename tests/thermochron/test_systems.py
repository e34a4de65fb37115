"""Thermochronometer systems against their formulas, limits and independent references."""

from __future__ import annotations

import numpy as np
import pytest

from litholab.parallel import ParallelPolicy
from litholab.registry import names
from litholab.thermochron import aft_ages, ages, closure_temperature, diffusion_ages, steady_bulk_age, system
from litholab.thermochron._paths import GAS_CONSTANT
from litholab.thermochron.diffusion import radial_operator
from litholab.thermochron.fission_track import KETCHAM_2007, reduced_density, reduced_length, rmr0_from_dpar

C = 273.15
MYR = 1e6 * 365.25 * 24 * 3600.0


def test_registry_has_the_four_systems_with_field_names():
    assert names("thermochronometer")[:4] == ("ahe", "zhe", "mar", "aft")
    assert system("ahe").field_name == "apatite_he__age"
    assert system("zhe").field_name == "zircon_he__age"
    assert system("mar").field_name == "muscovite_ar__age"
    assert system("mar").geometry == "cylinder"
    assert system("aft").length_field_name == "apatite_ft__mean_track_length"


@pytest.mark.parametrize("name, rate, expected", [("ahe", 1.0, 51.8), ("ahe", 10.0, 66.5), ("ahe", 100.0, 82.6),
                                                  ("zhe", 10.0, 182.9)])
def test_dodson_closure_temperatures(name, rate, expected):
    assert closure_temperature(name, rate) - C == pytest.approx(expected, abs=0.05)


def test_dodson_solves_its_implicit_equation_for_every_geometry():
    from litholab.thermochron.dodson import DODSON_A
    from litholab.thermochron.dodson import closure_temperature as tc_fn

    ea, d0, a, rate = 150e3, 1e-3, 50e-6, 5.0
    for geometry, factor in DODSON_A.items():
        tc = tc_fn(ea, d0, a, rate, geometry)
        tau = GAS_CONSTANT * tc**2 / (ea * rate / MYR)
        assert tc == pytest.approx(ea / GAS_CONSTANT / np.log(factor * tau * d0 / a**2), rel=1e-12)
    # vectorised over cooling rates, and faster cooling closes hotter
    tcs = tc_fn(ea, d0, a, np.array([1.0, 10.0, 100.0]))
    assert np.all(np.diff(tcs) > 0)


def test_muscovite_closure_is_near_harrison_2009():
    # Harrison et al. (2009) quote Tc = 425 degC for a 100 um cylinder at 10 K/Myr and 10 kbar
    assert closure_temperature("mar", 10.0) - C == pytest.approx(425.0, abs=10.0)


@pytest.mark.parametrize("name", ["ahe", "zhe", "mar"])
def test_cold_grain_gives_the_accumulation_age(name):
    """Cold, a grain keeps nearly all its daughters: the age is the exact series' (the sub-micron boundary
    layer at the surface resolved by the graded cells), within 1 % of the duration."""
    from litholab.verify.thermochron import isothermal_bulk_age

    member = system(name)
    t = np.linspace(0.0, 50.0, 201)
    d = member.diffusivity * np.exp(-member.activation_energy / (GAS_CONSTANT * C))
    scale = member.radius**2 / d / MYR
    age = ages(name, t, np.full(t.size, C + 0.0))[0]
    if 50.0 / scale > 1e-10:   # the series resolves the loss (a Fourier number above round-off)
        assert age == pytest.approx(isothermal_bulk_age(50.0 / scale, member.geometry, terms=200000) * scale,
                                    rel=1e-3)
    assert age == pytest.approx(50.0, rel=1e-2)


@pytest.mark.parametrize("name, hot", [("ahe", 200.0), ("zhe", 350.0), ("mar", 650.0)])
def test_hot_grain_has_no_age(name, hot):
    """Held hot, the age is the tiny steady age of the age equation, far below the duration."""
    member = system(name)
    t = np.linspace(0.0, 50.0, 201)
    age = ages(name, t, np.full(t.size, C + hot), nodes=80)[0]
    d = member.diffusivity * np.exp(-member.activation_energy / (GAS_CONSTANT * (C + hot)))
    assert age == pytest.approx(steady_bulk_age(d, member.radius, member.geometry), rel=1e-3)
    assert age < 1e-3 * 50.0


@pytest.mark.parametrize("geometry", ["sphere", "cylinder", "plane"])
def test_steady_state_bulk_age_matches_the_analytic_one(geometry):
    T, a, ea, d0 = C + 90.0, 60e-6, 138e3, 50e-4
    d = d0 * np.exp(-ea / (GAS_CONSTANT * T))
    ref = steady_bulk_age(d, a, geometry)
    t = np.linspace(0.0, 30.0 * a**2 / d / MYR, 601)   # thirty diffusion times
    age = diffusion_ages(t, np.full(t.size, T), activation_energy=ea, diffusivity=d0, radius=a,
                         geometry=geometry, nodes=80)[0]
    assert age == pytest.approx(ref, rel=5e-4)


def test_cylinder_bulk_uses_the_r_weight_not_the_sphere_weight():
    """The steady cylinder profile (a^2 - r^2) / (4 D) averages to a^2 / (8 D) with weight r;
    the sphere's weight r^2 (Pecube's cylinder case) would give a^2 / (10 D), 20 % younger."""
    T, a, ea, d0 = C + 90.0, 60e-6, 138e3, 50e-4
    d = d0 * np.exp(-ea / (GAS_CONSTANT * T))
    t = np.linspace(0.0, 30.0 * a**2 / d / MYR, 601)
    age, profile, centre = diffusion_ages(t, np.full(t.size, T), activation_energy=ea, diffusivity=d0, radius=a,
                                          geometry="cylinder", nodes=80, grading=1.0, return_profile=True)
    right = a**2 / (8.0 * d) / MYR
    wrong = a**2 / (10.0 * d) / MYR
    assert age[0] == pytest.approx(right, rel=5e-4)
    sphere_weighted = np.sum(profile[0] * centre**2) / np.sum(centre**2)
    assert sphere_weighted == pytest.approx(wrong, rel=5e-3)
    assert abs(age[0] - wrong) / wrong > 0.2


def test_radial_operator_volumes_are_the_geometry_weights():
    for geometry, total in (("sphere", 1.0 / 3.0), ("cylinder", 0.5), ("plane", 1.0)):
        _, lower, upper, volume = radial_operator(16, geometry)
        assert volume.sum() == pytest.approx(total, rel=1e-14)
        assert lower[0] == 0.0


def test_radial_convergence_is_second_order_against_the_series():
    from litholab.verify.thermochron import hold_run

    for geometry in ("sphere", "cylinder"):
        errors = []
        for n in (10, 20, 40):
            age, ref = hold_run(geometry, n)
            errors.append(abs(age - ref) / ref)
        orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
        assert np.all((orders > 1.8) & (orders < 2.2)), orders


def test_dodson_effective_closure_of_the_solver():
    from litholab.verify.thermochron import effective_closure

    for name in ("ahe", "zhe"):
        tc = closure_temperature(name, 10.0)
        eff_inverse, _ = effective_closure(name, 10.0, path="inverse")
        eff_linear, _ = effective_closure(name, 10.0, path="linear")
        assert abs(eff_inverse - tc) < 0.5
        assert abs(eff_linear - tc) < 2.0


def test_batches_equal_single_paths_and_the_parallel_path():
    rng = np.random.default_rng(1)
    t = np.linspace(0.0, 20.0, 101)
    T = C + 150.0 - 7.0 * t[None, :] + rng.uniform(-5, 5, (6, 1))
    for name in ("ahe", "aft"):
        batch = ages(name, t, T)
        single = np.array([ages(name, t, T[i])[0] for i in range(6)])
        rows = ages(name, np.repeat(t[None, :], 6, axis=0), T)
        par = ages(name, t, T, parallel=ParallelPolicy(min_nodes=0))
        np.testing.assert_allclose(batch, single, rtol=1e-13)
        np.testing.assert_allclose(rows, single, rtol=1e-13)
        np.testing.assert_allclose(par, single, rtol=1e-13)


def test_ketcham_2007_reduced_lengths_match_thermochron_jl():
    c = KETCHAM_2007
    for T, ref in ((0, 0.9749628064438557), (10, 0.9701964063931915), (100, 0.8759898250381366),
                   (200, 0.5928200145772959), (500, 0.016540366949720275)):
        assert reduced_length(MYR, T + C, c["C0"], c["C1"], c["C2"], c["C3"], c["alpha"]) == pytest.approx(ref,
                                                                                                        rel=1e-12)
    assert reduced_density(0.8759898250381366) == pytest.approx(0.8015837200610186, rel=1e-12)
    assert reduced_density(0.5) == 0.0


def test_aft_ages_and_lengths_match_thermochron_jl():
    from litholab.verify.thermochron import AFT_REFERENCES, THERMOCHRON_JL_OPTIONS, THERMOCHRON_JL_RMR0, interval_path

    for label, temps, metric, ref in AFT_REFERENCES:
        t, T = interval_path(temps)
        age, mtl = aft_ages(t, T, rmr0=THERMOCHRON_JL_RMR0, **THERMOCHRON_JL_OPTIONS)
        value = mtl[0] if metric.startswith("mean") else age[0]
        assert value == pytest.approx(ref, rel=1e-10), label
    # isothermal residence (Thermochron.jl): 100 Myr at 75 degC
    age, _ = aft_ages(np.arange(101.0), np.full(101, C + 75.0), rmr0=THERMOCHRON_JL_RMR0, **THERMOCHRON_JL_OPTIONS)
    assert age[0] == pytest.approx(21.6047849747377, rel=1e-10)


def test_aft_hot_is_reset_and_the_standard_normalises():
    t = np.linspace(0.0, 10.0, 101)
    age, mtl = aft_ages(t, np.full(t.size, C + 200.0))
    assert age[0] == 0.0 and np.isnan(mtl[0])
    raw, _ = aft_ages(t, np.full(t.size, C + 10.0), convention="raw")
    norm, _ = aft_ages(t, np.full(t.size, C + 10.0))   # the field's default: the Durango standard
    assert norm[0] == pytest.approx(raw[0] / 0.893, rel=1e-12)
    assert ages("aft", t, np.full(t.size, C + 10.0), convention="raw")[0] == pytest.approx(raw[0], rel=1e-12)
    assert aft_ages(t, np.full(t.size, C + 10.0), standard_density=0.95)[0][0] == pytest.approx(raw[0] / 0.95)
    assert rmr0_from_dpar(1.5) == 0.84 and rmr0_from_dpar(5.0) == 0.0


@pytest.mark.parametrize("call, match", [
    (lambda: ages("ahe", [0.0, 1.0], [300.0, np.nan]), "temperature must be finite"),
    (lambda: ages("ahe", [0.0, 0.0, 1.0], [300.0, 300.0, 300.0]), "time must increase strictly"),
    (lambda: ages("ahe", [0.0, 1.0], [300.0, 300.0], radius=-60e-6), "radius must be > 0"),
    (lambda: ages("he", [0.0, 1.0], [300.0, 300.0]), "system must be one of 'ahe'"),
    (lambda: ages("aft", [0.0, 1.0], [20.0, -5.0]), "temperature must be > 0 K"),
    (lambda: ages("zhe", [0.0, 1.0, 2.0], [300.0, 300.0]), "time must have shape"),
    (lambda: ages("aft", [0.0, 1.0], [300.0, 300.0], rmr0=1.2), "rmr0 must be in"),
    (lambda: diffusion_ages([0.0, 1.0], [300.0, 300.0], activation_energy=1e5, diffusivity=1e-4, radius=1e-4,
                            geometry="cube"), "geometry must be one of"),
    (lambda: diffusion_ages([0.0, 1.0], [300.0, 300.0], activation_energy=1e5, diffusivity=1e-4, radius=1e-4,
                            nodes=1), "nodes must be an integer >= 2"),
    (lambda: closure_temperature("aft", 10.0), "system must be a diffusion system"),
    (lambda: ages("aft", [0.0, 1.0], [300.0, np.nan]), "temperature must be finite"),
    (lambda: ages("aft", [0.0, 2.0, 1.0], [300.0, 300.0, 300.0]), "time must increase strictly"),
    (lambda: ages("zhe", [0.0, np.nan], [300.0, 300.0]), "time must be finite"),
    (lambda: ages("ahe", [0.0, 1.0], [300.0, 300.0], max_temperature_step=0.0), "max_temperature_step must be > 0"),
    (lambda: ages("aft", [0.0, 1.0], [300.0, 300.0], max_temperature_step=np.nan), "max_temperature_step must be"),
    (lambda: ages("aft", [0.0, 1.0], [300.0, 300.0], max_time_growth=-1.0), "max_time_growth must be > 0"),
    (lambda: ages("aft", [0.0, 1.0], [300.0, 300.0], convention="hefty"), "convention must be one of 'durango'"),
    (lambda: ages("aft", [0.0, 1.0], [300.0, 300.0], standard_density=1.5), "standard_density must be in"),
    (lambda: ages("aft", [0.0, 1.0], [300.0, 300.0], quadrature="simpson"), "quadrature must be 'trapezoid'"),
    (lambda: ages("ahe", [0.0, 1.0], [300.0, 300.0], grading=0.5), "grading must be >= 1"),
    (lambda: closure_temperature("ahe", -1.0), "cooling_rate must be > 0"),
])
def test_bad_input_names_the_parameter(call, match):
    with pytest.raises(ValueError, match=match):
        call()


@pytest.mark.parametrize("name, start", [("ahe", 300.0), ("zhe", 300.0), ("mar", 700.0), ("aft", 300.0)])
@pytest.mark.parametrize("rate", [1.0, 10.0, 100.0])
def test_two_end_points_of_a_linear_path_give_the_finely_sampled_age(name, start, rate):
    """Issue 23: the two end points of linear cooling gave AHe/AFT 0 Ma and ZHe 19.93 instead of 18.48 Ma;
    the internal subdivision brings them within 0.5 % of the path sampled every 0.05 K."""
    duration = start / rate
    fine_t = np.linspace(0.0, duration, int(start / 0.05) + 1)
    fine = ages(name, fine_t, C + start - rate * fine_t)[0]
    two = ages(name, [0.0, duration], [C + start, C])[0]
    assert two == pytest.approx(fine, rel=5e-3)
    # finer than the threshold, a path is taken as given: subdividing further changes nothing
    assert ages(name, fine_t, C + start - rate * fine_t, max_temperature_step=np.inf)[0] == pytest.approx(
        fine, rel=1e-12)


def test_ages_aft_accepts_every_aft_ages_option():
    import inspect

    options = set(inspect.signature(aft_ages).parameters) - {"time", "temperature"}
    t = np.linspace(0.0, 30.0, 31)
    T = C + 150.0 - 5.0 * t
    chosen = {"rmr0": 0.8, "kappa": 0.25, "initial_length": 16.0, "convention": "raw", "standard_density": 0.9,
              "max_temperature_step": 1.0, "max_time_growth": 0.2, "quadrature": "left",
              "parallel": ParallelPolicy(min_nodes=0)}
    assert options == set(chosen)
    age, mtl = aft_ages(t, T, **chosen)
    assert ages("aft", t, T, **chosen)[0] == pytest.approx(age[0], rel=1e-13)
    assert system("aft").ages_and_lengths(t, T, **chosen)[1][0] == pytest.approx(mtl[0], rel=1e-13)


def test_aft_default_is_the_durango_calibration():
    """The default divides by the Durango standard's 0.893 (AFTSolve, HeFTy, pyFTracks); raw by name."""
    from litholab.thermochron.fission_track import AGE_CONVENTIONS

    t = np.linspace(0.0, 30.0, 301)
    T = C + 150.0 - 5.0 * t
    default = ages("aft", t, T)[0]
    assert AGE_CONVENTIONS["durango"] == pytest.approx(14.47 / 16.21, abs=5e-4)
    assert ages("aft", t, T, convention="raw")[0] == pytest.approx(0.893 * default, rel=1e-12)
    assert system("aft").convention == "durango"
