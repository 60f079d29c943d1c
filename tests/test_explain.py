"""rnea explain: the walk through one row is the kernel's numbers, term by term.

References: the dump tables of `rnea torques --dump-dir` for the same row (the numbers must
be the same), the sums of the printed terms (they must give the printed V, Vdot, F), and the
seed's hand-derived planar-2R expressions for V_2, Vdot_1 and F_2 (NOTES.md). Its tables
stay aligned whatever the joint names and the numbers' widths.
"""

from __future__ import annotations

import re

import numpy as np
import pytest
from conftest import invoke, named_robot, read_csv, trajectory_text

import rnea
from rnea.explain.explain import explain_row, format_explanation


def parse_blocks(text):
    """{'V_1': (terms (k, 6), sum (6,)), 'Vdot_1': ..., 'F_1': ...} from explain's output."""
    blocks, terms = {}, []
    for line in text.splitlines():
        if line[:2] in ("  ", "+ ") and re.match(r"^[ +] (Ad_|A_\d+ qdd?_|ad_|G_|-ad_|-Ad_)", line):
            terms.append([float(x) for x in line[2:].split()[-6:]])
        elif line.startswith("= "):
            tokens = line.split()
            blocks[tokens[1]] = (np.array(terms), np.array([float(x) for x in tokens[2:8]]))
            terms = []
    return blocks


def parse_transforms(text, n):
    """The forward pass's T_{i,i-1} (3, 4) per link, as printed."""
    lines = text.splitlines()
    out = []
    for i in range(1, n + 1):
        k = next(
            j
            for j, line in enumerate(lines)
            if line.strip().startswith(f"T_{{{i},{i - 1}}} ") and "exp" not in line
        )
        rows = [lines[k].split()[-4:], lines[k + 1].split(), lines[k + 2].split()]
        out.append(np.array(rows, dtype=float))
    return out


@pytest.mark.parametrize(("robot", "row"), [("mr-3link", 7), ("planar-2r", 1), ("planar-2r", 12)])
def test_explain_numbers_equal_the_dump(workdir, robot, row):
    model = rnea.load_robot(robot)
    text = trajectory_text(model, rows=12, seed=3)
    # A tip wrench makes the backward pass's first term non-zero.
    lines = text.splitlines()
    rng = np.random.default_rng(5)
    lines[0] += ",ftip_mx,ftip_my,ftip_mz,ftip_fx,ftip_fy,ftip_fz"
    lines[1:] = [
        ln + "," + ",".join(repr(float(x)) for x in rng.normal(size=6)) for ln in lines[1:]
    ]
    (workdir / "traj.csv").write_text("\n".join(lines) + "\n")
    assert (
        invoke(["torques", robot, "traj.csv", "-o", "tau.csv", "--dump-dir", "dump"]).exit_code == 0
    )
    result = invoke(["explain", robot, "traj.csv", "--row", row, "--precision", 17])
    assert result.exit_code == 0, result.output
    out = result.stdout
    n = model.n
    k = row - 1
    dumps = {
        name: read_csv(workdir / "dump" / f"{name}.csv")[1][k, 1:].reshape(n, -1)
        for name in ("twists", "accelerations", "wrenches", "transforms")
    }
    blocks = parse_blocks(out)
    for i in range(1, n + 1):
        for label, dump in (("V", "twists"), ("Vdot", "accelerations"), ("F", "wrenches")):
            terms, total = blocks[f"{label}_{i}"]
            # The printed sum is the dumped quantity, digit for digit ...
            assert np.array_equal(total, dumps[dump][i - 1]), (label, i)
            # ... and the printed terms add up to it (to round-off).
            assert terms.shape[0] == (2 if label == "V" else 3)
            scale = max(1.0, np.abs(terms).max())
            assert np.allclose(terms.sum(axis=0), total, rtol=0, atol=1e-13 * scale)
    for i, T in enumerate(parse_transforms(out, n)):
        assert np.array_equal(T, dumps["transforms"][i].reshape(3, 4))
    tau = read_csv(workdir / "tau.csv")[1][k, 1:]
    printed = [float(m) for m in re.findall(r"tau_\d+ = F_\d+ \. A_\d+ = (\S+)", out)]
    assert np.array_equal(printed[::-1], tau)  # the backward pass prints link n first
    result_line = out.rstrip().splitlines()[-1].split()
    assert np.array_equal([float(x) for x in result_line[:n]], tau)
    assert out.splitlines()[0].endswith(f"row {row} of traj.csv, t = {k * 0.01:g} s")


def test_the_terms_add_up_in_the_library():
    model = rnea.load_robot("mr-3link")
    rng = np.random.default_rng(11)
    for _ in range(5):
        q, qd, qdd = rng.normal(size=(3, model.n))
        ftip = rng.normal(size=6)
        ex = explain_row(model, q, qd, qdd, ftip)
        r = rnea.newton_euler(model, q, qd, qdd, ftip)
        for s in ex.forward:
            j = s.i - 1
            assert np.array_equal(s.V, r.V[j])
            assert np.array_equal(s.Vdot, r.Vdot[j])
            assert np.allclose(s.Ad_V + s.A_qd, s.V, rtol=1e-13, atol=1e-13)
            assert np.allclose(s.Ad_Vdot + s.bracket + s.A_qdd, s.Vdot, rtol=1e-13, atol=1e-12)
        assert np.array_equal(ex.forward[0].Ad_V, np.zeros(6))
        for s in ex.backward:
            j = s.i - 1
            assert np.array_equal(s.F, r.F[j])
            assert np.allclose(s.Ad_F + s.G_Vdot + s.coriolis, s.F, rtol=1e-13, atol=1e-12)
            assert s.tau == pytest.approx(s.F @ model.A[j], rel=1e-13, abs=1e-13)
        assert [s.i for s in ex.backward] == list(range(model.n, 0, -1))
        assert np.array_equal(ex.tau, rnea.inverse_dynamics(model, q, qd, qdd, ftip))


def test_planar_2r_matches_the_seed_by_hand():
    """The seed's own V_2, Vdot_1, Vdot_2 and F_2 for point masses, gravity along -y."""
    model = rnea.load_robot("planar-2r")
    L1, L2, m2, g = 1.0, 0.8, 1.5, 9.81
    q1, q2, qd1, qd2, qdd1, qdd2 = np.random.default_rng(2).uniform(-2, 2, 6)
    ex = explain_row(model, [q1, q2], [qd1, qd2], [qdd1, qdd2])
    s2, c2 = np.sin(q2), np.cos(q2)
    s12, c12 = np.sin(q1 + q2), np.cos(q1 + q2)
    f1, f2 = ex.forward
    assert np.allclose(f1.V, [0, 0, qd1, 0, L1 * qd1, 0])
    assert np.allclose(f1.Vdot, [0, 0, qdd1, g * np.sin(q1), g * np.cos(q1) + L1 * qdd1, 0])
    assert np.allclose(f2.V, [0, 0, qd1 + qd2, L1 * s2 * qd1, (L2 + L1 * c2) * qd1 + L2 * qd2, 0])
    assert np.allclose(
        f2.Vdot,
        [
            0,
            0,
            qdd1 + qdd2,
            g * s12 + L1 * c2 * qd1 * qd2 + L1 * s2 * qdd1,
            g * c12 - L1 * s2 * qd1 * qd2 + (L2 + L1 * c2) * qdd1 + L2 * qdd2,
            0,
        ],
    )
    b2 = ex.backward[0]
    assert np.allclose(
        b2.F,
        [
            0,
            0,
            0,
            m2 * (g * s12 - L1 * c2 * qd1**2 - L2 * (qd1 + qd2) ** 2 + L1 * s2 * qdd1),
            m2 * (g * c12 + L1 * s2 * qd1**2 + (L2 + L1 * c2) * qdd1 + L2 * qdd2),
            0,
        ],
    )


def test_inline_values_default_to_rest(workdir):
    # At q = 0, at rest: tau1 = (m1 + m2) g L1 + m2 g L2, tau2 = m2 g L2 (seed's model).
    result = invoke(["explain", "planar-2r", "--q", "0,0"])
    assert result.exit_code == 0, result.output
    last = result.stdout.rstrip().splitlines()[-1].split()
    assert float(last[0]) == pytest.approx(3.5 * 9.81 + 1.5 * 9.81 * 0.8, rel=1e-5)
    assert float(last[1]) == pytest.approx(1.5 * 9.81 * 0.8, rel=1e-5)
    assert "N m, N m" in result.stdout
    result = invoke(
        [
            "explain",
            "mr-3link",
            "--q",
            "0.1 0.2 0.3",
            "--qd",
            "1,2,3",
            "--qdd=-1,0,1",
            "--ftip",
            1,
            2,
            3,
            4,
            5,
            6,
        ]
    )
    assert result.exit_code == 0, result.output
    model = rnea.load_robot("mr-3link")
    tau = rnea.inverse_dynamics(model, [0.1, 0.2, 0.3], [1, 2, 3], [-1, 0, 1], [1, 2, 3, 4, 5, 6])
    last = result.stdout.rstrip().splitlines()[-1].split()
    assert np.allclose([float(x) for x in last[:3]], tau, rtol=1e-5)


def test_layout_is_aligned_and_names_units():
    model = rnea.load_robot("mr-3link")
    text = format_explanation(explain_row(model, [0.1, 0.2, 0.3], [1, 2, 3], [3, 2, 1]))
    lines = text.splitlines()
    for unit in ("rad/s, m/s", "rad/s^2, m/s^2", "N m, N", "p [m]", "rad, rad/s, rad/s^2"):
        assert unit in text
    headers = [ln for ln in lines if ln.split()[:2] == ["wx", "wy"]]
    sums = [ln for ln in lines if ln.startswith("= ")]
    assert headers
    assert len(sums) == 3 * model.n
    # Every number column ends under its header: the rows of a block are one width.
    width = len(headers[0].rstrip())
    for ln in lines:
        if ln[:2] in ("= ", "+ ") or re.match(r"^  (Ad_|A_\d)", ln):
            body = ln[:width] if ln.startswith("= ") else ln
            assert len(body.rstrip()) == width, ln
            assert ln[width : width + 1] in ("", " "), ln
    assert max(len(ln) for ln in lines) <= 130


def test_joint_terms_are_shown_and_summed(workdir):
    (workdir / "arm.yaml").write_text("""
name: arm
links:
  - M: [[1, 0, 0, 0.5], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
    S: [0, 0, 1, 0, 0, 0]
    mass: 1.0
    inertia: [0.01, 0.01, 0.01]
    armature: 0.2
    viscous: 0.3
    coulomb: 0.4
""")
    (workdir / "traj.csv").write_text("q1,qd1,qdd1\n0.3,0.02,1.5\n")
    assert invoke(["torques", "arm.yaml", "traj.csv", "-o", "tau.csv"]).exit_code == 0
    result = invoke(["explain", "arm.yaml", "traj.csv", "--row", 1, "--precision", 17])
    assert "JOINT TERMS" in result.stdout
    tau = read_csv(workdir / "tau.csv")[1][0]
    assert float(result.stdout.rstrip().splitlines()[-1].split()[0]) == tau[0]


@pytest.mark.parametrize(
    ("args", "fragments"),
    [
        (
            ["explain", "planar-2r", "traj.csv", "--row", 99],
            ["traj.csv", "--row 99", "5 data rows"],
        ),
        (["explain", "planar-2r", "traj.csv", "--row", 0], ["counts data rows from 1"]),
        (["explain", "planar-2r", "traj.csv"], ["--row K"]),
        (["explain", "planar-2r"], ["nothing to explain"]),
        (["explain", "planar-2r", "--q", "1,2,3"], ["--q", "expected 2 numbers", "got 3"]),
        (["explain", "planar-2r", "--q", "1,x"], ["--q", "expected 2 numbers"]),
        (["explain", "planar-2r", "--qd", "1,2"], ["need --q"]),
        (["explain", "planar-2r", "traj.csv", "--row", 1, "--q", "1,2"], ["not both"]),
        (["explain", "planar-2r", "--q", "1,2", "--latex"], ["--latex goes with --symbolic"]),
        (["explain", "planar-2r", "--symbolic", "traj.csv"], ["--symbolic takes no TRAJ"]),
        (["explain", "planar-2r", "missing.csv", "--row", 1], ["missing.csv"]),
    ],
)
def test_bad_requests_are_one_line(fails, workdir, args, fragments):
    (workdir / "traj.csv").write_text(trajectory_text(rnea.load_robot("planar-2r"), rows=5))
    fails(args, *fragments)


# ---------------------------------------------------------------------------------------
# A floating base: the base is link 0, its residual the first six "torques"


def floating_case(tmp_path, seed=4, n=5, N=3):
    import sys
    from pathlib import Path

    import yaml

    sys.path.insert(0, str(Path(__file__).parent))
    from floating_models import floating_tree_dict, random_base, random_pose
    from test_floating_cli import table
    from tree_models import random_tree

    d = floating_tree_dict(random_tree(seed, n), random_base(seed))
    d["links"][1]["armature"] = 0.3  # a joint term too
    path = tmp_path / "floating.yaml"
    path.write_text(yaml.safe_dump(d))
    model = rnea.load_robot(str(path))
    rng = np.random.default_rng(seed)
    base = rnea.BaseState(random_pose(rng, N), rng.normal(0, 1, (N, 6)), rng.normal(0, 2, (N, 6)))
    q, qd, qdd = (rng.uniform(-1.5, 1.5, (N, n)) for _ in range(3))
    f = rng.normal(0, 5, (N, 3))
    extra = {f"g_f{c}": f[:, k] for k, c in enumerate("xyz")}
    traj = table(tmp_path / "in.csv", base, q, qd, qdd, extra, seed)
    return model, path, traj, base, q, qd, qdd


def test_explain_a_floating_base_equals_torques(tmp_path):
    """Every row: explain's result line (base_mx..base_fz, tau1..taun) equals rnea torques'
    output for that row at the printed precision, with a load on the base and one on a
    link; the printed terms add up (the base's Vdot_0 and its F_0 = residual among them),
    and the base's V_0 and F_0 equal the dump's link 0."""
    model, robot, traj, base, _q, _qd, _qdd = floating_case(tmp_path)
    loads = ["--load", f"g={model.base_name}"]
    out = tmp_path / "tau.csv"
    r = invoke(["torques", robot, traj, "-o", out, "--dump-dir", tmp_path / "d", *loads])
    assert r.exit_code == 0, r.output
    header, tau = read_csv(out)
    _, V = read_csv(tmp_path / "d" / "twists.csv")
    _, F = read_csv(tmp_path / "d" / "wrenches.csv")
    for row in (1, 2, 3):
        r = invoke(["explain", robot, traj, "--row", row, "--precision", 17, *loads])
        assert r.exit_code == 0, r.output
        text = r.stdout
        lines = text.splitlines()
        k = lines.index(next(x for x in lines if x.startswith("Result")))
        assert lines[k + 1].split() == header[1:]
        got = np.array([float(x) for x in lines[k + 2].split()[: len(header) - 1]])
        assert np.allclose(got, tau[row - 1, 1:], rtol=1e-14, atol=1e-12), (got, tau[row - 1])
        blocks = parse_blocks(text)
        for name, (terms, total) in blocks.items():
            if len(terms):
                assert np.allclose(terms.sum(axis=0), total, atol=1e-9), name
        assert np.allclose(blocks["F_0"][1], F[row - 1, 1:7], atol=1e-11)
        assert np.allclose(blocks["V_0"][1], V[row - 1, 1:7], atol=1e-14)
        assert "residual" in text
        # Vdot_0 = dV_b/dt + (0, -R_sb^T gravity), the terms as printed.
        k = next(j for j, x in enumerate(lines) if x.startswith("  dV_b/dt"))
        dv, g = (np.array([float(x) for x in lines[k + j].split()[-6:]]) for j in range(2))
        vd0 = np.array([float(x) for x in lines[k + 2].split()[2:8]])
        assert lines[k + 2].split()[:2] == ["=", "Vdot_0"]
        assert np.allclose(dv, base.dtwist[row - 1], atol=1e-14)
        assert np.allclose(dv + g, vd0, atol=1e-12)


def test_explain_row_floating_in_the_library(tmp_path):
    """explain_row's tau (6 + n) is rnea.inverse_dynamics with the same base state."""
    model, _robot, _traj, base, q, qd, qdd = floating_case(tmp_path, seed=6, n=7)
    for r in range(3):
        b = rnea.BaseState(base.pose[r], base.twist[r], base.dtwist[r])
        ex = explain_row(model, q[r], qd[r], qdd[r], base=b)
        ref = rnea.inverse_dynamics(model, q[r], qd[r], qdd[r], base=b)
        assert np.allclose(ex.tau, ref, rtol=1e-13, atol=1e-12)
        assert np.allclose(ex.base_backward.F, ref[:6], atol=1e-11)
        text = format_explanation(ex, 8)
        assert "base_mx" in text


def test_explain_floating_inline_or_symbolic_is_refused(tmp_path):
    from conftest import assert_one_line_error

    _model, robot, *_ = floating_case(tmp_path)
    assert_one_line_error(invoke(["explain", robot, "--q", "0,0,0,0,0"]), "floating base", "--row")
    assert_one_line_error(invoke(["explain", robot, "--symbolic"]), "floating base")


# ---------------------------------------------------------------------------------------
# Aligned whatever the names


def test_explain_joint_table_is_aligned_for_long_names(workdir):
    names = ["shoulder_pan_joint_with_a_very_long_name", "j2", "elbow"]
    robot = named_robot(workdir, names)
    result = invoke(["explain", robot, "--q", "0.1,0.2,0.3"])
    assert result.exit_code == 0, result.stderr
    lines = result.stdout.splitlines()
    start = lines.index("Joint inputs") + 1
    table = lines[start : start + 4]
    kind_at = table[0].index("kind")
    for row in table[1:]:
        assert row[kind_at - 1] == " ", row
        assert row[kind_at:].split()[0] in ("revolute", "prismatic"), row
    ends = {len(row.rsplit("   ", 1)[0]) for row in table[1:]}
    assert len(ends) == 1


def test_explain_numbers_never_touch(workdir):
    robot = named_robot(workdir, ["a", "b", "c"])
    small = ",".join(["-1.2345678e-100"] * 3)
    result = invoke(["explain", robot, "--q", small, "--qd", small, "--qdd", small])
    assert result.exit_code == 0
    assert "-1.23457e-100 -1.23457e-100" in result.stdout
    assert "e-100-" not in result.stdout
