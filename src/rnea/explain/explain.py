"""One row of the recursion, term by term, as the seed walks it by hand.

The quantities T_{i,i-1}, V_i, Vdot_i, F_i and tau_i come from the compiled core
(:func:`rnea.kernel.dynamics.newton_euler`, the numbers of the torques job's dump), so that
its torques are those of the torques CSV bit for bit (the Python reference equals the core to
1e-13, not to the bit, and is not used here). The individual
terms of each equation are then evaluated from those quantities with :mod:`rnea.model.lie`, so
that a reader sees what each term contributes and that the terms add up to the kernel's sum:

    V_i    = Ad_{T_{i,p}} V_p + A_i qd_i                      (p = lambda(i), the parent)
    Vdot_i = Ad_{T_{i,p}} Vdot_p + ad_{V_i} A_i qd_i + A_i qdd_i
    F_i    = sum over the children c of Ad_{T_{c,i}}^T F_c [+ Ad_{T_{n+1,i}}^T F_tip at the tip]
             + G_i Vdot_i - ad_{V_i}^T (G_i V_i) [- Ad_{T_{0,i}}^T Fext, each load on i]
    tau_i  = F_i . A_i
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from ..errors import RneaError, TrajectoryError, visible
from ..io.columns import ColumnMap
from ..kernel import dynamics
from ..model import Model, lie

TWIST = ("wx", "wy", "wz", "vx", "vy", "vz")
WRENCH = ("mx", "my", "mz", "fx", "fy", "fz")
JOINT_UNITS = {
    "revolute": ("rad", "rad/s", "rad/s^2", "N m"),
    "prismatic": ("m", "m/s", "m/s^2", "N"),
    "helical": ("rad", "rad/s", "rad/s^2", "N m"),
}


@dataclass(frozen=True)
class Forward:
    """Link i's forward step (i is 1-based). Vectors (6,) in {i}; T (4, 4)."""

    i: int
    T: np.ndarray  # T_{i,p}, p = lambda(i)
    A: np.ndarray
    V_prev: np.ndarray
    Ad_V: np.ndarray  # Ad_{T_{i,i-1}} V_{i-1}
    A_qd: np.ndarray  # A_i qd_i
    V: np.ndarray
    Vdot_prev: np.ndarray
    Ad_Vdot: np.ndarray  # Ad_{T_{i,i-1}} Vdot_{i-1}
    bracket: np.ndarray  # ad_{V_i} A_i qd_i
    A_qdd: np.ndarray  # A_i qdd_i
    Vdot: np.ndarray
    parent: int = 0  # lambda(i), 1-based, 0 the base


@dataclass(frozen=True)
class Share:
    """What a child c (1-based, or n + 1 for the tip frame) passes to its parent i:
    Ad_{T_{c,i}}^T F_c, with T (4, 4) = T_{c,i} and F = F_c in {c}."""

    c: int
    T: np.ndarray
    F: np.ndarray
    Ad_F: np.ndarray


@dataclass(frozen=True)
class Backward:
    """Link i's backward step. Wrenches (6,) in {i}.

    ``shares``: one per child (and the tip frame on the tip link), children in increasing
    order; ``Ad_F`` their sum. ``loads``: (name, -Ad_{T_{0,i}}^T Fext) for each load on i;
    ``load`` their sum. F = Ad_F + G_Vdot + coriolis + load."""

    i: int
    parent: int  # lambda(i), 1-based, 0 the base
    shares: tuple
    Ad_F: np.ndarray
    G_Vdot: np.ndarray  # G_i Vdot_i
    coriolis: np.ndarray  # -ad_{V_i}^T (G_i V_i)
    loads: tuple
    load: np.ndarray
    F: np.ndarray
    tau: float


@dataclass(frozen=True)
class BaseMotion:
    """A floating base's row: its pose (7,) in {s}, T = T_{b,s} (4, 4), the body twist
    V_b, its derivative dV_b, the gravity term -(0, R^T g) and their sum Vdot_0 (the base
    acceleration the recursion starts from), all (6,) in {b}."""

    pose: np.ndarray
    T: np.ndarray
    V: np.ndarray
    dV: np.ndarray
    gravity: np.ndarray
    Vdot: np.ndarray


@dataclass(frozen=True)
class Explanation:
    """The recursion for one row: inputs, forward steps (base out), backward steps (tip in)."""

    model: Model
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    ftip: np.ndarray
    vdot0: np.ndarray
    forward: tuple  # link 1 first; each with parent = lambda(i) (0 the base)
    backward: tuple  # in the order computed: link n first
    tau_rb: np.ndarray  # F_i . A_i, the rigid-body torques (n,)
    joint_terms: dict  # "armature", "viscous", "coulomb", "offset" -> (n,), when any
    tau: np.ndarray  # what rnea torques writes: tau_rb plus the joint terms
    loads: tuple = ()  # (name, fext row, wrench (6,) in {0} about its origin)
    base: BaseMotion | None = None  # a floating base's motion (then tau is (6 + n,))
    base_backward: Backward | None = None  # its wrench balance: F_b, the residual
    contacts: tuple = ()  # ContactTerm per contact solved for the row (see contact_loads)
    contacts_ok: bool = True  # the contacts explain the row (their constraints met)
    coordinates: CoordinateTerms | None = None  # mimic or ball joints: the user's side


@dataclass(frozen=True)
class CoordinateShare:
    """One velocity coordinate's generalised force, tau_u[column] = sum over the kernel
    joints k of P[k, column] tau_k[k]: ``terms`` ((k 0-based, P[k, column], the product),
    ...) in kernel order, ``tau`` their sum (what rnea torques writes in ``name``)."""

    name: str  # the output column (tau2, NAME_mx)
    joint: str  # the independent joint's name
    unit: str
    terms: tuple
    tau: float


@dataclass(frozen=True)
class CoordinateTerms:
    """A robot with mimic or ball joints: the row in its coordinates and their forces.

    ``model`` the robot (the :class:`Explanation`'s own ``model`` is then its kernel model,
    every kernel joint independent); ``q`` (nq,), ``qd``, ``qdd`` (nv,) the row as read (a
    ball: its quaternion qw..qz, angular velocity and its derivative in the child frame);
    ``columns`` the names of q, qd, qdd; ``shares`` one :class:`CoordinateShare` per
    velocity coordinate; ``tau`` (o + nv,) what rnea torques writes: a floating base's
    residual, then P^T of the kernel's torques."""

    model: Model
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    columns: tuple  # (q names (nq), qd names (nv), qdd names (nv))
    shares: tuple
    tau: np.ndarray


@dataclass(frozen=True)
class ContactTerm:
    """A contact solved for one row: ``name``, ``frame``, ``kind``; ``point`` (3,) in {0}
    (m); ``wrench`` (6,) (m about the point, f) ON the robot in {0}'s axes; ``share``
    (6 + n,) its part of the result: base residual and joint torques with the contact
    minus without it (-J_c^T wrench, J_c the point's Jacobian over (V_b, qd))."""

    name: str
    frame: str
    kind: str
    point: np.ndarray
    wrench: np.ndarray
    share: np.ndarray


def external_load_terms(model: Model, external_loads, t, q, base=None) -> tuple:
    """An OpenSim ExternalLoads file's forces (a path or a read
    :class:`rnea.io.external_loads.ExternalLoads`) at time ``t`` (s) and the row's ``q``
    (n,; for mimic or ball joints its coordinates, nq) and ``base``: load terms
    (ExternalForce name, fext row, wrench (6,) in {0} about its origin), as
    :func:`explain_row` takes them. A time outside the datafile's is an error."""
    import dataclasses

    from ..io import external_loads as opensim_loads

    if not isinstance(external_loads, opensim_loads.ExternalLoads):
        external_loads = opensim_loads.read(external_loads)
    bodies = opensim_loads.resolve(external_loads, model)
    if t is None:
        raise RneaError(
            "`external_loads` are taken at the row's time: the table has no time column",
            params=("external_loads",),
        )
    times = np.array([t], dtype=np.float64)
    opensim_loads.check_times(external_loads, times)
    pose = None if base is None else np.asarray(base.pose, dtype=np.float64)[None]
    q = model.coordinates.kernel_rows(np.asarray(q, dtype=np.float64)[None])[0]
    terms = []
    for ef in external_loads.forces:
        alone = dataclasses.replace(external_loads, forces=(ef,))
        k = bodies[ef.body].fext
        w = opensim_loads.fext(model, alone, bodies, times, q, pose)[0, k]
        terms.append((ef.name, k, w))
    return tuple(terms)


def contact_loads(model: Model, q, qd, qdd, ftip=None, loads=(), base=None, contacts=()):
    """The contacts of a floating base solved for one row (all of them active), with the
    row's ``loads`` (terms as :func:`explain_row` takes them) as measured: (the contacts
    as load terms (name, fext row, wrench in {0} about its origin), for
    :func:`explain_row`; the :class:`ContactTerm` of each; whether they explain the row).
    ``contacts``: :class:`rnea.Contact` objects or ``NAME=LINK[:x,y,z]`` strings."""
    from ..io import loads as load_columns
    from ..kernel import contacts as kc

    contacts = kc.as_contacts(contacts)
    if not model.coordinates.trivial:  # the kernel's rows: the base's residual is the same
        from ..kernel.reduced import kernel_model

        q, qd, qdd = coordinate_rows(model, q, qd, qdd)
        model = kernel_model(model)
    n = model.n
    fe = np.zeros((1, n + 1, 6))
    for _, k, w in loads:
        fe[0, k] += w
    one = None  # a fixed base: contact_wrenches says contacts are for a floating one
    if base is not None:
        one = dynamics.BaseState(
            *(np.asarray(x)[None] for x in (base.pose, base.twist, base.dtwist))
        )
    rows = [np.asarray(x, dtype=np.float64)[None] for x in (q, qd, qdd)]
    res = kc.contact_wrenches(
        model, *rows, base=one, contacts=contacts, ftip=ftip, fext=fe,
        active=np.ones((1, len(contacts)), dtype=bool),
    )  # fmt: skip
    rowsof = load_columns.resolve([load_columns.Load(c.name, c.frame) for c in contacts], model)
    without = dynamics.inverse_dynamics(model, *rows, ftip, base=one, fext=fe)[0]
    terms, out = [], []
    for c, ld, w, p in zip(contacts, rowsof, res.wrenches[0], res.points[0]):
        about0 = np.concatenate([w[:3] + np.cross(p, w[3:]), w[3:]])
        one_load = fe.copy()
        one_load[0, ld.index] += about0
        share = dynamics.inverse_dynamics(model, *rows, ftip, base=one, fext=one_load)[0]
        terms.append((c.name, ld.index, about0))
        out.append(ContactTerm(c.name, c.frame, c.kind, p.copy(), w.copy(), share - without))
    return tuple(terms), tuple(out), bool(res.ok[0])


def explain_row(model: Model, q, qd, qdd, ftip=None, loads=(), base=None) -> Explanation:
    """The terms of every equation for one row (q, qd, qdd: (n,); ftip: (6,) or None).

    ``loads``: (name, row of the kernel's fext -- the link index 0-based, or for a floating
    base 0 the base and i link i --, wrench (m, f) (6,) on that link in {0} (the world {s}
    for a floating base) about its origin), each shown as its own term on its link.

    A floating base: ``base`` a :class:`rnea.BaseState` of one row (pose (7,), body twist
    (6,), its derivative (6,); default at rest at the identity). The base is link 0: its
    twist and acceleration start the forward pass, its wrench balance ends the backward
    pass, and the residual F_b (in {b}) comes first in ``tau`` (6 + n,), as in rnea
    torques.

    A robot with mimic or ball joints (``model.coordinates`` not trivial): q (nq,), qd and
    qdd (nv,) are its coordinates (see :mod:`rnea.model.coordinates`). The recursion is
    the kernel's, on the kernel joints' rows (``model`` becomes its kernel model, every
    kernel joint shown, a ball's and a universal joint's virtual links among them, ``tau``
    the kernel joints' own torques), and ``coordinates`` holds the row as given and the
    coordinates' forces tau_u = P^T tau_k term by term (:class:`CoordinateTerms`; its
    ``tau`` is what rnea torques writes)."""
    if not model.coordinates.trivial:
        return _explain_coordinates(model, q, qd, qdd, ftip, loads, base)
    q, qd, qdd = (np.asarray(x, dtype=np.float64).reshape(-1) for x in (q, qd, qdd))
    ftip = np.zeros(6) if ftip is None else np.asarray(ftip, dtype=np.float64).reshape(6)
    n = model.n
    off = 1 if model.floating else 0  # the kernel's row of link 1
    fext = None
    if loads:
        fext = np.zeros((n + off, 6))
        for _, k, w in loads:
            fext[k] += w
    b = None
    if model.floating:
        bs = dynamics.base_state(base) if base is not None else dynamics.BaseState()
        b = dynamics.BaseState(
            *(
                None if x is None else np.asarray(x, dtype=np.float64).reshape(-1)
                for x in (bs.pose, bs.twist, bs.dtwist)
            )
        )
    r = dynamics.newton_euler(model, q, qd, qdd, ftip, fext=fext, base=b)
    T, V, Vd, F = (x[off:] for x in (r.T, r.V, r.Vdot, r.F))
    tau_rb = r.tau[6 * off :]
    if model.floating:
        R_sb = lie.inv_se3(r.T[0])[:3, :3]
        g_term = np.r_[np.zeros(3), -R_sb.T @ np.asarray(model.gravity, dtype=float)]
        pose = dynamics.HOME_POSE if b.pose is None else b.pose
        dV = np.zeros(6) if b.dtwist is None else b.dtwist
        bm = BaseMotion(np.asarray(pose, dtype=float), r.T[0], r.V[0], dV, g_term, r.Vdot[0])
        V0, vdot0 = r.V[0], r.Vdot[0]
        Ts0 = lie.inv_se3(r.T[0])
    else:
        bm, V0, vdot0, Ts0 = None, np.zeros(6), model.vdot0, np.eye(4)
    parent = [int(p) for p in model.parent]
    forward = []
    for j in range(n):
        Ad = lie.adjoint(T[j])
        A = model.A[j]
        p = parent[j]
        V_prev = V[p] if p >= 0 else V0
        Vd_prev = Vd[p] if p >= 0 else vdot0
        forward.append(
            Forward(
                j + 1,
                T[j],
                A,
                V_prev,
                Ad @ V_prev,
                A * qd[j],
                V[j],
                Vd_prev,
                Ad @ Vd_prev,
                lie.ad(V[j]) @ A * qd[j],
                A * qdd[j],
                Vd[j],
                p + 1,
            )
        )
    # T_{0,i}: the pose of {i} in {0} (in {s} for a floating base), composed along the
    # tree (for the loads' terms).
    T0 = []
    for j in range(n):
        Tpj = lie.inv_se3(T[j])
        T0.append(Ts0 @ Tpj if parent[j] < 0 else T0[parent[j]] @ Tpj)
    backward = []
    for j in range(n - 1, -1, -1):
        shares = [Share(c + 1, T[c], F[c], lie.adjoint(T[c]).T @ F[c]) for c in model.children[j]]
        if j == model.tip_link:
            T_tip = np.asarray(model.T_tip_n)
            shares.append(Share(n + 1, T_tip, ftip, lie.adjoint(T_tip).T @ ftip))
        terms = tuple((name, -lie.adjoint(T0[j]).T @ w) for name, k, w in loads if k == j + off)
        G = model.G[j]
        backward.append(
            Backward(
                j + 1,
                parent[j] + 1,
                tuple(shares),
                sum((sh.Ad_F for sh in shares), np.zeros(6)),
                G @ Vd[j],
                -lie.ad(V[j]).T @ (G @ V[j]),
                terms,
                sum((t for _, t in terms), np.zeros(6)),
                F[j],
                float(tau_rb[j]),
            )
        )
    base_back = None
    if model.floating:
        shares = [
            Share(c + 1, T[c], F[c], lie.adjoint(T[c]).T @ F[c]) for c in range(n) if parent[c] < 0
        ]
        terms = tuple((name, -lie.adjoint(Ts0).T @ w) for name, k, w in loads if k == 0)
        G = np.asarray(model.base_G, dtype=float)
        base_back = Backward(
            0,
            -1,
            tuple(shares),
            sum((sh.Ad_F for sh in shares), np.zeros(6)),
            G @ r.Vdot[0],
            -lie.ad(r.V[0]).T @ (G @ r.V[0]),
            terms,
            sum((t for _, t in terms), np.zeros(6)),
            r.F[0],
            float("nan"),
        )
    parts, tau = {}, r.tau
    if model.has_joint_terms:
        from ..kernel.terms import joint_torque_parts

        parts = joint_torque_parts(model, qd, qdd)
        # The same sum, in the same order, as rnea.jobs.torques.torques.
        tau = r.tau.copy()
        tau[6 * off :] += parts["armature"] + (
            (parts["viscous"] + parts["coulomb"]) + parts["offset"]
        )
    return Explanation(
        model,
        q,
        qd,
        qdd,
        ftip,
        vdot0,
        tuple(forward),
        tuple(backward),
        tau_rb,
        parts,
        tau,
        tuple(loads),
        bm,
        base_back,
    )


def coordinate_rows(model: Model, q, qd, qdd) -> tuple:
    """The kernel joints' rows (q_k, qd_k, qdd_k), each (n,), of one row of ``model``'s
    coordinates (q (nq,), qd and qdd (nv,); the rows themselves for trivial coordinates). A
    row of the wrong width is a one-line error naming the coordinates."""
    c = model.coordinates
    q, qd, qdd = (np.asarray(x, dtype=np.float64).reshape(-1) for x in (q, qd, qdd))
    if c.trivial:
        return q, qd, qdd
    for name, x, width in (("q", q, c.nq), ("qd", qd, c.nv), ("qdd", qdd, c.nv)):
        if x.shape[0] != width:
            raise RneaError(
                f"{name} has {x.shape[0]} values, {model.name} has {width} "
                f"({'position' if name == 'q' else 'velocity'} coordinates: mimic joints have "
                f"none, a ball joint {4 if name == 'q' else 3})",
                params=(name,),
            )
    return c.kernel_rows(q, qd, qdd)


def _coordinate_units(model: Model) -> tuple:
    """(units of q's columns (nq), of the velocity columns' (nv) force: N m or N)."""
    from ..io.columns import user_joints

    qu, fu = [], []
    for _, _, kind, k in user_joints(model):
        if kind == "ball":
            qu += ["1"] * 4
            fu += ["N m"] * 3
        else:
            u = JOINT_UNITS[model.kinds[k]]
            qu.append(u[0])
            fu.append(u[3])
    return tuple(qu), tuple(fu)


def _explain_coordinates(model: Model, q, qd, qdd, ftip, loads, base) -> Explanation:
    """:func:`explain_row` of a robot with mimic or ball joints (see there)."""
    import dataclasses

    from ..io.columns import ColumnMap, joint_columns, output_columns
    from ..kernel.reduced import forces, kernel_model

    c = model.coordinates
    rows = coordinate_rows(model, q, qd, qdd)
    ex = explain_row(kernel_model(model), *rows, ftip, loads, base)
    o = 6 if model.floating else 0
    tau = forces(model, ex.tau[None])[0]
    names = output_columns(model, "tau")
    _, units = _coordinate_units(model)
    # One line per velocity coordinate: the kernel joints with a non-zero P entry in its
    # column (a master, its mimics; a ball's velocity joint alone).
    owner = []
    for uj in c.joints:
        owner += [uj.name] * (3 if uj.kind == "ball" else 1)
    shares = []
    for v in range(c.nv):
        ks = np.flatnonzero(c.P[:, v])
        terms = tuple((int(k), float(c.P[k, v]), float(c.P[k, v] * ex.tau[o + k])) for k in ks)
        shares.append(CoordinateShare(names[v], owner[v], units[v], terms, float(tau[o + v])))
    cm = ColumnMap()
    columns = tuple(tuple(joint_columns(cm, g, model)) for g in ("q", "qd", "qdd"))
    user = CoordinateTerms(
        model,
        *(np.asarray(x, dtype=np.float64).reshape(-1).copy() for x in (q, qd, qdd)),
        columns,
        tuple(shares),
        tau,
    )
    return dataclasses.replace(ex, coordinates=user)


# ---------------------------------------------------------------------------------------
# Inputs: a row of a trajectory table, or numbers on the command line


def parse_vector(
    text: str, n: int, what: str, model_name: str = "the robot", per: str = "one per joint"
) -> np.ndarray:
    """``"0.1, -0.2 0.3"`` -> array of n floats; a one-line error otherwise (``per``: what
    the n numbers are, in it)."""
    parts = [p for p in re.split(r"[,\s]+", text.strip()) if p]
    try:
        values = [float(p) for p in parts]
    except ValueError:
        raise RneaError(f"{what}: expected {n} numbers separated by commas, got '{text}'") from None
    if len(values) != n:
        raise RneaError(f"{what}: expected {n} numbers for {model_name} ({per}), got {len(values)}")
    if not all(np.isfinite(values)):
        raise RneaError(f"{what}: values must be finite, got '{text}'")
    return np.array(values)


@dataclass(frozen=True)
class Row:
    """One trajectory row: q, qd, qdd (n,), ftip (6,) or None, t or None; row 1-based."""

    row: int
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    ftip: np.ndarray | None
    t: float | None
    source: str
    time_name: str | None
    loads: tuple = ()  # (name, fext row, wrench (6,) in {0} about its origin)
    base: object = None  # a floating base's rnea.BaseState of the row


def read_row(
    model: Model,
    source,
    row: int,
    columns: ColumnMap | None = None,
    *,
    ignore_extra: bool = False,
    loads=(),
) -> Row:
    """Data row ``row`` (1-based, as in rnea's error messages) of a trajectory table, with
    the columns of ``loads`` (``NAME=LINK`` strings, see :mod:`rnea.io.loads`). A robot
    with mimic or ball joints: q (nq,), qd, qdd (nv,) are its coordinates' columns."""
    from ..jobs.table import InputTable

    if row < 1:
        raise RneaError(f"`row` counts data rows from 1, got {row}", params=("row",))
    from ..jobs.table import base_for, base_groups

    table = InputTable(
        model,
        source,
        ("q", "qd", "qdd", *base_groups(model)),
        ("ftip",),
        columns=columns,
        ignore_extra=ignore_extra,
        loads=loads,
    )
    seen = 0
    try:
        for rows in table:
            k = row - 1 - rows.start
            n = rows["q"].shape[0]
            seen = rows.start + n
            if 0 <= k < n:
                ftip = rows["ftip"][k].copy() if rows["ftip"] is not None else None
                t = float(rows.t[k]) if rows.t is not None else None
                from ..io import loads as load_columns

                one = {g: v[k : k + 1] for g, v in rows.groups.items()}
                pose = one.get("base_pose")
                q_k = model.coordinates.kernel_rows(rows["q"][k : k + 1])[0]
                terms = tuple(
                    (
                        ld.name,
                        ld.index,
                        load_columns.fext(model, (ld,), one, q_k, pose)[0, ld.index],
                    )
                    for ld in table.loads
                )
                base = None
                if model.floating:
                    from ..jobs.table import Rows

                    bs = base_for(table, Rows(rows.start + k, None, one))
                    base = dynamics.BaseState(bs.pose[0], bs.twist[0], bs.dtwist[0])
                return Row(
                    row,
                    rows["q"][k].copy(),
                    rows["qd"][k].copy(),
                    rows["qdd"][k].copy(),
                    ftip,
                    t,
                    table.source,
                    table.time_name,
                    terms,
                    base,
                )
    finally:
        table.close()
    raise TrajectoryError(
        f"`row` {row} is past the end: the table has {seen} data rows",
        table.source,
        params=("row",),
    )


# ---------------------------------------------------------------------------------------
# Text


class _Layout:
    def __init__(self, precision: int, label_width: int):
        self.p = precision
        # The longest %g: sign, digits, point, e-308; one more for the space between.
        self.w = precision + 8
        self.label = label_width

    def num(self, x: float) -> str:
        return f"{float(x) + 0.0:.{self.p}g}"  # + 0.0: print -0.0 as 0

    def cells(self, xs) -> str:
        return "".join(f"{self.num(x):>{self.w}}" for x in xs)

    def header(self, names) -> str:
        return " " * (self.label + 2) + "".join(f"{c:>{self.w}}" for c in names)

    def line(self, op: str, label: str, xs, unit: str = "") -> str:
        text = f"{op:1} {label:<{self.label}}{self.cells(xs)}"
        return f"{text}   {unit}" if unit else text


def _contacts_text(ex: Explanation, L: _Layout, add):
    """The contacts' block: each one's wrench, then its share of the result."""
    m = ex.model
    add("")
    add(
        "CONTACTS (solved for this row, every one active, with the row's loads as measured; "
        "each wrench ON the robot in {0}'s axes, the moment about its point):"
    )
    add(L.header(WRENCH))
    for c in ex.contacts:
        where = ", ".join(L.num(x) for x in c.point)
        add(f"  {visible(c.name)}: {c.kind} on {visible(c.frame)}, at ({where}) m in {{0}}")
        add(L.line("=", f"w_{visible(c.name)}", c.wrench, "N m, N"))
    add("")
    add(
        "  Each contact's share of the result (with it minus without it, -J_c^T w_c; their "
        "loads' terms are in the backward pass above):"
    )
    names = ([f"base_{c}" for c in WRENCH] if m.floating else []) + [
        f"tau{j + 1}" for j in range(m.n)
    ]
    add("  " + " " * L.label + "".join(f"{c:>{L.w}}" for c in names))
    for c in ex.contacts:
        add(f"  {visible(c.name):<{L.label}}{L.cells(c.share)}")
    add(
        "  The contacts explain the row: the residual that remains is the Result's base_*"
        if ex.contacts_ok
        else "  NOT explained: the wrenches that would explain the row break a friction cone "
        "or a sole, or the contacts cannot supply the base residual (the Result's base_*)"
    )


def _sub(i) -> str:
    return f"{{{i}}}" if isinstance(i, str) or i > 9 else str(i)


def format_explanation(ex: Explanation, precision: int = 6, title: str | None = None) -> str:
    """The walk through the recursion as aligned text (units named, terms then their sum)."""
    m = ex.model
    n = m.n
    last = _sub(n)
    L = _Layout(precision, label_width=len(f"-ad_{{V_{last}}}^T (G_{last} V_{last})") + 2)
    kinds = [JOINT_UNITS[k] for k in m.kinds]
    # Names as they may be shown (control characters escaped), and the joint column as wide
    # as the longest "k name" in it.
    joints = [f"{j + 1} {visible(name)}" for j, name in enumerate(m.joint_names)]
    links = [visible(name) for name in m.link_names]
    jw = max(14, max(len(j) for j in joints) + 2)
    nb = 6 if m.floating else 0  # the residual's entries before the joints' in ex.tau
    out = []
    add = out.append
    cu = ex.coordinates
    add(visible(title or f"rnea explain: {m.name} ({n} joints)"))
    add("")
    add("Units: twists V = (w [rad/s], v [m/s]); accelerations Vdot = (dw [rad/s^2], dv [m/s^2]);")
    add(
        "       wrenches F = (m [N m], f [N]); T = [R | p] with p in m. Every vector is in "
        "its link's frame {i},"
    )
    add(
        "       at the link's centre of mass. Each block lists the terms of one equation; "
        "its '=' line is their sum."
    )
    add("")
    w = L.w
    if cu is not None:
        _coordinate_inputs(cu, L, add)
        add("Kernel joint inputs (the recursion's: one per kernel joint, from the row above)")
    else:
        add("Joint inputs")
    add(f"  {'joint':<{jw}}{'kind':<11}{'q':>{w}}{'qd':>{w}}{'qdd':>{w}}   units")
    origin = _kernel_origins(cu) if cu is not None else {}
    for j in range(n):
        u = kinds[j]
        add(
            f"  {joints[j]:<{jw}}{m.kinds[j]:<11}"
            f"{L.cells([ex.q[j], ex.qd[j], ex.qdd[j]])}   {u[0]}, {u[1]}, {u[2]}"
            + (f"   {origin[j]}" if j in origin else "")
        )
    add("")
    fb = ex.base
    if fb is None:
        add(
            f"Base: V_0 = 0; gravity = ({', '.join(L.num(g) for g in m.gravity)}) m/s^2 in "
            "{0}, entered as the base acceleration Vdot_0 = (0, -gravity)"
        )
    else:
        add(
            f"Base: floating, link 0 = {{b}} ({visible(m.base_name)}); pose of {{b}} in {{s}}: "
            f"p = ({', '.join(L.num(x) for x in fb.pose[:3])}) m, "
            f"quaternion (qw, qx, qy, qz) = ({', '.join(L.num(x) for x in fb.pose[3:])})"
        )
        add("  T_{b,s} = T_sb^-1, {s} seen from {b}:")
        add(L.header(("R", "", "", "p [m]")))
        for r in range(3):
            add(L.line(" ", "" if r else "T_{b,s}", fb.T[r]))
        add(L.header(TWIST))
        add(L.line("=", "V_0", fb.V, "rad/s, m/s: the body twist V_b"))
        add("")
        add(L.line(" ", "dV_b/dt", fb.dV))
        add(L.line("+", "(0, -R_sb^T gravity)", fb.gravity))
        add(L.line("=", "Vdot_0", fb.Vdot, "rad/s^2, m/s^2"))
        add(
            f"      gravity = ({', '.join(L.num(g) for g in m.gravity)}) m/s^2 in {{s}}, "
            "entered as the base acceleration"
        )
    add(
        f"Tip:  F_{_sub(n + 1)} = F_tip = ({', '.join(L.num(f) for f in ex.ftip)}) "
        f"[N m, N] in {{{n + 1}}}, the wrench the end-effector applies to the environment"
        + ("" if m.tip_link == n - 1 else f", on link {m.tip_link + 1} ({links[m.tip_link]})")
    )
    for name, k, wrench in ex.loads:
        values = ", ".join(L.num(x) for x in wrench)
        add(
            f"Load: {visible(name)} on link {k + 1} ({links[k]}): ({values}) [N m, N] in {{0}} "
            "about its origin, acting ON the robot"
        )
    add("")
    add(
        "FORWARD: base to tip"
        + ("" if m.is_chain else " (each link after its parent p = lambda(i); 0 the base)")
    )

    def virtual(i):
        return ", a virtual link (massless)" if m.virtual[i - 1] else ""

    def name_of(k):
        if k == 0:
            return visible(m.base_name) if m.floating else "base"
        return links[k - 1]

    for s in ex.forward:
        i, p = s.i, s.parent
        sub, prev = _sub(i), _sub(p)
        add("")
        add(
            f"Link {i} ({links[i - 1]}, joint {visible(m.joint_names[i - 1])}, "
            f"{m.kinds[i - 1]}{virtual(i)}; parent {p} ({name_of(p)}))"
        )
        add(
            f"  T_{{{i},{p}}} = exp(-[A_{sub}] q_{sub}) M_{{{p},{i}}}^-1, "
            f"{{{p}}} seen from {{{i}}}:"
        )
        add(L.header(("R", "", "", "p [m]")))
        for r in range(3):
            add(L.line(" ", "" if r else f"T_{{{i},{p}}}", s.T[r]))
        add(L.header(TWIST))
        add(L.line(" ", f"A_{sub} (joint screw)", s.A))
        add("")
        add(L.line(" ", f"Ad_{{T_{{{i},{p}}}}} V_{prev}", s.Ad_V))
        add(L.line("+", f"A_{sub} qd_{sub}", s.A_qd))
        add(L.line("=", f"V_{sub}", s.V, "rad/s, m/s"))
        add("")
        add(L.line(" ", f"Ad_{{T_{{{i},{p}}}}} Vdot_{prev}", s.Ad_Vdot))
        add(L.line("+", f"ad_{{V_{sub}}} A_{sub} qd_{sub}", s.bracket))
        add(L.line("+", f"A_{sub} qdd_{sub}", s.A_qdd))
        add(L.line("=", f"Vdot_{sub}", s.Vdot, "rad/s^2, m/s^2"))
    add("")
    add(
        "BACKWARD: tip to base"
        + ("" if m.is_chain else " (each link sums the wrenches its children pass it)")
    )
    steps = list(ex.backward) + ([ex.base_backward] if ex.base_backward is not None else [])
    for s in steps:
        i = s.i
        sub = _sub(i)
        add("")
        if i == 0:
            add(f"Base, link 0 ({name_of(0)}): the wrench the base's motion needs, in {{b}}")
        else:
            add(
                f"Link {i} ({links[i - 1]}, joint {visible(m.joint_names[i - 1])}, "
                f"{m.kinds[i - 1]}{virtual(i)}; parent {s.parent} ({name_of(s.parent)}))"
            )
        for sh in s.shares:
            c = sh.c
            if c == n + 1:
                how, what = "M_{n+1}^-1 M_t, constant", " = F_tip"
            else:
                how, what = f"from the forward pass; child link {c} ({links[c - 1]})", ""
            add(f"  T_{{{c},{i}}} ({how}), {{{i}}} seen from {{{c}}}:")
            add(L.header(("R", "", "", "p [m]")))
            for r in range(3):
                add(L.line(" ", "" if r else f"T_{{{c},{i}}}", sh.T[r]))
            add(L.header(WRENCH))
            add(L.line(" ", f"F_{_sub(c)}{what}", sh.F, f"in {{{c}}}"))
        if not s.shares:
            add("  (a leaf: no child, not the tip link)")
        off = 1 if m.floating else 0
        for name, k, wrench in ex.loads:
            if k == i - 1 + off:
                add(L.header(WRENCH))
                add(
                    L.line(
                        " ",
                        f"Fext {visible(name)}",
                        wrench,
                        "on the link, in {s} about its origin"
                        if m.floating
                        else "on the link, in {0} about its origin",
                    )
                )
        add("")
        add(L.header(WRENCH))
        first = True
        for sh in s.shares:
            add(L.line(" " if first else "+", f"Ad_{{T_{{{sh.c},{i}}}}}^T F_{_sub(sh.c)}", sh.Ad_F))
            first = False
        add(L.line(" " if first else "+", f"G_{sub} Vdot_{sub}", s.G_Vdot))
        add(L.line("+", f"-ad_{{V_{sub}}}^T (G_{sub} V_{sub})", s.coriolis))
        for name, term in s.loads:
            add(L.line("+", f"-Ad_{{T_{{0,{i}}}}}^T Fext {visible(name)}", term))
        if i == 0:
            add(L.line("=", "F_0", s.F, "N m, N: the residual"))
            add("")
            add(
                "  base_mx..base_fz = F_0: the wrench that would have to act on the base, in "
                "{b} (about 0 when the motion is free and its loads are all given)"
            )
            continue
        add(L.line("=", f"F_{sub}", s.F, "N m, N"))
        add("")
        add(f"  tau_{sub} = F_{sub} . A_{sub} = {L.num(s.tau)} {kinds[i - 1][3]}")
    if ex.joint_terms:
        add("")
        add(
            "JOINT TERMS (outside the recursion, from the YAML's armature, viscous, coulomb "
            "(or coulomb_pos, coulomb_neg), offset):"
        )
        add(
            "  tau_i = F_i . A_i + armature_i qdd_i + viscous_i qd_i "
            "+ coulomb_i tanh(qd_i / coulomb_velocity_i) + offset_i"
        )
        add("  (coulomb_i: coulomb_pos_i for qd_i >= 0, coulomb_neg_i below)")
        add(
            f"  {'joint':<{jw}}"
            + "".join(
                f"{c:>{w}}"
                for c in ("F_i . A_i", "armature", "viscous", "coulomb", "offset", "tau_i")
            )
        )
        for j in range(n):
            add(
                f"  {joints[j]:<{jw}}"
                + L.cells(
                    [
                        ex.tau_rb[j],
                        ex.joint_terms["armature"][j],
                        ex.joint_terms["viscous"][j],
                        ex.joint_terms["coulomb"][j],
                        ex.joint_terms["offset"][j],
                        ex.tau[nb + j],
                    ]
                )
                + f"   {kinds[j][3]}"
            )
    if ex.contacts:
        _contacts_text(ex, L, add)
    if cu is not None:
        _coordinate_forces(ex, L, add)
        return "\n".join(out) + "\n"
    add("")
    add(
        "Result"
        + (
            " (as rnea torques writes it: the residual on the base, then the joints)"
            if m.floating
            else ""
        )
    )
    names = ([f"base_{c}" for c in WRENCH] if m.floating else []) + [
        f"tau{j + 1}" for j in range(n)
    ]
    add("  " + "".join(f"{c:>{w}}" for c in names))
    add(
        "  "
        + L.cells(ex.tau)
        + "   "
        + ", ".join((["N m"] * 3 + ["N"] * 3 if m.floating else []) + [k[3] for k in kinds])
    )
    return "\n".join(out) + "\n"


def _coordinate_inputs(cu: CoordinateTerms, L: _Layout, add):
    """The row as read, in the robot's coordinates' columns."""
    um = cu.model
    qu, _ = _coordinate_units(um)
    c = um.coordinates
    what = ["mimic joints have none"] if c.mimics else []
    if c.balls:
        what.append(
            "a ball joint its quaternion qw..qz and the child's angular velocity in the child frame"
        )
    add(
        f"Row (the coordinates of {visible(um.name)}: {c.nq} positions, {c.nv} velocities; "
        f"{', '.join(what)})"
    )
    for group, values, unit in (
        ("q", cu.q, qu),
        ("qd", cu.qd, None),
        ("qdd", cu.qdd, None),
    ):
        names = cu.columns[("q", "qd", "qdd").index(group)]
        add("  " + "".join(f"{visible(x):>{L.w}}" for x in names))
        units = unit if unit is not None else _rate_units(um, group)
        add("  " + L.cells(values) + "   " + ", ".join(units))
    add("")


def _rate_units(model: Model, group: str) -> tuple:
    """Units of the qd (``group`` "qd") or qdd columns of the coordinates."""
    from ..io.columns import user_joints

    k = 1 if group == "qd" else 2
    out = []
    for _, _, kind, j in user_joints(model):
        if kind == "ball":
            out += [("rad/s", "rad/s^2")[k - 1]] * 3
        else:
            out.append(JOINT_UNITS[model.kinds[j]][k])
    return tuple(out)


def _kernel_origins(cu: CoordinateTerms) -> dict:
    """Kernel joint (0-based) -> where its q, qd, qdd come from, in the row's columns."""
    um = cu.model
    c = um.coordinates
    qn, vn, an = cu.columns
    out = {}
    for uj in c.joints:
        if uj.kind == "scalar":
            out[uj.kernel[0]] = f"= {qn[uj.q0]}, {vn[uj.v0]}, {an[uj.v0]}"
            continue
        for r, axis in enumerate("xyz"):
            out[uj.kernel[r]] = (
                f"ball {uj.name}: R{axis} angle of its quaternion (R = Rx Ry Rz), at rest"
            )
            w = f"{vn[uj.v0 + r]}"
            out[uj.kernel[3 + r]] = (
                f"ball {uj.name}: angle 0, qd = {w}, qdd = {an[uj.v0 + r]} less the velocity "
                "product"
            )
    for mm in c.mimics:
        master = um.joint_names[c.carrier[c.vsource[mm.joint]]]
        col = qn[c.source[mm.joint]]
        sign = "-" if mm.offset < 0 else "+"
        out[mm.joint] = (
            f"mimic of {visible(master)}: q = {mm.multiplier:g} {col} {sign} "
            f"{abs(mm.offset):g}, qd and qdd times {mm.multiplier:g}"
        )
    return out


def _coordinate_forces(ex: Explanation, L: _Layout, add):
    """The coordinates' forces tau_u = P^T tau_k, each a sum of kernel torques, then the
    result as rnea torques writes it."""
    cu = ex.coordinates
    assert cu is not None  # called for a robot with mimic or ball joints only
    m = ex.model
    o = 6 if m.floating else 0
    add("")
    add(
        "COORDINATES: tau_u = P^T tau_k (qd_k = P qd_u): each independent joint's force is "
        "its kernel joints' torques, a mimic's times its multiplier added to its master's, "
        "a ball's three moments its velocity joints' (its positioning joints, at rest, carry "
        "no coordinate)"
    )
    add("  tau_k, the kernel joints' own torques (the recursion's, with the joint terms):")
    add("  " + "".join(f"{'tau_' + str(j + 1):>{L.w}}" for j in range(m.n)))
    add("  " + L.cells(ex.tau[o:]))
    for sh in cu.shares:
        add("")
        add(f"  {visible(sh.name)} ({visible(sh.joint)}):")
        first = True
        for k, a, term in sh.terms:
            label = f"{a:g} tau_{k + 1} ({visible(m.joint_names[k])})"
            add(L.line(" " if first else "+", f"  {label}", [term]))
            first = False
        add(L.line("=", f"  {visible(sh.name)}", [sh.tau], sh.unit))
    add("")
    add(
        "Result"
        + (
            " (as rnea torques writes it: the residual on the base, then the coordinates)"
            if m.floating
            else " (as rnea torques writes it: the coordinates' forces)"
        )
    )
    names = ([f"base_{c}" for c in WRENCH] if m.floating else []) + [s.name for s in cu.shares]
    add("  " + "".join(f"{visible(c):>{L.w}}" for c in names))
    add(
        "  "
        + L.cells(cu.tau)
        + "   "
        + ", ".join((["N m"] * 3 + ["N"] * 3 if m.floating else []) + [s.unit for s in cu.shares])
    )
