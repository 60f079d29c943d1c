"""`rnea simulate`: energy conservation, the round trip through `rnea torques`, zero-order
hold against a closed form, chunked input, and the command-line contracts; substep counts
bounded before any work, the compiled loop in pieces with the same bits, interruptible."""

from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import joint, read_csv, rnea_cli, write_csv

import rnea
from rnea.errors import RneaError
from rnea.io import reader
from rnea.kernel import terms as derived


def numbers(values):
    return ",".join(repr(float(x)) for x in values)


def energy(model, q, qd):
    """Kinetic 1/2 qd^T M qd plus potential sum_i m_i (-gravity) . p_com,i, per row.

    The centre-of-mass positions come from the kernel's transforms T_{i,i-1} chained into
    T_{0,i}, and the offset r of the centre of mass in {i} from G (upper-right block m [r]).
    """
    kinetic = 0.5 * np.einsum("ri,rij,rj->r", qd, rnea.mass_matrix(model, q), qd)
    zero = np.zeros_like(q)
    T = rnea.newton_euler(model, q, zero, zero).T
    T0i = np.broadcast_to(np.eye(4), (q.shape[0], 4, 4))
    potential = np.zeros(q.shape[0])
    for i in range(model.n):
        T0i = T0i @ np.linalg.inv(T[:, i])
        G = model.G[i]
        m = G[3, 3]
        if m == 0:
            continue
        K = G[:3, 3:] / m
        r = np.array([K[2, 1], K[0, 2], K[1, 0]])
        p = T0i[:, :3, :3] @ r + T0i[:, :3, 3]
        potential += m * (p @ -model.gravity)
    return kinetic + potential, kinetic


def test_energy_is_conserved_ur5():
    model = rnea.load_robot("ur5")
    assert not model.has_joint_terms
    t = np.arange(0, 2001) * 1e-3
    q0 = [0.2, -0.6, 0.9, -0.4, 0.7, 0.1]
    qd0 = [0.5, 0.3, -0.4, 1.0, -0.8, 1.5]
    sim = rnea.simulate(model, t, np.zeros((t.size, 6)), q0, qd0, dt=1e-3)
    E, kinetic = energy(model, sim.q, sim.qd)
    drift = np.abs(E - E[0]).max() / abs(E[0])
    print(
        f"ur5, 2 s, dt = 1 ms: E0 = {E[0]:.6g} J, kinetic up to {kinetic.max():.4g} J, "
        f"max |E - E0| / |E0| = {drift:.3g}, joints moved up to "
        f"{np.abs(sim.q - sim.q[0]).max():.3g} rad"
    )
    assert kinetic.max() > 10 * kinetic[0]  # it really fell: energy changed hands
    assert drift < 1e-6


def test_energy_conserved_planar_2r_closed_form_energy():
    # The seed's arm, with the closed-form energy of its point masses.
    model = rnea.load_robot("planar-2r")
    L1, L2, m1, m2, g = 1.0, 0.8, 2.0, 1.5, 9.81
    t = np.arange(0, 1001) * 2e-3
    sim = rnea.simulate(model, t, np.zeros((t.size, 2)), [0.3, 1.0], [0.0, 0.0], dt=1e-3)
    q1, q12 = sim.q[:, 0], sim.q.sum(axis=1)
    w1, w12 = sim.qd[:, 0], sim.qd.sum(axis=1)
    v1 = L1 * w1
    v2x = -L1 * np.sin(q1) * w1 - L2 * np.sin(q12) * w12
    v2y = L1 * np.cos(q1) * w1 + L2 * np.cos(q12) * w12
    E = (
        0.5 * m1 * v1**2
        + 0.5 * m2 * (v2x**2 + v2y**2)
        + m1 * g * L1 * np.sin(q1)
        + m2 * g * (L1 * np.sin(q1) + L2 * np.sin(q12))
    )
    E_rnea, _ = energy(model, sim.q, sim.qd)
    assert np.abs(E_rnea - E).max() < 1e-10
    assert np.abs(E - E[0]).max() / abs(E[0]) < 1e-6


def torque_table(model, path, K=101, step=0.01, seed=30):
    """Gravity compensation at the start plus sinusoids: moves without flailing."""
    rng = np.random.default_rng(seed)
    t = np.arange(K) * step
    q0 = rng.uniform(-1, 1, model.n)
    base = rnea.gravity_torques(model, q0)
    amp, freq = rng.uniform(0.5, 2.0, model.n), rng.uniform(0.5, 3.0, model.n)
    tau = base + amp * np.sin(2 * np.pi * freq * t[:, None])
    write_csv(path, ["t", *joint("tau", model.n)], np.column_stack([t, tau]))
    return t, tau, q0


def with_friction(name, tmp_path):
    d = rnea.load_robot(name).to_dict()
    for link in d["links"]:
        link.update(armature=0.05, viscous=0.4, coulomb=0.3, coulomb_velocity=0.05)
    path = tmp_path / f"{name}-friction.yaml"
    path.write_text(yaml.safe_dump(d))
    return str(path)


@pytest.mark.parametrize("robot", ["ur5", "mr-3link", "friction"])
def test_simulated_trajectory_gives_back_its_torques(tmp_path, robot):
    robot = with_friction("mr-3link", tmp_path) if robot == "friction" else robot
    model = rnea.load_robot(robot)
    n = model.n
    t, tau, q0 = torque_table(model, tmp_path / "tau.csv")
    rnea_cli(
        "simulate",
        robot,
        tmp_path / "tau.csv",
        "--q0",
        numbers(q0),
        "--qd0",
        ",".join(["0.1"] * n),
        "--dt",
        "0.002",
        "-o",
        tmp_path / "sim.csv",
    )
    header, sim = read_csv(tmp_path / "sim.csv")
    assert header == ["t", *joint("q", n), *joint("qd", n), *joint("qdd", n)]
    assert (sim[:, 0] == t).all()
    np.testing.assert_array_equal(sim[0, 1 : n + 1], q0)
    rnea_cli("torques", robot, tmp_path / "sim.csv", "-o", tmp_path / "back.csv")
    header, back = read_csv(tmp_path / "back.csv")
    assert header == ["t", *joint("tau", n)]
    err = np.abs(back[:, 1:] - tau).max()
    print(
        f"{Path(robot).stem}: simulate -> torques, max |tau - input| = {err:.3g} "
        f"(moved up to {np.abs(sim[:, 1 : n + 1] - q0).max():.3g} rad)"
    )
    assert err < 1e-6


def test_zero_order_hold_closed_form():
    # A wheel (constant inertia, gravity along its axis): q is piecewise quadratic, which
    # RK4 integrates exactly whatever the substeps; stamps are not multiples of dt.
    I = 0.25
    model = rnea.from_dict(
        {
            "name": "wheel",
            "links": [
                {
                    "M": np.eye(4).tolist(),
                    "A": [0, 0, 1, 0, 0, 0],
                    "mass": 1.0,
                    "inertia": [1.0, 1.0, I],
                }
            ],
        }
    )
    t = np.array([0.0, 0.0137, 0.05, 0.1003, 0.2])
    tau = np.array([[1.0], [-2.0], [0.5], [0.0], [3.0]])
    sim = rnea.simulate(model, t, tau, [0.2], [-1.0], dt=0.004)
    q, v = 0.2, -1.0
    for r in range(len(t)):
        assert abs(sim.q[r, 0] - q) < 1e-14
        assert abs(sim.qd[r, 0] - v) < 1e-14
        assert abs(sim.qdd[r, 0] - tau[r, 0] / I) < 1e-12
        if r + 1 < len(t):
            h, a = t[r + 1] - t[r], tau[r, 0] / I
            q, v = q + v * h + 0.5 * a * h * h, v + a * h


def test_chunked_input_equals_one_block(tmp_path, monkeypatch):
    model = rnea.load_robot("mr-3link")
    t, tau, q0 = torque_table(model, tmp_path / "tau.csv", K=60, step=0.005)
    whole = rnea.simulate(model, t, tau, q0, dt=0.002)
    calls = []
    original = reader.TableReader.chunks

    def small_chunks(self, wanted, chunk_bytes=None, **kw):
        for chunk in original(self, wanted, 400, **kw):
            calls.append(chunk.rows)
            yield chunk

    monkeypatch.setattr(reader.TableReader, "chunks", small_chunks)
    rnea_cli(
        "simulate",
        "mr-3link",
        tmp_path / "tau.csv",
        "--q0",
        numbers(q0),
        "--dt",
        "0.002",
        "-o",
        tmp_path / "sim.csv",
    )
    assert len(calls) > 3
    assert sum(calls) == 60
    _, sim = read_csv(tmp_path / "sim.csv")
    np.testing.assert_array_equal(sim[:, 1:], np.hstack([whole.q, whole.qd, whole.qdd]))


def test_stdout_and_time_column_name(tmp_path):
    write_csv(tmp_path / "tau.csv", ["time", "tau1", "tau2"], [[0, 0, 0], [0.01, 0, 0]])
    result = rnea_cli("simulate", "planar-2r", tmp_path / "tau.csv", "--q0", "-0.5,0.25")
    lines = result.stdout.splitlines()
    assert lines[0] == "time,q1,q2,qd1,qd2,qdd1,qdd2"
    assert len(lines) == 3
    assert [float(x) for x in lines[1].split(",")[:5]] == [0, -0.5, 0.25, 0, 0]


def test_cli_errors(fails, workdir):
    write_csv(
        "tau.csv", ["t", "tau1", "tau2", "tau3"], [[0, 0, 0, 0], [0.1, 0, 0, 0], [0.1, 0, 0, 0]]
    )
    fails(
        ["simulate", "mr-3link", "tau.csv", "--q0", "0,0,0", "-o", "OUT"],
        "tau.csv",
        "line 4 (row 3), column t",
        "time must increase strictly",
    )
    write_csv("notime.csv", ["tau1", "tau2", "tau3"], [[0, 0, 0]])
    fails(
        ["simulate", "mr-3link", "notime.csv", "--q0", "0,0,0", "-o", "OUT"],
        "notime.csv",
        "header",
        "time column",
    )
    write_csv("short.csv", ["t", "tau1", "tau2"], [[0, 0, 0]])
    fails(["simulate", "mr-3link", "short.csv", "--q0", "0,0,0", "-o", "OUT"], "short.csv", "tau3")
    fails(
        ["simulate", "mr-3link", "tau.csv", "--q0", "0,0", "-o", "OUT"],
        "--q0",
        "expected 3 comma-separated numbers",
    )
    fails(
        ["simulate", "mr-3link", "tau.csv", "--q0", "0,0,0", "--qd0", "a,b,c", "-o", "OUT"], "--qd0"
    )
    fails(
        ["simulate", "mr-3link", "tau.csv", "--q0", "0,0,0", "--dt", "0", "-o", "OUT"],
        "dt must be a positive",
    )


def test_divergence_is_one_line_error(fails, workdir):
    # Viscous friction far too stiff for the step: RK4 blows up, and says so.
    d = {
        "name": "stiff",
        "links": [
            {
                "M": np.eye(4).tolist(),
                "A": [0, 0, 1, 0, 0, 0],
                "mass": 1.0,
                "inertia": [1.0, 1.0, 0.01],
                "viscous": 1e6,
            }
        ],
    }
    Path("stiff.yaml").write_text(yaml.safe_dump(d))
    write_csv("tau.csv", ["t", "tau1"], [[0.0, 1.0], [0.5, 1.0], [1.0, 1.0]])
    fails(
        ["simulate", "stiff.yaml", "tau.csv", "--q0", "0", "--qd0", "1", "-o", "OUT"],
        "tau.csv",
        "diverged",
        "smaller dt",
    )


def test_float_millisecond_stamps_are_refused_unless_the_unit_is_given(workdir, fails):
    """pandas writes ms stamps as floats (0.0, 2.0, ...): simulate refuses them as derive
    does (a median step >= 0.5 over more than 300 rows), and --time-unit ms integrates them
    as the same log in seconds; --time-unit s (or check_unit=False) takes them as given."""
    rng = np.random.default_rng(3)
    K = 320
    tau = rng.normal(0, 1, (K, 3))
    header = ["t", "tau1", "tau2", "tau3"]
    write_csv("ms.csv", header, np.c_[2.0 * np.arange(K), tau])
    write_csv("s.csv", header, np.c_[0.002 * np.arange(K), tau])
    args = ["mr-3link", "--q0", "0.1,0,0"]
    fails(
        ["simulate", args[0], "ms.csv", *args[1:], "-o", "OUT"],
        "ms.csv: column t",
        "looks like milliseconds",
        "--time-unit ms",
        "--time-unit s if they are seconds",
    )
    rnea_cli("simulate", args[0], "ms.csv", *args[1:], "--time-unit", "ms", "-o", "a.csv")
    rnea_cli("simulate", args[0], "s.csv", *args[1:], "-o", "b.csv")
    (ha, a), (hb, b) = read_csv("a.csv"), read_csv("b.csv")
    assert ha == hb
    assert np.array_equal(a[:, 0], 2.0 * np.arange(K))
    assert np.allclose(a[:, 1:], b[:, 1:], rtol=1e-12, atol=1e-12)
    rnea_cli("simulate", args[0], "ms.csv", *args[1:], "--time-unit", "s", "-o", "c.csv")
    # 300 rows are too few to judge float stamps: taken as seconds, as derive does.
    write_csv("short.csv", header, np.c_[2.0 * np.arange(300), tau[:300]])
    rnea_cli("simulate", args[0], "short.csv", *args[1:], "-o", "d.csv")
    import pandas as pd

    frame = pd.DataFrame(np.c_[2.0 * np.arange(K), tau], columns=header)
    model = rnea.load_robot("mr-3link")
    with pytest.raises(rnea.RneaError, match=r"time_unit='ms' \(or check_unit=False"):
        rnea.simulate_table(model, frame, [0.1, 0, 0])
    got = rnea.simulate_table(model, frame, [0.1, 0, 0], time_unit="ms")
    assert np.allclose(got.to_numpy()[:, 1:], b[:, 1:], rtol=1e-12, atol=1e-12)
    assert len(rnea.simulate_table(model, frame, [0.1, 0, 0], check_unit=False)) == K


def test_a_floating_base_refuses_millisecond_stamps_too(workdir, fails):
    from test_floating_cli import floating_robot

    _, robot = floating_robot(workdir, 6, 2)
    write_csv("ms.csv", ["t", "tau1", "tau2"], np.c_[2.0 * np.arange(310), np.zeros((310, 2))])
    fails(
        ["simulate", robot, "ms.csv", "--q0", "0,0", "-o", "OUT"],
        "ms.csv: column t",
        "--time-unit ms",
    )


# ---------------------------------------------------------------------------------------
# Substep counts: bounded, without overflow, interruptible


@pytest.mark.parametrize(("dt", "stamps"), [("1e-300", "0.1"), ("1e-20", "0.1"), ("0.001", "1e9")])
def test_simulate_refuses_step_counts_beyond_the_limit(fails, workdir, monkeypatch, dt, stamps):
    """Refused before any step: the compiled loop is never called."""
    calls = []
    monkeypatch.setattr(derived, "_interruptible", lambda *args: calls.append(args))
    write_csv(workdir / "tau.csv", ["t", "tau1", "tau2", "tau3"], [[0, 0, 0, 0], [stamps, 0, 0, 0]])
    fails(
        ["simulate", "mr-3link", "tau.csv", "--q0", "0,0,0", "--dt", dt, "-o", "OUT"],
        "tau.csv: line 3 (row 2), column t",
        "RK4 substeps",
        "limit of 1e+08",
        "--dt",
    )
    assert calls == []


def test_simulate_library_refuses_too_many_steps(mr3):
    with pytest.raises(RneaError, match="limit of 1e"):
        derived.simulate(mr3, [0.0, 1.0], np.zeros((2, 3)), np.zeros(3), dt=1e-300)


def test_the_step_limit_counts_across_chunks(monkeypatch, workdir, fails):
    monkeypatch.setattr(derived, "MAX_SIMULATE_STEPS", 50)
    from rnea.io import reader

    monkeypatch.setattr(reader, "CHUNK_BYTES", 64)  # many chunks of a few rows
    rows = [[0.01 * k, 0, 0, 0] for k in range(80)]
    write_csv(workdir / "tau.csv", ["t", "tau1", "tau2", "tau3"], rows)
    fails(
        ["simulate", "mr-3link", "tau.csv", "--q0", "0,0,0", "--dt", "0.01", "-o", "OUT"],
        "tau.csv: line 53 (row 52), column t",
        "limit",
    )


def test_simulate_in_pieces_gives_the_same_bits(monkeypatch, mr3):
    rng = np.random.default_rng(3)
    t = np.cumsum(rng.uniform(0.001, 0.02, 60))
    tau = rng.normal(size=(60, 3))
    whole = derived.simulate(mr3, t, tau, np.zeros(3), dt=1e-3, compiled=True)
    monkeypatch.setattr(derived, "CALL_STEPS", 5)
    pieces = derived.simulate(mr3, t, tau, np.zeros(3), dt=1e-3, compiled=True)
    for a, b in ((whole.q, pieces.q), (whole.qd, pieces.qd), (whole.qdd, pieces.qdd)):
        assert np.array_equal(a, b)


def test_simulate_compiled_call_is_interruptible(monkeypatch):
    """The compiled loop runs in a worker the main thread waits on: an exception (Ctrl-C)
    reaches the caller, and a worker's error is re-raised."""
    calls = []

    def work(x):
        calls.append(x)
        return x + 1

    assert derived._interruptible(work, 1) == 2
    assert calls == [1]

    def boom():
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        derived._interruptible(boom)


def test_substeps_do_not_overflow():
    counts = derived.interval_substeps(np.array([0.0, 1.0, 2.0]), 1e-300)
    assert np.all(counts >= 1e299)
