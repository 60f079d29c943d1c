"""Mutated job files, torques tables and ROS bags: ``rnea run``, ``rnea stats`` and
``rnea import-bag`` exit 0 (3 for limits), or 1 with one ``rnea: error:`` line, never a
traceback, and a failed run leaves the directory as it was."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_fuzz import FUZZ, check_mutated_run

JOB = (b"command: stats\ninput: tau.csv\nrobot: ur5\noutput: s.csv\ncheck_limits: true\n"
       b"columns: {t: t}\nintervals: iv.csv\n")


def _tau_text() -> bytes:
    rng = np.random.default_rng(0)
    rows = np.column_stack([np.arange(12) * 0.01, rng.normal(0, 100, (12, 6))])
    head = "t," + ",".join(f"tau{i}" for i in range(1, 7))
    return (head + "\n" + "\n".join(",".join(repr(float(x)) for x in r) for r in rows)
            + "\n").encode()


def _bag_bytes(tmp_path) -> bytes:
    from test_bags import messages, truth, write_bag

    t, q, qd, tau = truth(rows=12)
    return write_bag(tmp_path / "src.bag", messages(t, q, qd, tau, messy=False),
                     "ros1").read_bytes()


CASES = {
    "run": (["run", "job.yaml"], "job.yaml"),
    "stats": (["stats", "tau.csv", "--robot", "ur5", "-o", "s.csv"], "tau.csv"),
    "import-bag": (["import-bag", "in.bag", "--robot", "ur5", "-o", "t.csv"], "in.bag"),
}


@pytest.mark.parametrize("name", list(CASES))
def test_mutated_inputs(tmp_path, name):
    if name == "import-bag":
        pytest.importorskip("rosbags")
    args, target = CASES[name]
    originals = {"job.yaml": JOB, "tau.csv": _tau_text()}
    if name == "import-bag":
        originals["in.bag"] = _bag_bytes(tmp_path)
    counter = itertools.count()

    @settings(FUZZ, max_examples=30)
    @given(st.data())
    def run(data):
        check_mutated_run(data, tmp_path / f"case{next(counter)}", originals, target, args,
                          ok=(0, 3), warnings_allowed=True)

    run()
