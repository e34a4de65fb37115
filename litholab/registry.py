"""One registry for every swappable family, and the group loader of ``verify`` / ``bench``.

A *family* is a set of interchangeable members chosen by name from a scene or
an argument: integrators, marker -> grid means, velocity interpolations,
rheology laws, linear solvers, thermal time schemes, boundary kinds, Picard
accelerations, scene kinds, thermochronometers, ... (:data:`FAMILIES` lists
them, each with what a member is and the interface it provides). Every member
carries a one-line description; ``litholab families`` prints them all.

Members register themselves with :func:`register`; :func:`get` returns one by
name, :func:`names` lists them and :func:`describe` gives their descriptions.
The built-in members of a family are defined in one module
(:attr:`Family.module`), imported the first time the family is asked for, so
that ``names("integrator")`` is complete without importing the whole package.
A family whose "off" choice is a member spells it ``"none"``, in Python as in
a scene file.

A user adds a member from their own module, without editing litholab:

>>> from litholab.registry import describe, get, register, unregister
>>> @register("integrator", "doctest-euler", description="forward Euler, for a doctest")
... def my_euler():
...     return "an integrator"
>>> get("integrator", "doctest-euler")()
'an integrator'
>>> describe("integrator")["doctest-euler"]
'forward Euler, for a doctest'
>>> unregister("integrator", "doctest-euler")
>>> get("integrator", "nope")
Traceback (most recent call last):
...
ValueError: integrator must be one of 'euler', 'rk2', 'rk4', got 'nope'
"""

from __future__ import annotations

import importlib
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Family:
    """A family of interchangeable members.

    Attributes
    ----------
    description : str
        What a member of the family is (one line).
    interface : str
        What a member provides, which is what its users call.
    module : str
        The module that registers the built-in members.
    """

    description: str
    interface: str
    module: str


#: Every family, with the module that registers its built-in members.
FAMILIES: dict[str, Family] = {
    "integrator": Family(
        "explicit Runge-Kutta scheme that moves markers, interface chains and column markers",
        "a litholab.integrators.ButcherTableau (a, b, c, order)", "litholab.integrators"),
    "thermal_scheme": Family(
        "time scheme of the heat equations (the theta method)",
        "a float theta in [0, 1] (0 explicit, 1 implicit)", "litholab.theta"),
    "marker_mean": Family(
        "average of marker values onto grid nodes",
        "a litholab.markers.MarkerMean (forward and inverse transforms of a quasi-arithmetic mean)",
        "litholab.markers.interpolate"),
    "viscosity_stencil": Family(
        "which markers a node's viscosity averages",
        "a bool: True for the markers nearest to the node only (markers_to_grid's local=)",
        "litholab.markers.interpolate"),
    "velocity_interpolation": Family(
        "velocity at the markers from the staggered vx and vy nodes",
        "a litholab.markers.VelocityInterpolation (the weight A of the staggered-node interpolation)",
        "litholab.markers.velocity"),
    "marker_new_value": Family(
        "how a marker that population control injects gets a property's value",
        "a str naming the policy that litholab.markers.population applies", "litholab.markers.swarm"),
    "rheology": Family(
        "viscosity law of a material",
        "a subclass of litholab.materials.rheology.RheologyLaw: needs and evaluate(inputs) -> viscosity (Pa s)",
        "litholab.materials.rheology"),
    "flow_law_experiment": Family(
        "the stress and strain-rate measures a laboratory flow law's pre-factor relates (experiment geometry)",
        "a callable n -> F, the factor of eps_II = F A tau_II^n that converts the law to the second invariants",
        "litholab.materials.rheology"),
    "linear_solver": Family(
        "back end of the sparse linear solves (a preconditioner of flexible GMRES)",
        "a class built from a CSR matrix with solve(rhs) and free(); optionally refactor(matrix), exact, "
        "needs_structure", "litholab.linalg"),
    "transport": Family(
        "rock-type transport of the 1D column",
        "a subclass of litholab.column.transport.Transport", "litholab.column.transport"),
    "column_heat_advection": Family(
        "discretisation of heat advection in the 1D column",
        "a str naming the stencil that litholab.column.thermal assembles", "litholab.column.thermal"),
    "column_base": Family(
        "thermal condition at the base of the 1D column",
        "a str naming the condition that litholab.column.thermal assembles", "litholab.column.thermal"),
    "velocity_boundary": Family(
        "velocity condition on a side of the Stokes box",
        "a str naming the condition that litholab.stokes.boundary resolves", "litholab.stokes.boundary"),
    "normal_boundary": Family(
        "normal condition on a side of the Stokes box: prescribed velocity, or open (traction, Winkler)",
        "a str naming the condition that litholab.stokes.assembly discretises", "litholab.stokes.boundary"),
    "pressure_fix": Family(
        "how the Stokes pressure's free constant is fixed",
        "a str naming the rule that litholab.stokes.boundary applies", "litholab.stokes.boundary"),
    "thermal_boundary": Family(
        "thermal condition on a side of the 2D domain",
        "a str naming the condition that litholab.thermal.boundary assembles", "litholab.thermal.boundary"),
    "picard_acceleration": Family(
        "acceleration of the Picard iterations of a nonlinear Stokes problem",
        "None (plain Picard) or a class built from (depth, fit) with update(iterate, solve) -> next iterate",
        "litholab.model.anderson"),
    "nonlinear_solver": Family(
        "the iterations of a Stokes problem whose viscosity depends on the flow",
        "None (Picard) or a function of litholab.model.newton's newton_krylov signature",
        "litholab.model.flow"),
    "material_transport": Family(
        "what carries the rock type of the 2D model",
        "None (the markers) or a class of the Eulerian transport (litholab.model.UpwindComposition)",
        "litholab.model.composition"),
    "fraction_interpolation": Family(
        "how the Eulerian cell fractions are read at a marker",
        "a str naming the interpolation of litholab.model.composition", "litholab.model.composition"),
    "initial_geotherm": Family(
        "the initial temperature of a 2D section and the temperature of its base",
        "a class with from_options(options, context) -> an object with temperature(below, surface) and "
        "base_temperature(surface) (K)", "litholab.model.initial_geotherm"),
    "surface_load": Family(
        "where the nodes at the rock surface take density (Stokes) and heat capacity (heat) from",
        "a str naming the rule that litholab.model.surface_load applies (StokesFlow's surface_load, "
        "Thermal's surface_heat)",
        "litholab.model.surface_load"),
    "flow": Family(
        "the velocity of a 2D section",
        "a flow process class: solve(state, dt, temperature) -> FlowSolution", "litholab.model.flow"),
    "surface_profile": Family(
        "the map profile a 2D section lies under",
        "a callable (node values as raster rows, profile row) -> values along the profile",
        "litholab.components.profile"),
    "edge_rule": Family(
        "what a section's exchange with its map does at the profile's open boundary nodes (base level)",
        "a str naming the rule that litholab.components.profile.MapProfile applies", "litholab.components.profile"),
    "age_update": Family(
        "when a component recomputes its thermochronometer age fields",
        "a bool: True to recompute at every temperature record", "litholab.components.ages"),
    "scene_kind": Family(
        "a kind of scene, [model] kind in a scene file",
        "litholab.scenes.kinds.SceneKind: run(scene, out_dir, *, progress) -> files; optionally "
        "validate(scene), summary(out_dir, scene) and SCHEMA",
        "litholab.scenes.kinds"),
    "section_kinematics": Family(
        "the kinematic boundary that shortens a section scene, [kinematics] kind",
        "a litholab.scenes.kinematics.Kinematics: conditions(grid, kinematics, surface) and plate_share",
        "litholab.scenes.kinematics"),
    "section_base": Family(
        "the base of a plate-kinematics section scene, [kinematics] base",
        "a str naming how litholab.scenes.kinematics opens the box", "litholab.scenes.kinematics"),
    "fluvial_eroder": Family(
        "the Landlab river incision component of a scene's map, [fluvial] eroder",
        "a callable (grid, the checked [fluvial] table without eroder) -> a component with run_one_step(dt)",
        "litholab.scenes.eroders"),
    "landscape_uplift": Family(
        "the rock uplift pattern of the landscape scene, [uplift] kind",
        "a callable (grid, the checked [uplift] table) -> rock uplift rate at every node (m/yr)",
        "litholab.scenes.landscape"),
    "sweep_seed": Family(
        "how the members of a parameter sweep are seeded",
        "a str naming the rule of litholab.sweep.members", "litholab.sweep.members"),
    "thermochronometer": Family(
        "a thermochronometric system whose ages are computed from T-t paths",
        "an object with name, field_name and ages(time, temperature, ...) -> ages (Myr)",
        "litholab.thermochron.systems"),
}

_MEMBERS: dict[str, dict[str, Any]] = {}
_DESCRIPTIONS: dict[str, dict[str, str]] = {}
_LOADED: set[str] = set()
#: Families whose members are names their module dispatches on (:func:`register_names`): no member can be added.
_CLOSED: set[str] = set()


def _check_family(family: str) -> str:
    if not isinstance(family, str) or family not in FAMILIES:
        raise ValueError(f"registry family must be one of {', '.join(repr(f) for f in FAMILIES)}, "
                         f"got {family!r}")
    return family


def _load(family: str) -> dict[str, Any]:
    """The members of ``family``, importing the module of its built-ins the first time.

    A family whose module does not exist is an error: a misspelt module must
    not leave a family silently empty.
    """
    members = _MEMBERS.setdefault(_check_family(family), {})
    _DESCRIPTIONS.setdefault(family, {})
    if family not in _LOADED:
        _LOADED.add(family)  # before the import: the module registers into ``members``
        try:
            importlib.import_module(FAMILIES[family].module)
        except BaseException:
            _LOADED.discard(family)
            raise
    return members


#: ``obj`` of :func:`register` when it is used as a decorator (None is a member: "none" of a family).
_DECORATE = object()


def register(family: str, name: str, obj: Any = _DECORATE, *, description: str, replace: bool = False):
    """Register ``obj`` as member ``name`` of ``family``; usable as a decorator.

    Parameters
    ----------
    family : str
        One of :data:`FAMILIES`.
    name : str
        The member's name, as a scene or argument spells it.
    obj : object, optional
        The member (None included: the ``"none"`` member of a family that
        can be switched off). Omitted: return a decorator that registers what
        it decorates.
    description : str
        What the member is, in one line (``litholab families`` prints it).
    replace : bool, optional
        Allow replacing an existing member of that name (default: refuse).
        The same member registered again (its module imported a second time)
        is always accepted.

    Returns
    -------
    object or callable
        ``obj``, or the decorator.

    Raises
    ------
    ValueError
        For an empty name, a description that is not one non-empty line, a
        name already taken by another member (without ``replace``), or a new
        name in a closed family (:func:`register_names`).
    """
    if not isinstance(name, str) or not name:
        raise ValueError(f"a {family} member's name must be a non-empty string, got {name!r}")
    if not isinstance(description, str) or not description.strip() or "\n" in description:
        raise ValueError(f"{family} {name!r}: description must be one non-empty line, got {description!r}")
    members = _load(family)

    def add(member):
        if family in _CLOSED and name not in members:
            raise ValueError(f"{family} is a closed family: its members {list(members)} are the names "
                             f"{FAMILIES[family].module} dispatches on; {name!r} cannot be added")
        if name in members and not replace and not _same(members[name], member):
            raise ValueError(f"{family} {name!r} is already registered; pass replace=True to replace it")
        members[name] = member
        _DESCRIPTIONS[family][name] = description.strip()
        return member

    return add if obj is _DECORATE else add(obj)


def register_names(family: str, descriptions: Mapping[str, str]) -> tuple[str, ...]:
    """Register members that are their own names (the module dispatches on them); return the family's names.

    The family is then closed: :func:`register` refuses a name the module
    does not dispatch on, which would pass :func:`check_name` and then
    behave like none of the members.

    Parameters
    ----------
    family : str
        One of :data:`FAMILIES`.
    descriptions : mapping
        ``{name: one-line description}``, in the order the names are listed.

    Examples
    --------
    >>> register_names("thermal_boundary", {"temperature": "a fixed temperature (Dirichlet)"})[0]
    'temperature'
    """
    for name, description in descriptions.items():
        register(family, name, name, description=description)
    _CLOSED.add(family)
    return names(family)


def _same(old, new) -> bool:
    """True for the same member registered again (a module imported twice: equal value or same class path)."""
    if old is new:
        return True
    try:
        if old == new:
            return True
    except Exception:  # an object whose == is not a plain bool
        pass
    key = (getattr(old, "__module__", None), getattr(old, "__qualname__", None))
    return key[1] is not None and key == (getattr(new, "__module__", None), getattr(new, "__qualname__", None))


def unregister(family: str, name: str) -> None:
    """Remove member ``name`` of ``family`` (for tests and interactive sessions)."""
    members = _load(family)
    if name not in members:
        raise KeyError(f"{family} {name!r} is not registered")
    del members[name]
    _DESCRIPTIONS[family].pop(name, None)


def get(family: str, name: str) -> Any:
    """Return member ``name`` of ``family``.

    Raises
    ------
    ValueError
        For an unknown name, listing :func:`names` of the family.
    """
    members = _load(family)
    if not isinstance(name, str) or name not in members:
        raise ValueError(f"{family} must be one of {', '.join(repr(n) for n in members)}, got {name!r}")
    return members[name]


def names(family: str) -> tuple[str, ...]:
    """Return the registered names of ``family``, in registration order.

    Examples
    --------
    >>> names("thermal_scheme")
    ('explicit', 'implicit', 'crank-nicolson')
    """
    return tuple(_load(family))


def describe(family: str) -> dict[str, str]:
    """Return ``{name: one-line description}`` of the members of ``family``, in registration order.

    Examples
    --------
    >>> describe("thermal_scheme")["implicit"]
    'backward Euler (theta = 1): unconditionally stable, first order in time'
    """
    members = _load(family)
    return {name: _DESCRIPTIONS[family][name] for name in members}


def check_name(family: str, name: str, parameter: str | None = None) -> str:
    """Return ``name`` if it is a member of ``family``; else raise naming ``parameter``.

    Examples
    --------
    >>> check_name("thermal_scheme", "implicit", "scheme")
    'implicit'
    >>> check_name("thermal_scheme", "implict", "scheme")
    Traceback (most recent call last):
    ...
    ValueError: scheme must be one of 'explicit', 'implicit', 'crank-nicolson', got 'implict'
    """
    members = _load(family)
    if not isinstance(name, str) or name not in members:
        raise ValueError(f"{parameter or family} must be one of {', '.join(repr(n) for n in members)}, "
                         f"got {name!r}")
    return name


def choose(family: str, name: str, parameter: str | None = None) -> Any:
    """Return member ``name`` of ``family``, an unknown name raising naming ``parameter``.

    Examples
    --------
    >>> choose("thermal_scheme", "crank-nicolson", "thermal_scheme")
    0.5
    """
    return get(family, check_name(family, name, parameter))


def import_groups(groups: Mapping[str, str], attribute: str) -> dict[str, dict]:
    """Return ``{group: dict(module.<attribute>)}`` for every group of ``groups``.

    ``litholab verify`` and ``litholab bench`` keep a ``{group: module}`` table;
    each module exposes a dict (``CASES`` or ``BENCHES``).

    Raises
    ------
    ModuleNotFoundError
        If a group's module does not exist (a misspelt module is an error,
        not a group silently left out).

    Examples
    --------
    >>> sorted(import_groups({"column": "litholab.verify.column"}, "CASES"))
    ['column']
    """
    return {group: dict(getattr(importlib.import_module(module), attribute)) for group, module in groups.items()}


__all__ = ["FAMILIES", "Family", "check_name", "choose", "describe", "get", "import_groups", "names", "register",
           "register_names", "unregister"]
