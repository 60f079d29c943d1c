"""Types of rnea's compiled core (module.cpp): the drivers on a core Model.

Made from the bindings' signatures (``python -m nanobind.stubgen -m rnea.kernel._core``
gives the same names), the array types named: the bindings take C-contiguous arrays of
the dtype and shape each docstring gives (read-only inputs, outputs written in place).
"""

from collections.abc import Sequence
from typing import Any, TypeAlias

from numpy.typing import NDArray

_In: TypeAlias = NDArray[Any]
_Out: TypeAlias = NDArray[Any]

LANES: int

class CoordinateMap:
    """A map from rows of nu coordinates to a model's n kernel joints, copied and checked
    once: kernel joint j reads column source[j] (n,) int32, q_k = scale[j] q + shift[j]
    (shift (n,) or None: nothing added), qd_k and qdd_k scale[j] times theirs; carrier
    (nu,) int32 the kernel joint that is each column (scale 1); the forces back by P^T
    in a fixed order (carrier's, then the other joints in increasing order). The
    kernel joints' terms (armature, viscous (n,), coulomb (3, n), vscale (n,), all or
    None) added to tau_k first, as rnea.inverse_dynamics adds them. Ball joints: balls
    (nb, 8) int32, each its quaternion's first q column, its first v column and its 6
    kernel joints (positioning first; source -1 there), the q rows nq columns wide
    (-1: nu), vsource (n,) int32 each joint's v column (None: source).
    """

    def __init__(
        self, source: _In, scale: _In, shift: _In | None, carrier: _In,
        armature: _In | None = None, viscous: _In | None = None, coulomb: _In | None = None,
        vscale: _In | None = None, vsource: _In | None = None, balls: _In | None = None,
        nq: int = -1,
    ) -> None: ...  # fmt: skip
    @property
    def n(self) -> int: ...
    @property
    def nu(self) -> int: ...
    @property
    def mimics(self) -> int: ...
    @property
    def balls(self) -> int: ...
    def ball_sincos(self, q: _In, S: _Out, C: _Out) -> None:
        """S, C (N, nb, 3) sin and cos of each ball's positioning angles (a, b, g),
        R = Rx(a) Ry(b) Rz(g), of its quaternion in rows q (N, nq), as inverse dynamics
        stages them (from R, no angles)."""

class Model:
    """One robot for the drivers: Model.kernel_constants (C, k, A, G, Ttip,
    parent, tip) and a floating base's inertia Gb (6, 6) in {b} or None,
    copied and checked once; its threads' workspaces kept across calls.
    """

    def __init__(
        self, C: _In, k: _In, A: _In, G: _In, Ttip: _In, parent: _In, tip: int,
        Gb: _In | None = None,
    ) -> None: ...  # fmt: skip
    @property
    def n(self) -> int: ...
    @property
    def nv(self) -> int: ...
    @property
    def floating(self) -> bool: ...
    def newton_euler(
        self, q: _In, qd: _In, qdd: _In, vdot0: _In, ftip: _In, fext: _In | None, tau: _Out,
        T: _Out, V: _Out, Vd: _Out, F: _Out, dump: bool, threads: int, pose: _In | None = None,
        twist: _In | None = None, dtwist: _In | None = None, g: _In | None = None,
        coordinates: CoordinateMap | None = None, own: _Out | None = None,
        kernel_tau: _Out | None = None, fma: bool = False,
    ) -> None:  # fmt: skip
        """tau (N, nv) = ID(q, qd, qdd, ftip, fext) for q, qd, qdd (N, n), ftip (1 or N, 6),
        fext (1 or N, b, 6) or None (b = n, or n + 1 with a floating base, 0 the base's);
        with dump, T (b, 12, N) and V, Vd, F (b, 6, N) too (else not touched). A
        floating base: its pose (N, 7), twist, dtwist (N, 6) or None, gravity g (3,) in
        {s}; tau's first 6 its residual wrench (m, f) on {b}. With coordinates (a
        CoordinateMap of nu columns): q, qd, qdd (N, nu) the coordinates' rows, tau
        (N, nv - n + nu) = P^T (tau_k + the map's joint terms), own (N, n - nu) or None
        the other kernel joints' (the mimics') own tau_k; a ball's positioning joints
        take sin and cos of their angles from its quaternion; kernel_tau (N, nv) or
        None the kernel's own tau (no joint terms).
        """

    def newton_euler_columns(
        self, N: int, columns: Sequence[_In], vdot0: _In, g: _In | None, tau: _Out,
        peak: _Out, bad: _Out, threads: int,
    ) -> None:  # fmt: skip
        """tau (N, nv) at any strides = ID(q, qd, qdd, ftip) of N rows of columns (each a
        1-d float64 array of N rows at any stride, 0 for a constant): q1..qn, qd1..qdn,
        qdd1..qddn, ftip (6) and with a floating base its pose (7), twist (6), dtwist
        (6), gravity g (3,) in {s} (vdot0 zero); the columns after those only scanned.
        peak (K,) and bad (K,) int64 accumulate each column's largest finite |x| and
        its count of values that are not finite. The bits of newton_euler's tau.
        """

    def mass_matrix_columns(
        self, N: int, columns: Sequence[_In], armature: _In, Mq: _Out, peak: _Out, bad: _Out,
        threads: int,
    ) -> None:  # fmt: skip
        """Mq (N, nv * nv) at any strides = M(q) + diag(armature), row-major entries, of N
        rows of columns q1..qn (1-d float64 arrays of N rows at any stride; any after
        them only scanned into peak and bad as newton_euler_columns scans them).
        """

    def forward_dynamics_columns(
        self, N: int, columns: Sequence[_In], vdot0: _In, armature: _In, viscous: _In,
        coulomb: _In, vscale: _In, qdd: _Out, ok: _Out, peak: _Out, bad: _Out, threads: int,
        g: _In | None = None,
    ) -> None:  # fmt: skip
        """qdd (N, nv) at any strides and ok (N,) uint8 by the ABA, as forward_dynamics, of N
        rows of columns q1..qn, qd1..qdn, tau1..taun, ftip (6) and with a floating base
        its pose (7), twist (6) and the wrench on it (6), gravity g (3,) in {s} (vdot0
        zero), the base's accelerations first (1-d float64 arrays of N rows at any
        stride; any after them only scanned into peak and bad).
        """

    def mass_matrix(
        self, q: _In, armature: _In, Mq: _Out, threads: int,
    ) -> None:  # fmt: skip
        """Mq (N, nv, nv) = M(q) + diag(armature) for q (N, n), by the CRBA (a floating
        base's body twist first).
        """

    def forward_dynamics(
        self, q: _In, qd: _In, tau: _In, vdot0: _In, ftip: _In, fext: _In | None, armature: _In,
        viscous: _In, coulomb: _In, vscale: _In, qdd: _Out, ok: _Out, threads: int,
        pose: _In | None = None, twist: _In | None = None, g: _In | None = None,
    ) -> None:  # fmt: skip
        """qdd (N, nv) = (M + diag(armature))^-1 (tau - ID(q, qd, 0, ftip, fext) -
        friction(qd)) by the ABA from tau (N, nv); ok (N,) uint8 = 0 and qdd = NaN where
        a D_i <= 0 or q is not finite. A floating base: its pose (N, 7), twist (N, 6),
        gravity g (3,); qdd's first 6 its Vdot_b.
        """

    def simulate(
        self, t: _In, tau: _In, ftip: _In, fext: _In | None, vdot0: _In, armature: _In,
        viscous: _In, coulomb: _In, vscale: _In, dt: float, q: _Out, qd: _Out, qdd: _Out,
        pose: _Out | None = None, twist: _Out | None = None, g: _In | None = None,
    ) -> tuple[int, int, float]:  # fmt: skip
        """RK4 from (q[0], qd[0]) at t[0] through t (K,) under tau (K, nv); fills q[1:],
        qd[1:], qdd (K, nv); a floating base also pose (K, 7), twist (K, 6) from row 1
        (row 0 the initial state), with gravity g (3,). Returns (status, row, time).
        """

    def id_derivatives(
        self, q: _In, qd: _In, qdd: _In, vdot0: _In, ftip: _In, fext: _In | None, armature: _In,
        viscous: _In, coulomb: _In, vscale: _In, dq: _Out, dqd: _Out, dqdd: _Out, threads: int,
        pose: _In | None = None, twist: _In | None = None, dtwist: _In | None = None,
        g: _In | None = None,
    ) -> None:  # fmt: skip
        """dq, dqd, dqdd (N, nv, nv) = d tau_i / d (q_j, qd_j, qdd_j) of ID(q, qd, qdd, ftip,
        fext) + armature qdd + friction(qd), [row][i][j]. A floating base (its pose,
        twist, dtwist, g as newton_euler's): the base first (rows: its residual wrench
        (m, f); columns: a body twist (w, v) right-multiplying its pose, its body twist,
        its twist's derivative).
        """

    def regressor(
        self, T: _In, V: _In, Vd: _In, Y: _Out, threads: int,
    ) -> None:  # fmt: skip
        """The rigid bodies' columns of the regressor Y (N, nv, P) from newton_euler's dump
        T (b, 12, N), V, Vd (b, 6, N) (b = n, or n + 1 with the base first); see
        rnea.kernel.regressor.
        """

    def kinematics(
        self, q: _In, qd: _In | None = None, qdd: _In | None = None, slots: _In | None = None,
        M: _In | None = None, reference: int = 0, body_slots: _In | None = None,
        bodies: _In | None = None, body_G: _In | None = None, mass: float = 0.0,
        P: _In | None = None, T: _Out | None = None, Q: _Out | None = None,
        J: _Out | None = None, V: _Out | None = None, A: _Out | None = None,
        com: _Out | None = None, vcom: _Out | None = None, h: _Out | None = None,
        Ag: _Out | None = None, threads: int = 1,
        pose: _In | None = None, twist: _In | None = None, dtwist: _In | None = None,
    ) -> None:  # fmt: skip
        """Frame kinematics of rows q (N, n) (qd, qdd (N, n) or None: zeros), gravity off:
        for k frames (slots (k,) int32, 0 the base, j + 1 kernel joint j's link; M (k, 12)
        each frame's pose [R | p] in its slot), in reference 0 local, 1 world, 2 aligned:
        T (N, k, 4, 4) T_{0,f}, Q (N, k, 7) as (x, y, z, qw, qx, qy, qz) (qw >= 0),
        J (N, k, 6, nv), V, A (N, k, 6) the twist and spatial acceleration; for the
        bodies (body_slots (nb,) int32; bodies (nb, 10) m, c (3,), the inertia about c
        (xx, xy, xz, yy, yz, zz) in the slot; body_G (nb, 6, 6); mass their sum): com,
        vcom (N, 3), h (N, 6) = (k_G, l), Ag (N, 6, nv). With P (n, nu), qd = P u: J's
        and Ag's columns the nu of u (after a floating base's 6). Each output None or
        written in place. A floating base: its pose (N, 7), twist, dtwist (N, 6).
        """

    def contacts(
        self, q: _In, qd: _In | None, pose: _In, twist: _In, dtwist: _In | None, slots: _In,
        M: _In, kind: _In, point: _In, weight: _In, screw: _In | None, joint: _In | None,
        carries: _In | None,
        height: float, speed: float, scale: float, rtol: float, find_active: bool,
        solve: bool, apply: bool, tau: _Out, active: _Out, x: _Out, pc: _Out,
        ok: _Out | None = None, qp: _Out | None = None, d: _Out | None = None,
        b: _Out | None = None, R: _Out | None = None, threads: int = 1,
        qcol: _In | None = None,
    ) -> None:  # fmt: skip
        """Contact wrenches of rows (rnea.kernel.contacts): frames slots (F,) int32, M (F, 12):
        the k contacts', the base (slot 0), the a carriers' (j + 1, increasing); kind (k,)
        int32 0 free 1 point 2 surface, point (k, 3), weight (k,), screw (a, 6), joint (a,)
        int32 their columns of tau less 6, carries (k, a) uint8; the model may be the part
        of a robot that carries the contacts. tau (N, 6 + n) the robot's inverse dynamics
        (less J^T x with apply), active (N, k)
        uint8 (found with find_active), x (N, k, 6) (solved with solve), pc (N, k, 3); ok,
        qp (N,) uint8; d (N, k, 3), b (N, 6), R (N, k, 9) for the QP; qcol (n,) int32 the
        model's joints' columns of q, qd (None: q, qd (N, n)). See contacts.hpp.
        """

def contact_qp_points(
    Aw: _In, b: _In, R: _In, cols: _In, mu: _In, tol: float, newton: int, prox_newton: int,
    prox: _In, u: _Out, ok: _Out, threads: int = 1,
) -> None:  # fmt: skip
    """The contact QP of rows of point and free contacts (rnea.kernel.contact_qp): u (N, m)
    the least |u| with Aw u = b (Aw (N, 6, m), b (N, 6)) and the q point forces
    u[cols[c]:cols[c]+3] (cols (q,) int32) in their exact cones (R (N, q, 3, 3) the
    contact frames, mu (q,)), the least residual where infeasible; ok (N,) uint8. See
    contact_qp.hpp."""

def gather_columns(
    N: int, columns: Sequence[_In], out: _Out, peak: _Out, bad: _Out, threads: int,
) -> None:  # fmt: skip
    """out (N, K) row-major = the K columns (1-d float64 arrays of N rows at any stride),
    with their stats as newton_euler_columns scans them."""

def isas() -> list[str]:
    """The instruction sets this CPU can run the drivers with."""

def _sincos(
    x: _In,
    s: _Out,
    c: _Out,
) -> None:
    """s, c (N,) = the kernel's sin x, cos x (a test hook)."""

def _use_isa(
    name: str,
) -> bool:
    """Run the drivers with this instruction set from now on (a test hook); False if the
    CPU can't.
    """

def isa() -> str:
    """The instruction set the drivers run with on this CPU."""

def fma_isa() -> str:
    """The fused multiply-add build inverse dynamics runs with on request (fma=True):
    'avx512f_fma' or 'avx2_fma', '' where this build or CPU has none."""
