"""What ``rnea identify`` writes says what it is: the robot file's header names the fit,
not the prior's import (whose frames were at the centres of mass), and the report's list
of parameters not identified does not claim they kept the prior's values (they move with
the identified combinations they enter)."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import invoke, write_log

import rnea


def _log(path, rows=1500, seed=3):
    model = rnea.load_robot("ur5")
    n = model.n
    rng = np.random.default_rng(seed)
    t = np.arange(rows) * 0.01
    a, f, p = rng.uniform(0.3, 1, n), rng.uniform(0.1, 0.6, n), rng.uniform(0, 6, n)
    w = 2 * np.pi * f
    q = a * np.sin(w * t[:, None] + p)
    qd = a * w * np.cos(w * t[:, None] + p)
    qdd = -a * w * w * np.sin(w * t[:, None] + p)
    tau = rnea.inverse_dynamics(model, q, qd, qdd)
    tau += 0.01 * np.sqrt((tau**2).mean()) * rng.standard_normal(tau.shape)
    write_log(path, t, q, qd, qdd, tau, fmt="%.12g")


def test_the_identified_robots_header_and_the_reports_unidentified_list(tmp_path):
    log = tmp_path / "log.csv"
    _log(log)
    out, rep = tmp_path / "id.yaml", tmp_path / "r.md"
    result = invoke(["identify", "ur5", str(log), "-o", str(out), "--report", str(rep)])
    assert result.exit_code == 0, result.output
    head = [ln for ln in out.read_text().splitlines() if ln.startswith("#")]
    text = " ".join(head)
    assert "rnea identify" in text, head
    assert "log.csv" in text, head
    assert "import-urdf" not in text, head
    assert "origin at the centre of mass" not in text, head
    # The file still loads to the parameters the report gives.
    assert rnea.load_robot(str(out)).n == 6
    md = rep.read_text()
    assert "## Not identified (the prior's values)\n" not in md
    assert "## Not identified (the prior's values in the directions the logs do not excite)" in md


def test_a_fit_that_cannot_be_written_names_the_link_and_the_weight(tmp_path):
    """--prior-weight 0 leaves the directions the log does not excite free: on the real
    TIAGo log a link's mass goes to about zero with its centre of mass 1e9 m away. The
    failure names the link and the advice the weight."""
    import json

    import pytest
    from test_identify_consistent import TIAGO, tiago_log

    if not TIAGO.is_dir():
        pytest.skip("needs ../shared/data/tiago-identification")
    log = tiago_log(tmp_path / "tiago.csv")
    args = [
        "identify",
        str(TIAGO / "tiago_48_schunk.urdf"),
        str(log),
        "--tip",
        "arm_7_link",
        "--lock-off-chain",
        "--derive",
        "--derive-method",
        "spline",
        "--derive-window",
        "0.1s",
        "--friction",
        "--prior-weight",
        "0",
        "-o",
        str(tmp_path / "id.yaml"),
        "--report",
        str(tmp_path / "r.json"),
    ]
    result = invoke(args)
    assert result.exit_code == 1
    assert not (tmp_path / "id.yaml").exists()
    d = json.loads((tmp_path / "r.json").read_text())
    assert d["status"] == "failed", d["failure"]
    assert "links[" in d["failure"], d["failure"]
    assert any("--prior-weight" in a and "> 0" in a for a in d["advice"]), d["advice"]


def _tree():
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).parent))
    from tree_models import random_tree

    return random_tree(32, 5).model()  # revolute and prismatic joints, frames off the CoM


def _frame_poses(model, q):
    """Per named frame, its pose (N, 4, 4) in {0} along q; and the tip's."""
    from rnea.io.loads import link_poses

    R, p = link_poses(model, q)
    T = np.zeros((*R.shape[:2], 4, 4))
    T[..., :3, :3], T[..., :3, 3], T[..., 3, 3] = R, p, 1.0
    out = {f.name: (T[:, f.parent] if f.parent >= 0 else np.eye(4)) @ f.M for f in model.frames}
    out["tip"] = T[:, model.tip_link] @ np.linalg.inv(model.T_tip_n)
    return out


@pytest.mark.parametrize("robot", ["ur5", "panda", "tree"])
def test_the_written_robots_frames_are_at_the_identified_centres_of_mass(tmp_path, robot):
    """Each link's frame moves to its identified centre of mass: the robot loads without a
    warning, its G are block-diagonal, and it gives the torques of the fitted parameters
    (in the prior's frames) on random states; the tip and the named frames stay put."""
    import json

    from test_identify import measured_log, perturbed

    from rnea.jobs import identify as ident
    from rnea.kernel import regressor as reg

    truth = _tree() if robot == "tree" else rnea.load_robot(robot)
    prior = perturbed(truth, 5)
    path, *_ = measured_log(tmp_path / "log.csv", truth, rows=3001, seed=4)
    out, rep = tmp_path / "id.yaml", tmp_path / "r.json"
    result = ident.identify(prior, path, str(out), report=str(rep))
    model = rnea.load_robot(str(out))
    assert model.warnings == (), model.warnings
    check = invoke(["check", str(out)])
    assert check.exit_code == 0, check.output
    assert "centre of mass" not in check.output, check.output
    np.testing.assert_allclose(model.G[:, :3, 3:], 0.0, atol=1e-12)
    pi = result.parameters
    for j, c in enumerate(ident.com_shifts(prior, pi)):  # where each frame went
        c = np.zeros(3) if c is None else c
        np.testing.assert_allclose(
            model.M[j][:3, 3], (prior.M[j] @ np.append(c, 1))[:3], atol=1e-12
        )
        np.testing.assert_allclose(model.M[j][:3, :3], prior.M[j][:3, :3], atol=1e-15)
    rng = np.random.default_rng(0)
    q, qd, qdd = (rng.uniform(-1.5, 1.5, (50, truth.n)) for _ in range(3))
    want = reg.regressor(prior, q, qd, qdd) @ pi + reg.known_joint_torques(prior, qd, qdd, False)
    got = rnea.inverse_dynamics(model, q, qd, qdd)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-9 * np.abs(want).max())
    np.testing.assert_allclose(
        reg.parameters(model, frames=prior.M), pi, rtol=0, atol=1e-12 * np.abs(pi).max()
    )
    for name, T in _frame_poses(prior, q).items():
        np.testing.assert_allclose(_frame_poses(model, q)[name], T, atol=1e-12, err_msg=name)
    d = json.loads(rep.read_text())  # the report's parameters stay in the prior's frames
    np.testing.assert_array_equal([d["parameters"][k] for k in d["parameters"]], pi)
    assert sorted(d["frames"]["moved"]) == sorted(
        prior.link_names[j] for j, c in enumerate(ident.com_shifts(prior, pi)) if c is not None
    )


def test_a_link_of_about_zero_mass_keeps_its_frame():
    from rnea.jobs import identify as ident
    from rnea.kernel import regressor as reg

    model = rnea.load_robot("planar-2r")
    pi = reg.parameters(model)
    pi[10:20] = [1e-14, 1e-15, 0, 0, 1e-3, 0, 1e-3, 0, 0, 1e-3]  # link 2: no mass to speak of
    T = np.eye(4)
    T[0, 3] = 0.1
    pi[:10] = reg.transform_parameters(pi[:10], T)  # link 1: its centre of mass at x 0.1 m
    shifts = ident.com_shifts(model, pi)
    np.testing.assert_allclose(shifts[0], [0.1, 0.0, 0.0])
    assert shifts[1] is None
    assert ident.massless_links(model, pi) == [1]
    d = ident.identified_description(model, pi, False, [])
    np.testing.assert_array_equal(d["links"][1]["M"], model.M[1])
    np.testing.assert_allclose(
        d["links"][0]["M"], model.M[0] @ [[1, 0, 0, 0.1], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
    )
    header = " ".join(ident.identified_header(model, ["log.csv"], [1]).split())
    assert f"{model.link_names[1]}, of identified mass about zero" in header, header
