"""The fast path: the compiled core's own bit-for-bit guarantees (threads, block
boundaries, SIMD lanes and a remainder), the fast products for diag(I, m 1) inertias, which
the general 6x6 product must agree with, and the table formats (Parquet, .csv.gz, exact CSV
floats) of the streaming pipeline.

The core against the Python reference (rnea/kernel/reference.py): test_compiled.py; the
physics itself against Modern Robotics and Pinocchio in the other test files. No timing is
asserted here.
"""

from __future__ import annotations

import gzip
import io
import sys
import threading
from pathlib import Path

import numpy as np
import pytest

import rnea
from rnea import kernel as kernel_api
from rnea.io import reader, writer
from rnea.io.outputs import OutputSet
from rnea.io.progress import Prefetch, Progress
from rnea.io.reader import TableReader
from rnea.io.writer import TableWriter
from rnea.jobs.torques import torques
from rnea.kernel import dynamics, spatial
from rnea.kernel import reference as kernel
from rnea.model import lie

sys.path.insert(0, str(Path(__file__).parent))
from conftest import invoke
from random_chains import random_chain

TOL = 1e-12
FIELDS = ("tau", "T", "V", "Vdot", "F")


def general_inertia(rng, G):
    """G seen from a frame off the centre of mass: a full symmetric 6x6, Ad^T G Ad."""
    T = np.eye(4)
    T[:3, 3] = rng.uniform(-0.3, 0.3, 3)
    Ad = lie.adjoint(T)
    return Ad.T @ G @ Ad


def models():
    """Built-in robots and random chains: revolute, prismatic, helical, non-unit screws,
    COM-frame and general inertias (one chain with both kinds mixed)."""
    out = [rnea.load_robot(name) for name in ("ur5", "mr-3link", "planar-2r")]
    for seed, n in ((1, 7), (2, 4)):
        out.append(random_chain(seed, n).model())
    chain = random_chain(3, 6)
    rng = np.random.default_rng(3)
    G = chain.G.copy()
    for i in (0, 2, 3):
        G[i] = general_inertia(rng, G[i])
    out.append(
        rnea.Model(
            M=chain.M, A=chain.A, G=G, M_tip=chain.M_tip, gravity=chain.gravity, name="general-G"
        )
    )
    return out


MODELS = models()


def rows(model, N, seed=0):
    rng = np.random.default_rng(seed)
    q, qd, qdd = (rng.uniform(-4, 4, (N, model.n)) for _ in range(3))
    ftip = rng.normal(0, 5, (N, 6))
    return q, qd, qdd, ftip


def close(a, b):
    return np.abs(a - b).max() <= TOL * max(1.0, np.abs(b).max())


def random_transforms(rng, N):
    """N random transforms (N, 4, 4) and their kernel form [R | p] (N, 12)."""
    T = lie.exp_se3(rng.normal(0, 1.5, (N, 6)))
    return T, T[:, :3, :].reshape(N, 12)


def test_spatial_operators_are_the_books_matrices():
    """rnea.kernel.spatial, row by row, against the 6x6 matrices of rnea.model.lie (Ad_T,
    ad_V), 4x4 products and inverses, and exp(-[A] q) M^-1 of the joint's constants."""
    rng = np.random.default_rng(27)
    N = 40
    T4, T = random_transforms(rng, N)
    V, W, F = (rng.normal(0, 2, (N, 6)) for _ in range(3))
    Ad = np.array([lie.adjoint(t) for t in T4])
    ad = np.array([lie.ad(v) for v in V])
    inv = np.array([lie.adjoint(lie.inv_se3(t)) for t in T4])
    mv = lambda M, x: np.einsum("nab,nb->na", M, x)  # noqa: E731
    assert close(spatial.adjoint(T, V), mv(Ad, V))
    assert close(spatial.adjoint_transpose(T, F), mv(np.swapaxes(Ad, 1, 2), F))
    assert close(spatial.adjoint_inverse_transpose(T, F), mv(np.swapaxes(inv, 1, 2), F))
    assert close(spatial.ad(V, W), mv(ad, W))
    assert close(spatial.ad_transpose(V, F), mv(np.swapaxes(ad, 1, 2), F))
    assert close(spatial.adjoint_matrix(T), Ad)
    assert close(spatial.ad_matrix(V), ad)
    T4b, Tb = random_transforms(rng, N)
    assert close(spatial.compose(T, Tb), (T4 @ T4b)[:, :3, :].reshape(N, 12))
    A = rng.normal(0, 1, (N, 6, 6))
    assert close(spatial.matmul(A, np.swapaxes(A, 1, 2)), A @ np.swapaxes(A, 1, 2))
    assert close(spatial.matvec(A, V), mv(A, V))
    G = rnea.load_robot("ur5").G[2]
    assert spatial.is_com_inertia(G)
    assert close(spatial.inertia_times(G, V, True), V @ G.T)
    full = general_inertia(rng, G)
    assert not spatial.is_com_inertia(full)
    assert close(spatial.inertia_times(full, V), V @ full.T)
    pose = np.concatenate([rng.normal(0, 1, (N, 3)), rng.normal(0, 1, (N, 4))], axis=1)
    pose[:, 3:] /= np.linalg.norm(pose[:, 3:], axis=1, keepdims=True)
    Tbs = np.array([lie.inv_se3(t) for t in lie.pose_matrices(pose)])
    assert close(spatial.base_transform(pose), Tbs[:, :3, :].reshape(N, 12))
    for screw in ([0, 0, 1, 0.3, 0, 0], [0, 0, 0, 0, 1, 0], [0, 2, 0, 0, 0, 0.5]):
        k, E = lie.exp_twist_coefficients(screw)
        q = rng.uniform(-3, 3, N)
        s, c = spatial.sincos(k * q)
        got = spatial.joint_transform(E.reshape(4, 12), s, c, q)
        want = np.array([lie.exp_twist(np.negative(screw), x) for x in q])[:, :3, :]
        assert close(got, want.reshape(N, 12))


def test_spatial_operators_run_on_object_arrays():
    """The passes' operators use + - * only: on Python objects (here fractions, exactly)
    they give the floats' values."""
    from fractions import Fraction

    rng = np.random.default_rng(28)
    _, T = random_transforms(rng, 3)
    V, F = rng.normal(0, 1, (3, 6)), rng.normal(0, 1, (3, 6))
    exact = lambda x: np.vectorize(Fraction, otypes=[object])(x)  # noqa: E731
    for f, args in (
        (spatial.adjoint, (T, V)),
        (spatial.adjoint_transpose, (T, F)),
        (spatial.ad, (V, F)),
        (spatial.ad_transpose, (V, F)),
        (spatial.compose, (T, T)),
    ):
        got = f(*(exact(a) for a in args))
        assert got.dtype == object
        assert close(got.astype(float), f(*args)), f.__name__


def test_short_inertia_product_equals_the_full_one():
    """A link whose G = diag(I, m 1) takes the short product; the same G given with an
    invisible 1e-300 off-block entry takes the full 6x6 product: the torques agree."""
    model = rnea.load_robot("ur5")
    assert all(spatial.is_com_inertia(g) for g in model.G)
    G = model.G.copy()
    G[:, 0, 3] = G[:, 3, 0] = 1e-300
    full = rnea.Model(M=model.M, A=model.A, G=G, M_tip=model.M_tip, gravity=model.gravity)
    assert not any(spatial.is_com_inertia(g) for g in full.G)
    q, qd, qdd, ftip = rows(model, 300)
    for compiled in (False, True):
        a = rnea.newton_euler(model, q, qd, qdd, ftip, compiled=compiled)
        b = rnea.newton_euler(full, q, qd, qdd, ftip, compiled=compiled)
        for f in FIELDS:
            assert close(getattr(a, f), getattr(b, f)), f


def test_newton_euler_row_is_the_same_recursion():
    """The per-row entry point other kernels call gives what the batch gives."""
    model = MODELS[-1]
    q, qd, qdd, ftip = rows(model, 5)
    batch = rnea.newton_euler(model, q, qd, qdd, ftip, compiled=False)
    n = model.n
    for r in range(5):
        tau, T, V, Vd, F = (np.empty(s) for s in ((n,), (n, 12), (n, 6), (n, 6), (n, 6)))
        kernel.newton_euler_row(
            *model.kernel_constants, q[r], qd[r], qdd[r], model.vdot0, ftip[r], tau, T, V, Vd, F
        )
        assert np.array_equal(tau, batch.tau[r])
        assert np.array_equal(F, batch.F[r])


def test_threads_give_identical_results():
    model = rnea.load_robot("ur5")
    q, qd, qdd, ftip = rows(model, 3 * 4096 + 17)  # blocks of 4096 rows per thread
    one = rnea.inverse_dynamics(model, q, qd, qdd, ftip, threads=1, compiled=True)
    two = rnea.inverse_dynamics(model, q, qd, qdd, ftip, threads=2, compiled=True)
    assert np.array_equal(one, two)
    dump1 = rnea.newton_euler(model, q, qd, qdd, threads=1, compiled=True)
    dump2 = rnea.newton_euler(model, q, qd, qdd, threads=2, compiled=True)
    for f in FIELDS:
        assert np.array_equal(getattr(dump1, f), getattr(dump2, f)), f


def test_block_boundaries():
    """Row r's torque does not depend on how many rows surround it (the compiled core; the
    reference: test_compiled.py)."""
    model = rnea.load_robot("ur5")
    q, qd, qdd, _ = rows(model, 4096 + 1)
    whole = rnea.inverse_dynamics(model, q, qd, qdd, compiled=True, threads=2)
    for N in (1, 2, 199, 200, 4096):
        part = rnea.inverse_dynamics(model, q[:N], qd[:N], qdd[:N])
        assert np.array_equal(part, whole[:N]), N
    assert np.array_equal(
        rnea.inverse_dynamics(model, q[-1], qd[-1], qdd[-1], compiled=True), whole[-1]
    )


@pytest.mark.parametrize(
    "N", [1, 3, kernel.LANES - 1, kernel.LANES, kernel.LANES + 1, 3 * kernel.LANES + 5]
)
def test_rows_side_by_side_do_not_change_a_bit(N):
    """A row gives the same bits in a SIMD lane, in the scalar remainder loop and alone (the
    core's guarantee; the reference to 1e-13: test_compiled.py)."""
    model = MODELS[-1]  # general and COM inertias, every joint kind
    q, qd, qdd, ftip = rows(model, 3 * kernel.LANES + 5, seed=N)
    whole = rnea.newton_euler(model, q, qd, qdd, ftip, compiled=True)
    part = rnea.newton_euler(model, q[-N:], qd[-N:], qdd[-N:], ftip[-N:], compiled=True)
    for f in FIELDS:
        assert np.array_equal(getattr(part, f), getattr(whole, f)[-N:]), f


def test_more_joints_than_lanes():
    """A chain longer than LANES: M(q) (by the CRBA) is the recursion's columns (taken
    LANES at a time) to rounding."""
    model = random_chain(5, kernel.LANES + 6).model()
    n = model.n
    rng = np.random.default_rng(5)
    q = rng.uniform(-1, 1, (2, n))
    M = rnea.mass_matrix(model, q, compiled=True)
    for r in range(2):
        cols = rnea.inverse_dynamics(
            model, np.tile(q[r], (n, 1)), np.zeros((n, n)), np.eye(n), gravity=False, compiled=False
        )
        assert np.abs(M[r] - cols.T).max() <= 1e-12 * np.abs(cols).max()
    qdd = rng.uniform(-1, 1, (2, n))
    qd = rng.uniform(-1, 1, (2, n))
    tau = rnea.inverse_dynamics(model, q, qd, qdd, compiled=True)
    back = rnea.forward_dynamics(model, q, qd, tau, compiled=True)
    assert np.abs(back - qdd).max() <= 1e-6 * np.linalg.cond(M[0])


def test_threads_option_is_checked():
    with pytest.raises(rnea.RneaError, match=r"threads must be a whole number >= 1"):
        dynamics.set_threads(0)
    try:
        assert dynamics.set_threads(10_000) >= 1  # more than the cores: capped, not an error
        assert kernel_api.worker_count(None) == dynamics.set_threads(None)
    finally:
        dynamics.set_threads(None)
    with pytest.raises(rnea.RneaError, match=r"threads must be a whole number >= 1"):
        rnea.inverse_dynamics(
            rnea.load_robot("ur5"), np.zeros(6), np.zeros(6), np.zeros(6), threads=0
        )


# ---------------------------------------------------------------------------------------
# Tables


def trajectory_file(path: Path, model, N, seed=0, time=True):
    q, qd, qdd, _ = rows(model, N, seed)
    cols = [f"{g}{i}" for g in ("q", "qd", "qdd") for i in range(1, model.n + 1)]
    data = np.column_stack([q, qd, qdd])
    if time:
        cols = ["t", *cols]
        data = np.column_stack([np.arange(N) * 1e-3, data])
    with OutputSet() as out:
        out.add(TableWriter(path, cols)).write(data)
    return q, qd, qdd


def read_table(path) -> tuple[list, np.ndarray]:
    with TableReader(path) as r:
        header = r.header
        data = np.concatenate(
            [np.column_stack([c.columns[h] for h in header]) for c in r.chunks(header)]
            or [np.empty((0, len(header)))]
        )
    return header, data


def nasty_floats(rng, N):
    """Finite doubles of every magnitude and sign from random bit patterns, plus the edge
    cases: signed zeros, subnormals, extremes, integers, short decimals."""
    bits = rng.integers(0, 2**63 - 1, N, dtype=np.int64) | (
        rng.integers(0, 2, N, dtype=np.int64) << 63
    )
    x = bits.view(np.float64)
    x = np.where(np.isfinite(x), x, 1.5)
    edge = np.array(
        [
            0.0,
            -0.0,
            5e-324,
            -5e-324,
            2.2250738585072014e-308,
            1.7976931348623157e308,
            -1.7976931348623157e308,
            1.0,
            -3.0,
            0.1,
            1e15,
            1e16,
            123456789012345678.0,
            1 / 3,
            2.5e-7,
            1e-5,
            100.0,
        ]
    )
    x[: len(edge)] = edge
    return x


@pytest.mark.parametrize("name", ["exact.csv", "exact.csv.gz", "exact.parquet"])
def test_written_floats_round_trip_exactly(tmp_path, monkeypatch, name):
    rng = np.random.default_rng(7)
    X = nasty_floats(rng, 30_000).reshape(-1, 3)
    path = tmp_path / name
    with OutputSet() as out:
        w = out.add(TableWriter(path, ["a", "b", "c"]))
        w.write(X[:4000])
        w.write(X[4000:])
    header, got = read_table(path)
    assert header == ["a", "b", "c"]
    assert np.array_equal(got.view(np.int64), X.view(np.int64))  # bit for bit, -0.0 too
    if name.endswith(".gz"):
        assert gzip.decompress(path.read_bytes()).startswith(b"a,b,c\n")


@pytest.mark.parametrize("name", ["batches.csv", "batches.parquet"])
def test_batches_written_in_the_background_keep_their_order(tmp_path, monkeypatch, name):
    """Small batches (many of them in flight, one after another, in the writer's thread)
    give the file that one batch gives; so do several outputs side by side."""
    rng = np.random.default_rng(8)
    X = rng.normal(0, 10, (20_000, 4))
    one, many = tmp_path / f"one-{name}", tmp_path / name
    with OutputSet() as out:
        out.add(TableWriter(one, list("abcd"))).write(X)
    monkeypatch.setattr(writer, "WRITE_BATCH_VALUES", 4 * 700)
    threads = set()
    write = TableWriter._write

    def recording(self, columns):
        threads.add(threading.current_thread().name)
        write(self, columns)

    monkeypatch.setattr(TableWriter, "_write", recording)
    with OutputSet() as out:
        ws = [out.add(TableWriter(p, list("abcd"))) for p in (many, tmp_path / f"2-{name}")]
        for b in range(0, len(X), 500):
            for w in ws:
                w.write(X[b : b + 500])
    assert any(t.startswith("rnea-writer") for t in threads)
    want = read_table(one)[1]
    assert np.array_equal(want, X)
    for p in (many, tmp_path / f"2-{name}"):
        assert np.array_equal(read_table(p)[1], want)  # Parquet: row groups differ, not values
    if name.endswith(".csv"):
        assert many.read_bytes() == one.read_bytes()


def test_an_error_in_the_writer_thread_leaves_nothing(tmp_path, monkeypatch):
    """A full disk while a batch is written in the background: the error reaches the
    caller (at the next write, or at the end), and no output or temporary file is left."""
    monkeypatch.setattr(writer, "WRITE_BATCH_VALUES", 1000)
    calls = []
    write = TableWriter._write

    def failing(self, columns):
        calls.append(threading.current_thread().name)
        if len(calls) == 3:
            raise OSError(28, "No space left on device", self.dest)
        write(self, columns)

    monkeypatch.setattr(TableWriter, "_write", failing)
    X = np.ones((10_000, 2))

    def write_all():
        with OutputSet() as out:
            w = out.add(TableWriter(tmp_path / "out.csv", ["a", "b"]))
            for b in range(0, len(X), 600):
                w.write(X[b : b + 600])

    with pytest.raises(OSError, match="No space"):
        write_all()
    assert calls[2].startswith("rnea-writer")
    assert list(tmp_path.iterdir()) == []


def test_written_csv_text_is_plain(tmp_path):
    """Bare header, no quotes, one row per line, the shortest digits that round-trip."""
    path = tmp_path / "plain.csv"
    with OutputSet() as out:
        out.add(TableWriter(path, ["t", "tau1"])).write(np.array([[0.1, -2.5], [0.25, 1e-7]]))
    lines = path.read_text().splitlines()
    assert lines[0] == "t,tau1"
    assert [[float(v) for v in line.split(",")] for line in lines[1:]] == [
        [0.1, -2.5],
        [0.25, 1e-7],
    ]
    assert all(len(v) <= 6 for line in lines[1:] for v in line.split(","))


def test_chunks_cut_at_line_ends(tmp_path):
    """Reading in small pieces gives the same rows (and every row once) as in one piece."""
    model = rnea.load_robot("mr-3link")
    src = tmp_path / "traj.csv"
    text = (
        "\ufeff"
        + "t,q1,q2,q3\r\n"
        + "".join(
            f"{r * 0.5},{r},{-r},{r / 3}\r\n" + ("\r\n" if r % 97 == 0 else "") for r in range(5000)
        )
    )
    src.write_text(text, newline="")
    whole = read_table(src)[1]
    with TableReader(src) as r:
        pieces = list(r.chunks(r.header, chunk_bytes=1000))
        assert r.progress == (src.stat().st_size, src.stat().st_size)
    assert len(pieces) > 50
    assert [p.start for p in pieces] == list(np.cumsum([0] + [p.rows for p in pieces])[:-1])
    got = np.concatenate(
        [np.column_stack([p.columns[h] for h in ("t", "q1", "q2", "q3")]) for p in pieces]
    )
    assert np.array_equal(got, whole)
    assert np.array_equal(got[:, 1], np.arange(5000))
    del model


def test_pipeline_chunk_boundaries_do_not_change_results(tmp_path, monkeypatch):
    model = rnea.load_robot("ur5")
    src = tmp_path / "traj.csv"
    q, qd, qdd = trajectory_file(src, model, 3000)
    torques(model, src, tmp_path / "one.csv")
    monkeypatch.setattr(reader, "CHUNK_BYTES", 4096)  # some 12 rows a chunk
    torques(model, src, tmp_path / "many.csv")
    one = read_table(tmp_path / "one.csv")[1]
    many = read_table(tmp_path / "many.csv")[1]
    assert np.array_equal(one, many)
    assert np.array_equal(one[:, 1:], rnea.inverse_dynamics(model, q, qd, qdd))


@pytest.mark.parametrize(
    ("src_name", "dest_name"),
    [
        ("traj.parquet", "tau.parquet"),
        ("traj.csv.gz", "tau.csv.gz"),
        ("traj.parquet", "tau.csv.gz"),
        ("traj.csv.gz", "tau.parquet"),
    ],
)
def test_parquet_and_gzip_in_and_out(tmp_path, src_name, dest_name):
    model = rnea.load_robot("ur5")
    q, qd, qdd = trajectory_file(tmp_path / src_name, model, 1500, seed=4)
    res = invoke(["torques", "ur5", tmp_path / src_name, "-o", tmp_path / dest_name])
    assert res.exit_code == 0, res.stderr
    header, got = read_table(tmp_path / dest_name)
    assert header == ["t"] + [f"tau{i}" for i in range(1, 7)]
    assert np.array_equal(got[:, 0], np.arange(1500) * 1e-3)
    assert np.array_equal(got[:, 1:], rnea.inverse_dynamics(model, q, qd, qdd))
    if dest_name.endswith(".parquet"):
        import pyarrow.parquet as pq

        assert pq.read_table(tmp_path / dest_name).column_names == header


def test_dumps_come_from_the_same_kernel(tmp_path):
    model = rnea.load_robot("ur5")
    q, qd, qdd = trajectory_file(tmp_path / "traj.csv", model, 700, seed=5)
    res = invoke(
        [
            "torques",
            "ur5",
            tmp_path / "traj.csv",
            "-o",
            tmp_path / "tau.csv",
            "--dump-dir",
            tmp_path / "d",
            "--threads",
            "2",
        ]
    )
    assert res.exit_code == 0, res.stderr
    ref = rnea.newton_euler(model, q, qd, qdd, compiled=False)
    N = 700
    want = {
        "twists.csv": ref.V.reshape(N, -1),
        "accelerations.csv": ref.Vdot.reshape(N, -1),
        "wrenches.csv": ref.F.reshape(N, -1),
        "transforms.csv": ref.T[:, :, :3, :].reshape(N, -1),
    }
    for name, block in want.items():
        header, got = read_table(tmp_path / "d" / name)
        assert header[0] == "t"
        assert close(got[:, 1:], block), name
    assert close(read_table(tmp_path / "tau.csv")[1][:, 1:], ref.tau)


def test_stdout_output_streams_csv(tmp_path):
    model = rnea.load_robot("mr-3link")
    q, qd, qdd = trajectory_file(tmp_path / "traj.parquet", model, 50, time=False)
    res = invoke(["torques", "mr-3link", tmp_path / "traj.parquet"])
    assert res.exit_code == 0, res.stderr
    lines = res.stdout.splitlines()
    assert lines[0] == "tau1,tau2,tau3"
    got = np.array([[float(v) for v in line.split(",")] for line in lines[1:]])
    assert np.array_equal(got, rnea.inverse_dynamics(model, q, qd, qdd))


# ---------------------------------------------------------------------------------------
# Overlap and progress


def test_prefetch_passes_items_and_errors_in_order():
    def gen():
        yield 1
        yield 2
        raise rnea.TrajectoryError("bad row", "f.csv", "line 9")

    got = []
    with Prefetch(gen(), depth=1) as p, pytest.raises(rnea.TrajectoryError, match="line 9"):
        got.extend(p)
    assert got == [1, 2]


def test_prefetch_stops_its_thread_when_the_consumer_stops():
    closed = []

    def endless():
        try:
            i = 0
            while True:
                yield i
                i += 1
        finally:
            closed.append(True)

    p = Prefetch(endless(), depth=2)
    assert next(iter(p)) == 0
    p.close()
    assert closed == [True]
    assert not p._thread.is_alive()


class FakeTerminal(io.StringIO):
    def isatty(self):
        return True


def test_progress_bar_only_on_a_terminal(monkeypatch):
    term = FakeTerminal()
    monkeypatch.setattr(sys, "stderr", term)
    bar = Progress("rnea torques", delay=0.0)
    assert bar.enabled
    bar.update(50, 100)
    bar.update(100, 100)
    bar.close()
    out = term.getvalue()
    assert "rnea torques" in out
    assert "100%" in out
    assert out.endswith("\r\x1b[2K")  # erased: the prompt or an error line starts clean
    pipe = io.StringIO()
    monkeypatch.setattr(sys, "stderr", pipe)
    bar = Progress("rnea torques", delay=0.0)
    bar.update(50, 100)
    bar.close()
    assert not bar.enabled
    assert pipe.getvalue() == ""


def test_cli_is_silent_on_a_pipe(tmp_path):
    model = rnea.load_robot("ur5")
    trajectory_file(tmp_path / "traj.csv", model, 300)
    res = invoke(["torques", "ur5", tmp_path / "traj.csv", "-o", tmp_path / "tau.csv"])
    assert res.exit_code == 0
    assert res.stderr == ""
