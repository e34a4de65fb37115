"""Velocity and pressure boundary conditions of the staggered Stokes system.

Each side of the box has a :class:`Side`: the velocity component normal to it
is always prescribed (zero by default: an impermeable wall), and the
tangential condition is ``"free_slip"`` (zero tangential shear strain
rate, ``d v_t / d n = 0``), ``"no_slip"`` (tangential velocity prescribed,
zero by default; a moving wall drives Couette flow) or ``"friction"``
(Coulomb friction on the wall: the material slides over it where its shear
stress reaches ``cohesion + tan(friction_angle) sigma_n`` and sticks below;
:mod:`litholab.stokes.friction`).

Velocities are components along +x and +y (m/s), not inflow speeds: an inflow
through the right side is a *negative* ``normal_velocity``. Because every side
prescribes its normal velocity the pressure is defined up to a constant; it is
fixed by its mean or at one cell (:class:`BoundaryConditions` ``pressure``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..grid import SIDES, StaggeredGrid
from ..registry import check_name, register_names
from ..validation import check_finite, check_positive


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
    """

    kind: str = "free_slip"
    normal_velocity: float | np.ndarray = 0.0
    tangential_velocity: float | np.ndarray = 0.0
    friction_angle: float | None = None
    cohesion: float | None = None
    min_slip_velocity: float | None = None

    def __post_init__(self):
        check_name("velocity_boundary", self.kind, "kind")
        check_finite("normal_velocity", self.normal_velocity, "m/s")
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
        ``pressure_value``.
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
    )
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
    iy, ix = bc.pressure_cell if len(bc.pressure_cell) == 2 else (None, None)
    if iy is None or not (-ny <= iy < ny and -nx <= ix < nx):
        raise ValueError(f"pressure_cell must be (iy, ix) inside the {ny}x{nx} cells, got {bc.pressure_cell!r}")
    return vals


#: Tangential boundary-condition kinds (family ``velocity_boundary``).
SIDE_KINDS = register_names("velocity_boundary", {
    "free_slip": "impermeable or prescribed normal velocity, zero tangential shear strain rate",
    "no_slip": "prescribed tangential velocity (zero: a fixed wall; else a moving wall or belt)",
    "friction": "Coulomb friction: slides where the shear stress reaches C + tan(phi) sigma_n, sticks below"})
#: How the pressure constant is fixed (family ``pressure_fix``).
PRESSURE_FIX = register_names("pressure_fix", {
    "mean": "the mean pressure over the cells is pressure_value",
    "point": "the pressure of one cell (pressure_cell) is pressure_value"})
