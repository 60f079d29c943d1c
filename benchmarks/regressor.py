"""The regressor target: rnea.regressor (vectorised over rows) against Pinocchio's
computeJointTorqueRegressor called row by row, on the benchmark robot; and the streamed
identification (rnea identify's fit) in rows per second."""

from __future__ import annotations

from rnea.trajectory import sine_trajectory

from .common import best, have, section

#: rnea's regressor should be at least this many times faster per row than Pinocchio's,
#: as a Python user calls each.
TARGET = 1.0


def bench_regressor(rep, model, N):
    from rnea.jobs import identify
    from rnea.kernel import regressor as reg

    section(f"regressor: {N:,} in-memory rows of {model.name} ({model.n} joints)")
    _, q, qd, qdd = sine_trajectory(model.n, N, seed=3)
    secs = best(lambda: reg.regressor(model, q, qd, qdd), 3)
    tau = q  # stand-in measurements: the fit's cost does not depend on them

    def fit():
        acc = identify.Accumulator(model.n, 10 * model.n)
        for s in range(0, N, identify.BLOCK_ROWS):
            acc.add(
                reg.regressor(
                    model,
                    q[s : s + identify.BLOCK_ROWS],
                    qd[s : s + identify.BLOCK_ROWS],
                    qdd[s : s + identify.BLOCK_ROWS],
                ),
                tau[s : s + identify.BLOCK_ROWS],
            )
        return acc

    fsecs = best(fit, 3)
    rep.add(
        "identify's streamed fit (regressor + QR update)",
        f"{N / fsecs / 1e3:.0f} k rows/s",
        "",
        "",
        "",
        True,
    )
    if not have("pinocchio"):
        rep.add("regressor", f"{N / secs / 1e3:.0f} k rows/s", "", "", "", True)
        rep.note("Pinocchio is missing: no regressor comparison")
        return
    import pinocchio as pin

    if model.source is None or not str(model.source).endswith(".urdf"):
        path = _urdf_of(model.name)
        if path is None:
            rep.add("regressor", f"{N / secs / 1e3:.0f} k rows/s", "", "", "", True)
            rep.note(f"no URDF of {model.name} for Pinocchio: no regressor comparison")
            return
    else:
        path = model.source
    pm = pin.buildModelFromUrdf(str(path))
    pd = pm.createData()
    M = min(N, 20_000)

    def pinocchio_rows():
        for k in range(M):
            pin.computeJointTorqueRegressor(pm, pd, q[k], qd[k], qdd[k])

    psecs = best(pinocchio_rows, 3) * N / M
    ratio = psecs / secs
    rep.add(
        "regressor vs Pinocchio computeJointTorqueRegressor (row by row)",
        f"{N / secs / 1e3:.0f} k rows/s",
        f"{N / psecs / 1e3:.0f} k rows/s",
        f"{ratio:.2f}x faster",
        f">= {TARGET:.0f}x",
        ratio >= TARGET,
    )


def _urdf_of(name):
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "tests" / "data" / "urdf" / f"{name}_robot.urdf"
    return path if path.is_file() else None


__all__ = ["bench_regressor"]
