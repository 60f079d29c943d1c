"""``rnea kinematics``: the streaming job behind the command, as the jobs of
:mod:`rnea.jobs.commands` (chunks in, one atomic output): the pose, twist and acceleration
of named frames per row (and on request their Jacobians, the centre of mass and the
centroidal momentum), from :mod:`rnea.kernel.kinematics`.

Output columns, per frame A in the order given (:func:`kinematics_header`):

    A_x A_y A_z A_qw A_qx A_qy A_qz         its pose in {0} ({s} on a floating base): the
                                            origin (m), the rotation as a unit quaternion
                                            (qw >= 0)
    A_wx A_wy A_wz A_vx A_vy A_vz           its twist (rad/s, m/s) in ``reference``
    A_dwx A_dwy A_dwz A_dvx A_dvy A_dvz     the time derivative of its body twist, in
                                            ``reference`` (rad/s^2, m/s^2; gravity not in it)
    J_A_{r}_{j}                             ``jacobian``: the 6 x nv Jacobian, V = J qd, row
                                            r in wx wy wz vx vy vz, column j the velocity
                                            coordinate: i (1-based, the tau{i} joint) or,
                                            with ``names`` "joints", the joint's name; a
                                            ball NAME's three NAME_wx..NAME_wz; a floating
                                            base's six base_wx..base_vz first

then, with ``com``, ``com_x com_y com_z`` (m, in {0}) and ``com_vx com_vy com_vz`` (m/s),
and with ``momentum`` the centroidal momentum h_G = (k_G, l): ``h_kx h_ky h_kz`` the
angular momentum about the centre of mass (kg m^2/s) and ``h_lx h_ly h_lz`` the linear
momentum (kg m/s), both in {0}'s axes. ``reference``: "local" (the frame's body twist, in
the frame: Pinocchio's LOCAL), "world" (the spatial twist in {0}: Pinocchio's WORLD) or
"aligned" (the velocity of the frame's origin and w in {0}'s axes: LOCAL_WORLD_ALIGNED);
see :mod:`rnea.kernel.kinematics`.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..errors import RneaError
from ..io.columns import ColumnMap, output_columns, user_joints
from ..io.outputs import OutputSet
from ..io.progress import Progress
from ..io.writer import TableWriter
from ..kernel import kinematics as kin
from ..model import Model
from .table import (
    InputTable,
    Rows,
    TableOptions,
    base_for,
    base_groups,
    check_outputs,
    output_header,
    takes_options,
    with_time,
)
from .torques import with_derivatives

#: A frame's columns: pose, twist, acceleration.
POSE = ("x", "y", "z", "qw", "qx", "qy", "qz")
TWIST = ("wx", "wy", "wz", "vx", "vy", "vz")
ACCELERATION = tuple(f"d{c}" for c in TWIST)
COM = ("com_x", "com_y", "com_z", "com_vx", "com_vy", "com_vz")
MOMENTUM = ("h_kx", "h_ky", "h_kz", "h_lx", "h_ly", "h_lz")
#: Rows computed at once: bounds a chunk's Jacobians (k 6 nv numbers a row).
BLOCK_ENTRIES = 1 << 20


def velocity_names(model: Model, names: str = "index") -> list[str]:
    """The Jacobian's column names j, one per velocity coordinate: a floating base's
    base_wx..base_vz, then i (1-based, as tau{i}) or the joint's name (``names``
    "joints") per scalar joint, a ball NAME's NAME_wx..NAME_wz."""
    base = [f"base_{c}" for c in TWIST] if model.floating else []
    joints = [name for name, _, kind, _ in user_joints(model) if kind != "ball"]
    out, k = [], 0
    for c in output_columns(model, "v", "qd"):
        if c.startswith("v_"):  # a ball's component
            out.append(c[2:])
        else:
            out.append(joints[k] if names == "joints" else c[1:])
            k += 1
    return base + out


def kinematics_header(
    model: Model,
    frames,
    *,
    jacobian: bool = False,
    com: bool = False,
    momentum: bool = False,
    names: str = "index",
) -> list[str]:
    """The output columns for ``frames`` (names), as the module docstring lists them."""
    out = []
    cols = velocity_names(model, names) if jacobian else ()
    for a in frames:
        out += [f"{a}_{c}" for c in POSE + TWIST + ACCELERATION]
        out += [f"J_{a}_{r}_{j}" for r in TWIST for j in cols]
    out += list(COM) if com else []
    out += list(MOMENTUM) if momentum else []
    return out


def checked_frames(model: Model, frames) -> list[str]:
    """``frames`` (names, or one comma-separated string) as a list, each a link, a named
    frame or the base of ``model`` (else a one-line error with the closest name), none
    given twice."""
    if isinstance(frames, str):
        frames = [f.strip() for f in frames.split(",")]
    frames = list(frames or ())
    if not frames or any(not isinstance(f, str) or not f for f in frames):
        raise RneaError(
            "`frames`: give the frames, links or base to report (A,B: names from `rnea "
            f"check`; {model.name} has {', '.join(kin.frame_names(model)[:6])}, ...)",
            params=("frames",),
        )
    seen = set()
    for f in frames:
        if f in seen:
            raise RneaError(f"`frames`: '{f}' is given twice", params=("frames",))
        seen.add(f)
    try:
        kin.resolve_frames(model, frames)
    except RneaError as exc:
        raise RneaError(f"`frames`: {exc.message}", params=("frames",)) from None
    return frames


@takes_options
def kinematics(
    model: Model,
    source,
    dest="-",
    *,
    frames,
    reference: str = "local",
    jacobian: bool = False,
    com: bool = False,
    momentum: bool = False,
    columns: ColumnMap | None = None,
    precision: int | None = None,
    allow_nonfinite: bool = False,
    threads: int | None = None,
    ignore_extra: bool = False,
    derive=None,
    base_velocity: str = "body",
    progress: bool | None = None,
    warnings: list | None = None,
    options: TableOptions | None = None,
) -> int:
    """``rnea kinematics``: q, qd, qdd columns (a floating base's pose, body twist and its
    derivative too) in; per frame its pose, twist and acceleration (``jacobian``: its
    Jacobian), then ``com`` and ``momentum``'s columns out (see the module docstring).

    ``frames``: names of links, named frames (``Model.frames``) or the base, or one
    comma-separated string. ``reference``: "local", "world" or "aligned". ``derive``: a
    :class:`rnea.jobs.differentiate.Derivation` (read t and q only, and take qd and qdd
    from them, as ``rnea torques --derive``); what it chose and warned goes to
    ``warnings`` (a list). ``options``: units, range, ``every`` and ``names`` as for
    every table command (with ``degrees`` the inputs are read in degrees; the outputs are
    SI). Returns the rows written.
    """
    if reference not in kin.REFERENCES:
        raise RneaError(
            f"`reference`: one of {', '.join(kin.REFERENCES)}, got '{reference}'",
            params=("reference",),
        )
    frames = checked_frames(model, frames)
    if derive is not None and base_velocity != "body":
        raise RneaError(
            "`base_velocity` mujoco reads given base velocity columns; with "
            "`derive` the base twist is derived from the pose instead",
            params=("base_velocity", "derive"),
        )
    names = options.names if options is not None else "index"
    header = kinematics_header(
        model, frames, jacobian=jacobian, com=com, momentum=momentum, names=names
    )
    twice = next((c for c in header if header.count(c) > 1), None)
    if twice is not None:
        raise RneaError(
            f"`frames`: the output column {twice} would be written twice (a frame's name "
            "makes another's columns, or com's): report one of them",
            params=("frames",),
        )
    check_outputs(model, source, [dest])
    table = InputTable(
        model,
        source,
        (("q",) if derive else ("q", "qd", "qdd"))
        + base_groups(model, ("base_pose",) if derive else None),
        (),
        columns=columns,
        allow_nonfinite=allow_nonfinite,
        ignore_extra=ignore_extra,
        options=options,
        derive_hint=True,
    )
    nv = model.coordinates.nv + (6 if model.floating else 0)
    step = max(1, BLOCK_ENTRIES // max(1, 36 * nv * len(frames) if jacobian else 1))
    said: list = []
    chunks = with_derivatives(table, derive, said)
    bar = Progress("rnea kinematics", progress)
    total = 0
    try:
        with OutputSet() as out:
            writer = out.add(
                TableWriter(
                    dest,
                    output_header(model, header, dest, None, table.time_name),
                    precision,
                )
            )
            for rows in chunks:
                base = base_for(table, rows, base_velocity)
                N = rows["q"].shape[0]
                for a in range(0, N, step):
                    b = min(N, a + step)
                    block = kinematics_block(
                        model,
                        rows["q"][a:b],
                        rows["qd"][a:b],
                        rows["qdd"][a:b],
                        _rows_of(base, a, b),
                        frames,
                        reference,
                        jacobian,
                        com,
                        momentum,
                        threads,
                    )
                    part = Rows(
                        rows.start + a, None, t_out=None if rows.t_out is None else rows.t_out[a:b]
                    )
                    writer.write(with_time(part, block))
                    total += block.shape[0]
                bar.update(*table.reader.progress)
    finally:
        if hasattr(chunks, "close"):
            chunks.close()
        bar.close()
        table.close()
    if warnings is not None:
        warnings.extend(said)
    return total


def _rows_of(base, a, b):
    """Rows a..b of a floating base's :class:`rnea.BaseState` (None: a fixed base)."""
    if base is None:
        return None
    return dataclasses.replace(
        base, **{k: np.asarray(v)[a:b] for k, v in vars(base).items() if v is not None}
    )


def kinematics_block(model, q, qd, qdd, base, frames, reference, jacobian, com, momentum, threads):
    """One block's output (rows, columns), in :func:`kinematics_header`'s order."""
    N = q.shape[0]
    args = dict(base=base, threads=threads)
    pose = kin.frame_poses(model, q, frames, **args)
    twist = kin.frame_velocities(model, q, qd, frames, reference, **args)
    acc = kin.frame_accelerations(model, q, qd, qdd, frames, reference, **args)
    parts = [pose, twist, acc]
    if jacobian:
        parts.append(
            kin.frame_jacobians(model, q, frames, reference, **args).reshape(N, len(frames), -1)
        )
    out = [np.concatenate(parts, axis=2).reshape(N, -1)]
    if com:
        c = kin.center_of_mass(model, q, qd, **args)
        out += [c.c, c.cdot]
    if momentum:
        out.append(kin.centroidal_momentum(model, q, qd, **args))
    return np.concatenate(out, axis=1)


__all__ = ["kinematics", "kinematics_header", "velocity_names"]
