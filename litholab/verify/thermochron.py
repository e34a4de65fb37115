"""Verification of the thermochronometers (``litholab verify thermochron``).

Cases (``CASES``), each returning records in the shared format:

* ``dodson``: Dodson's (1973) closure temperature from the formula against the
  published numbers for linear cooling with a = 60 um (AHe, Farley 2000:
  51.8 / 66.5 / 82.6 degC at 1 / 10 / 100 K/Myr; ZHe, Reiners et al. 2004:
  182.9 degC at 10 K/Myr), and the age-equation solver's effective closure
  temperature against the formula's: for cooling linear in T, ``T_end + rate x
  age`` (tolerance 2 K; Dodson's formula assumes 1/T linear in time, which
  alone accounts for about 1 K), and for cooling linear in 1/T, T at the age
  (tolerance 0.5 K).
* ``radial_convergence``: a grain held at one temperature for a tenth of its
  diffusion time ``a^2 / D``, sphere and cylinder, against the analytic bulk
  age of the age equation (eigenfunction series); error against the number of
  radial volumes, observed order near 2. And a smooth path, AHe on linear
  cooling at 10 K/Myr from 200 degC into the cold, on the default graded cells
  and on uniform ones, against the Richardson extrapolation of the two finest
  graded runs: the order and the error at the default node count (the late,
  sub-cell boundary layer at the grain surface makes uniform cells first
  order).
* ``coarse_path``: linear cooling at 1, 10 and 100 K/Myr (from 300 degC; the
  muscovite from 700 degC) given by its two end points and by 100 points,
  against the same path sampled every 0.02 K, for every registered system
  (tolerance 0.5 %); ``extra`` keeps the age without the temperature
  subdivision (``max_temperature_step = inf``; for AFT also without the time
  grading and with the left sum, the scheme before issue 23) against the fine
  path computed the same way. Isothermal 20 Myr holds given by two points are
  recorded beside them (same tolerance).
* ``aft_convention``: the default AFT ages against pyFTracks' ``Ketcham2007``
  (``calculate_age``, the Durango standard 0.893, rmr0 = 0.84) on linear,
  isothermal and reheating paths (tolerance 1 %); needs the ``verify`` extra
  (``pip install litholab[verify]``; without it one record with ``extra.skipped``
  and a NaN error). pyFTracks' mean track length is the
  unprojected mean (Ketcham et al. 1999's conversion), litholab's the c-axis
  projection: both are kept in ``extra``, not compared.
* ``exhumation_age``: a sample exhumed at 1 mm/yr through the steady geotherm
  of the column verification (``litholab.column.analytic.steady_geotherm``);
  the age against the depth of the closure isotherm (Dodson's Tc at the local
  cooling rate) divided by the exhumation rate (tolerance 3 %).
* ``aft_linear_cooling``: the Ketcham et al. (2007) AFT model on the linear
  cooling paths of Thermochron.jl's test suite (``test/testfissiontrack.jl``,
  its ``Ketcham2007FC`` with rmr0 = 0.8573573 and l0 = 16.38 um, 1-Myr
  isothermal intervals, no standard normalisation): mean track length at
  10 K/Myr (14.538333 um) and ages at 0.5, 1 and 2 K/Myr.
* ``ft_sphere`` (:mod:`litholab.verify.alpha`): Farley et al. (1996)'s Ft of a
  sphere against a Monte Carlo of alpha ejection (tolerance 0.5 %).
* ``detrital_pdf`` (:mod:`litholab.verify.detrital`): two zones of steady
  erosion in one catchment; the detrital density's mode weights against the
  sediment each zone supplies.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq
from scipy.special import jn_zeros

from litholab.column.analytic import steady_geotherm
from litholab.registry import names
from litholab.thermochron import aft_ages, diffusion_ages, system
from litholab.thermochron._paths import GAS_CONSTANT, SECONDS_PER_MYR

from .report import Record, timed

GROUP = "thermochron"
ZERO_CELSIUS = 273.15


def warm_up() -> None:
    """Compile the numba kernels once, so that no record's wall time includes JIT loading."""
    t = np.linspace(0.0, 1.0, 3)
    T = np.full(3, 300.0)
    for name in ("ahe", "mar"):
        system(name).ages(t, T)
    aft_ages(t, T)


# --- dodson ---------------------------------------------------------------------------------------

#: (system, cooling rate K/Myr, published closure temperature degC), a = 60 um.
DODSON_REFERENCES = [("ahe", 1.0, 51.8), ("ahe", 10.0, 66.5), ("ahe", 100.0, 82.6), ("zhe", 10.0, 182.9)]


def linear_cooling(rate: float, start: float, end: float = ZERO_CELSIUS, steps: int = 2001):
    """Time (Myr) and temperature (K) of linear cooling at ``rate`` (K/Myr) from ``start`` to ``end`` (K)."""
    duration = (start - end) / rate
    t = np.linspace(0.0, duration, steps)
    return t, start - rate * t


def effective_closure(name: str, rate: float, radius: float = 60e-6, nodes: int = 160, steps: int = 2001,
                      path: str = "linear"):
    """The solver's closure temperature (K) for cooling at ``rate`` (K/Myr) from ``Tc + 150 K`` to 0 degC.

    ``path="linear"``: T linear in time, effective Tc = ``T_end + rate x age``.
    ``path="inverse"``: 1/T linear in time with ``dT/dt = rate`` at the formula's Tc (Dodson's own
    assumption), effective Tc = T at ``t_end - age``. Returns ``(Tc_effective, age in Myr)``.
    """
    member = system(name)
    tc = member.closure_temperature(rate, radius=radius)
    start = tc + 150.0
    if path == "linear":
        t, T = linear_cooling(rate, start, steps=steps)
        age = float(member.ages(t, T, radius=radius, nodes=nodes)[0])
        return T[-1] + rate * age, age
    eta = rate / tc**2  # d(1/T)/dt (1/K/Myr)
    duration = (1.0 / ZERO_CELSIUS - 1.0 / start) / eta
    t = np.linspace(0.0, duration, steps)
    T = 1.0 / (1.0 / start + eta * t)
    age = float(member.ages(t, T, radius=radius, nodes=nodes)[0])
    return 1.0 / (1.0 / start + eta * (duration - age)), age


def dodson_case(quick: bool) -> list[Record]:
    """Closure temperatures: the formula against published numbers, the solver against the formula."""
    warm_up()
    records = []
    nodes = 160
    for name, rate, published in DODSON_REFERENCES:
        member = system(name)
        tc, wall = timed(member.closure_temperature, rate, radius=60e-6)
        records.append(Record(
            case="dodson", group=GROUP, method=f"formula/{name}/{rate:g}K_per_Myr", resolution=0,
            metric="closure_temperature_degC", value=tc - ZERO_CELSIUS, reference=published,
            error=abs(tc - ZERO_CELSIUS - published), wall_s=wall,
            extra={"h": None, "radius_m": 60e-6, "geometry": member.geometry, "tolerance_K": 0.05,
                   "source": member.source}))
        for path, label, tolerance in (("linear", "linear_T", 2.0), ("inverse", "linear_inverse_T", 0.5)):
            (eff, age), wall = timed(effective_closure, name, rate, nodes=nodes, path=path)
            records.append(Record(
                case="dodson", group=GROUP, method=f"solver/{label}/{name}/{rate:g}K_per_Myr", resolution=nodes,
                metric="closure_temperature_degC", value=eff - ZERO_CELSIUS, reference=tc - ZERO_CELSIUS,
                error=abs(eff - tc), wall_s=wall,
                extra={"age_myr": age, "tolerance_K": tolerance, "time_steps": 2000,
                       "path": f"{label.replace('_', ' ')} cooling from Tc + 150 K to 0 degC"}))
    return records


# --- radial_convergence ---------------------------------------------------------------------------

def isothermal_bulk_age(tau: float, geometry: str, terms: int = 200) -> float:
    """Analytic bulk age, in units of ``a^2 / D``, after dimensionless time ``tau = D t / a^2`` at constant D.

    Sphere: ``1/15 - sum 6 / (n pi)^4 exp(-(n pi)^2 tau)``; cylinder: ``1/8 - sum 4 / j_n^4 exp(-j_n^2 tau)``
    with ``j_n`` the zeros of ``J0`` (the age equation from ``A = 0``, ``A(a) = 0``).
    """
    if geometry == "sphere":
        lam = np.arange(1, terms + 1) * np.pi
        return float(1.0 / 15.0 - np.sum(6.0 / lam**4 * np.exp(-lam**2 * tau)))
    if geometry == "cylinder":
        lam = jn_zeros(0, terms)
        return float(1.0 / 8.0 - np.sum(4.0 / lam**4 * np.exp(-lam**2 * tau)))
    raise ValueError(f"geometry must be 'sphere' or 'cylinder', got {geometry!r}")


#: Holding set-up: AHe kinetics, a = 60 um, 90 degC, tau = D t / a^2.
HOLD = {"temperature": ZERO_CELSIUS + 90.0, "radius": 60e-6, "tau": 0.1, "steps": 4001}


def hold_run(geometry: str, nodes: int) -> tuple[float, float]:
    """Bulk age (Myr) after the holding of :data:`HOLD`, and the analytic one."""
    p = HOLD
    ahe = system("ahe")
    d = ahe.diffusivity * np.exp(-ahe.activation_energy / (GAS_CONSTANT * p["temperature"]))
    scale = p["radius"] ** 2 / d / SECONDS_PER_MYR  # a^2 / D in Myr
    t = np.linspace(0.0, p["tau"] * scale, p["steps"])
    age = float(diffusion_ages(t, np.full(t.size, p["temperature"]), activation_energy=ahe.activation_energy,
                               diffusivity=ahe.diffusivity, radius=p["radius"], geometry=geometry,
                               nodes=nodes)[0])
    return age, isothermal_bulk_age(p["tau"], geometry) * scale


def cooling_self_convergence(nodes_list, grading: float | None = None) -> list[float]:
    """AHe ages (Myr) of 10 K/Myr cooling from 200 to 0 degC on ``nodes_list`` radial volumes."""
    t, T = linear_cooling(10.0, ZERO_CELSIUS + 200.0, steps=4001)
    options = {} if grading is None else {"grading": grading}
    return [float(system("ahe").ages(t, T, nodes=n, **options)[0]) for n in nodes_list]


#: Radial resolutions of the smooth cooling path; the reference extrapolates from the two finest.
COOLING_NODES = [10, 20, 40, 80, 160, 320, 640]


def radial_convergence_case(quick: bool) -> list[Record]:
    """Isothermal holding against the analytic series, and a smooth cooling path against its extrapolation."""
    warm_up()
    resolutions = [10, 20, 40, 80] if quick else [10, 20, 40, 80, 160]
    records = []
    for geometry in ("sphere", "cylinder"):
        previous = None
        for n in resolutions:
            (age, ref), wall = timed(hold_run, geometry, n)
            error = abs(age - ref) / ref
            order = None if previous is None else float(np.log2(previous / error))
            previous = error
            records.append(Record(
                case="radial_convergence", group=GROUP, method=f"crank-nicolson/{geometry}", resolution=n,
                metric="bulk_age_rel", value=age, reference=ref, error=error, order=order, wall_s=wall,
                extra={"h": 1.0 / n, "tau": HOLD["tau"], "temperature_K": HOLD["temperature"],
                       "time_steps": HOLD["steps"] - 1}))
    # the smooth path: Richardson extrapolation (order 2) of the two finest graded runs
    timings = {}
    ages = {}
    for label, grading in (("graded", None), ("uniform", 1.0)):
        ages[label] = []
        timings[label] = []
        for n in COOLING_NODES:
            a, wall = timed(cooling_self_convergence, [n], grading)
            ages[label].append(a[0])
            timings[label].append(wall)
    fine, finer = ages["graded"][-2], ages["graded"][-1]
    reference = finer + (finer - fine) / 3.0
    for label in ("graded", "uniform"):
        errors = [abs(a - reference) / reference for a in ages[label]]
        for i, n in enumerate(COOLING_NODES[:-1] if label == "graded" else COOLING_NODES):
            order = None if i == 0 else float(np.log2(errors[i - 1] / errors[i]))
            records.append(Record(
                case="radial_convergence", group=GROUP, method=f"crank-nicolson/sphere/cooling/{label}",
                resolution=n, metric="bulk_age_rel", value=ages[label][i], reference=reference, error=errors[i],
                order=order, wall_s=timings[label][i],
                extra={"path": "AHe, 10 K/Myr, 200 -> 0 degC, 4000 steps",
                       "grading": "faces 1 - (1 - i/n)^2" if label == "graded" else "uniform",
                       "reference": f"Richardson (order 2) from graded {COOLING_NODES[-2]} and "
                                    f"{COOLING_NODES[-1]} cells", "default_nodes": n == 40}))
    return records


# --- coarse_path ----------------------------------------------------------------------------------

#: Linear cooling starts (K) per system; cooling to 0 degC.
COARSE_START = {"ahe": ZERO_CELSIUS + 300.0, "zhe": ZERO_CELSIUS + 300.0, "aft": ZERO_CELSIUS + 300.0,
                "mar": ZERO_CELSIUS + 700.0}
#: Isothermal holds (system, degC) of 20 Myr given by their two end points.
COARSE_HOLDS = [("ahe", 60.0), ("zhe", 180.0), ("aft", 90.0)]
COARSE_TOLERANCE = 0.005


def unsubdivided(name: str) -> dict:
    """The options that switch a system's internal subdivision off (the scheme before issue 23)."""
    if name == "aft":
        return {"max_temperature_step": np.inf, "max_time_growth": np.inf, "quadrature": "left"}
    return {"max_temperature_step": np.inf}


def coarse_path_case(quick: bool) -> list[Record]:
    """Two-point and 100-point linear paths against the finely sampled path; isothermal holds beside them."""
    warm_up()
    records = []
    for name in names("thermochronometer"):
        member = system(name)
        start = COARSE_START.get(name, ZERO_CELSIUS + 300.0)
        for rate in (1.0, 10.0, 100.0):
            duration = (start - ZERO_CELSIUS) / rate
            fine_t = np.linspace(0.0, duration, int(round((start - ZERO_CELSIUS) / 0.02)) + 1)
            fine, fine_wall = timed(member.ages, fine_t, start - rate * fine_t)
            raw_fine = member.ages(fine_t, start - rate * fine_t, **unsubdivided(name))[0]
            for points in (2, 100):
                t = np.linspace(0.0, duration, points)
                age, wall = timed(member.ages, t, start - rate * t)
                before = float(member.ages(t, start - rate * t, **unsubdivided(name))[0])
                records.append(Record(
                    case="coarse_path", group=GROUP, method=f"{name}/{points}_points/linear/{rate:g}K_per_Myr",
                    resolution=points,
                    metric="age_rel", value=float(age[0]), reference=float(fine[0]),
                    error=abs(float(age[0]) - float(fine[0])) / float(fine[0]), wall_s=wall,
                    extra={"tolerance_rel": COARSE_TOLERANCE, "start_K": start, "end_K": ZERO_CELSIUS,
                           "fine_points": int(fine_t.size), "fine_wall_s": fine_wall,
                           "unsubdivided_age_myr": before,
                           "unsubdivided_error_rel": abs(before - raw_fine) / raw_fine}))
    for name, celsius in COARSE_HOLDS:
        member = system(name)
        fine_t = np.linspace(0.0, 20.0, 20001)
        fine = float(member.ages(fine_t, np.full(fine_t.size, ZERO_CELSIUS + celsius))[0])
        age, wall = timed(member.ages, [0.0, 20.0], [ZERO_CELSIUS + celsius] * 2)
        before = float(member.ages([0.0, 20.0], [ZERO_CELSIUS + celsius] * 2, **unsubdivided(name))[0])
        records.append(Record(
            case="coarse_path", group=GROUP, method=f"{name}/2_points/hold/{celsius:g}degC", resolution=2,
            metric="age_rel",
            value=float(age[0]), reference=fine, error=abs(float(age[0]) - fine) / fine, wall_s=wall,
            extra={"tolerance_rel": COARSE_TOLERANCE, "duration_myr": 20.0, "fine_points": 20001,
                   "unsubdivided_age_myr": before}))
    return records


# --- aft_convention -------------------------------------------------------------------------------

#: Paths in pyFTracks' convention (time in Ma before present, oldest last; temperature in K), with a label.
AFT_CONVENTION_PATHS = [
    ("linear/1K_per_Myr", [0.0, 200.0], [ZERO_CELSIUS, ZERO_CELSIUS + 200.0]),
    ("linear/10K_per_Myr", [0.0, 20.0], [ZERO_CELSIUS, ZERO_CELSIUS + 200.0]),
    ("linear/100K_per_Myr", [0.0, 2.0], [ZERO_CELSIUS, ZERO_CELSIUS + 200.0]),
    ("hold/20degC", [0.0, 100.0], [ZERO_CELSIUS + 20.0, ZERO_CELSIUS + 20.0]),
    ("hold/60degC", [0.0, 100.0], [ZERO_CELSIUS + 60.0, ZERO_CELSIUS + 60.0]),
    ("reheating/readme", [0.0, 43.0, 44.0, 100.0], [283.0, 283.0, 403.0, 403.0]),
]
AFT_CONVENTION_TOLERANCE = 0.01


def pyftracks_age(time_ma, temperature):
    """pyFTracks' ``Ketcham2007`` age (Myr) and mean track length (um) for rmr0 = 0.84 and l0 = 16.38 um."""
    import pyFTracks

    history = pyFTracks.ThermalHistory(time=[float(x) for x in time_ma], temperature=[float(x) for x in temperature])
    # Dpar 1.75 um gives rmr0 = 0.84 (pyFTracks' rmr0 entry point fails to call its lambda in 0.2.8)
    model = pyFTracks.Ketcham2007({"ETCH_PIT_LENGTH": 1.75})
    model.history = history
    _, age, _ = model.calculate_age(track_l0=16.38)
    return float(age), float(model.MTL), int(len(history.time))


def aft_convention_case(quick: bool) -> list[Record]:
    """Default AFT ages against pyFTracks (the verify extra) on linear, isothermal and reheating paths."""
    warm_up()
    try:
        import pyFTracks  # noqa: F401
    except ImportError:
        # not installed: one record that says so, so that the rest of a verify run goes on
        return [Record(case="aft_convention", group=GROUP, method="ketcham2007/durango/skipped", resolution=0,
                       metric="age_rel", value=None, reference=None, error=float("nan"), wall_s=0.0,
                       extra={"skipped": "pyFTracks is not installed: pip install 'litholab[verify]'",
                              "tolerance_rel": AFT_CONVENTION_TOLERANCE})]
    records = []
    for label, time_ma, temperature in AFT_CONVENTION_PATHS:
        time_ma = np.asarray(time_ma, dtype=float)
        t = (time_ma.max() - time_ma)[::-1]
        T = np.asarray(temperature, dtype=float)[::-1]
        (age, mtl), wall = timed(aft_ages, t, T)
        (ref, ref_mtl, ref_nodes), ref_wall = timed(pyftracks_age, time_ma, temperature)
        records.append(Record(
            case="aft_convention", group=GROUP, method=f"ketcham2007/durango/{label}", resolution=int(t.size),
            metric="age_rel", value=float(age[0]), reference=ref, error=abs(float(age[0]) - ref) / ref, wall_s=wall,
            extra={"tolerance_rel": AFT_CONVENTION_TOLERANCE, "rmr0": 0.84, "l0_um": 16.38,
                   "standard_density": 0.893, "mean_track_length_um": float(mtl[0]),
                   "pyftracks_mean_length_um": ref_mtl, "pyftracks_nodes": ref_nodes, "pyftracks_wall_s": ref_wall,
                   "raw_convention_age_myr": float(aft_ages(t, T, convention="raw")[0][0]),
                   "reference": "pyFTracks 0.2.8 Ketcham2007.calculate_age (std_length_reduction 0.893)"}))
    return records


# --- exhumation_age -------------------------------------------------------------------------------

def _column_setup():
    from .column import STEADY  # the column verification's steady geotherm

    p = dict(STEADY)
    p["diffusivity"] = p["conductivity"] / (p["density"] * p["heat_capacity"])
    p["rho_c"] = p["density"] * p["heat_capacity"]
    return p


def geotherm(z, p):
    """The column verification's steady geotherm T(z) (K) at depth ``z`` (m)."""
    return steady_geotherm(z, p["thickness"], p["diffusivity"], p["rate"], p["top"], p["base"],
                           p["heat_production"], p["rho_c"])


def closure_depth(name: str, p, radius: float | None = None) -> tuple[float, float, float]:
    """Depth (m) of the closure isotherm, its Tc (K) and the cooling rate there (K/Myr), by fixed point."""
    member = system(name)
    rate_myr = p["rate"] * SECONDS_PER_MYR  # m/Myr
    z = 1.0e3
    for _ in range(100):
        dz = 1.0
        gradient = float((geotherm(z + dz, p) - geotherm(z - dz, p)) / (2 * dz))  # K/m
        cooling = gradient * rate_myr
        tc = member.closure_temperature(cooling, radius=radius)
        z_new = brentq(lambda zz: float(geotherm(zz, p)) - tc, 0.0, p["thickness"])
        if abs(z_new - z) < 1e-3:
            z = z_new
            break
        z = z_new
    return z, tc, cooling


def exhumation_run(name: str, steps: int, nodes: int = 40):
    """Age (Myr) of a sample exhumed from where T = Tc + 150 K to the surface, and the reference age."""
    p = _column_setup()
    z_c, tc, cooling = closure_depth(name, p)
    z0 = brentq(lambda zz: float(geotherm(zz, p)) - (tc + 150.0), 0.0, p["thickness"])
    rate_myr = p["rate"] * SECONDS_PER_MYR
    duration = z0 / rate_myr
    t = np.linspace(0.0, duration, steps)
    depth = z0 - rate_myr * t
    T = geotherm(np.maximum(depth, 0.0), p)
    age = float(system(name).ages(t, T, nodes=nodes)[0])
    return age, z_c / rate_myr, {"closure_depth_m": z_c, "closure_temperature_K": tc, "cooling_K_per_Myr": cooling,
                                 "start_depth_m": z0, "duration_myr": duration}


def exhumation_age_case(quick: bool) -> list[Record]:
    """Steady exhumation through the steady geotherm: age against closure depth / rate."""
    warm_up()
    records = []
    steps = 2001
    for name in ("ahe", "zhe", "mar"):
        (age, ref, info), wall = timed(exhumation_run, name, steps)
        records.append(Record(
            case="exhumation_age", group=GROUP, method=name, resolution=40, metric="age_rel", value=age,
            reference=ref, error=abs(age - ref) / ref, wall_s=wall,
            extra={**info, "tolerance_rel": 0.03, "rate_mm_per_yr": 1.0, "time_steps": steps - 1,
                   "geotherm": "litholab.verify.column.STEADY (with heat production)"}))
    return records


# --- aft_linear_cooling ---------------------------------------------------------------------------

#: Thermochron.jl's Ketcham2007FC test apatite (F = 1.75, Cl = 0.01, OH = 0.24 apfu).
THERMOCHRON_JL_RMR0 = 0.8573573076438294
#: Thermochron.jl's ``modelage`` on the intervals given: the raw sum (no age standard), the left sum over
#: birth time, and no subdivision of the path.
THERMOCHRON_JL_OPTIONS = {"convention": "raw", "quadrature": "left", "max_temperature_step": np.inf,
                          "max_time_growth": np.inf}


def interval_path(interval_temperatures_degC):
    """Nodes (Myr, K) of a path of 1-Myr intervals whose mean temperatures are the given ones (linear paths)."""
    Ts = np.asarray(interval_temperatures_degC, dtype=float)
    first = Ts[0] + 0.5 * (Ts[0] - Ts[1])
    last = Ts[-1] - 0.5 * (Ts[-2] - Ts[-1])
    nodes = np.concatenate([[first], 0.5 * (Ts[1:] + Ts[:-1]), [last]])
    return np.arange(Ts.size + 1, dtype=float), nodes + ZERO_CELSIUS


#: (label, interval temperatures degC oldest first, metric, Thermochron.jl value).
AFT_REFERENCES = [
    ("mtl/10K_per_Myr", np.arange(20, 0, -1) * 10.0, "mean_track_length_um", 14.538333058948192),
    ("age/0.5K_per_Myr", np.arange(200, 0, -1) / 2.0, "age_myr", 127.60575486065872),
    ("age/1K_per_Myr", np.arange(100, 0, -1) * 1.0, "age_myr", 67.87471588034019),
    ("age/2K_per_Myr", np.arange(200, 0, -1) * 2.0, "age_myr", 35.79582640096202),
]


def aft_linear_cooling_case(quick: bool) -> list[Record]:
    """Ketcham et al. (2007) AFT ages and mean track length against Thermochron.jl's published test values."""
    warm_up()
    records = []
    for label, temps, metric, ref in AFT_REFERENCES:
        t, T = interval_path(temps)
        (age, mtl), wall = timed(aft_ages, t, T, rmr0=THERMOCHRON_JL_RMR0, **THERMOCHRON_JL_OPTIONS)
        value = float(mtl[0] if metric.startswith("mean") else age[0])
        extra = {"rmr0": THERMOCHRON_JL_RMR0, "l0_um": 16.38, "interval_myr": 1.0, **THERMOCHRON_JL_OPTIONS,
                 "reference": "Thermochron.jl test/testfissiontrack.jl (Ketcham2007FC)"}
        if metric.startswith("mean"):
            extra["age_myr"] = float(age[0])
            fine_t, fine_T = linear_cooling(10.0, ZERO_CELSIUS + 205.0, end=ZERO_CELSIUS + 5.0, steps=201)
            fine_age, fine_mtl = aft_ages(fine_t, fine_T, rmr0=THERMOCHRON_JL_RMR0, **THERMOCHRON_JL_OPTIONS)
            extra["fine_0.1Myr"] = {"age_myr": float(fine_age[0]), "mean_track_length_um": float(fine_mtl[0])}
        else:
            extra["mean_track_length_um"] = float(mtl[0])
        records.append(Record(
            case="aft_linear_cooling", group=GROUP, method=f"ketcham2007/{label}", resolution=int(temps.size),
            metric=metric, value=value, reference=ref, error=abs(value - ref), wall_s=wall, extra=extra))
    return records


CASES = {
    "dodson": dodson_case,
    "radial_convergence": radial_convergence_case,
    "exhumation_age": exhumation_age_case,
    "aft_linear_cooling": aft_linear_cooling_case,
    "coarse_path": coarse_path_case,
    "aft_convention": aft_convention_case,
}

from .alpha import CASES as _ALPHA  # noqa: E402  (alpha ejection, its own module)
from .detrital import CASES as _DETRITAL  # noqa: E402  (the detrital distributions, their own module)

CASES.update({**_DETRITAL, **_ALPHA})
