"""--base-velocity mujoco (a free joint's qvel and qacc: the base origin's velocity in the
world, the angular velocity in the body) on every command that reads a floating base's
velocities: the same output as the body twist it stands for (v_s = R v_b,
a_s = R (dv_b + w_b x v_b)), and an error for a fixed base."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import invoke, read_csv, write_csv

import rnea
from rnea.io.columns import BASE_GROUPS
from rnea.io.loads import quaternion_matrix

sys.path.insert(0, str(Path(__file__).parent))
from floating_models import floating_tree_dict, random_base, random_pose
from tree_models import random_tree


def tables(workdir, n=3, N=12, seed=4):
    """(robot path, body-convention CSV, MuJoCo-convention CSV): the same motion."""
    d = floating_tree_dict(random_tree(seed, n), random_base(seed))
    (workdir / "robot.yaml").write_text(yaml.safe_dump(d))
    rng = np.random.default_rng(seed)
    pose = random_pose(rng, N)
    twist, dtwist = rng.normal(0, 1, (N, 6)), rng.normal(0, 2, (N, 6))
    R = quaternion_matrix(pose[:, 3:])
    w, v = twist[:, :3], twist[:, 3:]
    v_s = np.einsum("nij,nj->ni", R, v)
    a_s = np.einsum("nij,nj->ni", R, dtwist[:, 3:] + np.cross(w, v))
    mj_twist = np.concatenate([w, v_s], axis=1)
    mj_dtwist = np.concatenate([dtwist[:, :3], a_s], axis=1)
    q, qd, qdd, tau = (rng.uniform(-1.5, 1.5, (N, n)) for _ in range(4))
    for name, tw, dtw in (("body.csv", twist, dtwist), ("mujoco.csv", mj_twist, mj_dtwist)):
        cols = {"t": np.arange(N) * 0.01}
        for g, a in (("q", q), ("qd", qd), ("qdd", qdd), ("tau", tau)):
            cols.update({f"{g}{i + 1}": a[:, i] for i in range(n)})
        for g, a in zip(BASE_GROUPS, (pose, tw, dtw)):
            cols.update({c: a[:, k] for k, c in enumerate(BASE_GROUPS[g])})
        write_csv(workdir / name, list(cols), np.column_stack(list(cols.values())))
    return "robot.yaml"


@pytest.mark.parametrize("command", ["torques", "bias", "forward", "derivatives", "regressor"])
def test_mujoco_velocities_give_the_body_twists_output(workdir, command):
    robot = tables(workdir)
    body = invoke([command, robot, "body.csv", "-o", "a.csv"])
    assert body.exit_code == 0, body.output
    mujoco = invoke([command, robot, "mujoco.csv", "-o", "b.csv", "--base-velocity", "mujoco"])
    assert mujoco.exit_code == 0, mujoco.output
    ha, a = read_csv("a.csv")
    hb, b = read_csv("b.csv")
    assert ha == hb
    np.testing.assert_allclose(b, a, rtol=1e-10, atol=1e-10)
    # Read as body twists, the MuJoCo columns give other numbers: the flag matters.
    plain = invoke([command, robot, "mujoco.csv", "-o", "c.csv"])
    assert plain.exit_code == 0
    assert not np.allclose(read_csv("c.csv")[1], a, rtol=1e-6, atol=1e-6)


@pytest.mark.parametrize("command", ["gravity", "mass-matrix"])
def test_commands_that_read_no_base_velocity_take_the_flag(workdir, command):
    # they read the base's pose alone: the convention of its velocities changes nothing
    robot = tables(workdir)
    body = invoke([command, robot, "body.csv", "-o", "a.csv"])
    assert body.exit_code == 0, body.output
    mujoco = invoke([command, robot, "mujoco.csv", "-o", "b.csv", "--base-velocity", "mujoco"])
    assert mujoco.exit_code == 0, mujoco.output
    assert Path("a.csv").read_bytes() == Path("b.csv").read_bytes()


@pytest.mark.parametrize("command", ["bias", "gravity", "derivatives"])
def test_mujoco_velocities_on_a_fixed_base_are_an_error(fails, workdir, command):
    (workdir / "x.csv").write_text("q1,q2,q3,qd1,qd2,qd3,qdd1,qdd2,qdd3\n" + "0," * 8 + "0\n")
    fails(
        [command, "mr-3link", "x.csv", "--base-velocity", "mujoco", "-o", "OUT"],
        "--base-velocity is for a floating base",
    )


def test_the_table_options_check_the_name():
    from rnea.jobs.table import TableOptions

    with pytest.raises(rnea.RneaError, match="`base_velocity`: expected one of body, mujoco"):
        TableOptions(base_velocity="world")
