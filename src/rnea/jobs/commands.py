"""Streaming table jobs for the dynamics terms: mass-matrix, gravity, bias, tip-forces,
forward and simulate.

Each reads its input table chunk by chunk (:class:`rnea.jobs.table.InputTable`), computes on
the chunk with :mod:`rnea.kernel.terms` and appends to one output table, committed only when the
whole run has succeeded. A time column in the input is copied through as the first output
column, as ``rnea torques`` does.
"""

from __future__ import annotations

import numpy as np

from .. import kernel
from ..errors import RneaError, TrajectoryError
from ..io.columns import BASE_OUTPUT, BASE_WRENCH, ColumnMap, output_columns
from ..io.outputs import OutputSet
from ..io.writer import TableWriter
from ..kernel import terms as derived
from ..model import Model
from .table import (
    InputTable,
    Rows,
    TableOptions,
    angular_columns,
    base_for,
    base_groups,
    check_ftip,
    check_outputs,
    fext_for,
    ftip_for,
    output_header,
    refuse_coordinates,
    refuse_floating,
    takes_options,
    to_degrees,
    with_time,
)


def mass_matrix_header(n: int, floating: bool = False, separated: bool = False) -> list[str]:
    """M11, M12, ..., Mnn (row-major); M1_10 style from 10 joints on, to stay unambiguous.
    A floating base: (n + 6)^2 entries M1_1 .. M{n+6}_{n+6}, always with the separator,
    indices 1..6 the base's (w_x, w_y, w_z, v_x, v_y, v_z) and 7..n+6 the joints.

    Mimic or ball joints: n is the velocity coordinates nv (a ball's w_x, w_y, w_z three
    of them, a mimic joint none), indexed in their order; ``separated`` (a robot with a
    ball joint) writes the separator always (M1_1), as an index is then no joint's."""
    if floating:
        return [f"M{i}_{j}" for i in range(1, n + 7) for j in range(1, n + 7)]
    sep = "_" if n >= 10 or separated else ""
    return [f"M{i}{sep}{j}" for i in range(1, n + 1) for j in range(1, n + 1)]


def joint_header(prefix: str, n: int) -> list[str]:
    return [f"{prefix}{i}" for i in range(1, n + 1)]


def _floating_header(model: Model, prefix: str, base=BASE_OUTPUT, group="tau") -> list[str]:
    """The base's columns (a floating model's) then prefix1..prefixn (the coordinates'
    columns of ``group``, :func:`rnea.io.columns.output_columns`)."""
    return (list(base) if model.floating else []) + output_columns(model, prefix, group)


def _location(table: InputTable, row: int) -> str:
    """Where data row ``row`` (0-based) is in the input file, as the reader reports it."""
    if table.reader.parquet:
        return f"row {row + 1}"
    return f"line {row + 2} (row {row + 1})"


def _run_table(
    model: Model,
    source,
    dest,
    required,
    header,
    compute,
    *,
    options: TableOptions,
    check=None,
    loads=(),
    command="",
    floating_ok=False,
    optional=("ftip",),
    degrees_out=None,
    degrees_group="q",
) -> int:
    """Read ``required`` groups (and ftip if present), write ``header`` rows by ``compute``.

    ``compute(rows)`` returns (rows, len(header)); ``check(table)`` runs once the header is
    known. ``options``: the columns, checks, units and precision. ``degrees_out``: the
    output columns (a slice) that are angles or rates (of ``degrees_group``, q or qd: the
    columns of a ball joint differ), written in degrees with ``options.degrees``. Returns
    the number of rows.
    """
    if not floating_ok:
        refuse_floating(model, command)
    check_outputs(model, source, [dest])
    table = InputTable(
        model,
        source,
        required,
        optional,
        columns=options.columns,
        allow_nonfinite=options.allow_nonfinite,
        ignore_extra=options.ignore_extra,
        loads=loads,
        options=options,
    )
    total = 0
    try:
        if check is not None:
            check(table)
        with OutputSet() as out:
            writer = out.add(
                TableWriter(
                    dest,
                    output_header(model, header, dest, options, table.time_name),
                    options.precision,
                    in_degrees=table.degrees and bool(degrees_out),
                )
            )
            for rows in table:
                block = compute(table, rows)
                if degrees_out is not None and table.degrees:
                    block = np.array(block)
                    block[:, degrees_out] = to_degrees(
                        model, block[:, degrees_out], True, degrees_group
                    )
                writer.write(with_time(rows, block))
                total += block.shape[0]
    finally:
        table.close()
    return total


@takes_options
def mass_matrix(
    model: Model,
    source,
    dest="-",
    *,
    columns: ColumnMap | None = None,
    precision: int | None = None,
    allow_nonfinite: bool = False,
    threads: int | None = None,
    ignore_extra: bool = False,
    options: TableOptions | None = None,
) -> int:
    """``rnea mass-matrix``: q columns in; M11..Mnn (row-major, armature included) out; a
    floating base: the (n + 6)^2 entries, base first (:func:`mass_matrix_header`), which do
    not depend on the base's pose (M is in {b}). Mimic or ball joints: the nv x nv matrix
    of the velocity coordinates, P^T M P."""
    coords = model.coordinates
    nv = model.nv if coords.trivial else coords.nv + (6 if model.floating else 0)

    def compute(table, rows):
        return derived.mass_matrix(model, rows["q"], threads=threads).reshape(-1, nv * nv)

    return _run_table(
        model,
        source,
        dest,
        ("q",),
        mass_matrix_header(
            model.n if coords.trivial else coords.nv, model.floating, bool(coords.balls)
        ),
        compute,
        floating_ok=True,
        command="mass-matrix",
        options=options,
    )


@takes_options
def gravity(
    model: Model,
    source,
    dest="-",
    *,
    columns: ColumnMap | None = None,
    precision: int | None = None,
    allow_nonfinite: bool = False,
    threads: int | None = None,
    ignore_extra: bool = False,
    options: TableOptions | None = None,
) -> int:
    """``rnea gravity``: q columns in; g1..gn = ID(q, 0, 0) out. A floating base: its pose
    columns too, and base_mx..base_fz (the residual at rest, in {b}) before g1..gn."""

    def compute(table, rows):
        return derived.gravity_torques(
            model, rows["q"], base=base_for(table, rows), threads=threads
        )

    return _run_table(
        model,
        source,
        dest,
        ("q", *base_groups(model, ("base_pose",))),
        _floating_header(model, "g"),
        compute,
        floating_ok=True,
        command="gravity",
        options=options,
    )


@takes_options
def bias(
    model: Model,
    source,
    dest="-",
    *,
    columns: ColumnMap | None = None,
    precision: int | None = None,
    allow_nonfinite: bool = False,
    threads: int | None = None,
    ignore_extra: bool = False,
    options: TableOptions | None = None,
) -> int:
    """``rnea bias``: q, qd columns in; c1..cn = ID(q, qd, 0) without gravity out. A floating
    base: its body twist columns too (base_w*, base_v*), and base_mx..base_fz before c1..cn
    (the base's acceleration zero)."""

    def compute(table, rows):
        return derived.bias_torques(
            model, rows["q"], rows["qd"], base=base_for(table, rows), threads=threads
        )

    return _run_table(
        model,
        source,
        dest,
        ("q", "qd", *base_groups(model, ("base_twist",))),
        _floating_header(model, "c"),
        compute,
        floating_ok=True,
        command="bias",
        options=options,
    )


def _require_ftip(ftip):
    def check(table):
        if "ftip" not in table.names and ftip is None and not table.loads:
            names = table.columns.group("ftip")
            raise TrajectoryError(
                f"no tip wrench: expected columns {', '.join(names)} or the "
                "option `ftip` MX MY MZ FX FY FZ (or loads, `loads`)",
                table.source,
                "header",
                params=("ftip", "loads"),
            )

    return check


@takes_options
def tip_forces(
    model: Model,
    source,
    dest="-",
    *,
    ftip=None,
    columns: ColumnMap | None = None,
    precision: int | None = None,
    allow_nonfinite: bool = False,
    threads: int | None = None,
    ignore_extra: bool = False,
    loads=(),
    options: TableOptions | None = None,
) -> int:
    """``rnea tip-forces``: q and ftip columns (or a constant ``ftip``) in; tau = J^T F_tip
    out; with ``loads``, minus J_i^T Fext_i for each load (the static torques that hold
    them, gravity off).

    A floating base: the nv = 6 + n rows of J^T F_tip, base first (base_mx..base_fz: the
    tip wrench carried to {b}, in {b}, then tau1..taun); J^T F_tip does not depend on the
    base pose, which is read (base_x..base_qz) only with ``loads`` (they are in {s})."""
    ftip = check_ftip(ftip, options.allow_nonfinite)

    def compute(table, rows):
        fe = fext_for(table, rows)
        f = ftip_for(rows, ftip)
        if fe is None:
            return derived.tip_torques(model, rows["q"], f, threads=threads)
        # The loads are on kernel links: at the kernel joints' rows (q itself if trivial),
        # then P^T for mimic or ball joints.
        q_k = model.coordinates.kernel_rows(rows["q"])[0]
        z = np.zeros_like(q_k)
        _, q, qd, qdd, f, vdot0 = kernel.prepare(model, q_k, z, z, f, False)
        b = None
        if model.floating:  # at rest, gravity off: only the pose (placing the loads)
            b = kernel.checked_base(model, base_for(table, rows), q.shape[0], vdot0)
        tau = kernel.run(
            model,
            q,
            qd,
            qdd,
            f,
            vdot0,
            False,
            None,
            threads,
            kernel.checked_loads(model, fe, q.shape[0]),
            b,
        )[0]
        if model.coordinates.trivial:
            return tau
        from ..kernel import reduced

        return reduced.forces(model, tau)

    pose = base_groups(model, ("base_pose",)) if loads else ()
    return _run_table(
        model,
        source,
        dest,
        ("q", *pose),
        _floating_header(model, "tau"),
        compute,
        floating_ok=True,
        check=_require_ftip(ftip),
        loads=loads,
        command="tip-forces",
        options=options,
    )


@takes_options
def forward(
    model: Model,
    source,
    dest="-",
    *,
    ftip=None,
    columns: ColumnMap | None = None,
    precision: int | None = None,
    allow_nonfinite: bool = False,
    threads: int | None = None,
    ignore_extra: bool = False,
    loads=(),
    options: TableOptions | None = None,
) -> int:
    """``rnea forward``: q, qd, tau (and ftip, and ``loads``) columns in; qdd1..qddn out,
    friction and armature included. A floating base: its pose and body twist columns too,
    and base_mx..base_fz (a wrench on {b} in {b}, default zero) if present; out
    base_dwx..base_dvz (the derivative of the body twist) before qdd1..qddn."""
    ftip = check_ftip(ftip, options.allow_nonfinite)

    def compute(table, rows):
        fe = fext_for(table, rows)
        tau = rows["tau"]
        if model.floating and rows[BASE_WRENCH] is not None:
            tau = np.concatenate([rows[BASE_WRENCH], tau], axis=1)
        qdd, ok, q = kernel.forward_rows(
            model,
            rows["q"],
            rows["qd"],
            tau,
            ftip_for(rows, ftip),
            True,
            threads,
            None,
            fe,
            base_for(table, rows),
        )
        bad = np.flatnonzero(~ok & np.isfinite(q).all(axis=1)) if not ok.all() else ()
        if len(bad):
            raise TrajectoryError(
                derived.not_positive_definite(model, "this row"),
                table.source,
                _location(table, rows.file_row(int(bad[0]))),
            )
        return qdd

    base_in = ("base_dwx", "base_dwy", "base_dwz", "base_dvx", "base_dvy", "base_dvz")
    return _run_table(
        model,
        source,
        dest,
        ("q", "qd", "tau", *base_groups(model, ("base_pose", "base_twist"))),
        _floating_header(model, "qdd", base_in, "qdd"),
        compute,
        floating_ok=True,
        optional=("ftip",) + ((BASE_WRENCH,) if model.floating else ()),
        loads=loads,
        command="forward",
        options=options,
        degrees_out=slice(6 if model.floating else 0, None),
        degrees_group="qd",
    )


@takes_options
def simulate(
    model: Model,
    source,
    dest="-",
    *,
    q0,
    qd0=None,
    dt: float = derived.DEFAULT_DT,
    ftip=None,
    columns: ColumnMap | None = None,
    precision: int | None = None,
    ignore_extra: bool = False,
    loads=(),
    base0=None,
    twist0=None,
    options: TableOptions | None = None,
    check_unit: bool = True,
    unit_names=("time_unit='{}'", "check_unit=False"),
) -> int:
    """``rnea simulate``: integrate from (q0, qd0) at the first time stamp under the tau rows.

    A floating base: ``base0`` its initial pose (x, y, z, qw, qx, qy, qz; default the
    identity) and ``twist0`` its body twist (default zero); see :func:`_simulate_floating`.

    Input: a time column and tau1..taun (and ftip columns, or a constant ``ftip``, and the
    columns of ``loads``), each row held until the next time stamp; output: t, q1..qn,
    qd1..qdn, qdd1..qddn at every stamp. A load without point columns acts at its link's
    origin where it is at the interval's first stamp (held, as tau is, over the interval).

    ``options`` (:class:`rnea.jobs.table.TableOptions`): with ``degrees``, ``q0``, ``qd0``
    and the q, qd, qdd written are in degrees for revolute joints; the time column is
    integrated in seconds (``time_unit``) and written as it is in the input. With
    ``check_unit`` and ``time_unit`` "s", stamps that look like ms, us or ns are refused as
    ``rnea derive`` refuses them (:func:`check_simulation_seconds`); ``unit_names``: how the message
    names the unit option and the way to say seconds ("{}" takes the unit).
    """
    from ..io import loads as load_columns

    unit_names = unit_names if check_unit and options.time_unit == "s" else None
    if model.floating or not model.coordinates.trivial:
        return _simulate_floating(
            model,
            source,
            dest,
            q0=q0,
            qd0=qd0,
            dt=dt,
            ftip=ftip,
            columns=columns,
            precision=precision,
            ignore_extra=ignore_extra,
            loads=loads,
            base0=base0,
            twist0=twist0,
            options=options,
            unit_names=unit_names,
        )
    if base0 is not None or twist0 is not None:
        raise TrajectoryError(
            f"`base0` and `twist0` are for a floating base; {model.name} has a fixed one",
            params=("base0", "twist0"),
        )
    n = model.n
    dt = derived.check_dt(dt)
    q0 = named_joint_vector(model, "q0", q0)
    qd0 = np.zeros(n) if qd0 is None else named_joint_vector(model, "qd0", qd0)
    ftip = check_ftip(ftip, flag=False)
    check_outputs(model, source, [dest])
    table = InputTable(
        model,
        source,
        ("tau",),
        ("ftip",),
        columns=columns,
        ignore_extra=ignore_extra,
        loads=loads,
        options=options,
    )
    q0, qd0 = _from_degrees(model, table.degrees, q0, qd0)
    total = 0
    steps = 0.0  # RK4 substeps so far, against derived.MAX_SIMULATE_STEPS
    load_groups = [g for g in table.names if ":" in g]
    head = []  # the first stamps, until there are enough to judge their unit
    try:
        if table.time_name is None:
            raise TrajectoryError(
                "simulate needs a time column (t or time, or map one with `columns` t=NAME)",
                table.source,
                "header",
                params=("columns",),
            )
        header = output_header(
            model,
            joint_header("q", n) + joint_header("qd", n) + joint_header("qdd", n),
            dest,
            options,
            table.time_name,
        )
        vdot0 = model.vdot0
        const_ftip = (
            np.zeros((1, 6)) if ftip is None else np.asarray(ftip, dtype=np.float64).reshape(1, 6)
        )
        # The last row of a chunk starts the next one: its torque holds until the next stamp.
        last = None  # (t, tau, ftip row or None, q, qd, load rows)
        with OutputSet() as out:
            writer = out.add(TableWriter(dest, header, precision, in_degrees=table.degrees))
            for rows in table:
                t, tau, f = rows.t, rows["tau"], rows["ftip"]
                lg = {g: rows[g] for g in load_groups}
                if t.size == 0:
                    continue
                check_increasing_time(table, rows, t, None if last is None else last[0])
                if unit_names is not None:
                    head.append(t)
                    if check_simulation_seconds(table, np.concatenate(head), unit_names):
                        unit_names, head = None, []
                if last is None:
                    q_start, qd_start, skip = q0, qd0, 0
                else:
                    t = np.concatenate([[last[0]], t])
                    tau = np.vstack([last[1], tau])
                    if f is not None:
                        f = np.vstack([last[2], f])
                    lg = {g: np.vstack([last[5][g], v]) for g, v in lg.items()}
                    q_start, qd_start, skip = last[3], last[4], 1
                # The substep budget is checked before the block is integrated.
                done = steps + np.cumsum(derived.interval_substeps(t, dt))
                over = np.flatnonzero(done > derived.MAX_SIMULATE_STEPS)
                if over.size:
                    r = rows.file_row(int(over[0]) + 1 - skip)
                    raise TrajectoryError(
                        derived.too_many_steps(float(done[-1]), dt),
                        table.source,
                        f"{_location(table, r)}, column {table.time_name}",
                        params=("dt",),
                    )
                steps = float(done[-1]) if done.size else steps
                ft = np.ascontiguousarray(f) if f is not None else const_ftip
                if table.loads and load_columns.at_link_origin(table.loads, lg):
                    q, qd, qdd, status, row, time = _simulate_moving_loads(
                        model, table.loads, lg, t, tau, ft, q_start, qd_start, dt, vdot0
                    )
                else:
                    fe = None
                    if table.loads:
                        fe = load_columns.fext(model, table.loads, lg, np.zeros((t.size, n)))
                    q, qd, qdd, status, row, time = derived.simulate_block(
                        model,
                        np.ascontiguousarray(t),
                        np.ascontiguousarray(tau),
                        ft,
                        q_start,
                        qd_start,
                        dt,
                        vdot0,
                        None,
                        fe,
                    )
                if status:
                    raise TrajectoryError(
                        derived.failure_message(model, status, time, dt),
                        table.source,
                        _location(table, rows.file_row(row - skip)),
                    )
                deg = table.degrees
                writer.write(
                    np.column_stack(
                        [rows.t_out, *(to_degrees(model, x[skip:], deg) for x in (q, qd, qdd))]
                    )
                )
                total += t.size - skip
                last = (
                    t[-1],
                    tau[-1],
                    None if f is None else f[-1],
                    q[-1],
                    qd[-1],
                    {g: v[-1:] for g, v in lg.items()},
                )
    finally:
        table.close()
    return total


def named_joint_vector(model, name: str, v):
    """``v`` checked as one value per joint (:func:`rnea.kernel.checked_vector`), its
    errors naming the argument ``name``."""
    try:
        return kernel.checked_vector(model, f"`{name}`", v)
    except RneaError as exc:
        raise exc.naming(name) from None


def _from_degrees(model, on, q0, qd0):
    """``q0``, ``qd0`` given in degrees (revolute joints) with ``degrees``, in SI."""
    coords = model.coordinates
    out = []
    for v, group, size in ((q0, "q", coords.nq), (qd0, "qd", coords.nv)):
        if on and v is not None and np.shape(v) == (size,):  # else the shape's error later
            v = np.array(v, dtype=np.float64)
            cols = angular_columns(model, group)[0]
            v[cols] = np.radians(v[cols])
        out.append(v)
    return tuple(out)


def _simulate_floating(
    model,
    source,
    dest,
    *,
    q0,
    qd0,
    dt,
    ftip,
    columns,
    precision,
    ignore_extra,
    loads,
    base0,
    twist0,
    options=None,
    unit_names=None,
) -> int:
    """``rnea simulate`` on a floating base: the whole table read first (the pose is carried
    on SE(3) by :func:`rnea.kernel.terms.simulate`, which takes all the rows at once), then
    integrated; optional base_mx..base_fz columns are a wrench on {b} in {b} (default zero);
    ``loads`` as for a fixed base (in {s}; at a link origin, taken at each interval's start).
    Out: t, the base pose, twist, q, qd, the base's twist derivative and qdd, named as
    ``rnea torques`` reads them back.

    Mimic or ball joints (a fixed base too) are simulated here, on their coordinates
    (:func:`rnea.simulate`: a ball's quaternion integrated on the sphere), the base's
    columns only with a floating base; loads at link origins (moving with q) are not taken
    yet."""
    from ..io import loads as load_columns
    from ..io.columns import BASE_GROUPS
    from ..kernel.dynamics import HOME_POSE, BaseState

    n = model.n
    floating = model.floating
    if not floating and (base0 is not None or twist0 is not None):
        raise TrajectoryError(
            f"`base0` and `twist0` are for a floating base; {model.name} has a fixed one",
            params=("base0", "twist0"),
        )
    ftip = check_ftip(ftip, flag=False)
    check_outputs(model, source, [dest])
    table = InputTable(
        model,
        source,
        ("tau",),
        ("ftip", BASE_WRENCH),
        columns=columns,
        ignore_extra=ignore_extra,
        loads=loads,
        options=options,
    )
    q0, qd0 = _from_degrees(model, table.degrees, q0, qd0)
    try:
        _check_ball_start(model, q0)
        if table.time_name is None:
            raise TrajectoryError(
                "simulate needs a time column (t or time, or map one with `columns` t=NAME)",
                table.source,
                "header",
                params=("columns",),
            )
        parts = list(table)
    finally:
        table.close()
    t = np.concatenate([p.t for p in parts]) if parts else np.empty(0)
    t_out = np.concatenate([p.t_out for p in parts]) if parts else np.empty(0)
    if t.size == 0:
        raise TrajectoryError("no data rows", table.source)
    file_rows = (
        np.concatenate([p.file_rows for p in parts]) if parts[0].file_rows is not None else None
    )
    check_increasing_time(table, Rows(0, t, file_rows=file_rows), t, None)
    if unit_names is not None:
        check_simulation_seconds(table, t, unit_names)
    tau = np.concatenate([p["tau"] for p in parts])
    if "base_wrench" in table.names:
        tau = np.concatenate([np.concatenate([p[BASE_WRENCH] for p in parts]), tau], axis=1)
    f = np.concatenate([p["ftip"] for p in parts]) if "ftip" in table.names else ftip
    base = BaseState(
        HOME_POSE if base0 is None else base0, np.zeros(6) if twist0 is None else twist0
    )
    lg = {g: np.concatenate([p[g] for p in parts]) for g in table.names if ":" in g}
    if table.loads and load_columns.at_link_origin(table.loads, lg):
        refuse_coordinates(model, "simulate", "with loads at link origins")
        sim = _simulate_floating_moving_loads(model, table.loads, lg, t, tau, f, q0, qd0, base, dt)
    else:
        fe = None
        if table.loads:  # every load at its own point columns: the state does not move it
            fe = load_columns.fext(
                model,
                table.loads,
                lg,
                np.zeros((t.size, n)),
                np.tile(HOME_POSE, (t.size, 1)) if floating else None,
            )
        sim = derived.simulate(
            model, t, tau, q0, qd0, base=base if floating else None, dt=dt, ftip=f, fext=fe
        )

    def base_cols(group):
        return list(BASE_GROUPS[group]) if floating else []

    header = output_header(
        model,
        base_cols("base_pose")
        + base_cols("base_twist")
        + output_columns(model, "q", "q")
        + output_columns(model, "qd", "qd")
        + base_cols("base_dtwist")
        + output_columns(model, "qdd", "qdd"),
        dest,
        options,
        table.time_name,
    )
    deg = table.degrees
    nb = 6 if floating else 0
    with OutputSet() as out:
        writer = out.add(TableWriter(dest, header, precision, in_degrees=deg))
        qdd = np.array(sim.qdd)  # the base's twist derivative (6), then the joints'
        qdd[:, nb:] = to_degrees(model, qdd[:, nb:], deg, "qd")
        writer.write(
            list(
                np.column_stack(
                    [t_out]
                    + ([sim.pose, sim.twist] if floating else [])
                    + [
                        to_degrees(model, sim.q, deg),
                        to_degrees(model, sim.qd, deg, "qd"),
                        qdd,
                    ]
                ).T
            )
        )
    return t.size


def _check_ball_start(model: Model, q0):
    """A ball joint's quaternion in ``q0`` whose norm is off 1 by more than the tables'
    tolerance is an error naming ``q0`` (as a table's would be), not normalised silently."""
    from .table import QUATERNION_TOLERANCE

    if not model.coordinates.balls or np.shape(q0) != (model.coordinates.nq,):
        return  # no ball; a q0 of the wrong shape is the simulation's error
    q0 = np.asarray(q0, dtype=np.float64)
    for b in model.coordinates.balls:
        norm = float(np.linalg.norm(q0[b.q0 : b.q0 + 4]))
        if not abs(norm - 1.0) <= QUATERNION_TOLERANCE:
            raise RneaError(
                f"`q0`: ball joint {b.name}'s quaternion (numbers {b.q0 + 1} to {b.q0 + 4}) has "
                f"norm {norm:.9g}, not 1 (to 1e-6)",
                params=("q0",),
            )


def _simulate_floating_moving_loads(model, loads, lg, t, tau, f, q0, qd0, base, dt):
    """A floating base under loads at link origins: one interval at a time, each load's
    wrench about {s} taken at the interval's first state (pose and q), held over it, as
    :func:`_simulate_moving_loads` does for a fixed base. qdd (and the base's Vdot) at each
    stamp under that stamp's loads."""
    from types import SimpleNamespace

    from ..io import loads as load_columns
    from ..kernel.dynamics import BaseState

    K, n = t.size, model.n
    pose, twist = np.empty((K, 7)), np.empty((K, 6))
    q, qd, acc = np.empty((K, n)), np.empty((K, n)), np.empty((K, n + 6))
    pose[0], twist[0] = base.pose, base.twist
    q[0], qd[0] = q0, np.zeros(n) if qd0 is None else qd0
    f = None if f is None else np.asarray(f, dtype=np.float64)
    for r in range(K):
        fe = load_columns.fext(
            model, loads, {g: v[r : r + 1] for g, v in lg.items()}, q[r : r + 1], pose[r : r + 1]
        )
        span = slice(r, min(r + 2, K))
        fr = f[span] if f is not None and f.ndim == 2 else f
        sim = derived.simulate(
            model,
            t[span],
            tau[span],
            q[r],
            qd[r],
            base=BaseState(pose[r], twist[r]),
            dt=dt,
            ftip=fr,
            fext=fe,
        )
        acc[r] = sim.qdd[0]
        if r + 1 < K:
            pose[r + 1], twist[r + 1] = sim.pose[1], sim.twist[1]
            q[r + 1], qd[r + 1] = sim.q[1], sim.qd[1]
    return SimpleNamespace(t=t, q=q, qd=qd, qdd=acc, pose=pose, twist=twist)


def _simulate_moving_loads(model, loads, lg, t, tau, ft, q0, qd0, dt, vdot0):
    """:func:`rnea.kernel.terms.simulate_block` one interval at a time, each load's wrench
    about {0} taken at the interval's first state (a load at a link origin moves with q)."""
    from ..io import loads as load_columns

    K, n = tau.shape
    q, qd, qdd = np.empty((K, n)), np.empty((K, n)), np.empty((K, n))
    q[0], qd[0] = q0, qd0
    fe = np.empty((K, n, 6))
    for r in range(K):
        fe[r] = load_columns.fext(
            model, loads, {g: v[r : r + 1] for g, v in lg.items()}, q[r : r + 1]
        )[0]
        if r == K - 1:
            break
        f = ft[r : r + 2] if ft.shape[0] > 1 else ft
        qb, qdb, _, status, row, time = derived.simulate_block(
            model,
            np.ascontiguousarray(t[r : r + 2]),
            np.ascontiguousarray(tau[r : r + 2]),
            np.ascontiguousarray(f),
            q[r],
            qd[r],
            dt,
            vdot0,
            None,
            fe[r : r + 1].copy(),
        )
        if status:
            return q, qd, qdd, status, r + row, time
        q[r + 1], qd[r + 1] = qb[1], qdb[1]
    # qdd at each stamp with that stamp's loads.
    acc, ok, _ = kernel.forward_rows(model, q, qd, tau, ft, True, None, None, fe)
    if not ok.all():
        return q, qd, qdd, 1, int(np.flatnonzero(~ok)[0]), float(t[np.flatnonzero(~ok)[0]])
    return q, qd, acc, 0, 0, 0.0


def check_simulation_seconds(table: InputTable, t: np.ndarray, unit_names) -> bool:
    """Refuse the first stamps ``t`` of a simulation if they look like ms, us or ns (the
    rule of ``rnea derive``: a median step of at least 0.5 over more than 300 rows), before
    the rows are integrated; True once enough rows were judged."""
    from .differentiate import UNIT_ROWS, check_time_unit

    if t.size <= UNIT_ROWS:
        return False
    check_time_unit(t, table.source, table.time_name, *unit_names)
    return True


def check_increasing_time(table: InputTable, rows: Rows, t: np.ndarray, before):
    """Time stamps must increase strictly, across chunks too."""
    full = t if before is None else np.concatenate([[before], t])
    steps = np.diff(full)
    bad = np.flatnonzero(steps <= 0)
    if bad.size:
        r = int(bad[0]) + 1  # index into full
        row = rows.file_row(r - (0 if before is None else 1))
        raise TrajectoryError(
            f"time must increase strictly, got {float(full[r])!r} after {float(full[r - 1])!r}",
            table.source,
            f"{_location(table, row)}, column {table.time_name}",
        )


__all__ = [
    "bias",
    "forward",
    "gravity",
    "mass_matrix",
    "mass_matrix_header",
    "simulate",
    "tip_forces",
]
