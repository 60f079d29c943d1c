"""The references rnea is measured against: Pinocchio and Modern Robotics models of the same
robot, and the I/O floor (the fastest available reader and writer of the same tables).

Every reference is optional: callers check ``have(...)`` and skip with a note.
"""

from __future__ import annotations

import gzip
import subprocess
import sys
from pathlib import Path

import numpy as np

from .common import best, have, scratch


def pinocchio_model(model):
    """The same robot as a Pinocchio model (revolute/prismatic unit joints, G = diag(I, m)),
    or None when its joints are not expressible so."""
    import pinocchio as pin

    pm = pin.Model()
    parent, prev = 0, np.eye(4)
    for i in range(model.n):
        w, v = model.A[i, :3], model.A[i, 3:]
        k = np.linalg.norm(w)
        J = np.eye(4)  # the joint frame: {i}'s axes, origin on the joint axis
        if k > 0:
            if abs(k - 1) > 1e-12 or abs(w @ v) > 1e-9:
                return None
            J[:3, 3] = np.cross(w, v)
            joint = pin.JointModelRevoluteUnaligned(w)
        else:
            joint = pin.JointModelPrismaticUnaligned(v / np.linalg.norm(v))
        home = model.M[i] @ J
        P = np.linalg.inv(prev) @ home
        jid = pm.addJoint(parent, joint, pin.SE3(P[:3, :3], P[:3, 3]), f"j{i + 1}")
        G = model.G[i]
        if np.abs(G[:3, 3:]).max() > 0:
            return None
        pm.appendBodyToJoint(jid, pin.Inertia(G[3, 3], -J[:3, 3], G[:3, :3]), pin.SE3.Identity())
        parent, prev = jid, home
    pm.gravity.linear = np.asarray(model.gravity)
    return pm


def pinocchio_reference(rep, model, what):
    """The Pinocchio model of ``model`` for a benchmark's reference, or None with a note
    saying why there is none (Pinocchio not installed, or joints it cannot express)."""
    if not have("pinocchio"):
        rep.note(f"Pinocchio is not installed (pip install pin): no {what} reference")
        return None
    pm = pinocchio_model(model)
    if pm is None:
        rep.note(f"{model.name} has joints Pinocchio's unaligned joints cannot express")
    return pm


def _adjoint(T):
    R, p = T[:3, :3], T[:3, 3]
    px = np.array([[0, -p[2], p[1]], [p[2], 0, -p[0]], [-p[1], p[0], 0]])
    Ad = np.zeros((6, 6))
    Ad[:3, :3] = R
    Ad[3:, 3:] = R
    Ad[3:, :3] = px @ R
    return Ad


def mr_arguments(model):
    """Mlist, Glist, Slist of Modern Robotics' InverseDynamics for the same robot."""
    Mlist = [model.M_im1_i[i] for i in range(model.n)]
    Mlist.append(np.linalg.inv(model.M[-1]) @ model.M_tip)
    Slist = np.column_stack([_adjoint(model.M[i]) @ model.A[i] for i in range(model.n)])
    return Mlist, list(model.G), Slist


# ---------------------------------------------------------------------------------------
# The I/O floor


def _kind(path: Path) -> str:
    name = str(path)
    return "parquet" if name.endswith(".parquet") else "gz" if name.endswith(".gz") else "csv"


def readers(path: Path, only=None):
    """{name: function reading ``path`` whole} for pyarrow and, when installed, polars."""
    import pyarrow.csv as pc
    import pyarrow.parquet as pq

    kind = _kind(path)
    out = {
        "pyarrow": (lambda: pq.read_table(path))
        if kind == "parquet"
        else (lambda: pc.read_csv(path))
    }
    if have("polars") and only in (None, "polars"):
        import polars as pl

        out["polars"] = (
            (lambda: pl.read_parquet(path)) if kind == "parquet" else (lambda: pl.read_csv(path))
        )
    return {k: f for k, f in out.items() if only in (None, k)}


def writers(kind: str, X: np.ndarray, dest: Path, only=None):
    """{name: function writing the float table X to ``dest``} in the format ``kind``."""
    import pyarrow as pa
    import pyarrow.csv as pc
    import pyarrow.parquet as pq

    cols = {f"c{j}": X[:, j] for j in range(X.shape[1])}
    table = pa.table(cols)
    out = {}
    if kind == "parquet":
        out["pyarrow"] = lambda: pq.write_table(table, dest)
    elif kind == "gz":
        from_level = 6  # gzip's default, the level a user's tools would use

        def pa_gz():
            with gzip.open(dest, "wb", compresslevel=from_level) as f:
                pc.write_csv(table, f)

        out["pyarrow"] = pa_gz
    else:
        out["pyarrow"] = lambda: pc.write_csv(table, dest)
    if have("polars") and only in (None, "polars"):
        import polars as pl

        df = pl.DataFrame(cols)
        if kind == "parquet":
            out["polars"] = lambda: df.write_parquet(dest)
        elif kind == "gz":

            def pl_gz():
                with gzip.open(dest, "wb", compresslevel=6) as f:
                    df.write_csv(f)

            out["polars"] = pl_gz
        else:
            out["polars"] = lambda: df.write_csv(dest)
    return {k: f for k, f in out.items() if only in (None, k)}


def fastest(fns: dict, repeat=3):
    """(seconds, name) of the fastest of ``fns``, each the best of ``repeat`` calls."""
    times = {k: best(f, repeat) for k, f in fns.items()}
    k = min(times, key=times.get)
    return times[k], k


def read_floor(path: Path, repeat=3, only=None):
    """(seconds, name) of the fastest available reader of ``path``."""
    return fastest(readers(path, only), repeat)


def write_floor(N: int, widths, kind="csv", repeat=3, only=None):
    """(seconds, name) of the fastest available writer of float tables of N rows and the
    column counts ``widths`` (one file each), all tables written by the same library."""
    rng = np.random.default_rng(0)
    tables = [rng.standard_normal((N, w)) * 50.0 for w in widths]
    ext = {"parquet": ".parquet", "gz": ".csv.gz"}.get(kind, ".csv")
    with scratch("rnea-floor-") as out:
        per = [writers(kind, X, out / f"w{i}{ext}", only) for i, X in enumerate(tables)]
        names = set.intersection(*(set(p) for p in per))
        fns = {k: (lambda k=k: [p[k]() for p in per]) for k in names}
        return fastest(fns, repeat)


def io_floor(path: Path, N: int, ncols: int, repeat=3, only=None):
    """(seconds, how): the fastest reader of ``path`` plus the fastest writer of an
    N x ncols float table in the same format, each timed here."""
    r, rname = read_floor(path, repeat, only)
    w, wname = write_floor(N, [ncols], _kind(path), repeat, only)
    return r + w, f"read {rname} {r:.2f} s + write {wname} {w:.2f} s"


_COLD_PARQUET = """\
import sys, time, numpy as np, pyarrow as pa, pyarrow.parquet as pq
N, k = int(sys.argv[3]), int(sys.argv[4])
X = np.random.default_rng(0).standard_normal((N, k)) * 50.0
t0 = time.perf_counter()
pq.read_table(sys.argv[1])
pq.write_table(pa.table({f"c{j}": X[:, j] for j in range(k)}), sys.argv[2],
               use_dictionary=False)
print(time.perf_counter() - t0)
"""


_COLD_CSV = """\
import sys, time, numpy as np, polars as pl
N, k = int(sys.argv[3]), int(sys.argv[4])
X = np.random.default_rng(0).standard_normal((N, k)) * 50.0
t0 = time.perf_counter()
pl.read_csv(sys.argv[1])
pl.DataFrame({f"c{j}": X[:, j] for j in range(k)}).write_csv(sys.argv[2])
print(time.perf_counter() - t0)
"""


def _cold(code: str, path: Path, N: int, ncols: int, dest: Path, repeat: int) -> float:
    runs = []
    for _ in range(repeat):
        proc = subprocess.run(
            [sys.executable, "-c", code, str(path), str(dest), str(N), str(ncols)],
            capture_output=True,
            text=True,
            check=True,
        )
        runs.append(float(proc.stdout.split()[-1]))
    return min(runs)


def cold_parquet_floor(path: Path, N: int, ncols: int, dest: Path, repeat=3) -> float:
    """Seconds of pyarrow reading ``path`` and writing an N x ncols float table, the
    first such calls of a new process (its start-up and imports not counted): the work a
    command does once. The best of ``repeat`` processes."""
    return _cold(_COLD_PARQUET, path, N, ncols, dest, repeat)


def cold_csv_floor(path: Path, N: int, ncols: int, dest: Path, repeat=3) -> float:
    """The same for polars reading the CSV ``path`` and writing an N x ncols table."""
    return _cold(_COLD_CSV, path, N, ncols, dest, repeat)
