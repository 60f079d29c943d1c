"""The compiled core, :mod:`rnea._core` (C++, built when rnea is installed), for Python.

It holds the drivers of the Newton–Euler recursion of :mod:`rnea.kernel` (the readable
reference, which the core follows operation for operation and matches bit for bit) and
the CSV number codec of the file jobs. Nothing is compiled, generated or cached at run
time; every call releases the GIL and runs on its own threads (std::thread).

Threads: ``threads=None`` means the cores this process may run on (:func:`cores`),
or the count given to :func:`rnea.threads.set` (:func:`rnea.kernel.dynamics.set_threads`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .. import threads as _threads
from . import _core

if TYPE_CHECKING:
    from ..model.model import KernelConstants

#: Rows the kernel computes side by side (SIMD lanes), as :data:`rnea.kernel.LANES`.
LANES = _core.LANES


def cores() -> int:
    """The cores this process may run on (:func:`rnea.threads.cores`)."""
    return _threads.cores()


def threads() -> int:
    """Threads for one CSV parse or format call of a file job
    (:func:`rnea.threads.codec_threads`)."""
    return _threads.codec_threads()


def isa() -> str:
    """The instruction set the drivers were dispatched to on this CPU: "avx512f", "avx2"
    or "default" (the build's baseline; any platform without ISA clones)."""
    return _core.isa()


# The kernel drivers: the arguments of rnea.kernel's functions of the same purpose, with
# ``constants`` = Model.kernel_constants (C, k, A, G, Ttip, parent, tip_link) and a thread
# count; fext None (no loads) or (1 or N, n, 6). The joint terms (armature, viscous,
# coulomb, vscale) are Model.joint_terms: coulomb (n,) the same both ways, or (3, n) the
# rows coulomb_pos, coulomb_neg, offset.


def newton_euler(
    constants: KernelConstants,
    q,
    qd,
    qdd,
    vdot0,
    ftip,
    fext,
    tau,
    T,
    V,
    Vd,
    F,
    dump: bool,
    threads: int,
):
    """tau (N, n) and, with ``dump``, T (n, 12, N), V, Vd, F (n, 6, N): as
    :func:`rnea.kernel.newton_euler_span` over all rows."""
    _core.newton_euler(*constants, q, qd, qdd, vdot0, ftip, fext, tau, T, V, Vd, F, dump, threads)


def mass_matrix(constants: KernelConstants, q, armature, Mq, threads: int, Gb=None):
    """Mq (N, n, n) = M(q) + diag(armature) by the CRBA, as
    :func:`rnea.kernel.crba.mass_matrix_rows` (the same bits); with
    a floating base of inertia Gb (6, 6) in {b}, (N, n+6, n+6), the base first."""
    if Gb is None:
        _core.mass_matrix(*constants, q, armature, Mq, threads)
    else:
        _core.floating_mass_matrix(*constants, Gb, q, armature, Mq, threads)


_ZERO6 = np.zeros(6)


def floating_newton_euler(
    constants: KernelConstants,
    Gb,
    q,
    qd,
    qdd,
    base,
    ftip,
    fext,
    tau,
    T,
    V,
    Vd,
    F,
    dump: bool,
    threads: int,
):
    """A floating base (Gb (6, 6) in {b}; ``base`` a :class:`rnea.kernel.Base`): tau
    (N, 6 + n) and the dumps (n + 1, ...), as :func:`rnea.kernel.newton_euler_span`."""
    _core.floating_newton_euler(
        *constants,
        Gb,
        q,
        qd,
        qdd,
        base.pose,
        base.twist,
        base.dtwist,
        base.g,
        _ZERO6,
        ftip,
        fext,
        tau,
        T,
        V,
        Vd,
        F,
        dump,
        threads,
    )


def floating_forward_dynamics(
    constants: KernelConstants,
    Gb,
    q,
    qd,
    tau,
    base,
    ftip,
    fext,
    armature,
    viscous,
    coulomb,
    vscale,
    qdd,
    ok,
    threads: int,
):
    """(Vdot_b, qdd) (N, n + 6) from tau (N, n + 6), ok (N,) uint8: as
    :func:`rnea.kernel.aba.forward_dynamics_rows` (the ABA) with a floating base."""
    _core.floating_forward_dynamics(
        *constants,
        Gb,
        q,
        qd,
        tau,
        base.pose,
        base.twist,
        base.g,
        _ZERO6,
        ftip,
        fext,
        armature,
        viscous,
        coulomb,
        vscale,
        qdd,
        ok,
        threads,
    )


def forward_dynamics(
    constants: KernelConstants,
    q,
    qd,
    tau,
    vdot0,
    ftip,
    fext,
    armature,
    viscous,
    coulomb,
    vscale,
    qdd,
    ok,
    threads: int,
):
    """qdd (N, n), ok (N,) uint8: as :func:`rnea.kernel.aba.forward_dynamics_rows` (the ABA)."""
    _core.forward_dynamics(
        *constants,
        q,
        qd,
        tau,
        vdot0,
        ftip,
        fext,
        armature,
        viscous,
        coulomb,
        vscale,
        qdd,
        ok,
        threads,
    )


def simulate(
    constants: KernelConstants,
    t,
    tau,
    ftip,
    fext,
    vdot0,
    armature,
    viscous,
    coulomb,
    vscale,
    dt,
    q,
    qd,
    qdd,
):
    """(status, row, time), filling q, qd, qdd (K, n): as :func:`rnea.kernel.aba.simulate_rows`."""
    return _core.simulate(
        *constants,
        t,
        tau,
        ftip,
        fext,
        vdot0,
        armature,
        viscous,
        coulomb,
        vscale,
        float(dt),
        q,
        qd,
        qdd,
    )


def simulate_floating(
    constants: KernelConstants,
    Gb,
    t,
    tau,
    ftip,
    fext,
    vdot0,
    g,
    armature,
    viscous,
    coulomb,
    vscale,
    dt,
    pose,
    twist,
    q,
    qd,
    acc,
):
    """(status, row, time), filling pose, twist, q, qd from row 1 and acc: as
    :func:`rnea.kernel.aba.simulate_floating_rows`."""
    return _core.simulate_floating(
        *constants,
        Gb,
        t,
        tau,
        ftip,
        fext,
        vdot0,
        g,
        armature,
        viscous,
        coulomb,
        vscale,
        float(dt),
        pose,
        twist,
        q,
        qd,
        acc,
    )


# The CSV codec.


def max_field(precision: int | None = None) -> int:
    """Bytes a value takes at most in :func:`format_rows`, with its separator."""
    return _core.csv_max_field(precision or 0)


def parse(piece, ncol: int, slot: np.ndarray, nout: int, threads: int = 1):
    """The data lines ``piece`` (bytes-like, whole lines) of a table of ``ncol`` fields as
    an (nout, rows) float64 array, field j in row ``slot[j]`` (-1: skipped); None when the
    piece is not plain (the caller then parses it in full)."""
    data = np.frombuffer(memoryview(piece), dtype=np.uint8)
    rows = _core.csv_lines(data)
    out = np.empty((nout, rows))
    slot = np.ascontiguousarray(slot, dtype=np.int32)
    got = _core.csv_parse(data, ncol, slot, out, threads)
    if got < 0:
        return None
    return out[:, :got]


def format_rows(
    columns: list, lo: int, hi: int, buf: np.ndarray, threads: int = 1, precision: int | None = None
) -> memoryview:
    """Rows lo..hi-1 of the float64 columns (rows,) as CSV lines, in ``buf`` (uint8, of at
    least (hi - lo) * len(columns) * :func:`max_field` (precision) bytes): the shortest
    round trip in polars' layout, or ``precision`` significant digits as ``"%.{p}g"``;
    a view of what was written."""
    n = _core.csv_format(columns, lo, hi, buf, threads, precision or 0)
    return buf.data[:n]
