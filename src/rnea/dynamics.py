"""Inverse dynamics over trajectory rows: the library's entry points to the kernel.

Shapes: ``q``, ``qd``, ``qdd`` are (N, n) for N rows of an n-joint robot, or (n,) for one row
(results then drop the row axis too). Units are SI: rad or m, rad/s or m/s, rad/s^2 or m/s^2;
torques in N m (revolute) or N (prismatic). ``ftip`` is the wrench (m, f) that the
end-effector applies to the environment, in {n+1}: (6,) for all rows or (N, 6) per row.
"""

from __future__ import annotations

import importlib.util
import itertools
import os
import sys
import threading
from dataclasses import dataclass

import numpy as np

from . import kernel as _interpreted
from . import native
from .errors import RneaError
from .model import Model

#: Below this many rows the kernel runs interpreted: loading the compiled kernel costs more.
JIT_MIN_ROWS = int(os.environ.get("RNEA_JIT_MIN_ROWS", "200"))

#: Rows per block handed to a kernel thread.
BLOCK_ROWS = 4096

_compiled = None
_compiled_lock = threading.Lock()


def _jit_kernel():
    """The kernel module compiled by numba (loaded once; compiled once, then from cache)."""
    global _compiled
    with _compiled_lock:
        if _compiled is None:
            _import_numba_array_support()
            try:
                _compiled = _load_jit_module(cache=True)
            except RuntimeError as exc:
                if "cannot cache" not in str(exc):
                    raise
                # No writable cache directory: compile at every run rather than fail.
                sys.stderr.write("rnea: warning: numba cannot cache the compiled kernel (no "
                                 "writable __pycache__ or home); it is compiled at every run "
                                 "(set NUMBA_CACHE_DIR to a writable directory)\n")
                _compiled = _load_jit_module(cache=False)
    return _compiled


def _load_jit_module(cache: bool):
    spec = importlib.util.spec_from_file_location("rnea._kernel_jit", _interpreted.__file__)
    module = importlib.util.module_from_spec(spec)
    module._RNEA_JIT = True
    module._RNEA_JIT_CACHE = cache
    # numba's cache re-imports the module by name when it loads a compiled function.
    sys.modules[spec.name] = module
    try:
        spec.loader.exec_module(module)
    except BaseException:
        del sys.modules[spec.name]
        raise
    return module


def _import_numba_array_support():
    """Import numba's array functions without their BLAS probe.

    On import, numba.np.arraymath checks for a BLAS by importing scipy.linalg: a third of a
    second of every run's start-up when scipy is installed. The answer only decides whether
    np.correlate and np.convolve of floats call BLAS or a plain loop (np.dot checks again
    when it is compiled); rnea's kernel uses neither, so the probe is told "no BLAS", as
    on an installation without scipy.
    """
    if "numba.np.arraymath" in sys.modules:
        return
    import numba.np.linalg as linalg

    probe = linalg.ensure_blas

    def no_blas():
        raise ImportError("BLAS probe skipped by rnea")

    linalg.ensure_blas = no_blas
    try:
        import numba.np.arraymath  # noqa: F401
    finally:
        linalg.ensure_blas = probe


def warm_up(model: Model) -> threading.Thread:
    """Load the compiled kernel for ``model`` in a background thread; returns the thread.

    Importing numba and loading the kernel from its cache take about half a second of one
    core, which a streaming job spends while its first chunks are being parsed instead of
    before. Join the thread before the process ends. Errors are left to the real call.
    """
    def load():
        try:
            n = model.n
            z = np.zeros((1, n))
            _run(model, z, z, z, np.zeros((1, 6)), model.vdot0, False, True, 1)
        except Exception:
            pass

    thread = threading.Thread(target=load, name="rnea-warm-up", daemon=True)
    thread.start()
    return thread


def _use_compiled(rows: int, compiled: bool | None) -> bool:
    if compiled is None:
        env = os.environ.get("RNEA_JIT")
        compiled = (env == "1") if env in ("0", "1") else rows >= JIT_MIN_ROWS
    return bool(compiled)


def kernel_for(rows: int, compiled: bool | None = None):
    """The kernel module to use for ``rows`` rows: compiled, or interpreted for a few rows.

    ``compiled`` forces the choice; the environment variable ``RNEA_JIT=0`` or ``1`` too.
    """
    return _jit_kernel() if _use_compiled(rows, compiled) else _interpreted


def _compiled_span():
    """The compiled newton_euler_span as ``bind(*arguments without lo, hi)`` returning
    ``span(lo, hi)``: the native library's (:mod:`rnea.native`, no numba to load) when it is
    built, else numba's, building the library for the next run on the way."""
    lib = native.load()
    if lib is None:
        K = _jit_kernel()
        lib = native.build(K)
        if lib is None:
            return lambda *args: (lambda lo, hi: K.newton_euler_span(*args, lo, hi))
    return lib.bind


def set_threads(threads: int | None) -> int:
    """Use ``threads`` worker threads for the compiled kernel (None: all cores)."""
    import numba

    limit = numba.config.NUMBA_NUM_THREADS
    if threads is None:
        threads = limit
    if threads < 1:
        raise RneaError(f"--threads must be at least 1, got {threads}")
    numba.set_num_threads(min(threads, limit))
    return min(threads, limit)


@dataclass(frozen=True)
class NewtonEuler:
    """Every quantity of the recursion, row for row.

    tau (N, n); T (N, n, 4, 4): T_{i,i-1}, {i-1} seen from {i}; V, Vdot, F (N, n, 6): the
    twist (w, v), acceleration and wrench (m, f) on link i through joint i, all in {i}.
    Vdot includes gravity as the base acceleration, as in the recursion.
    """

    tau: np.ndarray
    T: np.ndarray
    V: np.ndarray
    Vdot: np.ndarray
    F: np.ndarray


def _rows(model: Model, name: str, x, N: int | None) -> np.ndarray:
    a = np.asarray(x, dtype=np.float64)
    if a.ndim == 1:
        a = a[None, :]
    if a.ndim != 2 or a.shape[1] != model.n:
        raise RneaError(f"{name} must have shape (N, {model.n}) or ({model.n},) for "
                        f"{model.name}, got {np.shape(x)}")
    if N is not None and a.shape[0] != N:
        raise RneaError(f"{name} has {a.shape[0]} rows, q has {N}")
    return np.ascontiguousarray(a)


def _prepare(model, q, qd, qdd, ftip, gravity):
    single = np.ndim(q) == 1
    q = _rows(model, "q", q, None)
    N = q.shape[0]
    qd = _rows(model, "qd", qd, N)
    qdd = _rows(model, "qdd", qdd, N)
    if ftip is None:
        ftip = np.zeros((1, 6))
    else:
        ftip = np.ascontiguousarray(np.asarray(ftip, dtype=np.float64))
        if ftip.ndim == 1:
            ftip = ftip[None, :]
        if ftip.ndim != 2 or ftip.shape[1] != 6 or ftip.shape[0] not in (1, N):
            raise RneaError(f"ftip must have shape (6,) or ({N}, 6), got {ftip.shape}")
    if gravity is True or gravity is None:
        vdot0 = model.vdot0
    elif gravity is False:
        vdot0 = np.zeros(6)
    else:
        g = np.asarray(gravity, dtype=np.float64)
        if g.shape != (3,):
            raise RneaError(f"gravity must be 3 numbers, got shape {g.shape}")
        vdot0 = np.concatenate([np.zeros(3), -g])
    return single, q, qd, qdd, ftip, np.ascontiguousarray(vdot0)


def _run(model, q, qd, qdd, ftip, vdot0, dump, compiled, threads):
    """The kernel on (N, n) C-contiguous rows; ftip (1 or N, 6).

    Returns tau (N, n) and, with ``dump``, T (n, 12, N), V, Vd, F (n, 6, N): the kernel's
    own layout, one contiguous array per link and component (None without ``dump``).
    """
    N, n = q.shape
    tau = np.empty((N, n))
    if dump:
        T, V, Vd, F = np.empty((n, 12, N)), np.empty((n, 6, N)), np.empty((n, 6, N)), \
            np.empty((n, 6, N))
    else:
        T = V = Vd = F = _NO_DUMP
    args = (*model.kernel_constants, q, qd, qdd, vdot0, ftip, tau, T, V, Vd, F, dump)
    if not N:
        pass
    elif not _use_compiled(N, compiled):
        _interpreted.newton_euler_span(*args, 0, N)
    else:
        _spans(_compiled_span()(*args), N, _workers(threads))
    return (tau, T, V, Vd, F) if dump else (tau, None, None, None, None)


#: Stand-in for the dump arrays when there is no dump (the kernel ignores them).
_NO_DUMP = np.empty((1, 1, 1))


def _workers(threads: int | None) -> int:
    cores = native.cores()
    if threads is None:
        return cores
    if threads < 1:
        raise RneaError(f"--threads must be at least 1, got {threads}")
    return min(threads, cores)


_pool = None
_pool_lock = threading.Lock()


def _spans(span, N: int, workers: int):
    """``span(lo, hi)`` over rows 0..N-1 in blocks of BLOCK_ROWS, on ``workers`` threads.

    Each block is one call of the compiled ``newton_euler_span``, from Python threads: the
    kernel releases the GIL, so they run side by side. Blocks are handed out one at a time,
    so that a thread slowed down (another process on its core, the reader thread of a
    streaming job) does not hold up the others; there is no OpenMP layer to load and no workers left
    spinning between calls, taking the cores from the reader.
    """
    global _pool
    blocks = -(-N // BLOCK_ROWS)
    workers = min(workers, blocks)
    counter = itertools.count()

    def work():
        for b in iter(counter.__next__, None):
            if b >= blocks:
                return
            span(b * BLOCK_ROWS, min(N, (b + 1) * BLOCK_ROWS))

    helpers = []
    if workers > 1:
        with _pool_lock:
            if _pool is None or _pool._max_workers < workers - 1:
                from concurrent.futures import ThreadPoolExecutor

                _pool = ThreadPoolExecutor(max(workers - 1, _workers(None) - 1),
                                           thread_name_prefix="rnea-kernel")
            pool = _pool
        helpers = [pool.submit(work) for _ in range(workers - 1)]
    try:
        work()  # the calling thread takes blocks too
    finally:
        for h in helpers:
            h.result()


def inverse_dynamics(model: Model, q, qd, qdd, ftip=None, *, gravity=True,
                     threads: int | None = None, compiled: bool | None = None) -> np.ndarray:
    """Joint torques tau = ID(q, qd, qdd, F_tip): (N, n) float64, or (n,) for one row.

    Includes the model's joint terms when it has any: armature qdd + viscous qd +
    coulomb tanh(qd / coulomb_velocity) (see :class:`rnea.model.Model`);
    :func:`newton_euler` gives the rigid-body torque alone.
    ``gravity``: True for the model's, False for none, or a 3-vector in {0} (m/s^2).
    ``threads``: threads for the compiled kernel (default all cores).
    """
    single, q, qd, qdd, ftip, vdot0 = _prepare(model, q, qd, qdd, ftip, gravity)
    tau = _run(model, q, qd, qdd, ftip, vdot0, False, compiled, threads)[0]
    if model.has_joint_terms:
        # The motor side of each joint, outside the recursion: one formula with the kernel's.
        tau += model.armature * qdd + _interpreted.friction_torque(
            model.viscous, model.coulomb, model.coulomb_velocity, qd)
    return tau[0] if single else tau


def newton_euler(model: Model, q, qd, qdd, ftip=None, *, gravity=True,
                 threads: int | None = None, compiled: bool | None = None) -> NewtonEuler:
    """The torques and every intermediate quantity of the recursion (see :class:`NewtonEuler`).

    The same kernel as :func:`inverse_dynamics`, asked to keep what it computes per link.
    """
    single, q, qd, qdd, ftip, vdot0 = _prepare(model, q, qd, qdd, ftip, gravity)
    tau, T12, V, Vd, F = _run(model, q, qd, qdd, ftip, vdot0, True, compiled, threads)
    N, n = q.shape
    T = np.zeros((N, n, 4, 4))
    T[:, :, :3, :] = T12.transpose(2, 0, 1).reshape(N, n, 3, 4)
    T[:, :, 3, 3] = 1.0
    V, Vd, F = (np.ascontiguousarray(x.transpose(2, 0, 1)) for x in (V, Vd, F))
    if single:
        return NewtonEuler(tau[0], T[0], V[0], Vd[0], F[0])
    return NewtonEuler(tau, T, V, Vd, F)
