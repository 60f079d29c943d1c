"""The contact wrenches' share of the joint torques (tau - J^T x, from the placements of the
joints that carry the contacts) against the recursion itself: rnea.inverse_dynamics with
the same wrenches given as loads on the contacts' links, on random chains of revolute,
prismatic and helical joints on a floating base, with a tip wrench and measured loads."""

from __future__ import annotations

import numpy as np
import pytest
import yaml
from random_chains import random_chain

import rnea
from rnea.kernel.kinematics import resolve_frames

KINDS = ("revolute", "prismatic", "helical", "revolute", "prismatic")


def _rows(model, N, rng):
    quat = rng.standard_normal((N, 4))
    quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    base = rnea.BaseState(
        np.c_[rng.uniform(-1, 1, (N, 3)), quat],
        rng.standard_normal((N, 6)),
        rng.standard_normal((N, 6)),
    )
    return *(rng.uniform(-1, 1, (N, model.n)) for _ in range(3)), base


def floating_chain(tmp_path, seed):
    """A random chain of :data:`KINDS` joints on a floating base with mass."""
    d = random_chain(seed, len(KINDS), KINDS).to_dict()
    d["base"] = "floating"
    d["base_link"] = {"mass": 3.0, "com": [0.01, -0.02, 0.03], "inertia": [0.1, 0.12, 0.09]}
    path = tmp_path / "chain.yaml"
    path.write_text(yaml.safe_dump(d))
    return rnea.load_robot(str(path))


@pytest.mark.parametrize("seed", [3, 11])
def test_torques_are_those_of_the_wrenches_as_loads(tmp_path, seed):
    model = floating_chain(tmp_path, seed)
    rng = np.random.default_rng(seed)
    N = 40
    q, qd, qdd, base = _rows(model, N, rng)
    ftip = rng.standard_normal(6)
    fext = rng.standard_normal((N, model.n + 1, 6))
    links = [model.link_names[2], model.link_names[-1]]
    contacts = [f"a={links[0]}:0.1,-0.2,0.05", f"b={links[1]}:0,0.03,0.2"]
    res = rnea.contact_wrenches(
        model, q, qd, qdd, base=base, contacts=contacts, ftip=ftip, fext=fext,
        active=np.ones((N, 2), bool),
    )  # fmt: skip
    loads = fext.copy()
    for c, f in enumerate(resolve_frames(model, links)):
        m, force, p = res.wrenches[:, c, :3], res.wrenches[:, c, 3:], res.points[:, c]
        loads[:, f.slot, :3] += m + np.cross(p, force)
        loads[:, f.slot, 3:] += force
    tau = rnea.inverse_dynamics(model, q, qd, qdd, ftip, base=base, fext=loads)
    scale = np.abs(tau).max()
    assert np.abs(res.tau - tau[:, 6:]).max() <= 1e-12 * scale
    assert np.abs(res.residual - tau[:, :6]).max() <= 1e-12 * scale
    assert np.abs(res.residual).max() <= 1e-10 * np.abs(res.required).max()
