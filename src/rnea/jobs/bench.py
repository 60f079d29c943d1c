"""``rnea bench``: how fast this machine runs a robot's dynamics, to size a batch job.

Each figure times one computation on random rows of the robot (joint values uniform in
[-pi, pi), rates uniform within +-1 rad/s and the velocity limits, accelerations standard
normal; a floating base's pose, body twist and
its derivative random too): inverse dynamics, the mass matrix M(q), forward dynamics and the
derivatives of inverse dynamics, each at one thread and at ``threads``, through the same
library calls a script makes (:func:`rnea.inverse_dynamics`, ...); then the whole
``rnea torques`` job, CSV to CSV and Parquet to Parquet, on files of random rows written to
a temporary directory (removed afterwards). A figure is the best of the calls that fit in
its time budget (at least one call, after an untimed warm-up on a few rows).
"""

from __future__ import annotations

import os
import shutil
import sys
import tempfile
import time
from typing import NamedTuple

import numpy as np

from ..errors import RneaError
from ..io.columns import BASE_GROUPS
from ..model import Model

#: Output bytes one call may allocate (M and the derivatives are nv^2 per row): the rows of
#: a call are fewer for those when ``rows`` would exceed it.
CALL_BYTES = 256 << 20
#: Rows of the warm-up call of each figure.
WARM_ROWS = 64

KERNELS = ("inverse dynamics", "mass matrix", "forward dynamics", "ID derivatives")


class Figure(NamedTuple):
    """One measurement: ``rows`` rows in ``seconds`` (the best call) at ``threads``
    threads; ``bytes`` the input file's size for the end-to-end figures (else 0)."""

    name: str
    threads: int
    rows: int
    seconds: float
    bytes: int = 0

    @property
    def rows_per_second(self) -> float:
        return self.rows / self.seconds

    @property
    def per_thread(self) -> float:
        """Rows per second per thread."""
        return self.rows_per_second / self.threads

    @property
    def mb_per_second(self) -> float | None:
        """Input MB (10^6 bytes) read per second, for the end-to-end figures."""
        return self.bytes / 1e6 / self.seconds if self.bytes else None


def random_rows(model: Model, rows: int, seed: int = 0) -> dict:
    """{"q", "qd", "qdd": (rows, n)} and, for a floating base, the BASE_GROUPS' (rows, 7),
    (rows, 6), (rows, 6) (unit quaternions), all float64. The rates stay within the robot's
    velocity limits where it has them (as a real trajectory does, so that the torques job
    sees no rates that suggest degrees). A robot with mimic or ball joints: rows of its
    coordinates, q (rows, nq) (a ball's four columns a unit quaternion), qd and qdd
    (rows, nv), each velocity column within its own kernel joint's limit."""
    rng = np.random.default_rng(seed)
    c = model.coordinates
    n = model.n
    nq, nv = (n, n) if c.trivial else (c.nq, c.nv)
    qd = rng.uniform(-1, 1, (rows, nv))
    if model.velocity_limit is not None:
        limit = np.asarray(model.velocity_limit, dtype=np.float64)
        if not c.trivial:
            limit = limit[c.carrier]
        qd *= np.where(np.isfinite(limit) & (limit > 0), np.minimum(limit, 1.0), 1.0)
    out = {
        "q": rng.uniform(-np.pi, np.pi, (rows, nq)),
        "qd": qd,
        "qdd": rng.standard_normal((rows, nv)),
    }
    for b in c.balls:
        quat = out["q"][:, b.q0 : b.q0 + 4]
        quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    if model.floating:
        quat = rng.standard_normal((rows, 4))
        quat /= np.linalg.norm(quat, axis=1, keepdims=True)
        out["base_pose"] = np.c_[rng.uniform(-1, 1, (rows, 3)), quat]
        out["base_twist"] = rng.standard_normal((rows, 6))
        out["base_dtwist"] = rng.standard_normal((rows, 6))
    return out


def _kernel_calls(model: Model, data: dict) -> dict:
    """{figure name: (call(rows, threads), output bytes per row)}."""
    import rnea

    q, qd, qdd = data["q"], data["qd"], data["qdd"]
    nv = model.nv - model.n + qd.shape[1]  # a floating base's 6, then the coordinates'

    def base(m, dtwist=True):
        if not model.floating:
            return None
        return rnea.BaseState(
            data["base_pose"][:m],
            data["base_twist"][:m],
            data["base_dtwist"][:m] if dtwist else None,
        )

    tau = rnea.inverse_dynamics(model, q, qd, qdd, base=base(len(q)))
    return {
        "inverse dynamics": (
            lambda m, k: rnea.inverse_dynamics(
                model, q[:m], qd[:m], qdd[:m], base=base(m), threads=k
            ),
            nv * 8,
        ),
        "mass matrix": (lambda m, k: rnea.mass_matrix(model, q[:m], threads=k), nv * nv * 8),
        "forward dynamics": (
            lambda m, k: rnea.forward_dynamics(
                model, q[:m], qd[:m], tau[:m], base=base(m, False), threads=k
            ),
            nv * 8,
        ),
        "ID derivatives": (
            lambda m, k: rnea.id_derivatives(
                model, q[:m], qd[:m], qdd[:m], base=base(m), threads=k
            ),
            3 * nv * nv * 8,
        ),
    }


def _best(call, budget: float) -> float:
    """The shortest of the calls of ``call()`` that fit in ``budget`` seconds (at least
    one)."""
    best = float("inf")
    spent = 0.0
    while True:
        t = time.perf_counter()
        call()
        dt = time.perf_counter() - t
        best = min(best, dt)
        spent += dt
        if spent + dt > budget:
            return best


def _columns(model: Model, data: dict) -> dict:
    """The table of ``data`` as ``rnea torques`` reads it: {column: (rows,) array}."""
    from ..io.columns import ColumnMap, joint_columns

    rows = len(data["q"])
    cols = {"t": np.arange(rows) * 0.001}
    for group in ("q", "qd", "qdd"):
        if model.coordinates.trivial:
            for j in range(model.n):
                cols[f"{group}{j + 1}"] = data[group][:, j]
            continue
        for j, name in enumerate(joint_columns(ColumnMap(), group, model)):
            cols[name] = data[group][:, j]
    if model.floating:
        for group, names in BASE_GROUPS.items():
            for e, name in enumerate(names):
                cols[name] = data[group][:, e]
    return cols


def _write_table(path: str, cols: dict):
    import pyarrow as pa

    table = pa.table(cols)
    if path.endswith(".parquet"):
        import pyarrow.parquet as pq

        pq.write_table(table, path)
    else:
        import pyarrow.csv as pc

        pc.write_csv(table, path, pc.WriteOptions(quoting_style="none"))


def bench(
    model: Model,
    rows: int = 100_000,
    threads: int | None = None,
    seconds: float = 1.0,
    progress=None,
) -> list[Figure]:
    """Time ``model``'s dynamics on this machine: a list of :class:`Figure`.

    ``rows``: rows per call of each kernel (fewer for M and the derivatives when their
    output would pass :data:`CALL_BYTES`) and rows of the end-to-end files. ``threads``: the
    second thread count measured (default: one per core; 1 measures one thread only).
    ``seconds``: each figure's time budget (its calls are repeated within it, the best
    taken). ``progress(done, total)``: called as figures finish.

    The end-to-end figures run :func:`rnea.jobs.torques.torques` on a CSV and a Parquet
    file of ``rows`` random rows in a temporary directory, writing into the same directory,
    which is removed afterwards. A robot with mimic or ball joints is measured on its
    coordinates: the rows are theirs, the calls the coordinates' (P^T of the kernel's).
    """
    if rows < 1:
        raise RneaError(f"`rows`: expected at least 1, got {rows}", params=("rows",))
    if not seconds > 0:
        raise RneaError(
            f"`seconds`: expected a positive duration, got {seconds}", params=("seconds",)
        )
    cores = os.cpu_count() or 1
    threads = cores if threads is None else threads
    if threads < 1:
        raise RneaError(f"`threads`: expected at least 1, got {threads}", params=("threads",))
    counts = sorted({1, threads})
    data = random_rows(model, rows)
    calls = _kernel_calls(model, data)
    total = len(calls) * len(counts) + 2
    done = 0
    out = []
    for name, (call, row_bytes) in calls.items():
        m = max(1, min(rows, CALL_BYTES // row_bytes))
        call(min(m, WARM_ROWS), 1)  # first calls load the kernel
        for k in counts:
            out.append(Figure(name, k, m, _best(lambda k=k, m=m, call=call: call(m, k), seconds)))
            done += 1
            if progress is not None:
                progress(done, total)
    out += _end_to_end(model, data, threads, seconds, progress, done, total)
    return out


def _end_to_end(model, data, threads, seconds, progress, done, total) -> list[Figure]:
    from .torques import torques

    cols = _columns(model, data)
    rows = len(data["q"])
    out = []
    tmp = tempfile.mkdtemp(prefix="rnea-bench-")
    try:
        for kind, ext in (("CSV", ".csv"), ("Parquet", ".parquet")):
            src = os.path.join(tmp, "trajectory" + ext)
            dest = os.path.join(tmp, "torques" + ext)
            _write_table(src, cols)
            size = os.path.getsize(src)
            secs = _best(
                lambda src=src, dest=dest: torques(
                    model, src, dest, threads=threads, progress=False
                ),
                seconds,
            )
            out.append(Figure(f"torques, {kind} to {kind}", threads, rows, secs, size))
            done += 1
            if progress is not None:
                progress(done, total)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return out


def _rate(x: float) -> str:
    """Rows per second in three significant figures, k or M."""
    for scale, unit in ((1e6, "M"), (1e3, "k")):
        if x >= scale:
            return f"{x / scale:.3g}{unit}"
    return f"{x:.3g}"


HEADER = ("figure", "threads", "rows", "rows/s", "rows/s/thread", "us/row", "MB/s")


def format_table(figures: list[Figure]) -> str:
    """The figures as aligned text, one line each under :data:`HEADER`."""
    lines = [HEADER] + [
        (
            f.name,
            str(f.threads),
            str(f.rows),
            _rate(f.rows_per_second),
            _rate(f.per_thread),
            f"{f.seconds / f.rows * 1e6:.3g}",
            "-" if f.mb_per_second is None else f"{f.mb_per_second:.3g}",
        )
        for f in figures
    ]
    widths = [max(len(line[c]) for line in lines) for c in range(len(HEADER))]
    return "".join(
        "  ".join(
            cell.ljust(w) if c == 0 else cell.rjust(w)
            for c, (cell, w) in enumerate(zip(line, widths))
        ).rstrip()
        + "\n"
        for line in lines
    )


def machine_line(model: Model) -> str:
    """What the figures were measured on: the robot, the cores and the load average."""
    cores = os.cpu_count() or 1
    try:
        load = f", load average {os.getloadavg()[0]:.2f}"
    except (AttributeError, OSError):  # not on Windows
        load = ""
    from .table import joint_count

    joints = joint_count(model)
    if not model.coordinates.trivial:
        joints += f", {model.n} kernel joints"
    return (
        f"{model.name} ({joints}{', floating base' if model.floating else ''}), "
        f"{cores} cores{load}, Python {sys.version.split()[0]}"
    )
