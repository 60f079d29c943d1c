"""The tree target: a fixed-base humanoid imported whole from its URDF (TALOS from
example-robot-data, 32 joints), rnea.inverse_dynamics vs Pinocchio's rneaInParallel built
from the same URDF (joint i of one is joint i of the other), at each thread count; the
cost of a row on that tree against the same links as a serial chain; and the same humanoid
on a floating base (URDF --floating against Pinocchio's JointModelFreeFlyer).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

import rnea
from rnea.trajectory import sine_trajectory

from .common import best, have, rigid_bodies, section

TARGET = 4.0
#: A tree row may cost this much more than the same links as a chain, at most.
CHAIN_RATIO = 1.2
URDF = "talos_data/robots/talos_reduced.urdf"


def humanoid_urdf() -> Path | None:
    """TALOS's URDF in example-robot-data (installed with Pinocchio's wheels), or None."""
    if not have("pinocchio"):
        return None
    import pinocchio

    path = (
        Path(pinocchio.__file__).resolve().parents[4]
        / "share"
        / "example-robot-data"
        / "robots"
        / URDF
    )
    return path if path.is_file() else None


def as_chain(model: rnea.Model) -> rnea.Model:
    """The same links, constants and tip pose, each hanging from the previous one."""
    d = model.to_dict()
    for link in d["links"]:
        link.pop("parent", None)
    d["tip"].pop("link", None)
    return rnea.from_dict(d, "chain")


def bench_trees(rep, N, thread_counts):
    path = humanoid_urdf()
    if path is None:
        rep.note("Pinocchio or example-robot-data's TALOS URDF is missing: no tree benchmark")
        return
    import pinocchio as pin

    model = rigid_bodies(rnea.load_robot(path))  # Pinocchio's rnea has no joint friction
    pm = pin.buildModelFromUrdf(str(path))
    section(
        f"trees: {N:,} in-memory rows of {model.name} ({model.n} joints, a tree), "
        f"threads {thread_counts}"
    )
    if list(pm.names)[1:] != list(model.joint_names) or pm.nq != model.n:
        rep.note("TALOS: Pinocchio's joints are not rnea's one for one; no comparison")
        return
    _, q, qd, qdd = sine_trajectory(model.n, N, seed=2)
    rnea.inverse_dynamics(model, q[:1000], qd[:1000], qdd[:1000])
    tau = rnea.inverse_dynamics(model, q, qd, qdd, threads=1)
    Q, V, A = (np.asfortranarray(x.T) for x in (q, qd, qdd))
    out = np.empty((model.n, N), order="F")
    for k in thread_counts:
        secs = best(lambda k=k: rnea.inverse_dynamics(model, q, qd, qdd, threads=k), 5)
        pool = pin.ModelPool(pm, k)
        pin.rneaInParallel(k, pool, Q[:, :1000], V[:, :1000], A[:, :1000], out[:, :1000])
        psecs = best(lambda k=k, pool=pool: pin.rneaInParallel(k, pool, Q, V, A, out), 5)
        ratio = psecs / secs
        rep.add(
            f"tree ({model.n} joints) vs Pinocchio rneaInParallel, {k} thread(s)",
            f"{N / secs / 1e6:.2f} M rows/s",
            f"{N / psecs / 1e6:.2f} M rows/s",
            f"{ratio:.2f}x faster",
            f">= {TARGET:.0f}x",
            ratio >= TARGET,
        )
    rep.note(
        f"TALOS: rnea and rneaInParallel agree to "
        f"{np.abs(out.T - tau).max() / np.abs(tau).max():.1e} (relative)"
    )
    chain = as_chain(model)
    rnea.inverse_dynamics(chain, q[:1000], qd[:1000], qdd[:1000])
    t_tree = best(lambda: rnea.inverse_dynamics(model, q, qd, qdd, threads=1), 5)
    t_chain = best(lambda: rnea.inverse_dynamics(chain, q, qd, qdd, threads=1), 5)
    ratio = t_tree / t_chain
    rep.add(
        f"tree row vs the same {model.n} links as a chain, 1 thread",
        f"{t_tree / N * 1e9:.0f} ns/row",
        f"{t_chain / N * 1e9:.0f} ns/row",
        f"{ratio:.2f}x the cost",
        f"<= {CHAIN_RATIO}x",
        ratio <= CHAIN_RATIO,
    )
    bench_floating(rep, N, thread_counts)


def bench_floating(rep, N, thread_counts):
    """TALOS with a free-floating base (nv = 38): rnea.inverse_dynamics with the base's
    pose, body twist and its derivative per row, against rneaInParallel on Pinocchio's
    free-flyer model of the same URDF (q: x, y, z, qx, qy, qz, qw; v: linear first)."""
    path = humanoid_urdf()
    if path is None:
        rep.note("Pinocchio or example-robot-data's TALOS URDF is missing: no floating benchmark")
        return
    import pinocchio as pin

    model = rigid_bodies(rnea.load_robot(path, floating=True))
    pm = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
    section(
        f"floating: {N:,} in-memory rows of {model.name} ({model.n} joints on a "
        f"floating base, nv {model.nv}), threads {thread_counts}"
    )
    if list(pm.names)[2:] != list(model.joint_names) or pm.nv != model.nv:
        rep.note("TALOS floating: Pinocchio's joints are not rnea's one for one; no comparison")
        return
    _, q, qd, qdd = sine_trajectory(model.n, N, seed=3)
    rng = np.random.default_rng(3)
    quat = rng.standard_normal((N, 4))
    quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    pose = np.c_[rng.uniform(-1, 1, (N, 3)), quat]
    twist, dtwist = rng.normal(0, 1, (N, 6)), rng.normal(0, 2, (N, 6))
    base = rnea.BaseState(pose, twist, dtwist)
    rnea.inverse_dynamics(
        model,
        q[:1000],
        qd[:1000],
        qdd[:1000],
        base=base.__class__(pose[:1000], twist[:1000], dtwist[:1000]),
    )
    tau = rnea.inverse_dynamics(model, q, qd, qdd, base=base, threads=1)
    Q = np.asfortranarray(np.c_[pose[:, :3], pose[:, 4:], pose[:, 3:4], q].T)
    V = np.asfortranarray(np.c_[twist[:, 3:], twist[:, :3], qd].T)
    A = np.asfortranarray(np.c_[dtwist[:, 3:], dtwist[:, :3], qdd].T)
    out = np.empty((model.nv, N), order="F")
    for k in thread_counts:
        secs = best(lambda k=k: rnea.inverse_dynamics(model, q, qd, qdd, base=base, threads=k), 5)
        pool = pin.ModelPool(pm, k)
        pin.rneaInParallel(k, pool, Q[:, :1000], V[:, :1000], A[:, :1000], out[:, :1000])
        psecs = best(lambda k=k, pool=pool: pin.rneaInParallel(k, pool, Q, V, A, out), 5)
        ratio = psecs / secs
        rep.add(
            f"floating humanoid ({model.n} joints + base) vs Pinocchio rneaInParallel "
            f"(free-flyer), {k} thread(s)",
            f"{N / secs / 1e6:.2f} M rows/s",
            f"{N / psecs / 1e6:.2f} M rows/s",
            f"{ratio:.2f}x faster",
            f">= {TARGET:.0f}x",
            ratio >= TARGET,
        )
    ours = np.c_[out.T[:, 3:6], out.T[:, :3], out.T[:, 6:]]  # (f, m) -> (m, f)
    rep.note(
        f"TALOS floating: rnea and rneaInParallel agree to "
        f"{np.abs(ours - tau).max() / np.abs(tau).max():.1e} (relative, base wrench "
        "and torques)"
    )
