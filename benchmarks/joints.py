"""The joint-kind targets: "a chain with mimic joints costs what the same chain without them
costs (within 1.2x)" and "ball joints within 1.5x of three hinges", both for
rnea.inverse_dynamics on in-memory rows.

* mimic: tests/data/urdf/mimic_chain.urdf (8 joints, 4 of them mimics, chains and offsets)
  and, when example-robot-data is installed, PR2 (10 mimic gripper joints), each beside the
  same kernel tree without its mimic keys (every joint independent), fed the kernel rows the
  mimic map gives;
* ball: tests/data/ball_chain.xml (3 ball joints and a hinge) beside the same chain with each
  ball written as three hinges through its centre (MuJoCo's own equivalent, 10 joints).

Each pair is timed interleaved (common.best_interleaved), one thread.
"""

from __future__ import annotations

import re
import tempfile
from pathlib import Path

import numpy as np

import rnea

from .common import ROOT, best_interleaved, section

DATA = ROOT / "tests" / "data"


def _without_mimics(model):
    """The same kernel tree with every joint independent (the mimic keys dropped)."""
    d = model.to_dict()
    for link in d["links"]:
        link.pop("mimic", None)
    return rnea.from_dict(d)


def _pr2():
    """PR2's URDF from example-robot-data's share folder, or None."""
    import importlib.util

    spec = importlib.util.find_spec("cmeel")
    if spec is None or spec.origin is None:
        return None
    share = Path(spec.origin).parents[1] / "cmeel.prefix" / "share"
    path = share / "example-robot-data" / "robots" / "pr2_description" / "urdf" / "pr2.urdf"
    return path if path.exists() else None


def _hinges(xml: str) -> str:
    """The MJCF text with each ball joint as three hinges (x, y, z) at its position."""

    def three(m):
        name, rest = m.group(1), m.group(2)
        return "".join(
            f'<joint name="{name}{a}" type="hinge" axis="{axis}"{rest}/>'
            for a, axis in (("x", "1 0 0"), ("y", "0 1 0"), ("z", "0 0 1"))
        )

    return re.sub(r'<joint name="([^"]+)" type="ball"([^/]*)/>', three, xml)


def _rows(model, N, rng):
    c = model.coordinates
    q = rng.uniform(-1, 1, (N, c.nq))
    for b in c.balls:
        quat = rng.normal(size=(N, 4))
        q[:, b.q0 : b.q0 + 4] = quat / np.linalg.norm(quat, axis=1, keepdims=True)
    return q, rng.uniform(-1, 1, (N, c.nv)), rng.uniform(-1, 1, (N, c.nv))


def bench_joints(rep, N=10_000):
    section(f"joints: mimic and ball joints beside their plain equivalents, {N:,} rows, 1 thread")
    rng = np.random.default_rng(0)
    robots = [DATA / "urdf" / "mimic_chain.urdf"]
    pr2 = _pr2()
    robots += [pr2] if pr2 is not None else []
    for path in robots:
        model = rnea.load_robot(str(path))
        plain = _without_mimics(model)
        q, qd, qdd = _rows(model, N, rng)
        qk, qdk, qddk = model.coordinates.kernel_rows(q, qd, qdd)
        t = best_interleaved(
            {
                "mimic": lambda m=model, a=(q, qd, qdd): rnea.inverse_dynamics(m, *a, threads=1),
                "plain": lambda m=plain, a=(qk, qdk, qddk): rnea.inverse_dynamics(m, *a, threads=1),
            },
            7,
        )
        ratio = t["mimic"] / t["plain"]
        rep.add(
            f"inverse_dynamics of {model.name} ({len(model.coordinates.mimics)} mimic joints) "
            "vs its tree without mimics",
            f"{t['mimic'] / N * 1e9:.0f} ns/row",
            f"{t['plain'] / N * 1e9:.0f} ns/row",
            f"{ratio:.2f}x",
            "<= 1.2x",
            ratio <= 1.2,
        )
    xml = (DATA / "ball_chain.xml").read_text()
    with tempfile.TemporaryDirectory() as tmp:
        hinge_path = Path(tmp) / "hinge_chain.xml"
        hinge_path.write_text(_hinges(xml))
        hinges = rnea.load_robot(str(hinge_path))
    ball = rnea.load_robot(str(DATA / "ball_chain.xml"))
    qb, vb, ab = _rows(ball, N, rng)
    qh, vh, ah = _rows(hinges, N, rng)
    t = best_interleaved(
        {
            "ball": lambda: rnea.inverse_dynamics(ball, qb, vb, ab, threads=1),
            "hinges": lambda: rnea.inverse_dynamics(hinges, qh, vh, ah, threads=1),
        },
        7,
    )
    ratio = t["ball"] / t["hinges"]
    rep.add(
        f"inverse_dynamics of {ball.name} (3 ball joints, {ball.n} kernel joints) vs the same "
        f"chain on three hinges per ball ({hinges.n} joints)",
        f"{t['ball'] / N * 1e9:.0f} ns/row",
        f"{t['hinges'] / N * 1e9:.0f} ns/row",
        f"{ratio:.2f}x",
        "<= 1.5x",
        ratio <= 1.5,
    )
