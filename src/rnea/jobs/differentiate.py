"""Joint velocities and accelerations from sampled positions.

Three methods, all centred (non-causal: no phase lag, each estimate uses samples from both
sides), each along the time axis of a (N, n) array of positions:

* ``savgol`` (default): Savitzky-Golay, a least-squares polynomial of degree ``order`` (3)
  fitted over a sliding window of ``window`` samples (default 0.1 s of samples),
  differentiated at the centre
  (:func:`scipy.signal.savgol_filter`). Smooths noise; needs uniform sampling. In the first
  and last half-window it evaluates the polynomial fitted to the first/last whole window,
  so the estimate there is less accurate (and off-centre).
* ``spline``: a quintic B-spline (:mod:`scipy.interpolate`). Without ``window`` it
  interpolates the samples (no smoothing: for clean data); with ``window`` (seconds, or
  samples times the mean step) it is a least-squares fit with knots that far apart, which
  smooths over about that span. Any sampling, uniform or not.
* ``central``: second-order central differences (:func:`numpy.gradient`, applied twice for
  the acceleration), one-sided second-order at the two ends. No smoothing; any sampling;
  needs no scipy.

Time must be strictly increasing. scipy is imported only when ``savgol`` or ``spline`` runs.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from ..errors import RneaError, TrajectoryError
from ..io.columns import BASE_GROUPS

METHODS = ("savgol", "spline", "central")
#: The default savgol window, in seconds (odd samples nearest it, at least order + 1 and at
#: most the table). A time, not a number of samples, because noise grows into q-double-dot
#: as 1/dt^2: on a 500 Hz UR5 log with 1e-4 rad of noise, 11 samples gave torque errors of
#: 56 N m, 0.1 s below 0.6 N m (tests/test_noisy_derive.py).
DEFAULT_WINDOW_S = 0.1
DEFAULT_ORDER = 3
#: The noise warning (see :func:`noise_warning`): the samples of the cubic fit whose
#: residual estimates the noise in q, the share of q-double-dot's RMS the predicted noise
#: may reach before a warning, and the share the suggested window brings it to.
NOISE_FIT = 7
NOISE_SHARE = 0.02
NOISE_TARGET = 0.005
#: The window of the smooth fit whose q-double-dot RMS is the scale noise is compared with.
SCALE_WINDOW_S = 0.2
#: Integer time stamps whose median step is at least this are not seconds (a log in ms,
#: us or ns): an error suggesting --time-unit.
UNIT_STEP = 0.5
SPLINE_DEGREE = 5
#: Largest relative spread of time steps still taken as uniform (printing round-off).
UNIFORM_TOL = 1e-6


@dataclass(frozen=True)
class Window:
    """A window length: ``value`` samples, or seconds when ``seconds`` is true."""

    value: float
    seconds: bool = False

    @classmethod
    def parse(cls, text) -> Window | None:
        """``"21"`` (samples) or ``"0.02s"`` / ``"20ms"`` (time); None passes through."""
        if text is None or isinstance(text, Window):
            return text
        if isinstance(text, (int, np.integer)):
            return cls(int(text))
        s = str(text).strip().lower()
        m = re.fullmatch(r"([0-9]*\.?[0-9]+(?:e[+-]?[0-9]+)?)\s*(ms|s)?", s)
        if not m:
            raise RneaError(f"--window: expected a number of samples (21) or a time (0.02s, "
                            f"20ms), got '{text}'")
        value = float(m.group(1))
        if m.group(2) is None:
            if value != int(value):
                raise RneaError(f"--window: a number of samples must be whole, got '{text}' "
                                "(add s for seconds)")
            return cls(int(value))
        return cls(value / 1000.0 if m.group(2) == "ms" else value, True)

    def samples(self, dt: float) -> int:
        """The window in samples for a step of ``dt`` seconds (a time becomes odd samples)."""
        if not self.seconds:
            return int(self.value)
        return 2 * int(round(self.value / dt / 2.0)) + 1

    def span(self, dt: float) -> float:
        """The window in seconds."""
        return self.value if self.seconds else self.value * dt

    def __str__(self):
        return f"{self.value:g}s" if self.seconds else f"{int(self.value)} samples"


@dataclass(frozen=True)
class Derivation:
    """How to get qd and qdd from q: a method, its window (None: the method's default) and
    the Savitzky-Golay polynomial order."""

    method: str = "savgol"
    window: Window | None = None
    order: int = DEFAULT_ORDER

    def __post_init__(self):
        if self.method not in METHODS:
            raise RneaError(f"unknown derivation method '{self.method}' (choose one of "
                            f"{', '.join(METHODS)})")
        object.__setattr__(self, "window", Window.parse(self.window))
        if self.method == "central" and self.window is not None:
            raise RneaError("--window applies to savgol and spline; central differences "
                            "use the neighbouring samples only")
        if self.window is not None and self.window.value <= 0:
            raise RneaError(f"--window must be positive, got {self.window}")


def check_time(t: np.ndarray, source=None, name: str = "t") -> np.ndarray:
    """Raise a located one-line error unless ``t`` (N,) is finite and strictly increasing."""
    t = np.asarray(t, dtype=np.float64)
    if t.ndim != 1:
        raise RneaError(f"time must be one column, got shape {t.shape}", source)
    bad = np.flatnonzero(~np.isfinite(t))
    if bad.size:
        r = int(bad[0])
        raise TrajectoryError(f"time {float(t[r])!r} is not finite", source,
                              f"row {r + 1}, column {name}")
    steps = np.diff(t)
    bad = np.flatnonzero(steps <= 0)
    if bad.size:
        r = int(bad[0]) + 1
        raise TrajectoryError(f"time is not strictly increasing: {float(t[r])!r} after "
                              f"{float(t[r - 1])!r} (derivatives need distinct, ordered times)",
                              source,
                              f"row {r + 1}, column {name}")
    return t


def _scipy(what: str):
    try:
        import scipy  # noqa: F401  (only whether it is there)
    except ImportError:
        raise RneaError(f"--method {what} needs scipy, which is not installed: pip install "
                        "'rnea[derive]' (or use --method central)") from None


def check_time_unit(t: np.ndarray, source=None, name: str = "t", flag: str = "--time-unit"):
    """Refuse time stamps that look like ms, us or ns rather than seconds: all integers with
    a median step of at least :data:`UNIT_STEP` (a derivative would be off by 1e3 to 1e9)."""
    if t.shape[0] < 2 or not np.all(t == np.round(t)):
        return
    step = float(np.median(np.diff(t)))
    if step < UNIT_STEP:
        return
    unit, word = (("ms", "milliseconds") if step < 100 else
                  ("us", "microseconds") if step < 1e5 else ("ns", "nanoseconds"))
    raise TrajectoryError(f"integer time stamps {step:g} apart: {name} looks like {word}; "
                          f"give {flag} {unit}", source, f"column {name}")


def derive(t, q, how: Derivation | None = None, source=None, time_name: str = "t", *,
           warnings: list | None = None, window_flag: str = "--window",
           check_unit: bool = True):
    """(qd, qdd), each shaped like ``q``, from positions ``q`` (N,) or (N, n) at times ``t``
    (N,), in the units of q per second and per second squared.

    ``check_unit``: refuse integer stamps that look like ms or ns (:func:`check_time_unit`).
    ``warnings``: a list that gets the noise warning of :func:`noise_warning`, if any
    (``window_flag`` names the option it suggests)."""
    how = how or Derivation()
    t = check_time(t, source, time_name)
    if check_unit:
        check_time_unit(t, source, time_name)
    q = np.asarray(q, dtype=np.float64)
    single = q.ndim == 1
    Q = q[:, None] if single else q
    if Q.shape[0] != t.shape[0]:
        raise RneaError(f"q has {Q.shape[0]} rows, t has {t.shape[0]}", source)
    N = t.shape[0]
    if N < 3:
        raise TrajectoryError(f"need at least 3 rows to differentiate, got {N}", source)
    if how.method == "central":
        qd = np.gradient(Q, t, axis=0, edge_order=2)
        qdd = np.gradient(qd, t, axis=0, edge_order=2)
    elif how.method == "savgol":
        qd, qdd = _savgol(t, Q, how, source, time_name)
    else:
        qd, qdd = _spline(t, Q, how, source)
    if warnings is not None:
        w = noise_warning(t, Q, qdd, how, window_flag)
        if w:
            warnings.append(w)
    if single:
        return qd[:, 0], qdd[:, 0]
    return qd, qdd


def _unit_noise_gain(t, how: Derivation) -> float:
    """The std of q-double-dot that unit white noise in q gives with ``how`` (seeded: the
    same figure every run), over at most 4000 rows away from the ends."""
    N = min(t.shape[0], 4000)
    noise = np.random.default_rng(0).standard_normal((N, 4))
    _, dd = derive(t[:N], noise, how, check_unit=False)
    h = N // 8
    return float(np.sqrt((dd[h:N - h] ** 2).mean()))


def _acceleration_scale(t, Q, dt) -> float:
    """The RMS over rows and joints of q-double-dot from a cubic over
    :data:`SCALE_WINDOW_S` (a smooth estimate: the scale the noise is compared with)."""
    from scipy.signal import savgol_filter

    N = Q.shape[0]
    w = min(max(Window(SCALE_WINDOW_S, True).samples(dt), 11), N - 1 + N % 2)
    qdd = savgol_filter(Q, w, 3, deriv=2, delta=dt, axis=0, mode="interp")
    h = w // 2
    return float(np.sqrt((qdd[h:N - h] ** 2).mean())) if N > 2 * h else 0.0


def _noise_sigma(Q: np.ndarray) -> np.ndarray:
    """The noise std (n,) in each column of uniformly sampled Q (N, n), from the residual of
    a cubic fitted over :data:`NOISE_FIT` samples (its bias on a smooth motion sampled fast
    is far smaller than sensor noise): the residual's variance is sigma^2 (1 - c_0), c_0 the
    fit's weight on the centre sample."""
    from scipy.signal import savgol_coeffs, savgol_filter

    r = Q - savgol_filter(Q, NOISE_FIT, 3, axis=0, mode="interp")
    h = NOISE_FIT // 2
    c0 = savgol_coeffs(NOISE_FIT, 3, use="dot")[h]
    return np.sqrt((r[h:-h] ** 2).mean(axis=0) / (1.0 - c0))


def noise_warning(t, Q, qdd, how: Derivation, flag: str = "--window") -> str | None:
    """A one-line warning when the measurement noise amplified into q-double-dot is a
    sizeable share of it, else None.

    The noise std sigma_j of each column of Q is estimated from a short fit's residual
    (:func:`_noise_sigma`); the method's gain g (std of q-double-dot per unit white noise in
    q) predicts the noise std g sigma_j in the derived qdd_j. The warning is given when, for
    some joint, that is more than :data:`NOISE_SHARE` of the RMS joint acceleration (over
    the rows and joints, from a smooth fit: :func:`_acceleration_scale`) -- the noise's
    share of the inertial torques, joint inertias taken alike -- and it names the savgol
    window (in seconds) that brings every joint to :data:`NOISE_TARGET`. Only for uniform
    sampling and at least 4 :data:`NOISE_FIT` rows (otherwise None); needs scipy.
    """
    N = t.shape[0]
    if N < 4 * NOISE_FIT:
        return None
    steps = np.diff(t)
    dt = (t[-1] - t[0]) / (N - 1)
    if (steps.max() - steps.min()) / dt > UNIFORM_TOL:
        return None
    try:
        from scipy.signal import savgol_coeffs
    except ImportError:
        return None
    sigma = _noise_sigma(Q)
    signal = _acceleration_scale(t, Q, dt)
    if not signal > 0:
        return None
    noise = _unit_noise_gain(t, how) * sigma
    share = noise / signal
    j = int(np.argmax(share))
    if not share[j] > NOISE_SHARE:
        return None
    # savgol's gain is |c2| / dt^2, falling as w^-2.5: the shortest odd window that brings
    # the noisiest joint to the target.
    need = NOISE_TARGET * signal / max(float(sigma.max()), 1e-300)
    fix = None
    order = max(how.order, 2) if how.method == "savgol" else DEFAULT_ORDER
    w = order + 1 + order % 2
    while w <= N:
        g = np.linalg.norm(savgol_coeffs(w, order, deriv=2, delta=dt, use="dot"))
        if g <= need:
            fix = w
            break
        w += 2 if w < 51 else 2 * max(1, w // 20)
    if how.method == "savgol":
        used = f"savgol over {_savgol_samples(how, dt, N, None)} samples"
    else:
        used = how.method
    pct = f"{100 * share[j]:.0f}% of" if share[j] < 10 else f"{share[j]:.0f} times"
    text = (f"noise of about {sigma[j]:.2g} in q{j + 1} (from a {NOISE_FIT}-sample fit's "
            f"residual) gives qdd noise about {pct} the RMS joint "
            f"acceleration ({signal:.3g}) with {used}")
    if fix is None:
        return text + " (the table is too short for a window that smooths it out)"
    opt = "" if how.method == "savgol" else (" --derive-method savgol" if flag.startswith(
        "--derive") else " --method savgol")
    return (text + f"; a window of {fix * dt:.3g}s would bring it to about "
            f"{100 * NOISE_TARGET:.1g}% ({flag} {fix * dt:.3g}s{opt})")


def uniform_step(t: np.ndarray, source=None, time_name="t") -> float:
    """The sampling step if ``t`` is uniform (to :data:`UNIFORM_TOL`), else a one-line error."""
    steps = np.diff(t)
    dt = (t[-1] - t[0]) / (t.shape[0] - 1)
    spread = (steps.max() - steps.min()) / dt
    if spread > UNIFORM_TOL:
        r = int(np.argmax(np.abs(steps - dt))) + 1
        raise TrajectoryError(
            f"savgol needs uniformly sampled time, but steps range from {steps.min():.6g} to "
            f"{steps.max():.6g} s (e.g. {float(t[r])!r} after {float(t[r - 1])!r}); use "
            "--method spline or central, which take any sampling", source,
            f"row {r + 1}, column {time_name}")
    return float(dt)


def _savgol(t, Q, how: Derivation, source, time_name):
    _scipy("savgol")
    from scipy.signal import savgol_filter

    dt = uniform_step(t, source, time_name)
    w = _savgol_samples(how, dt, t.shape[0], source)
    qd = savgol_filter(Q, w, how.order, deriv=1, delta=dt, axis=0, mode="interp")
    qdd = savgol_filter(Q, w, how.order, deriv=2, delta=dt, axis=0, mode="interp")
    return qd, qdd


def _savgol_samples(how: Derivation, dt: float, N: int, source) -> int:
    """The savgol window in samples for a step ``dt`` and N rows, checked. The default
    (:data:`DEFAULT_WINDOW_S`) is kept within [order + 1, N] samples, odd."""
    if how.window is None:
        w = Window(DEFAULT_WINDOW_S, True).samples(dt)
        w = max(w, how.order + 1 + how.order % 2)
        w = min(w, N - 1 + N % 2)
    else:
        w = how.window.samples(dt)
    if w % 2 == 0:
        raise RneaError(f"--window for savgol must be an odd number of samples (a window "
                        f"centred on each sample), got {w}")
    if how.order < 2:
        raise RneaError(f"--order must be at least 2 for an acceleration, got {how.order}")
    if w <= how.order:
        raise RneaError(f"--window ({w} samples) must be longer than --order ({how.order})")
    if w > N:
        raise TrajectoryError(f"--window ({w} samples) is longer than the table ({N} rows)",
                              source)
    return w


def _spline(t, Q, how: Derivation, source):
    _scipy("spline")
    from scipy.interpolate import make_interp_spline, make_lsq_spline

    k = SPLINE_DEGREE
    N = t.shape[0]
    if N <= k:
        raise TrajectoryError(f"a quintic spline needs at least {k + 1} rows, got {N}", source)
    if how.window is None:
        spl = make_interp_spline(t, Q, k=k, axis=0)
    else:
        dt = (t[-1] - t[0]) / (N - 1)
        span = how.window.span(dt)
        pieces = max(1, int(math.floor((t[-1] - t[0]) / span)))
        interior = np.linspace(t[0], t[-1], pieces + 1)[1:-1]
        knots = np.r_[[t[0]] * (k + 1), interior, [t[-1]] * (k + 1)]
        try:
            spl = make_lsq_spline(t, Q, knots, k=k, axis=0)
        except (ValueError, np.linalg.LinAlgError):
            raise TrajectoryError(f"--window {how.window} leaves some spline pieces without "
                                  "enough samples; use a longer window", source) from None
    return spl.derivative(1)(t), spl.derivative(2)(t)


# ---------------------------------------------------------------------------------------
# A table in, the same table with qd and qdd columns out


def joint_columns(header, columns=None, joint_names=None, link_names=None,
                  group: str = "q") -> list[str]:
    """The file's column names of ``group`` (q, qd, qdd) for each joint.

    With ``joint_names`` (a robot's), one per joint; without, as many joints as the header
    has q columns for, counting from 1 (q1, q2, ... or the ``columns`` map's template).
    """
    from ..io.columns import ColumnMap

    columns = columns or ColumnMap()
    if joint_names is not None:
        return columns.group(group, joint_names, link_names or joint_names)
    n = 0
    while True:
        js = tuple(f"j{i}" for i in range(1, n + 2))
        if columns.group("q", js, js)[-1] not in header:
            break
        n += 1
    js = tuple(f"j{i}" for i in range(1, n + 1))
    return columns.group(group, js, js)


def _base_pose_columns(header, floating, source) -> list[str]:
    """The base pose columns to derive from (empty for none): all seven, or an error naming
    the missing ones when the robot is floating or the table has some of them."""
    names = list(BASE_GROUPS["base_pose"])
    absent = [c for c in names if c not in header]
    if floating is False or (floating is None and len(absent) == len(names)):
        return []
    if absent:
        raise TrajectoryError(f"base pose column{'s' if len(absent) > 1 else ''} "
                              f"{', '.join(absent)} missing (a floating base's twist is "
                              f"derived from all of {', '.join(names)})", source, "header")
    return names


def derive_table(source, dest="-", how: Derivation | None = None, *, columns=None,
                 joint_names=None, link_names=None, dt: float | None = None,
                 robot_name: str | None = None,
                 precision=None, allow_nonfinite: bool = False,
                 ignore_extra: bool = False,
                 floating: bool | None = None,
                 warnings: list | None = None,
                 time_unit: str | None = None, options=None,
                 kinds=None) -> tuple[int, list[str]]:
    """``rnea derive``: copy the table and add (or replace) the qd and qdd columns.

    A floating base (``floating`` true: the robot has one; None: the table has the seven
    base pose columns base_x..base_qz): the base twist base_wx..base_vz and its derivative
    base_dwx..base_dvz are added too, derived from the pose on SE(3) (:func:`derive_base`).

    Joints as in :func:`joint_columns`; the time column is t or time (or the ``columns``
    map's); without one, ``dt`` gives a uniform step in seconds. ``warnings``: a list that
    gets the noise warning (:func:`noise_warning`), if any. ``time_unit``: the time column's
    unit (s, ms, us, ns; converted to seconds for the derivatives, the column copied as it
    is); None: seconds, and integer stamps that look like ms or ns are an error. Every
    column is copied (all must be numeric).

    ``options`` (:class:`rnea.jobs.table.TableOptions`): ``degrees``: the q columns of
    revolute and helical joints (``kinds``, a robot's; None: every joint) are in degrees
    and their qd, qdd are written in deg/s, deg/s^2 (converted to radians, derived,
    converted back; prismatic joints and the floating base stay SI). ``start``, ``end``
    (s, after ``time_unit``; they need a time column) and ``every`` select the rows
    *before* the derivation, as ``rnea torques --derive`` does: the rows written are
    derived from the kept rows alone (a fit near the range's ends does not see the rows
    outside it), so ``derive`` then ``torques`` gives the numbers of ``torques --derive``
    with the same options. ``names`` "joints" (needs ``joint_names``): the derived columns
    qd{i}, qdd{i} are named qd_{joint}, qdd_{joint} (copied columns keep their names). Its
    ``time_unit`` is used when ``time_unit`` is None and it is not "s".
    Returns (rows written, names of the columns that were replaced).
    """
    from .table import ANGULAR, TableOptions

    options = options or TableOptions()
    if time_unit is None and options.time_unit != "s":
        time_unit = options.time_unit
    if options.names == "joints" and joint_names is None:
        raise RneaError("--names joints needs the joints' names: give --robot ROBOT")
    from ..io.columns import ColumnMap
    from ..io.outputs import check_distinct_paths
    from ..io.reader import TableReader
    from ..io.writer import TableWriter

    how = how or Derivation()
    columns = columns or ColumnMap()
    check_distinct_paths([source], [dest])
    reader = TableReader(source, allow_nonfinite=allow_nonfinite)
    try:
        header = reader.header
        qcols = joint_columns(header, columns, joint_names, link_names)
        if not qcols:
            first = columns.group("q", ("j1",), ("j1",))[0]
            raise TrajectoryError(f"no joint position columns ({first}, ...) in the header: "
                                  f"{', '.join(header[:12])}"
                                  f"{', ...' if len(header) > 12 else ''} (map other names "
                                  "with --columns)", reader.source, "header")
        if joint_names is not None and not ignore_extra:
            # q7 of a 6-joint robot would be copied but not differentiated.
            from .table import check_extra_columns

            check_extra_columns(columns, header, len(qcols), robot_name or "the robot",
                                reader.source, qcols)
        missing = [c for c in qcols if c not in header]
        if missing:
            raise TrajectoryError(f"missing column{'s' if len(missing) > 1 else ''} "
                                  f"{', '.join(missing)}", reader.source, "header")
        if columns.time is not None and columns.time not in header:
            raise TrajectoryError(f"time column '{columns.time}' not in the header",
                                  reader.source, "header")
        pose_cols = _base_pose_columns(header, floating, reader.source)
        tname = columns.time_column(header)
        if tname is None and dt is None:
            raise TrajectoryError("no time column (t or time): map one with --columns t=NAME, "
                                  "or give the sampling step with --dt SECONDS",
                                  reader.source, "header")
        if tname is not None and dt is not None:
            raise RneaError(f"--dt given but the table has a time column '{tname}'; "
                            "use one or the other", reader.source)
        blocks = [c.columns for c in reader.chunks(list(header))]
        source_name = reader.source
    finally:
        reader.close()
    cols = {h: np.concatenate([b[h] for b in blocks]) if blocks else np.empty(0)
            for h in header}
    N = len(cols[header[0]])
    if dt is not None:
        if not (np.isfinite(dt) and dt > 0):
            raise RneaError(f"--dt must be a finite positive number of seconds, got {dt}")
        t = np.arange(N) * dt
    else:
        t = cols[tname]
        if time_unit is not None:
            from .table import TIME_UNITS

            if time_unit not in TIME_UNITS:
                raise RneaError(f"--time-unit: expected one of {', '.join(TIME_UNITS)}, got "
                                f"{time_unit!r}")
            t = t * TIME_UNITS[time_unit]
    if (options.start is not None or options.end is not None) and tname is None:
        raise TrajectoryError("--start and --end need a time column (t or time, or map one "
                              "with --columns t=NAME)", source_name, "header")
    if options.filters:
        # The rows are selected first and derived alone, as torques --derive does.
        keep, _ = options.keep(N, t)
        cols = {h: v[keep] for h, v in cols.items()}
        t = t[keep]
        N = int(keep.sum())
    Q = np.column_stack([cols[c] for c in qcols]) if N else np.empty((0, len(qcols)))
    angular = ([j for j, k in enumerate(kinds) if k in ANGULAR] if kinds is not None
               else list(range(len(qcols))))
    if options.degrees and angular:
        # In radians, as torques --derive --degrees derives (the same numbers and warning).
        Q[:, angular] = np.radians(Q[:, angular])
    qd, qdd = derive(t, Q, how, source_name, tname or "t", warnings=warnings,
                     check_unit=dt is None and time_unit is None)
    if options.degrees and angular:
        qd[:, angular] = np.degrees(qd[:, angular])
        qdd[:, angular] = np.degrees(qdd[:, angular])
    js = tuple(joint_names) if joint_names is not None else tuple(
        f"j{i}" for i in range(1, len(qcols) + 1))
    ls = tuple(link_names) if link_names is not None else js
    new = dict(zip(columns.group("qd", js, ls), qd.T))
    new.update(zip(columns.group("qdd", js, ls), qdd.T))
    if options.names == "joints":
        named = {}
        for c, v in new.items():
            m = re.fullmatch(r"(qd|qdd)([1-9][0-9]*)", c)
            if m and int(m.group(2)) <= len(js):
                named[f"{m.group(1)}_{js[int(m.group(2)) - 1]}"] = v
                named.setdefault(c, None)  # the index-named column is replaced too
            else:
                named[c] = v
        new = named
    if pose_cols:
        twist, dtwist = derive_base(t, np.column_stack([cols[c] for c in pose_cols]), how,
                                    source_name, tname or "t", check_unit=False)
        new.update(zip(BASE_GROUPS["base_twist"], twist.T))
        new.update(zip(BASE_GROUPS["base_dtwist"], dtwist.T))
    replaced = [h for h in header if h in new]
    new = {c: v for c, v in new.items() if v is not None}
    out_header = [h for h in header if h not in replaced] + list(new)
    data = {**cols, **new}
    writer = TableWriter(dest, out_header, precision)
    try:
        writer.write(np.column_stack([data[h] for h in out_header]))
        writer.commit()
    except BaseException:
        writer.abort()
        raise
    return N, replaced


# ---------------------------------------------------------------------------------------
# A floating base: the body twist and its derivative from the pose samples, on SE(3)
#
# The pose T(t) is never differentiated component by component (a quaternion's components
# are not a vector space). About each sample k, the neighbours are expressed in the
# exponential chart xi_j = log(T_k^-1 T_j), a curve in the vector space se(3) through 0 at
# t_k, and the method's derivative weights are applied to it. With T(t) = T_k exp([xi(t)]),
# T^-1 dT/dt = dexp_xi(xi') = xi' - ad_xi xi' / 2 + O(|xi|^2), so at t_k (xi = 0):
#     V_b = xi'(t_k),   dV_b/dt = xi''(t_k) - ad_{xi'} xi' / 2 = xi''(t_k)
# (ad_x x = [x, x] = 0): the chart's derivatives at 0 are exactly the body twist and its
# derivative (tests/test_derive_se3.py checks it on closed-form motions).

#: Samples on each side of a row in the local interpolating spline of a floating base
#: (the global interpolant's weights decay by about 0.3 a sample: 1e-8 at 15).
SPLINE_REACH = 15
#: Rows whose charts are computed at once (memory: 16 L doubles a row for a stencil of L).
_CHART_BLOCK = 2048


def _lagrange_weights(ts: np.ndarray, t0: float, deriv: int) -> np.ndarray:
    """Weights (L,) of the ``deriv``-th derivative at ``t0`` of the polynomial through the
    values at the L times ``ts``."""
    L = ts.shape[0]
    V = np.vander(ts - t0, L, increasing=True)  # value at ts of the monomials (t - t0)^p
    e = np.zeros(L)
    e[deriv] = math.factorial(deriv)
    return np.linalg.solve(V.T, e)


def _stencils(t: np.ndarray, how: Derivation, source, time_name):
    """(idx (N, L) sample indices, W1, W2 (N, L) weights of the first and second derivative
    at each row, or W2 None for central differences, whose second derivative is the
    gradient of the first as for the joints)."""
    N = t.shape[0]
    if how.method == "central":
        base = np.clip(np.arange(N) - 1, 0, N - 3)
        idx = base[:, None] + np.arange(3)
        W1 = np.stack([_lagrange_weights(t[i], t[k], 1) for k, i in enumerate(idx)])
        return idx, W1, None
    if how.method == "savgol":
        _scipy("savgol")
        from scipy.signal import savgol_coeffs

        dt = uniform_step(t, source, time_name)
        w = _savgol_samples(how, dt, N, source)
        h = w // 2
        idx = np.clip(np.arange(N) - h, 0, N - w)[:, None] + np.arange(w)
        W1 = np.empty((N, w))
        W2 = np.empty((N, w))
        pos = np.arange(N) - idx[:, 0]  # the row's place in its window (h but near the ends)
        for p in np.unique(pos):
            rows = pos == p
            # mode="interp" of savgol_filter: the ends evaluate the first/last window's fit.
            W1[rows] = savgol_coeffs(w, how.order, deriv=1, delta=dt, pos=int(p), use="dot")
            W2[rows] = savgol_coeffs(w, how.order, deriv=2, delta=dt, pos=int(p), use="dot")
        return idx, W1, W2
    return _spline_stencils(t, how, source)


def _spline_stencils(t, how: Derivation, source):
    """The spline's weights, from a local fit about each row (the spline of
    :func:`_spline`, restricted to the samples near the row: interpolating, the
    :data:`SPLINE_REACH` samples on each side; least squares, three knot spans each side)."""
    _scipy("spline")
    from scipy.interpolate import make_interp_spline, make_lsq_spline

    k = SPLINE_DEGREE
    N = t.shape[0]
    if N <= k:
        raise TrajectoryError(f"a quintic spline needs at least {k + 1} rows, got {N}", source)
    if how.window is None:
        reach = SPLINE_REACH
    else:
        dt = (t[-1] - t[0]) / (N - 1)
        span = how.window.span(dt)
        pieces = max(1, int(math.floor((t[-1] - t[0]) / span)))
        grid = np.linspace(t[0], t[-1], pieces + 1)
        reach = int(math.ceil(3 * (grid[1] - grid[0]) / dt)) + k + 1
    L = min(N, 2 * reach + 1)
    idx = np.clip(np.arange(N) - reach, 0, N - L)[:, None] + np.arange(L)
    W1 = np.empty((N, L))
    W2 = np.empty((N, L))
    cache = {}
    for r in range(N):
        ts = t[idx[r]]
        if how.window is None:
            key = (r - idx[r, 0], tuple(np.round((ts - t[r]) / (ts[-1] - ts[0]), 9)))
        else:
            key = None  # the knots move relative to the rows
        if key is not None and key in cache:
            W1[r], W2[r] = cache[key]
            continue
        eye = np.eye(L)
        try:
            if how.window is None:
                spl = make_interp_spline(ts, eye, k=k, axis=0)
            else:
                inner = grid[(grid > ts[0]) & (grid < ts[-1])]
                knots = np.r_[[ts[0]] * (k + 1), inner, [ts[-1]] * (k + 1)]
                spl = make_lsq_spline(ts, eye, knots, k=k, axis=0)
        except (ValueError, np.linalg.LinAlgError):
            raise TrajectoryError(f"--window {how.window} leaves some spline pieces without "
                                  "enough samples; use a longer window", source) from None
        W1[r] = spl.derivative(1)(t[r])
        W2[r] = spl.derivative(2)(t[r])
        if key is not None:
            cache[key] = (W1[r], W2[r])
    return idx, W1, W2


def derive_base(t, pose, how: Derivation | None = None, source=None, time_name: str = "t",
                *, check_unit: bool = True):
    """(V_b, dV_b/dt), each (N, 6), of a floating base from its pose samples ``pose`` (N, 7)
    (x, y, z in m and a unit quaternion qw, qx, qy, qz of T_sb) at times ``t`` (N,) in s.

    V_b = (w_b, v_b) is the body twist of {b} in {b} (rad/s, m/s), dV_b/dt its derivative
    component by component in {b} (rad/s^2, m/s^2), as the base_twist and base_dtwist
    columns. The method and window are those of :func:`derive`, applied in the exponential
    chart about each sample (see the comment above; never to the quaternion's components).
    A rotation between neighbouring samples of more than pi is aliased (as any sampling).
    """
    from ..model.lie import inv_se3_batch, log_se3, pose_matrices

    how = how or Derivation()
    t = check_time(t, source, time_name)
    if check_unit:
        check_time_unit(t, source, time_name)
    pose = np.asarray(pose, dtype=np.float64)
    if pose.ndim != 2 or pose.shape[1] != 7 or pose.shape[0] != t.shape[0]:
        raise RneaError(f"base pose must be ({t.shape[0]}, 7), got {pose.shape}", source)
    N = t.shape[0]
    if N < 3:
        raise TrajectoryError(f"need at least 3 rows to differentiate, got {N}", source)
    idx, W1, W2 = _stencils(t, how, source, time_name)
    T = pose_matrices(pose)
    Tinv = inv_se3_batch(T)
    V = np.empty((N, 6))
    dV = np.empty((N, 6)) if W2 is not None else None
    for lo in range(0, N, _CHART_BLOCK):
        hi = min(N, lo + _CHART_BLOCK)
        xi = log_se3(Tinv[lo:hi, None] @ T[idx[lo:hi]])  # (rows, L, 6)
        V[lo:hi] = np.einsum("rl,rlc->rc", W1[lo:hi], xi)
        if dV is not None:
            dV[lo:hi] = np.einsum("rl,rlc->rc", W2[lo:hi], xi)
    if dV is None:
        dV = np.gradient(V, t, axis=0, edge_order=2)
    return V, dV
