"""Temperature-time paths of the rocks now at the surface of a batch of 1D exhuming columns.

A column that records its temperature profile ``T(z, t)`` at a set of times and
its exhumation rate ``v(t)`` (rock moving up, m/Myr) knows where the rock now
at the surface was at each earlier time: at depth
``z(t) = integral from t to t_end of v dt'``. :func:`surface_sample_paths`
does that back-tracking for every column at once (numpy over columns and
times, no loop over columns) and interpolates the recorded temperatures at the
sample's depth, giving the paths that :func:`litholab.thermochron.ages` takes.

It also holds the records the Landlab components keep to give ages:

* :class:`ColumnHistory`: the temperature of a batch of columns at record
  times and the exhumation between records; :meth:`ColumnHistory.surface_paths`
  gives the paths of the rock now at each column's surface;
* :class:`MarkerHistory`: temperatures of markers by stable id at record times,
  a marker that appears later inheriting its nearest marker's earlier history;
* :func:`check_systems` and :func:`path_ages`: the systems a caller names and
  their ages (and AFT mean track lengths) as named fields.

Conventions: temperature in **kelvin**, time in Myr, depth in m (down from the
surface), rates in m/Myr.
"""

from __future__ import annotations

import numpy as np

from litholab.registry import check_name, get

from ._paths import check_paths
from .alpha_ejection import check_chemistry, ft_grain


def surface_sample_paths(time, depth, temperature, exhumation_rate):
    """Depth (m) and temperature (K) histories of the rock at the surface of each column at the last time.

    Parameters
    ----------
    time : array_like, shape (nt,)
        Record times (Myr), strictly increasing.
    depth : array_like, shape (nz,)
        Depth of the column's nodes (m), uniform spacing from 0 (the surface).
    temperature : array_like, shape (nt, ncol, nz)
        Recorded temperature (K) of every column at every record time.
    exhumation_rate : array_like, shape (nt - 1, ncol) or (nt - 1,)
        Exhumation rate (m/Myr, > 0 upward) during each record interval.

    Returns
    -------
    sample_depth : ndarray, shape (ncol, nt)
        Depth of each column's surface sample at every time (m).
    sample_temperature : ndarray, shape (ncol, nt)
        Its temperature (K), linear in depth between nodes; below the base the
        base temperature (see ``below_base``).
    below_base : ndarray of bool, shape (ncol,)
        Columns whose sample started below the recorded column.

    Examples
    --------
    >>> t = np.array([0.0, 1.0, 2.0]); z = np.array([0.0, 1e3, 2e3, 3e3])
    >>> T = np.broadcast_to(273.15 + 0.03 * z, (3, 1, 4))       # 30 K/km, steady
    >>> d, temp, deep = surface_sample_paths(t, z, T, [1e3, 1e3])  # 1 km/Myr
    >>> d[0].tolist(), (temp[0] - 273.15).round(6).tolist()
    ([2000.0, 1000.0, 0.0], [60.0, 30.0, 0.0])
    """
    t = np.asarray(time, dtype=float)
    z = np.asarray(depth, dtype=float)
    temp = np.asarray(temperature, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise ValueError(f"time must have shape (nt,) with nt >= 2 (Myr), got shape {t.shape}")
    if temp.ndim != 3 or temp.shape[0] != t.size or temp.shape[2] != z.size:
        raise ValueError(f"temperature must have shape ({t.size}, ncol, {z.size}) (K), got shape {temp.shape}")
    if z.ndim != 1 or z.size < 2 or z[0] != 0.0 or not np.allclose(np.diff(z), z[1] - z[0], rtol=1e-9):
        raise ValueError("depth must be uniformly spaced from 0 at the surface (m)")
    ncol = temp.shape[1]
    check_paths(t, temp[:, :, 0].T)  # validates time and surface temperatures
    if not np.all(np.isfinite(temp)):
        raise ValueError("temperature must be finite (K), got NaN or inf")
    rate = np.broadcast_to(np.asarray(exhumation_rate, dtype=float).reshape(t.size - 1, -1), (t.size - 1, ncol))
    if not np.all(np.isfinite(rate)):
        raise ValueError("exhumation_rate must be finite (m/Myr)")
    uplift = rate * np.diff(t)[:, None]                          # (nt - 1, ncol) m per interval
    below_now = np.cumsum(uplift[::-1], axis=0)[::-1]            # depth at the start of each interval
    sample_depth = np.concatenate([below_now, np.zeros((1, ncol))], axis=0).T  # (ncol, nt)
    dz = z[1] - z[0]
    pos = np.clip(sample_depth / dz, 0.0, z.size - 1.0)
    i0 = np.minimum(pos.astype(np.int64), z.size - 2)
    w = pos - i0
    cols = np.arange(ncol)[:, None]
    times = np.arange(t.size)[None, :]
    t0 = temp[times, cols, i0]
    t1 = temp[times, cols, i0 + 1]
    below = sample_depth > z[-1]
    return sample_depth, (1.0 - w) * t0 + w * t1, below.any(axis=1)


def _interpolate_depth(profile, dz: float, depth):
    """``profile`` (ncol, nz) at ``depth`` (ncol, m) (m), linear; clamped to the top and base values."""
    nz = profile.shape[1]
    pos = np.clip(depth / dz, 0.0, nz - 1.0)
    i0 = np.minimum(pos.astype(np.int64), nz - 2)
    w = pos - i0
    cols = np.arange(profile.shape[0])[:, None]
    return (1.0 - w) * profile[cols, i0] + w * profile[cols, i0 + 1]


# --------------------------------------------------------------------------- systems by name
def check_systems(systems, parameter: str = "thermochronometers") -> tuple[str, ...]:
    """The registered thermochronometer names in ``systems``, in order; a name given twice is refused.

    Parameters
    ----------
    systems : str or sequence of str
        Names of the ``thermochronometer`` registry family (``"ahe"``, ...);
        one name may be given as a string. Empty: no system.
    parameter : str, optional
        The parameter name used in error messages.

    Raises
    ------
    ValueError
        For a name that is not registered (the registry's message, naming
        ``parameter``), or one named twice.
    TypeError
        If ``systems`` is not a string or a sequence of strings.

    Examples
    --------
    >>> check_systems(["ahe", "zhe"])
    ('ahe', 'zhe')
    >>> check_systems(["ahe", "zhe", "ahe"])
    Traceback (most recent call last):
    ...
    ValueError: thermochronometers names 'ahe' more than once, got ['ahe', 'zhe', 'ahe']; name each once
    >>> check_systems(["ahe", "he"])
    Traceback (most recent call last):
    ...
    ValueError: thermochronometers must be one of 'ahe', 'zhe', 'mar', 'aft', got 'he'
    """
    if systems is None:
        return ()
    if isinstance(systems, str):
        systems = (systems,)
    try:
        items = list(systems)
    except TypeError:
        raise TypeError(f"{parameter} must be a sequence of system names, got {systems!r}") from None
    for name in items:
        if not isinstance(name, str):
            raise TypeError(f"{parameter} must be a sequence of system names (str), got {name!r} in {systems!r}")
        check_name("thermochronometer", name, parameter)
    repeated = sorted({name for name in items if items.count(name) > 1})
    if repeated:
        raise ValueError(f"{parameter} names {', '.join(map(repr, repeated))} more than once, got {items!r}; "
                         "name each once")
    return tuple(items)


def age_fields(systems, options=None) -> dict[str, tuple[str, str, str]]:
    """The fields the systems give: ``{field name: (system name, units, long_name)}``.

    Every system gives its age field (Myr); a fission-track system also its
    mean track length (um, its ``length_field_name``); a (U-Th)/He system
    whose ``options`` name an ``alpha_ejection`` chemistry also its
    predicted raw age (its ``raw_field_name``). The long name of a He age
    says which kinetics and which correction produced it: the diffusion
    solve has no ejection, so its age is what an Ft-corrected measurement
    estimates (Farley 2002's approximation), and the grain's raw age, the
    one a laboratory measures before the correction, is Ft times it.

    Examples
    --------
    >>> list(age_fields(["ahe", "aft"]))
    ['apatite_he__age', 'apatite_ft__age', 'apatite_ft__mean_track_length']
    >>> list(age_fields(["zhe"], {"zhe": {"alpha_ejection": {"u_ppm": 300, "th_ppm": 150}}}))
    ['zircon_he__age', 'zircon_he__raw_age']
    """
    options = dict(options or {})
    out = {}
    for name in check_systems(systems):
        member = get("thermochronometer", name)
        he = getattr(member, "mineral", None) is not None
        note = (f" (alpha ejection not modelled: the Ft-corrected age, Farley 2002's approximation; damage-free "
                f"kinetics of {member.source})") if he else ""
        out[member.field_name] = (name, "Myr", f"{member.label} age of the rock at the surface{note}")
        length = getattr(member, "length_field_name", None)
        if length:
            out[length] = (name, "um", f"{member.label} mean track length of the rock at the surface")
        if he and "alpha_ejection" in options.get(name, {}):
            out[member.raw_field_name] = (
                name, "Myr", f"{member.label} raw (uncorrected) age of the rock at the surface: Ft times the age, "
                f"Ft of the grain (Farley et al. 1996 spheres, Ketcham et al. 2011 stopping distances; damage-free "
                f"kinetics of {member.source})")
    return out


def path_ages(systems, time, temperature, *, options=None) -> dict[str, np.ndarray]:
    """Ages (Myr), and AFT mean track lengths (um), of a batch of paths for each named system.

    Parameters
    ----------
    systems : sequence of str
        Registered thermochronometer names.
    time : array_like, shape (nsteps,) or (npaths, nsteps)
        Model time (Myr), strictly increasing; ages are those at the last time.
    temperature : array_like, shape (npaths, nsteps)
        Temperature (K).
    options : mapping, optional
        ``{system name: {option: value}}`` passed to that system's ``ages``
        (``radius``, ``nodes``, ``rmr0``, ...); for a (U-Th)/He system
        ``alpha_ejection`` (``{"u_ppm", "th_ppm", "sm_ppm"}``) adds the
        grain's predicted raw age, ``Ft`` times the age, with the grain's Ft
        at its ``radius`` (:func:`~litholab.thermochron.alpha_ejection.ft_grain`;
        the diffusion solve has no ejection, so the age itself stands for
        the Ft-corrected one).

    Returns
    -------
    dict
        ``{field name: ndarray (npaths,)}`` with the keys of :func:`age_fields`.

    Examples
    --------
    >>> t = np.linspace(0.0, 10.0, 11)
    >>> out = path_ages(["ahe"], t, np.full((2, 11), 283.15))
    >>> out["apatite_he__age"].round(1).tolist()   # 10 degC: nearly all He retained
    [9.9, 9.9]
    >>> grain = {"ahe": {"alpha_ejection": {"u_ppm": 10.0, "th_ppm": 30.0}}}
    >>> out = path_ages(["ahe"], t, np.full((1, 11), 283.15), options=grain)
    >>> round(float(out["apatite_he__raw_age"][0] / out["apatite_he__age"][0]), 4)   # Ft
    0.7486
    """
    options = dict(options or {})
    out = {}
    for name in check_systems(systems):
        member = get("thermochronometer", name)
        opts = dict(options.get(name, {}))
        chemistry = opts.pop("alpha_ejection", None)
        if hasattr(member, "ages_and_lengths"):
            out[member.field_name], out[member.length_field_name] = member.ages_and_lengths(time, temperature, **opts)
        else:
            out[member.field_name] = member.ages(time, temperature, **opts)
        if chemistry is not None:
            ft = grain_ft(name, chemistry, opts.get("radius"))
            out[member.raw_field_name] = ft * out[member.field_name]
    return out


def grain_ft(system: str, chemistry, radius: float | None = None) -> float:
    """Ft of the (U-Th)/He ``system``'s grain: its ``chemistry`` (ppm) at ``radius`` (m; default the system's).

    Examples
    --------
    >>> round(grain_ft("ahe", {"u_ppm": 10.0, "th_ppm": 30.0}), 4)
    0.7486
    """
    member = get("thermochronometer", system)
    if getattr(member, "mineral", None) is None:
        raise ValueError(f"alpha_ejection applies to the (U-Th)/He systems (ahe, zhe), got {system!r}")
    r = member.radius if radius is None else radius
    return float(ft_grain(member.mineral, r * 1.0e6, **check_chemistry(chemistry, f"{system} alpha_ejection")))


# --------------------------------------------------------------------------- records of a batch of columns
class ColumnHistory:
    """Temperature records of a batch of 1D columns and the exhumation between them.

    Parameters
    ----------
    depth : array_like, shape (nz,)
        Depth of the column nodes (m), uniform from 0 at the surface.
    number_of_columns : int
        Columns in the batch.
    spinup : float, optional
        Duration (Myr) of an assumed history before the first record: each
        column's first recorded geotherm held fixed while the rock exhumes at
        ``spinup_rate``. Default 0 (ages count from the first record).
    spinup_rate : float or array_like, optional
        Exhumation rate during the spin-up (m/Myr), scalar or per column.
    spinup_step : float or None, optional
        Time step of the spin-up part of the paths (Myr); default the spacing
        of the first two records.

    Notes
    -----
    Memory is ``nt x ncol x nz`` float64 (plus the same again while the
    storage doubles). A path needs two records (or a spin-up); before that,
    :meth:`surface_paths` raises.

    Examples
    --------
    >>> z = np.linspace(0.0, 3e3, 4)
    >>> h = ColumnHistory(z, 1)
    >>> for k in range(3):
    ...     h.append(float(k), (273.15 + 0.03 * z)[None, :], [1e3] if k else [0.0])
    >>> t, d, T, deep = h.surface_paths()
    >>> d.tolist(), (T - 273.15).round(6).tolist()
    ([[2000.0, 1000.0, 0.0]], [[60.0, 30.0, 0.0]])
    """

    #: What a restart file keeps (:mod:`litholab.persist`): the records, with their spare capacity.
    restart_fields = ("_n", "_time", "_temperature", "_exhumation")

    def __init__(self, depth, number_of_columns: int, *, spinup: float = 0.0, spinup_rate=0.0,
                 spinup_step: float | None = None):
        z = np.asarray(depth, dtype=float)
        if z.ndim != 1 or z.size < 2 or z[0] != 0.0 or not np.allclose(np.diff(z), z[1] - z[0], rtol=1e-9):
            raise ValueError("depth must be uniformly spaced from 0 at the surface (m)")
        if isinstance(number_of_columns, bool) or int(number_of_columns) != number_of_columns or number_of_columns < 1:
            raise ValueError(f"number_of_columns must be an integer >= 1, got {number_of_columns!r}")
        spinup = float(spinup)
        if not np.isfinite(spinup) or spinup < 0.0:
            raise ValueError(f"spinup must be >= 0 (Myr), got {spinup!r}")
        rate = np.broadcast_to(np.asarray(spinup_rate, dtype=float), (int(number_of_columns),)).copy()
        if not np.all(np.isfinite(rate)):
            raise ValueError("spinup_rate must be finite (m/Myr)")
        if spinup_step is not None and not (np.isfinite(spinup_step) and spinup_step > 0):
            raise ValueError(f"spinup_step must be > 0 (Myr), got {spinup_step!r}")
        self.depth = z
        self.number_of_columns = int(number_of_columns)
        self.spinup, self.spinup_rate, self.spinup_step = spinup, rate, spinup_step
        self._n = 0
        self._time = np.empty(8)
        self._temperature = np.empty((8, self.number_of_columns, z.size))
        self._exhumation = np.empty((8, self.number_of_columns))

    def __len__(self) -> int:
        return self._n

    time = property(lambda self: self._time[: self._n], doc="Record times (Myr), shape (nt,) (a view).")
    temperature = property(lambda self: self._temperature[: self._n],
                           doc="Recorded temperatures (K), shape (nt, ncol, nz) (a view).")

    @property
    def exhumation_rate(self) -> np.ndarray:
        """Mean exhumation rate of each interval between records (m/Myr), shape (nt - 1, ncol)."""
        return self._exhumation[1: self._n] / np.diff(self.time)[:, None]

    def append(self, time: float, temperature, exhumation) -> None:
        """Add a record.

        Parameters
        ----------
        time : float
            Record time (Myr), after the previous record's.
        temperature : array_like, shape (ncol, nz)
            Column temperatures (K).
        exhumation : array_like, shape (ncol,) or scalar
            Exhumation (m, > 0: rock moved up) since the previous record
            (ignored for the first record).
        """
        t = float(time)
        if self._n and not t > self._time[self._n - 1]:
            raise ValueError(f"time must increase from record to record (Myr), got {t!r} after "
                             f"{float(self._time[self._n - 1])!r}")
        temp = np.asarray(temperature, dtype=float)
        if temp.shape != self._temperature.shape[1:]:
            raise ValueError(f"temperature must have shape {self._temperature.shape[1:]} (K), got {temp.shape}")
        if self._n == self._time.size:
            grow = self._time.size
            self._time = np.concatenate([self._time, np.empty(grow)])
            self._temperature = np.concatenate([self._temperature, np.empty((grow,) + temp.shape)])
            self._exhumation = np.concatenate([self._exhumation, np.empty((grow, self.number_of_columns))])
        self._time[self._n] = t
        self._temperature[self._n] = temp
        self._exhumation[self._n] = np.broadcast_to(np.asarray(exhumation, dtype=float), (self.number_of_columns,))
        self._n += 1

    def surface_paths(self, current=None):
        """Paths of the rock at each column's surface at the last record (or at ``current``).

        Parameters
        ----------
        current : (float, array_like, array_like), optional
            ``(time, temperature, exhumation)``: the state now (Myr, K of
            shape (ncol, nz), m since the last record), used as the paths'
            last point when it is after the last record (:func:`after_last`;
            not stored).

        Returns
        -------
        time : ndarray, shape (nt,)
            Path times (Myr), spin-up included (it starts at ``first record -
            spinup``).
        depth : ndarray, shape (ncol, nt)
            Depth of each column's surface sample (m).
        temperature : ndarray, shape (ncol, nt)
            Its temperature (K).
        below_base : ndarray of bool, shape (ncol,)
            Columns whose sample started below the recorded column (its
            temperature there is the base temperature).
        """
        time, temp, exh = self.time, self.temperature, self._exhumation[1: self._n]
        if current is not None and after_last(current[0], time):
            t_now, temp_now, exh_now = current
            time = np.append(time, float(t_now))
            temp = np.concatenate([temp, np.asarray(temp_now, dtype=float)[None]])
            exh = np.concatenate([exh, np.broadcast_to(np.asarray(exh_now, dtype=float),
                                                       (1, self.number_of_columns))])
        if time.size == 0 or (time.size < 2 and self.spinup == 0.0):
            raise ValueError(f"ages need two records or a spin-up; the history holds {time.size}")
        if time.size >= 2:
            depth, path, below = surface_sample_paths(time, self.depth, temp, exh / np.diff(time)[:, None])
        else:
            depth = np.zeros((self.number_of_columns, 1))
            path = temp[0][:, :1].copy()
            below = np.zeros(self.number_of_columns, dtype=bool)
        if self.spinup > 0.0:
            step = self.spinup_step or (float(time[1] - time[0]) if time.size >= 2 else self.spinup / 100.0)
            n = max(1, int(np.ceil(self.spinup / step - 1e-9)))
            before = time[0] - self.spinup + self.spinup * np.arange(n) / n              # (n,) Myr
            spin_depth = depth[:, :1] + self.spinup_rate[:, None] * (time[0] - before)[None, :]
            spin_path = _interpolate_depth(temp[0], self.depth[1] - self.depth[0], spin_depth)
            below |= np.any(spin_depth > self.depth[-1], axis=1)
            time = np.concatenate([before, time])
            depth = np.concatenate([spin_depth, depth], axis=1)
            path = np.concatenate([spin_path, path], axis=1)
        return time, depth, path, below


# --------------------------------------------------------------------------- records of markers by id
def _nearest(x_from, y_from, x_to, y_to) -> np.ndarray:
    """Index into ``(x_from, y_from)`` of the point nearest each ``(x_to, y_to)`` (a k-d tree, exact).

    The tree is built unbalanced with large leaves: it serves one query batch
    per record, so its construction, not its queries, is what to keep cheap.
    """
    from scipy.spatial import cKDTree

    tree = cKDTree(np.column_stack([x_from, y_from]), leafsize=64, balanced_tree=False, compact_nodes=False)
    return tree.query(np.column_stack([x_to, y_to]))[1]


class MarkerHistory:
    """Records of one marker property (temperature, K) by stable marker id at record times.

    At every :meth:`append` the markers present are recorded by id. A marker
    seen for the first time after the first record (injected by population
    control, or entering the recorded set) inherits, for the records before
    its first, the history of the nearest marker (in x, y) that was recorded
    before; ancestry is followed as far back as it goes, so every marker
    present at a record has a full path from the first record. A marker the
    caller marks as ``entering`` (carried in through an inflow side, from
    rock outside the box that was not recorded) holds its first value
    before it: the plate outside is taken as thermally steady. A marker no
    longer present has no value (NaN) at later records.

    Memory is one float64 per marker ever recorded per record.

    Examples
    --------
    >>> h = MarkerHistory()
    >>> h.append(0.0, [0, 1], [0.0, 1.0], [0.0, 0.0], [400.0, 500.0])
    >>> h.append(1.0, [0, 2], [0.0, 0.1], [0.0, 0.0], [395.0, 390.0])   # 1 left, 2 appeared near 0
    >>> t, T = h.paths([2, 1, 0])
    >>> t.tolist(), T.tolist()
    ([0.0, 1.0], [[400.0, 390.0], [500.0, nan], [400.0, 395.0]])
    """

    def __init__(self):
        self._times: list[float] = []
        self._values: list[np.ndarray] = []
        self._slot_ids = np.empty(0, dtype=np.int64)
        self._order = np.empty(0, dtype=np.int64)
        self._sorted_ids = np.empty(0, dtype=np.int64)
        self._first = np.empty(0, dtype=np.int64)
        self._parent = np.empty(0, dtype=np.int64)

    def __len__(self) -> int:
        return len(self._times)

    def restart_state(self) -> dict:
        """The records as arrays (:mod:`litholab.persist`): every record padded with NaN to the last one's length."""
        lengths = np.array([v.size for v in self._values], dtype=np.int64)
        values = np.full((len(self._values), self._slot_ids.size), np.nan)
        for j, record in enumerate(self._values):
            values[j, : record.size] = record
        return {"times": np.asarray(self._times, dtype=float), "values": values, "lengths": lengths,
                "slot_ids": self._slot_ids, "first": self._first, "parent": self._parent}

    def restore_state(self, state) -> None:
        """Put back the records of :meth:`restart_state`."""
        times, values = np.atleast_1d(state["times"]), np.asarray(state["values"], dtype=float)
        self._times = [float(t) for t in times]
        self._values = [values[j, :n].copy() for j, n in enumerate(np.atleast_1d(state["lengths"]))]
        for name in ("slot_ids", "first", "parent"):
            setattr(self, f"_{name}", np.asarray(state[name], dtype=np.int64).reshape(-1))
        self._order = np.argsort(self._slot_ids, kind="stable")      # the id lookup, as append builds it
        self._sorted_ids = self._slot_ids[self._order]

    @property
    def time(self) -> np.ndarray:
        """Record times (Myr), shape (nt,)."""
        return np.asarray(self._times, dtype=float)

    @property
    def ids(self) -> np.ndarray:
        """Ids of every marker ever recorded (int64)."""
        return self._slot_ids.copy()

    def _lookup(self, ids: np.ndarray) -> np.ndarray:
        """Slot of each id (-1 when never recorded)."""
        if self._slot_ids.size == 0:
            return np.full(ids.shape, -1, dtype=np.int64)
        sorted_ids = self._sorted_ids
        pos = np.clip(np.searchsorted(sorted_ids, ids), 0, sorted_ids.size - 1)
        return np.where(sorted_ids[pos] == ids, self._order[pos], -1)

    #: The parent of a marker that holds its first value before it appeared.
    HELD = -2

    def append(self, time: float, ids, x, y, values, *, entering=None) -> None:
        """Record ``values`` of the markers ``ids`` at ``time`` (Myr); ``x``, ``y`` (m) place new markers' parents.

        Parameters
        ----------
        time : float
            Record time (Myr), after the previous record's.
        ids : array_like of int, shape (n,)
            Unique marker ids.
        x, y : array_like, shape (n,)
            Marker positions (m).
        values : array_like, shape (n,)
            The recorded property (temperature, K).
        entering : array_like of bool, shape (n,), optional
            Markers that came in through an inflow side: new ones among them
            take no parent and hold their first value before it.
        """
        t = float(time)
        if self._times and not t > self._times[-1]:
            raise ValueError(f"time must increase from record to record (Myr), got {t!r} after {self._times[-1]!r}")
        ids = np.asarray(ids, dtype=np.int64)
        x, y, values = (np.asarray(a, dtype=float) for a in (x, y, values))
        if not (ids.ndim == 1 and x.shape == y.shape == values.shape == ids.shape):
            raise ValueError(f"ids, x, y and values must be 1D arrays of one length, got shapes {ids.shape}, "
                             f"{x.shape}, {y.shape}, {values.shape}")
        slots = self._lookup(ids)
        new = np.flatnonzero(slots < 0)
        if new.size:
            parent = np.full(new.size, -1, dtype=np.int64)
            old = np.flatnonzero(slots >= 0)
            if self._times and old.size:
                parent = slots[old[_nearest(x[old], y[old], x[new], y[new])]]
            if self._times and entering is not None:
                parent[np.asarray(entering, dtype=bool)[new]] = self.HELD
            start = self._slot_ids.size
            slots[new] = start + np.arange(new.size)
            self._slot_ids = np.concatenate([self._slot_ids, ids[new]])
            self._first = np.concatenate([self._first, np.full(new.size, len(self._times), dtype=np.int64)])
            self._parent = np.concatenate([self._parent, parent])
            self._order = np.argsort(self._slot_ids, kind="stable")
            self._sorted_ids = self._slot_ids[self._order]
        record = np.full(self._slot_ids.size, np.nan)
        record[slots] = values
        self._times.append(t)
        self._values.append(record)

    def paths(self, ids, current=None):
        """Recorded paths of the markers ``ids``.

        Parameters
        ----------
        ids : array_like of int, shape (n,)
            Marker ids, each recorded at least once.
        current : (float, array_like), optional
            ``(time, values)``: the markers' state now (Myr, one value per
            id), added as the paths' last point when it is after the last
            record (not stored).

        Returns
        -------
        time : ndarray, shape (nt,)
            Record times (Myr).
        values : ndarray, shape (n, nt)
            The property at every record; inherited before a marker's first
            record (held at the first value of an ancestor that entered), NaN
            after it is gone (or where no ancestor was recorded).

        Raises
        ------
        KeyError
            For an id never recorded.
        """
        ids = np.atleast_1d(np.asarray(ids, dtype=np.int64))
        slots = self._lookup(ids)
        if np.any(slots < 0):
            raise KeyError(f"marker id {int(ids[np.argmax(slots < 0)])} was never recorded")
        out = np.full((ids.size, len(self._times)), np.nan)
        first_value = np.full(self._slot_ids.size, np.nan)      # each marker's value at its first record
        for j, record in enumerate(self._values):
            born = np.flatnonzero(self._first == j)
            first_value[born] = record[born]
        for j, record in enumerate(self._values):        # a loop over records, vectorised over markers
            s, last = slots.copy(), slots.copy()
            need = self._first[s] > j
            while np.any(need):
                last[need] = s[need]
                s[need] = self._parent[s[need]]
                need = (s >= 0) & (self._first[np.maximum(s, 0)] > j)
            ok = s >= 0
            out[ok, j] = record[s[ok]]
            held = s == self.HELD
            out[held, j] = first_value[last[held]]              # the ancestor that entered, before it did
        time = self.time
        if current is not None and time.size and after_last(current[0], time):
            time = np.append(time, float(current[0]))
            out = np.concatenate([out, np.asarray(current[1], dtype=float)[:, None]], axis=1)
        return time, out


def after_last(t: float, times) -> bool:
    """Whether time ``t`` (Myr) comes after the last of the record ``times`` by more than round-off (or none is)."""
    return len(times) == 0 or float(t) > float(times[-1]) * (1.0 + 1e-12) + 1e-12


__all__ = ["ColumnHistory", "MarkerHistory", "after_last", "age_fields", "check_systems", "path_ages",
           "surface_sample_paths"]
