"""Floating bases through the command line: ``rnea torques`` with
the base columns against :func:`rnea.inverse_dynamics` (columns in any order, loads on the
base and on links, the dump tables), the residual line, and the one-line errors."""

from __future__ import annotations

import re
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

import rnea
from rnea.io.columns import BASE_GROUPS, BASE_OUTPUT
from rnea.model import lie

sys.path.insert(0, str(Path(__file__).parent))
from conftest import assert_one_line_error, invoke, read_csv, write_csv
from floating_models import floating_tree_dict, random_base, random_pose
from tree_models import random_tree

BASE_COLUMNS = [c for g in BASE_GROUPS.values() for c in g]


def rel(a, b) -> float:
    return float(np.abs(np.asarray(a) - b).max() / max(1e-300, np.abs(b).max()))


def floating_robot(tmp_path, seed, n):
    """(model, path of its YAML): a random tree on a floating base named trunk."""
    d = floating_tree_dict(random_tree(seed, n), random_base(seed))
    path = tmp_path / f"floating{seed}.yaml"
    path.write_text(yaml.safe_dump(d))
    return rnea.load_robot(str(path)), path


def motion(n, N, seed):
    rng = np.random.default_rng(seed)
    base = rnea.BaseState(random_pose(rng, N), rng.normal(0, 1, (N, 6)), rng.normal(0, 2, (N, 6)))
    q, qd, qdd = (rng.uniform(-1.5, 1.5, (N, n)) for _ in range(3))
    return base, q, qd, qdd


def table(path, base, q, qd, qdd, extra=None, seed=0, drop=()):
    """The trajectory as CSV with its columns shuffled (names, not order, must matter)."""
    n = q.shape[1]
    N = q.shape[0]
    cols = {"t": np.arange(N) * 0.01}
    for g, a in (("q", q), ("qd", qd), ("qdd", qdd)):
        cols.update({f"{g}{i + 1}": a[:, i] for i in range(n)})
    for g, a in zip(BASE_GROUPS, (base.pose, base.twist, base.dtwist)):
        cols.update({c: a[:, k] for k, c in enumerate(BASE_GROUPS[g])})
    cols.update(extra or {})
    names = [c for c in cols if c not in drop]
    order = list(np.random.default_rng(seed).permutation(len(names)))
    names = [names[k] for k in order]
    write_csv(path, names, np.column_stack([cols[c] for c in names]))
    return path


def world_poses(model, ne):
    """T_{s,k} (N, n + 1, 4, 4) of the base (k = 0) and each link (k = i + 1), composed from
    the dumps T_{i,lambda(i)} (independently of the loads module)."""
    N, L = ne.T.shape[:2]
    out = np.empty((N, L, 4, 4))
    for r in range(N):
        out[r, 0] = lie.inv_se3(ne.T[r, 0])
        for i in range(model.n):
            out[r, i + 1] = out[r, model.parent[i] + 1] @ lie.inv_se3(ne.T[r, i + 1])
    return out


@pytest.mark.parametrize(("seed", "n"), [(1, 4), (2, 9)])
def test_torques_floating_equals_the_library_with_loads(tmp_path, seed, n):
    """Output (base_mx..base_fz, tau) equals rnea.inverse_dynamics(..., base=, fext=) to
    1e-12: a load on the base by its name (at its origin), one on a link at a point, one
    on a link at its origin; the dump tables hold the base as link 0."""
    model, robot = floating_robot(tmp_path, seed, n)
    N = 7
    base, q, qd, qdd = motion(n, N, seed)
    rng = np.random.default_rng(seed + 50)
    f0, f1, m1, p1, f2 = (rng.normal(0, 10, (N, 3)) for _ in range(5))
    last = model.link_names[-1]
    extra = {
        **{f"g_f{c}": f0[:, k] for k, c in enumerate("xyz")},
        **{f"h_f{c}": f1[:, k] for k, c in enumerate("xyz")},
        **{f"h_m{c}": m1[:, k] for k, c in enumerate("xyz")},
        **{f"h_p{c}": p1[:, k] for k, c in enumerate("xyz")},
        **{f"k_f{c}": f2[:, k] for k, c in enumerate("xyz")},
    }
    traj = table(tmp_path / "in.csv", base, q, qd, qdd, extra, seed)
    ne = rnea.newton_euler(model, q, qd, qdd, base=base)
    Ts = world_poses(model, ne)
    fext = np.zeros((N, n + 1, 6))
    fext[:, 0] = np.c_[np.cross(base.pose[:, :3], f0), f0]
    fext[:, 1] = np.c_[m1 + np.cross(p1, f1), f1]
    fext[:, n] += np.c_[np.cross(Ts[:, n, :3, 3], f2), f2]
    expected = rnea.inverse_dynamics(model, q, qd, qdd, base=base, fext=fext)
    dump = tmp_path / "dump"
    result = invoke(
        [
            "torques",
            robot,
            traj,
            "-o",
            tmp_path / "out.csv",
            "--dump-dir",
            dump,
            "--load",
            "g=trunk",
            "--load",
            f"h={model.link_names[0]}",
            "--load",
            f"k={last}",
        ]
    )
    assert result.exit_code == 0, result.output
    header, out = read_csv(tmp_path / "out.csv")
    assert header == ["t", *BASE_OUTPUT] + [f"tau{i}" for i in range(1, n + 1)]
    assert rel(out[:, 1:], expected) < 1e-12
    assert re.search(
        r"^rnea: residual: RMS force .*% of the weight, RMS moment .*% of "
        rf"weight·m .*\({N} rows\)$",
        result.stderr,
        re.M,
    ), result.stderr
    h, F = read_csv(dump / "wrenches.csv")
    assert h[1:7] == [f"F0_{c}" for c in ("mx", "my", "mz", "fx", "fy", "fz")]
    assert rel(F[:, 1:7], expected[:, :6]) < 1e-12
    h, _T = read_csv(dump / "transforms.csv")
    assert len(h) == 1 + 12 * (n + 1)
    h, J = read_csv(dump / "joint_torques.csv")
    assert rel(J[:, 1 : n + 1], expected[:, 6:]) < 1e-12  # no joint terms: tau_rb is tau
    # Without --dump-dir the same numbers.
    result = invoke(
        [
            "torques",
            robot,
            traj,
            "-o",
            tmp_path / "out2.csv",
            "--load",
            "g=trunk",
            "--load",
            f"h={model.link_names[0]}",
            "--load",
            f"k={last}",
        ]
    )
    assert result.exit_code == 0, result.output
    assert rel(read_csv(tmp_path / "out2.csv")[1][:, 1:], expected) < 1e-12


def test_a_motion_with_its_exact_contact_loads_leaves_no_residual(tmp_path):
    """The residual of a free motion, put back as a contact load on a foot (a force at a
    point plus a moment, in {s}), leaves ~0 through the CLI, and the residual line says so."""
    seed, n = 5, 6
    model, robot = floating_robot(tmp_path, seed, n)
    N = 9
    base, q, qd, qdd = motion(n, N, seed)
    out = rnea.inverse_dynamics(model, q, qd, qdd, base=base)
    ne = rnea.newton_euler(model, q, qd, qdd, base=base)
    # The residual F_b in {b} is Ad_{T_{b,s}}^T F_b in {s}, about the world origin; given
    # as a force at the point p with the moment m - p x f.
    w = np.stack([lie.adjoint(ne.T[r, 0]).T @ out[r, :6] for r in range(N)])
    p = np.random.default_rng(1).normal(0, 0.5, (N, 3))
    m = w[:, :3] - np.cross(p, w[:, 3:])
    extra = {
        **{f"c_f{c}": w[:, 3 + k] for k, c in enumerate("xyz")},
        **{f"c_m{c}": m[:, k] for k, c in enumerate("xyz")},
        **{f"c_p{c}": p[:, k] for k, c in enumerate("xyz")},
    }
    traj = table(tmp_path / "in.csv", base, q, qd, qdd, extra)
    result = invoke(
        ["torques", robot, traj, "-o", tmp_path / "out.csv", "--load", f"c={model.link_names[-1]}"]
    )
    assert result.exit_code == 0, result.output
    weight = model.total_mass() * np.linalg.norm(model.gravity)
    res = read_csv(tmp_path / "out.csv")[1][:, 1:7]
    assert np.abs(res).max() < 1e-9 * weight
    assert np.abs(out[:, :6]).max() > 0.1 * weight  # the test can fail
    force, moment = (
        float(x)
        for x in re.search(
            r"RMS force (\S+)% of the weight, RMS moment (\S+)% of weight·m", result.stderr
        ).groups()
    )
    assert force < 1e-7
    assert moment < 1e-7
    # Without the load: the residual line reports its RMS.
    result = invoke(["torques", robot, traj, "-o", tmp_path / "free.csv"])
    force = float(re.search(r"RMS force (\S+)%", result.stderr).group(1))
    rms = np.sqrt((out[:, 3:6] ** 2).sum(axis=1).mean())
    assert force == pytest.approx(100 * rms / weight, rel=1e-2)


def test_missing_base_columns_are_named_in_one_error(tmp_path):
    _model, robot = floating_robot(tmp_path, 1, 3)
    base, q, qd, qdd = motion(3, 4, 1)
    traj = table(tmp_path / "in.csv", base, q, qd, qdd, drop=("base_qw", "base_dvz"))
    assert_one_line_error(
        invoke(["torques", robot, traj]), "in.csv", "header", "base_qw", "base_dvz"
    )


def test_an_unnormalised_quaternion_is_an_error_naming_its_line(tmp_path):
    _model, robot = floating_robot(tmp_path, 1, 3)
    base, q, qd, qdd = motion(3, 6, 1)
    pose = base.pose.copy()
    pose[3, 3:] *= 1.00001
    traj = table(tmp_path / "in.csv", rnea.BaseState(pose, base.twist, base.dtwist), q, qd, qdd)
    assert_one_line_error(
        invoke(["torques", robot, traj, "-o", tmp_path / "o.csv"]),
        "in.csv",
        "line 5 (row 4)",
        "quaternion",
        "norm",
    )
    assert not (tmp_path / "o.csv").exists()


@pytest.mark.parametrize("args", [["explain", "--symbolic"]])
def test_commands_without_a_floating_base_say_so(tmp_path, args):
    """No command answers for a fixed base when given a floating one."""
    _model, robot = floating_robot(tmp_path, 1, 3)
    assert_one_line_error(invoke([args[0], robot, *args[1:]]), "floating base", f"rnea {args[0]}")


def test_check_names_the_floating_base(tmp_path):
    _model, robot = floating_robot(tmp_path, 1, 3)
    result = invoke(["check", robot])
    assert result.exit_code == 0
    assert "base: floating, link trunk, mass" in result.stdout


@pytest.mark.parametrize(
    "robot",
    [
        ("solo_description", "robots", "solo12.urdf"),
        ("anymal_b_simple_description", "robots", "anymal.urdf"),
    ],
)
def test_urdf_floating_through_the_cli_equals_pinocchio_free_flyer(tmp_path, robot):
    """``--floating`` on a legged URDF, imported and given directly: base residual and joint
    torques equal Pinocchio's rnea on buildModelFromUrdf(path, JointModelFreeFlyer()) to
    1e-9 (its v = (v_b, w_b) local, tau[:6] = (f, m): halves swapped); --load on the base
    by the root link's name too."""
    pin = pytest.importorskip("pinocchio")
    from floating_models import find_urdf, from_pin_tau, to_pin_q, to_pin_v

    path = find_urdf(*robot)
    if path is None:
        pytest.skip("example-robot-data not installed")
    yaml_path = tmp_path / "robot.yaml"
    result = invoke(["import-urdf", path, "--floating", "-o", yaml_path])
    assert result.exit_code == 0, result.output
    model = rnea.load_robot(str(yaml_path))
    assert model.floating
    assert model.base_name == rnea.load_robot(str(path), floating=True).base_name
    pm = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
    pd = pm.createData()
    n, N = model.n, 6
    assert pm.nv == n + 6
    base, q, qd, qdd = motion(n, N, 11)
    rng = np.random.default_rng(12)
    f0 = rng.normal(0, 20, (N, 3))
    traj = table(
        tmp_path / "in.csv", base, q, qd, qdd, {f"g_f{c}": f0[:, k] for k, c in enumerate("xyz")}
    )
    expected = np.empty((N, n + 6))
    for r in range(N):
        qp = to_pin_q(base.pose[r], q[r])
        pin.forwardKinematics(pm, pd, qp)
        fe = [pin.Force.Zero() for _ in range(pm.njoints)]
        # At the base origin, in {s}: in the free-flyer's local frame, R^T f.
        R = pd.oMi[1].rotation
        fe[1] = pin.Force(R.T @ f0[r], np.zeros(3))
        expected[r] = from_pin_tau(
            pin.rnea(
                pm, pd, qp, to_pin_v(base.twist[r], qd[r]), to_pin_v(base.dtwist[r], qdd[r]), fe
            )
        )
    for spec in ([yaml_path], [path, "--floating"]):
        out_path = tmp_path / "out.csv"
        result = invoke(["torques", *spec, traj, "-o", out_path, "--load", f"g={model.base_name}"])
        assert result.exit_code == 0, result.output
        out = read_csv(out_path)[1][:, 1:]
        assert rel(out, expected) < 1e-9, rel(out, expected)


def test_floating_is_only_for_a_urdf_and_its_root(tmp_path):
    _model, robot = floating_robot(tmp_path, 1, 3)
    assert_one_line_error(
        invoke(["check", robot, "--floating"]), "--floating", "--floating only applies to a URDF"
    )
    from floating_models import find_urdf

    path = find_urdf("solo_description", "robots", "solo12.urdf")
    if path is None:
        pytest.skip("example-robot-data not installed")
    assert_one_line_error(
        invoke(["import-urdf", path, "--floating", "--base", "FL_SHOULDER"]),
        "--floating",
        "root link",
    )


def test_base_velocity_mujoco_equals_mj_inverse_on_ant(tmp_path):
    """--base-velocity mujoco: the base columns as the ant's free-joint qvel, qacc (linear in
    the world, angular in the body) give MuJoCo's mj_inverse (constraints, springs, damping,
    armature and fluid off), its free-joint force (world) and torque (body) moved to {b}."""
    from floating_models import from_mujoco, rigid_ant

    from rnea.model.yaml_writer import to_yaml

    mujoco, mm = rigid_ant()
    md = mujoco.MjData(mm)
    model = from_mujoco(mm)
    robot = tmp_path / "ant.yaml"
    robot.write_text(to_yaml(model.to_dict()))
    n, N = model.n, 8
    rng = np.random.default_rng(21)
    pose = random_pose(rng, N)
    q, qd, qdd = (rng.uniform(-1, 1, (N, n)) for _ in range(3))
    qvel, qacc = rng.normal(0, 1, (N, 6)), rng.normal(0, 2, (N, 6))
    # Our columns (w, v): MuJoCo's qvel is (v_world, w_body).
    cols = rnea.BaseState(pose, np.c_[qvel[:, 3:], qvel[:, :3]], np.c_[qacc[:, 3:], qacc[:, :3]])
    traj = table(tmp_path / "in.csv", cols, q, qd, qdd)
    result = invoke(
        ["torques", robot, traj, "-o", tmp_path / "out.csv", "--base-velocity", "mujoco"]
    )
    assert result.exit_code == 0, result.output
    out = read_csv(tmp_path / "out.csv")[1][:, 1:]
    ref = np.empty((N, n + 6))
    for r in range(N):
        md.qpos[:] = np.r_[pose[r], q[r]]
        md.qvel[:] = np.r_[qvel[r], qd[r]]
        md.qacc[:] = np.r_[qacc[r], qdd[r]]
        mujoco.mj_inverse(mm, md)
        f = md.qfrc_inverse
        R = np.empty(9)
        mujoco.mju_quat2Mat(R, pose[r, 3:])
        ref[r] = np.r_[f[3:6], R.reshape(3, 3).T @ f[:3], f[6:]]
    assert rel(out, ref) < 1e-9, rel(out, ref)
    # Read as a body twist instead, the same columns give other numbers (the test can fail).
    invoke(["torques", robot, traj, "-o", tmp_path / "body.csv"])
    assert rel(read_csv(tmp_path / "body.csv")[1][:, 1:], ref) > 1e-3


def test_mass_matrix_gravity_bias_forward_with_a_floating_base(tmp_path):
    """mass-matrix ((n+6)^2, base first), gravity and bias (base_m*, base_f*, then the
    joints) and forward (base_dw*, base_dv*, qdd; with and without base_m*/base_f* columns)
    equal the library's functions, to 1e-12."""
    from rnea.kernel import terms

    n, N = 4, 5
    model, robot = floating_robot(tmp_path, 3, n)
    base, q, qd, qdd = motion(n, N, 3)
    rng = np.random.default_rng(4)
    tau, wrench = rng.normal(0, 5, (N, n)), rng.normal(0, 5, (N, 6))
    extra = {
        **{f"tau{i + 1}": tau[:, i] for i in range(n)},
        **{c: wrench[:, k] for k, c in enumerate(BASE_OUTPUT)},
    }
    traj = table(tmp_path / "in.csv", base, q, qd, qdd, extra)
    plain = table(tmp_path / "plain.csv", base, q, qd, qdd, extra, drop=BASE_OUTPUT)

    def run(*args):
        out = tmp_path / "out.csv"
        result = invoke([*args[:1], robot, *args[1:], "-o", out])
        assert result.exit_code == 0, result.output
        return read_csv(out)

    h, M = run("mass-matrix", traj)
    assert h[1] == "M1_1"
    assert h[-1] == f"M{n + 6}_{n + 6}"
    assert len(h) == 1 + (n + 6) ** 2
    assert rel(M[:, 1:], terms.mass_matrix(model, q).reshape(N, -1)) < 1e-12
    h, g = run("gravity", traj)
    assert h[1:] == [*BASE_OUTPUT] + [f"g{i}" for i in range(1, n + 1)]
    assert rel(g[:, 1:], terms.gravity_torques(model, q, base=base)) < 1e-12
    h, c = run("bias", traj)
    assert h[1:] == [*BASE_OUTPUT] + [f"c{i}" for i in range(1, n + 1)]
    assert rel(c[:, 1:], terms.bias_torques(model, q, qd, base=base)) < 1e-12
    h, a = run("forward", traj)
    assert h[1:7] == list(BASE_GROUPS["base_dtwist"])
    assert h[7:] == [f"qdd{i}" for i in range(1, n + 1)]
    full = np.c_[wrench, tau]
    assert rel(a[:, 1:], rnea.forward_dynamics(model, q, qd, full, base=base)) < 1e-12
    # Forward of inverse: the motion back.
    assert (
        rel(
            rnea.inverse_dynamics(
                model, q, qd, a[:, 7:], base=rnea.BaseState(base.pose, base.twist, a[:, 1:7])
            ),
            full,
        )
        < 1e-9
    )
    h, a0 = run("forward", plain)
    assert rel(a0[:, 1:], rnea.forward_dynamics(model, q, qd, tau, base=base)) < 1e-12
    assert rel(a0[:, 1:], a[:, 1:]) > 1e-6  # the wrench columns were read


def test_simulate_a_floating_base_and_read_it_back(tmp_path):
    """simulate with --base0/--base-twist0 equals rnea.simulate(..., base=), and its output,
    read by rnea torques, gives back the torques and a zero residual (a free body)."""
    n = 3
    model, robot = floating_robot(tmp_path, 6, n)
    rng = np.random.default_rng(7)
    K = 12
    t = np.arange(K) * 0.01
    tau = rng.normal(0, 2, (K, n))
    traj = tmp_path / "tau.csv"
    write_csv(traj, ["t"] + [f"tau{i}" for i in range(1, n + 1)], np.c_[t, tau])
    pose0 = random_pose(rng, 1)[0]
    tw0 = rng.normal(0, 0.5, 6)
    out = tmp_path / "sim.csv"
    result = invoke(
        [
            "simulate",
            robot,
            traj,
            "--q0",
            "0.1,0.2,-0.3",
            "--base0",
            ",".join(repr(float(x)) for x in pose0),
            "--base-twist0",
            ",".join(repr(float(x)) for x in tw0),
            "-o",
            out,
        ]
    )
    assert result.exit_code == 0, result.output
    h, sim = read_csv(out)
    assert h[:8] == ["t", *BASE_GROUPS["base_pose"]]
    ref = rnea.simulate(model, t, tau, [0.1, 0.2, -0.3], base=rnea.BaseState(pose0, tw0))
    assert rel(sim[:, 1:8], ref.pose) < 1e-12
    assert rel(sim[:, 8:14], ref.twist) < 1e-12
    assert rel(sim[:, 14 : 14 + n], ref.q) < 1e-12
    back = tmp_path / "back.csv"
    result = invoke(["torques", robot, out, "-o", back])
    assert result.exit_code == 0, result.output
    b = read_csv(back)[1]
    weight = model.total_mass() * np.linalg.norm(model.gravity)
    assert np.abs(b[:, 1:7]).max() < 1e-9 * weight
    assert rel(b[:, 7:], tau) < 1e-9
    assert_one_line_error(
        invoke(["simulate", robot, traj, "--q0", "0,0,0", "--base0", "1,2"]),
        "--base0",
        "7 pose numbers",
    )


def test_tip_forces_with_a_floating_base_is_j_transpose_f_tip(tmp_path):
    """tip-forces on a floating base: base_mx..base_fz then tau1..taun, the nv rows of
    J^T F_tip, J the body Jacobian of {n+1} over (V_b, qd). The reference is virtual work:
    F_tip . (J e_k) for each unit velocity e_k, the tip twist J e_k from the forward pass's
    twists alone (newton_euler at that velocity, carried to {n+1}). With a load on the base,
    minus its share (the load in {s} needs the pose columns)."""
    model, robot = floating_robot(tmp_path, 3, 6)
    N = 4
    base, q, qd, qdd = motion(6, N, 3)
    rng = np.random.default_rng(8)
    f = rng.normal(0, 5, (N, 6))
    extra = {f"ftip_{c}": f[:, k] for k, c in enumerate(("mx", "my", "mz", "fx", "fy", "fz"))}
    traj = table(tmp_path / "in.csv", base, q, qd, qdd, extra, 3)
    out = tmp_path / "o.csv"
    r = invoke(["tip-forces", robot, traj, "-o", out])
    assert r.exit_code == 0, r.output
    header, got = read_csv(out)
    assert header == ["t", *BASE_OUTPUT, *[f"tau{i}" for i in range(1, 7)]]
    Ad_tip = lie.adjoint(np.asarray(model.T_tip_n))
    nv = model.nv
    for r_ in range(N):
        J = np.empty((6, nv))
        for k in range(nv):
            e = np.zeros(nv)
            e[k] = 1.0
            ne = rnea.newton_euler(
                model,
                q[r_],
                e[6:],
                np.zeros(6),
                base=rnea.BaseState(base.pose[r_], e[:6]),
                gravity=False,
            )
            J[:, k] = Ad_tip @ ne.V[model.tip_link + 1]
        assert rel(got[r_, 1:], J.T @ f[r_]) < 1e-12
    # A load on the base (its force columns; the pose places it).
    g = rng.normal(0, 5, (N, 3))
    traj = table(
        tmp_path / "in2.csv",
        base,
        q,
        qd,
        qdd,
        {**extra, **{f"g_f{c}": g[:, k] for k, c in enumerate("xyz")}},
        3,
    )
    r = invoke(["tip-forces", robot, traj, "-o", out, "--load", "g=trunk"])
    assert r.exit_code == 0, r.output
    with_load = read_csv(out)[1]
    R = lie.quaternion_matrices(base.pose[:, 3:])
    f_b = np.einsum("nji,nj->ni", R, g)  # the load's force in {b}, at {b}'s origin
    assert (
        rel(with_load[:, 1:] - got[:, 1:], np.c_[np.zeros((N, 3)), -f_b, np.zeros((N, 6))]) < 1e-10
    )


def test_a_batch_prints_each_files_residual_and_takes_base_velocity_mujoco(tmp_path):
    """torques --out-dir on floating-base tables: each file's output equals its own run
    (with --base-velocity mujoco too), and stderr has one residual line per file, named,
    equal to the single run's figures; a file cut in parts gives the same line."""
    from rnea.jobs import plan, pool

    _model, robot = floating_robot(tmp_path, 2, 4)
    ins = tmp_path / "in"
    ins.mkdir()
    for k in range(3):
        base, q, qd, qdd = motion(4, 6 + 10 * k, 30 + k)
        table(ins / f"f{k}.csv", base, q, qd, qdd, seed=k)
    for extra in ([], ["--base-velocity", "mujoco"]):
        out = tmp_path / f"out{len(extra)}"
        r = invoke(["torques", robot, ins, "--out-dir", out, *extra])
        assert r.exit_code == 0, r.output
        lines = [x for x in r.stderr.splitlines() if x.startswith("rnea: residual:")]
        assert len(lines) == 3
        for k in range(3):
            one = invoke(["torques", robot, ins / f"f{k}.csv", "-o", tmp_path / "one.csv", *extra])
            assert one.exit_code == 0, one.output
            assert (
                read_csv(out / f"f{k}.csv")[1].tolist()
                == read_csv(tmp_path / "one.csv")[1].tolist()
            )
            single = one.stderr.strip().replace("rnea: residual: ", "")
            assert lines[k].startswith("rnea: residual: "), (lines[k], single)
            assert lines[k].endswith(f"f{k}.csv: {single}"), (lines[k], single)
    # mujoco and body readings differ (the option reaches the workers).
    assert (
        read_csv(tmp_path / "out0" / "f2.csv")[1].tolist()
        != read_csv(tmp_path / "out2" / "f2.csv")[1].tolist()
    )
    # Cut into parts: the same figures.
    whole = pool.run(plan.Robot.load(str(robot)), [str(ins / "f2.csv")], str(tmp_path / "w"))
    parts = pool.run(
        plan.Robot.load(str(robot)), [str(ins / "f2.csv")], str(tmp_path / "p"), split_bytes=400
    )
    a, b = whole.results[0].residual, parts.results[0].residual
    assert a["rows"] == b["rows"] == 26
    assert abs(a["rms_force"] - b["rms_force"]) < 1e-12 * a["rms_force"]
    assert abs(a["rms_moment"] - b["rms_moment"]) < 1e-12 * a["rms_moment"]


@pytest.mark.parametrize("at_point", [True, False])
def test_simulate_a_floating_base_with_loads_gives_back_its_torques(tmp_path, at_point):
    """simulate --load on a floating base (a load on the base, one on a link, at point
    columns or at the links' origins), then torques with the same loads on the simulated
    motion: the joint torques come back and the residual is zero (each stamp's
    acceleration is under that stamp's loads). With point columns the motion is
    rnea.simulate's with the same fext."""
    n = 3
    model, robot = floating_robot(tmp_path, 6, n)
    rng = np.random.default_rng(17)
    K = 10
    t = np.arange(K) * 0.01
    tau = rng.normal(0, 2, (K, n))
    g, h, hp = rng.normal(0, 20, (K, 3)), rng.normal(0, 10, (K, 3)), rng.normal(0, 0.5, (K, 3))
    cols = {
        "t": t,
        **{f"tau{i + 1}": tau[:, i] for i in range(n)},
        **{f"g_f{c}": g[:, k] for k, c in enumerate("xyz")},
        **{f"h_f{c}": h[:, k] for k, c in enumerate("xyz")},
    }
    if at_point:  # g at {s}'s origin, h at a point: the state moves neither
        cols.update({f"h_p{c}": hp[:, k] for k, c in enumerate("xyz")})
        cols.update({f"g_p{c}": np.zeros(K) for c in "xyz"})
    traj = write_csv(tmp_path / "tau.csv", list(cols), np.column_stack(list(cols.values())))
    pose0 = random_pose(rng, 1)[0]
    tw0 = rng.normal(0, 0.5, 6)
    loads = ["--load", "g=trunk", "--load", f"h={model.link_names[1]}"]
    out = tmp_path / "sim.csv"
    r = invoke(
        [
            "simulate",
            robot,
            traj,
            "--q0",
            "0.1,0.2,-0.3",
            "--base0",
            ",".join(repr(float(x)) for x in pose0),
            "--base-twist0",
            ",".join(repr(float(x)) for x in tw0),
            "-o",
            out,
            *loads,
        ]
    )
    assert r.exit_code == 0, r.output
    hs, sim = read_csv(out)
    free = rnea.simulate(model, t, tau, [0.1, 0.2, -0.3], base=rnea.BaseState(pose0, tw0))
    assert rel(sim[:, 14 : 14 + n], free.q) > 1e-6  # the loads move it
    if at_point:
        fe = np.zeros((K, n + 1, 6))
        fe[:, 0] = np.c_[np.zeros((K, 3)), g]
        fe[:, 2] = np.c_[np.cross(hp, h), h]
        ref = rnea.simulate(
            model, t, tau, [0.1, 0.2, -0.3], base=rnea.BaseState(pose0, tw0), fext=fe
        )
        assert rel(sim[:, 14 : 14 + n], ref.q) < 1e-12
    both = {
        **{c: sim[:, k] for k, c in enumerate(hs)},
        **{c: v for c, v in cols.items() if c[0] in "gh"},
    }
    back_in = write_csv(tmp_path / "both.csv", list(both), np.column_stack(list(both.values())))
    r = invoke(["torques", robot, back_in, "-o", tmp_path / "back.csv", *loads])
    assert r.exit_code == 0, r.output
    b = read_csv(tmp_path / "back.csv")[1]
    weight = model.total_mass() * np.linalg.norm(model.gravity)
    assert np.abs(b[:, 1:7]).max() < 1e-9 * weight
    assert rel(b[:, 7:], tau) < 1e-9
