"""rnea explain, bench and stats on robots with mimic and ball joints.

References: the same arm without its mimic keys (tests/data/mimic-arm.yaml, every kernel
joint a coordinate) at hand-mapped kernel rows, whose torques P^T must give the mimic arm's;
rnea.inverse_dynamics on the row (itself checked against Pinocchio and MuJoCo in
test_mimic.py and test_ball.py); the printed P^T lines, which must add up to the printed
result.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import invoke, read_csv, write_csv

# The mimic arm, its velocity map P (n, nv) and its mimics' offsets (n,).
from test_mimic_cli import ROBOT as ARM
from test_mimic_cli import SHIFT, P

import rnea
from rnea.explain.explain import explain_row, format_explanation

DATA = Path(__file__).resolve().parent / "data"
BALLS = DATA / "ball_chain.xml"


@pytest.fixture(scope="module")
def arm():
    return rnea.load_robot(str(ARM))


@pytest.fixture(scope="module")
def plain():
    """The arm without its mimic keys: every kernel joint a coordinate."""
    d = yaml.safe_load(ARM.read_text())
    for link in d["links"]:
        link.pop("mimic", None)
    return rnea.model.from_dict(d)


@pytest.fixture(scope="module")
def balls():
    return rnea.load_robot(str(BALLS))


def ball_rows(model, N, seed):
    """N random rows of the ball chain's coordinates (unit quaternions)."""
    rng = np.random.default_rng(seed)
    c = model.coordinates
    q = rng.uniform(-1, 1, (N, c.nq))
    for b in c.balls:
        q[:, b.q0 : b.q0 + 4] /= np.linalg.norm(q[:, b.q0 : b.q0 + 4], axis=1, keepdims=True)
    return q, rng.normal(size=(N, c.nv)), rng.normal(size=(N, c.nv))


def test_explained_mimic_torques_are_the_plain_arms_reduced(arm, plain):
    rng = np.random.default_rng(11)
    for _ in range(4):
        q, qd, qdd = rng.uniform(-1, 1, 3), rng.normal(size=3), rng.normal(size=3)
        ftip = rng.normal(size=6)
        ex = explain_row(arm, q, qd, qdd, ftip)
        # The recursion is the kernel's: the plain arm at the hand-mapped kernel rows.
        tau_k = rnea.inverse_dynamics(plain, P @ q + SHIFT, P @ qd, P @ qdd, ftip)
        np.testing.assert_allclose(ex.tau, tau_k, rtol=0, atol=1e-12)
        np.testing.assert_allclose(ex.coordinates.tau, P.T @ tau_k, rtol=0, atol=1e-12)
        np.testing.assert_allclose(
            ex.coordinates.tau, rnea.inverse_dynamics(arm, q, qd, qdd, ftip), rtol=0, atol=1e-12
        )
        # Each coordinate's line: its kernel joints, P's entries, the products adding up.
        for v, sh in enumerate(ex.coordinates.shares):
            assert [k for k, _, _ in sh.terms] == list(np.flatnonzero(P[:, v]))
            assert [a for _, a, _ in sh.terms] == list(P[P[:, v] != 0, v])
            assert sum(t for _, _, t in sh.terms) == pytest.approx(sh.tau, abs=1e-12)
        assert [sh.name for sh in ex.coordinates.shares] == ["tau1", "tau2", "tau3"]


def test_explained_ball_moments_are_inverse_dynamics(balls):
    q, qd, qdd = ball_rows(balls, 3, 4)
    want = rnea.inverse_dynamics(balls, q, qd, qdd)
    for r in range(3):
        ex = explain_row(balls, q[r], qd[r], qdd[r])
        np.testing.assert_allclose(ex.coordinates.tau, want[r], rtol=0, atol=1e-12)
        names = [sh.name for sh in ex.coordinates.shares]
        assert names[:3] == ["s1_mx", "s1_my", "s1_mz"]
        assert names[-1] == "tau4"
        # A ball's moment is its velocity joint's own torque (P = 1 there, 0 elsewhere).
        for sh, k in zip(ex.coordinates.shares, balls.coordinates.carrier):
            assert [(j, a) for j, a, _ in sh.terms] == [(k, 1.0)]
        assert ex.model.virtual.sum() == 15


def printed_sums(text):
    """{column: (the printed terms of its P^T block, the printed sum)}."""
    out, terms = {}, []
    block = text[text.index("COORDINATES:") :]
    for line in block.splitlines():
        if re.match(r"^[ +]   -?[\d.e+-]+ tau_\d+ ", line):
            terms.append(float(line.split()[-1]))
        elif line.startswith("=   "):
            out[line.split()[1]] = (terms, float(line.split()[2]))
            terms = []
    return out


def result_line(text):
    lines = text.splitlines()
    k = next(i for i, ln in enumerate(lines) if ln.startswith("Result"))
    return lines[k + 1].split(), [
        float(x) for x in lines[k + 2].split()[: len(lines[k + 1].split())]
    ]


def test_explain_a_row_of_a_mimic_arm_is_rnea_torques(workdir, arm):
    rng = np.random.default_rng(3)
    N = 5
    q, qd, qdd = rng.uniform(-1, 1, (N, 3)), rng.normal(size=(N, 3)), rng.normal(size=(N, 3))
    head = ["t"] + [f"{g}{i}" for g in ("q", "qd", "qdd") for i in (1, 2, 3)]
    write_csv(workdir / "traj.csv", head, np.column_stack([0.01 * np.arange(N), q, qd, qdd]))
    r = invoke(["torques", str(ARM), "traj.csv", "-o", "tau.csv"])
    assert r.exit_code == 0, r.output
    _, tau = read_csv(workdir / "tau.csv")
    r = invoke(["explain", str(ARM), "traj.csv", "--row", "4", "--precision", "17"])
    assert r.exit_code == 0, r.output
    text = r.stdout
    assert "(3 independent joints, 5 kernel joints), row 4 of" in text
    assert "mimic of j2: q = -0.5 q2 + 0.02" in text
    names, values = result_line(text)
    assert names == ["tau1", "tau2", "tau3"]
    np.testing.assert_allclose(values, tau[3, 1:], rtol=0, atol=1e-12)
    sums = printed_sums(text)
    assert set(sums) == {"tau1", "tau2", "tau3"}
    assert len(sums["tau2"][0]) == 3
    for terms, total in sums.values():
        assert sum(terms) == pytest.approx(total, abs=1e-12)


def test_explain_a_ball_chain_given_on_the_command_line(balls):
    q, qd, qdd = ball_rows(balls, 1, 8)
    text = ",".join(repr(float(x)) for x in q[0])
    args = ["explain", str(BALLS), "--q", text, "--qd", ",".join(map(repr, qd[0].tolist()))]
    args += ["--qdd", ",".join(map(repr, qdd[0].tolist())), "--precision", "17"]
    r = invoke(args)
    assert r.exit_code == 0, r.output
    names, values = result_line(r.stdout)
    assert names[:3] == ["s1_mx", "s1_my", "s1_mz"]
    want = rnea.inverse_dynamics(balls, q[0], qd[0], qdd[0])
    np.testing.assert_allclose(values, want, rtol=0, atol=1e-12)
    assert "a virtual link (massless)" in r.stdout
    sums = printed_sums(r.stdout)
    assert len(sums) == 10
    for terms, total in sums.values():
        assert sum(terms) == pytest.approx(total, abs=1e-12)


def test_explain_inline_rows_of_coordinates_are_checked(workdir, fails):
    fails(["explain", str(ARM), "--q", "0,0,0,0,0"], "--q: expected 3 numbers", "independent")
    fails(["explain", str(BALLS), "--q", "1,0,0,0"], "expected 13 numbers", "qw,qx,qy,qz")
    q = "1,0,0,0, 1,0,0,0, 2,0,0,0, 0.1"
    fails(["explain", str(BALLS), "--q", q], "ball joint s3's quaternion", "norm 2")


def test_the_format_of_a_trivial_robot_is_unchanged(plain):
    """No coordinates block, the joints counted as before."""
    text = format_explanation(explain_row(plain, [0.1] * 5, [0.2] * 5, [0.3] * 5))
    assert "COORDINATES" not in text
    assert "Kernel joint inputs" not in text
    assert text.startswith("rnea explain: mimic-arm (5 joints)")


def limited_arm(path):
    """The mimic arm with an effort and a velocity limit on every kernel joint."""
    d = yaml.safe_load(ARM.read_text())
    for link, e, v in zip(d["links"], [5, 1.0, 0.8, 0.5, 0.3], [3, 1.5, 0.6, 2, 1.2]):
        link.update(effort_limit=e, velocity_limit=v)
    path.write_text(yaml.safe_dump(d))
    return path


def arm_table(workdir, N=40, seed=2):
    rng = np.random.default_rng(seed)
    q, qd, qdd = rng.uniform(-1, 1, (N, 3)), rng.normal(size=(N, 3)), rng.normal(size=(N, 3))
    head = ["t"] + [f"{g}{i}" for g in ("q", "qd", "qdd") for i in (1, 2, 3)]
    write_csv(workdir / "traj.csv", head, np.column_stack([0.01 * np.arange(N), q, qd, qdd]))
    return q, qd, qdd


def test_stats_of_a_mimic_arm_take_each_kernel_joints_own_torque(workdir, plain):
    robot = limited_arm(workdir / "arm.yaml")
    q, qd, qdd = arm_table(workdir)
    r = invoke(["torques", robot, "traj.csv", "-o", "tau.csv", "--mimic-torques"])
    assert r.exit_code == 0, r.output
    r = invoke(["stats", "tau.csv", "--robot", robot, "--trajectory", "traj.csv", "-o", "s.csv"])
    assert r.exit_code == 0, r.output
    lines = (workdir / "s.csv").read_text().splitlines()
    header = lines[0].split(",")
    assert [ln.split(",")[0] for ln in lines[1:]] == ["j1", "j2", "j3", "j4", "j5"]
    figures = np.array([[float(x) for x in ln.split(",")[1:]] for ln in lines[1:]])
    header = header[1:]
    # The reference: the arm without mimics at the kernel rows, each joint's own torque.
    tau_k = rnea.inverse_dynamics(plain, q @ P.T + SHIFT, qd @ P.T, qdd @ P.T)
    qd_k = qd @ P.T
    col = {c: i for i, c in enumerate(header)}
    np.testing.assert_allclose(
        figures[:, col["peak_abs"]], np.abs(tau_k).max(axis=0), rtol=0, atol=1e-9
    )
    np.testing.assert_allclose(
        figures[:, col["effort_margin"]],
        [5, 1.0, 0.8, 0.5, 0.3] - np.abs(tau_k).max(axis=0),
        rtol=0,
        atol=1e-9,
    )
    np.testing.assert_allclose(
        figures[:, col["velocity_margin"]],
        [3, 1.5, 0.6, 2, 1.2] - np.abs(qd_k).max(axis=0),
        rtol=0,
        atol=1e-12,
    )
    np.testing.assert_allclose(
        figures[:, col["peak_power"]], np.abs(tau_k * qd_k).max(axis=0), rtol=0, atol=1e-9
    )


def test_stats_of_generalised_forces_say_the_effort_limits_are_not_checked(workdir):
    robot = limited_arm(workdir / "arm.yaml")
    q, qd, qdd = arm_table(workdir, seed=5)
    assert invoke(["torques", robot, "traj.csv", "-o", "tau.csv"]).exit_code == 0
    r = invoke(["stats", "tau.csv", "--robot", robot, "--trajectory", "traj.csv"])
    assert r.exit_code == 0, r.output
    assert "effort limits of mimic-arm are not checked" in r.stderr
    assert "--mimic-torques (tau_j3, tau_j5)" in r.stderr
    lines = r.stdout.splitlines()
    assert "effort_limit" not in lines[0]
    assert [ln.split()[0] for ln in lines[1:]] == ["j1", "j2", "j4"]
    # The independent joints' generalised forces and their own velocity limits.
    tau = rnea.inverse_dynamics(rnea.load_robot(str(robot)), q, qd, qdd)
    peaks = [float(ln.split()[1]) for ln in lines[1:]]
    np.testing.assert_allclose(peaks, np.abs(tau).max(axis=0), rtol=1e-5)


def test_bench_measures_the_coordinates(workdir, arm, balls, monkeypatch):
    from rnea.jobs import bench as job

    for model in (arm, balls):
        data = job.random_rows(model, 30, seed=1)
        c = model.coordinates
        assert data["q"].shape == (30, c.nq)
        assert data["qd"].shape == data["qdd"].shape == (30, c.nv)
        for b in c.balls:
            norm = np.linalg.norm(data["q"][:, b.q0 : b.q0 + 4], axis=1)
            np.testing.assert_allclose(norm, 1.0, rtol=0, atol=1e-15)
        # The end-to-end table is one rnea torques reads as the coordinates' rows.
        cols = job._columns(model, data)
        path = write_csv(workdir / "b.csv", list(cols), np.column_stack(list(cols.values())))
        from rnea.jobs.torques import torques

        torques(model, path, str(workdir / "bt.csv"), progress=False)
        _, tau = read_csv(workdir / "bt.csv")
        want = rnea.inverse_dynamics(model, data["q"], data["qd"], data["qdd"])
        np.testing.assert_allclose(tau[:, 1:], want, rtol=0, atol=1e-9)
    figures = job.bench(balls, rows=20, threads=1, seconds=1e-6)
    assert [f.name for f in figures][:4] == list(job.KERNELS)
    assert "ball_chain (4 independent joints, 19 kernel joints)" in job.machine_line(balls)


def test_bench_rows_of_a_robot_without_mimics_are_unchanged():
    from rnea.jobs import bench as job

    model = rnea.load_robot("mr-3link")
    rng = np.random.default_rng(0)
    qd = rng.uniform(-1, 1, (9, 3))
    data = job.random_rows(model, 9)
    np.testing.assert_array_equal(data["qd"], qd)
    np.testing.assert_array_equal(data["q"], rng.uniform(-np.pi, np.pi, (9, 3)))


def test_symbolic_torques_of_a_mimic_arm_are_its_generalised_forces(arm):
    sp = pytest.importorskip("sympy")
    from rnea.explain import symbolic as sym

    r, taus = sym.torques(sym.load(str(ARM)))
    form = sym.mimic_torques(r, taus)
    assert form.names == ("j1", "j2", "j4")
    assert form.rules[0].startswith("j3 (kernel joint 3): q = 0.02 - 0.5*q2")
    args = [*form.q, *form.qd, *form.qdd]
    f = sp.lambdify(args, list(form.tau), "numpy")
    rng = np.random.default_rng(21)
    for _ in range(5):
        q, qd, qdd = rng.uniform(-2, 2, 3), rng.normal(size=3), rng.normal(size=3)
        want = rnea.inverse_dynamics(arm, q, qd, qdd)
        np.testing.assert_allclose(f(*q, *qd, *qdd), want, rtol=1e-9, atol=1e-9)
    text = sym.format_torques(r, taus, mimic=form)
    assert "mimic j5 (kernel joint 5): q = -1.0*q2" in text
    assert len([ln for ln in text.splitlines() if ln.startswith("tau")]) == 3


def test_symbolic_refuses_ball_joints_alone(workdir, fails):
    fails(["explain", str(BALLS), "--symbolic"], "--symbolic does not take ball joints", "s1")


def test_explain_a_floating_mimic_arm_with_a_load_on_a_mimic_link(workdir):
    """The base's residual first, then the coordinates, as rnea torques writes them; the
    load's point placed by the kernel rows (it sits on the mimic link `finger`)."""
    import rnea.io.columns as names

    d = yaml.safe_load(ARM.read_text())
    d.update(base="floating", base_link={"mass": 3.0, "inertia": [0.1, 0.2, 0.3]})
    (workdir / "float.yaml").write_text(yaml.safe_dump(d))
    rng = np.random.default_rng(3)
    N = 4
    quat = rng.normal(size=(N, 4))
    quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    groups = {
        "base_pose": np.column_stack([rng.normal(size=(N, 3)), quat]),
        "base_twist": rng.normal(size=(N, 6)),
        "base_dtwist": rng.normal(size=(N, 6)),
    }
    cols = {c: x for g, v in groups.items() for c, x in zip(names.BASE_GROUPS[g], v.T)}
    for g in ("q", "qd", "qdd"):
        cols.update({f"{g}{i}": rng.uniform(-1, 1, N) for i in (1, 2, 3)})
    cols.update({f"lf_f{x}": rng.normal(size=N) for x in "xyz"})
    write_csv(workdir / "f.csv", list(cols), np.column_stack(list(cols.values())))
    args = ["float.yaml", "f.csv", "--load", "lf=finger"]
    r = invoke(["torques", *args, "-o", "tau.csv"])
    assert r.exit_code == 0, r.output
    header, tau = read_csv(workdir / "tau.csv")
    r = invoke(["explain", *args, "--row", "3", "--precision", "17"])
    assert r.exit_code == 0, r.output
    shown, values = result_line(r.stdout)
    assert shown == header
    np.testing.assert_allclose(values, tau[2], rtol=0, atol=1e-12)
