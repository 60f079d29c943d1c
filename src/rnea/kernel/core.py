"""The compiled core, :mod:`rnea.kernel._core` (C++, built when rnea is installed), for Python.

It holds the drivers of inverse dynamics (the Newton–Euler recursion), M (the CRBA),
forward dynamics (the ABA), the simulation, the derivatives of inverse dynamics and the
regressor, on a core model built once per rnea Model (:func:`model`); this module is the
one route into the extension. The CSV number codec of the file jobs is
:mod:`rnea.io.codec`. Nothing is compiled or generated at run time; every call releases
the GIL and runs on its own threads (std::thread), each with a workspace the core model
keeps for the next call.

Threads: ``threads=None`` means the cores this process may run on (:func:`cores`),
or the count given to :func:`rnea.threads.set` (:func:`rnea.kernel.dynamics.set_threads`).
"""

from __future__ import annotations

import weakref

import numpy as np

from .. import threads as _threads
from . import _core

#: Rows the kernel computes side by side (SIMD lanes).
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


def fma_isa() -> str:
    """The fused multiply-add build of the recursion that ``fma=True`` runs on this CPU:
    "avx512f_fma" or "avx2_fma"; "" where there is none (the exact recursion then runs)."""
    return _core.fma_isa()


# The kernel drivers: one per algorithm, each on a core model (:func:`model`: an rnea
# Model, or the KernelConstants tuple of a fixed base) with a thread count; fext None (no
# loads) or (1 or N, b, 6). The joint terms (armature, viscous, coulomb, vscale) are
# Model.joint_terms: coulomb (n,) the same both ways, or (3, n) the rows coulomb_pos,
# coulomb_neg, offset. ``base``: a floating base's rnea.kernel.reference.Base (None for a
# fixed base); the results then have nv = n + 6 columns, the base first.

# The core model of each rnea Model (immutable), made on first use; weak, so that a model
# and its copy of the constants go together.
_models: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def model(m) -> _core.Model:
    """The core model of ``m``: an rnea Model (made once, then kept with it), a
    KernelConstants tuple (a fixed base; made anew, checked), or a core model itself."""
    if isinstance(m, _core.Model):
        return m
    if isinstance(m, tuple):
        return _core.Model(*m)
    got = _models.get(m)
    if got is None:
        c = m.kernel_constants
        Gb = m.base_G if m.floating else None
        got = _core.Model(c.C, c.k, c.A, c.G, c.Ttip, c.parent, c.tip, Gb)
        _models[m] = got
    return got


_ZERO6 = np.zeros(6)


def _ends(rows: tuple, base) -> tuple:
    """The rows of a call with vdot0 (their fourth) zero under a floating base, whose
    acceleration comes from its dtwist and gravity."""
    return rows if base is None else (*rows[:3], _ZERO6, *rows[4:])


def _base(base, dtwist=True) -> dict:
    """The floating base's keyword arguments of a core call ({} for a fixed base)."""
    if base is None:
        return {}
    out = {"pose": base.pose, "twist": base.twist, "g": base.g}
    if dtwist:
        out["dtwist"] = base.dtwist
    return out


def newton_euler(m, *rows, base=None, coordinates=None, own=None, kernel_tau=None, fma=False):
    """``rows`` = (q, qd, qdd, vdot0, ftip, fext, tau, T, V, Vd, F, dump, threads): tau
    (N, nv) and, with ``dump``, T (b, 12, N), V, Vd, F (b, 6, N) (b = n, or n + 1 with
    the base first), as :func:`rnea.kernel.reference.newton_euler_span` over all rows.

    ``coordinates``: a :func:`coordinate_map`; q (N, nq), qd, qdd (N, nu) are then rows of
    the coordinates, tau (N, o + nu) their forces P^T tau_k (the joint terms included), and
    ``own`` (N, mimics) or None the mimic joints' own torques, ``kernel_tau`` (N, nv) or
    None the kernel joints' own (without joint terms). ``fma``: the fused multiply-add
    build of the recursion where there is one (:func:`fma_isa`)."""
    model(m).newton_euler(
        *_ends(rows, base), **_base(base), coordinates=coordinates, own=own,
        kernel_tau=kernel_tau, fma=fma,
    )  # fmt: skip


def ball_sincos(coordinates: _core.CoordinateMap, q: np.ndarray) -> tuple:
    """(sin, cos) (N, balls, 3) of the balls' positioning angles (a, b, g) of rows q
    (N, nq), as the core's inverse dynamics stages them: from each quaternion's rotation
    R = Rx(a) Ry(b) Rz(g) directly (no atan2; :func:`rnea.model.ball.angles`'s angles to
    rounding)."""
    shape = (q.shape[0], coordinates.balls, 3)
    S, C = np.empty(shape), np.empty(shape)
    coordinates.ball_sincos(np.ascontiguousarray(q, dtype=np.float64), S, C)
    return S, C


# The coordinate maps of each rnea Model with mimic joints, with and without its joint
# terms, made on first use (weak, as _models).
_maps: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
_rigid_maps: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def coordinate_map(m, terms: bool = True) -> _core.CoordinateMap:
    """The core's map from rows of ``m``'s coordinates to its kernel joints (``m`` has mimic
    or ball joints; see :class:`rnea.model.coordinates.Coordinates`: source, vsource,
    scale, shift, carrier, balls), with the kernel joints' terms when ``m`` has any (and
    ``terms``: else the rigid bodies alone); made once. A ball's kernel joints are staged
    from its quaternion, w and dw as :func:`rnea.model.ball.kernel_rows` (the recursion
    told which are still, which at 0)."""
    terms = terms and m.has_joint_terms
    cache = _maps if terms else _rigid_maps
    got = cache.get(m)
    if got is None:
        c = m.coordinates
        # The shift only where one is not zero: the numpy map adds none then (a zero would
        # turn a -0.0 into 0.0).
        shift = c.shift if c.shift.any() else None
        index = [np.ascontiguousarray(x, dtype=np.int32) for x in (c.source, c.carrier, c.vsource)]
        balls = None
        if c.balls:
            balls = np.array([(b.q0, b.v0, *b.kernel) for b in c.balls], dtype=np.int32)
        names = ("armature", "viscous", "coulomb", "vscale")
        joint_terms = dict(zip(names, m.joint_terms)) if terms else {}
        got = _core.CoordinateMap(
            index[0], c.scale, shift, index[1], **joint_terms, vsource=index[2], balls=balls,
            nq=c.nq,
        )  # fmt: skip
        cache[m] = got
    return got


def mass_matrix(m, q, armature, Mq, threads: int):
    """Mq (N, nv, nv) = M(q) + diag(armature) by the CRBA, as
    :func:`rnea.kernel.crba.mass_matrix_rows`; with a floating base, the base first."""
    model(m).mass_matrix(q, armature, Mq, threads)


def forward_dynamics(m, *rows, base=None):
    """``rows`` = (q, qd, tau, vdot0, ftip, fext, armature, viscous, coulomb, vscale, qdd,
    ok, threads): qdd (N, nv) from tau (N, nv), ok (N,) uint8, as
    :func:`rnea.kernel.aba.forward_dynamics_rows` (the ABA); with a floating base,
    (Vdot_b, qdd)."""
    model(m).forward_dynamics(*_ends(rows, base), **_base(base, dtwist=False))


def simulate(m, *rows, **floating):
    """``rows`` = (t, tau, ftip, fext, vdot0, armature, viscous, coulomb, vscale, dt, q,
    qd, qdd): (status, row, time), filling q, qd from row 1 and qdd (K, nv), as
    :func:`rnea.kernel.aba.simulate_rows`; a floating base (``pose``, ``twist`` (K, 7),
    (K, 6) filled from row 1, gravity ``g``) as :func:`rnea.kernel.aba.simulate_floating_rows`."""
    t, tau, ftip, fext, vdot0, armature, viscous, coulomb, vscale, dt, *state = rows
    return model(m).simulate(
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
        *state,
        **floating,
    )


def id_derivatives(m, *rows, base=None):
    """``rows`` = (q, qd, qdd, vdot0, ftip, fext, armature, viscous, coulomb, vscale, dq,
    dqd, dqdd, threads): d tau / d (q, qd, qdd) (N, nv, nv) each, as
    :func:`rnea.kernel.derivatives.id_derivatives`."""
    model(m).id_derivatives(*_ends(rows, base), **_base(base))


def regressor(m, T, V, Vd, Y, threads: int):
    """The rigid bodies' columns of the regressor Y (N, nv, P) from :func:`newton_euler`'s
    dump T, V, Vd: as :func:`rnea.kernel.regressor.regressor`."""
    model(m).regressor(T, V, Vd, Y, threads)


def kinematics(m, q, *, threads: int, base=None, **arrays):
    """Frame kinematics of rows q (N, n), gravity off, as :mod:`rnea.kernel.kinematics`:
    ``arrays`` are the core's keyword arrays (qd, qdd; slots, M, reference for the frames;
    body_slots, bodies, body_G, mass for the centroidal quantities) and its outputs T, J,
    V, A, com, vcom, h, Ag (each written in place when given); ``base`` a floating base's
    rnea.kernel.reference.Base (its pose, twist and dtwist)."""
    floating = (
        {} if base is None else {"pose": base.pose, "twist": base.twist, "dtwist": base.dtwist}
    )
    model(m).kinematics(q, threads=threads, **arrays, **floating)


def newton_euler_columns(m, N: int, columns: list, vdot0, g, tau, peak, bad, threads: int):
    """tau (N, nv) at any strides (a transposed (nv, N) block, say) = ID(q, qd, qdd, ftip)
    of ``N`` rows given as ``columns``, each a 1-d float64 array of N rows at any stride (0:
    one value for every row; read where it lies, no copy): q1..qn, qd1..qdn, qdd1..qddn,
    ftip (6) and, with a floating base, its pose (7), twist (6), dtwist (6) (gravity ``g``
    (3,) in {s}, ``vdot0`` then zero; else ``g`` None); any columns after those are only
    scanned. ``peak`` (K,) float64, ``bad`` (K,) int64: each column's largest |x| maxed into
    peak, bad made nonzero where a value is not finite (peak then not updated). The bits of
    :func:`newton_euler`'s tau; a fixed-base or floating kernel model, no loads, no map."""
    model(m).newton_euler_columns(N, columns, vdot0, g, tau, peak, bad, threads)


def gather_columns(N: int, columns: list, out, peak, bad, threads: int):
    """out (N, K) float64 C-contiguous = the K ``columns`` (1-d float64 arrays of N rows at
    any stride) side by side, scanned into ``peak`` and ``bad`` as
    :func:`newton_euler_columns` scans them."""
    _core.gather_columns(N, columns, out, peak, bad, threads)
