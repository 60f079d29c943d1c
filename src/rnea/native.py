"""The compiled kernel's span driver as a shared library, so that a run needs no numba.

Importing numba and loading its cached kernel cost 0.5-0.8 s of CPU at every start, more
than the recursion itself over a million rows. So the first compiled run also builds,
from numba's compilation of the same :func:`rnea.kernel._span`, a C entry point
:data:`SYMBOL`, has llvmlite emit it as position-independent code for this CPU, and links
it with the C compiler driver (``cc``, or ``$CC``) into a shared library in the cache.
Later runs load that file with ctypes (a millisecond; the call releases the GIL, so
threads run blocks side by side) and never import numba.

It is the numba kernel's code, not a second kernel: the IR is numba's, with the same
flags (no fastmath), and a build is installed only after it has given the numba kernel's
bits on a random mechanism. Off Linux, without a compiler driver, when a build fails
(its check included), or with ``RNEA_NATIVE=0``, runs use the numba kernel as before; a
failed build is remembered (a ``.failed`` file where the library would be) and not
retried. ``RNEA_DEBUG_CACHE=1`` prints on stderr what was loaded, built or not.

The cache: ``$RNEA_CACHE_DIR`` if set, else the package's ``__pycache__`` (where numba
keeps its cache) or, when that is read-only, ``$XDG_CACHE_HOME/rnea`` (``~/.cache/rnea``).
The file name holds a hash of the kernel's source, numba's and llvmlite's installation,
Python's version and the CPU (model and flags).
"""

from __future__ import annotations

import ctypes
import functools
import hashlib
import importlib.util
import os
import shutil
import sys
import threading

import numpy as np

from . import kernel as _kernel

#: The exported name of the entry point (see :func:`_entry_point` for its arguments).
SYMBOL = "rnea_newton_euler_span_v1"
#: Pointer arguments: the 15 arrays of newton_euler_span, then the 10 workspace arrays.
_POINTERS = 25
#: Integer arguments: n, N, ftip rows, dump rows, com mask, dump, lo, hi.
_INTEGERS = 8

_lock = threading.Lock()
_build_lock = threading.Lock()
_loaded = None  # the loaded Span, False once looked for and absent
_tried_build = False


def enabled() -> bool:
    return os.environ.get("RNEA_NATIVE", "1") != "0" and sys.platform.startswith("linux")


def _say(message: str, what: str = "native kernel"):
    """With ``RNEA_DEBUG_CACHE=1``, one line on stderr for what the cache did."""
    if os.environ.get("RNEA_DEBUG_CACHE") == "1":
        print(f"rnea: {what} {message}", file=sys.stderr)


def cores() -> int:
    """The cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def _cpu() -> str:
    """The CPU's model and flags (Linux): code built for one CPU must not run on another."""
    with open("/proc/cpuinfo", "rb") as f:
        head = f.read(16384).split(b"\n\n")[0]
    keep = (b"vendor_id", b"model name", b"flags", b"cpu family", b"model\t")
    return b"\n".join(line for line in head.splitlines() if line.startswith(keep)).decode()


def _installation(package: str) -> str:
    spec = importlib.util.find_spec(package)
    if spec is None or not spec.origin:
        raise ImportError(package)
    st = os.stat(spec.origin)
    return f"{spec.origin}:{st.st_size}:{st.st_mtime_ns}"


def key() -> str:
    """The hash in the library's file name: what the code was built from and for."""
    h = hashlib.sha256()
    for path in (_kernel.__file__, __file__):
        with open(path, "rb") as f:
            h.update(f.read())
    for part in (_installation("numba"), _installation("llvmlite"), sys.version,
                 os.uname().machine, _cpu(), os.environ.get("NUMBA_CPU_NAME", ""),
                 os.environ.get("NUMBA_CPU_FEATURES", "")):
        h.update(part.encode() + b"\0")
    return h.hexdigest()[:24]


def cache_dirs() -> list:
    """Where the library is looked for, in order; it is built in the first writable one."""
    env = os.environ.get("RNEA_CACHE_DIR")
    if env:
        return [env]
    xdg = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return [os.path.join(os.path.dirname(_kernel.__file__), "__pycache__"),
            os.path.join(xdg, "rnea")]


def _file_name() -> str:
    return f"rnea_native_{key()}.so"


def cached(name: str) -> str | None:
    """The path of the file ``name`` in the first cache directory that has it, or None."""
    for d in cache_dirs():
        path = os.path.join(d, name)
        if os.path.isfile(path):
            return path
    return None


def library_path() -> str | None:
    """The built library for this installation and CPU, or None."""
    return cached(_file_name())


class Span:
    """newton_euler_span from the shared library at ``path``.

    :meth:`bind` takes newton_euler_span's arguments (without lo, hi) and returns
    ``span(lo, hi)``, which computes rows lo..hi-1 with a workspace of the calling thread.
    """

    def __init__(self, path: str):
        self.path = path
        self._lib = ctypes.CDLL(path)
        fn = getattr(self._lib, SYMBOL)
        fn.restype = None
        fn.argtypes = [ctypes.c_void_p] * _POINTERS + [ctypes.c_int64] * _INTEGERS
        self._fn = fn
        self._local = threading.local()
        self._com = {}  # id(G) -> (G, its _com_mask): G is a model's constant

    def _workspace(self, n: int) -> list:
        cache = getattr(self._local, "work", None)
        if cache is None or cache[0] != n:
            W = _kernel.workspace(n, _kernel.LANES, np.float64)
            cache = self._local.work = (n, W, [w.ctypes.data for w in W])
        return cache[2]

    def bind(self, C, k, A, G, Ttip, q, qd, qdd, vdot0, ftip, tau, T, V, Vd, F, dump):
        arrays = (C, k, A, G, Ttip, q, qd, qdd, vdot0, ftip, tau, T, V, Vd, F)
        for a in arrays:  # the library reads raw memory: the layout is checked here
            if a.dtype != np.float64 or not a.flags.c_contiguous:
                raise ValueError("the native kernel takes C-contiguous float64 arrays")
        N, n = q.shape
        if not (C.shape == (n, 4, 12) and k.shape == (n,) and A.shape == (n, 6)
                and G.shape == (n, 6, 6) and Ttip.shape == (12,) and vdot0.shape == (6,)
                and qd.shape == qdd.shape == tau.shape == (N, n) and ftip.shape[1:] == (6,)
                and ftip.shape[0] in (1, N)):
            raise ValueError("the native kernel's array shapes do not match")
        nd = T.shape[2]
        if dump and not (T.shape == (n, 12, N) and V.shape == Vd.shape == F.shape == (n, 6, N)):
            raise ValueError("the native kernel's dump shapes do not match")
        pointers = [a.ctypes.data for a in arrays]
        com = self._com.get(id(G))
        if com is None or com[0] is not G:
            com = self._com[id(G)] = (G, _kernel._com_mask(G))
        ints = (n, N, ftip.shape[0], nd, com[1], int(bool(dump)))
        fn, workspace = self._fn, self._workspace

        def span(lo, hi):
            if not 0 <= lo <= hi <= N:
                raise ValueError(f"rows {lo}..{hi} outside 0..{N}")
            fn(*pointers, *workspace(n), *ints, lo, hi)
        # Keep the arrays alive as long as the pointers are.
        span.arrays = arrays
        return span


def load() -> Span | None:
    """The built library, loaded (once per process), or None when there is none."""
    global _loaded
    if not enabled():
        return None
    if _loaded is None:
        with _lock:
            if _loaded is None:
                try:
                    path = library_path()
                    _loaded = Span(path) if path else False
                    _say(f"loaded from {path}" if path else "not built yet")
                except (OSError, ImportError, AttributeError) as exc:
                    _say(f"not loaded: {exc}")
                    _loaded = False
    return _loaded or None


def build(K) -> Span | None:
    """Build the library from the numba kernel module ``K`` unless it exists or a build has
    failed before; returns it loaded, or None. The first call in a process does the work
    (about 10 s, once per machine and installation); later ones return at once. Meanwhile
    :func:`load` in other threads finds no library, and their rows go to numba's kernel,
    which gives the same bits."""
    global _tried_build, _loaded
    if not enabled():
        return None
    if not _build_lock.acquire(blocking=False):
        return None  # another thread is building: numba's kernel until it is done
    try:
        if not _tried_build:
            _tried_build = True
            if _build_once(K):
                _loaded = None  # look again
    finally:
        _build_lock.release()
    return load()


def _build_once(K) -> bool:
    try:
        name = _file_name()
    except (OSError, ImportError):
        return False
    cc = (os.environ.get("CC") or "cc").split()
    return build_cached(name, cc, lambda work: _build_in(K, cc, work), _say)


def build_cached(name: str, tool: list, make, say) -> bool:
    """Put the file ``name`` in the first writable cache directory, built by
    ``make(work)`` (which returns the path of the checked file it built in the scratch
    directory ``work``) with the compiler driver ``tool``, unless the file or a
    ``.failed`` note of an earlier attempt is there. True when the file is there after.
    A failure leaves the note (with the reason) and nothing else."""
    for d in cache_dirs():
        if os.path.isfile(os.path.join(d, name)):
            return True
        if os.path.isfile(os.path.join(d, name + ".failed")):
            return False
    if not shutil.which(tool[0]):
        say(f"not built: no compiler driver '{tool[0]}'")
        return False
    import tempfile

    for d in cache_dirs():
        try:
            os.makedirs(d, exist_ok=True)
            work = tempfile.mkdtemp(prefix=".rnea-native-", dir=d)
        except OSError:
            continue
        try:
            dest = os.path.join(d, name)
            built = make(work)
            # Readable by everyone who can read the cache; replaced in one step.
            final_tmp = dest + f".{os.getpid()}.tmp"
            shutil.copyfile(built, final_tmp)
            os.chmod(final_tmp, 0o755)
            os.replace(final_tmp, dest)
            say(f"built: {dest}")
            return True
        except Exception as exc:  # noqa: BLE001 - any failure: the fallback, and not again
            say(f"build failed: {exc}")
            try:
                with open(os.path.join(d, name + ".failed"), "w") as f:
                    f.write(f"{type(exc).__name__}: {exc}\n")
            except OSError:
                pass
            return False
        finally:
            shutil.rmtree(work, ignore_errors=True)
    return False


# The gaps numba's code leaves for its runtime to fill: the decref of an array that owns
# memory (the library's arrays never do: they are views of the caller's) and the GIL around
# the report of an exception (none can be raised: no bounds checks, numpy's error model).
_RUNTIME_IR = r"""
declare i32 @PyGILState_Ensure()
declare void @PyGILState_Release(i32)
define void @NRT_MemInfo_call_dtor(i8* %mi) {
  ret void
}
define void @numba_gil_ensure(i32* %st) {
  %s = call i32 @PyGILState_Ensure()
  store i32 %s, i32* %st
  ret void
}
define void @numba_gil_release(i32* %st) {
  %s = load i32, i32* %st
  call void @PyGILState_Release(i32 %s)
  ret void
}
"""


@functools.lru_cache(maxsize=None)
def _entry_point(K):
    """The C entry point: newton_euler_span over raw pointers, its body K._span inlined."""
    import numba
    from numba import carray, types

    B = K.LANES
    span = K._span
    p = types.CPointer(types.float64)
    sig = types.void(*([p] * _POINTERS), *([types.int64] * _INTEGERS))

    def entry(pC, pk, pA, pG, pTtip, pq, pqd, pqdd, pvdot0, pftip, ptau, pT, pV, pVd, pF,
              w0, w1, w2, w3, w4, w5, w6, w7, w8, w9, n, N, nftip, nd, com, dump, lo, hi):
        W = (carray(w0, (n, B)), carray(w1, (n, B)), carray(w2, (n, B)), carray(w3, (B,)),
             carray(w4, (B,)), carray(w5, (n + 2, 12, B)), carray(w6, (n + 2, 6, B)),
             carray(w7, (n + 2, 6, B)), carray(w8, (n + 2, 6, B)), carray(w9, (n, B)))
        span(carray(pC, (n, 4, 12)), carray(pk, (n,)), carray(pA, (n, 6)),
             carray(pG, (n, 6, 6)), carray(pTtip, (12,)), com, carray(pq, (N, n)),
             carray(pqd, (N, n)), carray(pqdd, (N, n)), carray(pvdot0, (6,)),
             carray(pftip, (nftip, 6)), carray(ptau, (N, n)), carray(pT, (n, 12, nd)),
             carray(pV, (n, 6, nd)), carray(pVd, (n, 6, nd)), carray(pF, (n, 6, nd)),
             dump != 0, lo, hi, W)

    return numba.cfunc(sig, nopython=True, nogil=True, boundscheck=False,
                       error_model="numpy")(entry)


def _build_in(K, cc: list, work: str) -> str:
    import subprocess

    import llvmlite.binding as ll
    from numba.core.registry import cpu_target

    cfunc = _entry_point(K)
    module = ll.parse_assembly(str(cfunc._library._final_module))
    module.get_function(cfunc.native_name).name = SYMBOL
    runtime = ll.parse_assembly(_RUNTIME_IR)
    runtime.triple, runtime.data_layout = module.triple, module.data_layout
    module.link_in(runtime)
    module.verify()
    # numba's JIT target (this CPU, its features, its optimisation level), made
    # position-independent for a shared library.
    codegen = cpu_target.target_context.codegen()
    from numba.core import config

    tm = ll.Target.from_triple(module.triple).create_target_machine(
        cpu=codegen._get_host_cpu_name(), features=codegen._get_host_cpu_features(),
        opt=config.OPT, reloc="pic", codemodel="default")
    obj = os.path.join(work, "kernel.o")
    with open(obj, "wb") as f:
        f.write(tm.emit_object(module))
    tmp = os.path.join(work, "kernel.so")
    done = subprocess.run(cc + ["-shared", "-o", tmp, obj, "-lm"], capture_output=True,
                          text=True, timeout=120)
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(cc)} -shared: {done.stderr.strip()[:500]}")
    _check(Span(tmp), K)
    return tmp


def _check(span: Span, K):
    """The library must give numba's kernel's bits (tau and every dump) on a random chain,
    in whole lanes and a remainder, with a tip wrench per row."""
    rng = np.random.default_rng(20261213)
    n, N = 4, 2 * K.LANES + 5
    C = rng.standard_normal((n, 4, 12))
    k = rng.uniform(0.5, 2.0, n)
    A = rng.standard_normal((n, 6))
    X = rng.standard_normal((n, 6, 6))
    G = np.einsum("nij,nkj->nik", X, X)
    G[0] = np.diag([0.1, 0.2, 0.3, 2.0, 2.0, 2.0])  # one link at its centre of mass
    Ttip = rng.standard_normal(12)
    q, qd, qdd = (rng.uniform(-3, 3, (N, n)) for _ in range(3))
    vdot0 = np.array([0, 0, 0, 0, 0, 9.81])
    ftip = rng.standard_normal((N, 6))
    outs = []
    for run in (0, 1):
        tau = np.empty((N, n))
        T, V, Vd, F = (np.empty((n, m, N)) for m in (12, 6, 6, 6))
        args = (C, k, A, G, Ttip, q, qd, qdd, vdot0, ftip, tau, T, V, Vd, F, True)
        if run == 0:
            K.newton_euler_span(*args, 0, N)
        else:
            bound = span.bind(*args)
            bound(0, 3)
            bound(3, N)
        outs.append((tau, T, V, Vd, F))
    for a, b in zip(*outs):
        if not np.array_equal(a, b):
            raise RuntimeError("the native kernel differs from numba's")
