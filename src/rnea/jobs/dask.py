"""Running a batch on a Dask distributed cluster (optional extra ``rnea[dask]``): small
files travel in bundles (:func:`bundles`), the parts of a big file are joined by a task of
their own.
"""

from __future__ import annotations

import os
import shutil
import uuid

from ..errors import RneaError
from .plan import ATTEMPTS, BUNDLE_BYTES, BUNDLE_FILES, Result, run_file
from .split import Part, join_parts, run_part


def bundles(jobs: list, slots: int) -> list[list]:
    """Small files grouped into tasks: scheduling a Dask task costs more than computing a
    small file; groups stay small enough to keep every slot busy."""
    size = max(1, min(BUNDLE_FILES, len(jobs) // (4 * max(1, slots))))
    groups, group, nbytes = [], [], 0
    for job in jobs:
        try:
            b = os.path.getsize(job.source)
        except OSError:
            b = 0
        if group and (len(group) >= size or nbytes + b > BUNDLE_BYTES):
            groups.append(group)
            group, nbytes = [], 0
        group.append(job)
        nbytes += b
    if group:
        groups.append(group)
    return groups


def bundle_task(robot, options, jobs):
    return [run_file(robot, options, job) for job in jobs]


def run_dask(robot, options, units, scheduler, report, timeout=10):
    try:
        from distributed import Client, as_completed
    except ImportError:
        raise RneaError(
            "`scheduler` needs Dask: pip install 'rnea[dask]' (dask[distributed])",
            params=("scheduler",),
        ) from None
    try:
        client = Client(scheduler, timeout=timeout, set_as_default=False)
    except (OSError, TimeoutError, ValueError) as exc:
        raise RneaError(
            f"cannot reach the Dask scheduler ({' '.join(str(exc).split())})", scheduler
        ) from None
    tag = uuid.uuid4().hex[:8]
    staged = []
    try:
        slots = sum(
            w.get("nthreads", 1) for w in client.scheduler_info().get("workers", {}).values()
        )
        finals = {}  # future -> the jobs whose results it brings
        whole = [u for u in units if not isinstance(u, Part)]
        for i, group in enumerate(bundles(whole, slots)):
            fut = client.submit(
                bundle_task, robot, options, group, key=f"rnea-{tag}-{i}", pure=False
            )
            finals[fut] = group
        by_job = {}
        for u in units:
            if isinstance(u, Part):
                by_job.setdefault(u.job, []).append(u)
        for j, (job, parts) in enumerate(by_job.items()):
            futs = [
                client.submit(
                    run_part, robot, options, p, key=f"rnea-{tag}-{j}-{p.index}", pure=False
                )
                for p in parts
            ]
            fut = client.submit(join_parts, parts, futs, key=f"rnea-{tag}-{j}-join", pure=False)
            finals[fut] = [job]
            staged.append(parts[0].stage)
        for fut in as_completed(list(finals), loop=client.loop):
            jobs = finals[fut]
            if fut.status == "finished":
                result = fut.result()
                for r in result if isinstance(result, list) else [result]:
                    report(r)
                continue
            try:
                exc = fut.exception()
            except BaseException as cancelled:  # cancelled: the cluster went away
                exc = cancelled
            name = type(exc).__name__
            for job in jobs:
                if name == "KilledWorker":
                    message = (
                        f"{job.name}: the Dask worker died {ATTEMPTS} times while "
                        "processing it (killed, or out of memory)"
                    )
                else:
                    message = f"{job.name}: the Dask task failed ({name}: {exc})"
                report(Result(job, error=" ".join(message.split())))
    finally:
        for stage in staged:  # a failed part leaves its stage; the join removes the others
            shutil.rmtree(stage, ignore_errors=True)
        client.close()


__all__ = ["bundles", "run_dask"]
