"""Alpha ejection's retained fraction (group ``thermochron``, case ``ft_sphere``).

Farley et al. (1996)'s closed form for a sphere with uniform parents,
``Ft = 1 - 3 S / 4 R + S^3 / 16 R^3``
(:func:`litholab.thermochron.alpha_ejection.ft_sphere`), against an
independent Monte Carlo of the same geometry (uniform start points,
isotropic directions, one stopping distance;
:func:`~litholab.thermochron.alpha_ejection.ft_monte_carlo`, seeded, its
standard error recorded with each record) for the four parents of apatite and
zircon (Ketcham et al. 2011's stopping distances) in grains of 30, 60 and
100 um (tolerance 0.5 %, the issue's).
"""

from __future__ import annotations

from functools import partial

from .report import Record, timed

GROUP = "thermochron"
_record = partial(Record.of, GROUP)

#: Grain radii (um) and alphas per Monte Carlo estimate (quick, full).
FT = dict(radii=(30.0, 60.0, 100.0), alphas=(500_000, 2_000_000))


def ft_sphere_case(quick: bool) -> list[Record]:
    """Ft of a sphere in closed form against Monte Carlo, per mineral, parent and radius."""
    from litholab.thermochron.alpha_ejection import STOPPING_DISTANCE_UM, ft_monte_carlo, ft_sphere

    n = FT["alphas"][0 if quick else 1]
    records = []
    for mineral, parents in STOPPING_DISTANCE_UM.items():
        for isotope, s in parents.items():
            for k, r in enumerate(FT["radii"]):
                (exact, mc), wall = timed(lambda: (float(ft_sphere(r, s)), ft_monte_carlo(r, s, n=n, seed=k)))
                records.append(_record("ft_sphere", f"{mineral}/{isotope}", (int(r),), "ft", exact, mc,
                                       abs(exact - mc) / mc, wall, stopping_distance_um=s, alphas=n,
                                       standard_error=(mc * (1 - mc) / n) ** 0.5))
    return records


CASES = {"ft_sphere": ft_sphere_case}
