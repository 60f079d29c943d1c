"""The native library (rnea.native): numba's compiled span driver, linked into a shared
object so that a run loads no numba.

It must give numba's kernel's bits and the interpreted kernel's (which is the reference of
test_kernel.py), be found again by a later process, never be used for another CPU or
another kernel source, and step aside (numba as before) when it can't be built.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import rnea
from rnea import dynamics, native

sys.path.insert(0, str(Path(__file__).parent))
from conftest import library_user  # noqa: E402
from test_kernel import FIELDS, MODELS, rows  # noqa: E402

HAVE_CC = shutil.which(os.environ.get("CC", "cc").split()[0]) is not None
needs_cc = pytest.mark.skipif(not HAVE_CC, reason="no C compiler driver to link with")


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """A library built into a fresh cache whose first directory can't be created (it is
    a file), so the build goes on to the second."""
    if not HAVE_CC or not native.enabled():
        pytest.skip("the native library can't be built here")
    root = tmp_path_factory.mktemp("native-cache")
    (root / "blocked").write_text("a file where a directory should be")
    dirs = [str(root / "blocked" / "sub"), str(root / "good")]
    mp = pytest.MonkeyPatch()
    mp.setattr(native, "cache_dirs", lambda: dirs)
    mp.setattr(native, "_tried_build", False)
    mp.setattr(native, "_loaded", None)
    span = native.build(dynamics._jit_kernel())
    mp.undo()
    assert span.path == os.path.join(dirs[1], native._file_name())
    return span


@pytest.fixture
def use(monkeypatch):
    """use(span) makes the compiled path take ``span`` (a Span, or None for numba)."""
    return library_user(monkeypatch, native)


@pytest.mark.parametrize("model", MODELS, ids=[m.name for m in MODELS])
def test_native_gives_the_bits_of_numba_and_of_the_interpreted_kernel(model, built, use):
    q, qd, qdd, ftip = rows(model, 3 * 64 + 5, seed=model.n + 1)
    results = {}
    for name, span in (("native", built), ("numba", None)):
        use(span)
        results[name] = (rnea.newton_euler(model, q, qd, qdd, ftip, compiled=True, threads=2),
                         rnea.inverse_dynamics(model, q, qd, qdd, ftip[0], compiled=True))
    ref = rnea.newton_euler(model, q, qd, qdd, ftip, compiled=False)
    for name, (dump, tau) in results.items():
        for f in FIELDS:
            assert np.array_equal(getattr(dump, f), getattr(ref, f)), (name, f)
        assert np.array_equal(tau, results["numba"][1]), name


def test_native_is_what_the_compiled_path_runs(built, use, monkeypatch):
    """With a library loaded, the compiled path calls it, and does not load numba's."""
    model = rnea.load_robot("ur5")
    q, qd, qdd, _ = rows(model, 500)
    calls = []
    bind = built.bind

    def counting(*args):
        calls.append(1)
        return bind(*args)
    monkeypatch.setattr(built, "bind", counting)
    monkeypatch.setattr(dynamics, "_jit_kernel", lambda: pytest.fail("numba was loaded"))
    use(built)
    rnea.inverse_dynamics(model, q, qd, qdd, compiled=True)
    assert calls


def test_a_later_process_loads_it_and_imports_no_numba(tmp_path, built):
    """A run of the CLI on a cache with the library in it: numba is never imported."""
    model = rnea.load_robot("ur5")
    q, qd, qdd, _ = rows(model, 2000)
    src = tmp_path / "traj.csv"
    header = [f"{g}{i}" for g in ("q", "qd", "qdd") for i in range(1, 7)]
    np.savetxt(src, np.hstack([q, qd, qdd]), delimiter=",", header=",".join(header),
               comments="", fmt="%.17g")
    code = ("import sys; from rnea.cli.main import cli\n"
            f"cli(['torques', 'ur5', {str(src)!r}, '-o', {str(tmp_path / 'tau.csv')!r}], "
            "standalone_mode=False)\n"
            "print('numba' in sys.modules)")
    env = dict(os.environ, RNEA_CACHE_DIR=os.path.dirname(built.path), RNEA_DEBUG_CACHE="1")
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                          text=True, check=True)
    assert done.stdout.split() == ["False"], done.stderr
    assert f"loaded from {built.path}" in done.stderr
    got = np.loadtxt(tmp_path / "tau.csv", delimiter=",", skiprows=1)
    assert np.array_equal(got, rnea.inverse_dynamics(model, q, qd, qdd, compiled=False))


@pytest.mark.skipif(not native.enabled(), reason="the native library is off (not Linux, or RNEA_NATIVE=0)")
def test_the_library_is_for_this_cpu_and_this_kernel_only(monkeypatch):
    key = native.key()
    monkeypatch.setattr(native, "_cpu", lambda: "another CPU: flags sse2")
    assert native.key() != key
    monkeypatch.undo()
    monkeypatch.setenv("NUMBA_CPU_NAME", "generic")
    assert native.key() != key


def test_without_a_compiler_numba_runs_and_nothing_is_written(tmp_path, monkeypatch, use):
    monkeypatch.setenv("RNEA_CACHE_DIR", str(tmp_path))
    monkeypatch.setenv("CC", "no-such-compiler-rnea")
    monkeypatch.setattr(native, "_tried_build", False)
    monkeypatch.setattr(native, "_loaded", None)
    model = rnea.load_robot("mr-3link")
    q, qd, qdd, _ = rows(model, 300)
    tau = rnea.inverse_dynamics(model, q, qd, qdd, compiled=True)
    assert native.load() is None and list(tmp_path.iterdir()) == []
    assert np.array_equal(tau, rnea.inverse_dynamics(model, q, qd, qdd, compiled=False))


@needs_cc
def test_a_failed_build_is_remembered_and_not_retried(tmp_path, monkeypatch, built):
    """A link that fails leaves a .failed note (and no library); the next process does not
    try again, and the run goes on with numba."""
    monkeypatch.setenv("RNEA_CACHE_DIR", str(tmp_path))
    monkeypatch.setenv("CC", "false")  # a driver that fails
    monkeypatch.setattr(native, "_tried_build", False)
    monkeypatch.setattr(native, "_loaded", None)
    K = dynamics._jit_kernel()
    assert native.build(K) is None
    names = [p.name for p in tmp_path.iterdir()]
    assert names == [native._file_name() + ".failed"]
    monkeypatch.setattr(native, "_tried_build", False)  # as in a new process
    monkeypatch.setattr(native, "_build_in", lambda *a: pytest.fail("built again"))
    assert native.build(K) is None


def test_bind_refuses_memory_it_does_not_understand(built):
    model = rnea.load_robot("ur5")
    C, k, A, G, Ttip = model.kernel_constants
    q, qd, qdd, ftip = rows(model, 10)
    tau = np.empty((10, 6))
    dump = [np.empty((6, m, 10)) for m in (12, 6, 6, 6)]
    vdot0 = model.vdot0
    ok = (C, k, A, G, Ttip, q, qd, qdd, vdot0, ftip, tau, *dump, True)
    span = built.bind(*ok)
    span(0, 10)
    with pytest.raises(ValueError):
        span(0, 11)
    bad = list(ok)
    bad[5] = np.asfortranarray(q)
    with pytest.raises(ValueError, match="C-contiguous"):
        built.bind(*bad)
    bad = list(ok)
    bad[10] = np.empty((9, 6))
    with pytest.raises(ValueError, match="shapes"):
        built.bind(*bad)
    bad = list(ok)
    bad[11] = np.empty((6, 12, 9))
    with pytest.raises(ValueError, match="dump"):
        built.bind(*bad)


def test_a_build_in_another_thread_is_not_waited_for(monkeypatch):
    """While one thread builds (seconds), the others' rows go to numba's kernel."""
    monkeypatch.setattr(native, "_tried_build", False)
    monkeypatch.setattr(native, "_build_once", lambda K: pytest.fail("built twice"))
    with native._build_lock:
        assert native.build(dynamics._jit_kernel()) is None
    assert native._tried_build is False
