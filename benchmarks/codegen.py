"""The generated-code peer: the Newton-Euler recursion of one robot unrolled with its
constants folded (what Pinocchio's CodeGen, casadi's C export and RobCoGen give), against
rnea.inverse_dynamics, rnea.mass_matrix and rnea.forward_dynamics at 1 thread on the same
rows.

For each robot (UR5, Panda, TALOS fixed and on a floating base, from example-robot-data's
URDF), a casadi SX expression of the recursion of :mod:`rnea.kernel.reference` is built
from the model's kernel constants (T_{i,lambda(i)} = C0 + sin(k q) C1 + cos(k q) C2 + q C3,
A_i, G_i, the base's G_b), exported to C by casadi's CodeGenerator, compiled with
``gcc -O3 -march=native -shared -fPIC`` in a temporary directory with a small C driver that
calls it over arrays of rows and times the loop with clock_gettime (ns per row). Two
variants: sin and cos inside the expression (libm's, one call each per joint), and
"vectorised trig", where the driver computes sin and cos of all the joints of a block of
rows ahead of the recursion, in one loop of straight-line arithmetic (the same Cody-Waite
reduction and fdlibm polynomials as rnea's kernel, valid for |k q| <= 1e5) that gcc turns
into SIMD code, and passes them to an SX function of (sin, cos, q, qd, qdd) (q is read only
by prismatic joints). M(q) is the Jacobian of the recursion in the accelerations (at rest,
without gravity); forward dynamics an unrolled Cholesky solve of it against tau minus the
recursion at zero acceleration (not an articulated-body algorithm). The joint terms rnea
adds (armature, viscous and Coulomb friction) are in the expressions too. Both variants are
checked against rnea (inverse dynamics also against Pinocchio when it is installed) to
1e-12 relative before they are timed. M(q) is timed on fewer rows (its output is nv^2 a
row; :data:`M_BYTES`).

casadi (the ``bench`` extra) and gcc are needed; the part is skipped with a note otherwise.
"""

from __future__ import annotations

import ctypes
import os
import shutil
import subprocess
import time

import numpy as np

import rnea
from rnea.kernel import core
from rnea.trajectory import sine_trajectory

from .common import best_interleaved, have, scratch, section
from .references import pinocchio_model
from .trees import humanoid_urdf

#: Relative agreement (to the largest |tau| of the rows) the generated code must reach.
TOLERANCE = 1e-12
#: Output bytes of the M(q) timings (nv^2 doubles a row): fewer rows than the others.
M_BYTES = 64 << 20
#: Rows per block of the vectorised trig.
BLOCK = 64
#: rnea's speed-up over the generated code with vectorised trig that each computation must
#: reach at 1 thread (its goal in the target column): inverse dynamics 1.5x (goal 2x), M(q)
#: and forward dynamics as fast.
TARGETS = {"id": (1.5, 2.0), "m": (1.0, None), "fd": (1.0, None)}

# ---------------------------------------------------------------------------------------
# The SX recursion


def _ad(T, x):
    """Ad_T (w, v) for T = [R | p] as 12 entries row-major: (R w, p x R w + R v)."""
    a = [T[4 * r] * x[0] + T[4 * r + 1] * x[1] + T[4 * r + 2] * x[2] for r in range(3)]
    b = [T[4 * r] * x[3] + T[4 * r + 1] * x[4] + T[4 * r + 2] * x[5] for r in range(3)]
    p = T[3], T[7], T[11]
    return [
        a[0],
        a[1],
        a[2],
        p[1] * a[2] - p[2] * a[1] + b[0],
        p[2] * a[0] - p[0] * a[2] + b[1],
        p[0] * a[1] - p[1] * a[0] + b[2],
    ]


def _ad_transpose(T, F):
    """Ad_T^T (m, f): (R^T (m - p x f), R^T f)."""
    p = T[3], T[7], T[11]
    m, f = F[:3], F[3:]
    u = [
        m[0] - (p[1] * f[2] - p[2] * f[1]),
        m[1] - (p[2] * f[0] - p[0] * f[2]),
        m[2] - (p[0] * f[1] - p[1] * f[0]),
    ]
    return [sum(T[4 * r + c] * u[r] for r in range(3)) for c in range(3)] + [
        sum(T[4 * r + c] * f[r] for r in range(3)) for c in range(3)
    ]


def _cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def _mul(G, x):
    """G x for a constant 6x6 G; zero entries contribute nothing (folded)."""
    return [sum((float(G[r, c]) * x[c] for c in range(6) if G[r, c] != 0.0), 0.0) for r in range(6)]


def _body(G, V, Vd, F):
    """F + G Vd - ad_V^T (G V): a link's wrench from its motion and what acts on it."""
    P = _mul(G, V)
    g = _mul(G, Vd)
    w, v = V[:3], V[3:]
    top = [a + b for a, b in zip(_cross(w, P[:3]), _cross(v, P[3:]))]
    bottom = _cross(w, P[3:])
    return [F[e] + g[e] + (top + bottom)[e] for e in range(6)]


def _rotation(pose):
    """R_sb from the pose (x, y, z, qw, qx, qy, qz), the quaternion normalised."""
    import casadi as ca

    d = ca.sqrt(pose[3] ** 2 + pose[4] ** 2 + pose[5] ** 2 + pose[6] ** 2)
    w, x, y, z = (pose[3 + e] / d for e in range(4))
    return [
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ]


def _joint_terms(model, j, qd, qdd, friction=True):
    """armature qdd + viscous qd + (coulomb_pos if qd >= 0 else coulomb_neg)
    tanh(qd / coulomb_velocity) + offset of joint j, zero terms left out (only the armature
    without ``friction``)."""
    import casadi as ca

    arm, visc = float(model.armature[j]), float(model.viscous[j])
    cp, cn = float(model.coulomb_pos[j]), float(model.coulomb_neg[j])
    off = float(model.offset[j])
    out = arm * qdd if arm else 0.0
    if not friction:
        return out
    if visc:
        out = out + visc * qd
    if cp or cn:
        c = cp if cp == cn else ca.if_else(qd >= 0, cp, cn)
        out = out + c * ca.tanh(qd / float(model.coulomb_velocity[j]))
    return out + off if off else out


def _transforms(model, q, S=None, Cs=None):
    """T_{i,lambda(i)} (12 entries each) of links 1..n (index 0 unused), from q or, given,
    S = sin(k q) and Cs = cos(k q) (lists of n)."""
    import casadi as ca

    kc = model.kernel_constants
    T = [None]
    for j in range(model.n):
        k = float(kc.k[j])
        if k == 0.0:
            s, c = 0.0, 1.0
        elif S is not None:
            s, c = S[j], Cs[j]
        else:
            s, c = ca.sin(k * q[j]), ca.cos(k * q[j])
        Cj = kc.C[j]
        T.append(
            [
                float(Cj[0, e]) + s * float(Cj[1, e]) + c * float(Cj[2, e]) + q[j] * float(Cj[3, e])
                for e in range(12)
            ]
        )
    return T


def _newton_euler(model, T, qd, qdd, V0, Vd0, friction=True):
    """The recursion on the transforms T: (nv,) list, the base's residual wrench first for
    a floating base (V0, Vd0 its twist and acceleration, gravity included), then the joint
    torques with their joint terms."""
    kc = model.kernel_constants
    n = model.n
    V, Vd = [V0] + [None] * n, [Vd0] + [None] * n
    for j in range(n):
        i, p = j + 1, int(kc.parent[j]) + 1
        a = [float(x) for x in kc.A[j]]
        Vi = [x + a[e] * qd[j] for e, x in enumerate(_ad(T[i], V[p]))]
        w, v = Vi[:3], Vi[3:]
        adA = _cross(w, a[:3]) + [x + y for x, y in zip(_cross(w, a[3:]), _cross(v, a[:3]))]
        Vd[i] = [x + adA[e] * qd[j] + a[e] * qdd[j] for e, x in enumerate(_ad(T[i], Vd[p]))]
        V[i] = Vi
    F = [[0.0] * 6 for _ in range(n + 1)]
    tau = [None] * n
    for i in range(n, 0, -1):
        j, p = i - 1, int(kc.parent[i - 1]) + 1
        Fi = _body(kc.G[j], V[i], Vd[i], F[i])
        tau[j] = sum(Fi[e] * float(kc.A[j, e]) for e in range(6) if kc.A[j, e] != 0.0)
        tau[j] = tau[j] + _joint_terms(model, j, qd[j], qdd[j], friction)
        if p or model.floating:
            F[p] = [x + y for x, y in zip(F[p], _ad_transpose(T[i], Fi))]
    if model.floating:
        return _body(np.asarray(model.base_G), V[0], Vd[0], F[0]) + tau
    return tau


def _base_acceleration(model, R, dtwist):
    """Vdot_0 = (dw_b, dv_b - R_sb^T g) (with R None, a fixed base: (0, -g))."""
    g = [float(x) for x in model.gravity]
    if R is None:
        return [float(x) for x in model.vdot0]
    return [dtwist[e] for e in range(3)] + [
        dtwist[3 + c] - sum(R[r][c] * g[r] for r in range(3)) for c in range(3)
    ]


def _cholesky_solve(M, b):
    """x = M^-1 b for a symmetric positive definite SX matrix M (unrolled; the structural
    zeros of a tree's M fold away) and a list b."""
    import casadi as ca

    nv = len(b)
    L = [[0.0] * nv for _ in range(nv)]
    for j in range(nv):
        d = M[j, j] - sum(L[j][k] * L[j][k] for k in range(j))
        L[j][j] = ca.sqrt(d)
        for i in range(j + 1, nv):
            L[i][j] = (M[i, j] - sum(L[i][k] * L[j][k] for k in range(j))) / L[j][j]
    y = [None] * nv
    for i in range(nv):
        y[i] = (b[i] - sum(L[i][k] * y[k] for k in range(i))) / L[i][i]
    x = [None] * nv
    for i in range(nv - 1, -1, -1):
        x[i] = (y[i] - sum(L[k][i] * x[k] for k in range(i + 1, nv))) / L[i][i]
    return x


#: The inputs of each computation after q (and sin, cos with vectorised trig); a floating
#: base's pose (and twist) follow.
KINDS = {"id": ("qd", "qdd"), "m": (), "fd": ("qd", "tau")}


def dynamics_function(
    model: rnea.Model, kind: str = "id", trig: bool = False, name: str | None = None
):
    """A casadi Function of ``model``'s inverse dynamics ("id"), mass matrix ("m") or
    forward dynamics ("fd"), with no tip wrench and no loads.

    Inputs, each a column: q (n,), then qd, qdd (id) or qd, tau (fd; tau (nv,), a floating
    base's wrench first), then for a floating base (id and fd) the pose (7,: x, y, z, qw,
    qx, qy, qz), the body twist (6,: w, v in {b}) and, for id, its derivative; with
    ``trig``, sin(k q) and cos(k q) (n,) first. Output, as rnea computes it: the torques
    (nv,: the base's residual wrench (m, f) in {b} first), M(q) (nv, nv) with the armature
    on its diagonal (the base first), or (Vdot_b, qdd) (nv,).

    M is the Jacobian of the recursion in the accelerations at rest without gravity (it is
    linear in them); forward dynamics an unrolled Cholesky solve of M against tau minus the
    recursion at zero acceleration.
    """
    import casadi as ca

    n, nv = model.n, model.nv
    q = ca.SX.sym("q", n)
    syms = {x: ca.SX.sym(x, nv if x == "tau" else n) for x in KINDS[kind]}
    ins = [q] + [syms[x] for x in KINDS[kind]]
    S = Cs = None
    if trig:
        S, Cs = ca.SX.sym("s", n), ca.SX.sym("c", n)
        ins = [S, Cs, *ins]
    R = pose = twist = dtwist = None
    if model.floating and kind != "m":  # M in {b} is the same in every pose
        pose, twist = ca.SX.sym("pose", 7), ca.SX.sym("twist", 6)
        ins += [pose, twist]
        R = _rotation(pose)
        if kind == "id":
            dtwist = ca.SX.sym("dtwist", 6)
            ins.append(dtwist)

    def listed(x):
        return None if x is None else [x[e] for e in range(x.shape[0])]

    T = _transforms(model, listed(q), listed(S), listed(Cs))
    V0 = listed(twist) if twist is not None else [0.0] * 6
    if kind == "id":
        out = _newton_euler(
            model,
            T,
            listed(syms["qd"]),
            listed(syms["qdd"]),
            V0,
            _base_acceleration(model, R, listed(dtwist)),
        )
        result = ca.vertcat(*out)
    else:
        # M: the recursion at rest, without gravity, in the accelerations (base first).
        acc = ca.SX.sym("acc", nv)
        a = [acc[e] for e in range(nv)]
        nb = nv - n
        Vd0 = a[:6] if model.floating else [0.0] * 6
        M = ca.densify(
            ca.jacobian(
                ca.vertcat(
                    *_newton_euler(model, T, [0.0] * n, a[nb:], [0.0] * 6, Vd0, friction=False)
                ),
                acc,
            )
        )
        if kind == "m":
            result = M
        else:
            h = _newton_euler(
                model, T, listed(syms["qd"]), [0.0] * n, V0, _base_acceleration(model, R, [0.0] * 6)
            )
            tau = listed(syms["tau"])
            result = ca.vertcat(*_cholesky_solve(M, [tau[e] - h[e] for e in range(nv)]))
    return ca.Function(name or kind + ("_trig" if trig else ""), ins, [ca.densify(result)])


def inverse_dynamics_function(model: rnea.Model, trig: bool = False, name: str = "id"):
    """:func:`dynamics_function` of the torques."""
    return dynamics_function(model, "id", trig, name)


# ---------------------------------------------------------------------------------------
# The C driver

_DRIVER = r"""
#include <math.h>
#include <stdlib.h>
#include <time.h>
#include "gen.c"

#define BLOCK %(block)d

/* S[e], C[e] = sin, cos of k[e] x[e] for e < m, by Cody-Waite reduction and fdlibm's
   polynomials in straight-line code (the quadrant chosen by arithmetic): one SIMD loop. */
static void sincos_block(long m, const double *restrict k, const double *restrict x,
                         double *restrict S, double *restrict C) {
    for (long e = 0; e < m; ++e) {
        double a = k[e] * x[e];
        /* n = a 2/pi rounded to the nearest integer (|a| < 2^51): libm's floor is a
           call, which would keep the loop scalar */
        double n = (a * 6.36619772367581382433e-01 + 6755399441055744.0) - 6755399441055744.0;
        double r = a - n * 1.57079632673412561417e+00;
        double w = n * 6.07710050630396597660e-11;
        double y = r - w;
        y = y - (n * 2.02226624879595063154e-21 - ((r - y) - w));
        double z = y * y;
        double sp = y + y * z * (-1.66666666666666324348e-01 + z * (8.33333333332248946124e-03
            + z * (-1.98412698298579493134e-04 + z * (2.75573137070700676789e-06
            + z * (-2.50507602534068634195e-08 + z * 1.58969099521155010221e-10)))));
        double cp = 1.0 - 0.5 * z + z * z * (4.16666666666666019037e-02 + z * (
            -1.38888888888741095749e-03 + z * (2.48015872894767294178e-05 + z * (
            -2.75573143513906633035e-07 + z * (2.08757232129817482790e-09
            + z * -1.13596475577881948265e-11)))));
        int q = (int)n & 3;                              /* the quadrant */
        double s = (q & 1) ? cp : sp;
        double c = (q & 1) ? sp : cp;
        S[e] = (q & 2) ? -s : s;
        C[e] = ((q + 1) & 2) ? -c : c;
    }
}

typedef int (*fn_t)(const casadi_real **, casadi_real **, casadi_int *, casadi_real *, int);
typedef int (*work_t)(casadi_int *, casadi_int *, casadi_int *, casadi_int *);

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

/* Evaluates function `which` on rows 0..N-1 (input i of row r at in[i] + r width[i], the
   output at out + r nout) and returns the wall time in ns per row. With trig, in[0] is q
   (n wide) and sin(k q), cos(k q) are computed ahead, BLOCK rows at a time. */
static const fn_t FNS[6] = {id, id_trig, m, m_trig, fd, fd_trig};
static const work_t WORK[6] = {id_work, id_trig_work, m_work, m_trig_work, fd_work,
                               fd_trig_work};

/* Function `which` (2 kind + trig; kinds 0 id, 1 m, 2 fd). */
double run(long N, int nin, const double *const *in, const int *width, double *out,
           int nout, int which, int n, const double *k) {
    int trig = which & 1;
    fn_t f = FNS[which];
    work_t wf = WORK[which];
    casadi_int na, nr, niw, nw;
    wf(&na, &nr, &niw, &nw);
    const casadi_real **arg = malloc(sizeof(*arg) * (na + 2));
    casadi_real **res = malloc(sizeof(*res) * (nr + 1));
    casadi_int *iw = malloc(sizeof(*iw) * (niw + 1));
    casadi_real *w = malloc(sizeof(*w) * (nw + 1));
    double *S = malloc(sizeof(double) * BLOCK * n), *C = malloc(sizeof(double) * BLOCK * n);
    double *kk = malloc(sizeof(double) * BLOCK * n);
    for (int e = 0; e < BLOCK * n; ++e) kk[e] = k[e %% n];
    int o = trig ? 2 : 0;
    double t = now();
    for (long r0 = 0; r0 < N; r0 += BLOCK) {
        long nb = N - r0 < BLOCK ? N - r0 : BLOCK;
        if (trig) {
            sincos_block(nb * n, kk, in[0] + r0 * n, S, C);
        }
        for (long r = r0; r < r0 + nb; ++r) {
            if (trig) {
                arg[0] = S + (r - r0) * n;
                arg[1] = C + (r - r0) * n;
            }
            for (int i = 0; i < nin; ++i) arg[o + i] = in[i] + r * width[i];
            res[0] = out + r * nout;
            f(arg, res, iw, w, 0);
        }
    }
    t = now() - t;
    free(arg); free(res); free(iw); free(w); free(S); free(C); free(kk);
    return t * 1e9 / N;
}
"""


class Compiled:
    """The two variants of one robot's inverse dynamics, compiled into one shared library
    in ``directory``."""

    def __init__(self, model: rnea.Model, directory):
        import casadi as ca

        self.model = model
        cg = ca.CodeGenerator("gen.c")
        self.flops = {}  # kind: flops of the vectorised-trig variant's function
        for kind in KINDS:
            for trig in (False, True):
                f = dynamics_function(model, kind, trig)
                cg.add(f)
                if trig:
                    self.flops[kind] = flops(f)
        cg.generate(str(directory) + os.sep)
        (directory / "driver.c").write_text(_DRIVER % {"block": BLOCK})
        lib = directory / "codegen.so"
        t = time.perf_counter()
        subprocess.run(
            [
                "gcc",
                "-O3",
                "-march=native",
                "-shared",
                "-fPIC",
                "-o",
                str(lib),
                str(directory / "driver.c"),
                "-lm",
            ],
            check=True,
            cwd=directory,
            capture_output=True,
        )
        self.compile_seconds = time.perf_counter() - t
        with open(directory / "gen.c") as f:
            self.lines = sum(1 for _ in f)
        self.lib = ctypes.CDLL(str(lib))
        self.lib.run.restype = ctypes.c_double
        self.lib.run.argtypes = [
            ctypes.c_long,
            ctypes.c_int,
            ctypes.c_void_p,
            ctypes.c_void_p,
            ctypes.c_void_p,
            ctypes.c_int,
            ctypes.c_int,
            ctypes.c_int,
            ctypes.c_void_p,
        ]
        self.k = np.ascontiguousarray(model.kernel_constants.k, dtype=np.float64)

    def run(self, kind, inputs, out, trig):
        """ns per row of one pass of ``kind`` ("id", "m", "fd") over the rows; ``inputs``
        C-contiguous (N, width) float64 arrays, those of :func:`dynamics_function` without
        sin and cos; ``out`` (N, ...) written."""
        N = out.shape[0]
        ptrs = (ctypes.c_void_p * len(inputs))(*[x.ctypes.data for x in inputs])
        widths = (ctypes.c_int * len(inputs))(*[x.shape[1] for x in inputs])
        return self.lib.run(
            N,
            len(inputs),
            ctypes.cast(ptrs, ctypes.c_void_p),
            ctypes.cast(widths, ctypes.c_void_p),
            out.ctypes.data,
            out[0].size,
            2 * list(KINDS).index(kind) + int(trig),
            self.model.n,
            self.k.ctypes.data,
        )


#: casadi's arithmetic operations, each counted as one floating-point operation.
_FLOP_OPS = (
    "OP_ADD", "OP_SUB", "OP_MUL", "OP_DIV", "OP_NEG", "OP_SQRT", "OP_SQ", "OP_TWICE",
    "OP_FABS", "OP_FMIN", "OP_FMAX", "OP_TANH", "OP_IF_ELSE_ZERO",
)  # fmt: skip


def flops(function) -> int:
    """Floating-point operations one evaluation of a casadi SX Function performs: its
    instructions that are arithmetic (constants folded, common subexpressions shared)."""
    import casadi as ca

    ops = {getattr(ca, name) for name in _FLOP_OPS if hasattr(ca, name)}
    return sum(1 for k in range(function.n_instructions()) if function.instruction_id(k) in ops)


#: Floating-point operations of one sin and cos pair by the driver's (and rnea's) vectorised
#: reduction and polynomials (the quadrant's selects not counted).
SINCOS_FLOPS = 40


def peak_fp64():
    """(flops per ns, description) of one core's nominal FP64 peak: the clock of
    /proc/cpuinfo ("cpu MHz", the nominal one; turbo not counted) times the FP64 flops a
    cycle of its widest vector ISA (fused multiply-adds counted as two): AVX-512 32 (two
    512-bit FMA units; 16 on AMD's Zen 4, whose AVX-512 runs on 256-bit units, told from
    Zen 5 by its lack of VP2INTERSECT), AVX2 with FMA 16, else 4 (SSE2). None off Linux."""
    try:
        with open("/proc/cpuinfo") as f:
            text = f.read()
    except OSError:
        return None
    mhz = [float(x.split(":")[1]) for x in text.splitlines() if x.startswith("cpu MHz")]
    flags = next((x.split(":")[1].split() for x in text.splitlines() if x.startswith("flags")), [])
    if not mhz:
        return None
    zen4 = "AuthenticAMD" in text and "avx512_vp2intersect" not in flags
    if "avx512f" in flags:
        per, isa = (16, "AVX-512 on 256-bit units") if zen4 else (32, "AVX-512")
    elif "avx2" in flags and "fma" in flags:
        per, isa = 16, "AVX2+FMA"
    else:
        per, isa = 4, "SSE2"
    ghz = max(mhz) / 1000
    return ghz * per, f"{ghz:.2f} GHz x {per} FP64 flops/cycle ({isa})"


def _rows(model, N, seed):
    _, q, qd, qdd = sine_trajectory(model.n, N, seed=seed)
    if not model.floating:
        return [q, qd, qdd], None
    rng = np.random.default_rng(seed)
    quat = rng.standard_normal((N, 4))
    quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    pose = np.c_[rng.uniform(-1, 1, (N, 3)), quat]
    twist, dtwist = rng.normal(0, 1, (N, 6)), rng.normal(0, 2, (N, 6))
    return [q, qd, qdd, pose, twist, dtwist], rnea.BaseState(pose, twist, dtwist)


def _pinocchio_torques(model, path, inputs, rows):
    """Pinocchio's torques of the first ``rows`` rows (as rnea's columns), or None."""
    if not have("pinocchio"):
        return None
    import pinocchio as pin

    if path is None:
        pm = pinocchio_model(model)
    elif model.floating:
        pm = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
    else:
        pm = pin.buildModelFromUrdf(str(path))
    if pm is None:
        return None
    pd = pm.createData()
    q, qd, qdd = (x[:rows] for x in inputs[:3])
    # Pinocchio's rnea has no joint friction nor armature: rnea's are added to its torques.
    terms = model.armature * qdd + rnea.friction_torques(model, qd)
    if not model.floating:
        return np.array([pin.rnea(pm, pd, q[r], qd[r], qdd[r]) for r in range(rows)]) + terms
    pose, tw, dtw = (x[:rows] for x in inputs[3:])
    out = []
    for r in range(rows):
        Q = np.r_[pose[r, :3], pose[r, 4:], pose[r, 3], q[r]]
        t = pin.rnea(
            pm, pd, Q, np.r_[tw[r, 3:], tw[r, :3], qd[r]], np.r_[dtw[r, 3:], dtw[r, :3], qdd[r]]
        )
        out.append(np.r_[t[3:6], t[:3], t[6:] + terms[r]])  # (f, m) -> (m, f)
    return np.array(out)


def _robots():
    """(label, model, URDF path or None) of the robots measured."""
    out = [("UR5", rnea.load_robot("ur5"), None), ("Panda", rnea.load_robot("panda"), None)]
    path = humanoid_urdf()
    if path is not None:
        out.append(("TALOS fixed", rnea.load_robot(path), path))
        out.append(("TALOS floating", rnea.load_robot(path, floating=True), path))
    return out


def _ratio(ours, theirs):
    return (
        f"rnea {theirs / ours:.2f}x faster"
        if ours <= theirs
        else f"rnea {ours / theirs:.2f}x slower"
    )


def _goal(kind):
    need, goal = TARGETS[kind]
    text = f"rnea >= {need:g}x faster" if need > 1 else "rnea at least as fast"
    return text + (f" (goal {goal:g}x)" if goal else "")


def bench_codegen(rep, N):
    if not have("casadi"):
        rep.note(
            "casadi is not installed (pip install casadi, the bench extra): no generated-code peer"
        )
        return
    if shutil.which("gcc") is None:
        rep.note("gcc is not on PATH: no generated-code peer")
        return
    section(
        f"codegen: casadi SX of the recursion exported to C, gcc -O3 -march=native, "
        f"{N:,} rows, vs rnea at 1 thread"
    )
    robots = _robots()
    if len(robots) < 4:
        rep.note("Pinocchio or example-robot-data's TALOS URDF is missing: UR5 and Panda only")
    with scratch("rnea-codegen-") as tmp:
        for label, model, path in robots:
            d = tmp / label.replace(" ", "-")
            d.mkdir()
            _bench_robot(rep, label, model, path, d, N)
    rep.note(
        "codegen: the error figures are max |generated - rnea| / max |rnea| over the "
        "rows (id also against Pinocchio's rnea on 1000 rows, with rnea's joint terms)"
    )


def _bench_robot(rep, label, model, path, d, N):
    """Compile, check and time the generated code of one robot (in directory d)."""
    lib = Compiled(model, d)
    inputs, base = _rows(model, N, seed=5)
    inputs = [np.ascontiguousarray(x, dtype=np.float64) for x in inputs]
    q, qd, qdd = inputs[:3]
    extra = inputs[3:]  # a floating base's pose, twist, dtwist
    tau = rnea.inverse_dynamics(model, q, qd, qdd, base=base, threads=1)
    rows_m = max(100, min(N, M_BYTES // (model.nv * model.nv * 8)))
    fd_base = rnea.BaseState(extra[0], extra[1]) if model.floating else None
    # rnea writes into reused out= arrays where it takes one, as the generated code writes
    # into its own (a fresh array's page faults are not the kernel's).
    tau_out, tau_fma = np.empty_like(tau), np.empty_like(tau)
    m_out = np.empty((rows_m, model.nv, model.nv))
    cases = {
        "kernel": (
            "id",
            [q, qd, qdd, *extra],
            lambda: rnea.inverse_dynamics(model, q, qd, qdd, base=base, threads=1, out=tau_out),
        ),
        # The opt-in fused multiply-add build of the recursion, where this CPU has one (its
        # bits are not the default's: docs/performance.md, "The same bits").
        **(
            {
                f"kernel with fma=True ({core.fma_isa()})": (
                    "id",
                    [q, qd, qdd, *extra],
                    lambda: rnea.inverse_dynamics(
                        model, q, qd, qdd, base=base, threads=1, out=tau_fma, fma=True
                    ),
                )
            }
            if core.fma_isa()
            else {}
        ),
        "M(q)": (
            "m",
            [q[:rows_m]],
            lambda: rnea.mass_matrix(model, q[:rows_m], threads=1, out=m_out),
        ),
        "forward dynamics": (
            "fd",
            [q, qd, tau, *extra[:2]],
            lambda: rnea.forward_dynamics(model, q, qd, tau, base=fd_base, threads=1),
        ),
    }
    notes = []
    for what, (kind, ins, ours_fn) in cases.items():
        ref = ours_fn()
        rows = ref.shape[0]
        scale = np.abs(ref).max()
        plain, trig = np.empty_like(ref), np.empty_like(ref)
        lib.run(kind, ins, plain, False)
        lib.run(kind, ins, trig, True)
        err = {
            "": np.abs(plain - ref).max() / scale,
            "vectorised trig ": np.abs(trig - ref).max() / scale,
        }
        if kind == "id":
            pin_tau = _pinocchio_torques(model, path, inputs, 1000)
            if pin_tau is not None:
                err["Pinocchio "] = np.abs(plain[:1000] - pin_tau).max() / scale
        bad = {k: v for k, v in err.items() if not v <= TOLERANCE}
        if bad:
            rep.add(f"{what} vs generated code, {label}", "failed", "", "", "", False)
            rep.note(
                f"codegen {label}, {kind}: disagrees with rnea: "
                + ", ".join(f"{k}{v:.1e}" for k, v in bad.items())
            )
            continue
        ns = {False: [], True: []}
        kernel_flops = lib.flops[kind] + SINCOS_FLOPS * model.n

        def c_run(trig_on, kind=kind, ins=ins, dest=plain, ns=ns):
            ns[trig_on].append(lib.run(kind, ins, dest, trig_on))

        secs = best_interleaved(
            {"rnea": ours_fn, "plain": lambda: c_run(False), "trig": lambda: c_run(True)}, 3
        )
        ours = secs["rnea"] / rows * 1e9
        gen, vec = min(ns[False]), min(ns[True])
        rep.add(
            f"{what} vs generated code (casadi C), {label} ({model.n} joints), 1 thread",
            f"{ours:.0f} ns/row",
            f"{gen:.0f} ns/row",
            _ratio(ours, gen),
        )
        rep.add(
            f"{what} vs generated code with vectorised trig, {label}, 1 thread",
            f"{ours:.0f} ns/row",
            f"{vec:.0f} ns/row",
            _ratio(ours, vec),
            _goal(kind),
            vec / ours >= TARGETS[kind][0],
        )
        tag = f"{kind} with fma" if "fma" in what else kind
        notes.append(f"{tag} " + ", ".join(f"{k}{v:.0e}" for k, v in err.items()))
        peak = peak_fp64()
        if peak is not None:
            per_ns, how = peak
            notes.append(
                f"{tag} {kernel_flops:,} flops/row (casadi's op count with vectorised trig): "
                f"rnea {kernel_flops / ours / per_ns:.1%} of 1 core's FP64 peak, the "
                f"generated code {kernel_flops / vec / per_ns:.1%} ({how})"
            )
    rep.note(
        f"codegen {label}: {lib.lines:,} lines of C, compiled in {lib.compile_seconds:.0f} "
        f"s; agrees with rnea to (relative) " + "; ".join(notes)
    )
