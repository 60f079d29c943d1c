"""The torques job (``rnea torques``): table in, tau out, and the per-link dump tables.

The trajectory is read chunk by chunk (:class:`rnea.jobs.table.InputTable`), the kernel runs
on each chunk and the results are appended to the output tables, all committed together at
the end (nothing is left behind by a run that fails).
"""

from __future__ import annotations

import contextlib
import os

import numpy as np

from .. import kernel
from ..errors import RneaError
from ..io import reader
from ..io.columns import ColumnMap, output_columns
from ..io.outputs import OutputSet, is_special
from ..io.progress import Prefetch, Progress
from ..io.writer import MemoryOutput, TableWriter
from ..kernel import dynamics
from ..kernel.terms import joint_torque_parts
from ..model import Model
from .table import (
    DEGREES_ANGLE,
    DEGREES_LIMIT_FACTOR,
    DEGREES_WHOLE,
    DUMP_DIR_FILES,
    JOINT_TORQUE_PARTS,
    JOINT_TORQUES_FILE,
    READ_AHEAD,
    DegreesCheck,
    InputTable,
    Rows,
    TableOptions,
    base_for,
    base_groups,
    check_ftip,
    check_outputs,
    dump_headers,
    fext_for,
    ftip_for,
    output_header,
    takes_options,
    with_time,
)


class TorquesRun(int):
    """What :func:`torques` returns: the number of rows processed (an ``int``), with
    ``residual``, a floating base's RMS residual over the rows (a dict: ``rms_force`` N,
    ``rms_moment`` N m, ``weight`` m_total |g| N, ``rows``; None for a fixed base; see
    :func:`residual_line`), and ``warnings``, the derivation's noise warnings and, as
    :class:`rnea.jobs.differentiate.Note`, what it chose (a list of lines)."""

    residual: dict | None
    warnings: list

    def __new__(cls, rows: int, residual: dict | None = None, warnings=()):
        self = super().__new__(cls, rows)
        self.residual = residual
        self.warnings = list(warnings)
        return self

    @property
    def rows(self) -> int:
        return int(self)


@takes_options
def torques(
    model: Model,
    source,
    dest="-",
    *,
    dump_dir=None,
    columns: ColumnMap | None = None,
    ftip=None,
    precision: int | None = None,
    allow_nonfinite: bool = False,
    threads: int | None = None,
    derive=None,
    progress: bool | None = None,
    rows_hint: int | None = None,
    ignore_extra: bool = False,
    loads=(),
    external_loads=None,
    contacts=None,
    residual: dict | None = None,
    base_velocity: str = "body",
    mimic_torques: bool = False,
    warnings: list | None = None,
    options: TableOptions | None = None,
) -> TorquesRun:
    """``rnea torques``: read q, qd, qdd (and ftip columns), write t, tau1..taun.

    ``rows_hint``: accepted for the callers that pass it (every chunk runs the compiled
    core now, whatever the size of the job).

    ``derive`` (a :class:`rnea.jobs.differentiate.Derivation`): read only t and q, and take
    qd and qdd from them (see :func:`with_derivatives`); a floating base: also only the
    pose, the body twist and its derivative derived from it on SE(3)
    (:func:`rnea.jobs.differentiate.derive_base`); the result's ``warnings`` has the
    derivation's noise warning, if any (:func:`rnea.jobs.differentiate.noise_check`), and
    what it chose (``warnings``, a list, also gets them, for older callers).

    ``ftip`` is a constant tip wrench (6,) used when the table has no ftip columns (finite
    unless ``allow_nonfinite``). ``ignore_extra``: read a table with columns for joints past
    the robot's (q7 for 6 joints), which is otherwise an error. ``loads``: ``NAME=LINK``
    strings or :class:`rnea.io.loads.Load` (see :mod:`rnea.io.loads`), read per row.
    ``contacts``: a floating base's contacts (``NAME=LINK[:x,y,z]`` strings,
    :class:`rnea.Contact` objects or a :class:`rnea.jobs.contacts.ContactSetup`): the
    output then has the contact wrenches after base_mx..base_fz, tau with them, the
    remaining residual and contact_ok (see :mod:`rnea.jobs.contacts`).
    ``external_loads``: an OpenSim ExternalLoads file (a path, or
    :class:`rnea.io.external_loads.ExternalLoads`): its loads, at the rows' times, added to
    them (the table needs a time column; a note in ``warnings`` says how the times met).
    With ``dump_dir``, also writes the per-link tables of :data:`DUMP_FILES` and
    :data:`JOINT_TORQUES_FILE` (tau = tau_rb + tau_armature + tau_viscous + tau_coulomb
    + tau_offset, columns tau_rb1..n, tau_armature1..n, ...). Returns the number of rows
    processed.

    Mimic and ball joints (non-trivial ``model.coordinates``): the table holds the
    independent joints' columns (:func:`rnea.io.columns.joint_columns`) and the output
    their generalised forces, tau_u = P^T tau_k (a master's torque includes its mimics';
    a ball's moment NAME_mx..NAME_mz), as :func:`rnea.inverse_dynamics` gives them;
    ``mimic_torques``: also each mimic joint's own torque, column tau_{its name}, after
    the others (:func:`mimic_columns`). Their dump tables are the kernel links' (a ball's
    virtual links among them, numbered as the kernel's), and joint_torques.csv has each
    part as the coordinates' forces, P^T of the kernel joints' (tau_rb1, tau_rb_NAME_mx
    for a ball, ...: they add up to tau).

    A floating base (``model.floating``): the table must also hold the columns of
    :data:`rnea.io.columns.BASE_GROUPS` (pose, body twist, its derivative), and the output
    has base_mx..base_fz, the residual wrench on {b} in {b}, before tau1..taun (the dump
    tables get the base as link 0); the result's ``residual`` is the RMS over the rows of
    the residual force |f| (N) and moment |m| (N m), as ``rms_force``, ``rms_moment``, and
    ``weight`` (m_total |g|, N) and ``rows`` (``residual``, a dict, is also filled with
    them, for older callers). ``base_velocity``: "body" (the columns
    are the body twist and its derivative) or "mujoco" (a free joint's qvel and qacc, see
    :func:`rnea.jobs.table.base_for`). ``options``: units, range, ``every`` and output names
    (:class:`rnea.jobs.table.TableOptions`); the time is converted to seconds before qd and
    qdd are derived.

    Chunk k+1 is read while chunk k is computed and chunk k-1 written (each in a thread of
    its own). ``progress``: a bar on stderr (None: when stderr is a terminal). Returns a
    :class:`TorquesRun`: the rows processed, the residual and the warnings.
    """
    from ..io.columns import BASE_OUTPUT

    n = model.n
    trivial = model.coordinates.trivial
    if mimic_torques and not model.coordinates.mimics:
        raise RneaError(
            f"`mimic_torques`: {model.name} has no mimic joints", params=("mimic_torques",)
        )
    if base_velocity != "body" and not model.floating:
        raise RneaError(
            f"`base_velocity` is for a floating base; {model.name} has a fixed one",
            params=("base_velocity",),
        )
    ftip = check_ftip(ftip, allow_nonfinite)
    outputs = [dest] + ([os.path.join(dump_dir, f) for f in DUMP_DIR_FILES] if dump_dir else [])
    check_outputs(model, source, outputs)
    if derive is not None and base_velocity != "body":
        raise RneaError(
            "`base_velocity` mujoco reads given base velocity columns; with "
            "`derive` the base twist is derived from the pose instead",
            params=("base_velocity", "derive"),
        )
    table = InputTable(
        model,
        source,
        (("q",) if derive else ("q", "qd", "qdd"))
        + base_groups(model, ("base_pose",) if derive else None),
        ("ftip",),
        columns=columns,
        allow_nonfinite=allow_nonfinite,
        ignore_extra=ignore_extra,
        loads=loads,
        options=options,
        derive_hint=True,
    )
    plan = None
    if contacts:
        from . import contacts as contact_job

        try:
            plan = contact_job.setup(contacts)
            contact_job.prepare(plan, model, table, dump_dir=dump_dir, mimic_torques=mimic_torques)
        except BaseException:
            table.close()
            raise
    tcol = [table.time_name] if table.time_name else []
    nb = 6 if model.floating else 0  # the base's columns before tau
    header = output_header(
        model,
        list(BASE_OUTPUT[:nb])
        + ([] if plan is None else plan.wrench_columns())
        + output_columns(model, "tau")
        + (mimic_columns(model) if mimic_torques else [])
        + ([] if plan is None else plan.after_columns()),
        dest,
        options,
        table.time_name,
    )
    if (
        dump_dir is None
        and plan is None
        and external_loads is None
        and derive is None
        and _by_columns(model, table, dest)
    ):
        try:
            done = _columns_torques(model, table, dest, header, ftip, precision, threads, progress)
        except BaseException:
            table.close()
            raise
        if done is not None:
            table.close()
            return done
    total = 0
    made_dir = False
    sums = np.zeros(2)  # sum over rows of |f|^2 and |m|^2 of the base residual
    if dump_dir is not None:  # 30 numbers out per number in: fewer, larger writes
        table.reader.chunk_bytes = 4 * reader.CHUNK_BYTES
    # Read ahead: up to READ_AHEAD chunks wait, so the parser goes on while we compute and
    # write.
    said: list = []
    chunks = Prefetch(with_derivatives(table, derive, said), depth=READ_AHEAD)
    compiled = None  # the compiled core, for every chunk
    bar = Progress("rnea torques", progress)
    try:
        measured = _external_loads(model, external_loads, table)
        if dump_dir is not None:
            made_dir = _make_dump_dir(dump_dir)
        with OutputSet() as out:
            tau_w = out.add(TableWriter(dest, header, precision))
            dumps = {}
            if dump_dir is not None:
                for fname, header in dump_headers(n, model.floating).items():
                    dumps[fname] = out.add(
                        TableWriter(os.path.join(dump_dir, fname), tcol + header, precision)
                    )
                dumps[JOINT_TORQUES_FILE] = out.add(
                    TableWriter(
                        os.path.join(dump_dir, JOINT_TORQUES_FILE),
                        tcol
                        + [
                            c for p in JOINT_TORQUE_PARTS for c in output_columns(model, f"tau_{p}")
                        ],
                        precision,
                    )
                )
            for rows in chunks:
                f = ftip_for(rows, ftip)
                fe = fext_for(table, rows)
                if measured is not None:
                    fe = _add_external(measured, table, rows, fe)
                base = base_for(table, rows, base_velocity)
                if dumps:
                    r = newton_euler_rows(model, rows, f, threads, compiled, fe, base)
                    dumps["twists.csv"].write(with_time(rows, r.V))
                    dumps["accelerations.csv"].write(with_time(rows, r.Vdot))
                    dumps["wrenches.csv"].write(with_time(rows, r.F))
                    dumps["transforms.csv"].write(with_time(rows, r.T))
                    if trivial:
                        # newton_euler is the rigid body alone; the joint terms are added
                        # here, in the order inverse_dynamics adds them: the same tau.
                        parts = joint_torque_parts(model, rows["qd"], rows["qdd"])
                        tau = r.tau.copy()
                        tau[:, nb:] += parts["armature"] + (
                            (parts["viscous"] + parts["coulomb"]) + parts["offset"]
                        )
                    else:  # tau as without a dump; the parts as the coordinates' forces
                        tau = dynamics.inverse_dynamics(
                            model, rows["q"], rows["qd"], rows["qdd"], f, fext=fe,
                            threads=threads, base=base, mimic_torques=mimic_torques,
                            compiled=compiled,
                        )  # fmt: skip
                        if mimic_torques:
                            tau = np.concatenate(tau, axis=1)
                        c = model.coordinates
                        qd_k = c.kernel_velocities(rows["qd"])
                        qdd_k = c.kernel_accelerations(rows["qd"], rows["qdd"])
                        parts = {
                            p: c.user_forces(x)
                            for p, x in joint_torque_parts(r.kernel_model, qd_k, qdd_k).items()
                        }
                    parts["rb"] = r.tau[:, nb:]
                    dumps[JOINT_TORQUES_FILE].write(
                        with_time(rows, np.column_stack([parts[p] for p in JOINT_TORQUE_PARTS]))
                    )
                elif plan is not None:  # the contact wrenches, tau with them, what remains
                    tau = contact_job.rows(plan, model, table, rows, f, fe, base, threads)
                elif trivial:
                    tau = dynamics.inverse_dynamics(
                        model,
                        rows["q"],
                        rows["qd"],
                        rows["qdd"],
                        f,
                        fext=fe,
                        threads=threads,
                        compiled=compiled,
                        base=base,
                    )
                else:  # the coordinates' tau_u = P^T tau_k, and the mimics' own
                    tau = dynamics.inverse_dynamics(
                        model, rows["q"], rows["qd"], rows["qdd"], f, fext=fe, threads=threads,
                        base=base, mimic_torques=mimic_torques,
                    )  # fmt: skip
                    if mimic_torques:
                        tau = np.concatenate(tau, axis=1)
                if nb:
                    sums += [(tau[:, 3:6] ** 2).sum(), (tau[:, :3] ** 2).sum()]
                tau_w.write(with_time(rows, tau))
                total += tau.shape[0]
                bar.update(*table.reader.progress)
    except BaseException:
        if made_dir:  # a failed run leaves nothing behind, not even an empty directory
            with contextlib.suppress(OSError):
                os.rmdir(dump_dir)
        raise
    finally:
        chunks.close()
        bar.close()
        table.close()
    found = None
    if model.floating:
        rms = np.sqrt(sums / max(total, 1))
        found = dict(
            rms_force=float(rms[0]),
            rms_moment=float(rms[1]),
            rows=total,
            weight=float(model.total_mass() * np.linalg.norm(model.gravity)),
        )
        if residual is not None:
            residual.update(found)
    if measured is not None:
        from .differentiate import Note

        said.append(Note(measured.note()))
    if plan is not None:
        said.extend(contact_job.notes(plan))
    if warnings is not None:
        warnings.extend(said)
    return TorquesRun(total, found, said)


#: Batches of columns decoded ahead of the one computed (each some MB of fresh memory).
COLUMN_READ_AHEAD = 2


class _NotPlain(Exception):
    """The table is one the general path reads with a word (a warning) or with loads: the
    column path leaves it to that path."""


def _by_columns(model: Model, table: InputTable, dest) -> bool:
    """Whether a run may take the column path (:func:`_columns_torques`): a Parquet (or
    in-memory) table of a fixed-base robot without mimic or ball joints, read whole, its
    angles in radians, no loads; its output a file put in place at the end (on stdout, a
    device or in memory the rows would be out before the path could give way)."""
    reader_ = table.reader
    return (
        reader_.parquet
        and model.coordinates.trivial
        and not model.floating
        and model.loops is None
        and not table.loads
        and not table.options.filters
        and not table.degrees
        and isinstance(dest, (str, os.PathLike))
        and not isinstance(dest, MemoryOutput)
        and str(dest) != "-"
        and not is_special(dest)
    )


class _Looks:
    """What :class:`rnea.jobs.table.DegreesCheck` would say of a table, from the largest
    |x| of each column (``peak``, as the compiled core's column call accumulates it) and
    the angles themselves until one has a fraction: :meth:`add` is False as soon as the
    check might warn (a joint past three turns, or past 3 times its limit; whole-number
    angles to the end): the column path then gives the table to the general path, which
    says it."""

    def __init__(self, model: Model, table: InputTable):
        self.check = DegreesCheck(model, table.names)
        self.q = [table.names["q"][j] for j in self.check.angular]
        self.v = model.n + np.asarray(self.check.angular_v, dtype=int)  # qd's in peak
        self.peak = np.zeros(len(self.q))
        self.whole = bool(self.q)

    def add(self, peak, cols) -> bool:
        c = self.check
        self.peak = np.fmax(self.peak, peak[c.angular])
        if (self.peak > DEGREES_ANGLE).any() or (self.peak > DEGREES_LIMIT_FACTOR * c.reach).any():
            return False
        if (peak[self.v] > DEGREES_LIMIT_FACTOR * c.limits).any():
            return False
        with np.errstate(invalid="ignore"):
            for name in self.q if self.whole else ():
                x = cols[name]
                self.whole = all(
                    bool(np.all((y == np.round(y)) | ~np.isfinite(y))) for y in (x[:1000], x)
                )
                if not self.whole:
                    break
        return True

    def finish(self) -> bool:
        return not (self.whole and self.peak.size and self.peak.max() >= DEGREES_WHOLE)


def _columns_torques(model, table, dest, header, ftip, precision, threads, progress):
    """:func:`torques` of a table :func:`_by_columns` admits, read column by column: each
    batch of Parquet columns goes to the compiled core where pyarrow decoded it (the core
    checks them as it reads), the torques come out as columns, written without a copy
    beside the time column as read; the same bits as the general path. None (nothing
    written) where the general path would say something of the table (it then reads it,
    and says it)."""
    from ..kernel import core

    reader_ = table.reader
    names, tname, n = table.names, table.time_name, model.n
    wanted = list(
        dict.fromkeys(([tname] if tname else []) + [c for g in names.values() for c in g])
    )
    workers = dynamics.worker_count(threads)
    vdot0 = np.ascontiguousarray(model.vdot0)
    tip = None if ftip is None else np.ascontiguousarray(ftip, dtype=np.float64).reshape(6)
    looks = _Looks(model, table)
    total = 0
    bar = Progress("rnea torques", progress)
    batches = Prefetch(reader_.parquet_columns(wanted), depth=COLUMN_READ_AHEAD)
    try:
        with OutputSet() as out:
            tau_w = out.add(TableWriter(dest, header, precision))
            for start, rows, cols in batches:
                if "ftip" in names:
                    tips = [cols[c] for c in names["ftip"]]
                else:  # a constant wrench (zero without one), a column of stride 0
                    const = np.zeros(6) if tip is None else tip
                    tips = [np.broadcast_to(const[e : e + 1], (rows,)) for e in range(6)]
                inputs = [cols[c] for g in ("q", "qd", "qdd") for c in names[g]] + tips
                inputs += [cols[tname]] if tname else []  # scanned only: finite or not
                peak = np.zeros(len(inputs))
                bad = np.zeros(len(inputs), dtype=np.int64)
                tau = np.empty((model.nv, rows))  # the torques' columns
                core.newton_euler_columns(
                    model, rows, inputs, vdot0, None, tau.T, peak, bad, workers
                )
                if bad.any():
                    # The first value not finite named as the reader names it; let through,
                    # the peaks of its rows are not known: the general path reads the table.
                    if not reader_.allow_nonfinite:
                        reader_.check_finite(start, rows, cols)
                    raise _NotPlain
                if not looks.add(peak, cols):
                    raise _NotPlain
                if model.has_joint_terms:
                    _add_joint_terms(model, inputs[n : 2 * n], inputs[2 * n : 3 * n], tau)
                tau_w.write(([cols[tname]] if tname else []) + list(tau))
                total += rows
                bar.update(*reader_.progress)
            if not looks.finish():
                raise _NotPlain
    except _NotPlain:
        return None
    finally:
        batches.close()
        bar.close()
    return TorquesRun(total)


def _add_joint_terms(model: Model, qd: list, qdd: list, tau: np.ndarray):
    """tau (n, rows), the rigid-body torques' columns, plus the joints' own terms, by the
    operations of :func:`rnea.inverse_dynamics` on the same (rows, n) blocks of qd and qdd
    (``qd``, ``qdd``: their n columns), so the same bits."""
    step = max(1, dynamics.JOINT_TERMS_VALUES // model.n)
    for a in range(0, tau.shape[1], step):
        r = slice(a, a + step)
        joint = dynamics.joint_friction(model, np.column_stack([c[r] for c in qd]))
        if model.armature.any():  # else an exact zero, left out
            joint = model.armature * np.column_stack([c[r] for c in qdd]) + joint
        tau[:, r] += joint.T


def _external_loads(model: Model, external_loads, table: InputTable):
    """An :class:`rnea.io.external_loads.Alignment` of ``external_loads`` (a path or a
    read file) on ``model`` (None without); a table without a time column is an error."""
    if external_loads is None:
        return None
    from ..io import external_loads as opensim_loads

    if isinstance(external_loads, (str, os.PathLike)):
        external_loads = opensim_loads.read(external_loads)
    bodies = opensim_loads.resolve(external_loads, model)
    if not table.time_name:
        raise RneaError(
            "no time column: the loads of `external_loads` "
            f"({os.path.basename(external_loads.source)}) are taken at the rows' times (a "
            "column t or time)",
            table.source,
            "header",
            params=("external_loads",),
        )
    align = opensim_loads.Alignment(external_loads)
    align.bodies = bodies
    return align


def _add_external(measured, table: InputTable, rows: Rows, fe):
    """``fe`` (None, or the kernel's loads of the chunk) plus the external loads of
    ``measured`` (an Alignment) at the chunk's times and poses; counts the rows."""
    from ..io import external_loads as opensim_loads

    loads = measured.loads
    reader = table.reader

    def where(r):
        k = rows.file_row(r)
        return f"row {k + 1}" if reader.parquet else f"line {reader.line_of_row(k)} (row {k + 1})"

    opensim_loads.check_times(loads, rows.t, table.source, where)
    q = table.model.coordinates.kernel_rows(rows["q"])[0]
    more = opensim_loads.fext(table.model, loads, measured.bodies, rows.t, q, rows["base_pose"])
    measured.rows += rows.t.size
    measured.exact += int(loads.on_samples(rows.t).sum())
    return more if fe is None else fe + more


def mimic_columns(model: Model) -> list[str]:
    """The columns ``mimic_torques`` adds: tau_{name} per mimic joint, in kernel order."""
    return [f"tau_{model.joint_names[m.joint]}" for m in model.coordinates.mimics]


def residual_line(stats: dict, name: str | None = None) -> str:
    """The line ``rnea torques`` prints on stderr after a floating-base run: the RMS residual
    force relative to the weight, the moment relative to the weight times 1 m (absolute
    values without gravity). ``name``: the file's, after ``residual:`` (batches)."""
    rows = f"({stats['rows']} row{'s' if stats['rows'] != 1 else ''})"
    w = stats["weight"]
    head = "rnea: residual: " + (f"{name}: " if name else "")
    if not w > 0:
        return (
            f"{head}RMS force {stats['rms_force']:.3g} N, RMS moment "
            f"{stats['rms_moment']:.3g} N m (no gravity: no weight to compare) {rows}"
        )
    return (
        f"{head}RMS force {100 * stats['rms_force'] / w:.3g}% of the weight, "
        f"RMS moment {100 * stats['rms_moment'] / w:.3g}% of weight·m "
        f"(weight {w:.4g} N) {rows}"
    )


def newton_euler_rows(model: Model, rows: Rows, ftip, threads, compiled, fext=None, base=None):
    """:func:`rnea.kernel.dynamics.newton_euler` on a chunk, in the layout of the dump tables:
    T (N, 12 n) as [R | p] rows, V, Vdot, F (N, 6 n), link by link; each column a
    contiguous array (views of the kernel's output, no copies). A floating base: n + 1
    links, the base first, and tau (N, 6 + n). Mimic or ball joints: the kernel's n links
    (``kernel_model`` the model they are of), tau the coordinates' P^T tau_k, the rows
    mapped as inverse dynamics maps them (:func:`rnea.kernel.reduced.newton_euler_rows`)."""
    from types import SimpleNamespace

    from ..kernel import reduced

    if model.coordinates.trivial:
        _, q, qd, qdd, ftip, vdot0 = kernel.prepare(
            model, rows["q"], rows["qd"], rows["qdd"], ftip, True
        )
        fext = kernel.checked_loads(model, fext, q.shape[0])
        b = kernel.checked_base(model, base, q.shape[0], vdot0)
        args = (ftip, vdot0, True, compiled, threads, fext, b)
        tau, T, V, Vd, F = kernel.run(model, q, qd, qdd, *args)
    else:
        tau, _, T, V, Vd, F = reduced.newton_euler_rows(
            model, rows["q"], rows["qd"], rows["qdd"], ftip, base=base, fext=fext,
            threads=threads, compiled=compiled,
        )  # fmt: skip
    N = tau.shape[0]
    T, V, Vd, F = (x.reshape(-1, N).T for x in (T, V, Vd, F))
    K = reduced.kernel_model(model)
    return SimpleNamespace(tau=tau, T=T, V=V, Vdot=Vd, F=F, kernel_model=K)


def with_derivatives(table: InputTable, derive, warnings=None):
    """The table's chunks, with qd and qdd derived when ``derive`` is given (see
    :func:`rnea.jobs.differentiate.derived_chunks`: measured qd used when present)."""
    if derive is None:
        yield from table
        return
    from .differentiate import derived_chunks

    yield from derived_chunks(table, derive, warnings)


def _make_dump_dir(path) -> bool:
    """Create the dump directory unless it exists; True if it was created."""
    if os.path.isdir(path):
        return False
    parent = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(parent):
        raise RneaError(f"cannot create the dump directory: {parent} does not exist", str(path))
    try:
        os.mkdir(path)
    except OSError as exc:
        raise RneaError(f"cannot create the dump directory: {exc.strerror}", str(path)) from None
    return True


__all__ = [
    "TorquesRun",
    "mimic_columns",
    "newton_euler_rows",
    "residual_line",
    "torques",
    "with_derivatives",
]
