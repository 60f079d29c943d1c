"""The benchmark's input files, generated once into the data directory and reused.

Trajectories come from rnea.trajectory.sine_trajectory (the generator the examples and the
tests use); the files are written with pyarrow, whose shortest round-trip floats read back
exactly, because Python's repr (rnea.trajectory.write_csv) is slow for millions of rows.
"""

from __future__ import annotations

import gzip
import shutil
from pathlib import Path

import numpy as np

import rnea
from rnea.trajectory import sine_trajectory, trajectory_header

BLOCK = 500_000
# The file names carry the generator, so files of an older generator are not reused.
TAG = "sine"


def _csv_options(include_header=True):
    """Plain CSV: no quotes around the names or the numbers (older pyarrow quotes names)."""
    import pyarrow.csv as pc

    try:
        return pc.WriteOptions(
            include_header=include_header, quoting_style="none", quoting_header="none"
        )
    except TypeError:
        return pc.WriteOptions(include_header=include_header, quoting_style="none")


def _publish(tmp: Path, path: Path):
    tmp.rename(path)
    return path


def _tmp(path: Path) -> Path:
    return path.with_name(path.name + ".tmp" + "".join(path.suffixes))


def trajectory_file(model, data: Path, N: int, ext=".csv") -> Path:
    """``data/<robot>-sine-N<ext>``: t, q, qd, qdd of N rows (CSV, .csv.gz or .parquet)."""
    path = data / f"{model.name}-{TAG}-{N}{ext}"
    if path.exists():
        return path
    if ext != ".csv":
        src = trajectory_file(model, data, N)
        tmp = _tmp(path)
        if ext == ".csv.gz":
            with open(src, "rb") as f, gzip.open(tmp, "wb", compresslevel=6) as g:
                shutil.copyfileobj(f, g, 1 << 20)
        else:
            import pyarrow.csv as pc
            import pyarrow.parquet as pq

            pq.write_table(pc.read_csv(src), tmp)
        return _publish(tmp, path)
    import pyarrow.csv as pc

    header = trajectory_header(model.n)
    tmp = _tmp(path)
    with open(tmp, "wb") as f:
        for lo in range(0, N, BLOCK):
            cols = sine_trajectory(model.n, min(BLOCK, N - lo), start=lo)
            table = _arrow(header, np.column_stack(cols))
            pc.write_csv(table, f, _csv_options(lo == 0))
    return _publish(tmp, path)


def _arrow(names, X):
    import pyarrow as pa

    return pa.table({name: X[:, j] for j, name in enumerate(names)})


def expected_torques(model, N):
    """The kernel's torques for the first N rows of the benchmark trajectory."""
    _, q, qd, qdd = sine_trajectory(model.n, N)
    return rnea.inverse_dynamics(model, q, qd, qdd)


def forward_file(model, data: Path, N: int) -> Path:
    """t, q, qd, tau of N rows: the input of ``rnea forward``."""
    path = data / f"{model.name}-{TAG}-forward-{N}.csv"
    if path.exists():
        return path
    import pyarrow.csv as pc

    n = model.n
    t, q, qd, qdd = sine_trajectory(n, N)
    tau = rnea.inverse_dynamics(model, q, qd, qdd)
    names = (
        ["t"]
        + [f"q{i}" for i in range(1, n + 1)]
        + [f"qd{i}" for i in range(1, n + 1)]
        + [f"tau{i}" for i in range(1, n + 1)]
    )
    tmp = _tmp(path)
    pc.write_csv(_arrow(names, np.column_stack([t, q, qd, tau])), tmp, _csv_options())
    return _publish(tmp, path)


def torque_file(model, data: Path, N: int) -> Path:
    """t, tau of N rows (the torques of the benchmark trajectory): the input of
    ``rnea simulate``, whose motion then retraces the trajectory."""
    path = data / f"{model.name}-{TAG}-tau-{N}.csv"
    if path.exists():
        return path
    import pyarrow.csv as pc

    n = model.n
    t, q, qd, qdd = sine_trajectory(n, N)
    tau = rnea.inverse_dynamics(model, q, qd, qdd)
    names = ["t"] + [f"tau{i}" for i in range(1, n + 1)]
    tmp = _tmp(path)
    pc.write_csv(_arrow(names, np.column_stack([t, tau])), tmp, _csv_options())
    return _publish(tmp, path)


def initial_state(model):
    """(q0, qd0) of the benchmark trajectory, as `rnea simulate` --q0/--qd0 values."""
    _, q, qd, _ = sine_trajectory(model.n, 1)
    return ",".join(repr(float(x)) for x in q[0]), ",".join(repr(float(x)) for x in qd[0])


def read_columns(path: Path, prefix: str, limit: int | None = None) -> np.ndarray:
    """The columns ``prefix1..prefixn`` of a CSV/.csv.gz/Parquet table, read with pyarrow."""
    if path.name.endswith(".parquet"):
        import pyarrow.parquet as pq

        table = pq.read_table(path)
    else:
        import pyarrow.csv as pc

        table = pc.read_csv(path)
    names = [c for c in table.column_names if c.startswith(prefix) and c[len(prefix) :].isdigit()]
    names.sort(key=lambda c: int(c[len(prefix) :]))
    X = np.column_stack([table.column(c).to_numpy() for c in names])
    return X[:limit] if limit else X
