"""``rnea derivatives``: the streaming job behind the command, as the jobs of
:mod:`rnea.jobs.commands` (chunks in, one atomic output), each chunk computed in blocks of
bounded size (the output has 2 nv^2 columns).
"""

from __future__ import annotations

import numpy as np

from ..errors import TrajectoryError
from ..io.columns import ColumnMap
from ..io.outputs import OutputSet
from ..io.writer import TableWriter
from ..kernel.core import LANES
from ..kernel.derivatives import id_derivatives
from ..model import Model
from .table import (
    InputTable,
    Rows,
    TableOptions,
    base_for,
    base_groups,
    check_ftip,
    check_outputs,
    fext_for,
    ftip_for,
    output_header,
    takes_options,
    with_time,
)


def derivatives_header(n: int, floating: bool = False) -> list[str]:
    """dtau{i}_dq{j} for every i (outer) and j (inner), then dtau{i}_dqd{j} likewise; i, j
    1-based. A floating base: i, j run over 1..n + 6, 1..6 the base's (rows: its residual
    wrench m_x..f_z; columns: w_x..v_z of the pose's body-twist perturbation for _dq, of its
    body twist for _dqd), then the joints."""
    nv = n + 6 if floating else n
    return [f"dtau{i}_dq{j}" for i in range(1, nv + 1) for j in range(1, nv + 1)] + [
        f"dtau{i}_dqd{j}" for i in range(1, nv + 1) for j in range(1, nv + 1)
    ]


#: Matrix entries (rows x nv^2) computed at once: bounds the memory of a chunk of a big
#: robot (a Parquet batch is 65536 rows).
BLOCK_ENTRIES = 1 << 20


@takes_options
def derivatives(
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
    """``rnea derivatives``: q, qd, qdd (and ftip, ``loads`` with point columns; a floating
    base's pose, twist and twist derivative) columns in; d tau / d q then d tau / d qd,
    row-major (:func:`derivatives_header`), friction included, out. The tip wrench (in
    {n+1}) and the loads (in {0}, at their points) are held fixed. ``options``: the input's
    units, range and rows as for every table command (with ``degrees`` the inputs are read
    in degrees; the derivatives are SI, per rad and rad/s). Returns the rows.

    Mimic or ball joints: d tau_u / d q_u and d tau_u / d v of the coordinates (nv of
    each, a ball's position perturbed in the tangent space at its quaternion, q (x) exp(d),
    as :func:`rnea.id_derivatives` gives them), indexed over the velocity coordinates."""
    ftip = check_ftip(ftip, allow_nonfinite)
    coords = model.coordinates
    nv = model.nv if coords.trivial else coords.nv + (6 if model.floating else 0)
    step = max(LANES, BLOCK_ENTRIES // (nv * nv) // LANES * LANES)
    check_outputs(model, source, [dest])
    table = InputTable(
        model,
        source,
        ("q", "qd", "qdd", *base_groups(model)),
        ("ftip",),
        columns=columns,
        allow_nonfinite=allow_nonfinite,
        ignore_extra=ignore_extra,
        loads=loads,
        options=options,
    )
    total = 0
    try:
        _fixed_points(table)
        header = output_header(
            model,
            derivatives_header(model.n if coords.trivial else coords.nv, model.floating),
            dest,
            options,
            table.time_name,
        )
        with OutputSet() as out:
            writer = out.add(TableWriter(dest, header, precision))
            for rows in table:
                base, fext = base_for(table, rows), fext_for(table, rows)
                f = ftip_for(rows, ftip)
                for a in range(0, rows["q"].shape[0], step):
                    b = a + step
                    d = id_derivatives(
                        model,
                        rows["q"][a:b],
                        rows["qd"][a:b],
                        rows["qdd"][a:b],
                        _part(f, a, b),
                        base=_base_part(base, a, b),
                        fext=_part(fext, a, b),
                        threads=threads,
                    )
                    k = d.dtau_dq.shape[0]
                    part = Rows(
                        rows.start + a, None, t_out=None if rows.t_out is None else rows.t_out[a:b]
                    )
                    writer.write(
                        with_time(
                            part,
                            np.concatenate(
                                [d.dtau_dq.reshape(k, nv * nv), d.dtau_dqd.reshape(k, nv * nv)],
                                axis=1,
                            ),
                        )
                    )
                    total += k
    finally:
        table.close()
    return total


def _part(x, a, b):
    """Rows a..b of a per-row array (ftip (rows, 6), fext (rows, links, 6)); a constant
    (6,) tip wrench as it is."""
    if x is None:
        return None
    x = np.asarray(x)
    return x if x.ndim == 1 else x[a:b]


def _base_part(base, a, b):
    if base is None:
        return None
    from ..kernel.dynamics import BaseState

    return BaseState(
        *(None if x is None else np.asarray(x)[a:b] for x in (base.pose, base.twist, base.dtwist))
    )


def _fixed_points(table):
    """The derivatives hold each load fixed in {0}, at its point: a load without point
    columns (at its link's origin, which moves with q) is refused rather than differentiated
    as if it stayed put."""
    for ld in table.loads:
        if f"{ld.name}:p" not in table.names:
            names = ", ".join(ld.columns(("px", "py", "pz")))
            raise TrajectoryError(
                f"`loads` {ld.name}: derivatives need the point the force acts "
                f"at (columns {names}): at the link's origin it moves with q",
                table.source,
                "header",
                params=("loads",),
            )


__all__ = ["derivatives", "derivatives_header"]
