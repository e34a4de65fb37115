"""Thermal boundary conditions, one per side of the domain.

Each side of the box (``left``, ``right``, ``bottom``, ``top``) carries one
:class:`SideBC`: a fixed temperature (Dirichlet), a fixed heat flux *into* the
domain (Neumann, W/m^2) or an insulating wall (zero flux). Values are a scalar
or one value per basic node along the side (``ny + 1`` on ``left``/``right``,
``nx + 1`` on ``bottom``/``top``). Where a fixed-temperature side meets another
side, the fixed temperature wins at the corner node; where two fixed-temperature
sides meet, the corner takes the mean of the two values.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from litholab.grid import SIDES, StaggeredGrid
from litholab.registry import check_name, register_names
from litholab.validation import check_choice, check_finite


@dataclass(frozen=True)
class SideBC:
    """The thermal boundary condition on one side.

    Parameters
    ----------
    kind : str
        ``"temperature"`` (fixed T, K or degC as the model uses), ``"flux"``
        (heat flux into the domain, W/m^2, positive heats) or ``"insulating"``.
    value : float or array_like
        The temperature or flux; ignored for ``"insulating"``.

    Examples
    --------
    >>> SideBC("temperature", 273.0)
    SideBC(kind='temperature', value=273.0)
    >>> SideBC("adiabatic")
    Traceback (most recent call last):
    ...
    ValueError: thermal boundary kind must be one of 'temperature', 'flux', 'insulating', got 'adiabatic'
    """

    kind: str = "insulating"
    value: float | np.ndarray = 0.0

    def __post_init__(self):
        check_name("thermal_boundary", self.kind, "thermal boundary kind")
        units = "W m-2" if self.kind == "flux" else "K"
        value = check_finite(f"thermal boundary {self.kind} value", self.value, units)
        object.__setattr__(self, "value", float(value) if value.ndim == 0 else value)

    @property
    def is_fixed(self) -> bool:
        """True for a fixed-temperature side."""
        return self.kind == "temperature"

    def flux_in(self) -> float | np.ndarray:
        """Heat flux into the domain (W/m^2); 0 for insulating sides."""
        return self.value if self.kind == "flux" else 0.0


def _side(spec) -> SideBC:
    if isinstance(spec, SideBC):
        return spec
    if isinstance(spec, str):
        return SideBC(spec)
    if isinstance(spec, Mapping):
        return SideBC(spec.get("kind", "insulating"), spec.get("value", 0.0))
    kind, value = spec
    return SideBC(kind, value)


@dataclass(frozen=True)
class ThermalBC:
    """Thermal boundary conditions on the four sides (default: insulating).

    Each argument is a :class:`SideBC`, a kind name (``"insulating"``), a
    ``(kind, value)`` pair or a mapping ``{"kind": ..., "value": ...}``.

    Examples
    --------
    >>> bc = ThermalBC(top=("temperature", 0.0), bottom=("temperature", 1.0))
    >>> bc.top.kind, bc.left.kind
    ('temperature', 'insulating')
    """

    left: SideBC = field(default_factory=SideBC)
    right: SideBC = field(default_factory=SideBC)
    bottom: SideBC = field(default_factory=SideBC)
    top: SideBC = field(default_factory=SideBC)

    def __post_init__(self):
        for side in SIDES:
            object.__setattr__(self, side, _side(getattr(self, side)))

    @classmethod
    def from_dict(cls, table: Mapping) -> ThermalBC:
        """Build from ``{side: spec}``, refusing unknown side names."""
        unknown = sorted(set(table) - set(SIDES))
        if unknown:
            raise ValueError(f"thermal boundary sides must be from {list(SIDES)}, got unknown {unknown}")
        return cls(**{k: _side(v) for k, v in table.items()})

    def side(self, name: str) -> SideBC:
        """Return the condition on side ``name``."""
        check_choice("side", name, SIDES)
        return getattr(self, name)

    def along(self, grid: StaggeredGrid, name: str, values) -> np.ndarray:
        """Broadcast ``values`` to the basic nodes along side ``name``."""
        n = grid.ny + 1 if name in ("left", "right") else grid.nx + 1
        arr = np.asarray(values, dtype=float)
        if arr.ndim == 0:
            return np.full(n, float(arr))
        if arr.shape != (n,):
            raise ValueError(
                f"thermal boundary value on side {name!r} must be a scalar or have shape ({n},), got shape {arr.shape}"
            )
        return arr

    def fixed_nodes(self, grid: StaggeredGrid) -> tuple[np.ndarray, np.ndarray]:
        """Return ``(mask, values)`` of fixed-temperature basic nodes, shape ``(ny+1, nx+1)``."""
        shape = grid.shape("basic")
        total = np.zeros(shape)
        count = np.zeros(shape)
        for name in SIDES:
            bc = self.side(name)
            if not bc.is_fixed:
                continue
            idx = _side_index(name)
            total[idx] += self.along(grid, name, bc.value)
            count[idx] += 1
        mask = count > 0
        values = np.where(mask, total / np.maximum(count, 1), 0.0)
        return mask, values


def _side_index(name: str):
    """Index expression of the basic nodes on side ``name`` of an ``[iy, ix]`` array."""
    return {
        "left": (slice(None), 0),
        "right": (slice(None), -1),
        "bottom": (0, slice(None)),
        "top": (-1, slice(None)),
    }[name]


def side_index(name: str):
    """Index expression of side ``name`` in a basic-node ``[iy, ix]`` array.

    Examples
    --------
    >>> a = np.arange(6).reshape(2, 3)
    >>> a[side_index("top")], a[side_index("left")]
    (array([3, 4, 5]), array([0, 3]))
    """
    check_choice("side", name, SIDES)
    return _side_index(name)


#: Kinds of thermal boundary condition (family ``thermal_boundary``).
KINDS = register_names("thermal_boundary", {
    "temperature": "a fixed temperature (Dirichlet)",
    "flux": "a fixed heat flux into the domain (Neumann, W/m^2)",
    "insulating": "no heat flux through the side"})
