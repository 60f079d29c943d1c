"""What ``rnea identify`` writes says what it is: the robot file's header names the fit,
not the prior's import (whose frames were at the centres of mass), and the report's list
of parameters not identified does not claim they kept the prior's values (they move with
the identified combinations they enter)."""

from __future__ import annotations

import numpy as np
from conftest import invoke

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
    tau += 0.01 * np.sqrt((tau ** 2).mean()) * rng.standard_normal(tau.shape)
    names = (["t"] + [f"{g}{i}" for g in ("q", "qd", "qdd") for i in range(1, n + 1)]
             + [f"tau_meas{i}" for i in range(1, n + 1)])
    np.savetxt(path, np.column_stack([t, q, qd, qdd, tau]), delimiter=",",
               header=",".join(names), comments="", fmt="%.12g")


def test_the_identified_robots_header_and_the_reports_unidentified_list(tmp_path):
    log = tmp_path / "log.csv"
    _log(log)
    out, rep = tmp_path / "id.yaml", tmp_path / "r.md"
    result = invoke(["identify", "ur5", str(log), "-o", str(out), "--report", str(rep)])
    assert result.exit_code == 0, result.output
    head = [ln for ln in out.read_text().splitlines() if ln.startswith("#")]
    text = " ".join(head)
    assert "rnea identify" in text and "log.csv" in text, head
    assert "import-urdf" not in text and "origin at the centre of mass" not in text, head
    # The file still loads to the parameters the report gives.
    assert rnea.load_robot(str(out)).n == 6
    md = rep.read_text()
    assert "## Not identified (the prior's values)\n" not in md
    assert "## Not identified (the prior's values in the directions the logs do not " \
           "excite)" in md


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
    args = ["identify", str(TIAGO / "tiago_48_schunk.urdf"), str(log), "--tip", "arm_7_link",
            "--lock-off-chain", "--derive", "--derive-method", "spline", "--derive-window",
            "0.1s", "--friction", "--prior-weight", "0", "-o", str(tmp_path / "id.yaml"),
            "--report", str(tmp_path / "r.json")]
    result = invoke(args)
    assert result.exit_code == 1 and not (tmp_path / "id.yaml").exists()
    d = json.loads((tmp_path / "r.json").read_text())
    assert d["status"] == "failed" and "links[" in d["failure"], d["failure"]
    assert any("--prior-weight" in a and "> 0" in a for a in d["advice"]), d["advice"]
