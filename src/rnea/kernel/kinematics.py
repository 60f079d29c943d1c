"""Kinematics of frames: poses, Jacobians, twists and accelerations of any link or named
frame, the centre of mass, the centroidal momentum and its matrix.

A frame is named by a link's name, a :class:`rnea.Frame`'s name (``Model.frames``: a pose
fixed to a link, such as a URDF link merged by a fixed joint) or the base (``base`` or the
base link's name: {0} of a fixed base, {b} of a floating one). Poses are in {0} (the world
{s} of a floating base).

Twists are (w, v), angular first, in one of three references (``reference=``), as
Pinocchio's ``ReferenceFrame``:

    "local"    the frame's body twist, in the frame f (Pinocchio LOCAL)
    "world"    the spatial twist in {0}: w, and v the velocity of the point of the body at
               {0}'s origin (Pinocchio WORLD)
    "aligned"  w and the velocity of f's origin, both in {0}'s axes (LOCAL_WORLD_ALIGNED)

A frame's acceleration is the time derivative of its body twist (Pinocchio's spatial
acceleration, ``getFrameAcceleration``): in "local" d/dt V_f; in "world" Ad_{T_0f} of it
(the derivative of the spatial twist); in "aligned" its two halves rotated into {0}. It is
not the classical acceleration of f's origin (that is dv + w x v of the local one).

Jacobians: V = J qd, (6, nv) per frame and row, in the same three references. On a floating
base nv = 6 + n, the base's body twist (w_b, v_b) in {b} first, as the rest of rnea orders
it; ``base=`` gives the base's motion per row as :func:`rnea.inverse_dynamics` takes it
(:class:`rnea.BaseState`: the pose for every function, the twist for velocities, its
derivative for accelerations).

The centroidal quantities are moment first, as rnea's wrenches: h_G = (k_G, l), the angular
momentum about the centre of mass c (kg m^2/s, in {0}'s axes) and the linear momentum
(kg m/s, in {0}); the centroidal momentum matrix A_G (6, nv) gives h_G = A_G qd (Pinocchio's
``ccrba`` Ag and ``computeCentroidalMomentum`` hg hold the same numbers linear first).

The compiled core computes everything in one pass per block of rows (its kinematics
entry: the poses down the tree, the recursion's twists and accelerations without gravity,
the joint screws in {0} as the Jacobians' columns, each result written in its final
layout); ``compiled=False`` computes the same equations here in numpy, vectorised over the
rows, around the reference recursion (:mod:`rnea.kernel.reference`): the reference the
core is checked against. Shapes: q, qd, qdd (N, n), or (n,) for one row
(results then drop the row axis); ``frames`` a list of k names (a single name: the frame
axis is dropped). For a model whose user coordinates differ from its kernel joints
(``model.coordinates`` not trivial: mimic or ball joints) q, qd, qdd are the user's rows
and Jacobians have the user's velocity columns (J P); ``kernel=True`` takes and gives the
kernel's n joints instead.
"""

from __future__ import annotations

import difflib
import weakref
from typing import NamedTuple

import numpy as np

from ..errors import RneaError
from ..model import Model
from ..model.lie import matrix_quaternions
from . import core, dynamics, spatial

#: The values of ``reference=``.
REFERENCES = ("local", "world", "aligned")

_IDENTITY = np.array([1.0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0])


class CenterOfMass(NamedTuple):
    """The centre of mass of the whole robot (the floating base included): c (N, 3) in {0}
    (m), and cdot (N, 3) its velocity in {0} (m/s), None when no qd was given."""

    c: np.ndarray
    cdot: np.ndarray | None


class _Frame(NamedTuple):
    slot: int  # 0 the base, i = j + 1 for kernel joint j
    M: np.ndarray | None  # (12,) the frame in {slot}, None: the slot's own frame


def _soa(parts) -> np.ndarray:
    """The components ``parts`` (each (...,) or a scalar) as one array (..., k) whose
    components each lie contiguous in memory (a view of (k, ...)): the passes below read
    one component of many rows at a time, which this layout makes fast."""
    shape = np.broadcast_shapes(*(np.shape(x) for x in parts))
    out = np.empty((len(parts), *shape))
    for k, x in enumerate(parts):
        out[k] = x
    return np.moveaxis(out, 0, -1)


def _inverse(T):
    """T^-1 (..., 12) of T (..., 12): [R^T | -R^T p]."""
    Rt = [T[..., 4 * (k % 3) + k // 3] for k in range(9)]  # R^T row-major
    p = [T[..., 3], T[..., 7], T[..., 11]]
    out = []
    for r in range(3):
        row = Rt[3 * r : 3 * r + 3]
        out += [*row, -(row[0] * p[0] + row[1] * p[1] + row[2] * p[2])]
    return _soa(out)


def _compose(Ta, Tb):
    """Ta Tb (..., 12), as :func:`rnea.kernel.spatial.compose`, in the layout of :func:`_soa`."""
    out = []
    for r in range(3):
        a = [Ta[..., 4 * r + k] for k in range(4)]
        for c in range(4):
            x = a[0] * Tb[..., c] + a[1] * Tb[..., 4 + c] + a[2] * Tb[..., 8 + c]
            out.append(x + a[3] if c == 3 else x)
    return _soa(out)


def _compose_inverse(Ta, Tb):
    """Ta Tb^-1 (..., 12) = [Ra Rb^T | pa - Ra Rb^T pb], in the layout of :func:`_soa`."""
    R = []
    for r in range(3):
        a = [Ta[..., 4 * r + k] for k in range(3)]
        R.append([a[0] * Tb[..., 4 * c] + a[1] * Tb[..., 4 * c + 1] + a[2] * Tb[..., 4 * c + 2]
                  for c in range(3)])  # fmt: skip
    pb = [Tb[..., 3], Tb[..., 7], Tb[..., 11]]
    out = []
    for r in range(3):
        out += [*R[r], Ta[..., 4 * r + 3] - (R[r][0] * pb[0] + R[r][1] * pb[1] + R[r][2] * pb[2])]
    return _soa(out)


def _as12(M) -> np.ndarray:
    return np.ascontiguousarray(np.asarray(M, dtype=np.float64)[:3, :4].reshape(12))


def _virtual(model: Model) -> np.ndarray:
    """(n,) bool: the massless links a ball, universal or planar joint expands into."""
    virtual = getattr(model, "virtual", None)
    return np.zeros(model.n, dtype=bool) if virtual is None else virtual


def frame_names(model: Model) -> list:
    """Every name a frame may be given by: the links, the named frames, the base."""
    virtual = _virtual(model)
    links = [name for i, name in enumerate(model.link_names) if not virtual[i]]
    names = [*links, *(f.name for f in model.frames), "base"]
    if model.base_name not in names:
        names.append(model.base_name)
    return names


def resolve_frames(model: Model, frames) -> list:
    """The (slot, M) of each name (a link, a named frame, the base), or a one-line error
    naming the unknown one with the closest name (or, for a virtual link of a ball,
    universal or planar joint, the joint's own link)."""
    out = []
    links = {name: i for i, name in enumerate(model.link_names)}
    named = {f.name: f for f in model.frames}
    virtual = _virtual(model)
    for name in frames:
        if not isinstance(name, str):
            raise RneaError(f"frames: expected names (links or frames), got {name!r}")
        if name in links and virtual[links[name]]:
            # The links a ball, universal or planar joint adds before its own: their
            # twists are parts of the joint's motion, not a body's.
            body = next(model.link_names[i] for i in range(links[name], model.n) if not virtual[i])
            raise RneaError(
                f"frame '{name}' is a virtual link of a joint of {model.name}, not a body: "
                f"name the joint's link '{body}' (or a frame on it)"
            )
        if name in links:
            out.append(_Frame(links[name] + 1, None))
        elif name in named:
            f = named[name]
            out.append(_Frame(f.parent + 1, _as12(f.M)))
        elif name in ("base", model.base_name):
            out.append(_Frame(0, None))
        else:
            close = difflib.get_close_matches(name, frame_names(model), n=1, cutoff=0.5)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise RneaError(
                f"frame '{name}' is not a link, a frame or the base of {model.name}{hint}"
            )
    return out


def _reference(reference: str) -> str:
    if reference not in REFERENCES:
        raise RneaError(f"reference must be one of {', '.join(REFERENCES)}, got {reference!r}")
    return reference


def _user_rows(model, q, qd, qdd, kernel, zeros=True):
    """(single, q, qd, qdd, coordinates or None): rows (N, n) of the kernel joints (qd, qdd
    zeros where None, or None without ``zeros``), and the model's non-trivial Coordinates
    the rows were mapped by."""
    single = np.ndim(q) == 1
    coords = getattr(model, "coordinates", None)
    if kernel or coords is None or coords.trivial:
        coords = None
        q = dynamics.checked_rows(model, "q", q, None)
    else:
        q2 = dynamics.real_array("q", q)
        q2 = q2[None] if q2.ndim == 1 else q2
        N = q2.shape[0]

        def user(name, x, width):
            if x is None:
                return None
            a = dynamics.real_array(name, x)
            a = a[None] if a.ndim == 1 else a
            if a.ndim != 2 or a.shape != (N, width):
                raise RneaError(
                    f"{name} must have shape (N, {width}) or ({width},) for {model.name}, "
                    f"got {np.shape(x)}"
                )
            return a

        q2 = user("q", q, coords.nq)
        q, qd, qdd = coords.kernel_rows(q2, user("qd", qd, coords.nv), user("qdd", qdd, coords.nv))
        q = np.ascontiguousarray(q)
    N = q.shape[0]
    zero = np.zeros((N, model.n)) if zeros else None
    qd = zero if qd is None else dynamics.checked_rows(model, "qd", qd, N)
    qdd = zero if qdd is None else dynamics.checked_rows(model, "qdd", qdd, N)
    return single, q, qd, qdd, coords


class _State(NamedTuple):
    """Per slot (0 the base, i = j + 1 for joint j): W T_{0,i} (N, 12) (slot 0: T_{s,b},
    or None on a fixed base), V_i and Vdot_i (N, 6) in {i} (slot 0: None on a fixed base),
    gravity off."""

    W: list
    V: list
    Vdot: list
    N: int


def _state(model, q, qd, qdd, base, threads, compiled=True) -> _State:
    N = q.shape[0]
    vdot0 = np.zeros(6)
    b = dynamics.checked_base(model, base, N, vdot0)
    _, T12, V, Vd, _ = dynamics.run(
        model, q, qd, qdd, np.zeros((1, 6)), vdot0, True, compiled, threads, None, b
    )
    o = 1 if model.floating else 0
    n = model.n
    Ts, Vs, Vds = [None] * (n + 1), [None] * (n + 1), [None] * (n + 1)
    for i in range(1 - o, n + 1):  # the dumps' (links, 6 or 12, N) as (N, 6 or 12) views
        Ts[i], Vs[i], Vds[i] = T12[i - 1 + o].T, V[i - 1 + o].T, Vd[i - 1 + o].T
    W = [None if Ts[0] is None else _inverse(Ts[0])] + [None] * n
    for i in range(1, n + 1):
        p = int(model.parent[i - 1]) + 1
        # T_{0,i} = T_{0,lambda(i)} T_{i,lambda(i)}^-1
        W[i] = _inverse(Ts[i]) if W[p] is None else _compose_inverse(W[p], Ts[i])
    return _State(W, Vs, Vds, N)


#: The compiled core's outputs: name -> shape after the rows (k frames, nv columns).
_OUTPUTS = {
    "T": lambda k, nv: (k, 4, 4),
    "Q": lambda k, nv: (k, 7),
    "J": lambda k, nv: (k, 6, nv),
    "V": lambda k, nv: (k, 6),
    "A": lambda k, nv: (k, 6),
    "com": lambda k, nv: (3,),
    "vcom": lambda k, nv: (3,),
    "h": lambda k, nv: (6,),
    "Ag": lambda k, nv: (6, nv),
}


def compiled_outputs(
    model, q, qd, qdd, specs, reference, base, threads, *outputs, coords=None
) -> dict:
    """The compiled core's frame kinematics of kernel rows q (N, n) (qd, qdd (N, n) or
    None): the arrays ``outputs`` (names of :data:`_OUTPUTS`), each written by the core
    in its final (row-major) layout; J's and Ag's columns the user's velocity coordinates
    of ``coords`` (J P), else the kernel's."""
    N = q.shape[0]
    k = len(specs)
    nv = (model.n if coords is None else coords.nv) + (6 if model.floating else 0)
    arrays = {name: np.empty((N, *_OUTPUTS[name](k, nv))) for name in outputs}
    b = dynamics.checked_base(model, base, N, np.zeros(6))
    extra: dict = {}
    if k:
        extra["slots"] = np.array([f.slot for f in specs], dtype=np.int32)
        extra["M"] = np.array([_IDENTITY if f.M is None else f.M for f in specs])
        extra["reference"] = REFERENCES.index(reference)
    if {"com", "vcom", "h", "Ag"} & set(outputs):
        extra.update(_body_arrays(model))
    if coords is not None:
        extra["P"] = np.ascontiguousarray(coords.P, dtype=np.float64)
    workers = dynamics.worker_count(threads)  # checked even for no rows
    filled = {name: x for name, x in arrays.items() if x.size}  # none for no rows or frames
    if filled:
        core.kinematics(model, q, qd=qd, qdd=qdd, threads=workers, base=b, **extra, **filled)
    return arrays


def _placement(st: _State, f: _Frame):
    """T_{0,f} (N, 12)."""
    W = st.W[f.slot]
    if W is None:
        W = np.broadcast_to(_IDENTITY, (st.N, 12))
    return W if f.M is None else _compose(W, f.M)


def _ancestors(model, slot: int) -> list:
    """The kernel joints (0-based) from the root to link ``slot`` (empty for the base)."""
    out, j = [], slot - 1
    while j >= 0:
        out.append(j)
        j = int(model.parent[j])
    return out[::-1]


def _from_local(Tf, X, reference):
    """Body twists X (N, 6) in the frame of pose Tf (N, 12) in ``reference``."""
    if reference == "local":
        return X
    if reference == "world":
        return spatial.adjoint(Tf, X)
    return np.concatenate([spatial.rotate(Tf, X[:, :3]), spatial.rotate(Tf, X[:, 3:])], axis=1)


def _world_columns(model, st: _State) -> np.ndarray:
    """(N, 6, nk): the kernel's velocity columns as spatial twists in {0} (nk = n, or 6 + n
    with the base's first): Ad_{T_0,i} A_i."""
    o = 6 if model.floating else 0
    cols = np.empty((st.N, 6, o + model.n))
    if model.floating:
        cols[:, :, :6] = spatial.adjoint_matrix(st.W[0])
    for j in range(model.n):
        cols[:, :, o + j] = spatial.adjoint(st.W[j + 1], model.A[j])
    return cols


def _columns_at(Tf, S, reference):
    """Spatial twists S (N, 6, m) in {0} ("world") in ``reference`` at the frame of pose
    Tf (N, 12)."""
    if reference == "world":
        return S
    w, v = S[:, :3], S[:, 3:]
    p = [Tf[:, 3, None], Tf[:, 7, None], Tf[:, 11, None]]
    # the velocity of the body's point at f's origin: v + w x p
    vp = [
        v[:, 0] + w[:, 1] * p[2] - w[:, 2] * p[1],
        v[:, 1] + w[:, 2] * p[0] - w[:, 0] * p[2],
        v[:, 2] + w[:, 0] * p[1] - w[:, 1] * p[0],
    ]
    out = np.empty_like(S)
    for r in range(3):
        if reference == "aligned":
            out[:, r], out[:, 3 + r] = w[:, r], vp[r]
            continue
        R0, R1, R2 = Tf[:, r, None], Tf[:, 4 + r, None], Tf[:, 8 + r, None]  # row r of R^T
        out[:, r] = R0 * w[:, 0] + R1 * w[:, 1] + R2 * w[:, 2]
        out[:, 3 + r] = R0 * vp[0] + R1 * vp[1] + R2 * vp[2]
    return out


def _user_columns(model, J, coords):
    """J (..., nk) on the kernel's velocity columns as J (..., nv) on the user's (J P)."""
    if coords is None:
        return J
    o = 6 if model.floating else 0
    Ju = J[..., o:] @ coords.P
    return np.concatenate([J[..., :o], Ju], axis=-1) if o else Ju


def _finish(x, single, one):
    if one:
        x = x[:, 0]
    return x[0] if single else x


def _frames_arg(frames):
    if isinstance(frames, str):
        return [frames], True
    return list(frames), False


def frame_placements(
    model: Model, q, frames, *, base=None, threads: int | None = None, kernel: bool = False,
    compiled: bool | None = None,
) -> np.ndarray:  # fmt: skip
    """T_{0,f} (N, k, 4, 4): each frame's pose in {0} ({s} on a floating base), rotation
    and translation (m), as Pinocchio's ``updateFramePlacements`` oMf.

    Args:
        model: The robot.
        q: Positions (N, nq) or (nq,) (rad or m).
        frames: k names (links, named frames, the base), or one name.
        base: A floating base's motion (:class:`rnea.BaseState`; its pose is used).
        threads: Threads for the compiled core.
        kernel: q are the kernel joints' rows (N, n) (for a model with mimic or ball joints).
        compiled: False computes in numpy around the reference recursion instead (slowly;
            for checks); True or None: the compiled core, equal to it to 1e-13 relative.

    Raises:
        RneaError: An unknown frame name, or an array of the wrong shape.
    """
    names, one = _frames_arg(frames)
    specs = resolve_frames(model, names)
    if dynamics.use_compiled(compiled):
        single, q, _, _, _ = _user_rows(model, q, None, None, kernel, zeros=False)
        out = compiled_outputs(model, q, None, None, specs, "local", base, threads, "T")["T"]
        return _finish(out, single, one)
    single, q, qd, qdd, _ = _user_rows(model, q, None, None, kernel)
    st = _state(model, q, qd, qdd, base, threads, False)
    out = np.zeros((st.N, len(specs), 4, 4))
    for a, f in enumerate(specs):
        out[:, a, :3, :] = _placement(st, f).reshape(st.N, 3, 4)
    out[:, :, 3, 3] = 1.0
    return _finish(out, single, one)


def frame_poses(
    model: Model, q, frames, *, base=None, threads: int | None = None, kernel: bool = False,
    compiled: bool | None = None,
) -> np.ndarray:  # fmt: skip
    """Each frame's pose in {0} as (N, k, 7) rows (x, y, z, qw, qx, qy, qz): the position
    (m) and the unit quaternion of its rotation (qw >= 0), the order of a floating base's
    pose. The arguments as :func:`frame_placements`."""
    if dynamics.use_compiled(compiled):
        names, one = _frames_arg(frames)
        specs = resolve_frames(model, names)
        single, q, _, _, _ = _user_rows(model, q, None, None, kernel, zeros=False)
        out = compiled_outputs(model, q, None, None, specs, "local", base, threads, "Q")["Q"]
        return _finish(out, single, one)
    T = frame_placements(
        model, q, frames, base=base, threads=threads, kernel=kernel, compiled=compiled
    )
    return np.concatenate([T[..., :3, 3], matrix_quaternions(T[..., :3, :3])], axis=-1)


def frame_jacobians(
    model: Model, q, frames, reference: str = "local", *, base=None,
    threads: int | None = None, kernel: bool = False, compiled: bool | None = None,
) -> np.ndarray:  # fmt: skip
    """J (N, k, 6, nv): each frame's twist (w, v) = J qd in ``reference`` (see the module:
    "local" Pinocchio's LOCAL, "world" WORLD, "aligned" LOCAL_WORLD_ALIGNED), as
    ``computeFrameJacobian``. Columns: the velocity coordinates (n; on a floating base the
    base's body twist (w_b, v_b) in {b} first, then the joints); zero for the joints that
    do not move the frame. Units: rad/s and m/s per rad/s or m/s.

    The arguments as :func:`frame_placements`.
    """
    reference = _reference(reference)
    names, one = _frames_arg(frames)
    specs = resolve_frames(model, names)
    if dynamics.use_compiled(compiled):
        single, q, _, _, coords = _user_rows(model, q, None, None, kernel, zeros=False)
        got = compiled_outputs(
            model, q, None, None, specs, reference, base, threads, "J", coords=coords
        )
        return _finish(got["J"], single, one)
    single, q, qd, qdd, coords = _user_rows(model, q, None, None, kernel)
    st = _state(model, q, qd, qdd, base, threads, False)
    cols = _world_columns(model, st)
    o = 6 if model.floating else 0
    out = np.zeros((st.N, len(specs), 6, cols.shape[2]))
    for a, f in enumerate(specs):
        idx = [o + j for j in _ancestors(model, f.slot)]
        if model.floating:
            idx = list(range(6)) + idx
        if idx:
            out[:, a][..., idx] = _columns_at(_placement(st, f), cols[..., idx], reference)
    return _finish(_user_columns(model, out, coords), single, one)


def frame_velocities(
    model: Model, q, qd, frames, reference: str = "local", *, base=None,
    threads: int | None = None, kernel: bool = False, compiled: bool | None = None,
) -> np.ndarray:  # fmt: skip
    """V (N, k, 6): each frame's twist (w, v) (rad/s, m/s) in ``reference``, as
    Pinocchio's ``getFrameVelocity``. qd (N, nv) or (nv,) like q; ``base``'s twist is the
    floating base's. The other arguments as :func:`frame_placements`."""
    return _motion(model, q, qd, None, frames, reference, base, threads, kernel, False, compiled)


def frame_accelerations(
    model: Model, q, qd, qdd, frames, reference: str = "local", *, base=None,
    threads: int | None = None, kernel: bool = False, compiled: bool | None = None,
) -> np.ndarray:  # fmt: skip
    """A (N, k, 6): each frame's spatial acceleration (dw, dv) (rad/s^2, m/s^2), the time
    derivative of its body twist, in ``reference`` (see the module), as Pinocchio's
    ``getFrameAcceleration``; gravity is not included. With qdd = 0 it is Jdot qd, so
    that J qdd + A(q, qd, 0) = A(q, qd, qdd). ``base``'s twist and dtwist are the floating
    base's. The other arguments as :func:`frame_velocities`."""
    return _motion(model, q, qd, qdd, frames, reference, base, threads, kernel, True, compiled)


def _motion(model, q, qd, qdd, frames, reference, base, threads, kernel, acceleration, compiled):
    reference = _reference(reference)
    names, one = _frames_arg(frames)
    specs = resolve_frames(model, names)
    if acceleration and qdd is None:
        raise RneaError("frame_accelerations needs qdd (zeros give Jdot qd)")
    if dynamics.use_compiled(compiled):
        single, q, qd, qdd, _ = _user_rows(model, q, qd, qdd, kernel, zeros=False)
        which = "A" if acceleration else "V"
        out = compiled_outputs(model, q, qd, qdd, specs, reference, base, threads, which)[which]
        return _finish(out, single, one)
    single, q, qd, qdd, _ = _user_rows(model, q, qd, qdd, kernel)
    st = _state(model, q, qd, qdd, base, threads, False)
    source = st.Vdot if acceleration else st.V
    out = np.zeros((st.N, len(specs), 6))
    for a, f in enumerate(specs):
        X = source[f.slot]
        if X is None:  # a fixed base
            continue
        if f.M is not None:
            X = spatial.adjoint(_inverse(f.M), X)
        out[:, a] = _from_local(_placement(st, f), X, reference)
    return _finish(out, single, one)


# ---------------------------------------------------------------------------------------
# The centre of mass and the centroidal momentum


def _bodies(model):
    """(slot, G (6, 6) in {slot}, m, c (3,) the centre of mass in {slot}) of every body with
    mass: the links and a floating base's {b}."""
    out = []
    Gs = [(0, model.base_G)] if model.floating and model.base_G is not None else []
    Gs += [(j + 1, model.G[j]) for j in range(model.n)]
    for slot, G in Gs:
        m = float(np.trace(G[3:, 3:]) / 3.0)
        if m > 0:
            S = -G[3:, :3] / m  # G's lower-left block is -m [c]
            out.append((slot, G, m, np.array([S[2, 1], S[0, 2], S[1, 0]])))
    return out


# The compiled core's constants of each model's bodies (weak: they go with the model).
_body_cache: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _body_arrays(model) -> dict:
    """The core's body arguments: body_slots (nb,) int32, bodies (nb, 10) (m, c (3,) in
    {slot}, the rotational inertia about c (xx, xy, xz, yy, yz, zz)), body_G (nb, 6, 6),
    mass; a one-line error for a model without mass."""
    got = _body_cache.get(model)
    if got is None:
        bodies = _bodies(model)
        mass = _total_mass(model, bodies)
        rows = []
        for _, G, m, c in bodies:
            S = spatial.skew(c)
            Ic = G[:3, :3] + m * S @ S  # about the centre of mass
            rows.append([m, *c, Ic[0, 0], Ic[0, 1], Ic[0, 2], Ic[1, 1], Ic[1, 2], Ic[2, 2]])
        got = {
            "body_slots": np.array([b[0] for b in bodies], dtype=np.int32),
            "bodies": np.array(rows, dtype=np.float64).reshape(len(bodies), 10),
            "body_G": np.ascontiguousarray([b[1] for b in bodies], dtype=np.float64),
            "mass": float(mass),
        }
        _body_cache[model] = got
    return got


def _total_mass(model, bodies) -> float:
    mass = sum(b[2] for b in bodies)
    if not mass > 0:
        raise RneaError(f"{model.name} has no mass: its centre of mass is not defined")
    return mass


def _com(model, st, bodies):
    mass = _total_mass(model, bodies)
    c = np.zeros((st.N, 3))
    for slot, _, m, cb in bodies:
        W = st.W[slot]
        c += m * (cb if W is None else spatial.rotate(W, cb) + spatial.translation(W))
    return c / mass


def center_of_mass(
    model: Model, q, qd=None, *, base=None, threads: int | None = None, kernel: bool = False,
    compiled: bool | None = None,
) -> CenterOfMass:  # fmt: skip
    """The robot's centre of mass c (N, 3) in {0} (m) and, with qd, its velocity cdot (N, 3)
    (m/s), as Pinocchio's ``centerOfMass`` (com[0], vcom[0]); a floating base's own mass
    included. The arguments as :func:`frame_velocities`."""
    if dynamics.use_compiled(compiled):
        single, q, qd_k, _, _ = _user_rows(model, q, qd, None, kernel, zeros=False)
        which = ("com",) if qd is None else ("com", "vcom")
        got = compiled_outputs(model, q, qd_k, None, [], "local", base, threads, *which)
        c, cdot = got["com"], got.get("vcom")
        if single:
            return CenterOfMass(c[0], None if cdot is None else cdot[0])
        return CenterOfMass(c, cdot)
    single, q, qd_k, qdd, _ = _user_rows(model, q, qd, None, kernel)
    st = _state(model, q, qd_k, qdd, base, threads, False)
    bodies = _bodies(model)
    c = _com(model, st, bodies)
    cdot = None
    if qd is not None:
        cdot = np.zeros((st.N, 3))
        for slot, _, m, cb in bodies:
            V, W = st.V[slot], st.W[slot]
            if V is None:
                continue
            cdot += m * spatial.rotate(W, V[:, 3:] + spatial.cross(V[:, :3], cb))
        cdot /= _total_mass(model, bodies)
    if single:
        return CenterOfMass(c[0], None if cdot is None else cdot[0])
    return CenterOfMass(c, cdot)


def centroidal_momentum(
    model: Model, q, qd, *, base=None, threads: int | None = None, kernel: bool = False,
    compiled: bool | None = None,
) -> np.ndarray:  # fmt: skip
    """h_G (N, 6) = (k_G, l): the angular momentum about the centre of mass (kg m^2/s) and
    the linear momentum (kg m/s), in {0}'s axes; Pinocchio's ``computeCentroidalMomentum``
    hg with its halves swapped. The arguments as :func:`frame_velocities`."""
    if dynamics.use_compiled(compiled):
        single, q, qd, _, _ = _user_rows(model, q, qd, None, kernel, zeros=False)
        h = compiled_outputs(model, q, qd, None, [], "local", base, threads, "h")["h"]
        return h[0] if single else h
    single, q, qd, qdd, _ = _user_rows(model, q, qd, None, kernel)
    st = _state(model, q, qd, qdd, base, threads, False)
    bodies = _bodies(model)
    h = np.zeros((st.N, 6))
    for slot, G, _, _ in bodies:
        if st.V[slot] is None:
            continue
        # the body's momentum G V in {i}, as a wrench about {0}'s origin
        h += spatial.adjoint_inverse_transpose(st.W[slot], spatial.inertia_times(G, st.V[slot]))
    c = _com(model, st, bodies)
    h[:, :3] -= spatial.cross(c, h[:, 3:])
    return h[0] if single else h


def centroidal_map(
    model: Model, q, *, base=None, threads: int | None = None, kernel: bool = False,
    compiled: bool | None = None,
) -> np.ndarray:  # fmt: skip
    """A_G (N, 6, nv), the centroidal momentum matrix: h_G = A_G qd (see
    :func:`centroidal_momentum`; rows k_G then l), as Pinocchio's ``ccrba`` Ag with its row
    halves swapped; columns as :func:`frame_jacobians`'. The arguments as
    :func:`frame_placements`."""
    if dynamics.use_compiled(compiled):
        single, q, _, _, coords = _user_rows(model, q, None, None, kernel, zeros=False)
        A = compiled_outputs(model, q, None, None, [], "local", base, threads, "Ag", coords=coords)[
            "Ag"
        ]
        return A[0] if single else A
    single, q, qd, qdd, coords = _user_rows(model, q, None, None, kernel)
    st = _state(model, q, qd, qdd, base, threads, False)
    bodies = _bodies(model)
    mass = _total_mass(model, bodies)
    N, n = st.N, model.n
    # Each body's inertia in {0} by its 10 parameters: mass m, first moment m c (3), and the
    # rotational inertia about {0}'s origin I_o = R I_c R^T + m ([c]^T [c]) (3, 3); summed
    # over each subtree (children first), the composite inertias.
    m_sub = np.zeros(n + 1)
    h_sub = np.zeros((n + 1, N, 3))
    I_sub = np.zeros((n + 1, N, 3, 3))
    for slot, G, m, cb in bodies:
        W = st.W[slot]
        if W is None:
            continue
        S = spatial.skew(cb)
        Ic = G[:3, :3] + m * S @ S  # about the centre of mass (G's block is about {i})
        R = np.ascontiguousarray(W.reshape(N, 3, 4)[:, :, :3])
        RI = (R.reshape(3 * N, 3) @ Ic).reshape(N, 3, 3)
        c = spatial.rotate(W, cb) + spatial.translation(W)
        m_sub[slot] = m
        h_sub[slot] = m * c
        # R Ic R^T + m (|c|^2 1 - c c^T)
        I_sub[slot] = sum(RI[:, :, None, k] * R[:, None, :, k] for k in range(3)) - m * (
            c[:, :, None] * c[:, None, :]
        )
        I_sub[slot][:, [0, 1, 2], [0, 1, 2]] += m * (c * c).sum(1, keepdims=True)
    for i in range(n, 0, -1):
        p = int(model.parent[i - 1]) + 1
        m_sub[p] += m_sub[i]
        h_sub[p] += h_sub[i]
        I_sub[p] += I_sub[i]
    cols = _world_columns(model, st)  # (N, 6, nk) spatial twists in {0}
    o = 6 if model.floating else 0
    A = np.zeros_like(cols)
    for k in range(cols.shape[2]):
        slot = 0 if k < o else k - o + 1
        w, v, hs = cols[:, :3, k], cols[:, 3:, k], h_sub[slot]
        # the momentum of the subtree moving with the twist (w, v), about {0}'s origin
        Iw = sum(I_sub[slot][:, :, c] * w[:, c, None] for c in range(3))
        A[:, :3, k] = Iw + spatial.cross(hs, v)
        A[:, 3:, k] = m_sub[slot] * v + spatial.cross(w, hs)
    c = h_sub[0] / mass  # every body is in the subtree of slot 0
    # about the centre of mass: k_G = k - c x l
    l = A[:, 3:]
    A[:, 0] -= c[:, 1, None] * l[:, 2] - c[:, 2, None] * l[:, 1]
    A[:, 1] -= c[:, 2, None] * l[:, 0] - c[:, 0, None] * l[:, 2]
    A[:, 2] -= c[:, 0, None] * l[:, 1] - c[:, 1, None] * l[:, 0]
    A = _user_columns(model, A, coords)
    return A[0] if single else A


__all__ = [
    "REFERENCES",
    "CenterOfMass",
    "center_of_mass",
    "centroidal_map",
    "centroidal_momentum",
    "frame_accelerations",
    "frame_jacobians",
    "frame_names",
    "frame_placements",
    "frame_poses",
    "frame_velocities",
    "resolve_frames",
]
