"""Joint velocities and accelerations from sampled positions (and measured velocities).

Four methods, all centred (non-causal: no phase lag, each estimate uses samples from both
sides), each along the time axis of a (N, n) array of positions:

* ``local`` (default): local polynomial regression on the actual time stamps. About each
  row, a polynomial of degree ``order`` (3) is fitted by weighted least squares
  (Epanechnikov weights 1 - u^2, u the time from the window's centre over its half-width h)
  to the samples within h, and differentiated at the row; near a segment's ends the window
  is shifted to stay inside it (as savgol's ``mode="interp"``). On uniform stamps with a
  boxcar weight this would be Savitzky-Golay; the weights fall to zero at the window's
  edges, so a sample entering the window does not make the estimate jump. Any stamps:
  non-uniform, jittered, exactly repeated. A step of more than :data:`GAP_STEPS` median
  steps is a gap, which splits the log into segments derived apart; a row equal to the
  row before (a stale reading: up to :data:`STALE_RUN` rows in a run; longer runs are a
  robot at rest and kept) is left out of the fits and gets the derivatives at its stamp.
  Without ``window``, h is chosen to balance the fit's bias against the noise
  (:func:`choose_window`). With measured velocities (``qd``), qdd is the derivative of a
  fit of degree ``order`` - 1 to them, and qd is kept as measured.
* ``savgol``: Savitzky-Golay, a least-squares polynomial of degree ``order`` (3) fitted over
  a sliding window of ``window`` samples (default 0.1 s of samples), differentiated at the
  centre (:func:`scipy.signal.savgol_filter`). Needs uniform sampling. In the first and
  last half-window it evaluates the polynomial fitted to the first/last whole window.
* ``spline``: a quintic B-spline (:mod:`scipy.interpolate`). Without ``window`` it
  interpolates the samples (no smoothing: for clean data); with ``window`` (seconds, or
  samples times the mean step) it is a least-squares fit with knots that far apart, which
  smooths over about that span. Any sampling, uniform or not.
* ``central``: second-order central differences (:func:`numpy.gradient`, applied twice for
  the acceleration), one-sided second-order at the two ends. No smoothing; any sampling;
  needs no scipy.

The methods with a fixed window (or none) are checked against the noise
(:func:`noise_check`): a warning when the noise they put into qdd is more than
:data:`NOISE_SHARE` of its RMS, an error beyond :data:`NOISE_REFUSE`. Time must be
increasing (strictly, except for ``local``). scipy is imported only when ``savgol`` or
``spline`` runs.

Messages name the options in the words of the caller (``Derivation.names``): the
library's arguments (``method='spline'``), the table API's (``derive_method='spline'``) or
a caller's own (the command line gives its flags); the other errors name the library
arguments among their ``params``.
"""

from __future__ import annotations

import itertools
import math
import re
from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import RneaError, TrajectoryError, Worded
from ..io.columns import BASE_GROUPS
from .table import takes_options

METHODS = ("local", "savgol", "spline", "central")
DEFAULT_METHOD = "local"
#: What is derived: ``auto`` qdd from measured qd when the table has them, else qd and qdd
#: from q; ``qdd`` qdd from measured qd (which must be there); ``all`` qd and qdd from q.
WHATS = ("auto", "qdd", "all")
#: The default savgol window, in seconds (odd samples nearest it, at least order + 1 and at
#: most the table). A time, not a number of samples, because noise grows into q-double-dot
#: as 1/dt^2: on a 500 Hz UR5 log with 1e-4 rad of noise, 11 samples gave torque errors of
#: 56 N m, 0.1 s below 0.6 N m (tests/test_noisy_derive.py).
DEFAULT_WINDOW_S = 0.1
DEFAULT_ORDER = 3
#: The noise check (see :func:`noise_check`): the samples of the cubic fit whose residual
#: estimates the noise, the share of q-double-dot's RMS the predicted noise may reach before
#: a warning, the share beyond which the derivation is refused (the noise is larger than
#: the signal), and the share the suggested savgol window brings it to.
NOISE_FIT = 7
NOISE_SHARE = 0.02
NOISE_REFUSE = 1.0
NOISE_TARGET = 0.005
#: The window of the smooth fit whose q-double-dot RMS is the scale noise is compared with.
SCALE_WINDOW_S = 0.2
#: Time stamps whose median step is at least this are not seconds (a log in ms, us or ns):
#: an error suggesting the time unit, for integer stamps always, for other stamps when there
#: are more than :data:`UNIT_ROWS` rows (pandas writes ms as floats: 0.0, 2.0, 4.0, ...).
UNIT_STEP = 0.5
UNIT_ROWS = 300
SPLINE_DEGREE = 5
#: Largest relative spread of time steps still taken as uniform (printing round-off).
UNIFORM_TOL = 1e-6
#: A step longer than this many median steps is a gap: the local method derives the
#: segments on either side apart.
GAP_STEPS = 10
#: Runs of identical rows up to this long (after the first) are stale readings, left out of
#: the local fits; a longer run is a robot at rest, and kept.
STALE_RUN = 4
#: The pilot fit that estimates the fourth derivative (the bias's factor) is this many times
#: wider than the window it tunes.
PILOT = 2.5
#: The automatic window's half-width grid: from a few samples up to this, in seconds.
MAX_HALF_WIDTH_S = 2.0
#: Rows at which the pilot and the scale are evaluated (spread over the log).
SAMPLE_ROWS = 1000


class Note(Worded):
    """A line saying what rnea chose (the CLI prints ``rnea: note: ...``), in a list of
    warnings."""


#: How the messages name the derivation's options, per caller: (method, window, order,
#: what, time unit, how to say the stamps are seconds); "{}" takes the value. A caller
#: with words of its own (the command line's flags) gives :class:`Derivation` the tuple.
NAMES = {
    "library": (
        "method='{}'",
        "window='{}'",
        "order={}",
        "what='{}'",
        "time_unit='{}'",
        "check_unit=False",
    ),
    "table": (
        "derive_method='{}'",
        "derive_window='{}'",
        "derive_order={}",
        "derive='{}'",
        "time_unit='{}'",
        "derive=Derivation(check_unit=False)",
    ),
}
_KEYS = ("method", "window", "order", "what", "time_unit", "seconds")


def _words(names) -> tuple:
    """The six templates of ``names``: a key of :data:`NAMES`, or the tuple itself."""
    if isinstance(names, str):
        return NAMES[names]
    words = tuple(names)
    if len(words) != len(_KEYS):
        raise ValueError(f"names: expected {len(_KEYS)} templates, got {len(words)}")
    return words


@dataclass(frozen=True)
class Window:
    """A window length: ``value`` samples, or seconds when ``seconds`` is true."""

    value: float
    seconds: bool = False

    @classmethod
    def parse(cls, text, names: str = "library") -> Window | None:
        """``"21"`` (samples) or ``"0.02s"`` / ``"20ms"`` (time); None and ``"auto"`` give
        None (the method's default)."""
        if text is None or isinstance(text, Window):
            return text
        if isinstance(text, (int, np.integer)):
            return cls(int(text))
        s = str(text).strip().lower()
        if s == "auto":
            return None
        flag = _words(names)[1].split("{")[0].rstrip("='").rstrip()
        m = re.fullmatch(r"([0-9]*\.?[0-9]+(?:e[+-]?[0-9]+)?)\s*(ms|s)?", s)
        if not m:
            raise RneaError(
                f"{flag}: expected a number of samples (21), a time (0.02s, "
                f"20ms) or auto, got '{text}'"
            )
        value = float(m.group(1))
        if m.group(2) is None:
            if value != int(value):
                raise RneaError(
                    f"{flag}: a number of samples must be whole, got '{text}' (add s for seconds)"
                )
            return cls(int(value))
        return cls(value / 1000.0 if m.group(2) == "ms" else value, True)

    def samples(self, dt: float) -> int:
        """The window in samples for a step of ``dt`` seconds (a time becomes odd samples)."""
        if not self.seconds:
            return int(self.value)
        return 2 * round(self.value / dt / 2.0) + 1

    def span(self, dt: float) -> float:
        """The window in seconds."""
        return self.value if self.seconds else self.value * dt

    def __str__(self):
        return f"{self.value:g}s" if self.seconds else f"{int(self.value)} samples"


@dataclass(frozen=True)
class Derivation:
    """How to get qd and qdd: a method, its window (None: the method's default, for
    ``local`` chosen from the noise), the polynomial order, and what to derive (see
    :data:`WHATS`). ``names``: how messages name the options (a key of :data:`NAMES`, or
    six templates of the caller's own in their order there);
    ``check_unit``: refuse stamps that look like ms or ns (false when the caller was told
    their unit)."""

    method: str = DEFAULT_METHOD
    window: Window | None = None
    order: int = DEFAULT_ORDER
    what: str = "auto"
    names: str = field(default="library", compare=False)
    check_unit: bool = field(default=True, compare=False)

    def __post_init__(self):
        if isinstance(self.names, str) and self.names not in NAMES:
            raise ValueError(f"names must be one of {', '.join(NAMES)}")
        _words(self.names)
        if self.method not in METHODS:
            raise RneaError(
                f"unknown derivation method {self.opt('method', self.method)} "
                f"(choose one of {', '.join(METHODS)})"
            )
        if self.what not in WHATS:
            raise RneaError(f"{self.opt('what', self.what)}: expected one of {', '.join(WHATS)}")
        object.__setattr__(self, "window", Window.parse(self.window, self.names))
        if self.method == "central" and self.window is not None:
            raise RneaError(
                f"{self.flag('window')} applies to local, savgol and spline; "
                "central differences use the neighbouring samples only"
            )
        if self.window is not None and self.window.value <= 0:
            raise RneaError(f"{self.flag('window')} must be positive, got {self.window}")
        if not isinstance(self.order, (int, np.integer)) or self.order < 2:
            raise RneaError(
                f"{self.flag('order')} must be a whole number of at least 2 for "
                f"an acceleration, got {self.order!r}"
            )
        if self.method == "local" and self.order > 7:
            raise RneaError(
                f"{self.flag('order')} of the local fit must be at most 7, got {self.order}"
            )

    def opt(self, key: str, value) -> str:
        """The option ``key`` with ``value``, in the caller's words."""
        return _words(self.names)[_KEYS.index(key)].format(value)

    def flag(self, key: str) -> str:
        """The option ``key``'s name alone (``window``, ``derive_window``)."""
        text = _words(self.names)[_KEYS.index(key)].split("{")[0]
        return text.rstrip("='").rstrip()

    def __str__(self):
        w = "" if self.window is None else f", window {self.window}"
        return f"{self.method}{w}, order {self.order}"


def check_time(
    t: np.ndarray, source=None, name: str = "t", *, repeats: bool = False, method: str | None = None
) -> np.ndarray:
    """Raise a located one-line error unless ``t`` (N,) is finite and strictly increasing
    (``repeats``: non-decreasing, a stamp may repeat)."""
    t = np.asarray(t, dtype=np.float64)
    if t.ndim != 1:
        raise RneaError(f"time must be one column, got shape {t.shape}", source)
    bad = np.flatnonzero(~np.isfinite(t))
    if bad.size:
        r = int(bad[0])
        raise TrajectoryError(
            f"time {float(t[r])!r} is not finite", source, f"row {r + 1}, column {name}"
        )
    steps = np.diff(t)
    bad = np.flatnonzero(steps < 0 if repeats else steps <= 0)
    if bad.size:
        r = int(bad[0]) + 1
        if repeats or steps[r - 1] < 0:
            why = "derivatives need ordered times"
        else:
            why = (
                f"{method} needs distinct times; the default method, local, takes repeated stamps"
                if method
                else "derivatives need distinct, ordered times"
            )
        raise TrajectoryError(
            f"time is not {'increasing' if repeats else 'strictly increasing'}"
            f": {float(t[r])!r} after {float(t[r - 1])!r} ({why})",
            source,
            f"row {r + 1}, column {name}",
        )
    return t


def _scipy(how: Derivation):
    try:
        import scipy  # noqa: F401  (only whether it is there)
    except ImportError:
        raise RneaError(
            f"{how.opt('method', how.method)} needs scipy, which is not installed: "
            f"pip install 'rnea[derive]' (or use {how.opt('method', 'local')} or "
            f"{how.opt('method', 'central')}, which need only numpy)"
        ) from None


def check_time_unit(
    t: np.ndarray,
    source=None,
    name: str = "t",
    flag: str = "time_unit='{}'",
    seconds: str = "check_unit=False",
):
    """Refuse time stamps that look like ms, us or ns rather than seconds: a median step of
    at least :data:`UNIT_STEP` with integer stamps, or with more than :data:`UNIT_ROWS`
    rows (a derivative would be off by 1e3 to 1e9). ``flag``: the option that says the
    unit, "{}" taking the value (``time_unit='{}'``); ``seconds``: how to say they are
    seconds."""
    if t.shape[0] < 2:
        return
    steps = np.diff(t)
    steps = steps[steps > 0]
    if not steps.size:
        return
    step = float(np.median(steps))
    if step < UNIT_STEP:
        return
    # Whole numbers up to rounding: seconds scaled by 1000 in floating point (0.07 * 1000 is
    # 70.00000000000001) are whole milliseconds still.
    whole = bool(np.all(np.abs(t - np.round(t)) <= 1e-9 * np.maximum(1.0, np.abs(t))))
    if not whole and t.shape[0] <= UNIT_ROWS:
        return
    unit, word = (
        ("ms", "milliseconds")
        if step < 100
        else ("us", "microseconds")
        if step < 1e5
        else ("ns", "nanoseconds")
    )
    kind = "integer time stamps" if whole else "time stamps"
    raise TrajectoryError(
        f"{kind} {step:g} apart: {name} looks like {word}; give "
        f"{flag.format(unit)} (or {seconds} if they are seconds)",
        source,
        f"column {name}",
    )


# ---------------------------------------------------------------------------------------
# The result


@dataclass
class DerivedLog:
    """Joint rates of a log (see :func:`derive_log`).

    ``t`` (N,) s; ``q`` (N, n) as given; ``qd``, ``qdd`` (N, n): qd measured (when given
    and used) or derived, qdd derived, in the units of q per s and per s^2. ``kept`` (N,)
    bool: the rows the fits used (False: a repeated sample, given the derivatives at its
    stamp). ``segments``: (first, end) row ranges derived apart (split at gaps). ``source``
    of qd: "measured" or "derived". ``window_s``, ``window_samples``: the local or savgol
    window (None for the methods without one). ``sigma`` (n,): the estimated noise in the
    fitted column (q, or qd when measured; None when not estimated). ``noise_share``: the
    predicted qdd noise over qdd's RMS (None when not estimated). ``notes``: what was
    chosen, one line each; ``warnings``: what looks wrong."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    kept: np.ndarray
    segments: list
    qd_source: str
    method: str
    window_s: float | None = None
    window_samples: int | None = None
    sigma: np.ndarray | None = None
    noise_share: float | None = None
    notes: list = field(default_factory=list)
    warnings: list = field(default_factory=list)


def derive(
    t,
    q,
    how: Derivation | None = None,
    source=None,
    time_name: str = "t",
    *,
    qd=None,
    warnings: list | None = None,
    window_flag: str | None = None,
    check_unit: bool = True,
):
    """(qd, qdd), each shaped like ``q``, from positions ``q`` (N,) or (N, n) at times ``t``
    (N,), in the units of q per second and per second squared; with measured velocities
    ``qd`` (same shape) and ``how.what`` auto or qdd, qd is returned as given and qdd is
    derived from it. See :func:`derive_log` for the rest.

    ``warnings``: a list that gets the noise warnings and, as :class:`Note`, what was chosen.
    ``window_flag`` is accepted for older callers (``"--derive-window"`` means the table
    API's words, ``names="table"``)."""
    how = how or Derivation()
    if window_flag == "--derive-window" and how.names == "library":
        how = replace(how, names="table")
    q = np.asarray(q, dtype=np.float64)
    single = q.ndim == 1
    res = derive_log(
        t,
        q[:, None] if single else q,
        None if qd is None else (np.asarray(qd, dtype=np.float64)[:, None] if single else qd),
        how,
        source=source,
        time_name=time_name,
        check_unit=check_unit,
    )
    if warnings is not None:
        warnings.extend(res.warnings)
        warnings.extend(res.notes)
    if single:
        return res.qd[:, 0], res.qdd[:, 0]
    return res.qd, res.qdd


def derive_log(
    t,
    q,
    qd=None,
    how: Derivation | None = None,
    *,
    source=None,
    time_name: str = "t",
    check_unit: bool = True,
    labels: dict | None = None,
) -> DerivedLog:
    """The joint rates of a log: t (N,) in s, q (N, n), and optionally measured qd (N, n).

    ``how`` (:class:`Derivation`, default: the local fit with a window chosen from the
    noise). With ``qd`` and ``how.what`` "auto" or "qdd", qd is kept as measured and qdd is
    its derivative; ``how.what`` "all" (or no ``qd``) derives both from q; "qdd" without
    ``qd`` is an error. ``check_unit`` (and ``how.check_unit``): refuse stamps that look
    like ms or ns (:func:`check_time_unit`). Raises :class:`RneaError` on bad input or when
    the noise the method puts into qdd is larger than qdd itself. ``labels``: how the
    messages name column j, ``labels["in q"][j]`` and ``labels["in qd"][j]`` (default
    ``in q{j+1}``, ``in qd{j+1}``).
    """
    how = how or Derivation()
    local = how.method == "local"
    t = check_time(t, source, time_name, repeats=local, method=how.method)
    if check_unit and how.check_unit:
        check_time_unit(t, source, time_name, how.opt("time_unit", "{}"), _words(how.names)[5])
    Q = np.asarray(q, dtype=np.float64)
    if Q.ndim != 2:
        raise RneaError(f"q must be (N, n), got shape {Q.shape}", source)
    if Q.shape[0] != t.shape[0]:
        raise RneaError(f"q has {Q.shape[0]} rows, t has {t.shape[0]}", source)
    QD = None
    if qd is not None and how.what != "all":
        QD = np.asarray(qd, dtype=np.float64)
        if QD.shape != Q.shape:
            raise RneaError(f"qd must be shaped like q {Q.shape}, got {QD.shape}", source)
    elif how.what == "qdd" and qd is None:
        raise RneaError(
            f"{how.opt('what', 'qdd')} derives qdd from measured qd, but there "
            f"are no qd columns (use {how.opt('what', 'all')} to derive both "
            "from q)",
            source,
        )
    N = t.shape[0]
    if N < 3:
        raise TrajectoryError(f"need at least 3 rows to differentiate, got {N}", source)
    if local:
        return _derive_local(t, Q, QD, how, source, time_name, labels)
    if how.method in ("savgol", "spline"):
        _scipy(how)
    Y = Q if QD is None else QD
    if how.method == "central":
        d1 = np.gradient(Y, t, axis=0, edge_order=2)
        out = (d1, np.gradient(d1, t, axis=0, edge_order=2)) if QD is None else (QD, d1)
    elif how.method == "savgol":
        out = _savgol(t, Y, how, source, time_name, QD is not None)
    else:
        out = _spline(t, Y, how, source, QD is not None)
    res = DerivedLog(
        t,
        Q,
        out[0],
        out[1],
        np.ones(N, bool),
        [(0, N)],
        "derived" if QD is None else "measured",
        how.method,
    )
    if how.method == "savgol":
        dt = (t[-1] - t[0]) / (N - 1)
        res.window_samples = _savgol_samples(how, dt, N, source)
        res.window_s = res.window_samples * dt
    noise_check(res, how, Y, source, labels)
    return res


# ---------------------------------------------------------------------------------------
# The local fit


def _stale(t, Y) -> np.ndarray:
    """(N,) bool, True for the rows the fits use: not a repeat of the row before (a stale
    reading) in a run of at most :data:`STALE_RUN` repeats, nor an exact duplicate (the same
    stamp and values)."""
    N = t.shape[0]
    kept = np.ones(N, bool)
    if N < 2:
        return kept
    same = np.all(Y[1:] == Y[:-1], axis=1)
    dup = same & (t[1:] == t[:-1])
    edges = np.diff(np.r_[0, same.astype(np.int8), 0])
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    for a, b in zip(starts, ends):
        if b - a <= STALE_RUN:
            kept[a + 1 : b + 1] = False
    kept[1:][dup] = False
    return kept


def _segments(t, kept) -> list:
    """(first, end) row ranges split where the step between kept rows is more than
    :data:`GAP_STEPS` median steps."""
    rows = np.flatnonzero(kept)
    steps = np.diff(t[rows])
    pos = steps[steps > 0]
    if not pos.size:
        return [(0, t.shape[0])], 0.0
    med = float(np.median(pos))
    cut = rows[1:][steps > GAP_STEPS * med]
    bounds = [0, *cut.tolist(), t.shape[0]]
    return list(itertools.pairwise(bounds)), med


def _windows(tk, tr, h, p):
    """The local fit's window about each time of ``tr`` (B,) among the sorted fit times
    ``tk``: (a, b) the index range of the samples strictly inside, hr the half-width, lam
    the weights' curvature (weights 1 - lam u^2, u = (t - tr) / hr).

    The weights are centred on the row; near an end the half-width grows by what the window
    lacks on that side, so that it still spans 2 h, and the weights flatten (lam from 1 to
    0, uniform at the end row): an estimate there extrapolates, and even weights keep its
    variance lowest (as the first window of savgol's mode="interp"). Where fewer than
    p + 3 samples fall inside (sparse stamps), the half-width grows until they do."""
    need = p + 3
    edge = np.minimum(tr - tk[0], tk[-1] - tr)
    hr = float(h) + np.maximum(float(h) - edge, 0.0)
    whole = np.maximum(tr - tk[0], tk[-1] - tr) * 1.0001 + 1e-300
    for _ in range(60):
        wide = hr >= whole
        hr = np.minimum(hr, whole)
        a = np.searchsorted(tk, tr - hr, "right")
        b = np.searchsorted(tk, tr + hr, "left")
        short = (b - a) < need
        if not short.any() or np.all(wide[short]):
            break
        hr = np.where(short & ~wide, hr * 1.25, hr)
    return a, b, hr, np.clip(edge / h, 0.0, 1.0)


def _moment_fit(tk, Yk, te, h, p, nus, step):
    """{nu: (R, m)}: the local fit of :func:`_windows` at the sorted times ``te`` (R,) to
    the samples (tk, Yk) (K,), (K, m), by prefix sums of moments: O(K) whatever the window.

    The rows are grouped in blocks spanning at most h; with x = (t - c) / h about the
    centre c of each block (|x| stays below about 2.5, so the binomial shifts lose little:
    about 1e-9 of qdd), the sums over a window of x^j and x^j y are differences of prefix
    sums; sum w u^k and sum w u^k y follow from u = (x - d) h / hr and w = 1 - lam u^2. The
    fit's coefficients give the derivatives at the row (u = 0) directly. Blocks are done
    many at a time (padded), so the work is a few array operations per group."""
    R, m = te.shape[0], Yk.shape[1]
    K = tk.shape[0]
    out = {nu: np.empty((R, m)) for nu in nus}
    nx, ny = 2 * p + 3, p + 3  # powers of x needed: w u^k up to k = 2p, w u^k y up to p
    k = np.arange(nx)
    binom = np.array([[math.comb(i, j) for j in range(nx)] for i in range(nx)], float)
    expo = np.clip(k[:, None] - k[None, :], 0, None)
    fact = [math.factorial(i) for i in range(p + 1)]
    kk = np.arange(p + 1)
    H = kk[:, None] + kk[None, :]
    bid = np.floor((te - te[0]) / h).astype(np.int64)
    starts = np.flatnonzero(np.r_[True, bid[1:] != bid[:-1]])
    ends = np.r_[starts[1:], R]
    per = max(1, int(4000 // max(1, int(3 * h / step))))
    for g0 in range(0, starts.shape[0], per):
        bs, be = starts[g0 : g0 + per], ends[g0 : g0 + per]
        lo, hi = int(bs[0]), int(be[-1])
        tr = te[lo:hi]
        a, b, hr, lam = _windows(tk, tr, h, p)
        gid = np.repeat(np.arange(bs.shape[0]), be - bs)
        s0 = np.minimum.reduceat(a, bs - lo)
        e0 = np.maximum.reduceat(b, bs - lo)
        c = te[(bs + be - 1) // 2]
        ref = np.clip((s0 + e0) // 2, 0, K - 1)
        Ls = int((e0 - s0).max())
        idx = np.minimum(s0[:, None] + np.arange(Ls), K - 1)
        x = (tk[idx] - c[:, None]) / h
        y = Yk[idx] - Yk[ref][:, None, :]  # smaller sums
        X = x[..., None] ** k
        PX = np.concatenate([np.zeros((X.shape[0], 1, nx)), np.cumsum(X, axis=1)], axis=1)
        PY = np.cumsum(X[..., :ny, None] * y[:, :, None, :], axis=1)
        PY = np.concatenate([np.zeros((X.shape[0], 1, ny, m)), PY], axis=1)
        ia, ib = a - s0[gid], b - s0[gid]
        Xs = PX[gid, ib] - PX[gid, ia]  # (B, nx)
        Ys = PY[gid, ib] - PY[gid, ia]  # (B, ny, m)
        d = (tr - c[gid]) / h
        sc = h / hr
        # u^k = sc^k sum_j C(k, j) (-d)^(k - j) x^j
        T = binom[None] * (-d[:, None, None]) ** expo[None] * sc[:, None, None] ** k[None, :, None]
        M = np.einsum("bkj,bj->bk", T, Xs)
        Nm = np.einsum("bkj,bjm->bkm", T[:, :ny, :ny], Ys)
        A = M[:, H] - lam[:, None, None] * M[:, H + 2]
        rhs = Nm[:, : p + 1] - lam[:, None, None] * Nm[:, 2 : p + 3]
        beta = np.linalg.solve(A, rhs)  # (B, p + 1, m): y = sum beta_k u^k
        for nu in nus:
            out[nu][lo:hi] = beta[:, nu] * (fact[nu] / hr**nu)[:, None]
    return out


def _kernels(tk, tr, h, p, nus):
    """Blocks of local-fit weights: for the evaluation times ``tr`` (R,), yields
    (slice of tr, idx (B, L) into the sorted fit times ``tk``, {nu: W (B, L)}) with
    W @ y[idx] the nu-th derivative at tr of the degree-``p`` fit of weights 1 - u^2 over
    half-width ``h`` (widened where fewer than p + 3 samples fall inside, and near the ends
    of [tk[0], tk[-1]], see below)."""
    need = p + 3
    R = tr.shape[0]
    est = max(1, int(np.searchsorted(tk, tk[0] + 2 * h)))
    B = max(32, min(R, 200_000 // max(est, need)))
    fact = np.array([math.factorial(k) for k in range(p + 1)], float)
    for lo in range(0, R, B):
        trb = tr[lo : lo + B]
        a, b, hr, lam = _windows(tk, trb, h, p)
        c = trb
        count = b - a
        L = int(count.max())
        j = np.arange(L)
        idx = np.minimum(a[:, None] + j, tk.shape[0] - 1)
        inside = j < count[:, None]
        U = (tk[idx] - c[:, None]) / hr[:, None]
        w = np.where(inside, np.clip(1.0 - lam[:, None] * U * U, 0.0, None), 0.0)
        # The normal matrix from the moments sum w u^k (a Hankel matrix), built by repeated
        # products: far cheaper than the (B, L, p + 1) powers.
        S = np.empty((trb.shape[0], 2 * p + 1))
        wu = w.copy()
        S[:, 0] = wu.sum(axis=1)
        for k in range(1, 2 * p + 1):
            wu *= U
            S[:, k] = wu.sum(axis=1)
        A = S[:, np.arange(p + 1)[:, None] + np.arange(p + 1)]
        ur = (trb - c) / hr
        E = np.zeros((trb.shape[0], p + 1, len(nus)))
        for i, nu in enumerate(nus):
            for k in range(nu, p + 1):
                E[:, k, i] = fact[k] / fact[k - nu] * ur ** (k - nu) / hr**nu
        G = np.linalg.solve(A, E)
        Wk = {}
        for i, nu in enumerate(nus):
            acc = np.repeat(G[:, p, i][:, None], L, axis=1)  # Horner: sum_k G_k u^k
            for k in range(p - 1, -1, -1):
                acc *= U
                acc += G[:, k, i][:, None]
            Wk[nu] = w * acc
        yield slice(lo, lo + trb.shape[0]), idx, Wk


def _local_fit(t, Y, rows_fit, h, p, nus, rows_eval):
    """{nu: (R, m)} the nu-th derivatives at the rows ``rows_eval`` of the local fit of
    degree ``p`` and half-width ``h`` to Y at the rows ``rows_fit`` (one segment)."""
    tk = t[rows_fit]
    steps = np.diff(tk)
    step = float(np.median(steps[steps > 0])) if np.any(steps > 0) else h
    te = t[rows_eval]
    inner = (te - tk[0] >= h) & (tk[-1] - te >= h)
    if (
        rows_eval.shape[0] == rows_fit.shape[0]
        and np.array_equal(rows_eval, rows_fit)
        and steps.size
        and np.ptp(steps) <= UNIFORM_TOL * step
        and inner.sum() > 64
    ):
        # Uniform stamps, every row kept: inside, one kernel for every row, a correlation
        # (the same fit, at the cost of a filter); the ends by moments.
        out = _moment_fit(tk, Y[rows_fit], te[~inner], h, p, nus, step)
        full = {nu: np.empty((te.shape[0], Y.shape[1])) for nu in nus}
        Yk = Y[rows_fit]
        first = int(np.argmax(inner))
        for nu in nus:
            W, _x = _centre_kernel(step, h, p, nu)
            half = W.shape[0] // 2
            full[nu][~inner] = out[nu]
            for j in range(Y.shape[1]):
                c = np.correlate(Yk[:, j], W, "valid")  # c[i] is centred on row i + half
                full[nu][inner, j] = c[first - half : first - half + int(inner.sum())]
        return full
    return _moment_fit(tk, Y[rows_fit], te, h, p, nus, step)


def _noise_sigma_t(t, Y) -> np.ndarray | None:
    """The noise std (m,) in each column of Y (K, m) sampled at the times ``t`` (K,), from
    the residual r of a cubic fitted (unweighted) over :data:`NOISE_FIT` consecutive
    samples: var r = sigma^2 (1 - H), H the fit's weight on its centre sample (the hat
    matrix's diagonal, on the actual stamps). r^2 / (1 - H) is averaged over the rows but
    its largest 2 % (a few outliers, or the fit's bias where the motion is sharp), scaled
    to a Gaussian's variance. None when fewer than 2 NOISE_FIT rows."""
    K = t.shape[0]
    half = NOISE_FIT // 2
    if K < 2 * NOISE_FIT:
        return None
    centres = np.arange(half, K - half)
    if centres.shape[0] > 50_000:  # plenty for the average; the cost stays bounded
        centres = centres[np.linspace(0, centres.shape[0] - 1, 50_000).astype(np.int64)]
    ratios = []
    for lo in range(0, centres.shape[0], 50_000):
        cs = centres[lo : lo + 50_000]
        idx = cs[:, None] + np.arange(-half, half + 1)
        X = t[idx] - t[cs][:, None]
        scale = X[:, -1] - X[:, 0]
        ok = (np.diff(t[idx], axis=1) > 0).sum(axis=1) >= 4
        cs, idx, X, scale = cs[ok], idx[ok], X[ok], scale[ok]
        if not cs.size:
            continue
        X = X / scale[:, None]
        P = X[..., None] ** np.arange(4)
        A = np.einsum("blk,blj->bkj", P, P)
        e0 = np.zeros((cs.shape[0], 4, 1))
        e0[:, 0, 0] = 1.0
        g = np.linalg.solve(A, e0)[:, :, 0]
        wts = np.einsum("blk,bk->bl", P, g)
        H = wts[:, half]
        r = Y[cs] - np.einsum("bl,blm->bm", wts, Y[idx])
        ratios.append(r * r / np.maximum(1.0 - H, 1e-3)[:, None])
    if not ratios:
        return None
    # The mean of the lowest 98 % (robust to a few outliers, steadier than the median): for
    # a chi-squared variable with one degree of freedom it is 0.87346 of the whole mean.
    x = np.sort(np.concatenate(ratios), axis=0)
    keep = max(1, int(0.98 * x.shape[0]))
    return np.sqrt(x[:keep].mean(axis=0) / 0.8734650)


def _noise_sigma(Q: np.ndarray) -> np.ndarray:
    """:func:`_noise_sigma_t` of uniformly sampled Q (N, n)."""
    return _noise_sigma_t(np.arange(Q.shape[0], dtype=float), np.asarray(Q, float))


def _centre_kernel(dt, h, p, nu):
    """The weights (2k+1,) and offsets (s) of the local fit's nu-th derivative at the
    centre of a uniform stencil of step ``dt`` and half-width ``h``."""
    k = max(int(h / dt), 1)
    x = np.arange(-k, k + 1) * dt
    u = x / h
    w = np.clip(1.0 - u * u, 0.0, None)
    P = u[:, None] ** np.arange(p + 1)
    A = (P * w[:, None]).T @ P
    e = np.zeros(p + 1)
    e[nu] = math.factorial(nu) / h**nu
    return w * (P @ np.linalg.solve(A, e)), x


def _gain_bias(dt, hs, p, nu):
    """(g, b, P): for each half-width in ``hs``, the noise gain g (std of the estimate per
    unit white noise) and the bias factor b of the local fit's nu-th derivative on a
    uniform stencil: bias = b y^(P), P the first power the fit does not reproduce."""
    P = p + 1 if (p + 1 - nu) % 2 == 0 else p + 2
    g = np.empty(len(hs))
    b = np.empty(len(hs))
    for i, h in enumerate(hs):
        K, x = _centre_kernel(dt, h, p, nu)
        g[i] = np.sqrt(K @ K)
        b[i] = abs(K @ (x**P)) / math.factorial(P)
    return g, b, P


def _spread(segs, rows_per, limit=SAMPLE_ROWS):
    """Rows to evaluate a pilot at: at most ``limit``, spread over the segments."""
    total = sum(len(r) for r in rows_per)
    take = []
    for rows in rows_per:
        k = max(1, round(limit * len(rows) / max(total, 1)))
        take.append(rows[np.linspace(0, len(rows) - 1, min(k, len(rows))).astype(np.int64)])
    return take


def choose_window(t, Y, segments, kept, sigma, p, nu, step):
    """The half-width h (s) of the local fit of degree ``p`` to Y (q, or measured qd) whose
    ``nu``-th derivative is qdd, balancing, summed over the joints, the squared bias
    b(h)^2 (Y^(P))^2 against the noise g(h)^2 sigma^2 in qdd; and the gain g(h) there.

    g and b are those of the fit on a uniform stencil of the median ``step``
    (:func:`_gain_bias`); P is the first power the fit does not reproduce (4 for a cubic's
    second derivative of q, 3 for a quadratic's first derivative of qd: h^2 q^(4) times a
    constant either way). The RMS of Y^(P) over the log comes from a pilot fit of degree
    P + 1 to Y, :data:`PILOT` times wider than the window it tunes (its own noise
    subtracted; where the pilot sees mostly its own noise, the window is widened), and the
    two are iterated to a fixed point from 0.1 s."""
    h_min = 4.0 * step
    longest = max(float(t[e - 1] - t[s]) for s, e in segments)
    h_max = max(h_min, min(MAX_HALF_WIDTH_S, 0.5 * longest))
    grid = h_min * 1.06 ** np.arange(int(np.log(h_max / h_min) / np.log(1.06)) + 2)
    grid = grid[grid <= h_max * 1.06]
    g, b, D = _gain_bias(step, grid, p, nu)
    s2 = float(np.sum(np.asarray(sigma) ** 2))
    fits = [np.flatnonzero(kept[s:e]) + s for s, e in segments]
    evals = _spread(segments, [np.arange(s, e) for s, e in segments])
    sq = np.asarray(sigma) ** 2
    Q = Y
    h = float(np.clip(0.1, grid[0], grid[-1]))
    for _ in range(12):
        hp = min(PILOT * h, 0.5 * longest * 1.0001)
        est = []
        for rows_fit, rows_eval in zip(fits, evals):
            if rows_fit.shape[0] >= D + 4:
                est.append(_local_fit(t, Q, rows_fit, hp, D + 1, (D,), rows_eval)[D])
        if not est:
            break
        d2 = (np.concatenate(est) ** 2).mean(axis=0)
        gp, _, _ = _gain_bias(step, [hp], D + 1, D)
        noise = (gp[0] ** 2) * sq
        signal = float(np.maximum(d2 - noise, 0.0).sum())
        if signal < float(noise.sum()) and h < grid[-1]:
            # The pilot sees mostly its own noise: q^(D) is too small to measure at this
            # width, so the bias allows a wider window; look wider.
            h = float(min(1.5 * h, grid[-1]))
            continue
        mse = b**2 * signal + g**2 * s2
        new = float(grid[int(np.argmin(mse))])
        if abs(new / h - 1) < 0.03:
            h = new
            break
        h = new
    return h, float(g[int(np.argmin(abs(grid - h)))])


def sigma_q(t, Q, fits):
    """The noise std (n,) of Q's columns over the segments' fit rows (zeros if unknown)."""
    parts = [_noise_sigma_t(t[r], Q[r]) for r in fits if r.shape[0] >= 2 * NOISE_FIT]
    parts = [s for s in parts if s is not None]
    return np.max(parts, axis=0) if parts else np.zeros(Q.shape[1])


def _checked_segments(t, kept, segments, p, source, time_name) -> list:
    """The rows each segment's fits use (the kept ones); an error naming a segment with too
    few distinct stamps for a fit of degree ``p``."""
    fits = [np.flatnonzero(kept[s:e]) + s for s, e in segments]
    for (s, e), rows in zip(segments, fits):
        distinct = np.unique(t[rows]).shape[0]
        if distinct < p + 3:
            gaps = "" if len(segments) == 1 else " between gaps"
            raise TrajectoryError(
                f"{distinct} distinct time stamps{gaps} (t = {t[s]:.6g} to {t[e - 1]:.6g} s) "
                f"are too few for a local fit of degree {p} (at least {p + 3}); leave them "
                "out with `start`/`end`",
                source,
                f"rows {s + 1}-{e}, column {time_name}",
                params=("start", "end"),
            )
    return fits


def _column(unit: str, j: int, labels: dict | None) -> str:
    """How messages name column j of a fit: ``in q{j+1}`` (``unit`` "in q"), or its label."""
    return f"{unit}{j + 1}" if labels is None else labels[unit][j]


def _derive_local(t, Q, QD, how: Derivation, source, time_name, labels=None) -> DerivedLog:
    N, n = Q.shape
    measured = QD is not None
    Y = QD if measured else Q
    kept = _stale(t, Y if not measured else np.hstack([Q, QD]))
    segments, step = _segments(t, kept)
    p = how.order - 1 if measured else how.order
    nus = (1,) if measured else (1, 2)
    nu = nus[-1]
    fits = _checked_segments(t, kept, segments, p, source, time_name)
    if step <= 0:
        raise TrajectoryError("every time stamp is the same", source, f"column {time_name}")
    sigma = sigma_q(t, Y, fits)
    auto = how.window is None
    if auto:
        h, gain = choose_window(t, Y, segments, kept, sigma, p, nu, step)
    else:
        h = 0.5 * how.window.span(step)
        inside = 2 * int(np.ceil(h / step - 1e-9) - 1) + 1  # samples the fit weighs
        if inside < p + 1:  # too few to fit the polynomial at all
            m = (p + 1) // 2
            raise TrajectoryError(
                f"{how.opt('window', how.window)} weighs {max(inside, 1)} sample"
                f"{'s' if inside > 1 else ''} of {step:.3g}s: a local fit of degree {p} "
                f"needs at least {2 * m + 1} ({(2 * m + 1) * step:.3g}s)",
                source,
                f"column {time_name}",
            )
        gain = float(_gain_bias(step, [h], p, nu)[0][0])
    d1 = np.empty((N, n))
    d2 = np.empty((N, n))
    for (s, e), rows in zip(segments, fits):
        est = _local_fit(t, Y, rows, h, p, nus, np.arange(s, e))
        if measured:
            d2[s:e] = est[1]
        else:
            d1[s:e], d2[s:e] = est[1], est[2]
    res = DerivedLog(
        t,
        Q,
        QD if measured else d1,
        d2,
        kept,
        segments,
        "measured" if measured else "derived",
        "local",
        2 * h,
        round(2 * h / step) + 1,
        sigma,
    )
    scale = float(np.sqrt(np.mean(d2[np.isfinite(d2)] ** 2))) if np.isfinite(d2).any() else 0.0
    noise = gain * sigma
    share = float(noise.max() / scale) if scale > 0 else 0.0
    res.noise_share = share
    what = "qdd from the measured qd" if measured else "qd and qdd from q"
    unit = "in qd" if measured else "in q"
    j = int(np.argmax(sigma)) if sigma.size else 0
    chose = "chosen for the noise" if auto else "as given"
    text = (
        f"derived {what} by local {_degree(p)} fits on the time stamps: window "
        f"{2 * h:.3g}s (about {res.window_samples} samples of {step:.3g}s), {chose}: "
        f"noise about {sigma[j]:.2g} {_column(unit, j, labels)} (from a {NOISE_FIT}-sample fit's "
        f"residual), predicted qdd noise {_pct(share)} its RMS ({scale:.3g})"
    )
    gaps = len(segments) - 1
    if gaps:
        bounds = [t[e] - t[e - 1] for _, e in segments[:-1]]
        k = int(np.argmax(bounds))
        text += (
            f"; {gaps} gap{'s' if gaps > 1 else ''} (steps over {GAP_STEPS} times the "
            f"median, the longest {bounds[k]:.3g}s at t = {t[segments[k][1]]:.6g}): "
            f"{len(segments)} segments derived apart"
        )
    stale = int(N - kept.sum())
    if stale:
        text += (
            f"; {stale} repeated sample{'s' if stale > 1 else ''} (a row equal to the "
            "one before) left out of the fits"
        )
    if auto or gaps or stale:
        res.notes.append(Note(text))
    if share > NOISE_SHARE:
        if auto:
            res.warnings.append(
                f"the log is noisy: even with the window that balances "
                f"noise and bias, the predicted qdd noise is {_pct(share)} "
                f"its RMS (noise about {sigma[j]:.2g} {_column(unit, j, labels)})"
            )
        else:
            _noise_verdict(
                res,
                how,
                share,
                sigma[j],
                j,
                scale,
                f"local over {2 * h:.3g}s",
                source,
                None,
                _column(unit, j, labels),
            )
    return res


def _degree(p):
    return {2: "quadratic", 3: "cubic", 4: "quartic", 5: "quintic"}.get(p, f"degree-{p}")


def _pct(share):
    return f"about {100 * share:.2g}% of" if share < 10 else f"about {share:.0f} times"


# ---------------------------------------------------------------------------------------
# The noise check of the methods with a fixed window


def _unit_noise_gain(t, how: Derivation, measured: bool) -> float:
    """The std of q-double-dot that unit white noise in q (or in measured qd) gives with
    ``how`` on these stamps (seeded: the same figure every run), over at most 4000 rows away
    from the ends."""
    N = min(t.shape[0], 4000)
    tt = t[:N]
    noise = np.random.default_rng(0).standard_normal((N, 4))
    if how.method == "central":
        d = np.gradient(noise, tt, axis=0, edge_order=2)
        dd = d if measured else np.gradient(d, tt, axis=0, edge_order=2)
    elif how.method == "savgol":
        dd = _savgol(tt, noise, how, None, "t", measured)[1]
    else:
        dd = _spline(tt, noise, how, None, measured)[1]
    h = N // 8
    return float(np.sqrt((dd[h : N - h] ** 2).mean()))


def _acceleration_scale(t, Q) -> float:
    """The RMS over rows and joints of q-double-dot from a local cubic over
    :data:`SCALE_WINDOW_S` (a smooth estimate: the scale the noise is compared with)."""
    rows = np.arange(t.shape[0])
    ev = rows[np.linspace(0, rows.shape[0] - 1, min(rows.shape[0], SAMPLE_ROWS)).astype(np.int64)]
    qdd = _local_fit(t, Q, rows, 0.5 * SCALE_WINDOW_S, 3, (2,), ev)[2]
    return float(np.sqrt((qdd**2).mean()))


def noise_check(res: DerivedLog, how: Derivation, Y, source=None, labels=None):
    """Adds to ``res.warnings`` a line when the measurement noise amplified into qdd by a
    method with a fixed window (or none) is more than :data:`NOISE_SHARE` of qdd's RMS;
    raises when it is more than :data:`NOISE_REFUSE` (the result would be mostly noise).

    The noise std sigma_j of each fitted column (q, or measured qd) is estimated from a
    short fit's residual (:func:`_noise_sigma_t`, any stamps); the method's gain g (std of
    qdd per unit white noise, on these stamps) predicts the noise g sigma_j in qdd_j,
    compared with the RMS joint acceleration (over the rows and joints, from a smooth local
    fit: :func:`_acceleration_scale`) -- the noise's share of the inertial torques, joint
    inertias taken alike. The message names the window (savgol) or the method that helps.
    Needs at least 4 :data:`NOISE_FIT` rows; otherwise nothing is checked."""
    t = res.t
    N = t.shape[0]
    if N < 4 * NOISE_FIT or np.unique(t).shape[0] < N:
        return
    if not np.all(np.isfinite(Y)):
        return
    sigma = _noise_sigma_t(t, Y)
    if sigma is None:
        return
    res.sigma = sigma
    signal = _acceleration_scale(t, res.q)
    if not signal > 0:
        return
    measured = res.qd_source == "measured"
    noise = _unit_noise_gain(t, how, measured) * sigma
    share = noise / signal
    j = int(np.argmax(share))
    res.noise_share = float(share[j])
    if not share[j] > NOISE_SHARE:
        return
    if how.method == "savgol":
        dt = (t[-1] - t[0]) / (N - 1)
        used = f"savgol over {_savgol_samples(how, dt, N, None)} samples"
    else:
        used = how.method + ("" if how.window is None else f" with window {how.window}")
    _noise_verdict(
        res,
        how,
        float(share[j]),
        float(sigma[j]),
        j,
        signal,
        used,
        source,
        sigma,
        _column("in qd" if measured else "in q", j, labels),
    )


def _noise_verdict(res, how, share, sig, j, signal, used, source, sigma, unit):
    text = (
        f"noise of about {sig:.2g} {unit} (from a {NOISE_FIT}-sample fit's "
        f"residual) gives qdd noise {_pct(share)} the RMS joint acceleration "
        f"({signal:.3g}) with {used}"
    )
    fix = None
    t = res.t
    N = t.shape[0]
    if how.method == "savgol" and sigma is not None:
        # savgol's gain is |c2| / dt^2, falling as w^-2.5: the shortest odd window that
        # brings the noisiest joint to the target.
        from scipy.signal import savgol_coeffs

        dt = (t[-1] - t[0]) / (N - 1)
        need = NOISE_TARGET * signal / max(float(np.max(sigma)), 1e-300)
        order = max(how.order, 2)
        w = order + 1 + order % 2
        while w <= N:
            c = savgol_coeffs(
                w, order, deriv=1 if res.qd_source == "measured" else 2, delta=dt, use="dot"
            )
            if np.linalg.norm(c) <= need:
                fix = (
                    f"; a window of {w * dt:.3g}s would bring it to about "
                    f"{100 * NOISE_TARGET:.1g}% ({how.opt('window', f'{w * dt:.3g}s')})"
                )
                break
            w += 2 if w < 51 else 2 * max(1, w // 20)
        if fix is None:
            fix = " (the table is too short for a window that smooths it out)"
    if fix is None:
        if how.method == "local":
            fix = f"; leave out {how.flag('window')} to have the window chosen for the noise"
        else:
            fix = (
                f"; the default method chooses a window for this noise "
                f"({how.opt('method', 'local')})"
            )
    if share > NOISE_REFUSE:
        raise TrajectoryError(
            f"refusing to derive: {text}, so the result would be mostly noise{fix}", source
        )
    res.warnings.append(text + fix)


# ---------------------------------------------------------------------------------------
# savgol and spline


def uniform_step(t: np.ndarray, source=None, time_name="t", how: Derivation | None = None) -> float:
    """The sampling step if ``t`` is uniform (to :data:`UNIFORM_TOL`), else a one-line error."""
    how = how or Derivation("savgol")
    steps = np.diff(t)
    dt = (t[-1] - t[0]) / (t.shape[0] - 1)
    spread = (steps.max() - steps.min()) / dt
    if spread > UNIFORM_TOL:
        r = int(np.argmax(np.abs(steps - dt))) + 1
        raise TrajectoryError(
            f"savgol needs uniformly sampled time, but steps range from {steps.min():.6g} to "
            f"{steps.max():.6g} s (e.g. {float(t[r])!r} after {float(t[r - 1])!r}); use "
            f"{how.opt('method', 'local')} (the default), {how.opt('method', 'spline')} or "
            f"{how.opt('method', 'central')}, which take any sampling",
            source,
            f"row {r + 1}, column {time_name}",
        )
    return float(dt)


def _savgol(t, Y, how: Derivation, source, time_name, first_only=False):
    """(d1, d2) of Y by savgol; ``first_only``: (Y, d1), Y being measured qd."""
    _scipy(how)
    from scipy.signal import savgol_filter

    dt = uniform_step(t, source, time_name, how)
    w = _savgol_samples(how, dt, t.shape[0], source)
    d1 = savgol_filter(Y, w, how.order, deriv=1, delta=dt, axis=0, mode="interp")
    if first_only:
        return Y, d1
    d2 = savgol_filter(Y, w, how.order, deriv=2, delta=dt, axis=0, mode="interp")
    return d1, d2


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
        raise RneaError(
            f"{how.flag('window')} for savgol must be an odd number of samples (a "
            f"window centred on each sample), got {w}"
        )
    if w <= how.order:
        raise RneaError(
            f"{how.flag('window')} ({w} samples) must be longer than "
            f"{how.flag('order')} ({how.order})"
        )
    if w > N:
        raise TrajectoryError(
            f"{how.flag('window')} ({w} samples) is longer than the table ({N} rows)", source
        )
    return w


def _spline(t, Y, how: Derivation, source, first_only=False):
    """(d1, d2) of Y by the quintic spline; ``first_only``: (Y, d1)."""
    _scipy(how)
    from scipy.interpolate import make_interp_spline, make_lsq_spline

    k = SPLINE_DEGREE
    N = t.shape[0]
    if k >= N:
        raise TrajectoryError(f"a quintic spline needs at least {k + 1} rows, got {N}", source)
    if how.window is None:
        spl = make_interp_spline(t, Y, k=k, axis=0)
    else:
        dt = (t[-1] - t[0]) / (N - 1)
        span = how.window.span(dt)
        pieces = max(1, math.floor((t[-1] - t[0]) / span))
        interior = np.linspace(t[0], t[-1], pieces + 1)[1:-1]
        knots = np.r_[[t[0]] * (k + 1), interior, [t[-1]] * (k + 1)]
        try:
            spl = make_lsq_spline(t, Y, knots, k=k, axis=0)
        except (ValueError, np.linalg.LinAlgError):
            raise TrajectoryError(
                f"{how.opt('window', how.window)} leaves some spline "
                "pieces without enough samples; use a longer window",
                source,
            ) from None
    if first_only:
        return Y, spl.derivative(1)(t)
    return spl.derivative(1)(t), spl.derivative(2)(t)


# ---------------------------------------------------------------------------------------
# A table in, the same table with qd and qdd columns out


def joint_columns(
    header, columns=None, joint_names=None, link_names=None, group: str = "q"
) -> list[str]:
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
        raise TrajectoryError(
            f"base pose column{'s' if len(absent) > 1 else ''} "
            f"{', '.join(absent)} missing (a floating base's twist is "
            f"derived from all of {', '.join(names)})",
            source,
            "header",
        )
    return names


class DerivedTable(tuple):
    """What :func:`derive_table` returns: the pair (rows written, names of the columns that
    were replaced), with ``warnings``, the derivation's noise warnings and, as
    :class:`Note`, what it chose."""

    warnings: list

    def __new__(cls, pair, warnings=()):
        self = super().__new__(cls, pair)
        self.warnings = list(warnings)
        return self


@takes_options
def derive_table(
    source,
    dest="-",
    how: Derivation | None = None,
    *,
    columns=None,
    joint_names=None,
    link_names=None,
    dt: float | None = None,
    robot_name: str | None = None,
    precision=None,
    allow_nonfinite: bool = False,
    ignore_extra: bool = False,
    floating: bool | None = None,
    warnings: list | None = None,
    time_unit: str | None = None,
    options=None,
    kinds=None,
    model=None,
) -> DerivedTable:
    """``rnea derive``: copy the table and add (or replace) the qd and qdd columns.

    A floating base (``floating`` true: the robot has one; None: the table has the seven
    base pose columns base_x..base_qz): the base twist base_wx..base_vz and its derivative
    base_dwx..base_dvz are added too, derived from the pose on SE(3) (:func:`derive_base`).

    Joints as in :func:`joint_columns`; the time column is t or time (or the ``columns``
    map's); without one, ``dt`` gives a uniform step in seconds. The result's ``warnings``
    are the noise warnings and, as :class:`Note`, what was chosen (``warnings``, a list,
    also gets them, for older callers). ``time_unit``: the time column's
    unit (s, ms, us, ns; converted to seconds for the derivatives, the column copied as it
    is); None: seconds, and integer stamps that look like ms or ns are an error. Every
    column is copied (all must be numeric).

    ``options`` (:class:`rnea.jobs.table.TableOptions`): ``degrees``: the q columns of
    revolute and helical joints (``kinds``, a robot's; None: every joint) are in degrees
    and their qd, qdd are written in deg/s, deg/s^2 (converted to radians, derived,
    converted back; prismatic joints and the floating base stay SI). ``start``, ``end``
    (s, after ``time_unit``; they need a time column) and ``every`` select the rows
    *before* the derivation, as :func:`rnea.jobs.torques.torques` with ``derive`` does:
    the rows written are derived from the kept rows alone (a fit near the range's ends
    does not see the rows outside it), so ``derive`` then ``torques`` gives the numbers
    of ``torques`` with ``derive``
    with the same options. ``names`` "joints" (needs ``joint_names``): the derived columns
    qd{i}, qdd{i} are named qd_{joint}, qdd_{joint} (copied columns keep their names). Its
    ``time_unit`` is used when ``time_unit`` is None and it is not "s".
    ``model``: a robot with ball joints (``joint_names``, ``link_names`` its independent
    joints'): the columns are its coordinates' (:func:`rnea.io.columns.joint_columns`, a
    ball's NAME_qw..NAME_qz in, NAME_wx..NAME_wz and NAME_dwx..NAME_dwz out, derived on
    the rotations: :func:`derive_coordinates`); ignored for a robot without them.
    Returns a :class:`DerivedTable`: (rows written, names of the columns that were
    replaced), with the ``warnings``.
    """
    from .table import ANGULAR

    if time_unit is None and options.time_unit != "s":
        time_unit = options.time_unit
    if options.names == "joints" and joint_names is None:
        raise RneaError(
            "`names` joints needs the joints' names: give `joint_names`",
            params=("names", "joint_names"),
        )
    from ..io import columns as colnames
    from ..io.columns import ColumnMap
    from ..io.outputs import check_distinct_paths
    from ..io.reader import TableReader
    from ..io.writer import TableWriter

    how = how or Derivation()
    columns = columns or ColumnMap()
    # The columns of a ball robot's coordinates (a ball's named ones); else per joint.
    balls = model is not None and bool(model.coordinates.balls)
    check_distinct_paths([source], [dest])
    reader = TableReader(source, allow_nonfinite=allow_nonfinite)
    try:
        header = reader.header
        if balls:
            qcols = colnames.joint_columns(columns, "q", model)
        else:
            qcols = joint_columns(header, columns, joint_names, link_names)
        if not qcols:
            first = columns.group("q", ("j1",), ("j1",))[0]
            raise TrajectoryError(
                f"no joint position columns ({first}, ...) in the header: "
                f"{', '.join(header[:12])}"
                f"{', ...' if len(header) > 12 else ''} (map other names "
                "with `columns`)",
                reader.source,
                "header",
                params=("columns",),
            )
        if joint_names is not None and not ignore_extra:
            # q7 of a 6-joint robot would be copied but not differentiated, and so would a
            # floating base's pose on a fixed-base robot (floating False).
            from .table import check_extra_columns

            check_extra_columns(
                columns,
                header,
                len(colnames.user_joints(model)) if balls else len(qcols),
                robot_name or "the robot",
                reader.source,
                qcols,
                floating=floating,
            )
        missing = [c for c in qcols if c not in header]
        if missing:
            raise TrajectoryError(
                f"missing column{'s' if len(missing) > 1 else ''} {', '.join(missing)}",
                reader.source,
                "header",
            )
        if columns.time is not None and columns.time not in header:
            raise TrajectoryError(
                f"time column '{columns.time}' not in the header", reader.source, "header"
            )
        pose_cols = _base_pose_columns(header, floating, reader.source)
        tname = columns.time_column(header)
        if tname is None and dt is None:
            raise TrajectoryError(
                "no time column (t or time): map one with `columns` t=NAME, "
                "or give the sampling step with `dt` SECONDS",
                reader.source,
                "header",
                params=("columns", "dt"),
            )
        if tname is not None and dt is not None:
            raise RneaError(
                f"`dt` given but the table has a time column '{tname}'; use one or the other",
                reader.source,
                params=("dt",),
            )
        blocks = [c.columns for c in reader.chunks(list(header))]
        source_name = reader.source
    finally:
        reader.close()
    cols = {h: np.concatenate([b[h] for b in blocks]) if blocks else np.empty(0) for h in header}
    N = len(cols[header[0]])
    if dt is not None:
        if not (np.isfinite(dt) and dt > 0):
            raise RneaError(
                f"`dt` must be a finite positive number of seconds, got {dt}", params=("dt",)
            )
        t = np.arange(N) * dt
    else:
        t = cols[tname]
        if time_unit is not None:
            from .table import TIME_UNITS

            if time_unit not in TIME_UNITS:
                raise RneaError(
                    f"`time_unit`: expected one of {', '.join(TIME_UNITS)}, got {time_unit!r}",
                    params=("time_unit",),
                )
            t = t * TIME_UNITS[time_unit]
    if (options.start is not None or options.end is not None) and tname is None:
        raise TrajectoryError(
            "`start` and `end` need a time column (t or time, or map one with `columns` t=NAME)",
            source_name,
            "header",
            params=("start", "end", "columns"),
        )
    if options.filters:
        # The rows are selected first and derived alone, as torques with derive does.
        keep, _ = options.keep(N, t)
        cols = {h: v[keep] for h, v in cols.items()}
        t = t[keep]
        N = int(keep.sum())
    Q = np.column_stack([cols[c] for c in qcols]) if N else np.empty((0, len(qcols)))
    js = (
        tuple(joint_names)
        if joint_names is not None
        else tuple(f"j{i}" for i in range(1, len(qcols) + 1))
    )
    ls = tuple(link_names) if link_names is not None else js
    if balls:
        from .table import angular_columns

        qdcols = colnames.joint_columns(columns, "qd", model)
        qddcols = colnames.joint_columns(columns, "qdd", model)
        angular, angular_v = angular_columns(model, "q")[0], angular_columns(model, "qd")[0]
    else:
        qdcols = columns.group("qd", js, ls)
        qddcols = columns.group("qdd", js, ls)
        angular = (
            [j for j, k in enumerate(kinds) if k in ANGULAR]
            if kinds is not None
            else list(range(len(qcols)))
        )
        angular_v = angular
    QD = None
    if how.what != "all" and all(c in header for c in qdcols):
        QD = np.column_stack([cols[c] for c in qdcols]) if N else np.empty((0, len(qdcols)))
    if options.degrees and angular:
        # In radians, as torques derives with derive and degrees (the same numbers, warning).
        Q[:, angular] = np.radians(Q[:, angular])
        if QD is not None:
            QD[:, angular_v] = np.radians(QD[:, angular_v])
    res = derive_coordinates(
        t,
        Q,
        QD,
        how,
        model.coordinates if balls else None,
        source=source_name,
        time_name=tname or "t",
        check_unit=dt is None and time_unit is None,
    )
    said = res.warnings + res.notes
    if warnings is not None:
        warnings.extend(said)
    qd, qdd = res.qd, res.qdd
    if options.degrees and angular_v:
        qd = qd.copy()
        qd[:, angular_v] = np.degrees(qd[:, angular_v])
        qdd[:, angular_v] = np.degrees(qdd[:, angular_v])
    new = {} if QD is not None else dict(zip(qdcols, qd.T))
    new.update(zip(qddcols, qdd.T))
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
        twist, dtwist = derive_base(
            t,
            np.column_stack([cols[c] for c in pose_cols]),
            base_derivation(how, res),
            source_name,
            tname or "t",
            check_unit=False,
        )
        new.update(zip(BASE_GROUPS["base_twist"], twist.T))
        new.update(zip(BASE_GROUPS["base_dtwist"], dtwist.T))
    replaced = [h for h in header if h in new]
    new = {c: v for c, v in new.items() if v is not None}
    out_header = [h for h in header if h not in replaced] + list(new)
    data = {**cols, **new}
    from ..io.outputs import OutputSet

    with OutputSet() as out:
        writer = out.add(TableWriter(dest, out_header, precision))
        writer.write(np.column_stack([data[h] for h in out_header]))
    return DerivedTable((N, replaced), said)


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
        _scipy(how)
        from scipy.signal import savgol_coeffs

        dt = uniform_step(t, source, time_name, how)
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
    _scipy(how)
    from scipy.interpolate import make_interp_spline, make_lsq_spline

    k = SPLINE_DEGREE
    N = t.shape[0]
    if k >= N:
        raise TrajectoryError(f"a quintic spline needs at least {k + 1} rows, got {N}", source)
    if how.window is None:
        reach = SPLINE_REACH
    else:
        dt = (t[-1] - t[0]) / (N - 1)
        span = how.window.span(dt)
        pieces = max(1, math.floor((t[-1] - t[0]) / span))
        grid = np.linspace(t[0], t[-1], pieces + 1)
        reach = math.ceil(3 * (grid[1] - grid[0]) / dt) + k + 1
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
            raise TrajectoryError(
                f"{how.opt('window', how.window)} leaves some spline "
                "pieces without enough samples; use a longer window",
                source,
            ) from None
        W1[r] = spl.derivative(1)(t[r])
        W2[r] = spl.derivative(2)(t[r])
        if key is not None:
            cache[key] = (W1[r], W2[r])
    return idx, W1, W2


def derive_base(
    t,
    pose,
    how: Derivation | None = None,
    source=None,
    time_name: str = "t",
    *,
    check_unit: bool = True,
):
    """(V_b, dV_b/dt), each (N, 6), of a floating base from its pose samples ``pose`` (N, 7)
    (x, y, z in m and a unit quaternion qw, qx, qy, qz of T_sb) at times ``t`` (N,) in s.

    V_b = (w_b, v_b) is the body twist of {b} in {b} (rad/s, m/s), dV_b/dt its derivative
    component by component in {b} (rad/s^2, m/s^2), as the base_twist and base_dtwist
    columns. The method and window are those of :func:`derive`, applied in the exponential
    chart about each sample (see the comment above; never to the quaternion's components);
    the local method's automatic window is chosen from the positions and the quaternions'
    vector parts.
    A rotation between neighbouring samples of more than pi is aliased (as any sampling).
    """
    from ..model.lie import inv_se3_batch, log_se3, pose_matrices

    how = how or Derivation()
    t = check_time(t, source, time_name, repeats=how.method == "local", method=how.method)
    if check_unit and how.check_unit:
        check_time_unit(t, source, time_name, how.opt("time_unit", "{}"), _words(how.names)[5])
    pose = np.asarray(pose, dtype=np.float64)
    if pose.ndim != 2 or pose.shape[1] != 7 or pose.shape[0] != t.shape[0]:
        raise RneaError(f"base pose must be ({t.shape[0]}, 7), got {pose.shape}", source)
    N = t.shape[0]
    if N < 3:
        raise TrajectoryError(f"need at least 3 rows to differentiate, got {N}", source)
    T = pose_matrices(pose)
    Tinv = inv_se3_batch(T)
    if how.method == "local":
        return _derive_base_local(t, pose, T, Tinv, how, source, time_name)
    return _chart_stencil(
        t, lambda r, j: log_se3(Tinv[r][:, None] @ T[j]), 6, how, source, time_name
    )


def _chart_stencil(t, chart, d: int, how: Derivation, source, time_name):
    """The first and second derivatives (N, d) at each row of the chart coordinates
    ``chart(rows, samples)`` -> (B, L, d) (the samples (B, L) in the chart about each of
    the rows (B,)) by the weights of a method other than local (:func:`_stencils`)."""
    N = t.shape[0]
    idx, W1, W2 = _stencils(t, how, source, time_name)
    V = np.empty((N, d))
    dV = np.empty((N, d)) if W2 is not None else None
    for lo in range(0, N, _CHART_BLOCK):
        hi = min(N, lo + _CHART_BLOCK)
        xi = chart(slice(lo, hi), idx[lo:hi])  # (rows, L, d)
        V[lo:hi] = np.einsum("rl,rlc->rc", W1[lo:hi], xi)
        if dV is not None:
            dV[lo:hi] = np.einsum("rl,rlc->rc", W2[lo:hi], xi)
    if dV is None:
        dV = np.gradient(V, t, axis=0, edge_order=2)
    return V, dV


def _chart_local(t, chart, d: int, segments, fits, h: float, p: int):
    """:func:`_chart_stencil` by the local fit of degree ``p`` and half-width ``h`` (s),
    segment by segment, each fitted to its rows ``fits`` (the kept ones)."""
    N = t.shape[0]
    V = np.empty((N, d))
    dV = np.empty((N, d))
    for (s, e), rows in zip(segments, fits):
        ev = np.arange(s, e)
        for sl, idx, W in _kernels(t[rows], t[ev], h, p, (1, 2)):
            r = ev[sl]
            xi = chart(r, rows[idx])  # (B, L, d)
            V[r] = np.einsum("rl,rlc->rc", W[1], xi)
            dV[r] = np.einsum("rl,rlc->rc", W[2], xi)
    return V, dV


def _derive_base_local(t, pose, T, Tinv, how: Derivation, source, time_name):
    """:func:`derive_base` by the local fit: its weights about each row applied to the
    chart of that row, segment by segment, repeated poses left out of the fits."""
    from ..model.lie import log_se3

    kept = _stale(t, pose)
    segments, step = _segments(t, kept)
    p = how.order
    fits = _checked_segments(t, kept, segments, p, source, time_name)
    if how.window is None:
        Y = np.column_stack([pose[:, :3], _rotation_proxy(pose[:, 3:])])
        h, _ = choose_window(t, Y, segments, kept, sigma_q(t, Y, fits), p, 2, step)
    else:
        h = 0.5 * how.window.span(step)
    return _chart_local(t, lambda r, j: log_se3(Tinv[r][:, None] @ T[j]), 6, segments, fits, h, p)


def _rotation_proxy(quat) -> np.ndarray:
    """(N, 3): twice the vector part of the quaternions (N, 4) with their signs made
    continuous (q and -q are one rotation), the rotation vector to first order: the
    columns a window is chosen from and whose noise is estimated."""
    quat = np.array(quat, dtype=np.float64)
    flip = np.r_[False, np.cumsum(np.einsum("ij,ij->i", quat[1:], quat[:-1]) < 0) % 2 == 1]
    quat[flip] *= -1  # keep the path continuous
    return 2 * quat[:, 1:]


def derive_coordinates(
    t,
    q,
    qd=None,
    how: Derivation | None = None,
    coordinates=None,
    *,
    source=None,
    time_name: str = "t",
    check_unit: bool = True,
) -> DerivedLog:
    """:func:`derive_log` of a robot's coordinates (``model.coordinates``): q (N, nq) with a
    unit quaternion (qw, qx, qy, qz) per ball joint, measured qd (N, nv) optional; the
    result's qd and qdd are (N, nv), a ball's the child's angular velocity in the child
    frame (rad/s, MuJoCo's qvel) and its rate (rad/s^2).

    A ball's quaternion is never differentiated component by component: about each row k,
    the samples j of the window are expressed as rotation vectors phi_j = log(q_k^-1 q_j)
    (:func:`rnea.model.ball.difference`), a curve through 0 at t_k, and the method's weights
    are applied to it; with R(t) = R_k exp([phi(t)]), w = phi'(t_k) and dw/dt = phi''(t_k)
    exactly (the SO(3) part of :func:`derive_base`'s argument). The window, the kept rows
    and the segments are the scalar joints': they are chosen once for all the columns, a
    ball's counted by :func:`_rotation_proxy` of its quaternions. With measured velocities a
    ball's dw is the derivative of its w columns, as a scalar joint's qdd. Coordinates
    without ball joints (None, trivial, mimic joints alone): :func:`derive_log` itself.
    """
    balls = coordinates.balls if coordinates is not None else ()
    if not balls:
        return derive_log(t, q, qd, how, source=source, time_name=time_name, check_unit=check_unit)
    from ..model import ball as sphere

    how = how or Derivation()
    Q = np.asarray(q, dtype=np.float64)
    if Q.ndim != 2 or Q.shape[1] != coordinates.nq:
        raise RneaError(f"q must be (N, {coordinates.nq}), got shape {Q.shape}", source)
    # One column per velocity coordinate: a scalar joint's q, a ball's rotation proxy.
    Y = np.empty((Q.shape[0], coordinates.nv))
    labels: dict = {"in q": [], "in qd": []}
    for i, j in enumerate(coordinates.joints, 1):
        if j.kind == "ball":
            Y[:, j.v0 : j.v0 + 3] = _rotation_proxy(Q[:, j.q0 : j.q0 + 4])
            labels["in q"] += [f"in {j.name}'s rotation ({c})" for c in "xyz"]
            labels["in qd"] += [f"in {j.name}_w{c}" for c in "xyz"]
        else:
            Y[:, j.v0] = Q[:, j.q0]
            labels["in q"].append(f"in q{i}")
            labels["in qd"].append(f"in qd{i}")
    res = derive_log(
        t,
        Y,
        qd,
        how,
        source=source,
        time_name=time_name,
        check_unit=check_unit,
        labels=labels,
    )
    res.q = Q
    if res.qd_source == "measured":
        return res
    t = res.t
    for b in balls:
        quat = sphere.normalized(Q[:, b.q0 : b.q0 + 4])

        def chart(r, j, quat=quat):
            rows = quat[r]
            L = j.shape[1]
            phi = sphere.difference(np.repeat(rows, L, axis=0), quat[j.reshape(-1)])
            return phi.reshape(rows.shape[0], L, 3)

        if how.method == "local":
            fits = [np.flatnonzero(res.kept[s:e]) + s for s, e in res.segments]
            w, dw = _chart_local(t, chart, 3, res.segments, fits, 0.5 * res.window_s, how.order)
        else:
            w, dw = _chart_stencil(t, chart, 3, how, source, time_name)
        res.qd[:, b.v0 : b.v0 + 3] = w
        res.qdd[:, b.v0 : b.v0 + 3] = dw
    return res


def base_derivation(how: Derivation, res: DerivedLog) -> Derivation:
    """The derivation of a floating base beside the joints of ``res``: the local method's
    window chosen for the joints is used for the base too."""
    if how.method == "local" and how.window is None and res.window_s:
        return replace(how, window=Window(res.window_s, True))
    return how


def add_measured_qd(table, how: Derivation) -> bool:
    """Read the measured qd columns of an :class:`rnea.jobs.table.InputTable` too when it
    has all of them and ``how.what`` is not "all" (True); otherwise leave it (False)."""
    if how.what == "all" or "qd" in table.names:
        return "qd" in table.names and how.what != "all"
    from ..io.columns import joint_columns

    names = joint_columns(table.columns, "qd", table.model)  # the coordinates' (mimic joints')
    if all(c in table.reader.header for c in names):
        table.names["qd"] = names
        return True
    return False


def derived_chunks(table, how: Derivation, warnings: list | None = None):
    """The chunks of an :class:`rnea.jobs.table.InputTable` (read with q, and a floating
    base's pose), with qd and qdd (and the base's twist and its derivative) derived.

    A smoothing window reaches across chunk boundaries (and a spline spans the whole file),
    so the t and q columns (and measured qd, :func:`add_measured_qd`) are first read whole
    (8 (n + 1) bytes a row, 8 n more with qd) and differentiated at once; the chunks are
    then read again and given their slices. The result is the same whatever the chunking,
    and the same as ``rnea derive`` followed by ``rnea torques``. ``warnings``: gets the
    derivation's warnings and, as :class:`Note`, what it chose."""
    if table.time_name is None:
        raise TrajectoryError(
            "`derive` needs a time column (t or time; map another with `columns` t=NAME)",
            table.source,
            "header",
            params=("derive", "columns"),
        )
    measured = add_measured_qd(table, how)
    floating = table.model.floating
    n = table.model.coordinates.nv  # the coordinates' (mimic joints have none)
    parts = [(rows.t, rows["q"], rows.groups.get("qd"), rows["base_pose"]) for rows in table]
    t = np.concatenate([p[0] for p in parts]) if parts else np.empty(0)
    nq = table.model.coordinates.nq
    q = np.concatenate([p[1] for p in parts]) if parts else np.empty((0, nq))
    qd = None
    if measured:
        qd = np.concatenate([p[2] for p in parts]) if parts else np.empty((0, n))
    # Stamps that look like ms or ns are refused, unless the time unit was said
    # (t is then in seconds already).
    given = getattr(getattr(table, "options", None), "time_unit", "s") != "s"
    res = derive_coordinates(
        t,
        q,
        qd,
        how,
        table.model.coordinates,
        source=table.source,
        time_name=table.time_name,
        check_unit=not given,
    )
    if warnings is not None:
        warnings.extend(res.warnings + res.notes)
    if floating:  # the base twist and its derivative from the pose, on SE(3)
        pose = np.concatenate([p[3] for p in parts]) if parts else np.empty((0, 7))
        twist, dtwist = derive_base(
            t, pose, base_derivation(how, res), table.source, table.time_name, check_unit=False
        )
    for rows in table:
        lo, hi = rows.start, rows.start + rows["q"].shape[0]
        rows.groups["qd"] = res.qd[lo:hi]
        rows.groups["qdd"] = res.qdd[lo:hi]
        if floating:
            rows.groups["base_twist"] = twist[lo:hi]
            rows.groups["base_dtwist"] = dtwist[lo:hi]
        yield rows
