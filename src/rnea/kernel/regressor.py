"""The joint-torque regressor: tau = Y(q, qd, qdd) pi, linear in the inertial parameters.

Parameters. Ten per link j, in Pinocchio's order, in link j's own frame {j} (our {j} is at
the centre of mass in the Modern Robotics formulation, but nothing here assumes it):

    m, mcx, mcy, mcz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz

m the mass (kg), m c the first moment (kg m; c the centre of mass in {j}) and I the
rotational inertia about the ORIGIN of {j}, in {j}'s axes (kg m^2). They are read from
the spatial inertia G_j (rotational block first) as

    m = trace(G_j[3:, 3:]) / 3,   [m c] = skew part of G_j[:3, 3:],   I = G_j[:3, :3]

which is exact for every rigid body's G in any frame, G = [[I, [m c]], [[m c]^T, m 1]]
(a frame at the centre of mass has m c = 0). A general symmetric 6x6 G that has no such
form (the model accepts any PSD G, with a warning) is projected onto it: Y pi then gives
the torques of that projection, not of G.

Optionally (``friction``) joint terms per joint i after the 10 n inertial ones, joint by
joint, each joint's in the order of :data:`FRICTION_TERMS`, with the columns

    armature      qdd_i
    viscous       qd_i
    coulomb       tanh(qd_i / v_i)                 (symmetric: one magnitude both ways)
    coulomb_pos   tanh(qd_i / v_i) for qd_i >= 0, else 0
    coulomb_neg   tanh(qd_i / v_i) for qd_i < 0, else 0
    offset        1

(v_i = coulomb_velocity_i fixed, the model's: the Coulomb terms are linear in their
magnitudes because the smoothing velocity is not identified). ``friction=True`` is
armature, viscous, coulomb on every joint; otherwise a collection of those names (every
joint), a mapping {joint name: names} ("*" for the joints not named), or a selection
text (:func:`parse_friction`, the CLI's ``--friction``). The terms left out are held at the
model's values:
:func:`known_joint_torques` is their torque, so that for every selection

    inverse_dynamics = Y @ parameters(model, friction) + known_joint_torques(model, ...)

Each link's wrench F_j = G_j Vdot_j - ad_{V_j}^T G_j V_j is linear in its ten parameters,
F_j = (K(Vdot_j) - ad_{V_j}^T K(V_j)) pi_j with G V = K(V) pi; tau_i is the projection on
A_i of the wrenches of the links in the subtree of i, carried to {i} by Ad^T (the
recursion's backward pass, one link's columns at a time). V_j and Vdot_j come from the
kernel's forward pass (gravity as the base acceleration), vectorised over rows.

The tip wrench F_tip does not enter Y: tau = Y pi + tau_0 with tau_0 = J^T F_tip (the
tip's share, which depends on no parameter); ``offset=True`` returns it.

Another frame (Pinocchio's joint frames): with T = T_{a,j} the pose of {j} in a frame
{a} (rotation R, position p), the parameters in {a} (I about {a}'s origin) are

    m' = m,   h' = R h + m p,   I' = R I R^T - m [p]^2 - [p][R h] - [R h][p]     (h = m c)

(:func:`transform_parameters`); ``parameters(model, frames=F)`` applies it with
T_{a,j} = F_j^-1 M_j, F_j the home pose of frame {a} of link j in {0} (Pinocchio's
``data.oMi[j]`` at the neutral configuration gives ``model.inertias[j].toDynamicParameters()``).
"""

from __future__ import annotations

import numpy as np

from ..errors import RneaError
from ..model import Model
from . import spatial

#: The ten inertial parameters of a link, in Pinocchio's order.
INERTIAL_NAMES = ("m", "mcx", "mcy", "mcz", "Ixx", "Ixy", "Iyy", "Ixz", "Iyz", "Izz")
#: The joint terms of ``friction=True``, per joint, in the order of their columns.
JOINT_TERM_NAMES = ("armature", "viscous", "coulomb")
#: Every joint term a regressor may hold, per joint, in the order of their columns.
FRICTION_TERMS = ("armature", "viscous", "coulomb", "coulomb_pos", "coulomb_neg", "offset")
# (row, column) of I's entries in INERTIAL_NAMES[4:].
_I_INDEX = ((0, 0), (0, 1), (1, 1), (0, 2), (1, 2), (2, 2))


def _reduced():
    """:mod:`rnea.kernel.reduced`: the regressor of mimic and ball joints' coordinates."""
    from .dynamics import reduced

    return reduced


def _term_list(items, where: str) -> frozenset:
    import difflib

    terms = set()
    for item in items:
        t = str(item).strip()
        if t not in FRICTION_TERMS:
            close = difflib.get_close_matches(t, FRICTION_TERMS, n=1, cutoff=0.5)
            hint = f" (did you mean {close[0]}?)" if close else ""
            raise RneaError(
                f"unknown friction term {t!r}{where}{hint}: the terms are "
                f"{', '.join(FRICTION_TERMS)}"
            )
        terms.add(t)
    if "coulomb" in terms and terms & {"coulomb_pos", "coulomb_neg"}:
        raise RneaError(
            f"coulomb (one magnitude both ways) with coulomb_pos/coulomb_neg{where}:"
            " their columns add up to coulomb's; give one or the other"
        )
    return frozenset(terms)


def parse_friction(text: str) -> dict:
    """The joint terms of a selection text (the CLI's ``--friction TEXT``) as a mapping
    {joint: frozenset of terms}, "*" for every joint not named. ``TEXT`` is groups
    separated by ";", each
    ``TERMS[@JOINTS]``, both comma lists: ``viscous,coulomb,offset`` (every joint),
    ``viscous;coulomb_pos,coulomb_neg,viscous@arm_1_joint,arm_2_joint`` (viscous on every
    joint, asymmetric Coulomb too on two). A joint is a joint name or a 1-based number. The
    empty text is ``friction=True``'s set."""
    text = str(text).strip()
    if not text:
        return {"*": frozenset(JOINT_TERM_NAMES)}
    out: dict = {}
    for group in text.split(";"):
        terms, at, joints = group.partition("@")
        names = [t for t in terms.split(",") if t.strip()]
        if not names:
            raise RneaError(
                f"`friction` {text!r}: a group without terms ({group.strip()!r})",
                params=("friction",),
            )
        where = f" in `friction` {text!r}"
        try:
            selected = _term_list(names, where)
        except RneaError as exc:
            raise exc.naming("friction") from None
        targets = [j.strip() for j in joints.split(",") if j.strip()] if at else ["*"]
        if at and not targets:
            raise RneaError(f"`friction` {text!r}: no joint after '@'", params=("friction",))
        for j in targets:
            if j in out:
                raise RneaError(
                    f"`friction` {text!r}: {'every joint' if j == '*' else repr(j)} is given twice",
                    params=("friction",),
                )
            out[j] = selected
    return out


def friction_terms(model: Model, friction=False) -> tuple:
    """The joint terms of each joint (n tuples of names, in the order of
    :data:`FRICTION_TERMS`) for a ``friction`` selection: False or None (none), True
    (armature, viscous, coulomb), a collection of term names (every joint), a mapping
    {joint name or 1-based number: names} ("*": the joints not named) or the text of
    a selection text (:func:`parse_friction`).

    Args:
        model: The robot.
        friction: The selection (see above).

    Returns:
        n tuples of term names, one per joint.

    Raises:
        RneaError: An unknown term or joint, or coulomb with coulomb_pos/coulomb_neg on
            one joint.
    """
    from ..model.transmission import joint_index

    n = model.n
    if friction is None or friction is False:
        return ((),) * n
    if friction is True:
        return (JOINT_TERM_NAMES,) * n
    if isinstance(friction, str):
        friction = parse_friction(friction)
    if not isinstance(friction, dict):
        friction = {"*": friction}
    default = _term_list(friction.get("*", ()), "")
    per = [default] * n
    for key, names in friction.items():
        if key == "*":
            continue
        i = joint_index(model, key, n, "friction terms")
        per[i] = _term_list(names, f" for joint {model.joint_names[i]}")
    return tuple(tuple(t for t in FRICTION_TERMS if t in s) for s in per)


def _friction_columns(model: Model, friction) -> list[tuple[int, str]]:
    """(joint, term) of each friction column, in order."""
    return [(i, t) for i, terms in enumerate(friction_terms(model, friction)) for t in terms]


def parameter_names(model: Model, friction=False) -> list[str]:
    """The names of pi's entries: ``{j}_{p}`` (link j 1-based, ``3_mcx``), the 10 n inertial
    ones link by link (a floating base's first, as link 0: ``0_m``), then with ``friction``
    the joint terms ``{i}_{term}`` joint by joint (``friction=True``: ``{i}_armature``,
    ``{i}_viscous``, ``{i}_coulomb``; see :func:`friction_terms`).

    Args:
        model: The robot.
        friction: The joint terms (see :func:`friction_terms`).

    Returns:
        One name per entry of :func:`parameters` (model, friction).
    """
    if not model.coordinates.trivial:
        return _reduced().parameter_names(model, friction)
    first = 0 if model.floating else 1
    names = [f"{j}_{p}" for j in range(first, model.n + 1) for p in INERTIAL_NAMES]
    names += [f"{i + 1}_{t}" for i, t in _friction_columns(model, friction)]
    return names


def regressor_names(model: Model, friction=False) -> list[str]:
    """The columns of the flattened regressor, row-major: ``Y{i}_{j}_{p}`` for joint i's
    torque and parameter ``{j}_{p}`` of :func:`parameter_names` (``Y2_3_mcx``,
    ``Y2_2_armature``); a floating base's rows first, ``Ybase_mx_{j}_{p}`` ..
    ``Ybase_fz_{j}_{p}`` (the residual wrench's components, as ``rnea torques`` names them).

    Args:
        model: The robot.
        friction: The joint terms (see :func:`friction_terms`).

    Returns:
        nv times len(:func:`parameter_names`) names.
    """
    names = parameter_names(model, friction)
    joints = (
        [str(i + 1) for i in range(model.n)]
        if model.coordinates.trivial
        else _reduced().row_names(model)
    )
    rows = (
        [f"base_{c}" for c in ("mx", "my", "mz", "fx", "fy", "fz")] if model.floating else []
    ) + joints
    return [f"Y{i}_{p}" for i in rows for p in names]


def inertial_parameters(G) -> np.ndarray:
    """The ten parameters of a spatial inertia in its own frame (see the module docstring;
    the rigid-body projection of a general G).

    Args:
        G: A spatial inertia (6, 6), rotational block first.

    Returns:
        pi (10,): m, mcx, mcy, mcz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz (kg, kg m, kg m^2).
    """
    G = np.asarray(G, dtype=np.float64)
    d = np.diag(G[3:, 3:])
    # A rigid body's three are one mass: taken as it is (their mean could be off a bit).
    m = float(d[0]) if d[0] == d[1] == d[2] else float(d.sum() / 3.0)
    S = 0.5 * (G[:3, 3:] - G[:3, 3:].T)
    I = 0.5 * (G[:3, :3] + G[:3, :3].T)
    return np.array([m, S[2, 1], S[0, 2], S[1, 0]] + [I[r, c] for r, c in _I_INDEX])


def rotational_inertia(pi) -> np.ndarray:
    """I (3, 3) from the last six of ten parameters."""
    I = np.empty((3, 3))
    for k, (r, c) in enumerate(_I_INDEX):
        I[r, c] = I[c, r] = pi[4 + k]
    return I


def spatial_inertia(pi) -> np.ndarray:
    """G = [[I, [h]], [[h]^T, m 1]] from ten parameters, h = (mcx, mcy, mcz).

    Args:
        pi: The ten parameters (10,), in the order of :func:`inertial_parameters`.

    Returns:
        G (6, 6), rotational block first.
    """
    pi = np.asarray(pi, dtype=np.float64)
    G = np.zeros((6, 6))
    G[:3, :3] = rotational_inertia(pi)
    G[:3, 3:] = spatial.skew(pi[1:4])
    G[3:, :3] = G[:3, 3:].T
    G[3:, 3:] = pi[0] * np.eye(3)
    return G


def transform_parameters(pi, T) -> np.ndarray:
    """The ten parameters of a body in frame {a} from those in {b}, T = T_ab ({b} in {a}):
    ``m' = m``, ``h' = R h + m p``, ``I' = R I R^T - m [p]^2 - [p][R h] - [R h][p]``.

    Args:
        pi: The ten parameters (10,) in {b}.
        T: T_ab (4, 4), the pose of {b} in {a} (m).

    Returns:
        The ten parameters (10,) in {a}.
    """
    pi = np.asarray(pi, dtype=np.float64)
    T = np.asarray(T, dtype=np.float64)
    R, p = T[:3, :3], T[:3, 3]
    m, h = pi[0], R @ pi[1:4]
    P, H = spatial.skew(p), spatial.skew(h)
    I = R @ rotational_inertia(pi) @ R.T - m * P @ P - P @ H - H @ P
    hp = h + m * p
    return np.array([m, *hp] + [I[r, c] for r, c in _I_INDEX])


def pseudo_inertia(pi) -> np.ndarray:
    """The 4x4 pseudo-inertia [[tr(I)/2 1 - I, h], [h^T, m]] of ten parameters (I about the
    frame's origin): positive definite exactly when the parameters are those of a physical
    body (a positive mass density; Wensing, Kim and Slotine 2017).

    Args:
        pi: The ten parameters (10,).

    Returns:
        J (4, 4), kg m^2 in its top-left block, kg m and kg on its border.
    """
    pi = np.asarray(pi, dtype=np.float64)
    I = rotational_inertia(pi)
    J = np.empty((4, 4))
    J[:3, :3] = 0.5 * np.trace(I) * np.eye(3) - I
    J[:3, 3] = J[3, :3] = pi[1:4]
    J[3, 3] = pi[0]
    return J


def _joint_term_value(model: Model, i: int, term: str) -> float:
    if term == "coulomb":  # exact on a symmetric joint; else the mean of the two
        return 0.5 * (model.coulomb_pos[i] + model.coulomb_neg[i])
    return float(getattr(model, term)[i])


def parameters(model: Model, friction=False, frames=None) -> np.ndarray:
    """pi (10 n,), or (10 n + k,) with ``friction``'s k joint terms: the model's
    parameters in the order of :func:`parameter_names`, each link's in {j} (units kg,
    kg m, kg m^2; armature kg m^2 or kg, viscous N m s/rad or N s/m, the Coulomb
    magnitudes and the offset N m or N). ``coulomb`` of a joint with coulomb_pos !=
    coulomb_neg is their mean (:func:`known_joint_torques` holds the rest). A floating base:
    its ten, in {b}, first (10 (n + 1) inertial parameters).

    ``frames`` (n, 4, 4): home poses in {0} of other frames, one per link; the inertial
    parameters are then expressed in those (:func:`transform_parameters` with
    T = frames[j]^-1 M_j), e.g. Pinocchio's joint frames ``data.oMi[j + 1]`` at q = 0.

    Args:
        model: The robot.
        friction: The joint terms to append (see :func:`friction_terms`).
        frames: Home poses (n, 4, 4) in {0} of the frames to express each link's
            parameters in; default the link frames {j}.

    Returns:
        pi (10 n + k,) float64, in the order of :func:`parameter_names`.

    Raises:
        RneaError: An unknown friction term or joint, or frames of the wrong shape.
    """
    if not model.coordinates.trivial:
        return _reduced().parameters(model, friction, frames)
    out = [inertial_parameters(model.base_G)] if model.floating else []
    if frames is not None:
        frames = np.asarray(frames, dtype=np.float64)
        if frames.shape != (model.n, 4, 4):
            raise RneaError(f"frames must have shape ({model.n}, 4, 4), got {frames.shape}")
    for j in range(model.n):
        pi = inertial_parameters(model.G[j])
        if frames is not None:
            F = frames[j]
            Finv = np.eye(4)
            Finv[:3, :3] = F[:3, :3].T
            Finv[:3, 3] = -F[:3, :3].T @ F[:3, 3]
            pi = transform_parameters(pi, Finv @ model.M[j])
        out.append(pi)
    out.append(
        np.array(
            [_joint_term_value(model, i, t) for i, t in _friction_columns(model, friction)],
            dtype=np.float64,
        )
    )
    return np.concatenate(out)


def known_joint_torques(model: Model, qd, qdd, friction=False) -> np.ndarray:
    """The torque (N, n) or (n,) of the joint terms that ``friction`` leaves out of the
    regressor, at the model's values: what a fit of Y pi to measured torques subtracts
    first. Zero on joints whose terms are all selected; the model's whole armature qdd +
    friction without ``friction``. With it, inverse_dynamics = Y @ parameters(model,
    friction) + known_joint_torques(model, qd, qdd, friction) (plus tau_0 with a tip
    wrench); a selected symmetric ``coulomb`` on an asymmetric joint leaves its
    asymmetry (coulomb_pos - mean, coulomb_neg - mean) here.

    Args:
        model: The robot.
        qd: Joint velocities (N, n) or (n,) (rad/s or m/s).
        qdd: Joint accelerations, like qd (rad/s^2 or m/s^2).
        friction: The joint terms in the regressor (see :func:`friction_terms`).

    Returns:
        The torques (N, n) or (n,) (N m or N).
    """
    if not model.coordinates.trivial:
        return _reduced().known_joint_torques(model, qd, qdd, friction)
    from .reference import joint_friction

    qd = np.asarray(qd, dtype=np.float64)
    qdd = np.asarray(qdd, dtype=np.float64)
    sel = friction_terms(model, friction)
    has = {t: np.array([t in s for s in sel]) for t in FRICTION_TERMS}
    keep = {t: ~has[t] for t in ("armature", "viscous", "offset")}
    mean = 0.5 * (model.coulomb_pos + model.coulomb_neg)
    pos = np.where(
        has["coulomb"],
        model.coulomb_pos - mean,
        np.where(has["coulomb_pos"], 0.0, model.coulomb_pos),
    )
    neg = np.where(
        has["coulomb"],
        model.coulomb_neg - mean,
        np.where(has["coulomb_neg"], 0.0, model.coulomb_neg),
    )
    return np.where(keep["armature"], model.armature, 0.0) * qdd + joint_friction(
        np.where(keep["viscous"], model.viscous, 0.0),
        pos,
        neg,
        np.where(keep["offset"], model.offset, 0.0),
        model.coulomb_velocity,
        qd,
    )


def _momentum_matrix(V) -> np.ndarray:
    """K(V) (N, 6, 10) with G V = K(V) pi for rows of twists V (N, 6)."""
    w, v = V[:, :3], V[:, 3:]
    K = np.zeros((V.shape[0], 6, 10))
    K[:, 3:, 0] = v  # m v
    K[:, :3, 1:4] = -spatial.skew(v)  # h x v
    K[:, 3:, 1:4] = spatial.skew(w)  # w x h
    for k, (r, c) in enumerate(_I_INDEX):  # I w
        K[:, r, 4 + k] = w[:, c]
        if r != c:
            K[:, c, 4 + k] = w[:, r]
    return K


def _link_wrench_matrix(V, Vd) -> np.ndarray:
    """(N, 6, 10): F = G Vdot - ad_V^T G V as a matrix times pi."""
    return _momentum_matrix(Vd) - np.swapaxes(spatial.ad_matrix(V), 1, 2) @ _momentum_matrix(V)


def _bodies(model, r, parent, fb, Y):
    """The rigid bodies' columns of Y from the recursion's quantities ``r`` (a
    :class:`rnea.NewtonEuler`), in numpy over rows (the reference of the compiled core's
    ``regressor``)."""
    A = model.A
    N = r.T.shape[0]
    # Ad_{T_{i,lambda(i)}}^T per slot: a wrench's columns from {i} into its parent's frame.
    AdT = np.swapaxes(spatial.adjoint_matrix(r.T[:, :, :3, :].reshape(N, -1, 12)), 2, 3)
    off = 6 * fb
    for k in range(len(parent)):
        X = _link_wrench_matrix(r.V[:, k], r.Vdot[:, k])
        i = k
        while True:
            if i < fb:
                Y[:, :6, 10 * k : 10 * k + 10] = X  # the base's whole wrench, in {b}
            else:
                Y[:, off + i - fb, 10 * k : 10 * k + 10] = np.einsum("k,nkp->np", A[i - fb], X)
            if parent[i] < 0:
                break
            X = AdT[:, i] @ X
            i = parent[i]


def regressor(
    model: Model,
    q,
    qd,
    qdd,
    ftip=None,
    *,
    friction=False,
    gravity=True,
    offset: bool = False,
    base=None,
    threads: int | None = None,
    compiled: bool | None = None,
):
    """Y (N, n, 10 n), or (N, n, 10 n + k) with ``friction``'s k joint terms (13 n with
    ``friction=True``; see :func:`friction_terms`), such that the torques of
    :func:`rnea.inverse_dynamics` are ``Y @ parameters(model, friction)`` +
    :func:`known_joint_torques` (+ tau_0 with a tip wrench); one row (n,) of q gives
    (n, 10 n).

    Without ``friction``, the model's joint terms are not in Y (its torque is the rigid-body
    one). ``gravity`` as for :func:`rnea.inverse_dynamics` (True, False or a 3-vector).

    ``ftip`` (6,) or (N, 6) does not change Y; it gives tau_0 = J^T F_tip, the part of tau
    that depends on no parameter, returned with ``offset=True`` as (Y, tau_0 (N, n)); a tip
    wrench without ``offset=True`` is an error (it would be dropped).

    A floating base: ``base`` as for :func:`rnea.inverse_dynamics` (pose, body twist and
    its derivative); Y is (N, 6 + n, 10 (n + 1) [+ 3 n]): the rows those of tau, the
    residual wrench (m, f) on {b} in {b} first, and the columns the base's ten parameters
    (in {b}, named ``0_m`` .. ``0_Izz``) before the links'.

    ``threads`` as for :func:`rnea.inverse_dynamics`; ``compiled=False`` computes Y in numpy
    over rows from the Python reference kernel (the same numbers to round-off).

    Args:
        model: The robot.
        q: Joint positions (N, n) or (n,) (rad or m).
        qd: Joint velocities, like q (rad/s or m/s).
        qdd: Joint accelerations, like q (rad/s^2 or m/s^2).
        ftip: A tip wrench in {n+1}, (6,) or (N, 6); needs ``offset=True``.
        friction: The joint terms in Y (see :func:`friction_terms`); False for none.
        gravity: True for the model's, False for none, or a 3-vector in {0} (m/s^2).
        offset: Also return tau_0 = J^T F_tip.
        base: A floating base's motion (a :class:`rnea.BaseState`).
        threads: Threads for the compiled core.
        compiled: False computes Y in numpy.

    Returns:
        Y (N, nv, p), or (Y, tau_0) with ``offset``; p the length of
        :func:`parameters` (model, friction).

    Raises:
        RneaError: Wrong inputs, an unknown friction term, or a tip wrench without
            ``offset=True``.
    """
    from . import core, dynamics, terms

    if ftip is not None and not offset:
        raise RneaError(
            "ftip enters only tau_0 = J^T F_tip, not Y: pass offset=True to get (Y, tau_0)"
        )
    if not model.coordinates.trivial:
        return _reduced().regressor(
            model, q, qd, qdd, ftip, friction=friction, gravity=gravity, offset=offset,
            base=base, threads=threads, compiled=compiled,
        )  # fmt: skip
    single, q, qd, qdd, zero_tip, vdot0 = dynamics.prepare(model, q, qd, qdd, None, gravity)
    N, n = q.shape
    # Slots of the recursion: the links, after the base (slot 0) on a floating model.
    fb = 1 if model.floating else 0
    slots = n + fb
    parent = [-1] * fb + [int(x) + fb for x in model.parent]
    off = 6 if fb else 0  # the rows of the base's wrench come first
    columns = _friction_columns(model, friction)
    p = 10 * slots + len(columns)
    Y = np.zeros((N, off + n, p))
    if N and dynamics.use_compiled(compiled):
        b = dynamics.checked_base(model, base, N, vdot0)
        _, T, V, Vd, _ = dynamics.run(
            model, q, qd, qdd, zero_tip, vdot0, True, None, threads, None, b
        )
        core.regressor(model, T, V, Vd, Y, dynamics.worker_count(threads))
    elif N:
        _bodies(
            model,
            dynamics.newton_euler(
                model, q, qd, qdd, gravity=gravity, threads=threads, base=base, compiled=False
            ),
            parent,
            fb,
            Y,
        )
    for c, (i, term) in enumerate(columns, start=10 * slots):
        Y[:, off + i, c] = _friction_column(model, i, term, qd[:, i], qdd[:, i])
    if offset:
        if ftip is None:
            tau0 = np.zeros((N, off + n))
        elif model.floating:
            z = np.zeros_like(q)
            state = dynamics.base_state(base)
            still = dynamics.BaseState(state.pose, None, None)
            tau0 = dynamics.inverse_dynamics(
                model, q, z, z, ftip, base=still, gravity=False, threads=threads
            ).reshape(N, off + n)
        else:
            tau0 = np.asarray(terms.tip_torques(model, q, ftip, threads=threads)).reshape(N, n)
        return (Y[0], tau0[0]) if single else (Y, tau0)
    return Y[0] if single else Y


def _friction_column(model: Model, i: int, term: str, qd, qdd):
    """Joint i's column of ``term`` (N,) for its qd, qdd (N,)."""
    if term == "armature":
        return qdd
    if term == "viscous":
        return qd
    if term == "offset":
        return 1.0
    s = np.tanh(qd / model.coulomb_velocity[i])
    if term == "coulomb_pos":
        return np.where(qd >= 0.0, s, 0.0)
    if term == "coulomb_neg":
        return np.where(qd >= 0.0, 0.0, s)
    return s


__all__ = [
    "FRICTION_TERMS",
    "INERTIAL_NAMES",
    "JOINT_TERM_NAMES",
    "friction_terms",
    "inertial_parameters",
    "known_joint_torques",
    "parameter_names",
    "parameters",
    "parse_friction",
    "pseudo_inertia",
    "regressor",
    "regressor_names",
    "spatial_inertia",
    "transform_parameters",
]
