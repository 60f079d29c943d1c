"""The identification target: ``rnea identify`` on a 1M-row log of a 7-joint arm (the
Panda, with viscous and Coulomb friction), physically consistent, friction identified, under
20 s; and the held-out figures of that run (the last 30 % of the rows) beside the noise
floor and the prior's.

The log is simulated: the Panda's sine trajectory (rnea.trajectory), its torques with
friction plus Gaussian noise of 1 % of the RMS torque (seeded), written once as CSV into
the data directory; the prior is the Panda with every link's inertia scaled by a factor in
0.7 .. 1.3 and no friction."""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from .common import run_cli, scratch, section

#: Seconds for a consistent identification of 1M rows of a 7-joint arm.
TARGET_SECONDS = 20.0
#: The held-out RMS within this factor of the noise.
FLOOR_FACTOR = 1.1
NOISE = 0.01


def _robots(tmp: Path):
    import rnea
    from rnea.model.yaml_writer import to_yaml

    d = rnea.load_robot("panda").to_dict()
    for i, link in enumerate(d["links"]):
        link.update(viscous=0.2 + 0.05 * i, coulomb=0.5 + 0.1 * i, coulomb_velocity=0.05)
    truth = rnea.from_dict(d)
    rng = np.random.default_rng(5)
    for link in d["links"]:
        link["G"] = (np.array(link["G"]) * rng.uniform(0.7, 1.3)).tolist()
        link.update(viscous=0.0, coulomb=0.0)
    prior = tmp / "panda-prior.yaml"
    prior.write_text(to_yaml(d))
    return truth, prior


def log_file(truth, data: Path, N: int) -> tuple[Path, float]:
    """``data/panda-friction-identify-N.csv``: t, q, qd, qdd, tau_meas (noisy); and the noise
    sigma (N m)."""
    import pyarrow as pa
    import pyarrow.csv as pc

    import rnea
    from rnea.trajectory import sine_trajectory

    path = data / f"panda-friction-identify-{N}.csv"
    meta = path.with_suffix(".json")
    if path.exists() and meta.exists():
        return path, json.loads(meta.read_text())["sigma"]
    n = truth.n
    t, q, qd, qdd = sine_trajectory(n, N, seed=4)
    tau = rnea.inverse_dynamics(truth, q, qd, qdd)
    sigma = NOISE * float(np.sqrt((tau**2).mean()))
    tau += sigma * np.random.default_rng(6).standard_normal(tau.shape)
    names = (
        ["t"]
        + [f"{g}{i}" for g in ("q", "qd", "qdd") for i in range(1, n + 1)]
        + [f"tau_meas{i}" for i in range(1, n + 1)]
    )
    cols = np.column_stack([t, q, qd, qdd, tau])
    tmp = path.with_name(path.name + ".tmp")
    pc.write_csv(pa.table({k: cols[:, j] for j, k in enumerate(names)}), tmp)
    tmp.replace(path)
    meta.write_text(json.dumps({"sigma": sigma}))
    return path, sigma


def bench_identify(rep, data: Path, N: int):
    section(f"identify: {N:,} rows of the Panda (7 joints), consistent, with friction")
    with scratch() as tmp:
        truth, prior = _robots(tmp)
        log, sigma = log_file(truth, data, N)
        report = tmp / "report.json"
        start = time.perf_counter()
        run_cli(
            [
                "identify",
                str(prior),
                str(log),
                "--friction",
                "--holdout",
                "30%",
                "-o",
                str(tmp / "id.yaml"),
                "--report",
                str(report),
            ]
        )
        secs = time.perf_counter() - start
        d = json.loads(report.read_text())
    scale = N / 1_000_000
    rep.add(
        f"identify {N:,} rows, 7 joints, consistent + friction (+ held-out pass)",
        f"{secs:.1f} s",
        "",
        "",
        f"< {TARGET_SECONDS * scale:.0f} s",
        secs < TARGET_SECONDS * scale,
    )
    held = np.array([j["rms"] for j in d["held_out"]["identified"]["joints"]])
    prior_rms = np.array([j["rms"] for j in d["held_out"]["prior"]["joints"]])
    rep.add(
        "identify: held-out RMS / noise (worst joint)",
        f"{held.max() / sigma:.3f}",
        f"prior {prior_rms.min() / sigma:.1f} .. {prior_rms.max() / sigma:.1f}",
        "",
        f"< {FLOOR_FACTOR}",
        held.max() < FLOOR_FACTOR * sigma and bool((held < prior_rms).all()),
    )
    rep.note(
        f"identify: {d['rank']} identifiable combinations, condition number "
        f"{d['condition']:.3g}, consistent fit: {d['fit'].get('start', '-')} "
        f"({d['fit'].get('evaluations', 0)} Newton steps)"
    )
