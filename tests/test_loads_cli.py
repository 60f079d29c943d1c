"""External loads on the command line (``--load NAME=LINK``) and tree robots
through every command: loads from table columns against Pinocchio's ``rnea(..., fext)``,
the commands against the library, the one-line errors, batches on a URDF tree."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

import rnea

sys.path.insert(0, str(Path(__file__).parent))
from conftest import assert_one_line_error, invoke, read_csv, write_csv
from test_urdf_trees import ROBOTS, Pinocchio, random_tree_urdf

pin = pytest.importorskip("pinocchio")

ALLEGRO = ROBOTS / "allegro_hand_description/urdf/allegro_right_hand.urdf"


def rel(a, b) -> float:
    return float(np.abs(np.asarray(a) - b).max() / max(1e-300, np.abs(b).max()))


def tree_urdf(tmp_path, seed=3):
    path = tmp_path / f"tree{seed}.urdf"
    path.write_text(random_tree_urdf(seed, links=12))
    return path


def load_table(model, path, N, seed, loads):
    """t, q, qd, qdd and the columns of ``loads`` [(name, link, moment?, point?)]."""
    rng = np.random.default_rng(seed)
    n = model.n
    q, qd, qdd = (rng.uniform(-1.5, 1.5, (N, n)) for _ in range(3))
    header = (
        ["t"]
        + [f"q{i}" for i in range(1, n + 1)]
        + [f"qd{i}" for i in range(1, n + 1)]
        + [f"qdd{i}" for i in range(1, n + 1)]
    )
    cols = [np.arange(N) * 0.01, q, qd, qdd]
    values = {}
    for name, _, moment, point in loads:
        for part, present in (("f", True), ("m", moment), ("p", point)):
            if present:
                v = rng.normal(size=(N, 3)) * (0.2 if part == "p" else 5.0)
                values[(name, part)] = v
                header += [f"{name}_{part}{c}" for c in "xyz"]
                cols.append(v)
    write_csv(path, header, np.column_stack(cols))
    return q, qd, qdd, values


def pinocchio_fext(P, model, q, loads, values):
    """Each load as Pinocchio's local Force on its joint: w = (f, p x f + m) about the world
    origin, moved into the joint frame by oMi.actInv; p defaults to the body's COM in {0}."""
    pm, data = P.model, P.data
    out = []
    for r in range(q.shape[0]):
        pin.forwardKinematics(pm, data, P.q(q[r]))
        fext = [pin.Force.Zero() for _ in range(pm.njoints)]
        for name, link, moment, point in loads:
            j = pm.getJointId(model.joint_names[model.link_names.index(link)])
            f = values[(name, "f")][r]
            # Without a point, the origin of rnea's {i}: the body's centre of mass.
            p = values[(name, "p")][r] if point else data.oMi[j].act(pm.inertias[j].lever)
            m = np.cross(p, f) + (values[(name, "m")][r] if moment else 0.0)
            fext[j] += data.oMi[j].actInv(pin.Force(f, m))
        out.append(fext)
    return out


def test_loads_from_columns_match_pinocchio_on_a_urdf_tree(workdir):
    path = tree_urdf(workdir)
    model = rnea.load_robot(path)
    assert not model.is_chain
    leaves = [i for i in range(model.n) if not model.children[i]]
    a, b = model.link_names[leaves[0]], model.link_names[leaves[-1]]
    mid = model.link_names[model.parent[leaves[-1]]] if model.parent[leaves[-1]] >= 0 else b
    # At a point with a moment; at the link origin; two loads on one link (they add).
    loads = [
        ("foot", a, True, True),
        ("hand", b, False, False),
        ("push", b, True, False),
        ("rest", mid, False, True),
    ]
    q, qd, qdd, values = load_table(model, "traj.csv", 30, 1, loads)
    args = [a for name, link, _, _ in loads for a in ("--load", f"{name}={link}")]
    res = invoke(["torques", path, "traj.csv", *args, "-o", "tau.csv"])
    assert res.exit_code == 0, res.output
    tau = read_csv("tau.csv")[1][:, 1:]
    P = Pinocchio(path.read_text(), model)
    fext = pinocchio_fext(P, model, q, loads, values)
    ref = np.array(
        [pin.rnea(P.model, P.data, P.q(q[r]), qd[r], qdd[r], fext[r]) for r in range(q.shape[0])]
    )
    err = rel(tau, ref)
    assert err < 1e-9, err
    # The loads matter, and act ON the robot: without them the torques differ.
    plain = np.array([pin.rnea(P.model, P.data, P.q(q[r]), qd[r], qdd[r]) for r in range(30)])
    assert rel(tau, plain) > 1e-3
    # The dump, forward dynamics and explain with the same loads.
    res = invoke(["torques", path, "traj.csv", *args, "--dump-dir", "dump", "-o", "tau2.csv"])
    assert res.exit_code == 0, res.output
    assert Path("tau2.csv").read_bytes() == Path("tau.csv").read_bytes()
    _header, F = read_csv("dump/wrenches.csv")
    from rnea.io.loads import fext as kernel_fext
    from rnea.io.loads import resolve

    groups = {f"{n}:{p}": v for (n, p), v in values.items()}
    fe = kernel_fext(model, resolve([f"{n}={lk}" for n, lk, _, _ in loads], model), groups, q)
    ne = rnea.newton_euler(model, q, qd, qdd, fext=fe)
    assert np.array_equal(F[:, 1:], ne.F.reshape(30, -1))
    tq = np.column_stack([np.arange(30) * 0.01, q, qd, tau] + [values[k] for k in values])
    hq = (
        ["t"]
        + [f"q{i}" for i in range(1, model.n + 1)]
        + [f"qd{i}" for i in range(1, model.n + 1)]
        + [f"tau{i}" for i in range(1, model.n + 1)]
        + [f"{n}_{p}{c}" for (n, p) in values for c in "xyz"]
    )
    write_csv("fwd.csv", hq, tq)
    res = invoke(["forward", path, "fwd.csv", *args, "-o", "qdd.csv"])
    assert res.exit_code == 0, res.output
    assert rel(read_csv("qdd.csv")[1][:, 1:], qdd) < 1e-8
    res = invoke(
        [
            "tip-forces",
            path,
            "traj.csv",
            *args,
            "--ftip",
            *["1", "-2", "3", "0.5", "4", "-1"],
            "-o",
            "tf.csv",
        ]
    )
    assert res.exit_code == 0, res.output
    ftip = [1, -2, 3, 0.5, 4, -1]
    z = np.zeros_like(q)
    assert np.array_equal(
        read_csv("tf.csv")[1][:, 1:],
        rnea.inverse_dynamics(model, q, z, z, ftip, fext=fe, gravity=False),
    )
    res = invoke(["explain", path, "traj.csv", "--row", "3", *args, "--precision", "17"])
    assert res.exit_code == 0, res.output
    for name, link, _, _ in loads:
        assert f"Fext {name}" in res.stdout
        assert f"on link {model.link_names.index(link) + 1} (" in res.stdout
    last = res.stdout.rstrip().splitlines()[-1].split()[: model.n]
    assert rel(np.array(last, dtype=float), ref[2]) < 1e-9


def test_explain_terms_add_up_on_a_tree_with_loads():
    from rnea.explain.explain import explain_row

    model = rnea.load_robot(ALLEGRO)
    rng = np.random.default_rng(5)
    q, qd, qdd = rng.normal(size=(3, model.n))
    loads = [
        ("a", 3, rng.normal(size=6)),
        ("b", 3, rng.normal(size=6)),
        ("c", 9, rng.normal(size=6)),
    ]
    ex = explain_row(model, q, qd, qdd, rng.normal(size=6), loads)
    fext = np.zeros((model.n, 6))
    for _, k, w in loads:
        fext[k] += w
    r = rnea.newton_euler(model, q, qd, qdd, ex.ftip, fext=fext)
    for s in ex.forward:
        assert s.parent == model.parent[s.i - 1] + 1
        assert np.allclose(s.Ad_V + s.A_qd, s.V, rtol=1e-13, atol=1e-13)
    for s in ex.backward:
        assert np.array_equal(s.F, r.F[s.i - 1])
        assert [sh.c - 1 for sh in s.shares if sh.c <= model.n] == list(model.children[s.i - 1])
        assert np.allclose(s.Ad_F + s.G_Vdot + s.coriolis + s.load, s.F, rtol=1e-12, atol=1e-12)
    assert [len(s.loads) for s in ex.backward if s.i == 4] == [2]


def test_simulate_with_loads_reads_back_into_the_same_torques(workdir):
    path = tree_urdf(workdir, seed=4)
    model = rnea.load_robot(path)
    n = model.n
    rng = np.random.default_rng(2)
    K = 40
    t = np.arange(K) * 0.005
    tau = rng.normal(size=(K, n)) * 0.5
    f = rng.normal(size=(K, 3))
    p = rng.normal(size=(K, 3)) * 0.1
    link = model.link_names[n - 1]
    header = (
        ["t"]
        + [f"tau{i}" for i in range(1, n + 1)]
        + ["g_fx", "g_fy", "g_fz"]
        + ["s_fx", "s_fy", "s_fz", "s_px", "s_py", "s_pz"]
    )
    write_csv("tau.csv", header, np.column_stack([t, tau, f, f[::-1], p]))
    q0 = ",".join(["0.1"] * n)
    args = ["--load", f"g={link}", "--load", f"s={model.link_names[0]}"]
    res = invoke(["simulate", path, "tau.csv", "--q0", q0, *args, "-o", "sim.csv"])
    assert res.exit_code == 0, res.output
    h, sim = read_csv("sim.csv")
    q, qd, qdd = sim[:, 1 : n + 1], sim[:, n + 1 : 2 * n + 1], sim[:, 2 * n + 1 :]
    # The table rnea torques reads back: each stamp's state and the same load columns.
    write_csv(
        "back.csv", ["t", *h[1:], *header[n + 1 :]], np.column_stack([t, q, qd, qdd, f, f[::-1], p])
    )
    res = invoke(["torques", path, "back.csv", *args, "-o", "tau_back.csv"])
    assert res.exit_code == 0, res.output
    assert rel(read_csv("tau_back.csv")[1][:, 1:], tau) < 1e-8
    # With point columns only, the wrench is fixed in {0}: the library's simulate, exactly.
    write_csv(
        "tau_p.csv",
        ["t", *header[1 : n + 1], *header[n + 4 :]],
        np.column_stack([t, tau, f[::-1], p]),
    )
    res = invoke(
        [
            "simulate",
            path,
            "tau_p.csv",
            "--q0",
            q0,
            "--load",
            f"s={model.link_names[0]}",
            "-o",
            "sim_p.csv",
        ]
    )
    assert res.exit_code == 0, res.output
    fe = np.zeros((K, n, 6))
    fe[:, 0, :3], fe[:, 0, 3:] = np.cross(p, f[::-1]), f[::-1]
    lib = rnea.simulate(model, t, tau, np.full(n, 0.1), fext=fe)
    assert np.array_equal(read_csv("sim_p.csv")[1][:, 1 : n + 1], lib.q)


@pytest.mark.parametrize(
    ("args", "header", "fragments"),
    [
        (
            ["--load", "foot=link_3.0"],
            ["foot_fx", "foot_fy"],
            ["load 'foot' on link_3.0: missing column foot_fz"],
        ),
        (
            ["--load", "foot=link_3.0"],
            ["foot_fx", "foot_fy", "foot_fz", "foot_px"],
            ["load 'foot': columns for the point incomplete: missing foot_py, foot_pz"],
        ),
        (
            ["--load", "foot=link_3.0"],
            ["foot_fx", "foot_fy", "foot_fz", "foot_mz"],
            ["columns for a free moment incomplete: missing foot_mx, foot_my"],
        ),
        (
            ["--load", "foot=link_3.1"],
            ["foot_fx", "foot_fy", "foot_fz"],
            [
                "--load foot=link_3.1: allegro_hand_right has no link 'link_3.1'",
                "did you mean 'link_3.0'",
            ],
        ),
        (["--load", "foot"], [], ["--load: expected NAME=LINK, got 'foot'"]),
        (
            ["--load", "a=link_3.0", "--load", "a=link_2.0"],
            [],
            ["the load name 'a' is given twice"],
        ),
    ],
)
def test_load_errors_are_one_line(workdir, args, header, fragments):
    model = rnea.load_robot(ALLEGRO)
    n = model.n
    rng = np.random.default_rng(0)
    cols = (
        [f"q{i}" for i in range(1, n + 1)]
        + [f"qd{i}" for i in range(1, n + 1)]
        + [f"qdd{i}" for i in range(1, n + 1)]
        + header
    )
    write_csv("traj.csv", cols, rng.normal(size=(3, len(cols))))
    res = invoke(["torques", ALLEGRO, "traj.csv", *args])
    assert_one_line_error(res, *fragments)


def test_urdf_options_on_every_command_and_in_batches(workdir):
    """--tip, --lock and --base reach the robot in each command, a batch on -j 2 and the
    library; a YAML robot refuses them."""
    path = tree_urdf(workdir, seed=5)
    text = path.read_text()
    whole = rnea.load_robot(path)
    j = whole.joint_names[0]
    locked = rnea.load_robot(path, lock=[j])
    assert locked.n == whole.n - 1
    assert j not in locked.joint_names
    n = locked.n
    rng = np.random.default_rng(3)
    q, qd, qdd = (rng.uniform(-1, 1, (20, n)) for _ in range(3))
    hdr = (
        [f"q{i}" for i in range(1, n + 1)]
        + [f"qd{i}" for i in range(1, n + 1)]
        + [f"qdd{i}" for i in range(1, n + 1)]
    )
    Path("in").mkdir()
    for k in range(3):
        write_csv(f"in/t{k}.csv", hdr, np.column_stack([q, qd, qdd]) + k)
    expect = rnea.inverse_dynamics(locked, q, qd, qdd)
    res = invoke(["torques", path, "in/t0.csv", "--lock", j, "-o", "one.csv"])
    assert res.exit_code == 0, res.output
    assert rel(read_csv("one.csv")[1], expect) < 1e-12
    res = invoke(["torques", path, "in", "--lock", j, "--out-dir", "out", "-j", "2"])
    assert res.exit_code == 0, res.output
    assert Path("out/t0.csv").read_bytes() == Path("one.csv").read_bytes()
    for cmd, out in (
        ("gravity", rnea.gravity_torques(locked, q)),
        ("mass-matrix", rnea.mass_matrix(locked, q).reshape(20, -1)),
        ("bias", rnea.bias_torques(locked, q, qd)),
    ):
        res = invoke([cmd, path, "in/t0.csv", "--lock", j, "-o", f"{cmd}.csv"])
        assert res.exit_code == 0, res.output
        assert rel(read_csv(f"{cmd}.csv")[1], out) < 1e-12, cmd
    res = invoke(["check", path, "--lock", j])
    assert res.exit_code == 0
    assert f"{n} joints" in res.stdout
    assert "  base" in res.stdout
    tip = locked.link_names[0]
    res = invoke(
        [
            "tip-forces",
            path,
            "in/t0.csv",
            "--lock",
            j,
            "--tip",
            tip,
            "--ftip",
            "1",
            "2",
            "3",
            "4",
            "5",
            "6",
            "-o",
            "tf.csv",
        ]
    )
    assert res.exit_code == 0, res.output
    withtip = rnea.load_robot(path, lock=[j], tip=tip)
    assert rel(read_csv("tf.csv")[1], rnea.tip_torques(withtip, q, [1, 2, 3, 4, 5, 6])) < 1e-12
    res = invoke(["explain", path, "--lock", j, "--q", ",".join(["0.1"] * n)])
    assert res.exit_code == 0
    assert "parent" in res.stdout
    res = invoke(["torques", path, "in/t0.csv", "--lock", "nope"])
    assert_one_line_error(res, "--lock: cannot lock 'nope'")
    res = invoke(["torques", "mr-3link", "in/t0.csv", "--tip", "x"])
    assert_one_line_error(res, "--tip only applies to a URDF robot")
    assert text == path.read_text()


def test_chain_with_parent_keys_is_the_same_chain_bit_for_bit(workdir):
    import yaml

    d = yaml.safe_load((Path(rnea.model.builtin_path("ur5"))).read_text())
    names = [link["name"] for link in d["links"]]
    for k, link in enumerate(d["links"]):
        link["parent"] = "base" if k == 0 else names[k - 1]
    Path("ur5p.yaml").write_text(yaml.safe_dump(d))
    model = rnea.load_robot("ur5")
    rng = np.random.default_rng(8)
    q, qd, qdd = (rng.uniform(-2, 2, (50, 6)) for _ in range(3))
    write_csv(
        "traj.csv",
        [f"{g}{i}" for g in ("q", "qd", "qdd") for i in range(1, 7)],
        np.column_stack([q, qd, qdd]),
    )
    for robot, out in (("ur5", "a"), ("ur5p.yaml", "b")):
        res = invoke(["torques", robot, "traj.csv", "--dump-dir", f"d{out}", "-o", f"{out}.csv"])
        assert res.exit_code == 0, res.output
    assert Path("a.csv").read_bytes() == Path("b.csv").read_bytes()
    for f in ("wrenches.csv", "transforms.csv", "twists.csv"):
        assert Path("da", f).read_bytes() == Path("db", f).read_bytes()
    assert rnea.load_robot("ur5p.yaml").is_chain
    assert model.is_chain


SMALL_TREE = """<robot name="y">
  <link name="root"/>
  <link name="a"><inertial><origin xyz="0.1 0 0"/><mass value="1.5"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.03"/></inertial></link>
  <link name="b"><inertial><origin xyz="0 0.2 0"/><mass value="0.7"/>
    <inertia ixx="0.015" ixy="0.001" ixz="0" iyy="0.02" iyz="0" izz="0.012"/></inertial></link>
  <link name="c"><inertial><origin xyz="0 0 0.1"/><mass value="0.4"/>
    <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.001"/></inertial></link>
  <joint name="ja" type="revolute"><parent link="root"/><child link="a"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="jb" type="revolute"><origin xyz="0.3 0 0" rpy="0.3 0 0"/><parent link="a"/>
    <child link="b"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <joint name="jc" type="prismatic"><origin xyz="0 0 0.2"/><parent link="a"/><child link="c"/>
    <axis xyz="1 0 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
</robot>
"""


def test_symbolic_and_derive_on_a_urdf_tree(workdir):
    sp = pytest.importorskip("sympy")
    from rnea.explain import symbolic

    Path("y.urdf").write_text(SMALL_TREE)
    model = rnea.load_robot("y.urdf")
    assert model.joint_names == ("ja", "jb", "jc")
    assert list(model.parent) == [-1, 0, 0]
    res = invoke(["explain", "y.urdf", "--symbolic"])
    assert res.exit_code == 0, res.output
    assert "tau3" in res.stdout or "tau_3" in res.stdout
    r, taus = symbolic.torques(symbolic.load("y.urdf"), simplify=False)
    f = sp.lambdify((*r.q, *r.qd, *r.qdd), [t.subs(r.model.values) for t in taus], "math")
    rng = np.random.default_rng(1)
    for _ in range(3):
        q, qd, qdd = rng.uniform(-1.5, 1.5, (3, 3))
        assert np.allclose(
            f(*q, *qd, *qdd), rnea.inverse_dynamics(model, q, qd, qdd), rtol=1e-9, atol=1e-9
        )
    # Locked to a chain, the symbolic form has two joints.
    res = invoke(["explain", "y.urdf", "--symbolic", "--lock", "jc"])
    assert res.exit_code == 0
    assert "tau3" not in res.stdout
    assert "q_{3}" not in res.stdout
    # rnea derive with the tree robot: its joints' columns.
    t = np.arange(50) * 0.01
    write_csv("pos.csv", ["t", "q1", "q2", "q3"], np.column_stack([t, np.sin(t), t, t * t]))
    res = invoke(["derive", "pos.csv", "--robot", "y.urdf", "-o", "d.csv"])
    assert res.exit_code == 0, res.output
    assert read_csv("d.csv")[0][-1] == "qdd3"
    res = invoke(["derive", "pos.csv", "--robot", "y.urdf", "--lock", "jc", "-o", "d2.csv"])
    assert_one_line_error(res, "column q3 for joints past the 2 of y")


def test_a_load_named_like_the_tip_wrench_is_an_error(workdir):
    """--load ftip=LINK reads ftip_fx.. which are the tip wrench's columns: refused, not
    counted twice."""
    model = rnea.load_robot(ALLEGRO)
    n = model.n
    cols = (
        [f"q{i}" for i in range(1, n + 1)]
        + [f"qd{i}" for i in range(1, n + 1)]
        + [f"qdd{i}" for i in range(1, n + 1)]
        + [f"ftip_{c}" for c in ("mx", "my", "mz", "fx", "fy", "fz")]
    )
    write_csv("traj.csv", cols, np.random.default_rng(0).normal(size=(3, len(cols))))
    res = invoke(["torques", ALLEGRO, "traj.csv", "--load", "ftip=link_3.0", "-o", "tau.csv"])
    assert_one_line_error(res, "load 'ftip': its column ftip_fx is also the tip wrench")
    assert not Path("tau.csv").exists()
    # Renamed, the same columns are read once as the load (and there is no tip wrench).
    res = invoke(
        [
            "torques",
            ALLEGRO,
            "traj.csv",
            "--load",
            "ftip=link_3.0",
            "-c",
            "ftip=wrench_{c}",
            "--ignore-extra",
            "-o",
            "tau.csv",
        ]
    )
    assert res.exit_code == 0, res.output


@pytest.mark.parametrize(
    ("spec", "first", "second"),
    [("ftip_fz=q1", "q1", "ftip_fz"), ("q2=q1", "q1", "q2"), ("tau=qd{i}", "qd1", "tau1")],
)
def test_a_column_given_to_two_groups_is_an_error(workdir, fails, spec, first, second):
    """-c ftip_fz=q1 once read q1 as a joint position and as the tip force (exit 0); a
    column is one quantity, and the error names both (the library says columns=)."""
    cols = (
        ["t"]
        + [f"{g}{i}" for g in ("q", "qd", "qdd", "tau") for i in (1, 2)]
        + [f"ftip_{c}" for c in ("mx", "my", "mz", "fx", "fy") if spec.startswith("f")]
    )
    write_csv("traj.csv", cols, np.random.default_rng(0).normal(size=(4, len(cols))))
    command = "forward" if spec.startswith("tau") else "torques"
    fails(
        [command, "planar-2r", "traj.csv", "-c", spec, "--ignore-extra", "-o", "OUT"],
        "traj.csv: header: column",
        f"is given as both {first} and {second}",
        "--columns",
    )
    if command == "torques":
        import pandas as pd

        frame = pd.read_csv("traj.csv")
        key, value = spec.split("=")
        with pytest.raises(rnea.RneaError, match=f"both {first} and {second}.*columns="):
            rnea.torques(
                rnea.load_robot("planar-2r"), frame, columns={key: value}, ignore_extra=True
            )


TALOS = ROBOTS / "talos_data/robots/talos_reduced.urdf"


@pytest.mark.parametrize("point", [False, True])
def test_a_load_on_a_merged_frame_matches_pinocchio_on_its_parent_joint(workdir, point):
    """TALOS's left_sole_link is fixed to leg_left_6_link: the load acts at the sole's
    origin (or its point columns), as Pinocchio's fext on leg_left_6_joint."""
    if not TALOS.exists():
        pytest.skip("example-robot-data's TALOS is not installed")
    model = rnea.load_robot(TALOS)
    assert "left_sole_link" in {f.name for f in model.frames}
    assert "left_sole_link" not in model.link_names
    loads = [("lf", "left_sole_link", True, point)]
    q, qd, qdd, values = load_table(model, "traj.csv", 12, 4, loads)
    res = invoke(["torques", TALOS, "traj.csv", "--load", "lf=left_sole_link", "-o", "tau.csv"])
    assert res.exit_code == 0, res.output
    tau = read_csv("tau.csv")[1][:, 1:]
    P = Pinocchio(TALOS.read_text(), model)
    pm, data = P.model, P.data
    sole = pm.getFrameId("left_sole_link")
    j = pm.frames[sole].parentJoint
    assert pm.names[j] == "leg_left_6_joint"
    ref = []
    for r in range(q.shape[0]):
        pin.forwardKinematics(pm, data, P.q(q[r]))
        pin.updateFramePlacements(pm, data)
        f = values[("lf", "f")][r]
        p = values[("lf", "p")][r] if point else data.oMf[sole].translation
        m = np.cross(p, f) + values[("lf", "m")][r]
        fext = [pin.Force.Zero() for _ in range(pm.njoints)]
        fext[j] = data.oMi[j].actInv(pin.Force(f, m))
        ref.append(pin.rnea(pm, data, P.q(q[r]), qd[r], qdd[r], fext))
    friction = rnea.friction_torques(model, qd)
    assert rel(tau - friction, np.array(ref)) < 1e-9
    # At the sole, not at the foot link's centre of mass: the two differ.
    if not point:
        write_csv("at6.csv", *read_back_renamed("traj.csv", "lf", "lg"))
        res = invoke(
            ["torques", TALOS, "at6.csv", "--load", "lg=leg_left_6_link", "-o", "tau6.csv"]
        )
        assert res.exit_code == 0, res.output
        assert rel(read_csv("tau6.csv")[1][:, 1:], tau) > 1e-6


def read_back_renamed(path, old, new):
    header, data = read_csv(path)
    return [c.replace(f"{old}_", f"{new}_", 1) for c in header], data


def test_a_load_on_a_merged_frame_of_a_floating_robot_acts_at_the_frame():
    """Floating TALOS (README's example): the load on left_sole_link is the load on
    leg_left_6_link at the sole's origin, placed by Pinocchio's free-flyer oMf."""
    if not TALOS.exists():
        pytest.skip("example-robot-data's TALOS is not installed")
    from rnea.io.loads import fext, resolve

    model = rnea.load_robot(TALOS, floating=True)
    pm = pin.buildModelFromUrdf(str(TALOS), pin.JointModelFreeFlyer())
    data = pm.createData()
    rng = np.random.default_rng(9)
    N = 6
    q = rng.uniform(-1, 1, (N, model.n))
    quat = rng.normal(size=(N, 4))
    quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    pose = np.column_stack([rng.normal(size=(N, 3)), quat])
    sole = pm.getFrameId("left_sole_link")
    at = np.empty((N, 3))
    for r in range(N):
        x = np.r_[pose[r, :3], quat[r, 1:], quat[r, 0], q[r]]  # Pinocchio: (x, y, z, qx..qw)
        pin.framesForwardKinematics(pm, data, x)
        at[r] = data.oMf[sole].translation
    F = rng.normal(size=(N, 3))
    on_frame = fext(model, resolve(["lf=left_sole_link"], model), {"lf:f": F}, q, pose)
    on_link = fext(model, resolve(["lf=leg_left_6_link"], model), {"lf:f": F, "lf:p": at}, q, pose)
    assert rel(on_frame, on_link) < 1e-12
