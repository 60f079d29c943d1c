"""rnea excite on robots with mimic joints (the independent joints excited, the regressor
of the coordinates); ball joints in test_excite_ball.py.

Reference: the same arm without its mimic keys (five independent joints), its regressor
at the kernel rows mapped by hand (q_j = a q_m + b along the chain j2 -> j3 -> j5) and
summed into the masters' rows by hand (P^T Y, P the multipliers), the condition number
computed here by an SVD as identify defines it.
"""

from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import read_csv, rnea_cli

import rnea
from rnea.jobs import excite as ex

pytest.importorskip("scipy")

DATA = Path(__file__).resolve().parent / "data"
ARM = DATA / "mimic-arm.yaml"
# mimic-arm: j3 = -0.5 j2 + 0.02, j5 = 2 j3 - 0.1 = -j2 - 0.06; coordinates j1, j2, j4.
KERNEL_OF = [0, 1, 3]


def _kernel_rows(q, qd, qdd):
    """Hand-mapped (N, 5) kernel rows of mimic-arm's coordinates (N, 3)."""

    def full(x, shift):
        out = np.zeros((x.shape[0], 5))
        out[:, KERNEL_OF] = x
        out[:, 2] = -0.5 * x[:, 1] + (0.02 if shift else 0.0)
        out[:, 4] = 2.0 * out[:, 2] - (0.1 if shift else 0.0)
        return out

    return full(q, True), full(qd, False), full(qdd, False)


def _without_mimics(tmp_path) -> rnea.Model:
    doc = yaml.safe_load(ARM.read_text())
    for link in doc["links"]:
        link.pop("mimic", None)
    path = tmp_path / "arm-free.yaml"
    path.write_text(yaml.safe_dump(doc))
    return rnea.load_robot(str(path))


def _condition(W) -> tuple[float, int]:
    W = W / np.linalg.norm(W, axis=0)
    s = np.linalg.svd(W, compute_uv=False)
    r = int((s > ex.RCOND * s[0]).sum())
    return float(s[0] / s[r - 1]), r


def test_excite_a_mimic_robot_against_the_arm_without_mimics(tmp_path):
    model = rnea.load_robot(str(ARM))
    limits = ex.joint_limits(model, "-1:1,-0.8:0.8,-1.2:1", "2", "6")
    res = ex.excite(model, harmonics=3, f_base=0.2, rate=50, limits=limits, maxiter=40)
    assert res.q.shape == (251, 3)
    assert res.condition < res.start_condition
    # Inside the independent joints' limits; the rows' rates the series' (exact).
    assert (res.q >= limits.lower).all()
    assert (res.q <= limits.upper).all()
    assert np.abs(res.qd).max(axis=0).max() <= 2.0
    np.testing.assert_allclose(np.gradient(res.q, res.t, axis=0)[5:-5], res.qd[5:-5], atol=2e-2)
    # The condition number from the free arm's regressor, mapped by hand.
    free = _without_mimics(tmp_path)
    qk, qdk, qddk = _kernel_rows(res.q, res.qd, res.qdd)
    Yk = rnea.regressor(free, qk, qdk, qddk)  # (N, 5, 50)
    P = np.zeros((5, 3))
    P[KERNEL_OF, [0, 1, 2]] = 1.0
    P[2, 1], P[4, 1] = -0.5, -1.0
    Yu = np.einsum("kv,nkp->nvp", P, Yk).reshape(-1, Yk.shape[2])
    keep = np.linalg.norm(Yu, axis=0) > 1e-13 * np.linalg.norm(Yu, axis=0).max()
    cond, rank = _condition(Yu[:, keep])
    assert rank == res.shape.rank
    assert res.condition == pytest.approx(cond, rel=1e-6)
    # The mimics' torques are in their masters': the kernel arm's torques, summed by P^T.
    tau = rnea.inverse_dynamics(model, res.q[::25], res.qd[::25], res.qdd[::25])
    tau_free = rnea.inverse_dynamics(free, qk[::25], qdk[::25], qddk[::25])
    np.testing.assert_allclose(tau, tau_free @ P, rtol=1e-9, atol=1e-9)


def test_a_mimic_joints_own_limits_narrow_its_masters(tmp_path):
    doc = yaml.safe_load(ARM.read_text())
    limits = {"j1": [-1, 1], "j2": [-1, 1], "j3": [-0.2, 0.3], "j4": [-0.5, 0.5], "j5": [-9, 9]}
    for link in doc["links"]:
        link["position_limit"] = limits[link["joint"]]
        link["velocity_limit"] = 0.5 if link["joint"] == "j3" else 3.0
    path = tmp_path / "arm-limits.yaml"
    path.write_text(yaml.safe_dump(doc))
    model = rnea.load_robot(str(path))
    got = ex.joint_limits(model)
    # j3 = -0.5 j2 + 0.02 in [-0.2, 0.3]: j2 in [-0.56, 0.44]; |qd3| = 0.5 |qd2| <= 0.5.
    np.testing.assert_allclose(got.lower, [-1, -0.56, -0.5])
    np.testing.assert_allclose(got.upper, [1, 0.44, 0.5])
    np.testing.assert_allclose(got.qd, [3, 1, 3])
    assert any("j2's position limit narrowed" in n and "j3" in n for n in got.notes)
    # Given limits are the independent joints' as given (one per coordinate).
    given = ex.joint_limits(model, "-1:1", "2", "5")
    np.testing.assert_allclose(given.lower, [-1, -1, -1])
    with pytest.raises(rnea.RneaError, match="or 3 of them"):
        ex.joint_limits(model, "-1:1,-1:1,-1:1,-1:1,-1:1")
    res = ex.excite(model, harmonics=2, f_base=0.5, rate=40, limits=got, maxiter=10)
    qk = _kernel_rows(res.q, res.qd, res.qdd)[0]
    assert (qk[:, 2] >= -0.2).all()
    assert (qk[:, 2] <= 0.3).all()


def test_cli_excite_a_mimic_robot_then_torques(workdir):
    args = ["excite", ARM, "-o", "x.csv", "--harmonics", "2", "--rate", "20"]
    result = rnea_cli(*args, "--q-limits", "-1:1", "--qd-limits", "2", "--qdd-limits", "5")
    assert "condition number" in result.stderr
    header, rows = read_csv("x.csv")
    assert header == ["t"] + [f"{g}{i}" for g in ("q", "qd", "qdd") for i in (1, 2, 3)]
    rnea_cli("torques", ARM, "x.csv", "-o", "tau.csv")
    model = rnea.load_robot(str(ARM))
    want = rnea.inverse_dynamics(model, rows[:, 1:4], rows[:, 4:7], rows[:, 7:10])
    np.testing.assert_allclose(read_csv("tau.csv")[1][:, 1:], want, rtol=1e-9, atol=1e-9)
