"""Contact wrenches from a floating-base log: the wrenches the contacts must supply for the
base's six equations of motion, and the joint torques with them.

A floating base's residual (m, f) on {b} in {b} (what :func:`rnea.inverse_dynamics` gives
before the joint torques) is the net wrench the environment must apply for the row's motion.
Each active contact c adds unknowns x_c, its wrench ON the robot in {0}'s axes, the moment
about the contact point p_c:

    "free"     (m, f), 6 unknowns, a 6-D wrench without constraints (least squares)
    "point"    f, 3 unknowns (m = 0); unilateral, inside a friction cone of ``mu`` about
               the frame's z axis (the contact normal)
    "surface"  (m, f), 6 unknowns; a rectangle ``sole`` (x0, x1, y0, y1) in the frame's
               x, y axes: f_n >= 0, the centre of pressure inside it, |f_t| <= mu f_n

The base's equations: sum_c Ad_{p_c -> b}^T x_c = r, r the residual moved to {0}'s axes
about {b}'s origin, i.e. sum_c (m_c + (p_c - p_b) x f_c) = R_b m_r and sum_c f_c = R_b f_r.
Solve per row: the minimum of sum_c w_c^2 |x_c|^2 among the wrenches that satisfy them;
unique for one free or surface contact alone, the internal forces left to the norm with
more. Rows of free contacts alone are solved here in closed form; a row with a point or
surface contact active goes to the per-row QP (:func:`rnea.kernel.contact_qp.solve`): the
minimum norm inside the cones and soles, or, when no wrench there explains the row, the
least residual inside them, and ``ok`` False.

The torques are then those of :func:`rnea.inverse_dynamics` with the contact wrenches added
to the loads (``fext``), and the remaining residual is its base part: zero (to rounding)
where the contacts explain the motion.
"""

from __future__ import annotations

import re
import weakref
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ..errors import RneaError
from ..model import Model
from . import core, dynamics, kinematics

#: The contact models.
KINDS = ("free", "point", "surface")
#: The defaults of the activity test: a contact point at most this high above {0}'s
#: z = 0 (m) and at most this fast in {0} (m/s) is in contact.
HEIGHT = 0.02
SPEED = 0.1
#: The friction coefficient of point and surface contacts.
MU = 0.7
#: The remaining residual below which a row counts as explained: this share of the larger
#: of the base residual's norm and the robot's weight (|.| of (m, f), N m and N).
RTOL = 1e-8

_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_.-]*$")


@dataclass(frozen=True)
class Contact:
    """A contact NAME on the link or named frame ``frame``, at ``point`` (3,) in that
    frame's axes (m, default its origin); ``kind`` one of :data:`KINDS`; ``mu`` the friction
    coefficient (point, surface); ``sole`` (x0, x1, y0, y1) the rectangle of a surface in
    the frame's x, y axes (m), around ``point``'s x, y. The normal is the frame's z axis."""

    name: str
    frame: str
    point: tuple = (0.0, 0.0, 0.0)
    kind: str = "free"
    mu: float = MU
    sole: tuple | None = None

    def __post_init__(self):
        if not isinstance(self.name, str) or not _NAME.match(self.name):
            raise RneaError(
                f"`contacts`: a contact's name is letters, digits, _ . - (it starts its "
                f"column names, NAME_fx ...), got {self.name!r}",
                params=("contacts",),
            )
        if self.kind not in KINDS:
            raise RneaError(
                f"`contacts` {self.name}: kind must be one of {', '.join(KINDS)}, got "
                f"{self.kind!r}",
                params=("contacts",),
            )
        point = np.asarray(self.point, dtype=np.float64)
        if point.shape != (3,) or not np.isfinite(point).all():
            raise RneaError(
                f"`contacts` {self.name}: the point is 3 finite numbers (m), got {self.point!r}",
                params=("contacts",),
            )
        object.__setattr__(self, "point", tuple(float(x) for x in point))
        if not (np.isfinite(self.mu) and self.mu >= 0):
            raise RneaError(
                f"`mu` of contact {self.name}: a friction coefficient is finite and >= 0, "
                f"got {self.mu!r}",
                params=("mu",),
            )
        object.__setattr__(self, "mu", float(self.mu))
        if self.sole is not None:
            sole = np.asarray(self.sole, dtype=np.float64)
            if (
                sole.shape != (4,)
                or not np.isfinite(sole).all()
                or not (sole[0] < sole[1] and sole[2] < sole[3])
            ):
                raise RneaError(
                    f"`sole` of contact {self.name}: x0,x1,y0,y1 with x0 < x1 and y0 < y1 "
                    f"(m), got {self.sole!r}",
                    params=("sole",),
                )
            object.__setattr__(self, "sole", tuple(float(x) for x in sole))
        if (self.kind == "surface") != (self.sole is not None):
            raise RneaError(
                f"`contacts` {self.name}: a surface contact has a sole (x0, x1, y0, y1) "
                "and only it",
                params=("contacts", "sole"),
            )

    @property
    def size(self) -> int:
        """The unknowns of the contact: 3 for a point, 6 otherwise."""
        return 3 if self.kind == "point" else 6

    def columns(self) -> list[str]:
        """Its output columns: NAME_fx..fz, and NAME_mx..mz for a 6-D wrench."""
        parts = ("fx", "fy", "fz") + (() if self.kind == "point" else ("mx", "my", "mz"))
        return [f"{self.name}_{c}" for c in parts]

    @classmethod
    def parse(cls, spec: str, **kw) -> Contact:
        """``NAME=FRAME[:x,y,z]`` (the point in the frame's axes, m) as a contact; ``kw``
        the other fields (kind, mu, sole)."""
        name, sep, rest = (x.strip() for x in str(spec).partition("="))
        frame, colon, point = (x.strip() for x in rest.partition(":"))
        if not sep or not name or not frame:
            raise RneaError(
                f"`contacts`: expected NAME=LINK[:x,y,z], got '{spec}'", params=("contacts",)
            )
        xyz: tuple[float, ...] = (0.0, 0.0, 0.0)
        if colon:
            try:
                xyz = tuple(float(x) for x in point.split(","))
            except ValueError:
                xyz = ()
            if len(xyz) != 3 or not all(np.isfinite(xyz)):
                raise RneaError(
                    f"`contacts` {spec}: the point after ':' is x,y,z, three numbers in the "
                    f"frame's axes (m), got '{point}'",
                    params=("contacts",),
                )
        return cls(name, frame, xyz, **kw)


def as_contacts(contacts) -> tuple[Contact, ...]:
    """Contacts or ``NAME=FRAME[:x,y,z]`` strings (free contacts) as a tuple of contacts,
    names distinct."""
    if isinstance(contacts, (str, Contact)):
        contacts = [contacts]
    out: list[Contact] = []
    for c in contacts or ():
        c = Contact.parse(c) if isinstance(c, str) else c
        if not isinstance(c, Contact):
            raise RneaError(
                f"`contacts`: expected Contact or 'NAME=LINK[:x,y,z]', got {c!r}",
                params=("contacts",),
            )
        if any(o.name == c.name for o in out):
            raise RneaError(
                f"`contacts`: the contact name '{c.name}' is given twice", params=("contacts",)
            )
        out.append(c)
    return tuple(out)


class ContactResult(NamedTuple):
    """What :func:`contact_wrenches` gives, per row (N rows, k contacts):

    wrenches (N, k, 6): each contact's wrench (m, f) ON the robot, in {0}'s axes, the
        moment about the contact point (N m, N); zeros for an inactive contact, m = 0
        for a point.
    tau (N, nv - 6): the joint torques with those wrenches (as the model's coordinates).
    residual (N, 6): the base residual (m, f) on {b} in {b} that remains (zero, to
        rounding, where the contacts explain the motion).
    ok (N,) bool: the contacts explain the row (the remaining residual within
        :data:`RTOL`) with their constraints met.
    active (N, k) bool: the contacts that were active.
    points (N, k, 3): the contact points in {0} (m).
    required (N, 6): the base residual (m, f) on {b} in {b} before the contacts, what
        they had to supply (the measured loads ``fext`` counted).
    """

    wrenches: np.ndarray
    tau: np.ndarray
    residual: np.ndarray
    ok: np.ndarray
    active: np.ndarray
    points: np.ndarray
    required: np.ndarray


def refuse_fixed(model: Model):
    """A one-line error for contacts on a fixed-base robot."""
    if not model.floating:
        raise RneaError(
            f"`contacts` is for a floating base: {model.name} has a fixed one (a contact "
            "wrench on a fixed robot is a load: `loads`)",
            model.source or None,
            params=("contacts", "loads"),
        )


def _skew(d) -> np.ndarray:
    """[d]x (..., 3, 3)."""
    z = np.zeros(d.shape[:-1])
    x, y, w = d[..., 0], d[..., 1], d[..., 2]
    return np.stack(
        [np.stack([z, -w, y], -1), np.stack([w, z, -x], -1), np.stack([-y, x, z], -1)], -2
    )


def contact_wrenches(
    model: Model, q, qd, qdd, *, base, contacts, ftip=None, fext=None, active=None,
    weights=None, height: float = HEIGHT, speed: float = SPEED, threads: int | None = None,
    compiled: bool | None = None,
) -> ContactResult:  # fmt: skip
    """The contact wrenches that, with the joint torques, explain each row's motion.

    Args:
        model: A floating-base robot.
        q: Its joints' positions (N, nq) (the user's coordinates), or (nq,) for one row.
        qd: Their velocities (N, nv - 6) or one row.
        qdd: Their accelerations, like qd.
        base: The base's motion (:class:`rnea.BaseState`: pose, body twist, derivative).
        contacts: :class:`Contact` objects or ``NAME=FRAME[:x,y,z]`` strings (free).
        ftip: The tip wrench, as :func:`rnea.inverse_dynamics` takes it.
        fext: Measured loads (N, n + 1, 6) as :func:`rnea.inverse_dynamics` takes them (on
            the kernel links, in {0} about its origin), applied besides the contacts.
        active: (N, k) bool (or 0/1), which contacts touch; default from the contact
            point's height and speed.
        height: Without ``active``: a contact point at most this high above {0}'s z = 0
            is in contact (m, default :data:`HEIGHT` 0.02) ...
        speed: ... and at most this fast in {0} (m/s, default :data:`SPEED` 0.1).
        weights: (k,) positive: contact c's wrench costs w_c^2 |x_c|^2 in the norm
            minimised (default 1 each): a heavier contact carries less.
        threads: Threads for the compiled core.
        compiled: False: the per-row algebra in numpy (the reference the compiled core's
            is tested against); else in the compiled core (the same formulas, the same
            numbers to rounding). Rows with cones go to :func:`rnea.kernel.contact_qp.solve`
            either way (its own numpy reference is its ``compiled=False``).

    Returns:
        A :class:`ContactResult` (one row: the row axis dropped).

    Raises:
        RneaError: A fixed base, an unknown frame (with the closest name), arrays of the
            wrong shape, a weight not positive.
    """
    refuse_fixed(model)
    contacts = as_contacts(contacts)
    k = len(contacts)
    single = np.ndim(q) == 1
    base = dynamics.base_state(base)
    if single:  # the base's (7,) and (6,) parts are taken for every row
        q, qd, qdd = (None if x is None else np.asarray(x)[None] for x in (q, qd, qdd))
    plan = _plan(model, contacts)
    _, qk, qdk, _, _ = kinematics._user_rows(model, q, qd, None, False, zeros=False)
    N = qk.shape[0]
    act = None
    if active is not None:
        act = np.asarray(active)
        if single and act.ndim == 1:
            act = act[None]
        if act.shape != (N, k):
            raise RneaError(
                f"`active` must have shape ({N}, {k}) (rows, contacts), got {act.shape}",
                params=("active",),
            )
        act = act.astype(bool)
    w = np.ones(k) if weights is None else np.asarray(weights, dtype=np.float64).reshape(-1)
    if w.shape != (k,) or not (np.isfinite(w) & (w > 0)).all():
        raise RneaError(
            f"`weights`: one positive finite weight per contact ({k}), got {weights!r}",
            params=("weights",),
        )
    job = _Job(model, contacts, plan, qk, qdk, base, w, height, speed, threads)
    tau0 = dynamics.inverse_dynamics(model, q, qd, qdd, ftip, base=base, fext=fext, threads=threads)
    r = tau0[:, :6].copy()
    solve = _reference if compiled is False else _compiled
    x, tau, ok, act, pc = solve(job, act, tau0)
    if not plan.direct:
        loads = _loads(model, fext, x, pc, plan.specs[:k], N)
        tau = dynamics.inverse_dynamics(
            model, q, qd, qdd, ftip, base=base, fext=loads, threads=threads
        )
        ok &= _explained(plan.weight, r, tau[:, :6])
    result = ContactResult(x, tau[:, 6:], tau[:, :6], ok, act, pc, r)
    if single:
        return ContactResult(*(a[0] for a in result))
    return result


class _Plan(NamedTuple):
    """What a model's calls with the same contacts share: the frames (the contacts', the
    base's, the carriers' when ``direct``), the kernel joints that carry the contacts
    (root first), whether the model is on the kernel's own coordinates (``direct``: the
    wrenches' share of the torques is J^T x from the carriers' placements; else a second
    inverse dynamics), the robot's weight (N), and the compiled core's constants (built
    on first use)."""

    specs: list
    carriers: list
    direct: bool
    weight: float
    core: dict


#: Per model, the plans of the contact sets it was called with (a job's chunks share one).
_plans: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _plan(model: Model, contacts: tuple) -> _Plan:
    """The :class:`_Plan` of ``contacts`` on ``model`` (made once, then kept with it)."""
    per_model = _plans.setdefault(model, {})
    got = per_model.get(contacts)
    if got is not None:
        return got
    try:
        specs = kinematics.resolve_frames(model, [c.frame for c in contacts])
    except RneaError as exc:
        raise exc.naming("contacts") from None
    k = len(contacts)
    specs.append(kinematics._Frame(0, None))  # the base, for its placement
    direct = getattr(model, "coordinates", None) is None or model.coordinates.trivial
    carriers = sorted({j for f in specs[:k] for j in kinematics._ancestors(model, f.slot)})
    if direct:
        specs += [kinematics._Frame(j + 1, None) for j in carriers]
    weight = model.total_mass() * float(np.linalg.norm(model.gravity))
    got = per_model[contacts] = _Plan(specs, carriers, direct, weight, {})
    return got


class _Job(NamedTuple):
    """What both ways of solving a call read: the model, its contacts and their plan, and
    the kernel rows."""

    model: Model
    contacts: tuple
    plan: _Plan
    qk: np.ndarray
    qdk: np.ndarray | None
    base: object
    w: np.ndarray
    height: float
    speed: float
    threads: int | None


def _explained(weight, r, residual) -> np.ndarray:
    """(N,) bool: the remaining residual within :data:`RTOL` of the larger of the base
    residual r (N, 6) and the robot's ``weight`` (N)."""
    scale = np.maximum(np.linalg.norm(r, axis=1), weight)
    return np.linalg.norm(residual, axis=1) <= RTOL * np.where(scale > 0, scale, 1.0)


def _reference(job: _Job, act, tau0):
    """The per-row algebra in numpy: (x, tau, ok, active, points); tau is tau0 less J^T x
    when ``job.plan.direct`` (else tau0, and ok only the QP's)."""
    model, contacts, specs, w = job.model, job.contacts, job.plan.specs, job.w
    k = len(contacts)
    N = job.qk.shape[0]
    outputs = ("T",) if act is not None else ("T", "V")
    got = kinematics.compiled_outputs(
        model, job.qk, job.qdk, None, specs, "aligned", job.base, job.threads, *outputs
    )
    T = got["T"]
    Rc, pb = T[:, :k, :3, :3], T[:, k, :3, 3]
    point = np.array([c.point for c in contacts]).reshape(k, 3)
    # The point from the frame's origin, in {0} (none for points at the frames' origins).
    arm = (Rc * point[None, :, None, :]).sum(axis=3) if point.any() else np.zeros((N, k, 3))
    pc = T[:, :k, :3, 3] + arm
    if act is None:
        V = got["V"][:, :k]
        vp = V[..., 3:] + np.cross(V[..., :3], arm)
        act = (pc[..., 2] <= job.height) & (np.linalg.norm(vp, axis=-1) <= job.speed)
    r = tau0[:, :6].copy() if job.plan.direct else tau0[:, :6]
    # The base's and the carriers' placements as components of contiguous rows (3, 4, N):
    # the passes below read one component of every row at a time.
    placed = T[:, k:, :3, :].transpose(1, 2, 3, 0)
    b = np.empty((N, 6))  # the residual in {0}'s axes
    for s in _blocks(N):
        Rb, rT = placed[0, :, :3, s], r[s].T
        b[s, :3], b[s, 3:] = _rotate(Rb, rT[:3]).T, _rotate(Rb, rT[3:]).T
    x = np.zeros((N, k, 6))
    d = pc - pb[:, None]
    qp_rows = _constrained_rows(contacts, act)
    free = act & ~qp_rows[:, None]
    for s in _blocks(N):  # row blocks: the per-row algebra's temporaries stay in cache
        _solve(contacts, d[s], free[s], w, b[s], x[s])
    ok = np.ones(N, dtype=bool)
    if qp_rows.any():
        ok[qp_rows] = _qp(
            contacts, d[qp_rows], act[qp_rows], w, b[qp_rows], Rc[qp_rows], x, qp_rows,
            job.threads,
        )  # fmt: skip
    tau = tau0
    if job.plan.direct:
        slot_of = {j: 1 + a for a, j in enumerate(job.plan.carriers)}
        for s in _blocks(N):
            _subtract_loads(model, tau[s], x[s], pc[s], specs[:k], placed[..., s], slot_of)
        ok &= _explained(job.plan.weight, r, tau[:, :6])
    return x, tau, ok, act, pc


def _compiled(job: _Job, act, tau0):
    """The per-row algebra in the compiled core (``core.Model.contacts``): as
    :func:`_reference`; the rows with a point or surface contact active go to the QP,
    then back to the core for their J^T x."""
    contacts, w, direct = job.contacts, job.w, job.plan.direct
    k = len(contacts)
    N = job.qk.shape[0]
    chain, cols, consts = _core_plan(job.model, contacts, job.plan)
    consts = (*consts[:4], np.ascontiguousarray(w), *consts[4:])
    consts += (float(job.height), float(job.speed), job.plan.weight, RTOL)
    active = np.empty((N, k), np.uint8) if act is None else act.astype(np.uint8)
    x, pc = np.empty((N, k, 6)), np.empty((N, k, 3))
    ok, qp = np.empty(N, np.uint8), np.zeros(N, np.uint8)
    extra = {}
    if consts[2].any():  # a point or surface contact: what the QP reads
        extra = dict(d=np.empty((N, k, 3)), b=np.empty((N, 6)), R=np.empty((N, k, 9)))
    tau = tau0 if direct else np.ascontiguousarray(tau0[:, :6])
    workers = dynamics.worker_count(job.threads)
    if N:  # (a call without rows: nothing to check the shapes of a (0, nv) array by)
        chain.contacts(
            *_core_rows(job, slice(None), act is None), *consts, act is None, True, direct,
            tau, active, x, pc, ok=ok, qp=qp, threads=workers, qcol=cols, **extra,
        )  # fmt: skip
    act = active.view(bool)
    ok = ok.view(bool) if direct else np.ones(N, dtype=bool)
    at = np.flatnonzero(qp)
    if at.size:
        d, b, R = extra["d"][at], extra["b"][at], extra["R"][at].reshape(-1, k, 3, 3)
        qp_ok = _qp(contacts, d, act[at], w, b, R, x, at, job.threads)
        if direct:  # their J^T x, and whether the residual is explained
            t, xs, ps, oks = tau0[at], x[at], np.empty((at.size, k, 3)), np.empty(at.size, np.uint8)
            chain.contacts(
                *_core_rows(job, at, False), *consts, False, False, True, t, active[at], xs, ps,
                ok=oks, threads=workers, qcol=cols,
            )  # fmt: skip
            tau0[at] = t
            qp_ok &= oks.view(bool)
        ok[at] = qp_ok  # the core left these rows' ok unwritten
    return x, tau0, ok, act, pc


def _core_plan(model, contacts, plan: _Plan) -> tuple:
    """(core model, columns, constants) of a plan: the compiled core's model of the
    carriers alone (the kernel joints from the base to the contacts, their constants as
    the robot's: the same frame kinematics for fewer joints) and their columns of the
    kernel rows (int32; the robot's own model and None when no contact is on a moving link);
    the core's contact arguments slots, M, kind, point, then (after the weights) screw,
    joint, carries."""
    if "chain" in plan.core:
        return plan.core["chain"]
    carriers, specs, k = plan.carriers, plan.specs, len(contacts)
    chain, cols, slot_of = core.model(model), None, {0: 0}
    if carriers:
        c = model.kernel_constants
        index = {j: i for i, j in enumerate(carriers)}
        parent = np.array([index.get(int(c.parent[j]), -1) for j in carriers], dtype=np.int32)
        sub = (c.C[carriers], c.k[carriers], c.A[carriers], c.G[carriers], c.Ttip, parent, 0)
        chain = core.model((*sub, model.base_G))
        cols = np.array(carriers, dtype=np.int32)
        slot_of.update({j + 1: i + 1 for i, j in enumerate(carriers)})
    slots = np.array([slot_of[f.slot] for f in specs], dtype=np.int32)
    M = np.array([kinematics._IDENTITY if f.M is None else f.M for f in specs], dtype=np.float64)
    kind = np.array([KINDS.index(c.kind) for c in contacts], dtype=np.int32)
    point = np.array([c.point for c in contacts], dtype=np.float64).reshape(k, 3)
    screw = joint = carries = None
    if carriers and plan.direct:
        screw = np.ascontiguousarray(model.A[carriers], dtype=np.float64)
        joint = np.array(carriers, dtype=np.int32)
        carries = np.array(
            [[j in kinematics._ancestors(model, f.slot) for j in carriers] for f in specs[:k]],
            dtype=np.uint8,
        )
    plan.core["chain"] = (chain, cols, (slots, M, kind, point, screw, joint, carries))
    return plan.core["chain"]


def _core_rows(job: _Job, rows, moving: bool) -> tuple:
    """The core's row arguments (q, qd, pose, twist, dtwist) of ``rows`` (a slice or
    indices): the kernel rows (the core takes the chain's columns); qd only when the
    activity test needs the points' speeds (``moving``)."""
    N, base = job.qk.shape[0], job.base

    def base_rows(name, width, default):
        # inverse_dynamics has checked the base's rows: here only their (N, k) arrays.
        x = getattr(base, name)
        if not (isinstance(x, np.ndarray) and x.shape == (N, width) and x.dtype == np.float64):
            x = dynamics._base_part(name, x, width, N, default)
        return np.ascontiguousarray(x[rows])

    q = np.ascontiguousarray(job.qk[rows])
    qd = None
    if moving:
        qd = np.zeros_like(q) if job.qdk is None else np.ascontiguousarray(job.qdk[rows])
    return (
        q, qd, base_rows("pose", 7, dynamics.HOME_POSE), base_rows("twist", 6, np.zeros(6)),
        base_rows("dtwist", 6, np.zeros(6)),
    )  # fmt: skip


#: Rows per block of the per-row algebra.
BLOCK = 16384


def _blocks(N: int):
    """Slices of ``BLOCK`` rows covering N rows."""
    return [slice(lo, lo + BLOCK) for lo in range(0, N, BLOCK)]


def _rotate(R, v) -> np.ndarray:
    """R v (3, N) of R (3, 3, N) and v (3, N), components as rows."""
    return R[:, 0] * v[0] + R[:, 1] * v[1] + R[:, 2] * v[2]


def _rotate_back(R, v) -> np.ndarray:
    """R^T v (3, N) of R (3, 3, N) and v (3, N)."""
    return R[0] * v[0] + R[1] * v[1] + R[2] * v[2]


def _subtract_loads(model, tau, x, pc, frames, placed, slot_of):
    """tau (N, 6 + n) -= J^T x in place: the contact wrenches x (N, k, 6) ((m, f) in {0}'s
    axes about the points pc (N, k, 3)) as loads on the links of ``frames``. ``placed``
    (1 + a, 3, 4, N): the base's placement [R | p] in {0}, then those of the joints that
    carry the contacts (joint j at ``slot_of[j]``). The base rows: the wrenches moved to
    {b}'s origin and axes; joint j: its screw in {0} against each wrench it carries."""
    X = np.ascontiguousarray(x.transpose(1, 2, 0))  # (k, 6, N)
    pts = np.ascontiguousarray(pc.transpose(1, 2, 0))  # (k, 3, N)
    Rb, pb = placed[0, :, :3], placed[0, :, 3]
    moment = sum(X[c, :3] + np.cross(pts[c] - pb, X[c, 3:], axis=0) for c in range(len(X)))
    tau[:, :3] -= _rotate_back(Rb, moment).T
    tau[:, 3:6] -= _rotate_back(Rb, X[:, 3:].sum(axis=0)).T
    for c, f in enumerate(frames):
        m, force = X[c, :3], X[c, 3:]
        for j in kinematics._ancestors(model, f.slot):
            R, p = placed[slot_of[j], :, :3], placed[slot_of[j], :, 3]
            # (w0, p x w0 + v0) . (m + pc x f, f) = w0 . (m + (pc - p) x f) + v0 . f
            power = np.zeros(X.shape[2])
            for screw, against in ((model.A[j, :3], None), (model.A[j, 3:], force)):
                if not screw.any():
                    continue
                s0 = sum(R[:, i] * screw[i] for i in range(3) if screw[i])
                if against is None:
                    against = m + np.cross(pts[c] - p, force, axis=0)
                power += (s0 * against).sum(axis=0)
            tau[:, 6 + j] -= power


def _loads(model, fext, x, pc, frames, N) -> np.ndarray:
    """The kernel's loads (N, n + 1, 6): ``fext`` and each contact wrench about {0}'s
    origin on the link its frame is fixed to."""
    loads = np.zeros((N, model.n + 1, 6)) if fext is None else np.array(fext, dtype=np.float64)
    if loads.ndim == 2:
        loads = np.broadcast_to(loads, (N, *loads.shape)).copy()
    for c, f in enumerate(frames):
        loads[:, f.slot, :3] += x[:, c, :3] + np.cross(pc[:, c], x[:, c, 3:])
        loads[:, f.slot, 3:] += x[:, c, 3:]
    return loads


def _solve(contacts, d, act, w, b, x):
    """Fill x (N, k, 6) with the minimum-norm wrenches of the rows whose active contacts
    are all free (6-D: their columns have full row rank). ``d`` (N, k, 3): the points from
    {b}'s origin in {0}; ``b`` (N, 6) the residual in {0}'s axes about {b}'s origin."""
    if not act.any():
        return
    act = act & ~_one_wrench(contacts, d, act, b, x)[:, None]
    # 6-D contacts make the normal matrix positive definite: every row is solved (a row
    # that were not would keep zero wrenches, its residual left and ok False).
    _full_rank(contacts, d, act, w, b, x)


def _one_wrench(contacts, d, act, b, x) -> np.ndarray:
    """Solve the rows where one 6-D contact alone is active (six unknowns, six equations:
    f = b_f, m = b_m - d x f, whatever the weights), filling x; those rows (N,) bool."""
    count = act.sum(axis=1)
    done = np.zeros(act.shape[0], dtype=bool)
    for c, ct in enumerate(contacts):
        if ct.kind == "point":
            continue
        rows = np.flatnonzero(act[:, c] & (count == 1))
        if rows.size:
            f = b[rows, 3:]
            x[rows, c, 3:] = f
            x[rows, c, :3] = b[rows, :3] - np.cross(d[rows, c], f)
            done[rows] = True
    return done


def _full_rank(contacts, d, act, w, b, x) -> np.ndarray:
    """Solve in closed form the rows whose active contacts' columns have full row rank (a
    6-D contact, or three points not on a line), filling x; those rows (N,) bool.

    x_c = A_c^T lam / w_c^2 with (sum_c A_c A_c^T / w_c^2) lam = b. The force rows' block
    of that 6 x 6 matrix is s I (s = sum_c 1 / w_c^2), so its Schur complement leaves a
    3 x 3 system for lam_m, solved by cofactors on every row at once:
    (P - Q Q^T / s) lam_m = b_m - Q b_f / s, lam_f = (b_f - Q^T lam_m) / s, with
    Q = [q]x, q = sum_c d_c / w_c^2 and
    P = sum_6D I / w_c^2 + sum_c (|d_c|^2 I - d_c d_c^T) / w_c^2."""
    six = np.array([c.kind != "point" for c in contacts], dtype=bool)
    a = act / w**2  # (N, k): zero for an inactive contact
    rows = act[:, six].any(axis=1) | (act[:, ~six].sum(axis=1) >= 3)
    if not rows.any():
        return rows
    a, d, b = a[rows], d[rows], b[rows]
    s = a.sum(axis=1)
    # The few contacts one by one: elementwise passes over the rows, no batched products.
    qv = np.zeros((len(s), 3))
    dd = np.zeros((len(s), 6))  # the symmetric sum_c a_c d_c d_c^T: 00 01 02 11 12 22
    diag = a[:, six].sum(axis=1)
    for c in range(d.shape[1]):
        ad = a[:, c, None] * d[:, c]
        qv += ad
        diag += (ad * d[:, c]).sum(axis=1)
        dd += ad[:, [0, 0, 0, 1, 1, 2]] * d[:, c][:, [0, 1, 2, 1, 2, 2]]
    diag -= (qv * qv).sum(axis=1) / s
    qq = qv[:, [0, 0, 0, 1, 1, 2]] * qv[:, [0, 1, 2, 1, 2, 2]] / s[:, None]
    m00, m01, m02, m11, m12, m22 = (qq - dd).T
    m00, m11, m22 = m00 + diag, m11 + diag, m22 + diag
    rhs = b[:, :3] - np.cross(qv, b[:, 3:]) / s[:, None]
    c00, c01, c02 = m11 * m22 - m12 * m12, m02 * m12 - m01 * m22, m01 * m12 - m02 * m11
    c11, c12, c22 = m00 * m22 - m02 * m02, m01 * m02 - m00 * m12, m00 * m11 - m01 * m01
    det = m00 * c00 + m01 * c01 + m02 * c02
    scale = (m00 + m11 + m22) / 3
    good = np.abs(det) > 1e-10 * scale**3  # else points on a line: the pseudo-inverse
    det = np.where(good, det, 1.0)
    r0, r1, r2 = rhs.T
    lam_m = (
        np.stack(
            [
                c00 * r0 + c01 * r1 + c02 * r2,
                c01 * r0 + c11 * r1 + c12 * r2,
                c02 * r0 + c12 * r1 + c22 * r2,
            ],
            axis=1,
        )
        / det[:, None]
    )
    lam_f = (b[:, 3:] + np.cross(qv, lam_m)) / s[:, None]
    idx = np.flatnonzero(rows)[good]
    lam_m, lam_f, d = lam_m[good], lam_f[good], d[good]
    inv = np.where(act[idx], 1.0 / w**2, 0.0)  # (R, k)
    for c in range(len(contacts)):
        f = inv[:, c, None] * (np.cross(lam_m, d[:, c]) + lam_f)
        x[idx, c, 3:] = f
        if six[c]:
            x[idx, c, :3] = inv[:, c, None] * lam_m
    rows[np.flatnonzero(rows)[~good]] = False
    return rows


def _constrained_rows(contacts, act) -> np.ndarray:
    """(N,) bool: the rows the QP solves, those with a point or surface contact active."""
    constrained = np.array([c.kind != "free" for c in contacts], dtype=bool)
    return act[:, constrained].any(axis=1)


def _qp(contacts, d, act, w, b, Rc, x, rows, threads) -> np.ndarray:
    """Solve ``rows`` by the QP (:func:`rnea.kernel.contact_qp.solve`: the weighted
    minimum norm inside the cones, else the least residual), filling x; their ok."""
    from . import contact_qp as qp

    on = list(range(len(contacts)))
    A, cols = _columns(contacts, on, d, np.ones(len(contacts)))
    weights = np.concatenate([np.full(len(c), w[i] ** 2) for i, c in enumerate(cols)])
    blocks = [qp.Block(c.kind, c.mu, c.sole) for c in contacts]
    got = qp.solve(A, b, blocks, weights, act, rotations=Rc, threads=threads)
    o = 0
    for c, part in enumerate(cols):
        x[rows, c, part[0] : part[-1] + 1] = got.x[:, o : o + len(part)]
        o += len(part)
    return got.ok


def _columns(contacts, on, d, w):
    """A (R, 6, m): the base equations' columns of the active contacts ``on``, each
    divided by its weight; and each contact's slots in x (0..5 for (m, f), 3..5 for f)."""
    blocks, cols = [], []
    R = d.shape[0]
    eye = np.broadcast_to(np.eye(3), (R, 3, 3))
    for c in on:
        D = _skew(d[:, c])
        force = np.concatenate([D, eye], axis=1)  # (R, 6, 3): m = d x f, f
        if contacts[c].kind == "point":
            blocks.append(force / w[c])
            cols.append([3, 4, 5])
        else:
            moment = np.concatenate([eye, np.zeros((R, 3, 3))], axis=1)
            blocks.append(np.concatenate([moment, force], axis=2) / w[c])
            cols.append([0, 1, 2, 3, 4, 5])
    return np.concatenate(blocks, axis=2), cols


__all__ = [
    "HEIGHT",
    "KINDS",
    "MU",
    "SPEED",
    "Contact",
    "ContactResult",
    "as_contacts",
    "contact_wrenches",
    "refuse_fixed",
]
