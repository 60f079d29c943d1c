"""``rnea derivatives``: the streaming job behind the command (see :mod:`rnea.jobs.commands`
for the table machinery it shares with mass-matrix, gravity, forward...).
"""

from __future__ import annotations

import numpy as np

from ..errors import TrajectoryError
from ..io.columns import ColumnMap
from ..kernel.derivatives import id_derivatives
from ..model import Model
from .commands import _run_table
from .table import base_for, base_groups, check_ftip, fext_for, ftip_for


def derivatives_header(n: int, floating: bool = False) -> list[str]:
    """dtau{i}_dq{j} for every i (outer) and j (inner), then dtau{i}_dqd{j} likewise; i, j
    1-based. A floating base: i, j run over 1..n + 6, 1..6 the base's (rows: its residual
    wrench m_x..f_z; columns: w_x..v_z of the pose's body-twist perturbation for _dq, of its
    body twist for _dqd), then the joints."""
    nv = n + 6 if floating else n
    return ([f"dtau{i}_dq{j}" for i in range(1, nv + 1) for j in range(1, nv + 1)]
            + [f"dtau{i}_dqd{j}" for i in range(1, nv + 1) for j in range(1, nv + 1)])


def derivatives(model: Model, source, dest="-", *, ftip=None,
                columns: ColumnMap | None = None, precision: int | None = None,
                allow_nonfinite: bool = False, threads: int | None = None,
                ignore_extra: bool = False, loads=()) -> int:
    """``rnea derivatives``: q, qd, qdd (and ftip, --load with point columns; a floating
    base's pose, twist and twist derivative) columns in; d tau / d q then d tau / d qd,
    row-major (:func:`derivatives_header`), friction included, out. The tip wrench (in
    {n+1}) and the loads (in {0}, at their points) are held fixed."""
    ftip = check_ftip(ftip, allow_nonfinite)
    nv = model.nv

    def compute(table, rows):
        d = id_derivatives(model, rows["q"], rows["qd"], rows["qdd"], ftip_for(rows, ftip),
                           base=base_for(table, rows), fext=fext_for(table, rows),
                           threads=threads)
        N = d.dtau_dq.shape[0]
        return np.concatenate([d.dtau_dq.reshape(N, nv * nv),
                               d.dtau_dqd.reshape(N, nv * nv)], axis=1)

    return _run_table(model, source, dest, ("q", "qd", "qdd") + base_groups(model),
                      derivatives_header(model.n, model.floating), compute, floating_ok=True,
                      columns=columns, precision=precision, allow_nonfinite=allow_nonfinite,
                      check=_fixed_points, ignore_extra=ignore_extra, loads=loads,
                      command="derivatives")


def _fixed_points(table):
    """The derivatives hold each load fixed in {0}, at its point: a load without point
    columns (at its link's origin, which moves with q) is refused rather than differentiated
    as if it stayed put."""
    for ld in table.loads:
        if f"{ld.name}:p" not in table.names:
            names = ", ".join(ld.columns(("px", "py", "pz")))
            raise TrajectoryError(f"--load {ld.name}: derivatives need the point the force acts "
                                  f"at (columns {names}): at the link's origin it moves with q",
                                  table.source, "header")


__all__ = ["derivatives", "derivatives_header"]
