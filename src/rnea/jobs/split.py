"""Big plain CSV files in parts: byte ranges cut at line ends (:func:`split`), each
computed on its own (:func:`run_part`) through the same pipeline as a whole file, and the
parts' tables joined into the file's outputs, atomically (:func:`join_parts`).
"""

from __future__ import annotations

import itertools
import os
import re
import shutil
import tempfile
import uuid
from dataclasses import dataclass, replace

import numpy as np

from ..errors import RneaError
from .plan import Job, Options, Result, Robot, message


@dataclass(frozen=True)
class Part:
    """Data bytes [start, end) of ``job.source``; results staged under ``stage``."""

    job: Job
    index: int
    start: int
    end: int
    header_end: int
    stage: str

    @property
    def dest(self) -> str:
        return os.path.join(self.stage, f"part-{self.index:05d}.csv")

    @property
    def dump_dir(self) -> str | None:
        return os.path.join(self.stage, f"part-{self.index:05d}") if self.job.dump_dir else None


def splittable(job: Job, split_bytes: int | None, options: Options) -> bool:
    # Derivatives from q need the neighbouring rows: a file to derive is never cut.
    # So does a range or every (counted from the file's first row).
    if (
        not split_bytes
        or options.derive is not None
        or (options.table is not None and options.table.filters)
        or not job.source.lower().endswith(".csv")
        or not job.dest.lower().endswith(".csv")
    ):
        return False
    try:
        if os.path.getsize(job.source) <= split_bytes:
            return False
        with open(job.source, "rb") as f:
            head = f.read(1 << 20)
        # Parts are cut at LF: a file with line ends in CR alone is read whole.
        return head[:2] != b"\x1f\x8b" and head.count(b"\r") == head.count(b"\r\n")
    except OSError:
        return False


def split(job: Job, split_bytes: int) -> list[Part]:
    """Byte ranges of about ``split_bytes`` each, every one ending just after a newline."""
    size = os.path.getsize(job.source)
    with open(job.source, "rb") as f:
        f.readline()
        header_end = f.tell()
        cuts = [header_end]
        while True:
            f.seek(cuts[-1] + split_bytes)
            f.readline()
            at = f.tell()
            if at >= size or at <= cuts[-1]:
                break
            cuts.append(at)
    cuts.append(size)
    stage = os.path.join(
        os.path.dirname(job.dest),
        f".rnea-parts-{os.path.basename(job.dest)}-{uuid.uuid4().hex[:12]}",
    )
    return [
        Part(job, i, a, b, header_end, stage)
        for i, (a, b) in enumerate(itertools.pairwise(cuts))
        if b > a
    ]


_LINE_ROW = re.compile(r"^line (\d+)(?: \(row (\d+)\))?(.*)$", re.S)


def _relocate(exc: RneaError, part: Part) -> RneaError:
    """An error in a part's staged copy, with the whole file's name and line numbers."""
    where = exc.where
    m = _LINE_ROW.match(where or "")
    if m:
        with open(part.job.source, "rb") as f:
            # Line numbers of the whole file are wanted only on this error path.
            before, left = 0, part.start
            while left:
                block = f.read(min(left, 16 << 20))
                if not block:
                    break
                before += block.count(b"\n")
                left -= len(block)
        shift = before - 1  # the staged copy's line 2 is the whole file's line before + 1
        where = f"line {int(m.group(1)) + shift}"
        if m.group(2):
            where += f" (row {int(m.group(2)) + shift})"
        where += m.group(3)
    return type(exc)(exc.message, part.job.source, where, params=exc.params)


def run_part(robot: Robot, options: Options, part: Part) -> Result:
    """One byte range of a big CSV file, through the same pipeline as a whole file."""
    from ..io.reader import estimate_rows
    from .torques import torques

    job = part.job
    fd, tmp = tempfile.mkstemp(prefix="rnea-part-", suffix=".csv")
    try:
        with os.fdopen(fd, "wb") as out, open(job.source, "rb") as f:
            out.write(f.read(part.header_end))
            f.seek(part.start)
            left = part.end - part.start
            while left:
                block = f.read(min(left, 16 << 20))
                if not block:
                    break
                out.write(block)
                left -= len(block)
        os.makedirs(part.stage, exist_ok=True)
        try:
            rows = torques(
                robot.model(),
                tmp,
                part.dest,
                dump_dir=part.dump_dir,
                columns=options.columns,
                ftip=options.ftip,
                precision=options.precision,
                allow_nonfinite=options.allow_nonfinite,
                threads=options.threads,
                derive=options.derive,
                ignore_extra=options.ignore_extra,
                loads=options.loads,
                rows_hint=estimate_rows(job.source, parquet=False),
                base_velocity=options.base_velocity,
                mimic_torques=options.mimic_torques,
                options=options.table,
            )
        except RneaError as exc:
            if exc.source is not None and os.path.abspath(exc.source) == os.path.abspath(tmp):
                exc = _relocate(exc, part)
            raise exc from None
        return Result(job, int(rows), residual=rows.residual)
    except Exception as exc:
        return Result(job, error=message(exc, job))
    finally:
        os.unlink(tmp)


def join_parts(parts: list[Part], results: list[Result]) -> Result:
    """The parts' tables joined into the job's outputs (atomically), the stage removed.

    CSV output is value by value, so the header of the first part followed by the rows of
    every part, in order, is byte for byte what one pass over the whole file writes.
    """
    job = parts[0].job
    try:
        failed = [r for r in results if not r.ok]
        if failed:
            return replace(failed[0], rows=0)
        pieces = {job.dest: [p.dest for p in parts]}
        if job.dump_dir:
            os.makedirs(job.dump_dir, exist_ok=True)
            # Whatever the pipeline wrote for the first part, it wrote for every part.
            for f in sorted(os.listdir(parts[0].dump_dir)):
                pieces[os.path.join(job.dump_dir, f)] = [os.path.join(p.dump_dir, f) for p in parts]
        from ..io.outputs import OutputSet

        # All of the job's outputs or none (see rnea.io.outputs.OutputSet).
        with OutputSet() as out:
            for target, files in pieces.items():
                with open(out.path(target), "wb") as dest:
                    for i, name in enumerate(files):
                        with open(name, "rb") as f:
                            header = f.readline()
                            if i == 0:
                                dest.write(header)
                            shutil.copyfileobj(f, dest, 16 << 20)
        return Result(job, sum(r.rows for r in results), residual=_joined_residual(results))
    except Exception as exc:
        return Result(job, error=message(exc, job))
    finally:
        shutil.rmtree(parts[0].stage, ignore_errors=True)


def _joined_residual(results: list[Result]) -> dict | None:
    """The parts' RMS residuals as one over the whole file (mean squares weighted by rows)."""
    parts = [r.residual for r in results if r.residual]
    if not parts:
        return None
    rows = sum(p["rows"] for p in parts)
    out = {"rows": rows, "weight": parts[0]["weight"]}
    for key in ("rms_force", "rms_moment"):
        out[key] = float(np.sqrt(sum(p[key] ** 2 * p["rows"] for p in parts) / max(rows, 1)))
    return out


__all__ = ["Part", "join_parts", "run_part", "split", "splittable"]
