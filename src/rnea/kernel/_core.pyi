"""Types of rnea's compiled core (module.cpp): the Newton-Euler drivers and the CSV codec.

Made with ``python -m nanobind.stubgen -m rnea.kernel._core``, the array types named: the
bindings take C-contiguous arrays of the dtype and shape each docstring gives (read-only
inputs, outputs written in place).
"""

from collections.abc import Sequence
from typing import Any, TypeAlias

from numpy.typing import NDArray

_In: TypeAlias = NDArray[Any]
_Out: TypeAlias = NDArray[Any]

LANES: int

def newton_euler(
    C: _In,
    k: _In,
    A: _In,
    G: _In,
    Ttip: _In,
    parent: _In,
    tip: int,
    q: _In,
    qd: _In,
    qdd: _In,
    vdot0: _In,
    ftip: _In,
    fext: _In | None,
    tau: _Out,
    T: _Out,
    V: _Out,
    Vd: _Out,
    F: _Out,
    dump: bool,
    threads: int,
) -> None:
    """
    tau (N, n) = ID(q, qd, qdd, ftip, fext) for q, qd, qdd (N, n), ftip (1 or N, 6),
    fext (1 or N, n, 6) or None; with dump, T (n, 12, N) and V, Vd, F (n, 6, N) too
    (else not touched).
    """

def floating_newton_euler(
    C: _In,
    k: _In,
    A: _In,
    G: _In,
    Ttip: _In,
    parent: _In,
    tip: int,
    Gb: _In,
    q: _In,
    qd: _In,
    qdd: _In,
    pose: _In,
    twist: _In,
    dtwist: _In,
    g: _In,
    vdot0: _In,
    ftip: _In,
    fext: _In | None,
    tau: _Out,
    T: _Out,
    V: _Out,
    Vd: _Out,
    F: _Out,
    dump: bool,
    threads: int,
) -> None:
    """
    A floating base: tau (N, n + 6) = (residual wrench (m, f) on {b}, joint torques)
    for q, qd, qdd (N, n), the base's pose (N, 7), twist, dtwist (N, 6), gravity g (3,)
    in {s}, fext (1 or N, n + 1, 6) or None; dumps (n + 1, ...), 0 the base.
    """

def floating_mass_matrix(
    C: _In,
    k: _In,
    A: _In,
    G: _In,
    Ttip: _In,
    parent: _In,
    tip: int,
    Gb: _In,
    q: _In,
    armature: _In,
    Mq: _Out,
    threads: int,
) -> None:
    """
    Mq (N, n + 6, n + 6) = M(q) + diag(0, armature) by the CRBA, the base's body twist
    first.
    """

def floating_forward_dynamics(
    C: _In,
    k: _In,
    A: _In,
    G: _In,
    Ttip: _In,
    parent: _In,
    tip: int,
    Gb: _In,
    q: _In,
    qd: _In,
    tau: _In,
    pose: _In,
    twist: _In,
    g: _In,
    vdot0: _In,
    ftip: _In,
    fext: _In | None,
    armature: _In,
    viscous: _In,
    coulomb: _In,
    vscale: _In,
    qdd: _Out,
    ok: _Out,
    threads: int,
) -> None:
    """
    A floating base: (Vdot_b, qdd) (N, n + 6) by the ABA from tau (N, n + 6) (the wrench
    (m, f) on {b} first), the base's pose (N, 7) and twist (N, 6), gravity g (3,) in {s}.
    """

def mass_matrix(
    C: _In,
    k: _In,
    A: _In,
    G: _In,
    Ttip: _In,
    parent: _In,
    tip: int,
    q: _In,
    armature: _In,
    Mq: _Out,
    threads: int,
) -> None:
    """Mq (N, n, n) = M(q) + diag(armature) for q (N, n), by the CRBA."""

def forward_dynamics(
    C: _In,
    k: _In,
    A: _In,
    G: _In,
    Ttip: _In,
    parent: _In,
    tip: int,
    q: _In,
    qd: _In,
    tau: _In,
    vdot0: _In,
    ftip: _In,
    fext: _In | None,
    armature: _In,
    viscous: _In,
    coulomb: _In,
    vscale: _In,
    qdd: _Out,
    ok: _Out,
    threads: int,
) -> None:
    """
    qdd (N, n) = (M + diag(armature))^-1 (tau - ID(q, qd, 0, ftip, fext) - friction(qd)) by
    the ABA; ok (N,) uint8 = 0 and qdd = NaN where a D_i <= 0 or q is not finite.
    """

def simulate(
    C: _In,
    k: _In,
    A: _In,
    G: _In,
    Ttip: _In,
    parent: _In,
    tip: int,
    t: _In,
    tau: _In,
    ftip: _In,
    fext: _In | None,
    vdot0: _In,
    armature: _In,
    viscous: _In,
    coulomb: _In,
    vscale: _In,
    dt: float,
    q: _Out,
    qd: _Out,
    qdd: _Out,
) -> tuple[int, int, float]:
    """
    kernel.simulate_rows: RK4 from (q[0], qd[0]) at t[0] through t (K,) under tau (K, n);
    fills q[1:], qd[1:], qdd; returns (status, row, time).
    """

def simulate_floating(
    C: _In,
    k: _In,
    A: _In,
    G: _In,
    Ttip: _In,
    parent: _In,
    tip: int,
    Gb: _In,
    t: _In,
    tau: _In,
    ftip: _In,
    fext: _In | None,
    vdot0: _In,
    g: _In,
    armature: _In,
    viscous: _In,
    coulomb: _In,
    vscale: _In,
    dt: float,
    pose: _Out,
    twist: _Out,
    q: _Out,
    qd: _Out,
    acc: _Out,
) -> tuple[int, int, float]:
    """
    kernel.simulate_floating_rows: RK4 on SE(3) x R^n from row 0 through t (K,) under
    tau (K, n + 6); fills pose, twist, q, qd from row 1, acc; returns (status, row, time).
    """

def csv_lines(buf: _In) -> int:
    """
    Lines in buf (uint8): the newlines, plus one for a last line without its own.
    """

def csv_parse(buf: _In, ncol: int, slot: _In, out: _Out, threads: int) -> int:
    """
    Parse the whole data lines buf (uint8) of ncol fields into out (k, csv_lines(buf)),
    field j into row slot[j] (int32, -1: skipped); the rows parsed, or -1 when the
    piece is not plain (quotes, spaces, blank lines, nan, ragged lines...).
    """

def csv_max_field(precision: int) -> int:
    """
    Bytes a value takes at most in csv_format, with its separator (precision 0: shortest).
    """

def csv_format(
    columns: Sequence, lo: int, hi: int, out: _Out, threads: int, precision: int = 0
) -> int:
    """
    Rows lo..hi-1 of the float64 columns as CSV lines (LF) into out (uint8, of at least
    (hi - lo) * len(columns) * csv_max_field(precision) bytes); the bytes written.
    precision 0: shortest round trip laid out as polars does; else %.<precision>g.
    """

def isas() -> list[str]:
    """The instruction sets this CPU can run the drivers with."""

def _sincos(x: _In, s: _Out, c: _Out) -> None:
    """s, c (N,) = the kernel's sin x, cos x (a test hook)."""

def _use_isa(name: str) -> bool:
    """Run the drivers with this instruction set from now on (a test hook); False if the
    CPU can't."""

def isa() -> str:
    """The instruction set the drivers run with on this CPU."""

def regressor(T: _In, V: _In, Vd: _In, A: _In, parent: _In, fb: int, Y: _Out, threads: int) -> None:
    """
    The rigid bodies' columns of the regressor Y (N, 6 fb + n, P) from the kernel's
    dump T (slots, 12, N), V, Vd (slots, 6, N), screws A (n, 6) and parent slots
    (slots,) int32 (fb = 1: slot 0 the floating base); see rnea.kernel.regressor.
    """

def id_derivatives(
    C: _In,
    k: _In,
    A: _In,
    G: _In,
    Ttip: _In,
    parent: _In,
    tip: int,
    q: _In,
    qd: _In,
    qdd: _In,
    vdot0: _In,
    ftip: _In,
    fext: _In | None,
    armature: _In,
    viscous: _In,
    coulomb: _In,
    vscale: _In,
    dq: _Out,
    dqd: _Out,
    dqdd: _Out,
    threads: int,
) -> None:
    """
    dq, dqd, dqdd (N, n, n) = d tau_i / d (q_j, qd_j, qdd_j) of ID(q, qd, qdd, ftip,
    fext) + armature qdd + friction(qd), [row][i][j].
    """

def floating_id_derivatives(
    C: _In,
    k: _In,
    A: _In,
    G: _In,
    Ttip: _In,
    parent: _In,
    tip: int,
    Gb: _In,
    q: _In,
    qd: _In,
    qdd: _In,
    pose: _In,
    twist: _In,
    dtwist: _In,
    g: _In,
    vdot0: _In,
    ftip: _In,
    fext: _In | None,
    armature: _In,
    viscous: _In,
    coulomb: _In,
    vscale: _In,
    dq: _Out,
    dqd: _Out,
    dqdd: _Out,
    threads: int,
) -> None:
    """
    A floating base: dq, dqd, dqdd (N, n + 6, n + 6), the base first (rows: its
    residual wrench (m, f); columns: a body twist (w, v) right-multiplying its pose,
    its body twist, its twist's derivative), [row][i][j].
    """
