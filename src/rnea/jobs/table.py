"""The input side of a job: a trajectory table with the columns of the requested groups
resolved (:class:`InputTable`), read as chunks of :class:`Rows`; the dump tables' headers
and the row helpers the jobs share (checks of ftip and outputs, time columns).
"""

from __future__ import annotations

import dataclasses
import os
import re
from dataclasses import dataclass, field

import numpy as np

from ..errors import RneaError, TrajectoryError, warn
from ..io.columns import ColumnMap, joint_columns, user_joints
from ..io.outputs import check_distinct_paths
from ..io.reader import TableReader
from ..model import Model

DUMP_FILES = ("twists.csv", "accelerations.csv", "wrenches.csv", "transforms.csv")
#: Chunks parsed ahead of the computation, at most (memory: about 4 MB each for a 6-joint arm).
READ_AHEAD = 4
#: Also in the dump: the torque split into the rigid-body part and the joint terms.
JOINT_TORQUES_FILE = "joint_torques.csv"
JOINT_TORQUE_PARTS = ("rb", "armature", "viscous", "coulomb", "offset")
#: Every file a dump directory gets.
DUMP_DIR_FILES = (*DUMP_FILES, JOINT_TORQUES_FILE)
_TWIST = ("wx", "wy", "wz", "vx", "vy", "vz")
_WRENCH = ("mx", "my", "mz", "fx", "fy", "fz")
_TRANSFORM = ("R11", "R12", "R13", "px", "R21", "R22", "R23", "py", "R31", "R32", "R33", "pz")


def dump_headers(n: int, floating: bool = False) -> dict:
    """Column names of the dump tables (without the time column). A floating base is link
    0, first: V0 its body twist, Vdot0 its acceleration with gravity, F0 the residual
    wrench, T0 = T_{b,s}, all in {b} (as :func:`rnea.newton_euler` gives them)."""
    links = range(0 if floating else 1, n + 1)
    return {
        "twists.csv": [f"V{i}_{c}" for i in links for c in _TWIST],
        "accelerations.csv": [f"Vdot{i}_{c}" for i in links for c in _TWIST],
        "wrenches.csv": [f"F{i}_{c}" for i in links for c in _WRENCH],
        "transforms.csv": [f"T{i}_{c}" for i in links for c in _TRANSFORM],
    }


#: ``time_unit``: the time column's unit, in seconds.
TIME_UNITS = {"s": 1.0, "ms": 1e-3, "us": 1e-6, "ns": 1e-9}
#: ``names``: output columns by index (tau1) or after the joints (tau_shoulder_pan_joint).
NAMES = ("index", "joints")
#: Joint kinds whose coordinate is an angle (``degrees`` converts them).
ANGULAR = ("revolute", "helical")
#: How far from 1 the norm of a quaternion in a table (a floating base's, a ball joint's)
#: may be.
QUATERNION_TOLERANCE = 1e-6


def joint_count(model: Model) -> str:
    """ "6 joints", or for non-trivial coordinates "5 independent joints" (mimic joints
    have no columns)."""
    if model.coordinates.trivial:
        return f"{model.n} joints"
    n = len(user_joints(model))
    return f"{n} independent joint{'s' if n != 1 else ''}"


@dataclass(frozen=True)
class RobotOptions:
    """What a robot becomes when it is loaded: a URDF's ``tip``, ``lock``, ``base`` and
    ``floating`` (as :func:`rnea.load_robot` takes them), then any robot's ``gravity``
    (``X,Y,Z`` text, m/s^2) and ``payload`` (``MASS[:X,Y,Z]`` text; see
    :mod:`rnea.model.edit`)."""

    tip: str | None = None
    lock: bool | tuple = False
    base: str | None = None
    floating: bool = False
    gravity: str | None = None
    payload: str | None = None

    @property
    def urdf(self) -> dict:
        """The URDF choices that were given, as :func:`rnea.load_robot`'s keywords."""
        from ..model.builtin import urdf_options

        return urdf_options(self.tip, self.lock, self.base, self.floating)

    @property
    def edits(self) -> tuple:
        """The edits that were given, as sorted (key, text) pairs (``gravity``, ``payload``)."""
        given = {"gravity": self.gravity, "payload": self.payload}
        return tuple(sorted((k, v) for k, v in given.items() if v is not None))

    def load(self, spec) -> Model:
        """The robot ``spec`` (a built-in name or a file) loaded with these choices and
        edited: gravity first, then the payload."""
        from ..model import load_robot

        return self.edit(load_robot(spec, **self.urdf))

    def edit(self, model: Model) -> Model:
        """``model`` with ``gravity``, then ``payload``, applied (itself without edits)."""
        return edited(model, self.edits)


def edited(model: Model, edits) -> Model:
    """``model`` with the (key, text) ``edits`` applied: ``gravity`` first, then ``payload``."""
    edits = dict(edits)
    if edits:
        from ..model.edit import parse_gravity, parse_payload, with_gravity, with_payload

        if "gravity" in edits:
            model = with_gravity(model, parse_gravity(edits["gravity"]))
        if "payload" in edits:
            model = with_payload(model, *parse_payload(edits["payload"]))
    return model


@dataclass(frozen=True)
class TableOptions:
    """How a table command reads its input, computes and writes its output: units, range,
    output names, and (for the jobs that take them) the column map, precision, threads,
    the table checks and the robot's loading choices, one object from the command line to
    the jobs.

    ``degrees``: the q, qd, qdd columns of revolute (and helical) joints are in degrees,
    deg/s and deg/s^2 (prismatic ones in m, m/s, m/s^2 as always; torques, forces and the
    floating base's columns stay SI); the angles and rates a command writes (forward's qdd,
    simulate's q, qd, qdd) are then in degrees too. ``time_unit``: the time column's unit
    (s, ms, us, ns), converted to seconds for ``derive`` and simulate; the time column is
    copied to the output as it is in the input. ``start``, ``end``: keep the rows with
    start <= t <= end, in seconds (after the ``time_unit`` conversion); they need a time
    column. ``every``: keep every K-th of those rows (the first, the K+1-th, ...). ``names``:
    "index" (tau1) or "joints" (tau_shoulder_pan_joint) for the per-joint output columns.
    ``base_velocity``: how a floating base's velocity columns are meant, "body" or
    "mujoco" (see :func:`base_for`).

    ``columns``: the column map (:class:`rnea.io.columns.ColumnMap`, or None: the standard
    names). ``precision``: significant digits written (None: the shortest round trip).
    ``threads``: the kernel's threads (None: the process setting). ``ignore_extra``: read
    a table with columns for joints past the robot's. ``allow_nonfinite``: let NaN and
    infinity through. ``derive``: an :class:`rnea.jobs.differentiate.Derivation` (qd, qdd
    from t and q) or None. ``robot``: how the robot is loaded (:class:`RobotOptions`). A job
    function's own keyword argument of the same name, when given, wins over these.
    """

    degrees: bool = False
    time_unit: str = "s"
    start: float | None = None
    end: float | None = None
    every: int = 1
    names: str = "index"
    base_velocity: str = "body"
    columns: ColumnMap | None = None
    precision: int | None = None
    threads: int | None = None
    ignore_extra: bool = False
    allow_nonfinite: bool = False
    derive: object = None
    robot: RobotOptions = field(default_factory=RobotOptions)
    #: The time unit was given (even "s"): stamps that look like ms are then not refused.
    time_unit_given: bool = False

    def given(self, **kwargs) -> TableOptions:
        """These options with the keyword arguments a job was called with (those not None
        or False) in place of the fields of the same name."""
        given = {k: v for k, v in kwargs.items() if v is not None and v is not False}
        return dataclasses.replace(self, **given) if given else self

    def __post_init__(self):
        if self.time_unit not in TIME_UNITS:
            raise RneaError(
                f"`time_unit`: expected one of {', '.join(TIME_UNITS)}, got {self.time_unit!r}",
                params=("time_unit",),
            )
        if self.names not in NAMES:
            raise RneaError(
                f"`names`: expected one of {', '.join(NAMES)}, got {self.names!r}",
                params=("names",),
            )
        if self.base_velocity not in BASE_VELOCITIES:
            raise RneaError(
                f"`base_velocity`: expected one of {', '.join(BASE_VELOCITIES)}, "
                f"got {self.base_velocity!r}",
                params=("base_velocity",),
            )
        if not (isinstance(self.every, (int, np.integer)) and self.every >= 1):
            raise RneaError(
                f"`every`: expected a whole number >= 1, got {self.every!r}", params=("every",)
            )
        for name, v in (("start", self.start), ("end", self.end)):
            if v is not None and not np.isfinite(v):
                raise RneaError(f"`{name}`: expected a finite time, got {v!r}", params=(name,))
        if self.start is not None and self.end is not None and self.start > self.end:
            raise RneaError(
                f"`start` {self.start!r} is after `end` {self.end!r}", params=("start", "end")
            )

    @property
    def filters(self) -> bool:
        """Rows are dropped (a range or ``every``)."""
        return self.start is not None or self.end is not None or self.every > 1

    def keep(self, rows: int, t, kept: int = 0):
        """(the rows to keep (rows,) bool, ``kept`` + the rows in the range): of ``rows``
        rows with times ``t`` (s; None without a time column), after ``kept`` rows in the
        range before them (``every`` counts across chunks)."""
        keep = np.ones(rows, dtype=bool)
        if self.start is not None:
            keep &= t >= self.start
        if self.end is not None:
            keep &= t <= self.end
        idx = np.flatnonzero(keep)
        if self.every > 1:
            keep[idx[(kept + np.arange(idx.size)) % self.every != 0]] = False
        return keep, kept + idx.size


def said_returned(job):
    """``job`` (a function taking ``warnings``, a list it appends (source, line) pairs to)
    returning them: as its result's ``warnings``, or, when it raises (an
    :class:`RneaError`, an interrupt), as the exception's ``warnings`` (what it said before
    it failed, for a caller to print first). A ``warnings`` list given by the caller still
    gets them too."""
    import functools

    @functools.wraps(job)
    def returning(*args, warnings: list | None = None, **kwargs):
        said: list = []
        try:
            result = job(*args, warnings=said, **kwargs)
        except BaseException as exc:
            exc.warnings = said  # type: ignore[attr-defined]
            raise
        finally:
            if warnings is not None:
                warnings.extend(said)
        result.warnings = said
        return result

    return returning


def settled(options: TableOptions | None, **given) -> TableOptions:
    """``options`` (None: the defaults) with a job's own keyword arguments ``given`` (those
    not None or False) in place of the fields of the same name (:meth:`TableOptions.given`)."""
    return (options or TableOptions()).given(**given)


#: The keyword arguments of a job that are also fields of :class:`TableOptions`.
CARRIED = ("columns", "precision", "allow_nonfinite", "threads", "ignore_extra", "derive")


def takes_options(job):
    """``job`` (a function with an ``options`` keyword and some of :data:`CARRIED`) called
    with one settled options object: its own keyword arguments that were given win over
    the object's fields (:func:`settled`), and the job gets both the object and, in those
    keywords, the values it settled on."""
    import functools
    import inspect

    carried = [k for k in CARRIED if k in inspect.signature(job).parameters]

    @functools.wraps(job)
    def settling(*args, options: TableOptions | None = None, **kwargs):
        options = settled(options, **{k: kwargs.get(k) for k in carried})
        kwargs.update({k: getattr(options, k) for k in carried})
        return job(*args, options=options, **kwargs)

    return settling


def angular_columns(model: Model, group: str = "q") -> tuple[list, list]:
    """(the columns of a ``group`` block (q, or qd and qdd) that are revolute or helical
    joints' angles or rates, their kernel joints): the joints themselves for trivial
    coordinates; else the independent scalar joints' columns (a ball's are SI always: a
    quaternion, rad/s)."""
    coords = model.coordinates
    if coords.trivial:
        cols = [j for j, kind in enumerate(model.kinds) if kind in ANGULAR]
        return cols, cols
    cols, kernel = [], []
    for j in coords.joints:
        if j.kind == "scalar" and model.kinds[j.kernel[0]] in ANGULAR:
            cols.append(j.q0 if group == "q" else j.v0)
            kernel.append(j.kernel[0])
    return cols, kernel


def to_degrees(model: Model, block: np.ndarray, on: bool, group: str = "q") -> np.ndarray:
    """A (rows, n) block of joint angles (``group`` "q") or rates ("qd", "qdd") in SI,
    with the revolute (and helical) joints' columns in degrees when ``on`` (a copy; the
    block itself when not); for non-trivial coordinates a block of their columns (nq or nv,
    :func:`angular_columns`)."""
    if not on:
        return block
    out = np.array(block, dtype=np.float64)
    cols = angular_columns(model, group)[0]
    out[:, cols] = np.degrees(out[:, cols])
    return out


def scalar_joints(model: Model, command: str) -> tuple:
    """(names, link names, kinds) of the joints a row of ``model`` holds, for a command that
    reads one column per joint (``rnea derive``, a ROS bag's JointState): the model's own
    for trivial coordinates, the independent joints of mimic joints; ball joints (four
    position columns) are refused (:func:`refuse_coordinates`)."""
    if model.coordinates.balls:
        refuse_coordinates(model, command)
    joints = user_joints(model)
    return (
        tuple(j[0] for j in joints),
        tuple(j[1] for j in joints),
        tuple(model.kinds[j[3]] for j in joints),
    )


def refuse_coordinates(model: Model, command: str, what: str = "", params=()):
    """A one-line error for a command (or an option, ``what``, naming the arguments
    ``params`` in backquotes) that does not take a robot's mimic or ball joints yet (rather
    than an answer computed on its kernel joints)."""
    coords = model.coordinates
    if coords.trivial:
        return
    kinds = [k for k, on in (("ball", coords.balls), ("mimic", coords.mimics)) if on]
    joints = [j.name for j in coords.balls] + [model.joint_names[m.joint] for m in coords.mimics]
    shown = ", ".join(joints[:4]) + (", ..." if len(joints) > 4 else "")
    raise RneaError(
        f"rnea {command}{' ' + what if what else ''} does not take {'/'.join(kinds)} joints "
        f"yet ({model.name} has {shown}); rnea torques, mass-matrix, gravity, bias, "
        "tip-forces, forward and simulate do",
        model.source or None,
        params=tuple(params),
    )


@dataclass
class Rows:
    """One chunk of inputs: each group is (rows, n) float64 (ftip (rows, 6)), or None.

    ``t``: the time column in seconds; ``t_out`` as it is in the input (copied to the
    outputs). ``start``: the first row's index among the rows read (after a range or
    ``every``); ``file_rows``: each row's data row in the file (0-based), None when no row was
    dropped (then ``start + r``)."""

    start: int
    t: np.ndarray | None
    groups: dict = field(default_factory=dict)
    t_out: np.ndarray | None = None
    file_rows: np.ndarray | None = None

    def __post_init__(self):
        if self.t_out is None:
            self.t_out = self.t

    def __getitem__(self, name):
        return self.groups.get(name)

    def file_row(self, r: int) -> int:
        """The file's data row (0-based) of this chunk's row ``r``."""
        return self.start + r if self.file_rows is None else int(self.file_rows[r])


class InputTable:
    """A trajectory table with the columns of the requested groups resolved.

    ``required``: groups that must be present (e.g. q, qd, qdd); ``optional``: groups used
    when present (ftip). A missing group is one error listing every missing column (which
    suggests ``derive``, with ``derive_hint``, when the table has t and q but no qd, qdd).
    ``options``: units, range and ``every`` (:class:`TableOptions`), applied as the chunks
    are read.
    """

    def __init__(
        self,
        model: Model,
        source,
        required,
        optional=("ftip",),
        *,
        columns: ColumnMap | None = None,
        allow_nonfinite: bool = False,
        ignore_extra: bool = False,
        loads=(),
        options: TableOptions | None = None,
        derive_hint: bool = False,
    ):
        from ..io import loads as load_columns

        if model.loops is not None:
            # Read as an open tree, a closed mechanism's torques, M or motion would be the
            # tree's, not the mechanism's: only the loop solver reads such a robot.
            raise RneaError(
                f"{model.name} has closed loops ({', '.join(lp.name for lp in model.loops.loops)}"
                "): only rnea torques "
                "(rnea.closed_loop_torques) solves them yet; this command would read it as "
                "an open tree",
                model.source or None,
            )
        self.model = model
        self.loads = load_columns.resolve(loads, model)
        self.columns = columns or ColumnMap()
        self.ignore_extra = ignore_extra
        self.options = options or TableOptions()
        self.derive_hint = derive_hint
        #: A table given to the Python API (messages name its arguments, not flags).
        self.library = is_library_table(source)
        velocity = self.options.base_velocity
        if velocity != "body" and not model.floating:
            raise RneaError(
                f"`base_velocity` is for a floating base; {model.name} has a fixed one",
                params=("base_velocity",),
            )
        #: The pose is read only to turn MuJoCo's velocities into body ones.
        self.pose_for_velocity = (
            velocity == "mujoco"
            and "base_pose" not in required
            and any(g in required for g in ("base_twist", "base_dtwist"))
        )
        if self.pose_for_velocity:
            required = (*tuple(required), "base_pose")
        self.reader = TableReader(source, allow_nonfinite=allow_nonfinite)
        try:
            if self.reader.opensim:
                self.columns = opensim_columns(self.columns, model)
            #: q, qd, qdd of angular joints in degrees: ``degrees``, or inDegrees=yes.
            self.degrees = self.options.degrees or self.reader.in_degrees
            self._resolve(model, required, optional)
        except BaseException:
            self.reader.close()
            raise

    def _resolve(self, model, required, optional):
        header = self.reader.header
        self.names = {}
        missing = []
        for g in list(required) + list(optional):
            names = joint_columns(self.columns, g, model)
            absent = [c for c in names if c not in header]
            if g in required:
                missing += absent
            elif absent and len(absent) < len(names):
                what = "tip wrench" if g == "ftip" else "base wrench"
                raise TrajectoryError(
                    f"{what} columns incomplete: missing {', '.join(absent)}"
                    f" (give all six of {', '.join(names)} or none)",
                    self.reader.source,
                    "header",
                )
            if not absent:
                self.names[g] = names
        self._check_one_use(model)
        if missing:
            hint = "map other names with `columns`"
            if (
                self.derive_hint
                and "q" in self.names
                and self.columns.time_column(header) is not None
                and not any(
                    c in header
                    for g in ("qd", "qdd")
                    for c in joint_columns(self.columns, g, model)
                )
            ):
                # Positions and time only: the rates can be derived from them.
                hint = "only t and q: add `derive` to take qd and qdd from them; or " + hint
            raise TrajectoryError(
                f"missing column{'s' if len(missing) > 1 else ''} {', '.join(missing)} for "
                f"{model.name} ({joint_count(model)}); the header has: "
                f"{', '.join(header[:12])}{', ...' if len(header) > 12 else ''} "
                f"({hint})",
                self.reader.source,
                "header",
                params=("columns", "derive"),
            )
        if self.columns.time is not None and self.columns.time not in header:
            raise TrajectoryError(
                f"time column '{self.columns.time}' not in the header", self.reader.source, "header"
            )
        self.time_name = self.columns.time_column(header)
        o = self.options
        if (o.start is not None or o.end is not None) and self.time_name is None:
            raise TrajectoryError(
                "`start` and `end` need a time column (t or time, or map "
                "one with `columns` t=NAME)",
                self.reader.source,
                "header",
                params=("start", "end", "columns"),
            )
        if self.loads:
            from ..io import loads as load_columns

            self.names.update(
                load_columns.columns(self.loads, header, self.reader.source, self.names)
            )
        if not self.ignore_extra:
            check_extra_columns(
                self.columns,
                header,
                len(user_joints(model)),
                model.name,
                self.reader.source,
                [c for names in self.names.values() for c in names],
                floating=model.floating,
                library=self.library,
                mimic=bool(model.coordinates.mimics),
            )

    def _check_one_use(self, model):
        """A column is one quantity: mapped to two (``columns`` ``ftip_fz=q1``, ``q2=q1``),
        it is a one-line error naming both, as a load's clash with the tip wrench is."""
        std = ColumnMap()
        first: dict = {}
        for g, names in self.names.items():
            for own, c in zip(joint_columns(std, g, model), names):
                other = first.setdefault(c, own)
                if other != own:
                    flag = "columns=" if self.library else "`columns`"
                    raise TrajectoryError(
                        f"column {c} is given as both {other} and {own}: a "
                        f"column is read as one quantity (check {flag})",
                        self.reader.source,
                        "header",
                        params=("columns",),
                    )

    @property
    def source(self) -> str:
        return self.reader.source

    def __iter__(self):
        wanted = ([self.time_name] if self.time_name else []) + [
            c for names in self.names.values() for c in names
        ]
        # A column may serve two groups; read it once.
        wanted = list(dict.fromkeys(wanted))
        o = self.options
        scale = TIME_UNITS[o.time_unit]
        angular = {g: angular_columns(self.model, g)[0] for g in ("q", "qd", "qdd")}
        balls = self.model.coordinates.balls if "q" in self.names else ()
        kept = 0  # rows kept so far (after the range), for every
        out = 0  # rows handed on so far
        looks = (
            None
            if self.degrees or not angular["q"]
            else DegreesCheck(
                self.model, self.names, "degrees=True" if self.library else "`degrees`"
            )
        )
        for chunk in self.reader.chunks(wanted, groups=list(self.names.values())):
            cols = chunk.columns
            t_in = cols[self.time_name] if self.time_name else None
            # Seconds: the column itself when it is in seconds (bit for bit).
            t = None if t_in is None else (t_in if scale == 1.0 else t_in * scale)
            groups = {g: chunk.block(names) for g, names in self.names.items()}
            if looks is not None:
                self._warn(looks.add(groups))
            if self.degrees and angular["q"]:
                for g in ("q", "qd", "qdd"):
                    if g in groups:
                        groups[g][:, angular[g]] = np.radians(groups[g][:, angular[g]])
            file_rows = None
            if o.filters:
                keep, kept = o.keep(chunk.rows, t, kept)
                file_rows = chunk.start + np.flatnonzero(keep)
                groups = {g: v[keep] for g, v in groups.items()}
                if t is not None:
                    t, t_in = t[keep], t_in[keep]
            rows = Rows(
                out if o.filters else chunk.start, t, groups, t_out=t_in, file_rows=file_rows
            )
            out += file_rows.size if file_rows is not None else chunk.rows
            for b in balls:
                self._check_quaternion(rows, b)
            yield rows
        if looks is not None:
            self._warn(looks.finish())

    def _check_quaternion(self, rows: Rows, ball):
        """A ball joint's quaternion columns (NAME_qw..NAME_qz): :meth:`check_unit`."""
        cols = ", ".join(self.names["q"][ball.q0 : ball.q0 + 4])
        quat = rows["q"][:, ball.q0 : ball.q0 + 4]
        self.check_unit(rows, quat, f"ball joint {ball.name}'s quaternion ({cols})")

    def check_unit(self, rows: Rows, quat: np.ndarray, what: str):
        """Quaternions ``quat`` (rows, 4) of the chunk ``rows`` whose norm is off 1 by more
        than :data:`QUATERNION_TOLERANCE`: an error naming the first one's line and row
        (``what``: the columns, in the message). NaN passes (``allow_nonfinite``): the kernel
        then gives NaN, as for any other column."""
        norm = np.sqrt((quat**2).sum(axis=1))
        bad = np.flatnonzero(np.abs(norm - 1.0) > QUATERNION_TOLERANCE)
        if bad.size:
            r = rows.file_row(int(bad[0]))
            reader = self.reader
            where = (
                f"row {r + 1}" if reader.parquet else f"line {reader.line_of_row(r)} (row {r + 1})"
            )
            raise TrajectoryError(
                f"{what} has norm {norm[bad[0]]:.9g}, not 1 (to 1e-6)", self.source, where
            )

    def _warn(self, text):
        """One warning line about the table, a Python warning (for a table of the table
        API a UserWarning in its words; else an :class:`rnea.errors.RneaWarning` naming
        the library arguments, which the CLI prints as ``rnea: warning:``)."""
        if not text:
            return
        if self.library:
            import warnings

            warnings.warn(f"{self.source}: {text}", UserWarning, stacklevel=3)
        else:
            warn(f"{self.source}: {text}", ("degrees",), stacklevel=4)

    def close(self):
        self.reader.close()


def _column_reduce(x: np.ndarray, ufunc) -> np.ndarray:
    """``ufunc.reduce`` (np.maximum, np.minimum) over the rows of each column of x (N, k),
    exactly; 64 rows side by side at a time, which numpy reduces several times faster
    than a column of a C-ordered array."""
    x = np.ascontiguousarray(x)
    n, k = x.shape
    m = n - n % 64
    parts = [ufunc.reduce(x[m:], axis=0)] if n > m else []
    if m:
        parts.append(
            ufunc.reduce(ufunc.reduce(x[:m].reshape(-1, 64 * k), axis=0).reshape(64, k), axis=0)
        )
    return ufunc.reduce(np.array(parts), axis=0)


def _peaks(x: np.ndarray) -> np.ndarray:
    """The largest |x| of each column (N, k), its NaN and infinite values left out (0 for a
    column without a finite value): a max and a min per column, the general path only where
    a column has a value that is not finite."""
    with np.errstate(invalid="ignore"):
        peak = np.maximum(_column_reduce(x, np.maximum), -_column_reduce(x, np.minimum))
        if np.isfinite(peak).all():
            return peak
        a = np.abs(x)
        return np.nanmax(np.where(np.isfinite(a), a, 0), 0)


class DegreesCheck:
    """Whether a table's angles look like degrees read as radians, chunk by chunk.

    Angles and rates of the revolute (and helical) joints are taken as radians; a table
    in degrees holds numbers some 57 times too large. Signs of that: an angle farther
    from 0 than :data:`DEGREES_LIMIT_FACTOR` times its joint's position limits (the larger
    of |lower|, |upper|), or a rate over that many times its velocity limit (where the
    robot has them); angles over :data:`DEGREES_ANGLE` rad (many turns) on at least half the joints
    that move (a wheel alone may turn as much); or every angle a whole
    number, the largest at least :data:`DEGREES_WHOLE` (0, 15, 30, 90, ...: degree steps).
    :meth:`add` and :meth:`finish` return the warning's text once, else None.
    """

    def __init__(self, model: Model, names: dict, flag: str = "`degrees`"):
        self.flag = flag
        # The angular joints' columns in q and in qd (they differ with ball joints), and
        # their kernel joints (the limits').
        self.angular, kernel = angular_columns(model, "q")
        self.angular_v = angular_columns(model, "qd")[0]
        self.names = names
        limits = (
            np.asarray(model.velocity_limit, dtype=np.float64)[kernel]
            if model.velocity_limit is not None
            else np.full(len(self.angular), np.inf)
        )
        self.limits = limits
        # The farthest from 0 each angular joint may go, inf without a range (or [0, 0]).
        if getattr(model, "position_limit", None) is not None:
            reach = np.abs(np.asarray(model.position_limit, dtype=np.float64)[kernel])
            reach = reach.max(axis=1) if reach.size else np.zeros(0)
            self.reach = np.where(np.isfinite(reach) & (reach > 0), reach, np.inf)
        else:
            self.reach = np.full(len(self.angular), np.inf)
        self.whole = True  # every angle so far a whole number
        self.peak = np.zeros(len(self.angular))  # largest |q| so far per angular joint
        self.said = False

    def _angular(self, x: np.ndarray, cols=None) -> np.ndarray:
        """The angular joints' columns of x (x itself when every joint is angular)."""
        cols = self.angular if cols is None else cols
        return x if len(cols) == x.shape[1] else x[:, cols]

    def _say(self, what: str) -> str:
        self.said = True
        return (
            f"{what}: the angles look like degrees, but are read as radians (give "
            f"{self.flag} if they are degrees)"
        )

    def add(self, groups: dict):
        if self.said:
            return None
        q, qd = groups.get("q"), groups.get("qd")
        if q is not None and q.shape[0]:
            sub = self._angular(q)
            self.peak = np.fmax(self.peak, _peaks(sub))
            if self.whole:  # decided by the first chunk with a fraction in it
                with np.errstate(invalid="ignore"):
                    self.whole = all(
                        bool(np.all((x == np.round(x)) | ~np.isfinite(x)))
                        for x in (sub[:1000], sub[1000:])
                    )
            j = int(np.argmax(self.peak))
            turning = int((self.peak > DEGREES_ANGLE).sum())
            # Half the moving joints at least: a wheel or a continuous joint alone may turn
            # many times; in degrees every joint that moves more than 19 degrees does.
            if turning and 2 * turning >= int((self.peak > 0).sum()):
                return self._say(
                    f"{self.names['q'][self.angular[j]]} reaches "
                    f"{self.peak[j]:.6g} rad ({self.peak[j] / (2 * np.pi):.3g} "
                    "turns)"
                )
            over = np.flatnonzero(self.peak > DEGREES_LIMIT_FACTOR * self.reach)
            if over.size:
                k = int(over[np.argmax(self.peak[over] / self.reach[over])])
                return self._say(
                    f"{self.names['q'][self.angular[k]]} reaches "
                    f"{self.peak[k]:.6g} rad, {self.peak[k] / self.reach[k]:.3g} "
                    f"times its position limit {self.reach[k]:.6g} rad"
                )
        if qd is not None and qd.shape[0] and np.isfinite(self.limits).any():
            v = _peaks(self._angular(qd, self.angular_v))
            over = np.flatnonzero(v > DEGREES_LIMIT_FACTOR * self.limits)
            if over.size:
                k = int(over[np.argmax(v[over] / self.limits[over])])
                return self._say(
                    f"{self.names['qd'][self.angular_v[k]]} reaches {v[k]:.6g} "
                    f"rad/s, {v[k] / self.limits[k]:.3g} times its velocity "
                    f"limit {self.limits[k]:.6g} rad/s"
                )
        return None

    def finish(self):
        if self.said or not self.whole or not self.peak.size:
            return None
        j = int(np.argmax(self.peak))
        if self.peak[j] >= DEGREES_WHOLE:
            return self._say(
                f"every angle is a whole number, up to {self.peak[j]:.6g} rad "
                f"({self.names['q'][self.angular[j]]})"
            )
        return None


#: An angle or a rate this many times its position or velocity limit suggests degrees
#: (degrees are 57 times radians).
DEGREES_LIMIT_FACTOR = 3.0
#: An angle over this many radians (three turns) suggests degrees.
DEGREES_ANGLE = 6 * np.pi
#: Whole-number angles only, the largest at least this: degree steps, not radians.
DEGREES_WHOLE = 10.0


def is_library_table(source) -> bool:
    """``source`` is a table handed to the Python API (:mod:`rnea.jobs.frames`)."""
    from ..io.reader import ArrowSource

    return isinstance(source, ArrowSource) and source.name == "<table>" and not source.opensim


def base_columns(header) -> list[str]:
    """The columns of ``header`` named as a floating base's (base_x, ..., base_dvz, and the
    base wrench base_mx, ..., base_fz), in header order."""
    from ..io.columns import BASE_GROUPS, BASE_OUTPUT

    names = {c for group in BASE_GROUPS.values() for c in group} | set(BASE_OUTPUT)
    return [c for c in header if c in names]


def check_extra_columns(
    columns: ColumnMap,
    header,
    n: int,
    robot: str,
    source,
    used=(),
    *,
    floating: bool | None = None,
    library: bool = False,
    mimic: bool = False,
):
    """Refuse joint columns past the ``n`` joints of ``robot`` (q7 for 6; ``mimic``: the
    robot has mimic joints, which have no columns, the message says so), and (when
    ``floating`` is False: a fixed-base robot) a floating base's columns: nothing is
    silently left unread. ``ignore_extra=True`` reads such a table; ``library``: the
    message names the Python arguments with their values (``ignore_extra=True``), else as
    ``params`` a command line rewords."""
    ignore = "ignore_extra=True" if library else "`ignore_extra`"
    params = ("ignore_extra", "floating")
    if floating is False:
        base = base_columns(header)
        if base:
            shown = ", ".join(base[:4]) + (", ..." if len(base) > 4 else "")
            how = (
                "load it with rnea.load_robot(..., floating=True)" if library else "give `floating`"
            )
            raise TrajectoryError(
                f"{len(base)} floating-base column{'s' if len(base) > 1 else ''} ({shown}) "
                f"but {robot} has a fixed base: for a URDF robot with a free base, {how} "
                f"({ignore} reads the table anyway, without them)",
                source,
                "header",
                params=params,
            )
    extra = columns.extra(header, n, used)
    if extra:
        shown = ", ".join(extra[:8]) + (", ..." if len(extra) > 8 else "")
        why = (
            "mimic joints have no columns: they follow their masters"
            if mimic
            else "a table for another robot?"
        )
        raise TrajectoryError(
            f"column{'s' if len(extra) > 1 else ''} {shown} for joints past the {n} of "
            f"{robot}{' (independent joints)' if mimic else ''}: {why} ({ignore} reads it "
            "anyway)",
            source,
            "header",
            params=params,
        )


def check_ftip(ftip, allow_nonfinite: bool = False, *, flag: bool = True):
    """The constant tip wrench ``ftip`` as a (6,) array (or None), finite unless allowed;
    ``flag``: the caller can allow them (the message then names ``allow_nonfinite``)."""
    if ftip is None:
        return None
    f = np.asarray(ftip, dtype=np.float64)
    if f.shape != (6,):
        raise RneaError(
            f"`ftip`: expected 6 numbers (MX MY MZ FX FY FZ), got shape {f.shape}",
            params=("ftip",),
        )
    if not allow_nonfinite and not np.isfinite(f).all():
        raise RneaError(
            f"`ftip`: values must be finite, got {f.tolist()}"
            + (" (`allow_nonfinite` lets NaN and infinity through)" if flag else ""),
            params=("ftip", "allow_nonfinite"),
        )
    return f


def check_outputs(model: Model, source, outputs):
    """No output may overwrite the trajectory or the robot file it was computed from."""
    from ..io.reader import ArrowSource

    robot_file = [model.source] if model.source and os.path.isfile(model.source) else []
    inputs = [] if isinstance(source, ArrowSource) else [source]
    check_distinct_paths(inputs + robot_file, outputs)


def with_time(rows: Rows, block: np.ndarray) -> list:
    """The columns of (t, block), t as in the input: views where they are contiguous (dump
    blocks are)."""
    return ([] if rows.t_out is None else [rows.t_out]) + list(block.T)


_PER_JOINT = re.compile(r"^(tau|g|c|q|qd|qdd)([1-9][0-9]*)$")


def output_header(
    model: Model,
    header,
    dest="-",
    options: TableOptions | None = None,
    time_name: str | None = None,
) -> list[str]:
    """A command's output column names as written to ``dest``: ``header`` (time column
    first when ``time_name``) with the per-joint columns (tau1, g1, c1, q1, qd1, qdd1)
    named after the joints with ``names="joints"`` (tau_shoulder_pan_joint); for an OpenSim
    ``.sto``/``.mot`` output the time column is ``time`` and the columns are OpenSim's
    (see :func:`rnea.io.opensim.opensim_names`)."""
    from ..io.reader import is_opensim

    names = list(header)
    if isinstance(dest, str) and is_opensim(dest):
        from ..io.opensim import opensim_names

        return (["time"] if time_name else []) + opensim_names(model, names)
    if options is not None and options.names == "joints":
        joints = [j[0] for j in user_joints(model)]

        def rename(c):
            m = _PER_JOINT.match(c)
            if m and int(m.group(2)) <= len(joints):
                return f"{m.group(1)}_{joints[int(m.group(2)) - 1]}"
            return c

        names = [rename(c) for c in names]
    return ([time_name] if time_name else []) + names


def opensim_columns(columns: ColumnMap, model: Model) -> ColumnMap:
    """An OpenSim table's default names: q by coordinate (= joint) name (qd, qdd as
    ``<joint>_u``, ``<joint>_dudt``), tau as
    ``<joint>_moment`` / ``<joint>_force`` (what OpenSim's inverse dynamics writes), unless
    ``columns`` maps them otherwise."""
    from dataclasses import replace

    from ..io.opensim import force_suffix

    templates = dict(columns.templates)
    templates.setdefault("q", "{joint}")
    templates.setdefault("qd", "{joint}_u")
    templates.setdefault("qdd", "{joint}_dudt")
    renames = dict(columns.renames)
    if "tau" not in templates:
        for i, (j, _, kind, k) in enumerate(user_joints(model)):
            if kind == "scalar":
                renames.setdefault(f"tau{i + 1}", f"{j}_{force_suffix(model.kinds[k])}")
    return replace(columns, templates=templates, renames=renames)


def fext_for(table: InputTable, rows: Rows, q=None):
    """The kernel's loads (rows, n, 6) for the table's load columns at ``q`` (default the
    rows' q), or None without loads."""
    if not table.loads:
        return None
    from ..io import loads as load_columns

    q = rows["q"] if q is None else q
    q = table.model.coordinates.kernel_rows(q)[0]  # the kernel joints' (q itself if trivial)
    return load_columns.fext(table.model, table.loads, rows.groups, q, rows["base_pose"])


def refuse_floating(model: Model, command: str):
    """A one-line error for a command that does not handle a floating base (rather than an
    answer for a fixed one)."""
    if model.floating:
        raise RneaError(
            f"rnea {command} does not handle a floating base yet ({model.name} "
            "has one); rnea torques does",
            model.source or None,
        )


def base_groups(model: Model, which=None) -> tuple:
    """The input groups a floating model's jobs require (none for a fixed base): ``which``
    of base_pose, base_twist, base_dtwist (default all)."""
    from ..io.columns import BASE_GROUPS

    return tuple(which if which is not None else BASE_GROUPS) if model.floating else ()


#: How the base velocity columns are meant (``base_velocity``).
BASE_VELOCITIES = ("body", "mujoco")


def base_for(table: InputTable, rows: Rows, velocity: str | None = None):
    """The rows' :class:`rnea.BaseState` from the base columns (None for a fixed base); a
    quaternion whose norm is off 1 by more than 1e-6 is an error naming its line and row.

    ``velocity`` (default the table's ``options.base_velocity``)
    "body": base_w*, base_v* are the body twist (w_b, v_b) in {b}, base_d* its
    derivative. "mujoco": they are a free joint's qvel and qacc, base_v* the velocity of
    {b}'s origin in the world and base_w* the angular velocity in {b}, base_dv*, base_dw*
    their time derivatives; converted (docs/tables.md): v_b = R^T v_s and
    dv_b = R^T a_s - w_b x v_b, w_b and dw_b as they are."""
    if not table.model.floating:
        return None
    from ..kernel.dynamics import BaseState

    if velocity is None:
        velocity = table.options.base_velocity
    pose = rows["base_pose"]
    if pose is None:  # a command that needs no pose (bias)
        return BaseState(None, rows["base_twist"], rows["base_dtwist"])
    table.check_unit(rows, pose[:, 3:], "base quaternion (base_qw, base_qx, base_qy, base_qz)")
    twist, dtwist = rows["base_twist"], rows["base_dtwist"]
    if velocity == "mujoco" and twist is not None:  # gravity, mass-matrix read no twist
        from ..io.loads import quaternion_matrix

        R = quaternion_matrix(pose[:, 3:])
        w = twist[:, :3]
        v_b = np.einsum("nji,nj->ni", R, twist[:, 3:])
        if dtwist is not None:  # forward reads no base acceleration
            dv_b = np.einsum("nji,nj->ni", R, dtwist[:, 3:]) - np.cross(w, v_b)
            dtwist = np.concatenate([dtwist[:, :3], dv_b], axis=1)
        twist = np.concatenate([w, v_b], axis=1)
    elif velocity not in BASE_VELOCITIES:
        raise RneaError(
            f"`base_velocity`: expected one of {', '.join(BASE_VELOCITIES)}, got {velocity!r}",
            params=("base_velocity",),
        )
    # A pose read only for the conversion is not handed on (the command takes none).
    return BaseState(None if table.pose_for_velocity else pose, twist, dtwist)


def ftip_for(rows: Rows, ftip_const):
    if rows["ftip"] is not None:
        return rows["ftip"]
    return ftip_const


__all__ = [
    "ANGULAR",
    "BASE_VELOCITIES",
    "DUMP_DIR_FILES",
    "DUMP_FILES",
    "JOINT_TORQUES_FILE",
    "JOINT_TORQUE_PARTS",
    "NAMES",
    "QUATERNION_TOLERANCE",
    "TIME_UNITS",
    "InputTable",
    "Rows",
    "TableOptions",
    "angular_columns",
    "base_for",
    "base_groups",
    "check_extra_columns",
    "check_ftip",
    "check_outputs",
    "dump_headers",
    "fext_for",
    "ftip_for",
    "joint_count",
    "opensim_columns",
    "output_header",
    "refuse_coordinates",
    "refuse_floating",
    "to_degrees",
    "with_time",
]
