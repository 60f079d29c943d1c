"""Joint velocities and accelerations from sampled positions.

Three methods, all centred (non-causal: no phase lag, each estimate uses samples from both
sides), each along the time axis of a (N, n) array of positions:

* ``savgol`` (default): Savitzky-Golay, a least-squares polynomial of degree ``order`` (3)
  fitted over a sliding window of ``window`` samples (11), differentiated at the centre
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

METHODS = ("savgol", "spline", "central")
DEFAULT_WINDOW = 11
DEFAULT_ORDER = 3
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


def derive(t, q, how: Derivation | None = None, source=None, time_name: str = "t"):
    """(qd, qdd), each shaped like ``q``, from positions ``q`` (N,) or (N, n) at times ``t``
    (N,), in the units of q per second and per second squared."""
    how = how or Derivation()
    t = check_time(t, source, time_name)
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
    if single:
        return qd[:, 0], qdd[:, 0]
    return qd, qdd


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
    window = how.window or Window(DEFAULT_WINDOW)
    w = window.samples(dt)
    N = t.shape[0]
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
    qd = savgol_filter(Q, w, how.order, deriv=1, delta=dt, axis=0, mode="interp")
    qdd = savgol_filter(Q, w, how.order, deriv=2, delta=dt, axis=0, mode="interp")
    return qd, qdd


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


def derive_table(source, dest="-", how: Derivation | None = None, *, columns=None,
                 joint_names=None, link_names=None, dt: float | None = None,
                 robot_name: str | None = None,
                 precision=None, allow_nonfinite: bool = False,
                 ignore_extra: bool = False) -> tuple[int, list[str]]:
    """``rnea derive``: copy the table and add (or replace) the qd and qdd columns.

    Joints as in :func:`joint_columns`; the time column is t or time (or the ``columns``
    map's); without one, ``dt`` gives a uniform step in seconds. Every column is copied
    (all must be numeric). Returns (rows, names of the columns that were replaced).
    """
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
    Q = np.column_stack([cols[c] for c in qcols]) if N else np.empty((0, len(qcols)))
    qd, qdd = derive(t, Q, how, source_name, tname or "t")
    js = tuple(joint_names) if joint_names is not None else tuple(
        f"j{i}" for i in range(1, len(qcols) + 1))
    ls = tuple(link_names) if link_names is not None else js
    new = dict(zip(columns.group("qd", js, ls), qd.T))
    new.update(zip(columns.group("qdd", js, ls), qdd.T))
    replaced = [h for h in header if h in new]
    out_header = [h for h in header if h not in new] + list(new)
    data = {**cols, **new}
    writer = TableWriter(dest, out_header, precision)
    try:
        writer.write(np.column_stack([data[h] for h in out_header]))
        writer.commit()
    except BaseException:
        writer.abort()
        raise
    return N, replaced
