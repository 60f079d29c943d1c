"""Contacts in the reports: ``rnea stats`` per-contact figures of a torques table with
contact wrench columns (``NAME_fx..`` after the base residual), against numpy on the
table's columns, across chunks."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))
from conftest import invoke, write_csv
from test_external_loads import BIPED, Walk, measured_walk

import rnea
from rnea.io import reader
from rnea.jobs import stats as job

WRENCH = ("mx", "my", "mz", "fx", "fy", "fz")


def contact_table(path, N, seed):
    """A torques table as rnea torques --contact writes it: t, base_*, a point contact lf
    (force), a surface contact rs (force, moment), tau1..3, residual_*, contact_ok; each
    contact off (all zero) on some rows. Returns {column: values}."""
    rng = np.random.default_rng(seed)
    cols = {"t": np.arange(N) * 0.002}
    cols.update({f"base_{c}": rng.normal(size=N) for c in WRENCH})
    for name, moment in (("lf", False), ("rs", True)):
        on = rng.random(N) < 0.6
        for c in ("fx", "fy", "fz") + (("mx", "my", "mz") if moment else ()):
            cols[f"{name}_{c}"] = np.where(on, rng.normal(size=N) * 100.0, 0.0)
    cols.update({f"tau{i}": rng.normal(size=N) * 10 for i in (1, 2, 3)})
    cols.update({f"residual_{c}": np.zeros(N) for c in WRENCH})
    cols["contact_ok"] = np.ones(N)
    write_csv(path, list(cols), np.column_stack(list(cols.values())))
    return cols


def expected(cols, name, moment):
    f = np.column_stack([cols[f"{name}_f{x}"] for x in "xyz"])
    norm = np.linalg.norm(f, axis=1)
    k = int(np.argmax(norm))
    out = {
        "peak_force": norm[k],
        "t_peak": cols["t"][k],
        "rms_force": np.sqrt(np.mean(norm**2)),
        "peak_fx": np.abs(f[:, 0]).max(),
        "peak_fy": np.abs(f[:, 1]).max(),
        "peak_fz": np.abs(f[:, 2]).max(),
        "in_contact": np.mean(norm > 0),
    }
    if moment:
        m = np.column_stack([cols[f"{name}_m{x}"] for x in "xyz"])
        out["peak_moment"] = np.linalg.norm(m, axis=1).max()
    return out


@pytest.mark.parametrize("chunk", [None, 1 << 12])
def test_stats_per_contact(tmp_path, monkeypatch, chunk):
    if chunk:
        monkeypatch.setattr(reader, "CHUNK_BYTES", chunk)  # many chunks
    cols = contact_table(tmp_path / "tau.csv", 3000, 1)
    result = job.stats(str(tmp_path / "tau.csv"))
    assert result.columns["joint"] == ["j1", "j2", "j3"]
    c = result.contacts
    assert c["contact"] == ["lf", "rs"]
    assert np.isnan(c["peak_moment"][0])
    for k, (name, moment) in enumerate((("lf", False), ("rs", True))):
        for key, value in expected(cols, name, moment).items():
            assert c[key][k] == pytest.approx(value, rel=1e-12), (name, key)


def test_cli(tmp_path):
    contact_table(tmp_path / "tau.csv", 50, 2)
    r = invoke(["stats", tmp_path / "tau.csv"])
    assert r.exit_code == 0, r.output
    lines = r.stdout.splitlines()
    at = lines.index("")
    assert lines[at + 1].split()[:3] == ["contact", "peak_force", "t_peak"]
    assert [x.split()[0] for x in lines[at + 2 :]] == ["lf", "rs"]
    out = tmp_path / "contacts.csv"
    r = invoke(["stats", tmp_path / "tau.csv", "-o", tmp_path / "j.csv", "--contact-figures", out])
    assert r.exit_code == 0, r.output
    assert out.read_text().splitlines()[0] == ",".join(job.CONTACT_COLUMNS)


def test_cli_no_contacts(tmp_path, fails):
    write_csv("tau.csv", ["t", "tau1"], np.array([[0.0, 1.0]]))
    fails(["stats", "tau.csv", "--contact-figures", "OUT"], "tau.csv has no contact wrench columns")


def test_plot_draws_contact_forces(tmp_path):
    """rnea plot of a contacts table: one subplot per contact force (fx, fy, fz together,
    N) and per contact moment (N m), the columns' values drawn."""
    pytest.importorskip("matplotlib")
    from rnea.explain.plot import plot_table

    cols = contact_table(tmp_path / "tau.csv", 40, 3)
    fig = plot_table(str(tmp_path / "tau.csv"))
    axes = {ax.get_title(loc="left"): ax for ax in fig.axes}
    assert {"lf_f [N]", "rs_f [N]", "rs_m [N m]"} <= set(axes)
    assert not any(t.startswith(("lf_fx", "rs_mz")) for t in axes)
    for title, name, part in (("lf_f [N]", "lf", "f"), ("rs_m [N m]", "rs", "m")):
        lines = axes[title].get_lines()
        assert [ln.get_label() for ln in lines] == [f"{part}{x}" for x in "xyz"]
        for ln, x in zip(lines, "xyz"):
            np.testing.assert_array_equal(ln.get_ydata(), cols[f"{name}_{part}{x}"])
    fig = plot_table(str(tmp_path / "tau.csv"), select="lf_fz,tau1")
    assert sorted(ax.get_title(loc="left") for ax in fig.axes)[1] == "tau1 [N m or N]"
    assert len(fig.axes) == 2


def test_explain_shows_each_contacts_wrench_and_share(workdir):
    """rnea explain --contact on a walker's row: the motion made by ABA from known torques
    and a known wrench on the left foot (a free contact: unique); the wrench shown is that
    one, its share of the torques -J^T w (the foot's world Jacobian), and the result the
    true torques with nothing left on the base."""
    model = rnea.load_robot(BIPED)
    n = model.n
    walk = Walk(model, 6, 21)
    walk.write(Path("walk.mot"))
    q, w, w0, tau = walk.q, walk.left, walk.left0, walk.tau
    k = 3
    r = invoke(
        ["explain", BIPED, "walk.mot", "--row", k + 1, "--contact", "ls=calcn_l", "--precision", 17]
    )
    assert r.exit_code == 0, r.output
    shown, result = explained(r.stdout, n)
    assert np.allclose(shown, w[k], rtol=1e-9, atol=1e-9 * np.abs(w[k]).max())
    J = rnea.frame_jacobians(
        model, q[k : k + 1], ["calcn_l"], "world", base=rnea.BaseState(walk.pose[k : k + 1])
    )
    share = -J[0, 0].T @ w0[k]
    lines = r.stdout.splitlines()
    got = next(ln for ln in lines if ln.split()[:1] == ["ls"] and len(ln.split()) == 7 + n)
    assert np.allclose(
        np.array(got.split()[1:], float), share, rtol=1e-9, atol=1e-8 * np.abs(share).max()
    )
    assert np.abs(result[:6]).max() < 1e-8 * np.abs(w).max()
    assert np.allclose(result[6:], tau[k], rtol=1e-9, atol=1e-9 * np.abs(tau).max())
    assert "The contacts explain the row" in r.stdout


def explained(stdout, n) -> tuple:
    """(the wrench line's six numbers of contact ls, the Result's 6 + n numbers)."""
    lines = stdout.splitlines()
    shown = next(ln for ln in lines if ln.split()[:2] == ["=", "w_ls"]).split()[2:8]
    at = next(k for k, ln in enumerate(lines) if ln.startswith("Result"))
    return np.array(shown, float), np.array(lines[at + 2].split()[: 6 + n], float)


def test_explain_measured_and_estimated(tmp_path):
    """rnea explain --external-loads --contact: the right foot's measured ground reaction
    shown as a load (its term on calcn_r), the left foot's wrench estimated: the true
    one, the true torques, nothing left on the base."""
    walk = measured_walk(tmp_path, 8, 31)
    n, k = walk.model.n, 5
    args = ["explain", BIPED, tmp_path / "gait.mot", "--row", k + 1, "--precision", 17]
    r = invoke([*args, "--external-loads", tmp_path / "loads.xml", "--contact", "ls=calcn_l"])
    assert r.exit_code == 0, r.output
    assert "-Ad_{T_{0,4}}^T Fext right" in r.stdout  # calcn_r is link 4
    wrench, result = explained(r.stdout, n)
    assert np.allclose(wrench, walk.left[k], rtol=1e-9, atol=1e-9 * np.abs(walk.left).max())
    assert np.abs(result[:6]).max() < 1e-8 * np.abs(walk.fe).max()
    assert np.allclose(result[6:], walk.tau[k], rtol=1e-9, atol=1e-9 * np.abs(walk.tau).max())


def test_explain_contact_errors(fails):
    traj = Path(__file__).resolve().parents[1] / "examples" / "ur5_trajectory.csv"
    fails(["explain", "ur5", "--q", "0,0,0,0,0,0", "--contact", "a=wrist_3_link"],
          "--contact is for a floating base's TRAJ row")  # fmt: skip
    fails(["explain", "ur5", traj, "--row", "1", "--contact", "a=wrist_3_link"],
          "--contact", "for a floating base")  # fmt: skip
