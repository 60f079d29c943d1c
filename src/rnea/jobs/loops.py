"""The closed-loop torques job (``rnea torques`` on a robot with ``loops``): the independent
joints' q, qd, qdd in, the actuated joints' torques and the loop wrenches out.

The table holds the columns of the independent joints only (``Model.loops.independent``,
in that order: q1..q{n_i}, or templates with their names); the dependent joints are solved
from the loop constraints by :func:`rnea.kernel.loops.closed_loop_torques`, each chunk
continued from the last row of the one before. The output has, after the time column,
``tau_{joint}`` per actuated joint, ``loop_{name}_{c}`` per loop (the wrench on b, in a's
axes, about a's origin: see :class:`rnea.model.loops.Loop`), and ``singular`` (1 for a row
at or near a singular configuration, whose values are not the mechanism's; also said in one
warning naming the first such row).
"""

from __future__ import annotations

from warnings import catch_warnings, simplefilter

import numpy as np

from ..errors import RneaError, RneaWarning, TrajectoryError, warn
from ..io.columns import ColumnMap
from ..io.outputs import OutputSet
from ..io.writer import TableWriter
from ..kernel.loops import actuated_indices, closed_loop_torques
from ..model import Model
from .table import (
    InputTable,
    TableOptions,
    check_extra_columns,
    check_ftip,
    check_outputs,
    ftip_for,
    output_header,
    takes_options,
    with_time,
)
from .torques import with_derivatives


def reading_model(model: Model) -> Model:
    """The independent joints of ``model`` as a model of their own, each on the base: what
    a row of the table holds (their names, kinds and limits give its columns and units)."""
    ind = model.loops.independent
    return Model(
        M=model.M[ind],
        A=model.A[ind],
        G=model.G[ind],
        M_tip=np.eye(4),
        gravity=model.gravity,
        name=model.name,
        link_names=tuple(model.link_names[i] for i in ind),
        joint_names=tuple(model.joint_names[i] for i in ind),
        source=model.source,
        parent=np.full(ind.size, -1),
        position_limit=model.position_limit[ind],
    )


def loop_lines(model: Model) -> list[str]:
    """``rnea check``'s lines about a robot's closed loops."""
    from ..errors import visible

    closed = model.loops
    names = model.joint_names

    def joints(idx):
        return ", ".join(names[i] for i in idx) or "none"

    shown = "; ".join(f"{loop.name}: {loop.type} {loop.a} to {loop.b}" for loop in closed.loops)
    return [
        visible(f"loops: {len(closed.loops)} closing the tree, {closed.rows} equations ({shown})"),
        visible(
            f"  rnea torques reads the independent joints ({joints(closed.independent)}), "
            f"solves the dependent ones ({joints(closed.dependent)}) and writes the "
            f"actuated ones ({joints(closed.actuated)})"
        ),
    ]


def loop_columns(model: Model, actuated=None) -> list[str]:
    """The output columns after the time: tau_{joint} per actuated joint, the loops'
    wrench components, and singular."""
    closed = model.loops
    act = closed.actuated if actuated is None else actuated
    return [f"tau_{model.joint_names[i]}" for i in act] + closed.column_names() + ["singular"]


@takes_options
def loop_torques(
    model: Model,
    source,
    dest="-",
    *,
    actuated=None,
    ftip=None,
    columns: ColumnMap | None = None,
    precision: int | None = None,
    allow_nonfinite: bool = False,
    ignore_extra: bool = False,
    threads: int | None = None,
    derive=None,
    warnings: list | None = None,
    options: TableOptions | None = None,
) -> int:
    """Read the independent joints' q, qd, qdd of ``source`` and write the actuated joints'
    torques, the loop wrenches and the singular flag per row to ``dest`` (see the module).

    ``actuated``: joint names (default: the model's ``actuated``). ``ftip``: a constant
    tip wrench (6,) for a table without ftip columns (see :func:`rnea.jobs.torques.torques`).
    ``derive``: read only t
    and the independent joints' q, and take qd and qdd from them (as ``rnea torques
    --derive``); ``warnings`` (a list) gets what the derivation said and chose. The other
    arguments as :func:`rnea.jobs.torques.torques`'. Returns the number of rows written.

    Raises:
        RneaError: A model without loops, a bad column or value, unknown actuated joints.
    """
    if model.loops is None:
        raise RneaError(f"{model.name} has no loops")
    act = actuated_indices(model, actuated)
    ftip = check_ftip(ftip, allow_nonfinite)
    check_outputs(model, source, [dest])
    table = InputTable(
        reading_model(model),
        source,
        ("q",) if derive else ("q", "qd", "qdd"),
        ("ftip",),
        columns=columns,
        allow_nonfinite=allow_nonfinite,
        ignore_extra=True,  # checked below, in the loops' words
        options=options,
    )
    if not ignore_extra:
        try:
            _check_extra(model, table)
        except BaseException:
            table.close()
            raise
    names = [model.joint_names[i] for i in act]
    # (an OpenSim output's time column is "time")
    header = output_header(model, loop_columns(model, act), dest, options, table.time_name)
    total, flagged, first = 0, 0, None
    guess = None
    dep = model.loops.dependent
    try:
        with OutputSet() as out:
            writer = out.add(TableWriter(dest, header, precision))
            for rows in with_derivatives(table, derive, warnings):
                N = rows["q"].shape[0]
                if N:
                    with catch_warnings():  # said once for the table, below
                        simplefilter("ignore", RneaWarning)
                        r = closed_loop_torques(
                            model, rows["q"], rows["qd"], rows["qdd"], ftip_for(rows, ftip),
                            actuated=names, guess=guess, threads=threads,
                        )  # fmt: skip
                    good = np.flatnonzero(~r.singular)
                    if good.size:
                        guess = r.q[good[-1], dep]
                    if r.singular.any():
                        if first is None:
                            first = rows.file_row(int(np.flatnonzero(r.singular)[0]))
                        flagged += int(r.singular.sum())
                    block = _block(model, r.wrenches, r.tau, r.singular)
                else:
                    block = np.empty((0, len(header) - (1 if table.time_name else 0)))
                writer.write(with_time(rows, block))
                total += N
    finally:
        table.close()
    if flagged:
        warn(
            f"{table.source}: {flagged} of {total} rows at or near a singular configuration "
            f"of the loops (first: row {first + 1}); their torques are not the mechanism's "
            "(column singular = 1)"
        )
    return total


def _check_extra(model: Model, table: InputTable):
    """Columns of the dependent joints (q2 of a four-bar driven at q1), or of a floating
    base, in the table: a one-line error, as for any table with columns past its robot's."""
    header = table.reader.header
    used = [c for names in table.names.values() for c in names]
    n = model.loops.independent.size
    extra = table.columns.extra(header, n, used)
    if extra:
        names = ", ".join(model.joint_names[i] for i in model.loops.independent)
        ignore = "ignore_extra=True" if table.library else "`ignore_extra`"
        shown = ", ".join(extra[:8]) + (", ..." if len(extra) > 8 else "")
        raise TrajectoryError(
            f"column{'s' if len(extra) > 1 else ''} {shown} for joints past the {n} "
            f"independent of {model.name}: a robot with closed loops has a column per "
            f"independent joint ({names}), the others are solved from the loops ({ignore} "
            "reads it anyway)",
            table.source,
            "header",
            params=("ignore_extra",),
        )
    check_extra_columns(
        table.columns, header, n, model.name, table.source, used, floating=False,
        library=table.library,
    )  # fmt: skip


def _block(model, wrenches, tau, singular):
    """The output block: tau, each loop's wrench components, singular."""
    parts = [tau]
    for j, loop in enumerate(model.loops.loops):
        w = wrenches[:, j]
        parts.append(w[:, 3:] if loop.type == "point" else w)
    parts.append(singular.astype(np.float64)[:, None])
    return np.column_stack(parts)


__all__ = ["loop_columns", "loop_lines", "loop_torques", "reading_model"]
