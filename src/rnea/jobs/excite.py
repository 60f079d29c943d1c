"""Excitation trajectories for identification (``rnea excite``).

Each joint j follows a finite Fourier series (Swevers et al. 1997), H harmonics of the
base pulsation w_f = 2 pi f_base:

    q_j(t)   = q_j0 + sum_k  a_jk / (w_f k) sin(w_f k t) - b_jk / (w_f k) cos(w_f k t)
    qd_j(t)  =        sum_k  a_jk cos(w_f k t) + b_jk sin(w_f k t)
    qdd_j(t) =        sum_k -a_jk w_f k sin(w_f k t) + b_jk w_f k cos(w_f k t)

periodic with period T = 1 / f_base; qd and qdd are exact. The trajectory starts and ends
at rest: qd(0) = 0 and qdd(0) = 0 (sum_k a_jk = 0, sum_k k b_jk = 0), a_j1 and b_j1 follow
from the others.

The coefficients minimise the condition number of the regressor over one period (sampled
at :data:`SAMPLES` instants) as ``rnea identify`` reports it: W stacks
Y(q, qd, qdd) of :func:`rnea.kernel.regressor.regressor` over the samples, its columns
scaled to unit norm, and cond = s_1 / s_r, the largest singular value over the r-th, r the
number of base parameters (identifiable combinations; from random states), so that every
base parameter is excited. It is sqrt(l_1 / l_r) of W^T W, whose gradient is exact in W
(d l = 2 (W v)^T dW v); dW / d(q, qd, qdd) by central differences, one joint at a time
over every sample at once.

Limits: |q_j - q_j0| <= sum_k rho_jk / (w_f k), |qd_j| <= sum_k rho_jk and
|qdd_j| <= sum_k w_f k rho_jk with rho_jk = |(a_jk, b_jk)|, bounds that hold at every t.
SLSQP (scipy) keeps them, each times the ratio of the trajectory's true peak to that bound
at the previous solution (a few rounds, so the bounds tighten to the true peaks); at the end
each joint's amplitudes are scaled down if needed so that the written rows are within the
limits exactly.

A ball joint turns as q = q_home (x) exp(r(t)), r (3,) a series of the same kind per
component (three series coordinates, :func:`series_coordinates`), each component within
+-ball_limit / sqrt(3) so that |r| <= ball_limit < pi; its rows are the quaternion and
the exact w = J_r(r) r_dot and dw (:func:`ball_motion`), the regressor that of those rows.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import RneaError, Worded
from ..model import Model

#: Instants per period at which the regressor's condition number is evaluated.
SAMPLES = 120
#: Relative singular-value threshold of the base parameters (identify's default rcond).
RCOND = 1e-6
#: Rounds of SLSQP, each with the bounds rescaled to the previous solution's true peaks.
ROUNDS = 3
#: The acceleration limit taken when none is known or given (rad/s^2, or m/s^2).
DEFAULT_QDD_LIMIT = 10.0
#: A fraction of each limit kept free (round-off of the written rows).
MARGIN = 1e-9
#: The largest rotation of a ball joint from its home orientation taken when none is
#: given, |r| (rad): away from |r| = pi, where the rotation vector wraps round.
DEFAULT_BALL_LIMIT = 2.0


def _scipy():
    try:
        import scipy.linalg
        import scipy.optimize  # noqa: F401
    except ImportError:
        raise RneaError(
            "rnea excite needs scipy, which is not installed: pip install 'rnea[derive]'"
        ) from None


@dataclass
class Limits:
    """Per joint (n,; the independent joints of a robot with mimic joints): position
    range [lower, upper], largest |qd|, largest |qdd| (rad, rad/s, rad/s^2; m for a
    prismatic joint)."""

    lower: np.ndarray
    upper: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    #: What was chosen for the joint (the default acceleration limit), as lines.
    notes: list = field(default_factory=list)


def urdf_limits(path, joint_names) -> dict:
    """``{joint: (lower, upper, velocity)}`` from the ``<limit>`` of each named joint of the
    URDF at ``path`` (a missing attribute as None)."""
    import xml.etree.ElementTree as ET

    out = {}
    try:
        root = ET.parse(str(path)).getroot()
    except (OSError, ET.ParseError):
        return out
    wanted = set(joint_names)
    for j in root.iter("joint"):
        name = j.get("name")
        lim = j.find("limit")
        if name not in wanted or lim is None:
            continue

        def num(key, lim=lim):
            try:
                v = float(lim.get(key))
            except (TypeError, ValueError):
                return None
            return v if math.isfinite(v) else None

        kind = j.get("type")
        lo, hi = (num("lower"), num("upper")) if kind != "continuous" else (None, None)
        vel = num("velocity")
        out[name] = (lo, hi, vel if vel is not None and vel > 0 else None)
    return out


def _per_joint(text, n: int, name: str, pair: bool):
    """``q`` limits "LO:HI" (every joint) or "LO:HI,LO:HI,..." (one per joint), and ``qd``,
    ``qdd`` limits "X" or "X1,X2,...": (n, 2) or (n,) floats; errors name the argument
    ``name``."""
    try:
        return _joint_values(text, n, f"`{name}`", pair)
    except RneaError as exc:
        raise exc.naming(name) from None


def _joint_values(text, n: int, flag: str, pair: bool):
    if text is None:
        return None
    if not isinstance(text, str):
        arr = np.asarray(text, dtype=np.float64)
        arr = np.broadcast_to(arr, (n, 2) if pair else (n,)).copy()
    else:
        items = [s.strip() for s in text.split(",")]
        what = "LO:HI" if pair else "X"
        try:
            vals = [tuple(float(x) for x in s.split(":")) for s in items]
        except ValueError:
            raise RneaError(
                f"{flag}: expected {what} or one {what} per joint separated by commas, got '{text}'"
            ) from None
        if any(len(v) != (2 if pair else 1) for v in vals) or len(vals) not in (1, n):
            raise RneaError(
                f"{flag}: expected {what} or {n} of them separated by commas, got '{text}'"
            )
        arr = np.array(vals * (n if len(vals) == 1 else 1), dtype=np.float64)
        arr = arr if pair else arr[:, 0]
    if not np.isfinite(arr).all():
        raise RneaError(f"{flag}: limits must be finite, got '{text}'")
    if pair and not (arr[:, 1] > arr[:, 0]).all():
        raise RneaError(f"{flag}: each range needs LO < HI, got '{text}'")
    if not pair and not (arr > 0).all():
        raise RneaError(f"{flag}: limits must be > 0, got '{text}'")
    return arr


def joint_limits(
    model: Model, q=None, qd=None, qdd=None, urdf=None, notes=None, ball_limit=None
) -> Limits:
    """The limits of the excitation: each given one (``q`` "LO:HI[,...]" or (n, 2), ``qd``,
    ``qdd`` "X[,...]" or (n,)), else the robot's (its ``position_limit`` and
    ``velocity_limit``, which a URDF's ``<limit lower upper velocity>`` become on import;
    ``urdf``, a URDF file, fills in only what the model lacks), else for qdd
    :data:`DEFAULT_QDD_LIMIT` (said in the result's ``notes``; a ``notes`` list, for older
    callers, gets it too); a position or velocity limit known nowhere is an error naming
    its argument. A robot with mimic joints: the limits are its independent joints' (one
    per coordinate, as ``q`` gives them), those taken from the robot narrowed so that each
    mimic joint stays inside its own known limits too (said in the notes). A robot with
    ball joints: the limits are per series coordinate (:func:`series_coordinates`; a
    ball's ``q``, ``qd``, ``qdd`` entry, one per independent joint, is that of its three
    rotation-vector components, its position range +-``ball_limit`` / sqrt(3) per
    component so that |r| <= ``ball_limit``).

    Args:
        model: The robot.
        q: Position ranges, "LO:HI[,...]" or (n, 2) (rad or m).
        qd: Velocity limits, "X[,...]" or (n,) (rad/s or m/s).
        qdd: Acceleration limits, "X[,...]" or (n,) (rad/s^2 or m/s^2).
        urdf: A URDF file whose ``<limit>`` fills in what the model lacks.
        notes: A list that also gets the notes.
        ball_limit: The largest rotation |r| of a ball joint from its home (rad; default
            :data:`DEFAULT_BALL_LIMIT`).

    Returns:
        The limits per joint (a :class:`Limits`).

    Raises:
        RneaError: A malformed limit, or a position or velocity limit known nowhere."""
    coords = model.coordinates
    joints = coords.joints  # the independent joints (mimic joints have none), a ball one
    n = len(joints)
    ball = np.array([j.kind == "ball" for j in joints], dtype=bool)
    limit = DEFAULT_BALL_LIMIT if ball_limit is None else ball_limit
    if ball.any() and not (
        isinstance(limit, (int, float)) and math.isfinite(limit) and 0 < limit < math.pi
    ):
        raise RneaError(
            f"`ball_limit`: expected a rotation in (0, pi) rad, got {limit!r}",
            params=("ball_limit",),
        )
    names = [j.name for j in joints]
    ql = _per_joint(q, n, "q", True)
    vl = _per_joint(qd, n, "qd", False)
    al = _per_joint(qdd, n, "qdd", False)
    said: list = []
    from_urdf = urdf_limits(urdf, model.joint_names) if urdf is not None else {}
    mimic_ranges = _mimic_limits(model, from_urdf) if coords.mimics else None
    if ql is None:
        ql = np.full((n, 2), np.nan)
        for i, j in enumerate(joints):
            if ball[i]:
                continue  # a ball's range comes from ball_limit
            lo, hi = (float(x) for x in model.position_limit[j.kernel[0]])
            if not (math.isfinite(hi - lo) and hi > lo):  # none, or no range to move in
                lo, hi, _ = from_urdf.get(j.name, (None, None, None))
            if lo is not None and hi is not None and hi > lo:
                ql[i] = lo, hi
        if mimic_ranges is not None:  # a mimic's master is a scalar joint
            ql = _narrowed(ql, mimic_ranges[0], names, "position", said)
        missing = [names[i] for i in range(n) if not ball[i] and np.isnan(ql[i]).any()]
        if missing:
            raise RneaError(
                f"no joint position limits known for {model.name} (no "
                "position_limit with lower < upper for "
                f"{', '.join(missing[:4])}{', ...' if len(missing) > 4 else ''}): "
                "give `q` LO:HI (every joint) or LO:HI,LO:HI,... (one "
                "per joint)",
                params=("q",),
            )
    if vl is None:
        vl = np.full(n, np.inf)
        for i, j in enumerate(joints):
            if ball[i]:
                continue  # no velocity limit of a ball is known: `qd` gives it
            vl[i] = model.velocity_limit[j.kernel[0]]
            v = from_urdf.get(j.name, (None, None, None))[2]
            if v is not None and not np.isfinite(vl[i]):
                vl[i] = v
        if mimic_ranges is not None:
            vl = _narrowed(vl, mimic_ranges[1], names, "velocity", said)
        _no_velocity_limit(
            model,
            [names[i] for i in range(n) if not np.isfinite(vl[i])],
            "; a ball's bounds each component of its rotation vector's rate" if ball.any() else "",
        )
    if al is None:
        al = _default_acceleration(model, n, said)
    if ball.any():
        balls = ", ".join(b.name for b in coords.balls)
        said.append(
            Worded(
                f"ball joints ({balls}): q = q_home (x) exp(r), each component of r within "
                f"+-{limit / math.sqrt(3):.6g} rad so that |r| <= {limit:g} rad "
                "(`ball_limit` to choose); the velocity and acceleration limits bound r's "
                "rates",
                ("ball_limit",),
            )
        )
        ql[ball] = (-limit / math.sqrt(3), limit / math.sqrt(3))
        # The series coordinates: a ball's three components share its entry.
        width = np.where(ball, 3, 1)
        ql, vl, al = (np.repeat(x, width, axis=0) for x in (ql, vl, al))
    if notes is not None:
        notes.extend(said)
    return Limits(ql[:, 0].copy(), ql[:, 1].copy(), vl, al, said)


def _no_velocity_limit(model: Model, missing: list, more: str = ""):
    """The error of joints ``missing`` without a velocity limit (none: nothing)."""
    if missing:
        raise RneaError(
            f"no joint velocity limits known for {model.name} (none for "
            f"{', '.join(missing[:4])}{', ...' if len(missing) > 4 else ''}): "
            f"give `qd` X (every joint) or X1,X2,... (one per joint{more})",
            params=("qd",),
        )


def _default_acceleration(model: Model, n: int, said: list) -> np.ndarray:
    """:data:`DEFAULT_QDD_LIMIT` for ``n`` joints, said in ``said``."""
    said.append(
        Worded(
            f"no acceleration limits known for {model.name}: |qdd| <= "
            f"{DEFAULT_QDD_LIMIT:g} rad/s^2 (m/s^2) per joint (`qdd` to choose)",
            ("qdd",),
        )
    )
    return np.full(n, DEFAULT_QDD_LIMIT)


def _mimic_limits(model: Model, from_urdf: dict):
    """The ranges each mimic joint's own limits allow its independent joint: (position
    (J, 2), velocity (J,)) with -inf/inf where nothing narrows them, and the mimic naming
    each bound, per independent joint (J of them, a ball one). q_j = a q_m + b,
    qd_j = a qd_m."""
    coords = model.coordinates
    col = {j.kernel[0]: i for i, j in enumerate(coords.joints)}
    nv = len(coords.joints)
    pos = np.tile([-np.inf, np.inf], (nv, 1))
    vel = np.full(nv, np.inf)
    who: tuple[dict, dict] = ({}, {})
    for m in coords.mimics:
        i, a = col[m.master], m.multiplier
        name = model.joint_names[m.joint]
        lo, hi = (float(x) for x in model.position_limit[m.joint])
        if not (math.isfinite(hi - lo) and hi > lo):
            lo, hi, _ = from_urdf.get(name, (None, None, None))
        if lo is not None and hi is not None and hi > lo and a != 0:
            ends = sorted(((lo - m.offset) / a, (hi - m.offset) / a))
            if ends[0] > pos[i, 0]:
                pos[i, 0] = ends[0]
                who[0][i] = name
            if ends[1] < pos[i, 1]:
                pos[i, 1] = ends[1]
                who[0][i] = name
        v = float(model.velocity_limit[m.joint])
        if not math.isfinite(v):
            v = from_urdf.get(name, (None, None, None))[2] or math.inf
        if a != 0 and v / abs(a) < vel[i]:
            vel[i] = v / abs(a)
            who[1][i] = name
    return (pos, who[0]), (vel, who[1])


def _narrowed(limit, mimic, names, what: str, said: list):
    """``limit`` ((n, 2) ranges or (n,) largest values, NaN or inf unknown) narrowed to
    the mimics' (:func:`_mimic_limits`), each narrowing said in ``said``."""
    allowed, who = mimic
    out = np.array(limit, dtype=np.float64)
    for i, name in who.items():
        if out.ndim == 2:
            lo, hi = out[i]
            new = (allowed[i, 0] if np.isnan(lo) else max(lo, allowed[i, 0]),
                   allowed[i, 1] if np.isnan(hi) else min(hi, allowed[i, 1]))  # fmt: skip
            if not (math.isfinite(new[1] - new[0]) and new[1] > new[0]):
                continue  # nothing left (or unbounded): the robot's own limit stands
            changed = new != (lo, hi)
            out[i] = new
            shown = f"{new[0]:.6g}:{new[1]:.6g}"
        else:
            new = allowed[i] if not np.isfinite(out[i]) else min(out[i], allowed[i])
            changed = new != out[i]
            out[i] = new
            shown = f"{new:.6g}"
        if changed:
            said.append(
                Worded(
                    f"{names[i]}'s {what} limit narrowed to {shown} so that its mimic "
                    f"joint {name} stays inside its own",
                    (),
                )
            )
    return out


# ---------------------------------------------------------------------------------------
# The Fourier series


class Fourier:
    """The series of ``n`` joints, ``H`` harmonics of ``f_base`` Hz, at rest at t = 0.

    Free parameters x (n (2 H - 1)): per joint q_j0, a_j2..a_jH, b_j2..b_jH; the full
    coefficients (q0 (n,), a, b (n, H)) by :meth:`coefficients`."""

    def __init__(self, n: int, harmonics: int, f_base: float):
        self.n, self.H, self.f = n, harmonics, f_base
        self.w = 2 * math.pi * f_base
        self.k = np.arange(1, harmonics + 1, dtype=np.float64)
        self.per = 2 * harmonics - 1
        self.size = n * self.per

    def coefficients(self, x):
        x = np.asarray(x, dtype=np.float64).reshape(self.n, self.per)
        H = self.H
        q0 = x[:, 0]
        a = np.empty((self.n, H))
        b = np.empty((self.n, H))
        a[:, 1:], b[:, 1:] = x[:, 1:H], x[:, H:]
        a[:, 0] = -a[:, 1:].sum(axis=1)  # qd(0) = 0
        b[:, 0] = -(self.k[1:] * b[:, 1:]).sum(axis=1)  # qdd(0) = 0
        return q0, a, b

    def pack(self, q0, a, b):
        """The free parameters of coefficients that satisfy the rest conditions."""
        return np.column_stack([q0, a[:, 1:], b[:, 1:]]).ravel()

    def basis(self, t):
        """(S, C, cos, sin) at times ``t`` (M,): (M, H) each, S = sin(w k t) / (w k),
        C = cos(w k t) / (w k)."""
        wk = self.w * self.k
        arg = np.outer(t, wk)
        s, c = np.sin(arg), np.cos(arg)
        return s / wk, c / wk, c, s

    def evaluate(self, x, t):
        """q, qd, qdd (M, n) at times ``t``."""
        q0, a, b = self.coefficients(x)
        S, C, c, s = self.basis(t)
        wk = self.w * self.k
        q = q0 + S @ a.T - C @ b.T
        qd = c @ a.T + s @ b.T
        qdd = -(s * wk) @ a.T + (c * wk) @ b.T
        return q, qd, qdd

    def chain(self, t, gq, gqd, gqdd):
        """The gradient in x of a function of q, qd, qdd at ``t`` given its gradients in
        them (M, n) each."""
        S, C, c, s = self.basis(t)
        wk = self.w * self.k
        ga = gq.T @ S + gqd.T @ c - gqdd.T @ (s * wk)  # (n, H)
        gb = -gq.T @ C + gqd.T @ s + gqdd.T @ (c * wk)
        g0 = gq.sum(axis=0)
        # a_1 = -sum a_k, b_1 = -sum k b_k.
        gx = np.column_stack([g0, ga[:, 1:] - ga[:, :1], gb[:, 1:] - gb[:, :1] * self.k[1:]])
        return gx.ravel()

    def bounds(self, x, eps: float = 1e-12):
        """The bounds on |q - q0|, |qd|, |qdd| per joint (n,) each, and their gradients in
        x ((n, size) each)."""
        _q0, a, b = self.coefficients(x)
        rho = np.sqrt(a * a + b * b + eps * eps)
        wk = self.w * self.k
        weights = (1.0 / wk, np.ones(self.H), wk)
        out, grads = [], []
        for wgt in weights:
            out.append(rho @ wgt)
            da, db = wgt * a / rho, wgt * b / rho  # (n, H)
            gx = np.zeros((self.n, self.n, self.per))
            for j in range(self.n):
                gx[j, j, 1 : self.H] = da[j, 1:] - da[j, 0]
                gx[j, j, self.H :] = db[j, 1:] - db[j, 0] * self.k[1:]
            grads.append(gx.reshape(self.n, self.size))
        return out, grads


# ---------------------------------------------------------------------------------------
# Ball joints: a series of the rotation vector


def _hat(v) -> np.ndarray:
    """[v]x (N, 3, 3) of vectors v (N, 3)."""
    out = np.zeros((v.shape[0], 3, 3))
    out[:, 0, 1], out[:, 0, 2], out[:, 1, 2] = -v[:, 2], v[:, 1], -v[:, 0]
    out[:, 1, 0], out[:, 2, 0], out[:, 2, 1] = v[:, 2], -v[:, 1], v[:, 0]
    return out


def ball_motion(r, rd, rdd):
    """The ball's coordinates of the rotation vector r(t) (N, 3) and its rates rd, rdd (N,
    3): the quaternion exp(r) (N, 4), the child's angular velocity w = J_r(r) rd (N, 3)
    and dw = J_r(r) rdd + dJ_r/dt rd (N, 3), both in the child frame (rad/s, rad/s^2),
    exactly. J_r = I - alpha K + beta K^2, K = [r]x, alpha = (1 - cos t) / t^2,
    beta = (t - sin t) / t^3, t = |r|: the right Jacobian of SO(3), d/dt exp(r) =
    exp(r) (x) (0, w) / 2 (the body-frame velocity of :func:`rnea.model.ball.integrate`
    and :func:`rnea.model.ball.difference`, MuJoCo's qvel)."""
    from ..model import ball

    r, rd, rdd = (np.asarray(x, dtype=np.float64) for x in (r, rd, rdd))
    th = np.linalg.norm(r, axis=1)
    t2 = th * th
    # Series below 0.02 rad, where the closed forms lose digits (error < 1e-12 there).
    small = th < 0.02
    ts = np.where(small, 1.0, th)
    alpha = np.where(small, 0.5 - t2 / 24.0 + t2 * t2 / 720.0, (1.0 - np.cos(ts)) / ts**2)
    beta = np.where(small, 1.0 / 6.0 - t2 / 120.0 + t2 * t2 / 5040.0, (ts - np.sin(ts)) / ts**3)
    # d alpha / dt / t and d beta / dt / t, so that their rates are these times r . rd.
    da = np.where(
        small,
        -1.0 / 12.0 + t2 / 180.0,
        (ts * np.sin(ts) - 2.0 * (1.0 - np.cos(ts))) / ts**4,
    )
    db = np.where(
        small,
        -1.0 / 60.0 + t2 / 1260.0,
        ((1.0 - np.cos(ts)) * ts - 3.0 * (ts - np.sin(ts))) / ts**5,
    )
    K, Kd = _hat(r), _hat(rd)
    K2 = K @ K
    J = np.eye(3) - alpha[:, None, None] * K + beta[:, None, None] * K2
    rate = np.einsum("ni,ni->n", r, rd)[:, None, None]
    Jd = (
        -rate * da[:, None, None] * K
        - alpha[:, None, None] * Kd
        + rate * db[:, None, None] * K2
        + beta[:, None, None] * (Kd @ K + K @ Kd)
    )
    w = np.einsum("nij,nj->ni", J, rd)
    dw = np.einsum("nij,nj->ni", J, rdd) + np.einsum("nij,nj->ni", Jd, rd)
    return ball.exp(r), w, dw


def series_coordinates(model: Model):
    """The coordinates the series run in: one per velocity coordinate of ``model`` (nv),
    a scalar joint's its own and a ball's the three components of its rotation vector r,
    q = q_home (x) exp(r) (q_home its home orientation, the identity quaternion)."""
    return model.coordinates.nv


def to_coordinates(model: Model, s, sd, sdd):
    """The rows q (N, nq), qd, qdd (N, nv) of the series' values s, sd, sdd (N, nv)
    (:func:`series_coordinates`): the same arrays for a robot without ball joints, else
    each ball's quaternion, w and dw (:func:`ball_motion`)."""
    coords = model.coordinates
    if not coords.balls:
        return s, sd, sdd
    N = s.shape[0]
    q = np.empty((N, coords.nq))
    qd, qdd = np.array(sd, copy=True), np.array(sdd, copy=True)
    for j in coords.joints:
        v = slice(j.v0, j.v0 + 3)
        if j.kind == "ball":
            q[:, j.q0 : j.q0 + 4], qd[:, v], qdd[:, v] = ball_motion(s[:, v], sd[:, v], sdd[:, v])
        else:
            q[:, j.q0] = s[:, j.v0]
    return q, qd, qdd


# ---------------------------------------------------------------------------------------
# The condition number and its gradient


@dataclass(frozen=True)
class Structure:
    """What the regressor of ``model`` can identify: ``columns``, the parameters that move
    some torque (the others' columns are zero at every state), and ``rank``, the number r
    of base parameters (identifiable combinations)."""

    columns: np.ndarray
    rank: int


def structure(
    model: Model, friction: bool = False, seed: int = 0, rows: int = 400, rcond: float = RCOND
) -> Structure:
    """The :class:`Structure` of the regressor, from ``rows`` random states: r the singular
    values of the column-scaled regressor above ``rcond`` times the largest (as ``rnea
    identify`` counts them)."""
    from ..kernel import regressor as reg

    rng = np.random.default_rng(seed)
    nv = model.coordinates.nv  # the regressor of the coordinates (a mimic joint has none)
    q = rng.uniform(-math.pi, math.pi, (rows, nv))
    qd, qdd = rng.normal(size=(2, rows, nv))
    Y = reg.regressor(model, *to_coordinates(model, q, qd, qdd), friction=friction, threads=1)
    W = Y.reshape(rows * nv, -1)
    d = np.linalg.norm(W, axis=0)
    cols = np.flatnonzero(d > 1e-13 * d.max())
    s = np.linalg.svd(W[:, cols] / d[cols], compute_uv=False)
    return Structure(cols, int((s > rcond * s[0]).sum()))


def condition(model: Model, q, qd, qdd, shape: Structure, friction: bool = False) -> float:
    """The condition number of the regressor of the rows q, qd, qdd (M, n), as ``rnea
    identify`` reports it: columns scaled to unit norm, the largest singular value over the
    r-th (r = ``shape.rank``); from the Gram matrix, summed over blocks of rows (flat
    memory)."""
    from ..kernel import regressor as reg

    cols = shape.columns
    gram = np.zeros((cols.size, cols.size))
    for lo in range(0, q.shape[0], 2048):
        s = slice(lo, lo + 2048)
        W = reg.regressor(model, q[s], qd[s], qdd[s], friction=friction, threads=1)[
            :, :, cols
        ].reshape(-1, cols.size)
        gram += np.einsum("mi,mj->ij", W, W)
    d = np.sqrt(np.diag(gram))
    if not (d > 0).all():
        return math.inf
    lam = np.linalg.eigvalsh(gram / np.outer(d, d))[::-1]
    low = lam[shape.rank - 1]
    return float(math.sqrt(lam[0] / low)) if low > 0 else math.inf


class Objective:
    """log cond (:func:`condition`) of the regressor along the series at ``t``, and its
    gradient in the free parameters (cached per x)."""

    def __init__(
        self,
        model: Model,
        series: Fourier,
        t,
        shape: Structure,
        friction: bool = False,
        step: float = 1e-5,
    ):
        self.model, self.series, self.t = model, series, t
        self.base, self.rank = shape.columns, shape.rank
        self.friction, self.step = friction, step
        self._x = None

    def _Y(self, q, qd, qdd):
        from ..kernel import regressor as reg

        rows = to_coordinates(self.model, q, qd, qdd)
        return reg.regressor(self.model, *rows, friction=self.friction, threads=1)[:, :, self.base]

    def __call__(self, x):
        self._compute(x)
        return self._f

    def gradient(self, x):
        self._compute(x)
        return self._g

    def _compute(self, x):
        if self._x is not None and np.array_equal(x, self._x):
            return
        s = self.series
        q, qd, qdd = s.evaluate(x, self.t)
        Y = self._Y(q, qd, qdd)  # (M, n, r)
        M, n, r = Y.shape
        W = Y.reshape(M * n, r)
        d = np.linalg.norm(W, axis=0)
        d[d == 0] = 1.0
        Ws = W / d
        # Small products by einsum, not BLAS: a threaded BLAS spends more than it saves on
        # them.
        lam, V = np.linalg.eigh(np.einsum("mi,mj->ij", Ws, Ws))
        k = r - self.rank  # the r-th largest (ascending order)
        lo, hi = max(lam[k], 1e-300), lam[-1]
        f = 0.5 * (math.log(hi) - math.log(lo))
        # d f / d Ws (d l = 2 (Ws v)^T dWs v), then through the column scaling Ws = W / |W|.
        u1 = np.einsum("mi,i->m", Ws, V[:, -1])
        uk = np.einsum("mi,i->m", Ws, V[:, k])
        G = np.outer(u1, V[:, -1] / hi) - np.outer(uk, V[:, k] / lo)
        GW = (G - Ws * (Ws * G).sum(axis=0)) / d
        GW = GW.reshape(M, n, r)
        h = self.step
        grads = []
        for which in range(3):
            gx = np.empty((M, n))
            for j in range(n):
                args = [q, qd, qdd]
                up = [a.copy() for a in args]
                dn = [a.copy() for a in args]
                up[which][:, j] += h
                dn[which][:, j] -= h
                dY = (self._Y(*up) - self._Y(*dn)) / (2 * h)
                gx[:, j] = (dY * GW).sum(axis=(1, 2))
            grads.append(gx)
        self._x = np.array(x, copy=True)
        self._f = f
        self._g = s.chain(self.t, *grads)


# ---------------------------------------------------------------------------------------
# The optimisation


@dataclass
class Excitation:
    """The result of :func:`excite`.

    t (N,), q, qd, qdd (N, n)   the rows written (s, rad, rad/s, rad/s^2); a robot's
                                coordinates, q (N, nq) and qd, qdd (N, nv) (a ball's
                                quaternion, w and dw in the child frame)
    q0 (n,), a, b (n, H)        the series' coefficients (see the module docstring; a
                                ball's are its rotation vector's, :func:`ball_motion`)
    f_base, harmonics           its base frequency (Hz) and number of harmonics
    condition                   the regressor's condition number over the rows (as
                                identify reports it, :func:`condition`)
    start_condition             the same for the random start the optimisation began at
    shape                       the regressor's :class:`Structure` (r = shape.rank)
    limits                      the :class:`Limits` kept
    notes                       what was chosen (the limits' notes) and a table that
                                does not end at rest, as lines
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    q0: np.ndarray
    a: np.ndarray
    b: np.ndarray
    f_base: float
    harmonics: int
    condition: float
    start_condition: float
    shape: Structure
    limits: Limits
    notes: list = field(default_factory=list)


def _peaks(series: Fourier, x, t):
    """The true |q - q0| (largest on either side, as (above, below)), |qd|, |qdd| per
    joint on the grid ``t``."""
    q0 = series.coefficients(x)[0]
    q, qd, qdd = series.evaluate(x, t)
    dev = q - q0
    return dev.max(axis=0), -dev.min(axis=0), np.abs(qd).max(axis=0), np.abs(qdd).max(axis=0)


def random_start(series: Fourier, limits: Limits, rng, fill: float = 0.5):
    """A random series inside the limits: normal coefficients, q0 mid-range, each joint's
    amplitudes scaled so that its bounds reach ``fill`` of the limits."""
    n, H = series.n, series.H
    a = rng.normal(size=(n, H))
    b = rng.normal(size=(n, H))
    q0 = 0.5 * (limits.lower + limits.upper)
    x = series.pack(q0, a, b)
    q0, a, b = series.coefficients(x)  # the rest conditions
    (bq, bv, ba), _ = series.bounds(series.pack(q0, a, b))
    half = 0.5 * (limits.upper - limits.lower)
    s = fill * np.minimum.reduce([half / bq, limits.qd / bv, limits.qdd / ba])
    return series.pack(q0, a * s[:, None], b * s[:, None])


def fit_inside(series: Fourier, x, t, limits: Limits, margin: float = MARGIN):
    """The series with each joint's amplitudes scaled down (q0 kept) as far as needed for
    q, qd, qdd at ``t`` to be within the limits, with ``margin`` (relative) to spare: room
    for the written digits' rounding."""
    q0, a, b = series.coefficients(x)
    if not ((limits.lower < q0) & (q0 < limits.upper)).all():
        q0 = np.clip(q0, limits.lower, limits.upper)
        q0 = np.where(
            (q0 <= limits.lower) | (q0 >= limits.upper), 0.5 * (limits.lower + limits.upper), q0
        )
    x = series.pack(q0, a, b)
    for _ in range(5):
        up, down, v, acc = _peaks(series, x, t)
        keep = 1.0 - margin
        # A written q is off by up to margin |q| <= margin max(|lower|, |upper|).
        pad = margin * np.maximum(np.abs(limits.lower), np.abs(limits.upper))
        with np.errstate(divide="ignore", invalid="ignore"):
            s = np.minimum.reduce(
                [
                    np.where(up > 0, keep * (limits.upper - pad - q0) / up, np.inf),
                    np.where(down > 0, keep * (q0 - pad - limits.lower) / down, np.inf),
                    np.where(v > 0, keep * limits.qd / v, np.inf),
                    np.where(acc > 0, keep * limits.qdd / acc, np.inf),
                ]
            )
        if (s >= 1).all():
            return x
        s = np.minimum(s, 1.0)
        q0, a, b = series.coefficients(x)
        x = series.pack(q0, a * s[:, None], b * s[:, None])
    return x


def excite(
    model: Model,
    *,
    harmonics: int = 5,
    f_base: float = 0.1,
    duration: float | None = None,
    rate: float = 100.0,
    limits: Limits | None = None,
    friction: bool = False,
    seed: int = 0,
    maxiter: int = 150,
    notes: list | None = None,
    precision: int | None = None,
) -> Excitation:
    """An excitation trajectory for ``model`` (see the module docstring): ``harmonics``
    harmonics of ``f_base`` Hz, ``duration`` seconds (default one period, 1 / f_base; the
    series repeats) sampled at ``rate`` Hz (the rows t = 0, 1/rate, ... up to ``duration``),
    inside ``limits`` (:func:`joint_limits`), optimised from the random start of ``seed``;
    ``friction``: the regressor with the joint terms' columns (False, True or the terms, as
    :func:`rnea.kernel.regressor.regressor` takes them; as
    :func:`rnea.jobs.identify.identify`'s ``friction``).
    Deterministic for a given seed. ``precision``: the significant digits the rows will be
    written with (None: exactly), kept inside the limits after rounding. The result's
    ``notes`` are the limits' and a line when the table does not end at rest (a
    ``duration`` that is not a whole number of periods; a ``notes`` list, for older
    callers, gets that line too).

    Args:
        model: The robot.
        harmonics: The number of harmonics of the series.
        f_base: The base frequency, Hz.
        duration: The table's length, s (default one period, 1 / f_base).
        rate: The sampling rate of the rows, Hz.
        limits: The joint limits to stay inside (default :func:`joint_limits` (model)).
        friction: The regressor's joint terms (False, True or the terms).
        seed: The seed of the random start.
        maxiter: The optimiser's iterations, at most.
        notes: A list that also gets the notes.
        precision: The significant digits the rows will be written with (None: exact).

    Returns:
        The trajectory and its figures (an :class:`Excitation`).

    Raises:
        RneaError: A floating base, an argument out of range, or no scipy (the error
            names the extra to install)."""
    from ..kernel import regressor as reg  # noqa: F401  (the compiled core, loaded once)
    from .table import refuse_floating

    _scipy()
    import scipy.optimize

    refuse_floating(model, "excite")
    if not (isinstance(harmonics, (int, np.integer)) and harmonics >= 2):
        raise RneaError(
            f"`harmonics`: expected a whole number >= 2 (the trajectory starts "
            f"at rest), got {harmonics!r}",
            params=("harmonics",),
        )
    for name, v in (("f_base", f_base), ("rate", rate)):
        if not (math.isfinite(v) and v > 0):
            raise RneaError(f"`{name}`: expected a positive number, got {v!r}", params=(name,))
    period = 1.0 / f_base
    duration = period if duration is None else duration
    if not (math.isfinite(duration) and duration > 0):
        raise RneaError(
            f"`duration`: expected a positive number of seconds, got {duration!r}",
            params=("duration",),
        )
    rows = round(duration * rate) + 1
    periods = duration / period
    said = list(limits.notes) if limits is not None else []
    if abs(periods - round(periods)) > 1e-9 * max(1.0, periods):
        line = Worded(
            f"`duration` {duration:g} s is not a whole number of periods (1/"
            f"{f_base:g} Hz = {period:g} s): the table does not end at rest",
            ("duration",),
        )
        said.append(line)
        if notes is not None:
            notes.append(line)
    if rows > 50_000_000:
        raise RneaError(
            f"`duration` {duration:g} s at `rate` {rate:g} Hz is {rows} rows: too many",
            params=("duration", "rate"),
        )
    if limits is None:
        raise RneaError("excite needs the joint limits (see joint_limits)")
    # The coordinates: a mimic joint follows its master, a ball's rotation vector has 3.
    nv = series_coordinates(model)
    series = Fourier(nv, int(harmonics), float(f_base))
    rng = np.random.default_rng(seed)
    shape = structure(model, friction, seed=seed)
    span = min(duration, period)
    t_opt = np.arange(SAMPLES) * (span / SAMPLES)
    # The peaks are checked on a grid fine enough for the highest harmonic.
    t_chk = np.linspace(0.0, span, max(40 * harmonics, 400))
    obj = Objective(model, series, t_opt, shape, friction)
    x0 = random_start(series, limits, rng)
    t_all = np.arange(rows) / rate
    q, qd, qdd = to_coordinates(model, *series.evaluate(x0, t_all))
    start_cond = condition(model, q, qd, qdd, shape, friction)
    x = x0
    ratios = [np.ones(nv)] * 3
    for _ in range(ROUNDS):

        def cons(x, ratios=ratios):
            (bq, bv, ba), _ = series.bounds(x)
            q0 = series.coefficients(x)[0]
            return np.concatenate(
                [
                    limits.upper - q0 - ratios[0] * bq,
                    q0 - limits.lower - ratios[0] * bq,
                    limits.qd - ratios[1] * bv,
                    limits.qdd - ratios[2] * ba,
                ]
            )

        def cons_jac(x, ratios=ratios):
            _, (gq, gv, ga) = series.bounds(x)
            e0 = np.zeros((nv, series.size))
            e0[np.arange(nv), np.arange(nv) * series.per] = 1.0
            return np.vstack(
                [
                    -e0 - ratios[0][:, None] * gq,
                    e0 - ratios[0][:, None] * gq,
                    -ratios[1][:, None] * gv,
                    -ratios[2][:, None] * ga,
                ]
            )

        res = scipy.optimize.minimize(
            obj,
            x,
            jac=obj.gradient,
            method="SLSQP",
            constraints=[{"type": "ineq", "fun": cons, "jac": cons_jac}],
            options={"maxiter": maxiter, "ftol": 1e-7},
        )
        if np.isfinite(res.x).all():
            x = res.x
        (bq, bv, ba), _ = series.bounds(x)
        up, down, v, acc = _peaks(series, x, t_chk)
        with np.errstate(divide="ignore", invalid="ignore"):
            ratios = [
                np.clip(np.nan_to_num(p / bnd, nan=1.0), 0.05, 1.0)
                for p, bnd in ((np.maximum(up, down), bq), (v, bv), (acc, ba))
            ]
    margin = MARGIN if precision is None else max(MARGIN, 10.0 ** (1 - precision))
    x = fit_inside(series, x, t_all, limits, margin)
    q, qd, qdd = to_coordinates(model, *series.evaluate(x, t_all))
    cond = condition(model, q, qd, qdd, shape, friction)
    if not cond < start_cond:  # the optimiser found nothing better: keep the start
        x = fit_inside(series, x0, t_all, limits, margin)
        q, qd, qdd = to_coordinates(model, *series.evaluate(x, t_all))
        cond = condition(model, q, qd, qdd, shape, friction)
    q0, a, b = series.coefficients(x)
    return Excitation(
        t_all,
        q,
        qd,
        qdd,
        q0,
        a,
        b,
        float(f_base),
        int(harmonics),
        cond,
        start_cond,
        shape,
        limits,
        said,
    )


def write_excitation(result: Excitation, dest, precision: int | None = None, model=None):
    """The rows as a table: t, q1..qn, qd1..qdn, qdd1..qddn (what ``rnea torques`` reads);
    a ``model`` with ball joints: its coordinates' columns (a ball's {name}_qw..qz,
    {name}_wx..wz, {name}_dwx..dwz)."""
    from ..io.outputs import OutputSet
    from ..io.writer import TableWriter
    from ..trajectory import trajectory_header

    if model is not None and model.coordinates.balls:
        from ..io.columns import ColumnMap, joint_columns

        header = ["t"] + [
            c for g in ("q", "qd", "qdd") for c in joint_columns(ColumnMap(), g, model)
        ]
    else:
        header = trajectory_header(result.q.shape[1])
    with OutputSet() as out:
        w = out.add(TableWriter(dest, header, precision))
        w.write([result.t, *list(result.q.T), *list(result.qd.T), *list(result.qdd.T)])


__all__ = [
    "Excitation",
    "Fourier",
    "Limits",
    "Structure",
    "ball_motion",
    "condition",
    "excite",
    "fit_inside",
    "joint_limits",
    "random_start",
    "series_coordinates",
    "structure",
    "to_coordinates",
    "urdf_limits",
    "write_excitation",
]
