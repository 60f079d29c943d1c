"""Robots from DH tables (``dh:`` standard, ``mdh:`` modified): against the Robotics
Toolbox's rne, inertia, gravload and fkine (tests/data/dh_rtb.json, written by
tests/data/dh_rtb_generate.py), a closed form, the built-in puma560, and the errors."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import ok, planar_2r_closed_form

import rnea
from rnea.model import lie

DATA = json.loads((Path(__file__).parent / "data" / "dh_rtb.json").read_text())
ROBOTS = ("puma560", "panda", "random_dh", "random_mdh")
MOTOR_KEYS = ("Jm", "B", "Tc", "G")


def table_key(entry) -> str:
    return "dh" if "dh" in entry else "mdh"


def description(name: str, motor: bool) -> dict:
    """The toolbox's robot ``name`` as an rnea description; ``motor`` False: without Jm,
    B, Tc (the rigid links alone)."""
    e = DATA[name]
    key = table_key(e)
    rows = [r if motor else {k: v for k, v in r.items() if k not in MOTOR_KEYS} for r in e[key]]
    return {
        "name": name,
        "gravity": e["gravity"],
        key: rows,
        "dh_base": e["base"],
        "dh_tool": e["tool"],
    }


def states(name: str):
    e = DATA[name]
    return tuple(np.array(e[k]) for k in ("q", "qd", "qdd"))


def relative(a, b) -> float:
    a, b = np.asarray(a), np.asarray(b)
    return float(np.abs(a - b).max() / max(1.0, np.abs(b).max()))


@pytest.mark.parametrize("variant", ["rigid", "motor"])
@pytest.mark.parametrize("name", ROBOTS)
def test_toolbox_rne_inertia_gravload(name, variant):
    """rne (with the motor inertia and friction for ``motor``), inertia and gravload of
    the toolbox, at random states with |qd| >= 0.3 (where tanh(qd / 0.01) is 1)."""
    model = rnea.from_dict(description(name, variant == "motor"), f"{name}.yaml")
    ref = DATA[name][variant]
    q, qd, qdd = states(name)
    assert relative(rnea.inverse_dynamics(model, q, qd, qdd), ref["tau"]) < 1e-9
    assert relative(rnea.mass_matrix(model, q), ref["M"]) < 1e-9
    assert relative(rnea.gravity_torques(model, q), ref["gravload"]) < 1e-9


def test_toolbox_motor_terms_matter():
    """The motor references differ from the rigid ones (else the test above proves
    nothing about Jm, B and Tc), and rnea's terms are exactly G^2 Jm, G^2 B, |G| Tc."""
    e = DATA["puma560"]
    assert relative(e["motor"]["tau"], e["rigid"]["tau"]) > 1e-2
    model = rnea.from_dict(description("puma560", True), "puma560.yaml")
    row = e["dh"][0]
    G = row["G"]
    assert model.armature[0] == G * G * row["Jm"]
    assert model.viscous[0] == G * G * row["B"]
    assert model.coulomb_pos[0] == abs(G) * row["Tc"][0]
    assert model.coulomb_neg[0] == -abs(G) * row["Tc"][1]
    assert model.position_limit[0].tolist() == row["qlim"]


def test_toolbox_tip_wrench():
    """The toolbox's fext (force, moment on the end-effector, in the last DH frame) is
    rnea's ftip (moment, force) in {n+1}, the last DH frame of the Puma560 (no tool)."""
    model = rnea.from_dict(description("puma560", False), "puma560.yaml")
    f = np.array(DATA["puma560"]["fext"])
    q, qd, qdd = states("puma560")
    tau = rnea.inverse_dynamics(model, q, qd, qdd, np.r_[f[3:], f[:3]])
    assert relative(tau, DATA["puma560"]["rigid_fext_tau"]) < 1e-9


@pytest.mark.parametrize("name", ROBOTS)
def test_toolbox_fkine(name):
    """Each link's DH frame (its {i} moved back by the centre of mass) and the tool frame
    {n+1} in {0}, against the toolbox's fkine_all and fkine (base and tool included)."""
    model = rnea.from_dict(description(name, False), f"{name}.yaml")
    e = DATA[name]
    coms = [np.array(r["com"]) for r in e[table_key(e)]]
    q, qd, qdd = states(name)
    r = rnea.newton_euler(model, q, qd, qdd)
    for k, poses in enumerate(np.array(e["fkine_all"])):
        T = np.eye(4)
        for i in range(model.n):
            T = T @ lie.inv_se3(r.T[k, i])  # T_{0,i} = T_{0,i-1} T_{i-1,i}
            back = np.eye(4)
            back[:3, 3] = -coms[i]
            np.testing.assert_allclose(T @ back, poses[i], rtol=0, atol=1e-12)
        np.testing.assert_allclose(T @ lie.inv_se3(model.T_tip_n), poses[-1], rtol=0, atol=1e-12)


def planar_2r(modified: bool, L1=0.7, L2=0.45, m1=1.3, m2=0.8) -> dict:
    """The planar 2R arm with point masses at the ends of its links, gravity along -y, as
    a standard or a modified DH table."""
    if modified:  # frame j at joint j: the mass at L_j along x_j, the tip L2 past joint 2
        rows = [
            {"a": 0, "alpha": 0, "mass": m1, "com": [L1, 0, 0]},
            {"a": L1, "alpha": 0, "mass": m2, "com": [L2, 0, 0]},
        ]
        tool = {"dh_tool": [[1, 0, 0, L2], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]}
        return {"mdh": rows, "gravity": [0, -9.81, 0], **tool}
    rows = [{"a": L1, "alpha": 0, "mass": m1}, {"a": L2, "alpha": 0, "mass": m2}]
    return {"dh": rows, "gravity": [0, -9.81, 0]}


@pytest.mark.parametrize("modified", [False, True])
def test_planar_2r_closed_form(modified):
    model = rnea.from_dict(planar_2r(modified), "2r.yaml")
    rng = np.random.default_rng(7)
    q, qd, qdd = rng.uniform(-2, 2, (3, 6, 2))
    tau = rnea.inverse_dynamics(model, q, qd, qdd)
    t1, t2 = planar_2r_closed_form(q.T, qd.T, qdd.T, 0.7, 0.45, 1.3, 0.8, 9.81)
    np.testing.assert_allclose(tau, np.stack([t1, t2], axis=1), rtol=1e-12, atol=1e-12)
    # The tip: at the second mass, L1 + L2 along x at q = 0.
    np.testing.assert_allclose(model.M_tip[:3, 3], [1.15, 0, 0], atol=1e-15)


def test_builtin_puma560():
    """The built-in puma560 is the toolbox's DH Puma560 without its motor terms, with DH
    frame 0 at the shoulder (d1 = 0) instead of 0.67183 m (26.45 in) below it at the
    mounting surface: the same A and G, every M lifted by d1, the same torques."""
    builtin = rnea.load_robot("puma560")
    d = description("puma560", False)
    dh = rnea.from_dict(d, "puma560.yaml")
    d1 = d["dh"][0]["d"]
    lifted = builtin.M.copy()
    lifted[:, 2, 3] += d1
    np.testing.assert_allclose(dh.M, lifted, rtol=0, atol=1e-12)
    np.testing.assert_allclose(dh.A, builtin.A, rtol=0, atol=1e-12)
    assert np.array_equal(dh.G, builtin.G)
    d["dh"][0]["d"] = 0.0
    at_shoulder = rnea.from_dict(d, "puma560.yaml")
    np.testing.assert_allclose(at_shoulder.M, builtin.M, rtol=0, atol=1e-12)
    np.testing.assert_allclose(at_shoulder.M_tip, builtin.M_tip, rtol=0, atol=1e-12)
    q, qd, qdd = states("puma560")
    assert relative(rnea.inverse_dynamics(dh, q, qd, qdd), DATA["puma560"]["rigid"]["tau"]) < 1e-9
    assert (
        relative(rnea.inverse_dynamics(builtin, q, qd, qdd), DATA["puma560"]["rigid"]["tau"]) < 1e-9
    )


PUMA_TEXT = """\
name: puma-dh
parameters: {deg: pi / 180}
dh:
  - {d: 0.67183, alpha: pi/2, mass: 0, inertia: [0, 0.35, 0, 0, 0, 0], Jm: 200e-6,
     G: -62.6111, B: 1.48e-3, Tc: [0.395, -0.435], qlim: ["-160 * deg", "160 * deg"],
     joint: waist}
  - {a: 0.4318, mass: 17.4, com: [-0.3638, 0.006, 0.2275], inertia: [0.13, 0.524, 0.539],
     Jm: 200e-6, G: 107.815, B: 0.817e-3, Tc: 0.1}
  - {d: 0.15005, a: 0.0203, alpha: -pi/2, mass: 4.8, com: [-0.0203, -0.0141, 0.070],
     inertia: [[0.066, 0, 0], [0, 0.086, 0], [0, 0, 0.0125]]}
  - {d: 0.4318, alpha: pi/2, mass: 0.82, com: [0, 0.019, 0], inertia: [1.8e-3, 1.3e-3, 1.8e-3]}
  - {alpha: -pi/2, mass: 0.34, inertia: [0.3e-3, 0.4e-3, 0.3e-3]}
  - {mass: 0.09, com: [0, 0, 0.032], inertia: [0.15e-3, 0.15e-3, 0.04e-3]}
dh_tool: [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0.1], [0, 0, 0, 1]]
"""


def same_model(a, b):
    for key in ("M", "A", "G", "M_tip", "gravity", "armature", "viscous", "coulomb"):
        assert np.array_equal(getattr(a, key), getattr(b, key)), key
    for key in ("coulomb_pos", "coulomb_neg", "position_limit", "parent"):
        assert np.array_equal(getattr(a, key), getattr(b, key)), key
    assert a.joint_names == b.joint_names
    assert a.link_names == b.link_names


def test_yaml_table_check_and_import(workdir):
    """A table written by hand (expressions, the three inertia forms, a symmetric Tc):
    the toolbox's torques; ``rnea check`` shows the conversion; ``rnea import-dh``
    writes a YAML that loads as the very same model."""
    Path("arm.yaml").write_text(PUMA_TEXT)
    model = rnea.load_robot("arm.yaml")
    assert model.joint_names[0] == "waist"
    assert model.coulomb[1] == 107.815 * 0.1  # a number: the same both ways
    q = states("puma560")[0]
    motor = rnea.from_dict(description("puma560", True), "puma560.yaml")
    # Links 3..6 have no motor terms here, link 2 a symmetric Coulomb: compare the rigid
    # parts, and joint 1's terms with the toolbox's.
    rigid = rnea.from_dict(description("puma560", False), "puma560.yaml")
    assert (
        relative(rnea.mass_matrix(model, q)[:, 2:, 2:], rnea.mass_matrix(rigid, q)[:, 2:, 2:])
        < 1e-12
    )
    assert model.armature[0] == motor.armature[0]
    assert model.viscous[0] == motor.viscous[0]
    assert model.coulomb_pos[0] == motor.coulomb_pos[0]
    np.testing.assert_allclose(model.M_tip[2, 3] - rigid.M_tip[2, 3], 0.1, atol=1e-15)

    shown = ok(["check", "arm.yaml"]).stdout.splitlines()
    assert shown[1].startswith("converted from a standard DH table (dh: 6 rows)")
    assert shown[2].split()[:2] == ["waist", "A"]
    assert any("dh[0].inertia" in line for line in shown)  # warnings name the rows

    result = ok(["import-dh", "arm.yaml", "-o", "robot.yaml"])
    assert "dh[0].inertia" in result.stderr
    text = Path("robot.yaml").read_text()
    assert text.startswith("# Converted from the standard DH table of arm.yaml")
    written = yaml.safe_load(text)
    assert "dh" not in written
    assert len(written["links"]) == 6
    assert written["links"][1]["mass"] == 17.4  # the inertia form, not a 6x6 G
    same_model(rnea.load_robot("robot.yaml"), model)
    assert ok(["import-dh", "arm.yaml"]).stdout == text.replace(" -o robot.yaml", "")


def test_modified_import_round_trip(workdir):
    Path("panda.yaml").write_text(yaml.safe_dump(description("panda", True)))
    ok(["import-dh", "panda.yaml", "-o", "out.yaml", "--name", "panda-mdh"])
    out = rnea.load_robot("out.yaml")
    assert out.name == "panda-mdh"
    same_model(out, rnea.load_robot("panda.yaml"))
    assert "modified DH" in Path("out.yaml").read_text().splitlines()[0]


BAD_ROWS = [
    ({"alpha": "ninety"}, "dh[2].alpha"),
    ({"alpha": [1, 2]}, "dh[2].alpha"),
    ({"type": "X"}, "dh[2].type: expected R (revolute) or P (prismatic)"),
    ({"offset": 0.1}, "dh[2].offset: unknown key 'offset': give the joint's offset as theta"),
    ({"m": 1.0}, "dh[2].m: unknown key 'm': the mass is 'mass'"),
    ({"inertia": [1, 2, 3, 4, 5]}, "dh[2].inertia: expected 3 principal moments, 6"),
    ({"inertia": [1, 1, 1, 0, 5, 0]}, "dh[2].inertia: inertia is not positive semi-definite"),
    ({"mass": -1}, "dh[2].mass: mass must be >= 0"),
    ({"Tc": [0.1, 0.2]}, "dh[2].Tc: expected Tc >= 0 or [Tc+, Tc-] with Tc+ >= 0 >= Tc-"),
    ({"Jm": 1e-4, "armature": 0.1}, "dh[2].armature: give the motor side's Jm"),
    ({"G": [[1]]}, "dh[2].G: G is the gear ratio"),
    ({"qlim": [1, 0]}, "dh[2].position_limit: lower 1 is above upper 0"),
    ({"name": "link1"}, "dh[2].name: duplicate link name 'link1' (also dh[0])"),
]


@pytest.mark.parametrize(("change", "fragment"), BAD_ROWS)
def test_bad_row_is_one_line_naming_it(fails, change, fragment):
    rows = [{"a": 0.3, "mass": 1.0} for _ in range(4)]
    rows[2].update(change)
    Path("bad.yaml").write_text(yaml.safe_dump({"dh": rows}))
    fails(["check", "bad.yaml"], "bad.yaml: ", fragment)
    fails(["import-dh", "bad.yaml", "-o", "OUT"], "bad.yaml: ", fragment)


BAD_TOPS = [
    ({"mdh": [{"mass": 1}]}, "mdh: give one of links, dh (standard DH) or mdh"),
    ({"links": []}, "links: give one of links, dh (standard DH) or mdh"),
    ({"dh": []}, "dh: expected a non-empty list of rows"),
    ({"dh_tool": np.eye(4).tolist(), "tip": {"link": "link1"}}, "dh_tool: give dh_tool"),
    ({"dh_base": [[1, 0], [0, 1]]}, "dh_base: expected 4 entries, got 2"),
    ({"dh_base": (2 * np.eye(4)).tolist()}, "dh_base: last row must be [0, 0, 0, 1]"),
    ({"dh": [{"a": 0.3}]}, "dh[0]: missing mass"),
    ({"dh": [7]}, "dh[0]: expected a mapping"),
]


@pytest.mark.parametrize(("change", "fragment"), BAD_TOPS)
def test_bad_table_is_one_line(fails, change, fragment):
    d = {"dh": [{"a": 0.3, "mass": 1.0}]}
    d.update(change)
    Path("bad.yaml").write_text(yaml.safe_dump(d))
    fails(["check", "bad.yaml"], "bad.yaml: ", fragment)


def test_pose_key_without_table_and_import_without_table(fails):
    Path("arm.yaml").write_text(
        "links:\n  - {M: [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]], A: [0,0,1,0,0,0], mass: 1}\n"
        "dh_base: [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]\n"
    )
    fails(["check", "arm.yaml"], "arm.yaml: dh_base: dh_base is given without a dh or mdh table")
    fails(["import-dh", "ur5", "-o", "OUT"], "ur5: no dh or mdh table")


def test_right_angles_are_exact():
    """alpha = pi/2 gives an exact 0 and 1 in M (a table's right angle, not 6e-17 off)."""
    model = rnea.from_dict({"dh": [{"alpha": "pi/2", "a": 0.5, "mass": 1.0}]}, "one.yaml")
    assert model.M[0, :3, :3].tolist() == [[1, 0, 0], [0, 0, -1], [0, 1, 0]]


def test_docs_example_is_the_toolbox_puma560():
    """The table in docs/robots.md loads as the toolbox's Puma560 (the rigid links, joint
    1's motor terms), {n+1} 0.1 m past the last DH frame."""
    text = (Path(__file__).resolve().parents[1] / "docs" / "robots.md").read_text()
    block = text.split("### DH tables", 1)[1].split("```yaml\n", 1)[1].split("```", 1)[0]
    model = rnea.parse_yaml(block, "robots.md")
    rigid = rnea.from_dict(description("puma560", False), "puma560.yaml")
    motor = rnea.from_dict(description("puma560", True), "puma560.yaml")
    np.testing.assert_allclose(model.M, rigid.M, rtol=0, atol=1e-12)
    np.testing.assert_allclose(model.A, rigid.A, rtol=0, atol=1e-12)
    assert np.array_equal(model.G, rigid.G)
    assert model.armature[0] == motor.armature[0]
    assert model.position_limit[0].tolist() == DATA["puma560"]["dh"][0]["qlim"]
    np.testing.assert_allclose(model.M_tip[:3, 3], rigid.M_tip[:3, 3] + [0, 0, 0.1], atol=1e-15)


def test_commands_take_a_table(workdir):
    """A table is a robot to every command: torques as the library's, and explain
    --symbolic's closed form (in numbers) that of the planar 2R arm."""
    sp = pytest.importorskip("sympy")
    Path("2r.yaml").write_text(yaml.safe_dump(planar_2r(False)))
    q, qd, qdd = np.array([[0.3, -1.1], [0.7, 0.4], [-0.9, 1.6]])
    Path("traj.csv").write_text(
        "q1,q2,qd1,qd2,qdd1,qdd2\n" + ",".join(repr(float(x)) for x in (*q, *qd, *qdd)) + "\n"
    )
    out = ok(["torques", "2r.yaml", "traj.csv"]).stdout.splitlines()
    assert out[0] == "tau1,tau2"
    expected = planar_2r_closed_form(q, qd, qdd, 0.7, 0.45, 1.3, 0.8, 9.81)
    np.testing.assert_allclose([float(x) for x in out[1].split(",")], expected, rtol=1e-12)
    text = ok(["explain", "2r.yaml", "--symbolic"]).stdout
    names = {f"{k}{j}": sp.Symbol(f"{k}{j}") for k in ("q", "qd", "qdd") for j in (1, 2)}
    at = {
        names[f"{k}{j + 1}"]: v[j] for k, v in (("q", q), ("qd", qd), ("qdd", qdd)) for j in (0, 1)
    }
    for j in (0, 1):
        line = next(x for x in text.splitlines() if x.startswith(f"tau{j + 1} = "))
        value = float(sp.sympify(line.split(" = ", 1)[1], locals=names).subs(at))
        assert value == pytest.approx(expected[j], rel=1e-9)


def csv_text(rows: list[dict], columns: list[str]) -> str:
    lines = [",".join(columns)]
    for r in rows:
        cells = (r.get(c) for c in columns)
        text = ("" if x is None else x if isinstance(x, str) else repr(float(x)) for x in cells)
        lines.append(",".join(text))
    return "\n".join(lines) + "\n"


def test_csv_tables(workdir):
    """A CSV table (standard DH in degrees with a blank line; modified DH with products of
    inertia) gives the same model as the YAML rows."""
    columns = ["name", "a", "alpha", "d", "theta", "mass", "com_x", "com_y", "com_z"]
    columns += ["Ixx", "Iyy", "Izz", "qlim_lower", "qlim_upper"]
    rows = []
    for r in DATA["puma560"]["dh"]:
        I = np.diagonal(r["inertia"])
        rows.append(
            {"a": r["a"], "alpha": round(np.degrees(r["alpha"])), "d": r["d"], "mass": r["mass"]}
            | dict(zip(("com_x", "com_y", "com_z"), r["com"]))
            | dict(zip(("Ixx", "Iyy", "Izz"), I))
            | dict(zip(("qlim_lower", "qlim_upper"), np.degrees(r["qlim"])))
        )
    text = csv_text(rows, columns).splitlines(True)
    Path("puma.csv").write_text("".join([*text[:3], "\n", *text[3:]]))
    ok(["import-dh", "puma.csv", "--degrees", "-o", "puma.yaml"])
    model = rnea.load_robot("puma.yaml")
    rigid = rnea.from_dict(description("puma560", False), "puma560.yaml")
    np.testing.assert_allclose(model.M, rigid.M, rtol=0, atol=1e-15)
    np.testing.assert_allclose(model.A, rigid.A, rtol=0, atol=1e-15)
    assert np.array_equal(model.G, rigid.G)
    np.testing.assert_allclose(model.position_limit, rigid.position_limit, rtol=1e-15)

    columns = ["type", "a", "alpha", "d", "theta", "mass", "com_x", "com_y", "com_z"]
    columns += ["Ixx", "Iyy", "Izz", "Ixy", "Iyz", "Ixz", "Jm", "G", "B", "Tc_pos", "Tc_neg"]
    rows = []
    for r in DATA["random_mdh"]["mdh"]:
        I = np.array(r["inertia"])
        six = (I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[1, 2], I[0, 2])
        rows.append(
            {k: r[k] for k in ("type", "a", "alpha", "d", "theta", "mass", "Jm", "G", "B")}
            | dict(zip(("com_x", "com_y", "com_z"), r["com"]))
            | dict(zip(("Ixx", "Iyy", "Izz", "Ixy", "Iyz", "Ixz"), six))
            | dict(zip(("Tc_pos", "Tc_neg"), r["Tc"]))
        )
    Path("arm.csv").write_text(csv_text(rows, columns))
    ok(["import-dh", "arm.csv", "--modified", "-o", "arm.yaml"])
    d = description("random_mdh", True)
    d.pop("dh_base")
    d.pop("dh_tool")
    for r in d["mdh"]:
        r.pop("qlim")
    expected = rnea.from_dict(d, "arm.yaml")
    got = rnea.load_robot("arm.yaml")
    for key in ("M", "A", "G", "armature", "viscous", "coulomb_pos", "coulomb_neg"):
        assert np.array_equal(getattr(got, key), getattr(expected, key)), key


BAD_CSV = [
    ("a,alpha,mass,wat\n0,0,1,2\n", [], "bad.csv: line 1, column 4: unknown column 'wat'"),
    ("a,alpha,mass\n0,0,1\n\n0,ninety,1\n", [], "bad.csv: line 4, column alpha: unknown name"),
    ("a,mass,com_x\n0,1,0\n0,1,x\n", [], "bad.csv: line 3, column com_x"),
    ("a,mass\n0,1\n0\n", [], "bad.csv: line 3: 1 cells for 2 columns"),
    ("a,mass,qlim_lower\n0,1,0\n", [], "bad.csv: line 1: give both qlim_lower and qlim_upper"),
    ("a\n0.3\n", [], "bad.csv: line 2: missing mass"),
    ("a,mass\n", [], "bad.csv: no rows after the header"),
]


@pytest.mark.parametrize(("text", "flags", "fragment"), BAD_CSV)
def test_bad_csv_is_one_line_naming_the_cell(fails, text, flags, fragment):
    Path("bad.csv").write_text(text)
    fails(["import-dh", "bad.csv", *flags, "-o", "OUT"], fragment)


def test_csv_flags_on_a_yaml_table(fails):
    Path("arm.yaml").write_text(yaml.safe_dump({"dh": [{"a": 0.3, "mass": 1.0}]}))
    fails(["import-dh", "arm.yaml", "--modified", "-o", "OUT"], "arm.yaml: --modified is for a CSV")


def test_mimic_row():
    """A row's mimic passes to its link: q2 = 2 q1 + 0.1 on the 2R arm has the closed
    form's torque tau1 + 2 tau2 (the generalised force of q1) there."""
    d = planar_2r(False)
    d["dh"][1]["mimic"] = {"joint": "j1", "multiplier": 2.0, "offset": 0.1}
    model = rnea.from_dict(d, "2r.yaml")
    q1, qd1, qdd1 = np.random.default_rng(3).uniform(-2, 2, (3, 5))
    tau = rnea.inverse_dynamics(model, q1[:, None], qd1[:, None], qdd1[:, None])
    t1, t2 = planar_2r_closed_form(
        (q1, 2 * q1 + 0.1), (qd1, 2 * qd1), (qdd1, 2 * qdd1), 0.7, 0.45, 1.3, 0.8, 9.81
    )
    np.testing.assert_allclose(tau[:, 0], t1 + 2 * t2, rtol=1e-12, atol=1e-12)


def test_mutated_tables_load_or_fail_in_one_line():
    """Tables with parts replaced, removed or added (numbers, lists, mappings, the other
    keys): a usable model or a one-line error."""
    from hypothesis import given
    from hypothesis import strategies as st
    from test_fuzz import FUZZ, _paths, parse_or_clean_error, values

    bases = [description(name, True) for name in ("puma560", "random_mdh")]
    words = st.sampled_from(["dh", "mdh", "dh_base", "dh_tool", "links", "tip", "type", "Tc"])

    @FUZZ
    @given(st.data())
    def run(data):
        d = yaml.safe_load(yaml.safe_dump(data.draw(st.sampled_from(bases))))
        for _ in range(data.draw(st.integers(1, 3))):
            path = data.draw(st.sampled_from([p for p in _paths(d) if p]))
            parent = d
            for k in path[:-1]:
                parent = parent[k]
            action = data.draw(st.sampled_from(["replace", "delete", "add"]))
            if action == "replace":
                parent[path[-1]] = data.draw(values)
            elif action == "delete":
                del parent[path[-1]]
            elif isinstance(parent, dict):
                parent[data.draw(words)] = data.draw(values)
        parse_or_clean_error(yaml.safe_dump(d, sort_keys=False))

    run()


@pytest.mark.parametrize(
    ("args", "target"),
    [(["check", "arm.yaml"], "arm.yaml"), (["import-dh", "arm.csv", "-o", "out.yaml"], "arm.csv")],
)
def test_mutated_files_on_the_command_line(tmp_path, args, target):
    """check on a mutated table YAML, import-dh on a mutated CSV table: exit 0 or one
    ``rnea: error:`` line (warnings aside), no traceback, no file changed."""
    import itertools

    from hypothesis import given, settings
    from hypothesis import strategies as st
    from test_fuzz import FUZZ, check_mutated_run

    originals = {
        "arm.yaml": PUMA_TEXT.encode(),
        "arm.csv": b"name,a,alpha,d,mass,com_x,Ixx,Iyy,Izz,Jm,G,Tc_pos,Tc_neg\n"
        b"s,0,pi/2,0.6,1,0.1,0.01,0.02,0.02,2e-4,-60,0.3,-0.4\n"
        b"e,0.4,0,0,2.5,-0.2,0.01,0.05,0.05,,,,\n",
    }
    counter = itertools.count()

    @settings(FUZZ, max_examples=40)
    @given(st.data())
    def run(data):
        work = tmp_path / f"case{next(counter)}"
        check_mutated_run(data, work, originals, target, args, warnings_allowed=True)

    run()
    assert next(counter) >= 40
