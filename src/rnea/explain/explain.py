"""One row of the recursion, term by term, as the seed walks it by hand.

The quantities T_{i,i-1}, V_i, Vdot_i, F_i and tau_i come from the kernel
(:func:`rnea.dynamics.newton_euler`, the numbers ``--dump-dir`` writes). The individual
terms of each equation are then evaluated from those quantities with :mod:`rnea.lie`, so
that a reader sees what each term contributes and that the terms add up to the kernel's sum:

    V_i    = Ad_{T_{i,i-1}} V_{i-1} + A_i qd_i
    Vdot_i = Ad_{T_{i,i-1}} Vdot_{i-1} + ad_{V_i} A_i qd_i + A_i qdd_i
    F_i    = Ad_{T_{i+1,i}}^T F_{i+1} + G_i Vdot_i - ad_{V_i}^T (G_i V_i)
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
JOINT_UNITS = {"revolute": ("rad", "rad/s", "rad/s^2", "N m"),
               "prismatic": ("m", "m/s", "m/s^2", "N"),
               "helical": ("rad", "rad/s", "rad/s^2", "N m")}


@dataclass(frozen=True)
class Forward:
    """Link i's forward step (i is 1-based). Vectors (6,) in {i}; T (4, 4)."""

    i: int
    T: np.ndarray          # T_{i,i-1}
    A: np.ndarray
    V_prev: np.ndarray
    Ad_V: np.ndarray       # Ad_{T_{i,i-1}} V_{i-1}
    A_qd: np.ndarray       # A_i qd_i
    V: np.ndarray
    Vdot_prev: np.ndarray
    Ad_Vdot: np.ndarray    # Ad_{T_{i,i-1}} Vdot_{i-1}
    bracket: np.ndarray    # ad_{V_i} A_i qd_i
    A_qdd: np.ndarray      # A_i qdd_i
    Vdot: np.ndarray


@dataclass(frozen=True)
class Backward:
    """Link i's backward step. Wrenches (6,) in {i}; T_next = T_{i+1,i} (4, 4)."""

    i: int
    T_next: np.ndarray
    F_next: np.ndarray     # F_{i+1} in {i+1} (F_tip for the last link)
    Ad_F: np.ndarray       # Ad_{T_{i+1,i}}^T F_{i+1}
    G_Vdot: np.ndarray     # G_i Vdot_i
    coriolis: np.ndarray   # -ad_{V_i}^T (G_i V_i)
    F: np.ndarray
    tau: float


@dataclass(frozen=True)
class Explanation:
    """The recursion for one row: inputs, forward steps (base out), backward steps (tip in)."""

    model: Model
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    ftip: np.ndarray
    vdot0: np.ndarray
    forward: tuple
    backward: tuple   # in the order computed: link n first
    tau_rb: np.ndarray   # F_i . A_i, the rigid-body torques (n,)
    joint_terms: dict    # "armature", "viscous", "coulomb" -> (n,), when the model has any
    tau: np.ndarray      # what rnea torques writes: tau_rb plus the joint terms


def explain_row(model: Model, q, qd, qdd, ftip=None) -> Explanation:
    """The terms of every equation for one row (q, qd, qdd: (n,); ftip: (6,) or None)."""
    q, qd, qdd = (np.asarray(x, dtype=np.float64).reshape(-1) for x in (q, qd, qdd))
    ftip = np.zeros(6) if ftip is None else np.asarray(ftip, dtype=np.float64).reshape(6)
    r = dynamics.newton_euler(model, q, qd, qdd, ftip)
    n = model.n
    vdot0 = model.vdot0
    forward = []
    for j in range(n):
        Ad = lie.adjoint(r.T[j])
        A = model.A[j]
        V_prev = r.V[j - 1] if j else np.zeros(6)
        Vd_prev = r.Vdot[j - 1] if j else vdot0
        forward.append(Forward(j + 1, r.T[j], A, V_prev, Ad @ V_prev, A * qd[j], r.V[j],
                               Vd_prev, Ad @ Vd_prev, lie.ad(r.V[j]) @ A * qd[j], A * qdd[j],
                               r.Vdot[j]))
    backward = []
    for j in range(n - 1, -1, -1):
        T_next = model.T_tip_n if j == n - 1 else r.T[j + 1]
        F_next = ftip if j == n - 1 else r.F[j + 1]
        G = model.G[j]
        backward.append(Backward(j + 1, np.asarray(T_next), F_next,
                                 lie.adjoint(T_next).T @ F_next, G @ r.Vdot[j],
                                 -lie.ad(r.V[j]).T @ (G @ r.V[j]), r.F[j], float(r.tau[j])))
    parts, tau = {}, r.tau
    if model.has_joint_terms:
        from ..kernel.terms import joint_torque_parts

        parts = joint_torque_parts(model, qd, qdd)
        # The same sum, in the same order, as rnea.jobs.torques.torques.
        tau = r.tau + (parts["armature"] + (parts["viscous"] + parts["coulomb"]))
    return Explanation(model, q, qd, qdd, ftip, vdot0, tuple(forward), tuple(backward), r.tau,
                       parts, tau)


# ---------------------------------------------------------------------------------------
# Inputs: a row of a trajectory table, or numbers on the command line


def parse_vector(text: str, n: int, what: str, model_name: str = "the robot") -> np.ndarray:
    """``"0.1, -0.2 0.3"`` -> array of n floats; a one-line error otherwise."""
    parts = [p for p in re.split(r"[,\s]+", text.strip()) if p]
    try:
        values = [float(p) for p in parts]
    except ValueError:
        raise RneaError(f"{what}: expected {n} numbers separated by commas, got '{text}'") from None
    if len(values) != n:
        raise RneaError(f"{what}: expected {n} numbers for {model_name} (one per joint), "
                        f"got {len(values)}")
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


def read_row(model: Model, source, row: int, columns: ColumnMap | None = None, *,
             ignore_extra: bool = False) -> Row:
    """Data row ``row`` (1-based, as in rnea's error messages) of a trajectory table."""
    from ..jobs.table import InputTable

    if row < 1:
        raise RneaError(f"--row counts data rows from 1, got {row}")
    table = InputTable(model, source, ("q", "qd", "qdd"), ("ftip",), columns=columns,
                       ignore_extra=ignore_extra)
    seen = 0
    try:
        for rows in table:
            k = row - 1 - rows.start
            n = rows["q"].shape[0]
            seen = rows.start + n
            if 0 <= k < n:
                ftip = rows["ftip"][k].copy() if rows["ftip"] is not None else None
                t = float(rows.t[k]) if rows.t is not None else None
                return Row(row, rows["q"][k].copy(), rows["qd"][k].copy(),
                           rows["qdd"][k].copy(), ftip, t, table.source, table.time_name)
    finally:
        table.close()
    raise TrajectoryError(f"--row {row} is past the end: the table has {seen} data rows",
                          table.source)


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
    out = []
    add = out.append
    add(visible(title or f"rnea explain: {m.name} ({n} joints)"))
    add("")
    add("Units: twists V = (w [rad/s], v [m/s]); accelerations Vdot = (dw [rad/s^2], "
        "dv [m/s^2]);")
    add("       wrenches F = (m [N m], f [N]); T = [R | p] with p in m. Every vector is in "
        "its link's frame {i},")
    add("       at the link's centre of mass. Each block lists the terms of one equation; "
        "its '=' line is their sum.")
    add("")
    add("Joint inputs")
    w = L.w
    add(f"  {'joint':<{jw}}{'kind':<11}{'q':>{w}}{'qd':>{w}}{'qdd':>{w}}   units")
    for j in range(n):
        u = kinds[j]
        add(f"  {joints[j]:<{jw}}{m.kinds[j]:<11}"
            f"{L.cells([ex.q[j], ex.qd[j], ex.qdd[j]])}   {u[0]}, {u[1]}, {u[2]}")
    add("")
    add(f"Base: V_0 = 0; gravity = ({', '.join(L.num(g) for g in m.gravity)}) m/s^2 in {{0}}, "
        f"entered as the base acceleration Vdot_0 = (0, -gravity)")
    add(f"Tip:  F_{_sub(n + 1)} = F_tip = ({', '.join(L.num(f) for f in ex.ftip)}) "
        f"[N m, N] in {{{n + 1}}}, the wrench the end-effector applies to the environment")
    add("")
    add("FORWARD: base to tip")
    for s in ex.forward:
        i = s.i
        sub, prev = _sub(i), _sub(i - 1)
        add("")
        add(f"Link {i} ({links[i - 1]}, joint {visible(m.joint_names[i - 1])}, "
            f"{m.kinds[i - 1]})")
        add(f"  T_{{{i},{i - 1}}} = exp(-[A_{sub}] q_{sub}) M_{{{i - 1},{i}}}^-1, "
            f"{{{i - 1}}} seen from {{{i}}}:")
        add(L.header(("R", "", "", "p [m]")))
        for r in range(3):
            add(L.line(" ", "" if r else f"T_{{{i},{i - 1}}}", s.T[r]))
        add(L.header(TWIST))
        add(L.line(" ", f"A_{sub} (joint screw)", s.A))
        add("")
        add(L.line(" ", f"Ad_{{T_{{{i},{i - 1}}}}} V_{prev}", s.Ad_V))
        add(L.line("+", f"A_{sub} qd_{sub}", s.A_qd))
        add(L.line("=", f"V_{sub}", s.V, "rad/s, m/s"))
        add("")
        add(L.line(" ", f"Ad_{{T_{{{i},{i - 1}}}}} Vdot_{prev}", s.Ad_Vdot))
        add(L.line("+", f"ad_{{V_{sub}}} A_{sub} qd_{sub}", s.bracket))
        add(L.line("+", f"A_{sub} qdd_{sub}", s.A_qdd))
        add(L.line("=", f"Vdot_{sub}", s.Vdot, "rad/s^2, m/s^2"))
    add("")
    add("BACKWARD: tip to base")
    for s in ex.backward:
        i = s.i
        sub, nxt = _sub(i), _sub(i + 1)
        add("")
        add(f"Link {i} ({links[i - 1]}, joint {visible(m.joint_names[i - 1])}, "
            f"{m.kinds[i - 1]})")
        how = ("M_{n+1}^-1 M_n, constant" if i == n else "from the forward pass")
        add(f"  T_{{{i + 1},{i}}} ({how}), {{{i}}} seen from {{{i + 1}}}:")
        add(L.header(("R", "", "", "p [m]")))
        for r in range(3):
            add(L.line(" ", "" if r else f"T_{{{i + 1},{i}}}", s.T_next[r]))
        add(L.header(WRENCH))
        add(L.line(" ", f"F_{nxt}" + (" = F_tip" if i == n else ""), s.F_next,
                   f"in {{{i + 1}}}"))
        add("")
        add(L.line(" ", f"Ad_{{T_{{{i + 1},{i}}}}}^T F_{nxt}", s.Ad_F))
        add(L.line("+", f"G_{sub} Vdot_{sub}", s.G_Vdot))
        add(L.line("+", f"-ad_{{V_{sub}}}^T (G_{sub} V_{sub})", s.coriolis))
        add(L.line("=", f"F_{sub}", s.F, "N m, N"))
        add("")
        add(f"  tau_{sub} = F_{sub} . A_{sub} = {L.num(s.tau)} {kinds[i - 1][3]}")
    if ex.joint_terms:
        add("")
        add("JOINT TERMS (outside the recursion, from the YAML's armature, viscous, coulomb):")
        add("  tau_i = F_i . A_i + armature_i qdd_i + viscous_i qd_i "
            "+ coulomb_i tanh(qd_i / coulomb_velocity_i)")
        add(f"  {'joint':<{jw}}" + "".join(f"{c:>{w}}" for c in
                                          ("F_i . A_i", "armature", "viscous", "coulomb",
                                           "tau_i")))
        for j in range(n):
            add(f"  {joints[j]:<{jw}}" + L.cells(
                [ex.tau_rb[j], ex.joint_terms["armature"][j], ex.joint_terms["viscous"][j],
                 ex.joint_terms["coulomb"][j], ex.tau[j]]) + f"   {kinds[j][3]}")
    add("")
    add("Result")
    add("  " + "".join(f"{f'tau{j + 1}':>{w}}" for j in range(n)))
    add("  " + L.cells(ex.tau) + "   " + ", ".join(k[3] for k in kinds))
    return "\n".join(out) + "\n"
