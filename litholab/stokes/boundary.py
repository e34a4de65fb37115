"""Velocity and pressure boundary conditions of the staggered Stokes system.

Each side of the box has a :class:`Side`: the velocity component normal to it
is always prescribed (zero by default: an impermeable wall), and the
tangential condition is ``"free_slip"`` (zero tangential shear strain
rate, ``d v_t / d n = 0``), ``"no_slip"`` (tangential velocity prescribed,
zero by default; a moving wall drives Couette flow) or ``"friction"``
(Coulomb friction on the wall: the material slides over it where its shear
stress reaches ``cohesion + tan(friction_angle) sigma_n`` and sticks below;
:mod:`litholab.stokes.friction`).

The normal condition (``normal``, family ``normal_boundary``) is

* ``"velocity"`` (default): the normal velocity is prescribed (zero: an
  impermeable wall);
* ``"traction"``: an *open* side: the normal velocity is free and the normal
  stress is prescribed, ``sigma_nn = -P + 2 eta dv_n/dn = -t`` with ``t``
  (``normal_traction``, Pa, compressive positive) the pressure of a reference
  column -- the open base of lithosphere models (ASPECT's "initial lithostatic
  pressure" boundary, LaMEM's open bottom) or, with ``t = 0``, the open top of
  a sticky-air layer;
* ``"winkler"``: a traction side whose outward displacement ``w`` (m, the
  time integral of the outward normal velocity) is resisted by a restoring
  stress, ``t = normal_traction + winkler_stiffness w`` with the stiffness
  ``delta_rho g`` (Pa/m) of the fluid the side floats on: the Winkler
  foundation of crust-only S-point models (Willett 1999's isostatic base).
  With ``flexural_rigidity`` ``D`` (bottom only) the foundation carries a
  thin elastic plate, ``t = normal_traction + winkler_stiffness w + D
  d^4 w / dx^4``: the mantle lithosphere under the crust of Beaumont et al.
  (1992) and Willett et al. (1993), which spreads a range's load over its
  flexural wavelength ``2 pi (4 D / k)^(1/4)`` and so makes foreland basins
  (Turcotte & Schubert 2014, sec. 3.12). The plate's ends at the left and
  right sides mirror it (zero slope and zero shear force: the plate goes on
  beyond the box as its mirror image, like the free-slip walls).

Open sides are the bottom and the top (the normal velocity of the vy nodes).
On an open side the free-slip tangential condition is zero shear stress,
``sigma_nt = 0``. The traction is applied at the first row of cells inside
the side (their pressure nodes), so that a column in hydrostatic balance is
at rest to round-off: :func:`lithostatic_traction` computes it from a
reference density column on the grid's discrete balance.

Velocities are components along +x and +y (m/s), not inflow speeds: an inflow
through the right side is a *negative* ``normal_velocity``. When every side
prescribes its normal velocity the pressure is defined up to a constant; it is
fixed by its mean or at one cell (:class:`BoundaryConditions` ``pressure``).
With an open side the traction fixes it, and the box's volume budget is
closed by the flow through the open sides (no balance of the prescribed
normal velocities is required).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from ..grid import SIDES, StaggeredGrid
from ..registry import check_name, register_names
from ..validation import check_choice, check_finite, check_positive


@dataclass(frozen=True)
class Side:
    """Condition on one side of the box.

    Parameters
    ----------
    kind : {"free_slip", "no_slip", "friction"}
        Tangential condition.
    normal_velocity : float or array_like, optional
        Velocity component normal to the side, along +x (left/right) or +y
        (bottom/top), in m/s: a scalar or one value per normal-velocity node on
        the side (``ny`` values on left/right, ``nx`` on bottom/top).
    tangential_velocity : float or array_like, optional
        Wall velocity along the side for ``"no_slip"`` and ``"friction"`` (a
        moving base such as a sandbox's conveyor belt; m/s): a scalar or one
        value per basic node on the side (``ny + 1`` on left/right, ``nx + 1``
        on bottom/top). Must be zero for ``"free_slip"``.
    friction_angle : float, optional
        ``"friction"`` only, required there: friction angle ``phi_w`` of the
        wall (degrees, in [0, 90)); the wall's shear strength is
        ``cohesion + tan(phi_w) sigma_n`` with ``sigma_n`` the compressive
        normal stress on it (Pa), clipped at 0.
    cohesion : float, optional
        ``"friction"`` only: cohesion of the wall (Pa, >= 0; default 0).
    min_slip_velocity : float, optional
        ``"friction"`` only: the regularisation of the friction law (m/s,
        > 0). Below this slip speed the wall acts as a stiff viscous drag
        (strength / ``min_slip_velocity``) instead of a stress discontinuity.
        Default ``1e-4`` times the largest velocity of the iterate or of the
        sides' prescribed velocities.
    normal : {"velocity", "traction", "winkler"}, optional
        The normal condition (module notes): prescribed normal velocity
        (default), an open side with prescribed normal stress, or an open
        side on a Winkler foundation. Open sides are bottom and top only.
    normal_traction : float, array_like or "lithostatic", optional
        Open sides only: the compressive normal stress ``t`` (Pa) held by the
        first row of cells inside the side, a scalar or one value per cell
        along it (``nx``); default 0 (a stress-free side, e.g. the top of the
        sticky air). ``"lithostatic"``: the pressure there of the reference
        column at ``reference_x`` in the state the flow first solves (the
        initial state), computed by :class:`litholab.model.StokesFlow` at its
        first solve with :func:`lithostatic_traction` and kept.
    reference_x : float, optional
        ``normal_traction="lithostatic"`` only: x of the reference column
        (m); default the first cell column (the box's left end).
    winkler_stiffness : float, optional
        ``normal="winkler"`` only, required there: the restoring stress per
        metre of outward displacement (Pa/m, > 0): ``(rho_m - rho) g`` when
        material of density ``rho`` leaves through the side into a substratum
        of ``rho_m`` -- ``(3300 - 2800) * 9.81`` for a crust-only box on mantle.
    flexural_rigidity : float, optional
        ``normal="winkler"`` on the bottom only: the flexural rigidity ``D``
        of an elastic plate on the foundation (N m, >= 0; default none, a
        local foundation). :func:`flexural_rigidity` converts an elastic
        thickness; ``D = 2.1e22`` N m is ``T_e = 15`` km.

    Examples
    --------
    >>> Side("no_slip", tangential_velocity=1e-9).kind
    'no_slip'
    >>> Side("friction", friction_angle=10.0).cohesion
    0.0
    >>> Side("slip")
    Traceback (most recent call last):
    ...
    ValueError: kind must be one of 'free_slip', 'no_slip', 'friction', got 'slip'
    >>> Side("friction")
    Traceback (most recent call last):
    ...
    ValueError: friction_angle must be given (degrees, in [0, 90)) on a friction side, got None
    >>> Side(normal="traction", normal_traction="lithostatic").normal
    'traction'
    >>> Side(normal="winkler", winkler_stiffness=0.0)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: winkler_stiffness must be > 0 (Pa/m, ...) on a winkler side, got 0.0
    """

    kind: str = "free_slip"
    normal_velocity: float | np.ndarray = 0.0
    tangential_velocity: float | np.ndarray = 0.0
    friction_angle: float | None = None
    cohesion: float | None = None
    min_slip_velocity: float | None = None
    normal: str = "velocity"
    normal_traction: float | np.ndarray | str | None = None
    reference_x: float | None = None
    winkler_stiffness: float | None = None
    flexural_rigidity: float | None = None

    def __post_init__(self):
        check_name("velocity_boundary", self.kind, "kind")
        check_finite("normal_velocity", self.normal_velocity, "m/s")
        self._check_normal()
        tang = check_finite("tangential_velocity", self.tangential_velocity, "m/s")
        if self.kind == "free_slip" and np.any(tang != 0):
            raise ValueError(
                f"tangential_velocity must be 0 on a free_slip side, got {self.tangential_velocity!r}; "
                "use kind='no_slip' for a moving wall"
            )
        if self.kind != "friction":
            for name in ("friction_angle", "cohesion", "min_slip_velocity"):
                if getattr(self, name) is not None:
                    raise ValueError(f"{name} applies to a friction side only, got {name}={getattr(self, name)!r} "
                                     f"on a {self.kind} side")
            return
        phi = self.friction_angle
        if isinstance(phi, bool) or not isinstance(phi, (int, float, np.integer, np.floating)) \
                or not 0.0 <= float(phi) < 90.0:
            raise ValueError(f"friction_angle must be given (degrees, in [0, 90)) on a friction side, got {phi!r}")
        object.__setattr__(self, "friction_angle", float(phi))
        cohesion = 0.0 if self.cohesion is None else self.cohesion
        check_positive("cohesion", cohesion, "Pa", allow_zero=True)
        object.__setattr__(self, "cohesion", float(cohesion))
        if self.min_slip_velocity is not None:
            object.__setattr__(self, "min_slip_velocity",
                               float(check_positive("min_slip_velocity", self.min_slip_velocity, "m/s")))


    @property
    def is_open(self) -> bool:
        """True for a side whose normal velocity is free (``normal`` ``"traction"`` or ``"winkler"``)."""
        return self.normal != "velocity"

    def _check_normal(self) -> None:
        """The normal condition's parameters (class notes)."""
        check_name("normal_boundary", self.normal, "normal")
        if not self.is_open:
            for name in ("normal_traction", "reference_x", "winkler_stiffness", "flexural_rigidity"):
                if getattr(self, name) is not None:
                    raise ValueError(f"{name} applies to an open side (normal='traction' or 'winkler'), got "
                                     f"{name}={getattr(self, name)!r} with normal='velocity'")
            return
        if np.any(np.asarray(self.normal_velocity) != 0):
            raise ValueError(f"normal_velocity must be 0 on an open side (normal={self.normal!r}: the normal "
                             f"velocity is free), got {self.normal_velocity!r}")
        traction = 0.0 if self.normal_traction is None else self.normal_traction
        if isinstance(traction, str):
            if traction != "lithostatic":
                raise ValueError(f"normal_traction must be a number (Pa), an array or 'lithostatic', got {traction!r}")
        else:
            traction = check_finite("normal_traction", traction, "Pa")
        object.__setattr__(self, "normal_traction", traction)
        if self.reference_x is not None:
            if not isinstance(traction, str):
                raise ValueError(f"reference_x applies to normal_traction='lithostatic', got reference_x="
                                 f"{self.reference_x!r} with a given normal_traction")
            object.__setattr__(self, "reference_x", float(check_finite("reference_x", self.reference_x, "m")))
        k = self.winkler_stiffness
        if self.normal == "winkler":
            if isinstance(k, bool) or not isinstance(k, (int, float, np.integer, np.floating)) or not k > 0 \
                    or not np.isfinite(k):
                raise ValueError(f"winkler_stiffness must be > 0 (Pa/m, the restoring stress per metre of "
                                 f"deflection) on a winkler side, got {k!r}")
            object.__setattr__(self, "winkler_stiffness", float(k))
        elif k is not None:
            raise ValueError(f"winkler_stiffness applies to normal='winkler', got winkler_stiffness={k!r} with "
                             f"normal={self.normal!r}")
        d = self.flexural_rigidity
        if d is None:
            return
        if self.normal != "winkler":
            raise ValueError(f"flexural_rigidity applies to normal='winkler' (a plate on the foundation), got "
                             f"flexural_rigidity={d!r} with normal={self.normal!r}")
        if isinstance(d, bool) or not isinstance(d, (int, float, np.integer, np.floating)) or not d >= 0 \
                or not np.isfinite(d):
            raise ValueError(f"flexural_rigidity must be >= 0 (N m, the elastic plate's D = E Te^3 / "
                             f"(12 (1 - nu^2))), got {d!r}")
        object.__setattr__(self, "flexural_rigidity", float(d))


def _as_side(name: str, value) -> Side:
    if isinstance(value, Side):
        return value
    if isinstance(value, str):
        check_name("velocity_boundary", value, name)
        return Side(value)
    raise TypeError(f"{name} must be a Side or one of {SIDE_KINDS}, got {value!r}")


@dataclass(frozen=True, init=False)
class BoundaryConditions:
    """Boundary conditions of the whole box.

    Parameters
    ----------
    left, right, bottom, top : Side or str, optional
        Each side's condition; a string is a :class:`Side` kind with zero
        normal and tangential velocity. Default ``"free_slip"``.
    pressure : {"mean", "point"}, optional
        Fix the pressure constant so that its mean over the cells is
        ``pressure_value`` (default) or so that cell ``pressure_cell`` holds
        ``pressure_value``. Not used with an open side, whose traction fixes
        the pressure.
    pressure_value : float, optional
        The mean or point pressure (Pa).
    pressure_cell : tuple of int, optional
        Cell ``(iy, ix)`` for ``pressure="point"``; default the top-left cell
        ``(-1, 0)`` (negative indices count from the top/right).
    mass_balance_rtol : float, optional
        Largest accepted net boundary flux relative to the total boundary flux
        (inflow and outflow must balance in an incompressible box).

    Examples
    --------
    >>> bc = BoundaryConditions(bottom="no_slip", top=Side("no_slip", tangential_velocity=1.0))
    >>> bc.top.kind, bc.left.kind
    ('no_slip', 'free_slip')
    """

    left: Side
    right: Side
    bottom: Side
    top: Side
    pressure: str
    pressure_value: float
    pressure_cell: tuple
    mass_balance_rtol: float = field(default=1e-10)

    def __init__(self, left="free_slip", right="free_slip", bottom="free_slip", top="free_slip", *,
                 pressure="mean", pressure_value=0.0, pressure_cell=(-1, 0), mass_balance_rtol=1e-10):
        for name, value in (("left", left), ("right", right), ("bottom", bottom), ("top", top)):
            object.__setattr__(self, name, _as_side(name, value))
        check_name("pressure_fix", pressure, "pressure")
        object.__setattr__(self, "pressure", pressure)
        object.__setattr__(self, "pressure_value", float(check_finite("pressure_value", pressure_value, "Pa")))
        object.__setattr__(self, "pressure_cell", tuple(int(i) for i in pressure_cell))
        object.__setattr__(self, "mass_balance_rtol", float(mass_balance_rtol))
        for name in ("left", "right"):
            if getattr(self, name).is_open:
                raise ValueError(f"{name} cannot be open (normal={getattr(self, name).normal!r}): open sides are the "
                                 "bottom and the top; prescribe the sides' normal velocity")
        if self.top.flexural_rigidity is not None:
            raise ValueError(f"top.flexural_rigidity={self.top.flexural_rigidity!r}: the elastic plate lies under "
                             "the base; give it to the bottom side")

    @property
    def open_sides(self) -> tuple[str, ...]:
        """Names of the open sides (normal ``"traction"`` or ``"winkler"``), in :data:`SIDES` order."""
        return tuple(s for s in SIDES if getattr(self, s).is_open)

    @property
    def lithostatic_sides(self) -> tuple[str, ...]:
        """Names of the open sides whose traction is still ``"lithostatic"`` (to compute from a reference column)."""
        return tuple(s for s in self.open_sides if isinstance(getattr(self, s).normal_traction, str))

    def with_tractions(self, tractions: dict) -> BoundaryConditions:
        """A copy whose open sides named in ``tractions`` hold those normal tractions (Pa)."""
        sides = {s: getattr(self, s) for s in SIDES}
        for name, value in tractions.items():
            sides[name] = dataclasses.replace(sides[name], normal_traction=value, reference_x=None)
        return BoundaryConditions(**sides, pressure=self.pressure, pressure_value=self.pressure_value,
                                  pressure_cell=self.pressure_cell, mass_balance_rtol=self.mass_balance_rtol)

    @property
    def friction_sides(self) -> tuple[str, ...]:
        """Names of the sides with Coulomb friction (``kind="friction"``), in :data:`SIDES` order."""
        return tuple(s for s in SIDES if getattr(self, s).kind == "friction")

    @classmethod
    def free_slip(cls, **kwargs) -> BoundaryConditions:
        """Free slip, impermeable on all four sides."""
        return cls("free_slip", "free_slip", "free_slip", "free_slip", **kwargs)

    @classmethod
    def no_slip(cls, **kwargs) -> BoundaryConditions:
        """No slip, impermeable on all four sides."""
        return cls("no_slip", "no_slip", "no_slip", "no_slip", **kwargs)


@dataclass(frozen=True)
class BoundaryValues:
    """The boundary conditions resolved into arrays on a given grid (internal).

    Attributes
    ----------
    vx_left, vx_right : ndarray (ny,)
        Normal velocity on the left and right sides (m/s).
    vy_bottom, vy_top : ndarray (nx,)
        Normal velocity on the bottom and top sides (m/s).
    vy_wall_left, vy_wall_right : ndarray (ny + 1,)
        Tangential wall velocity on the left/right sides (no slip and friction).
    vx_wall_bottom, vx_wall_top : ndarray (nx + 1,)
        Tangential wall velocity on the bottom/top sides (no slip and friction).
    no_slip : dict
        ``{side: bool}``.
    open : dict
        ``{side: bool}``: the normal velocity is free (traction or Winkler).
    traction_bottom, traction_top : ndarray (nx,)
        Compressive normal traction of open bottom/top sides (Pa; 0 elsewhere).
    winkler_bottom, winkler_top : ndarray (nx,)
        Winkler stiffness of the bottom/top sides (Pa/m; 0 where none).
    flexure_bottom : float
        Flexural rigidity of the plate on the bottom's foundation (N m; 0: none).
    """

    vx_left: np.ndarray
    vx_right: np.ndarray
    vy_bottom: np.ndarray
    vy_top: np.ndarray
    vy_wall_left: np.ndarray
    vy_wall_right: np.ndarray
    vx_wall_bottom: np.ndarray
    vx_wall_top: np.ndarray
    no_slip: dict
    open: dict = field(default_factory=dict)
    traction_bottom: np.ndarray | None = None
    traction_top: np.ndarray | None = None
    winkler_bottom: np.ndarray | None = None
    winkler_top: np.ndarray | None = None
    flexure_bottom: float = 0.0


def _broadcast(name: str, value, n: int) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0:
        return np.full(n, float(arr))
    if arr.shape != (n,):
        raise ValueError(f"{name} must be a scalar or have shape ({n},), got shape {arr.shape}")
    return arr.copy()


def resolve(bc: BoundaryConditions, grid: StaggeredGrid) -> BoundaryValues:
    """Resolve ``bc`` on ``grid`` and check the mass balance.

    Raises
    ------
    ValueError
        If an array has the wrong length, or the net flux through the
        boundary (m^2/s per unit depth) is not zero to ``bc.mass_balance_rtol``
        of the total flux: an incompressible box cannot gain or lose volume.
    """
    nx, ny = grid.nx, grid.ny
    vals = BoundaryValues(
        vx_left=_broadcast("left.normal_velocity", bc.left.normal_velocity, ny),
        vx_right=_broadcast("right.normal_velocity", bc.right.normal_velocity, ny),
        vy_bottom=_broadcast("bottom.normal_velocity", bc.bottom.normal_velocity, nx),
        vy_top=_broadcast("top.normal_velocity", bc.top.normal_velocity, nx),
        vy_wall_left=_broadcast("left.tangential_velocity", bc.left.tangential_velocity, ny + 1),
        vy_wall_right=_broadcast("right.tangential_velocity", bc.right.tangential_velocity, ny + 1),
        vx_wall_bottom=_broadcast("bottom.tangential_velocity", bc.bottom.tangential_velocity, nx + 1),
        vx_wall_top=_broadcast("top.tangential_velocity", bc.top.tangential_velocity, nx + 1),
        no_slip={s: getattr(bc, s).kind == "no_slip" for s in SIDES},
        open={s: getattr(bc, s).is_open for s in SIDES},
        **{f"traction_{s}": _traction(s, getattr(bc, s), nx) for s in ("bottom", "top")},
        **{f"winkler_{s}": np.full(nx, getattr(bc, s).winkler_stiffness or 0.0) for s in ("bottom", "top")},
        flexure_bottom=bc.bottom.flexural_rigidity or 0.0,
    )
    if bc.open_sides:
        return _checked_pressure_cell(bc, nx, ny, vals)
    fluxes = np.array([
        -vals.vx_left.sum() * grid.dy, vals.vx_right.sum() * grid.dy,
        -vals.vy_bottom.sum() * grid.dx, vals.vy_top.sum() * grid.dx,
    ])
    net, total = fluxes.sum(), np.abs(fluxes).sum()
    if total > 0 and abs(net) > bc.mass_balance_rtol * total:
        raise ValueError(
            f"boundary normal velocities must balance (incompressible box): net outflow {net:.6g} m^2/s "
            f"against total boundary flux {total:.6g} m^2/s (left, right, bottom, top outflow: "
            f"{', '.join(f'{f:.4g}' for f in fluxes)}); expected |net| <= {bc.mass_balance_rtol:g} * total"
        )
    return _checked_pressure_cell(bc, nx, ny, vals)


def _checked_pressure_cell(bc: BoundaryConditions, nx: int, ny: int, vals: BoundaryValues) -> BoundaryValues:
    iy, ix = bc.pressure_cell if len(bc.pressure_cell) == 2 else (None, None)
    if iy is None or not (-ny <= iy < ny and -nx <= ix < nx):
        raise ValueError(f"pressure_cell must be (iy, ix) inside the {ny}x{nx} cells, got {bc.pressure_cell!r}")
    return vals


def _traction(name: str, side: Side, nx: int) -> np.ndarray:
    """The open side's compressive normal traction on its ``nx`` cells (Pa; zeros on a closed side)."""
    if not side.is_open:
        return np.zeros(nx)
    if isinstance(side.normal_traction, str):
        raise ValueError(f"{name}.normal_traction={side.normal_traction!r} must be resolved to numbers (Pa) before "
                         "a solve: StokesFlow does it at its first solve, or use lithostatic_traction")
    return _broadcast(f"{name}.normal_traction", side.normal_traction, nx)


def lithostatic_traction(grid: StaggeredGrid, density_vy, gravity: float, side: str = "bottom",
                         reference_x: float | None = None, top_traction: float = 0.0) -> float:
    """Pressure (Pa) of a reference column at the first row of cells inside an open ``side``.

    The column is the cell column at ``reference_x`` (default the first one);
    its pressure follows the grid's discrete hydrostatic balance,
    ``P[i] - P[i-1] = -rho_vy[i] g dy`` (the y-momentum rows at rest), from
    ``top_traction`` in the top row of cells down to the bottom row
    (``side="bottom"``; ``"top"`` returns ``top_traction``). A column of that
    density under that top traction is then at rest to round-off.

    Parameters
    ----------
    grid : StaggeredGrid
    density_vy : array_like (ny + 1, nx)
        Density on the vy nodes (kg/m^3, > 0), e.g. the initial state's.
    gravity : float
        Gravity (m/s^2, > 0): a lithostatic traction needs it.
    side : {"bottom", "top"}, optional
    reference_x : float, optional
        x of the reference column (m).
    top_traction : float, optional
        Compressive normal traction on the top row of cells (Pa): 0 under an
        open top, else the level the caller wants.

    Examples
    --------
    >>> g = StaggeredGrid(2, 4, width=2.0, height=4.0)
    >>> lithostatic_traction(g, np.full((5, 2), 1000.0), 10.0)
    30000.0
    """
    check_choice("side", side, ("bottom", "top"))
    rho = np.asarray(density_vy, dtype=float)
    if rho.shape != grid.shape("vy"):
        raise ValueError(f"density_vy must have the vy nodes' shape {grid.shape('vy')}, got {rho.shape}")
    check_positive("density_vy", rho, "kg/m^3")
    if not (np.isfinite(gravity) and gravity > 0):
        raise ValueError(f"gravity must be > 0 (m/s^2) for a lithostatic traction, got {gravity!r}")
    if side == "top":
        return float(top_traction)
    x = grid.x0 + 0.5 * grid.dx if reference_x is None else float(reference_x)
    if not grid.x0 <= x <= grid.x1:
        raise ValueError(f"reference_x must lie in the box [{grid.x0:g}, {grid.x1:g}] m, got {reference_x!r}")
    j = min(int((x - grid.x0) / grid.dx), grid.nx - 1)
    return float(top_traction + gravity * grid.dy * rho[1:-1, j].sum())


def flexural_rigidity(elastic_thickness: float, youngs_modulus: float = 7.0e10, poisson_ratio: float = 0.25) -> float:
    """Flexural rigidity ``D = E Te^3 / (12 (1 - nu^2))`` (N m) of an elastic plate.

    Parameters
    ----------
    elastic_thickness : float
        ``Te`` (m, >= 0).
    youngs_modulus : float, optional
        ``E`` (Pa, > 0); default Landlab's ``Flexure`` value.
    poisson_ratio : float, optional
        ``nu`` (in [0, 0.5)); default Landlab's ``Flexure`` value.

    Examples
    --------
    >>> f"{flexural_rigidity(15e3):.3g}"
    '2.1e+22'
    """
    te = check_positive("elastic_thickness", elastic_thickness, "m", allow_zero=True)
    e = check_positive("youngs_modulus", youngs_modulus, "Pa")
    if not 0.0 <= poisson_ratio < 0.5:
        raise ValueError(f"poisson_ratio must be in [0, 0.5), got {poisson_ratio!r}")
    return float(e * te**3 / (12.0 * (1.0 - poisson_ratio**2)))


#: Tangential boundary-condition kinds (family ``velocity_boundary``).
SIDE_KINDS = register_names("velocity_boundary", {
    "free_slip": "impermeable or prescribed normal velocity, zero tangential shear strain rate",
    "no_slip": "prescribed tangential velocity (zero: a fixed wall; else a moving wall or belt)",
    "friction": "Coulomb friction: slides where the shear stress reaches C + tan(phi) sigma_n, sticks below"})
#: Normal conditions of a side (family ``normal_boundary``).
NORMAL_KINDS = register_names("normal_boundary", {
    "velocity": "prescribed normal velocity (0: an impermeable wall)",
    "traction": "open: free normal velocity, prescribed compressive normal stress (lithostatic base, open top)",
    "winkler": "open on a Winkler foundation: normal stress t0 + k w restores the side's outward deflection w"})
#: How the pressure constant is fixed (family ``pressure_fix``).
PRESSURE_FIX = register_names("pressure_fix", {
    "mean": "the mean pressure over the cells is pressure_value",
    "point": "the pressure of one cell (pressure_cell) is pressure_value"})
